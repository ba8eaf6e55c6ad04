//! `grains paraview DIR`: write `DIR/view.py`, a ParaView Python script that shows the run the
//! way the tutorial's ParaView steps do (shared/seed/dem-tutorial.txt, "Quantitative and
//! qualitative analyses using ParaView"): the frames with their real times, Point Gaussian
//! representation, Sphere shader preset, each sphere sized by its `radius`, coloured by the
//! velocity magnitude over a fixed range (0 to the run's largest speed, computed here), a colour
//! bar, a parallel view along −Z framing every particle of the whole run, and the walls as a
//! translucent surface. `--png` and `--animation` make it render headless (pvbatch) and exit.

use crate::frames::{RunDir, SeriesKind, LEGACY_SERIES, PARTICLES_PVD, WALLS_PVD};
use crate::PostError;
use grains_core::output::atomic::write_atomic;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Options of the command.
#[derive(Debug, Clone, clap::Args)]
pub struct ParaviewArgs {
    /// The run folder written by `grains run`.
    pub dir: PathBuf,
}

/// What `view.py` needs to know about a run, from all its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Number of frames.
    pub n_frames: usize,
    /// Time of the first and last frame, s.
    pub time_range: [f64; 2],
    /// Largest particle speed |v| over all frames, m/s.
    pub max_speed: f64,
    /// Bounding box of the particles (centre ± radius) over all frames: min corner, m.
    pub lo: [f64; 3],
    /// Bounding box of the particles over all frames: max corner, m.
    pub hi: [f64; 3],
    /// Largest particle radius, m.
    pub max_radius: f64,
    /// Number of particles in the last frame.
    pub n_particles_last: usize,
}

/// Read every frame of the run (in parallel) and summarise it for the view script.
pub fn summarize(run: &RunDir) -> Result<RunSummary, PostError> {
    struct Acc {
        max_speed: f64,
        lo: [f64; 3],
        hi: [f64; 3],
        max_radius: f64,
    }
    let empty = || Acc { max_speed: 0.0, lo: [f64::INFINITY; 3], hi: [f64::NEG_INFINITY; 3], max_radius: 0.0 };
    let acc = (0..run.frames.len())
        .into_par_iter()
        .map(|i| -> Result<Acc, PostError> {
            let f = run.read_frame(i)?;
            let mut a = empty();
            for (k, x) in f.position.iter().enumerate() {
                let r = f.radius.get(k).copied().unwrap_or(0.0);
                let v = f.velocity.get(k).copied().unwrap_or([0.0; 3]);
                let s = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if s.is_finite() {
                    a.max_speed = a.max_speed.max(s);
                }
                if r.is_finite() {
                    a.max_radius = a.max_radius.max(r);
                }
                for ((lo, hi), &xd) in a.lo.iter_mut().zip(a.hi.iter_mut()).zip(x) {
                    if xd.is_finite() {
                        *lo = lo.min(xd - r);
                        *hi = hi.max(xd + r);
                    }
                }
            }
            Ok(a)
        })
        .try_reduce(empty, |a, b| {
            Ok(Acc {
                max_speed: a.max_speed.max(b.max_speed),
                lo: [0, 1, 2].map(|d| a.lo[d].min(b.lo[d])),
                hi: [0, 1, 2].map(|d| a.hi[d].max(b.hi[d])),
                max_radius: a.max_radius.max(b.max_radius),
            })
        })?;
    let n = run.frames.len();
    let last = run.read_frame(n - 1)?;
    let (lo, hi) = if acc.lo[0].is_finite() { (acc.lo, acc.hi) } else { ([0.0; 3], [0.0; 3]) };
    Ok(RunSummary {
        n_frames: n,
        time_range: [run.frames[0].time, run.frames[n - 1].time],
        max_speed: acc.max_speed,
        lo,
        hi,
        max_radius: acc.max_radius,
        n_particles_last: last.len(),
    })
}

/// The files the script opens, relative to the run folder.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptInputs {
    /// The particle series: `particles.pvd` or `output/ptcl.vtk.series`.
    pub particles: String,
    /// `"pvd"` or `"series"`.
    pub format: &'static str,
    /// The velocity array's name in those files.
    pub velocity: &'static str,
    /// The walls series, when the run has one.
    pub walls: Option<String>,
}

/// Which files of `run` the script should open.
pub fn script_inputs(run: &RunDir) -> ScriptInputs {
    let vtp = run.series_kind() == SeriesKind::Vtp;
    ScriptInputs {
        particles: if vtp { PARTICLES_PVD.into() } else { LEGACY_SERIES.into() },
        format: if vtp { "pvd" } else { "series" },
        velocity: if vtp { "velocity" } else { "trans_velocity" },
        walls: run.dir.join(WALLS_PVD).is_file().then(|| WALLS_PVD.to_string()),
    }
}

/// A Python literal for a finite float (Rust's shortest round-trip form is valid Python).
fn py_f(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "0.0".into()
    }
}

/// A Python string literal (JSON string syntax is a subset of Python's).
fn py_s(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

/// The text of `view.py` for a run summarised as `s`, opening `inputs`; `run_dir` is where the
/// run folder is now (the script's last resort if it is run from elsewhere without `__file__`).
pub fn view_script(s: &RunSummary, inputs: &ScriptInputs, run_dir: &Path) -> String {
    let walls = match &inputs.walls {
        Some(w) => py_s(w),
        None => "None".into(),
    };
    let bounds = [s.lo[0], s.hi[0], s.lo[1], s.hi[1], s.lo[2], s.hi[2]].map(py_f).join(", ");
    TEMPLATE
        .replace("@VERSION@", grains_core::VERSION)
        .replace("@PARTICLES@", &py_s(&inputs.particles))
        .replace("@FORMAT@", &py_s(inputs.format))
        .replace("@WALLS@", &walls)
        .replace("@VELOCITY@", &py_s(inputs.velocity))
        .replace("@MAX_SPEED@", &py_f(s.max_speed))
        .replace("@BOUNDS@", &bounds)
        .replace("@MAX_RADIUS@", &py_f(s.max_radius))
        .replace("@N_FRAMES@", &s.n_frames.to_string())
        .replace("@TIME_RANGE@", &format!("{}, {}", py_f(s.time_range[0]), py_f(s.time_range[1])))
        .replace("@RUN_DIR@", &py_s(&run_dir.display().to_string()))
}

/// Run the command: write `DIR/view.py` (through a temporary file) and say how to use it.
pub fn run(args: &ParaviewArgs) -> Result<(), PostError> {
    let run = RunDir::open(&args.dir)?;
    let summary = summarize(&run)?;
    let inputs = script_inputs(&run);
    let abs = std::fs::canonicalize(&args.dir).unwrap_or_else(|_| args.dir.clone());
    let text = view_script(&summary, &inputs, &abs);
    let out = args.dir.join("view.py");
    write_atomic(&out, text.as_bytes()).map_err(|e| PostError::io(format!("writing {}", out.display()), e))?;
    println!(
        "wrote {}: {} frames ({} to {} s) of {}, {} particles, largest speed {:.4} m/s{}",
        out.display(),
        summary.n_frames,
        grains_core::output::display_seconds(summary.time_range[0]),
        grains_core::output::display_seconds(summary.time_range[1]),
        inputs.particles,
        summary.n_particles_last,
        summary.max_speed,
        if inputs.walls.is_some() { ", walls from walls.pvd" } else { "" }
    );
    println!("  interactive: paraview --script {}", out.display());
    println!("  one picture: xvfb-run -a pvbatch {} --png frame.png [--time T]", out.display());
    println!("  animation:   xvfb-run -a pvbatch {} --animation movie.avi (or .ogv, or frames.png)", out.display());
    Ok(())
}

const TEMPLATE: &str = r##"# ParaView view of a grains run, written by `grains paraview` (grains @VERSION@).
#
#   paraview --script view.py                         interactive, in the ParaView GUI
#   pvpython view.py                                  interactive, in a plain render window
#   xvfb-run -a pvbatch view.py --png out.png         the last frame (or --time T, in s), then exit
#   xvfb-run -a pvbatch view.py --animation out.avi   every frame at 50 fps (--fps N); .ogv works
#                                                     too, and out.png writes out.0000.png, ...
# Other options: --size WxH (default 1280x720), --no-legend (no colour bar, axes or time).
#
# It does the tutorial's ParaView steps: open the frames with their real times, representation
# Point Gaussian, shader preset Sphere, Gaussian radius = each particle's radius, colour by the
# velocity magnitude with a fixed range 0 .. largest speed of the run, view along -Z. The files
# are found next to this script, so the run folder can be moved. Tried with ParaView 5.11.

import argparse
import json
import os
import sys

from paraview import simple as pv

# Written by grains from the run's frames.
PARTICLES = @PARTICLES@        # the particle series, relative to the run folder
PARTICLES_FORMAT = @FORMAT@    # "pvd": .vtp frames; "series": legacy .vtk + .vtk.series
WALLS = @WALLS@                # the walls series (None: no walls)
VELOCITY = @VELOCITY@          # point array coloured by its magnitude, m/s
RADIUS = "radius"              # point array giving each sphere's radius, m
MAX_SPEED = @MAX_SPEED@        # m/s, the largest |velocity| over all frames
BOUNDS = [@BOUNDS@]            # m, particles (centre +- radius) over all frames: x0 x1 y0 y1 z0 z1
MAX_RADIUS = @MAX_RADIUS@      # m
N_FRAMES = @N_FRAMES@
TIME_RANGE = [@TIME_RANGE@]    # s
RUN_DIR = @RUN_DIR@            # where the run folder was when this script was written


class ViewError(Exception):
    pass


def command_line_scripts():
    """Folders of the .py files on the command line that started this process: the ParaView
    GUI runs `--script FILE` with neither __file__ nor sys.argv set (ParaView 5.11)."""
    try:
        with open("/proc/self/cmdline", "rb") as fh:
            args = [a.decode("utf-8", "replace") for a in fh.read().split(b"\0") if a]
    except OSError:
        args = list(getattr(sys, "orig_argv", None) or [])
    found = []
    for i, a in enumerate(args):
        if a.startswith("--script="):
            a = a[len("--script="):]
        elif a == "--script" and i + 1 < len(args):
            a = args[i + 1]
        if a.endswith(".py") and os.path.isfile(a):
            found.append(os.path.dirname(os.path.abspath(a)))
    return found


def run_dir():
    """The run folder: this script's folder, else the current folder, else where it was."""
    here = globals().get("__file__")
    candidates = [os.path.dirname(os.path.abspath(here))] if here else []
    candidates += command_line_scripts() + [os.getcwd(), RUN_DIR]
    for d in candidates:
        if os.path.isfile(os.path.join(d, PARTICLES)):
            return d
    raise ViewError("cannot find %s next to this script, in the current folder (%s) or where "
                    "the run was written (%s)" % (PARTICLES, os.getcwd(), RUN_DIR))


def parse_args():
    ap = argparse.ArgumentParser(prog="view.py", description="Show a grains run in ParaView.")
    ap.add_argument("--png", help="render one frame to this PNG file and exit")
    ap.add_argument("--time", type=float, help="time of that frame, s (default: the last)")
    ap.add_argument("--animation", help="save every frame: .avi, .ogv or .png (a PNG series)")
    ap.add_argument("--fps", type=int, default=50, help="animation frame rate, 1/s (default 50)")
    ap.add_argument("--size", default="1280x720", help="image size WxH (default 1280x720)")
    ap.add_argument("--no-legend", action="store_true", help="no colour bar, axes or time label")
    argv = [a for a in getattr(sys, "argv", [])[1:] if a]
    return ap.parse_args(argv)


def timesteps(source):
    source.UpdatePipelineInformation()
    t = source.TimestepValues
    if t is None:
        return []
    try:
        return [float(x) for x in t]
    except TypeError:  # ParaView gives a bare float for a single time step
        return [float(t)]


def build(view, legend, gui):
    d = run_dir()
    path = os.path.join(d, PARTICLES)
    if PARTICLES_FORMAT == "pvd":
        particles = pv.PVDReader(registrationName="particles", FileName=path)
    else:
        particles = pv.OpenDataFile(path)
        pv.RenameSource("particles", particles)
    times = timesteps(particles)

    disp = pv.Show(particles, view)
    disp.SetRepresentationType("Point Gaussian")
    disp.ShaderPreset = "Sphere"
    # Each splat's radius is the `radius` array itself (not mapped through a transfer function).
    disp.ScaleByArray = 1
    if "SetScaleArray" in disp.ListProperties():
        disp.SetScaleArray = ["POINTS", RADIUS]
    else:
        disp.ScaleArray = ["POINTS", RADIUS]
    disp.UseScaleFunction = 0
    disp.GaussianRadius = 1.0

    pv.ColorBy(disp, ("POINTS", VELOCITY, "Magnitude"))
    lut = pv.GetColorTransferFunction(VELOCITY)
    lut.AutomaticRescaleRangeMode = "Never"
    top = MAX_SPEED if MAX_SPEED > 0 else 1e-9
    lut.RescaleTransferFunction(0.0, top)
    pv.GetOpacityTransferFunction(VELOCITY).RescaleTransferFunction(0.0, top)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "speed"
    bar.ComponentTitle = "(m/s)"
    disp.SetScalarBarVisibility(view, legend)

    if WALLS and os.path.isfile(os.path.join(d, WALLS)):
        walls = pv.PVDReader(registrationName="walls", FileName=os.path.join(d, WALLS))
        wd = pv.Show(walls, view)
        # Back faces culled: a wall is seen only from the particles' side, so the front wall
        # of a box does not veil what is inside.
        wd.SetRepresentationType("Surface")
        pv.ColorBy(wd, None)
        wd.AmbientColor = [0.8, 0.8, 0.85]
        wd.DiffuseColor = [0.8, 0.8, 0.85]
        wd.Opacity = 0.3
        wd.BackfaceRepresentation = "Cull Backface"
        # The walls' outlines as lines: a wall seen edge-on (the floor, looking along -Z)
        # draws no surface at all, but its outline still shows as a line.
        outline = pv.ExtractEdges(registrationName="wall outlines", Input=walls)
        od = pv.Show(outline, view)
        pv.ColorBy(od, None)
        od.AmbientColor = [0.9, 0.9, 0.9]
        od.DiffuseColor = [0.9, 0.9, 0.9]
        od.LineWidth = 2.0

    if legend:
        label = pv.AnnotateTimeFilter(particles, registrationName="time")
        label.Format = "t = {time:.4f} s"
        ld = pv.Show(label, view)
        ld.FontSize = 14
        ld.WindowLocation = "Upper Left Corner"
    view.OrientationAxesVisibility = 1 if legend else 0

    if not gui:
        # The GUI snaps its animation to the data's time steps by itself, and in ParaView 5.11
        # this call never returns when made from a GUI --script.
        scene = pv.GetAnimationScene()
        scene.UpdateAnimationUsingDataTimeSteps()
        scene.PlayMode = "Snap To TimeSteps"
    return particles, times


def frame_camera(view, legend):
    """Parallel projection along -Z (y up) framing every particle of the whole run; with the
    legend, the particles keep to the left 80 % of the width, clear of the colour bar."""
    c = [(BOUNDS[0] + BOUNDS[1]) / 2, (BOUNDS[2] + BOUNDS[3]) / 2, (BOUNDS[4] + BOUNDS[5]) / 2]
    hx = (BOUNDS[1] - BOUNDS[0]) / 2
    hy = (BOUNDS[3] - BOUNDS[2]) / 2
    hz = (BOUNDS[5] - BOUNDS[4]) / 2
    w, h = [int(x) for x in view.ViewSize]
    aspect = float(w) / h if w > 0 and h > 0 else 16.0 / 9.0
    usable = 0.8 if legend else 1.0
    scale = max(hy, hx / (aspect * usable), MAX_RADIUS, 1e-9) * 1.08
    # Half the view's width is scale * aspect; shift so the content's centre sits in the
    # middle of the usable strip.
    c = [c[0] + scale * aspect * (1.0 - usable), c[1], c[2]]
    view.CameraFocalPoint = c
    view.CameraPosition = [c[0], c[1], c[2] + max(10 * hz, 4 * scale)]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = scale
    return c, scale


def go_to(times, t):
    """Show the frame nearest to time t (s); returns its time."""
    scene = pv.GetAnimationScene()
    if not times:
        return None
    best = min(times, key=lambda x: abs(x - t))
    scene.AnimationTime = best
    return best


def main():
    args = parse_args()
    batch = bool(args.png or args.animation)
    try:
        show(args, batch)
    except ViewError as e:
        sys.stderr.write("view.py: %s\n" % e)
        if batch:
            sys.exit(1)  # in the GUI, an exit would close ParaView: the message is enough


def show(args, batch):
    w, h = [int(x) for x in args.size.lower().split("x")]
    view = None if batch else pv.GetActiveView()
    gui = view is not None
    if view is None:
        view = pv.CreateView("RenderView")
        view.ViewSize = [w, h]
    pv.SetActiveView(view)
    legend = not args.no_legend
    particles, times = build(view, legend, gui)
    t_show = times[-1] if times else None
    if args.time is not None:
        t_show = args.time
    elif not batch and times:
        t_show = times[0]
    if gui:
        # The GUI opens at the first frame; setting the animation time from a GUI --script
        # never returns in ParaView 5.11.
        pass
    elif t_show is not None:
        t_show = go_to(times, t_show)
    # paraview.simple.Render() resets the camera on a view's first render: render, then frame.
    pv.Render(view)
    center, scale = frame_camera(view, legend)
    pv.Render(view)
    info = {"particles": PARTICLES, "n_timesteps": len(times),
            "time_first": times[0] if times else None, "time_last": times[-1] if times else None,
            "time": t_show, "color_by": [VELOCITY, "Magnitude"], "lut_range": [0.0, MAX_SPEED],
            "camera_center": center, "parallel_scale": scale, "view_size": [w, h],
            "paraview_version": str(pv.GetParaViewVersion())}
    if args.png:
        pv.SaveScreenshot(args.png, view, ImageResolution=[w, h])
        info["png"] = os.path.abspath(args.png)
    if args.animation:
        pv.SaveAnimation(args.animation, view, ImageResolution=[w, h], FrameRate=args.fps)
        info["animation"] = os.path.abspath(args.animation)
        info["fps"] = args.fps
    if batch:
        print("VIEW_JSON: " + json.dumps(info))
        sys.stdout.flush()
    elif not gui:
        pv.Interact(view)


main()
"##;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::testdata::{temp_dir, write_run};

    /// The synthetic run of `testdata::write_run` with 5 frames: speeds 0.2, 0.5, 0.6, 0.5,
    /// 0.2 m/s (0.2 + 0.1·k·(4 − k)), so the largest is 0.6 at the middle frame; one particle of
    /// radius 0.01 at x = 0.01·k, y = 0.01, z = 0: bounds x −0.01..0.05, y 0..0.02, z −0.01..0.01.
    fn check_summary(s: &RunSummary) {
        assert_eq!(s.n_frames, 5);
        assert!((s.max_speed - 0.6).abs() < 1e-12, "max speed {}", s.max_speed);
        let want_lo = [-0.01, 0.0, -0.01];
        let want_hi = [0.05, 0.02, 0.01];
        for d in 0..3 {
            assert!((s.lo[d] - want_lo[d]).abs() < 1e-12, "lo {:?}", s.lo);
            assert!((s.hi[d] - want_hi[d]).abs() < 1e-12, "hi {:?}", s.hi);
        }
        assert_eq!(s.time_range, [0.0, 0.004]);
        assert_eq!(s.max_radius, 0.01);
    }

    #[test]
    fn script_for_a_vtp_run() {
        let d = temp_dir("pv-vtp");
        write_run(&d, 5, true);
        run(&ParaviewArgs { dir: d.clone() }).unwrap();
        let text = std::fs::read_to_string(d.join("view.py")).unwrap();
        assert!(text.contains("PARTICLES = \"particles.pvd\" "));
        assert!(text.contains("PARTICLES_FORMAT = \"pvd\" "));
        assert!(text.contains("WALLS = \"walls.pvd\" "));
        assert!(text.contains("VELOCITY = \"velocity\" "));
        // The largest speed over all frames, 0.6 m/s, baked in as the colour range top.
        let line = text.lines().find(|l| l.starts_with("MAX_SPEED = ")).unwrap();
        let v: f64 = line["MAX_SPEED = ".len()..].split_whitespace().next().unwrap().parse().unwrap();
        assert!((v - 0.6).abs() < 1e-12, "{line}");
        assert!(text.contains("N_FRAMES = 5\n"));
        // The Point Gaussian settings of the clients README.
        for s in ["\"Point Gaussian\"", "ShaderPreset = \"Sphere\"", "UseScaleFunction = 0", "GaussianRadius = 1.0"] {
            assert!(text.contains(s), "missing {s}");
        }
        assert!(!d.join(".view.py.tmp").exists());
        let run = RunDir::open(&d).unwrap();
        check_summary(&summarize(&run).unwrap());
        let _ = std::fs::remove_dir_all(&d);
    }

    /// Mesh walls need nothing of their own: the walls series is read with a PVDReader and its
    /// polygons (quads or triangles alike) shown as a surface. A run whose walls file holds one
    /// mesh of two triangles gets the same walls block, and that file holds 2 polygons.
    #[test]
    fn mesh_walls_are_shown_as_a_surface() {
        use grains_core::output::vtp::{decode_vtk_xml, write_walls_vtp};
        let d = temp_dir("pv-mesh");
        write_run(&d, 2, true);
        let mesh = grains_core::WallShape::Mesh {
            vertices: vec![[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.1, 0.0, 0.1], [0.0, 0.0, 0.1]],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        for k in 0..2 {
            write_walls_vtp(
                &d.join(format!("walls/walls_{k:04}.vtp")),
                std::slice::from_ref(&mesh),
                [0.0; 3],
                [1.0; 3],
            )
            .unwrap();
        }
        let x = decode_vtk_xml(&std::fs::read(d.join("walls/walls_0000.vtp")).unwrap()).unwrap();
        assert_eq!(x.array("Polys", "offsets").unwrap().values.len(), 2);
        run(&ParaviewArgs { dir: d.clone() }).unwrap();
        let text = std::fs::read_to_string(d.join("view.py")).unwrap();
        assert!(text.contains("WALLS = \"walls.pvd\" "));
        let block = &text[text.find("pv.PVDReader(registrationName=\"walls\"").expect("walls reader")..];
        assert!(block.contains("wd.SetRepresentationType(\"Surface\")"), "walls not shown as a surface");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn script_for_a_legacy_run() {
        let d = temp_dir("pv-legacy");
        write_run(&d, 5, false);
        run(&ParaviewArgs { dir: d.clone() }).unwrap();
        let text = std::fs::read_to_string(d.join("view.py")).unwrap();
        assert!(text.contains("PARTICLES = \"output/ptcl.vtk.series\" "));
        assert!(text.contains("PARTICLES_FORMAT = \"series\" "));
        assert!(text.contains("VELOCITY = \"trans_velocity\" "));
        assert!(text.contains("WALLS = None "));
        let run = RunDir::open(&d).unwrap();
        check_summary(&summarize(&run).unwrap());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn python_literals() {
        assert_eq!(py_f(0.5), "0.5");
        assert_eq!(py_f(1e-5), "1e-5");
        assert_eq!(py_f(f64::NAN), "0.0");
        assert_eq!(py_s("a\"b\\c"), r#""a\"b\\c""#);
    }

    #[test]
    fn missing_folder_is_an_error() {
        let d = temp_dir("pv-missing").join("nope");
        assert!(matches!(run(&ParaviewArgs { dir: d }), Err(PostError::Missing { .. })));
    }
}
