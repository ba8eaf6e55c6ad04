# Written by `grains export blender` (grains @VERSION@) for the run folder
#   @RUN_DIR@
# Opens scene.glb (the file beside this script) in Blender 2.80 or later (tested with 3.4) and sets
# the frame range, the frame rate, the scene camera, the lights, the render size and the output, so that
#
#   blender -b -P open.py -a                        renders every frame to frames/NNNN.png here
#   blender -b -P open.py -s 1 -e 2 -a              renders frames 1 and 2
#   blender -b -P open.py -a -- --mp4               renders the animation to scene.mp4 here (H.264)
#   blender -b -P open.py -a -- --mp4 /tmp/run.mp4  ... or to that file
#   blender -P open.py                              opens the scene in Blender's window
#   blender -b -P open.py -a -- --engine EEVEE --res 320x180 --fps 25 --out /tmp/frames/
#
# (-s/-e/-a must come after -P: Blender handles its arguments in order.)
# Animation keys are at simulation time / @SPEED@ (the export's --speed) in seconds; the glTF
# importer puts time t at frame t * fps, so the fps is set before the import.
# With --color-by, colors.json and colors.bin (beside this script) hold each particle's colour at
# each frame: they are keyed on the objects' colour, which the materials read (Object Info), and
# colorbar.png is laid over every rendered frame by the compositor.

import argparse
import array
import json
import math
import os
import sys
import traceback

import bpy

FPS = @FPS@
WIDTH, HEIGHT = @WIDTH@, @HEIGHT@
ENGINE = "@ENGINE@"
INFO = json.loads('@INFO@')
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
    p.add_argument("--samples", type=int, default=None,
                   help="samples per pixel [default: EEVEE and Cycles 16; Workbench FXAA, one sample]")
    p.add_argument("--shadows", action=argparse.BooleanOptionalAction, default=INFO.get("shadows", True),
                   help="Workbench: draw the sun's shadows [default: for at most 10 particles; with many "
                        "they cost 5-20 s a frame]")
    p.add_argument("--mp4", nargs="?", const="", default=None, metavar="FILE",
                   help="render to an MP4 (H.264) instead of PNG frames [default: %s here]" % INFO.get("mp4"))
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


SIZE = float(INFO.get("size") or 0.1)        # largest side of the particles' region, m
RADIUS = float(INFO.get("radius") or 0.01 * SIZE)


SAMPLES = None


def lights(scene, engine, suns, walls):
    """A sun with soft shadows, and a sky-grey world that lights what the sun does not."""
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    world = scene.world
    sky = (0.25, 0.28, 0.33)                  # linear: a mid blue-grey behind light walls
    world.color = sky
    world.use_nodes = True
    bg = world.node_tree.nodes.get("Background")
    if bg is not None:
        bg.inputs[0].default_value = sky + (1.0,)
        bg.inputs[1].default_value = 1.6          # ambient light: about a third of the sun's
    for ob in suns:
        sun = ob.data
        sun.energy = 3.5                      # W/m²: white surfaces facing it just below 1
        sun.angle = math.radians(4.0)         # soft shadow edges
        if hasattr(sun, "shadow_buffer_bias"):
            # Blender's default bias (1.0) lifts the shadow off anything under about 1 m: scale it
            # to the particles (0.001 at the tutorial's 1 cm ball).
            sun.shadow_buffer_bias = max(0.1 * RADIUS, 1e-6)
            sun.shadow_cascade_max_distance = 8.0 * SIZE
            sun.shadow_cascade_count = 2
            sun.shadow_cascade_fade = 0.1
            sun.use_contact_shadow = True
            sun.contact_shadow_distance = RADIUS
            sun.contact_shadow_thickness = 0.2 * RADIUS
            sun.contact_shadow_bias = 0.01 * RADIUS
    if engine == "BLENDER_EEVEE":
        ee = scene.eevee
        ee.use_soft_shadows = True
        ee.shadow_cascade_size = "2048"
        ee.use_gtao = True                    # ambient occlusion where particles touch
        ee.gtao_distance = 2.0 * RADIUS
        ee.taa_render_samples = SAMPLES or 16
    elif engine == "CYCLES":
        scene.cycles.samples = SAMPLES or 16
        # Debian's Blender is built without OpenImageDenoise: denoising would fail the render.
        scene.cycles.use_denoising = False
    # Walls cast no shadow (a drum or a box lid would darken every particle); they receive them.
    for ob in walls:
        if hasattr(ob, "visible_shadow"):
            ob.visible_shadow = False
        for slot in ob.material_slots:
            m = slot.material
            if m is None:
                continue
            m.shadow_method = "NONE"
            # Front faces look at the particles: a wall between them and the camera shows its back.
            m.use_backface_culling = True
            if engine == "CYCLES" and m.use_nodes and "grains backface" not in m:
                cull_backfaces_cycles(m)


def cull_backfaces_cycles(m):
    """Cycles ignores backface culling: make back faces transparent instead."""
    nt = m.node_tree
    outp = next((n for n in nt.nodes if n.type == "OUTPUT_MATERIAL"), None)
    if outp is None or not outp.inputs["Surface"].links:
        return
    shader = outp.inputs["Surface"].links[0].from_socket
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    clear = nt.nodes.new("ShaderNodeBsdfTransparent")
    mix = nt.nodes.new("ShaderNodeMixShader")
    nt.links.new(geo.outputs["Backfacing"], mix.inputs[0])
    nt.links.new(shader, mix.inputs[1])
    nt.links.new(clear.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], outp.inputs["Surface"])
    m["grains backface"] = 1


def paint(scene, here, particles, walls):
    """With colors.json: key each particle's object colour at each frame and make the particle
    materials show it. Returns the field's name, or None."""
    name = INFO.get("colors")
    if not name:
        return None
    meta = json.load(open(os.path.join(here, name)))
    nodes, nf = meta["nodes"], meta["n_frames"]
    raw = array.array("f")
    with open(os.path.join(here, meta["bin"]), "rb") as f:
        raw.frombytes(f.read())
    if sys.byteorder != "little":
        raw.byteswap()
    rgb = raw[len(nodes) * nf:]
    frames = [t * scene.render.fps / scene.render.fps_base for t in meta["times"]]
    by_name = {ob.name: ob for ob in particles}
    for i, node in enumerate(nodes):
        ob = by_name.get(node)
        if ob is None:
            continue
        if ob.animation_data is None:
            ob.animation_data_create()
        if ob.animation_data.action is None:
            ob.animation_data.action = bpy.data.actions.new(node + "_colour")
        act = ob.animation_data.action
        base = i * nf * 3
        for c in range(4):
            fc = act.fcurves.find("color", index=c) or act.fcurves.new("color", index=c)
            fc.keyframe_points.add(nf)
            co = [0.0] * (2 * nf)
            co[0::2] = frames
            co[1::2] = rgb[base + c:base + 3 * nf:3] if c < 3 else [1.0] * nf
            fc.keyframe_points.foreach_set("co", co)
            fc.keyframe_points.foreach_set("interpolation", [1] * nf)     # LINEAR
            fc.update()
        ob.color = (rgb[base], rgb[base + 1], rgb[base + 2], 1.0)
    done = set()
    for ob in particles:
        for slot in ob.material_slots:
            m = slot.material
            if m is None or m.name in done or not m.use_nodes:
                continue
            done.add(m.name)
            nt = m.node_tree
            bsdf = next((n for n in nt.nodes if n.type == "BSDF_PRINCIPLED"), None)
            if bsdf is None:
                continue
            info = nt.nodes.new("ShaderNodeObjectInfo")
            nt.links.new(info.outputs["Color"], bsdf.inputs["Base Color"])
    for ob in walls:
        ob.color = (0.55, 0.57, 0.6, 1.0)
    return meta["field"]


def shading(scene, engine, suns, colored, shadows):
    """Workbench: flat colours (the colour map's own), shaded by cavity and, with `shadows`, by the
    sun's shadows (cast, and on each sphere's far side); back faces culled. (Its studio light is
    fixed to the view, leaves a floor seen at a grazing angle dark and darkens the colours.)"""
    sh = scene.display.shading
    sh.light = "FLAT"
    sh.color_type = "OBJECT" if colored else "TEXTURE"
    sh.show_shadows = bool(shadows)
    sh.shadow_intensity = 0.45
    sh.show_cavity = True
    sh.cavity_type = "WORLD"
    sh.cavity_ridge_factor = 0.5
    sh.cavity_valley_factor = 1.0
    sh.show_backface_culling = True
    scene.display.shadow_focus = 0.9
    # Workbench redraws everything, shadows included, for each anti-aliasing sample: FXAA (one
    # sample) renders 1000 particles with shadows in 10 s at 320x180 where 8 samples take 73 s
    # (without shadows: 1.5-3 s).
    levels = ["FXAA", "5", "8", "11", "16", "32"]
    scene.display.render_aa = "FXAA" if not SAMPLES or SAMPLES < 5 else \
        max((l for l in levels[1:] if int(l) <= SAMPLES), key=int)
    if suns:
        # The direction towards the sun, in world space (a light shines along its local −z) ...
        d = suns[0].matrix_world.to_3x3().col[2].normalized()
        # ... in the axes of Workbench's light_direction: it turns (x, y, z) into (−x, z, −y).
        scene.display.light_direction = (d[0], d[2], -d[1])


def colour_bar(scene, here):
    """Lay colorbar.png (the render's size, transparent around the bar) over every frame."""
    path = os.path.join(here, INFO.get("colorbar") or "colorbar.png")
    if not os.path.isfile(path):
        return
    scene.use_nodes = True
    scene.render.use_compositing = True
    nt = scene.node_tree
    rl = next((n for n in nt.nodes if n.type == "R_LAYERS"), None) or nt.nodes.new("CompositorNodeRLayers")
    comp = next((n for n in nt.nodes if n.type == "COMPOSITE"), None) or nt.nodes.new("CompositorNodeComposite")
    img = nt.nodes.new("CompositorNodeImage")
    img.image = bpy.data.images.load(path, check_existing=True)
    scale = nt.nodes.new("CompositorNodeScale")
    scale.space = "RENDER_SIZE"
    scale.frame_method = "STRETCH"
    over = nt.nodes.new("CompositorNodeAlphaOver")
    nt.links.new(img.outputs["Image"], scale.inputs["Image"])
    nt.links.new(rl.outputs["Image"], over.inputs[1])
    nt.links.new(scale.outputs["Image"], over.inputs[2])
    nt.links.new(over.outputs["Image"], comp.inputs["Image"])


def main():
    a = options()
    global SAMPLES
    SAMPLES = max(a.samples, 1) if a.samples else None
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
        # Keys are in single precision: 299.99998 is frame 300, not the start of frame 301.
        near = lambda f, up: round(f) if abs(f - round(f)) < 1e-3 else (math.ceil(f) if up else math.floor(f))
        scene.frame_start = int(near(lo, False))
        scene.frame_end = max(int(near(hi, True)), scene.frame_start)
    scene.frame_set(scene.frame_start)

    cams = [ob for ob in new if ob.type == "CAMERA"]
    if cams:
        scene.camera = cams[0]

    r = scene.render
    r.engine = a.engine
    r.resolution_x, r.resolution_y, r.resolution_percentage = a.width, a.height, 100
    out = a.out if a.out else os.path.join(here, "frames")
    if a.mp4 is not None:
        # The tutorial's last step: FFmpeg video, MPEG-4 container, at the scene's frame rate.
        r.image_settings.file_format = "FFMPEG"
        r.ffmpeg.format = "MPEG4"
        r.ffmpeg.codec = "H264"
        r.ffmpeg.constant_rate_factor = "HIGH"
        r.ffmpeg.audio_codec = "NONE"
        r.use_file_extension = False
        r.filepath = os.path.abspath(a.mp4) if a.mp4 else os.path.join(here, INFO.get("mp4") or "scene.mp4")
    else:
        r.image_settings.file_format = "PNG"
        r.filepath = os.path.join(out, "")
    # Standard view transform: the colours on screen are the materials' and the colour map's own
    # (Filmic, the default, greys them out).
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"

    particles = [ob for ob in new if ob.name.startswith("particle_")]
    walls = [ob for ob in new if ob.name.startswith("wall_")]
    suns = [ob for ob in new if ob.type == "LIGHT"]
    lights(scene, a.engine, suns, walls)
    colored = paint(scene, here, particles, walls)
    shading(scene, a.engine, suns, colored, a.shadows)
    if colored:
        colour_bar(scene, here)

    print("open.py: imported %d objects from %s; frames %d-%d at %d fps; camera %s; %s %dx%d%s -> %s"
          % (len(new), glb, scene.frame_start, scene.frame_end, a.fps,
             scene.camera.name if scene.camera else "none", a.engine, a.width, a.height,
             "; colour by %s" % colored if colored else "", r.filepath))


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
