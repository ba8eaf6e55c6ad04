# The ParaView GUI's view of a grains view.py, as one JSON object in a file:
#
#   GRAINS_VIEW_PY=DIR/view.py GRAINS_GUI_OUT=out.json [GRAINS_GUI_PNG=gui.png] \
#     xvfb-run -a -s "-screen 0 1280x1024x24" paraview --script=pv_gui_probe.py
#
# Runs view.py inside the GUI exactly as `paraview --script DIR/view.py` does (no options, no
# sys.argv), then reports the animation scene a user would Play or Save: its PlayMode, number of
# frames, start and end time, the time keeper's time steps, the number of animation frames the
# scene plays (`scene_n_frames`: in "Snap To TimeSteps" mode the time steps between start and end
# time, otherwise NumberOfFrames), and the times it visits from the first frame with GoToNext
# three times and from the last with GoToPrevious once. Optionally a screenshot of the GUI's
# view at the first frame. Then quits the GUI at once (os._exit), whatever happened.
#
# The Welcome dialog of ParaView 5.11 is modal: the first animation tick opens it and waits on
# it. Run the GUI with a settings file that turns it off (XDG_CONFIG_HOME with
# ParaView/ParaView5.11.0.ini holding GeneralSettings.ShowWelcomeDialog=false), as
# scripts/realtools/paraview.sh does.
import json
import os
import traceback

out_path = os.environ.get("GRAINS_GUI_OUT", "pv_gui_probe.json")
out = {}
try:
    script = os.environ["GRAINS_VIEW_PY"]
    with open(script) as fh:
        code = compile(fh.read(), script, "exec")
    exec(code, {"__file__": script, "__name__": "__main__"})
    from paraview import simple as pv

    scene = pv.GetAnimationScene()
    tk = pv.GetTimeKeeper()
    mode = str(scene.PlayMode).strip("'")
    steps = [float(t) for t in (tk.TimestepValues or [])]
    start, end = float(scene.StartTime), float(scene.EndTime)
    in_range = [t for t in steps if start - 1e-12 <= t <= end + 1e-12]
    out.update({
        "play_mode": mode,
        "number_of_frames": int(scene.NumberOfFrames),
        "start_time": start,
        "end_time": end,
        "timekeeper_timesteps": steps,
        "scene_n_frames": len(in_range) if mode == "Snap To TimeSteps" else int(scene.NumberOfFrames),
        "gui_view_size": list(pv.GetActiveView().ViewSize),
    })
    scene.GoToFirst()
    walk = [float(scene.AnimationTime)]
    for _ in range(3):
        scene.GoToNext()
        walk.append(float(scene.AnimationTime))
    out["walk_from_first"] = walk
    png = os.environ.get("GRAINS_GUI_PNG")
    if png:
        scene.GoToFirst()
        pv.SaveScreenshot(png, pv.GetActiveView(), ImageResolution=[800, 600])
        out["png"] = png
    scene.GoToLast()
    last = float(scene.AnimationTime)
    scene.GoToPrevious()
    out["walk_from_last"] = [last, float(scene.AnimationTime)]
except BaseException:
    out["error"] = traceback.format_exc()
finally:
    with open(out_path, "w") as fh:
        json.dump(out, fh)
    os._exit(0)
