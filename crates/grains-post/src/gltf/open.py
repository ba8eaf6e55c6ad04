# Written by `grains export blender` (grains @VERSION@) for the run folder
#   @RUN_DIR@
# Opens scene.glb (the file beside this script) in Blender 2.80 or later and sets the frame range,
# the frame rate, the scene camera, the render size and the output folder, so that
#
#   blender -b -P open.py -a                        renders every frame to frames/NNNN.png here
#   blender -b -P open.py -s 1 -e 2 -a              renders frames 1 and 2
#   blender -P open.py                              opens the scene in Blender's window
#   blender -b -P open.py -a -- --engine WORKBENCH --res 320x180 --fps 25 --out /tmp/frames/
#
# (-s/-e/-a must come after -P: Blender handles its arguments in order.)
# Animation keys are at simulation time / @SPEED@ (the export's --speed) in seconds; the glTF
# importer puts time t at frame t * fps, so the fps is set before the import.

import argparse
import math
import os
import sys
import traceback

import bpy

FPS = @FPS@
WIDTH, HEIGHT = @WIDTH@, @HEIGHT@
ENGINE = "@ENGINE@"
ENGINES = {"WORKBENCH": "BLENDER_WORKBENCH", "BLENDER_WORKBENCH": "BLENDER_WORKBENCH",
           "EEVEE": "BLENDER_EEVEE", "BLENDER_EEVEE": "BLENDER_EEVEE", "CYCLES": "CYCLES"}


def script_dir():
    try:
        return os.path.dirname(os.path.abspath(__file__))
    except NameError:
        pass
    for flag in ("-P", "--python"):
        if flag in sys.argv[:-1]:
            return os.path.dirname(os.path.abspath(sys.argv[sys.argv.index(flag) + 1]))
    return os.getcwd()


def options():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="open.py", description="Open a grains run in Blender.")
    p.add_argument("--fps", type=int, default=FPS)
    p.add_argument("--res", default="%dx%d" % (WIDTH, HEIGHT), help="render size WxH, pixels")
    p.add_argument("--engine", default=ENGINE, type=str.upper, choices=sorted(ENGINES))
    p.add_argument("--out", default=None, help="folder for the rendered PNG frames")
    a = p.parse_args(argv)
    try:
        a.width, a.height = (int(v) for v in a.res.lower().split("x"))
    except ValueError:
        p.error("--res %s: expected WIDTHxHEIGHT" % a.res)
    a.engine = ENGINES[a.engine]
    return a


def numpy_shim():
    # Debian 12's Blender 3.4 glTF importer uses numpy.bool, which numpy 1.24 removed
    # ("module 'numpy' has no attribute 'bool'"); restore the alias before importing.
    try:
        import numpy
    except ImportError:
        return
    import warnings
    with warnings.catch_warnings():
        # numpy 1.24 warns on the very lookup that tells whether the alias is there.
        warnings.simplefilter("ignore")
        missing = not hasattr(numpy, "bool")
    if missing:
        numpy.bool = bool


def main():
    a = options()
    here = script_dir()
    glb = os.path.join(here, "scene.glb")
    if not os.path.isfile(glb):
        raise SystemExit("open.py: %s not found (run `grains export blender RUN_DIR` again)" % glb)
    scene = bpy.context.scene

    # A fresh Blender file starts with a cube, a light and a camera: remove those, keep anything else.
    if not bpy.data.filepath:
        for name, kind in (("Cube", "MESH"), ("Light", "LIGHT"), ("Camera", "CAMERA")):
            ob = bpy.data.objects.get(name)
            if ob is not None and ob.type == kind:
                bpy.data.objects.remove(ob, do_unlink=True)

    scene.render.fps = a.fps
    scene.render.fps_base = 1.0
    numpy_shim()
    before = set(bpy.data.objects.keys())
    bpy.ops.import_scene.gltf(filepath=glb)
    new = [bpy.data.objects[n] for n in bpy.data.objects.keys() if n not in before]

    # Frame range from the keyframes the importer made (time t at frame t * fps).
    lo, hi = math.inf, -math.inf
    for ob in new:
        ad = ob.animation_data
        if ad is None or ad.action is None:
            continue
        f0, f1 = ad.action.frame_range
        lo, hi = min(lo, f0), max(hi, f1)
    if lo <= hi:
        scene.frame_start = int(math.floor(lo + 1e-6))
        scene.frame_end = max(int(math.ceil(hi - 1e-6)), scene.frame_start)
    scene.frame_set(scene.frame_start)

    cams = [ob for ob in new if ob.type == "CAMERA"]
    if cams:
        scene.camera = cams[0]

    r = scene.render
    r.engine = a.engine
    r.resolution_x, r.resolution_y, r.resolution_percentage = a.width, a.height, 100
    r.image_settings.file_format = "PNG"
    out = a.out if a.out else os.path.join(here, "frames")
    r.filepath = os.path.join(out, "")
    if a.engine == "BLENDER_WORKBENCH":
        scene.display.shading.light = "STUDIO"
        scene.display.shading.color_type = "TEXTURE"
    elif a.engine == "CYCLES":
        scene.cycles.samples = 16
        # Debian's Blender is built without OpenImageDenoise: denoising would fail the render.
        scene.cycles.use_denoising = False
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    scene.world.color = (0.75, 0.78, 0.82)
    scene.world.use_nodes = True
    bg = scene.world.node_tree.nodes.get("Background")
    if bg is not None:
        bg.inputs[0].default_value = (0.75, 0.78, 0.82, 1.0)
        bg.inputs[1].default_value = 0.6

    print("open.py: imported %d objects from %s; frames %d-%d at %d fps; camera %s; %s %dx%d -> %s"
          % (len(new), glb, scene.frame_start, scene.frame_end, a.fps,
             scene.camera.name if scene.camera else "none", a.engine, a.width, a.height, r.filepath))


try:
    main()
except SystemExit as e:
    # argparse and the checks above: a message, then stop Blender (otherwise `-a` would go on and
    # render the wrong scene).
    if e.code not in (None, 0):
        sys.stderr.write("%s\n" % (e.code if isinstance(e.code, str) else "open.py: stopped"))
        sys.stderr.flush()
        os._exit(e.code if isinstance(e.code, int) else 1)
except Exception:
    traceback.print_exc()
    sys.stderr.write("open.py: failed; Blender stops here\n")
    sys.stderr.flush()
    os._exit(1)
