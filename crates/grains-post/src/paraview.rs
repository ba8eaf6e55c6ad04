//! `grains paraview DIR`: write `DIR/view.py`, a ParaView Python script that shows the run the
//! way the tutorial's ParaView steps do (shared/seed/dem-tutorial.txt, "Quantitative and
//! qualitative analyses using ParaView"): the frames with their real times and an animation that
//! snaps to them, Point Gaussian representation, Sphere shader preset, each sphere sized by its
//! `radius`, coloured by a field ([`ColorField`], speed by default) over one fixed range for the
//! whole run (from [`RunDir::survey`]), a colour bar titled with the unit, an axes grid in m, and
//! the walls as translucent surfaces. The tutorial's few particles get its side view along −Z;
//! more than [`crate::field::SMALL_RUN`] particles a three-quarter view with the walls in front
//! left out. With `contacts.pvd` the contact network can be shown as tubes scaled by the normal
//! force. `--png` and `--animation` make it render headless (pvbatch) and exit.
//!
//! The script's text is `paraview_view.py.in`, with `@NAME@` placeholders filled here.

use crate::field::{many_particles, three_quarter_direction, ColorField, RunSurvey, SMALL_RUN};
use crate::frames::{read_pvd, RunDir, SeriesKind, LEGACY_SERIES, PARTICLES_PVD, WALLS_PVD};
use crate::PostError;
use grains_core::output::atomic::write_atomic;
use grains_core::output::vtp::decode_vtk_xml;
use grains_core::WallShape;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The `.pvd` of the contact network, relative to the run folder.
pub const CONTACTS_PVD: &str = "contacts.pvd";

/// Options of the command.
#[derive(Debug, Clone, clap::Args)]
pub struct ParaviewArgs {
    /// The run folder written by `grains run`.
    pub dir: PathBuf,
    /// What view.py colours the particles by when it is given no --color-by (the ParaView GUI's
    /// `--script` passes no options to the script).
    #[arg(long, value_enum, default_value = "speed")]
    pub color_by: ColorField,
    /// Show the contact network (contacts.pvd, written with `[output] contacts = true`) by
    /// default, as tubes scaled by the normal force; view.py --no-contacts hides it again.
    #[arg(long)]
    pub contacts: bool,
}

impl ParaviewArgs {
    /// The defaults for the run folder `dir`: colour by speed, no contact network.
    pub fn new(dir: impl Into<PathBuf>) -> ParaviewArgs {
        ParaviewArgs { dir: dir.into(), color_by: ColorField::Speed, contacts: false }
    }
}

/// The contact network of a run, over all its frames (`contacts.pvd`).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSurvey {
    /// Number of contact frames.
    pub n_frames: usize,
    /// Most contacts in one frame.
    pub max_contacts: usize,
    /// Smallest and largest normal force over all frames, N (> 0 repulsive; `[0, 0]` without
    /// contacts).
    pub normal_force: [f64; 2],
    /// The tubes' scale, N: the median over the frames with contacts of each frame's 99th
    /// percentile of the normal force ([`percentile_99`]; the upper median, entry ⌊n/2⌋ of the
    /// n sorted percentiles); 0 without contacts. The largest force would let a few impacts
    /// (a bed settling) set the scale and leave every other tube hair-thin.
    pub force_scale: f64,
}

/// The 99th percentile of `values`: the value at index ⌊0.99·(n − 1)⌋ once sorted (the largest
/// for fewer than 101 values); `None` when empty. Non-finite values are left out.
pub fn percentile_99(values: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let k = (0.99 * (v.len() - 1) as f64).floor() as usize;
    let (_, x, _) = v.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
    Some(*x)
}

/// Survey the contact network listed in `DIR/contacts.pvd`: `None` when the run wrote none.
pub fn survey_contacts(dir: &Path) -> Result<Option<ContactSurvey>, PostError> {
    let pvd = dir.join(CONTACTS_PVD);
    if !pvd.is_file() {
        return Ok(None);
    }
    let entries = read_pvd(&pvd)?;
    let per = entries
        .par_iter()
        .map(|e| -> Result<(usize, [f64; 2], Option<f64>), PostError> {
            let bytes =
                std::fs::read(&e.path).map_err(|err| PostError::io(format!("reading {}", e.path.display()), err))?;
            let x = decode_vtk_xml(&bytes).map_err(|err| PostError::Format { path: e.path.clone(), what: err.0 })?;
            let f = x.array("CellData", "normal_force").map(|a| a.values.to_f64()).unwrap_or_default();
            let r = f
                .iter()
                .filter(|v| v.is_finite())
                .fold([f64::INFINITY, f64::NEG_INFINITY], |r, &v| [r[0].min(v), r[1].max(v)]);
            Ok((f.len(), r, percentile_99(&f)))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let max_contacts = per.iter().map(|p| p.0).max().unwrap_or(0);
    let r = per.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |r, p| [r[0].min(p.1[0]), r[1].max(p.1[1])]);
    let normal_force = if r[0] <= r[1] { r } else { [0.0, 0.0] };
    let mut p99: Vec<f64> = per.iter().filter_map(|p| p.2).collect();
    p99.sort_by(f64::total_cmp);
    let force_scale = p99.get(p99.len() / 2).copied().unwrap_or(0.0);
    Ok(Some(ContactSurvey { n_frames: entries.len(), max_contacts, normal_force, force_scale }))
}

/// A bounding box: min and max corner, m.
pub type Aabb = ([f64; 3], [f64; 3]);

/// The bounding box (min, max corner, m) of the walls as the walls series draws them: every file
/// `walls.pvd` lists (the container's faces and mesh walls, at each time when walls move);
/// `None` without a walls series or points in it.
pub fn walls_bounds(dir: &Path) -> Result<Option<Aabb>, PostError> {
    let pvd = dir.join(WALLS_PVD);
    if !pvd.is_file() {
        return Ok(None);
    }
    let mut files: Vec<PathBuf> = read_pvd(&pvd)?.into_iter().map(|e| e.path).collect();
    files.sort();
    files.dedup();
    let boxes = files
        .par_iter()
        .map(|p| -> Result<Option<Aabb>, PostError> {
            let bytes = std::fs::read(p).map_err(|err| PostError::io(format!("reading {}", p.display()), err))?;
            let x = decode_vtk_xml(&bytes).map_err(|err| PostError::Format { path: p.clone(), what: err.0 })?;
            let pts = x.array("Points", "Points").map(|a| a.values.to_f64()).unwrap_or_default();
            Ok(bounds_of(pts.chunks_exact(3).map(|c| [c[0], c[1], c[2]])))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(boxes.into_iter().flatten().reduce(union))
}

fn bounds_of(points: impl Iterator<Item = [f64; 3]>) -> Option<Aabb> {
    points.filter(|p| p.iter().all(|x| x.is_finite())).map(|p| (p, p)).reduce(union)
}

fn union(a: Aabb, b: Aabb) -> Aabb {
    ([0, 1, 2].map(|d| a.0[d].min(b.0[d])), [0, 1, 2].map(|d| a.1[d].max(b.1[d])))
}

/// The view `view.py` starts with.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewPlan {
    /// `"side"` (along −Z, y up: the tutorial's) or `"three-quarter"`.
    pub kind: &'static str,
    /// Unit vector from the scene's centre towards the three-quarter camera.
    pub direction: [f64; 3],
    /// Up on the screen: against gravity (y when there is none).
    pub up: [f64; 3],
    /// The plane walls whose particle side faces away from the three-quarter camera (their
    /// normal points away from it): left out of that view. Indices into the scene's walls.
    pub front_walls: Vec<usize>,
}

/// The view for a run of `max_particles` particles at most in a frame, with `walls` and
/// `gravity` (m/s²): the side view for a few particles, else the three-quarter view of
/// [`three_quarter_direction`] with its front walls left out.
pub fn view_plan(max_particles: usize, walls: &[WallShape], gravity: [f64; 3]) -> ViewPlan {
    let g = (gravity[0] * gravity[0] + gravity[1] * gravity[1] + gravity[2] * gravity[2]).sqrt();
    let up = if g.is_finite() && g > 0.0 { gravity.map(|x| -x / g) } else { [0.0, 1.0, 0.0] };
    let direction = three_quarter_direction(up);
    let front_walls = walls
        .iter()
        .enumerate()
        .filter_map(|(k, w)| match w {
            WallShape::Plane { normal, .. } => {
                let n = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
                let facing = (normal[0] * direction[0] + normal[1] * direction[1] + normal[2] * direction[2]) / n;
                (n > 0.0 && facing < -1e-9).then_some(k)
            }
            WallShape::Mesh { .. } => None,
        })
        .collect();
    ViewPlan { kind: if many_particles(max_particles) { "three-quarter" } else { "side" }, direction, up, front_walls }
}

/// The walls to leave out, as the walls files number them (cell array `wall`: the wall's index in
/// the scene). Leave out only the walls in front in every walls file ([`common`] of
/// [`view_plan`]'s front walls at each file's time), so a wall that moves to the back is drawn.
pub fn front_walls_in_files(run: &RunDir, plan: &ViewPlan) -> Result<Vec<usize>, PostError> {
    let pvd = run.dir.join(WALLS_PVD);
    if !pvd.is_file() {
        return Ok(plan.front_walls.clone());
    }
    let mut times: Vec<f64> = read_pvd(&pvd)?.into_iter().map(|e| e.time).collect();
    times.dedup();
    let sets: Vec<Vec<usize>> =
        times.par_iter().map(|&t| view_plan(SMALL_RUN + 1, &run.walls_at(t), run.scene.gravity).front_walls).collect();
    Ok(if sets.is_empty() { plan.front_walls.clone() } else { common(&sets) })
}

/// The numbers in every one of `sets` (sorted).
pub fn common(sets: &[Vec<usize>]) -> Vec<usize> {
    let mut out: Vec<usize> = sets.first().cloned().unwrap_or_default();
    out.retain(|k| sets.iter().all(|s| s.contains(k)));
    out.sort_unstable();
    out.dedup();
    out
}

/// The files the script opens, relative to the run folder.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptInputs {
    /// The particle series: `particles.pvd` or `output/ptcl.vtk.series`.
    pub particles: String,
    /// `"pvd"` or `"series"`.
    pub format: &'static str,
    /// The walls series, when the run has one.
    pub walls: Option<String>,
    /// The contact network series, when the run wrote one.
    pub contacts: Option<String>,
    /// The fields the particle files hold, each with its array there: all of them in `.vtp`
    /// frames; speed, angular speed and radius in legacy `.vtk` frames.
    pub fields: Vec<(ColorField, &'static str)>,
}

/// Which files of `run` the script should open.
pub fn script_inputs(run: &RunDir) -> ScriptInputs {
    let vtp = run.series_kind() == SeriesKind::Vtp;
    let fields = if vtp {
        ColorField::ALL.iter().map(|&f| (f, f.vtk_array().0)).collect()
    } else {
        vec![
            (ColorField::Speed, "trans_velocity"),
            (ColorField::AngularSpeed, "rot_velocity"),
            (ColorField::Radius, "radius"),
        ]
    };
    ScriptInputs {
        particles: if vtp { PARTICLES_PVD.into() } else { LEGACY_SERIES.into() },
        format: if vtp { "pvd" } else { "series" },
        walls: run.dir.join(WALLS_PVD).is_file().then(|| WALLS_PVD.to_string()),
        contacts: run.dir.join(CONTACTS_PVD).is_file().then(|| CONTACTS_PVD.to_string()),
        fields,
    }
}

/// The colour range of `field` in `view.py`: from 0 for a magnitude (speed, angular speed,
/// force: the low end means at rest), else the run's smallest value; to the run's largest
/// ([`RunSurvey::color_range`], never empty).
pub fn field_range(s: &RunSurvey, field: ColorField) -> [f64; 2] {
    let [lo, hi] = s.color_range(field);
    if field.vtk_array().1 {
        [lo.min(0.0), hi]
    } else {
        [lo, hi]
    }
}

/// Everything `view.py` is written from.
#[derive(Debug, Clone)]
pub struct ScriptData<'a> {
    /// The run's survey.
    pub survey: &'a RunSurvey,
    /// The files to open.
    pub inputs: &'a ScriptInputs,
    /// The contact network's survey, when the run wrote one.
    pub contacts: Option<&'a ContactSurvey>,
    /// The walls as drawn: bounding box, m.
    pub walls_bounds: Option<Aabb>,
    /// The starting view.
    pub plan: &'a ViewPlan,
    /// Material names, by index.
    pub materials: Vec<String>,
    /// The default colour field.
    pub color_by: ColorField,
    /// Show the contact network by default.
    pub show_contacts: bool,
    /// Where the run folder is now (the script's last resort if it is run from elsewhere
    /// without `__file__`).
    pub run_dir: &'a Path,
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

fn py_b(b: bool) -> &'static str {
    if b {
        "True"
    } else {
        "False"
    }
}

fn py_list(xs: &[f64]) -> String {
    xs.iter().map(|&x| py_f(x)).collect::<Vec<_>>().join(", ")
}

/// The time label's format: enough decimals to tell two frames apart (`t = 0.123 s` for frames
/// 1 ms apart), 0 to 9.
pub fn time_format(time_range: [f64; 2], n_frames: usize) -> String {
    let spacing = if n_frames > 1 { (time_range[1] - time_range[0]) / (n_frames - 1) as f64 } else { 0.0 };
    let decimals = if spacing.is_finite() && spacing > 0.0 {
        (-spacing.log10() - 1e-9).ceil().clamp(0.0, 9.0) as usize
    } else {
        3
    };
    format!("t = {{time:.{decimals}f}} s")
}

/// The text of `view.py` for `data`.
pub fn view_script(data: &ScriptData) -> String {
    let s = data.survey;
    let inputs = data.inputs;
    let opt = |o: &Option<String>| match o {
        Some(w) => py_s(w),
        None => "None".into(),
    };
    let bounds = py_list(&[s.lo[0], s.hi[0], s.lo[1], s.hi[1], s.lo[2], s.hi[2]]);
    let (flo, fhi) = match data.walls_bounds {
        Some(w) => union((s.lo, s.hi), w),
        None => (s.lo, s.hi),
    };
    let frame_bounds = py_list(&[flo[0], fhi[0], flo[1], fhi[1], flo[2], fhi[2]]);
    let fields = inputs
        .fields
        .iter()
        .map(|&(f, array)| {
            let [lo, hi] = field_range(s, f);
            format!(
                "\n    {}: {{\"array\": {}, \"magnitude\": {}, \"title\": {}, \"range\": [{}, {}], \"integer\": {}}},",
                py_s(f.name()),
                py_s(array),
                py_b(f.vtk_array().1),
                py_s(f.title()),
                py_f(lo),
                py_f(hi),
                py_b(f.is_integer()),
            )
        })
        .collect::<String>();
    let materials = format!("[{}]", data.materials.iter().map(|m| py_s(m)).collect::<Vec<_>>().join(", "));
    let force_max = data.contacts.map_or(0.0, |c| c.force_scale.max(0.0));
    // A tube is at most 0.4 of the largest particle radius thick, and 0.04 of it at no force.
    let r = if s.max_radius > 0.0 { s.max_radius } else { 1e-3 };
    let color_by =
        if inputs.fields.iter().any(|&(f, _)| f == data.color_by) { data.color_by } else { ColorField::Speed };
    TEMPLATE
        .replace("@VERSION@", grains_core::VERSION)
        .replace("@PARTICLES@", &py_s(&inputs.particles))
        .replace("@FORMAT@", &py_s(inputs.format))
        .replace("@WALLS@", &opt(&inputs.walls))
        .replace("@CONTACTS@", &opt(&inputs.contacts))
        .replace("@FIELDS@", &format!("{{{fields}\n}}"))
        .replace("@COLOR_BY@", &py_s(color_by.name()))
        .replace("@MATERIALS@", &materials)
        .replace("@SHOW_CONTACTS@", py_b(data.show_contacts && inputs.contacts.is_some()))
        .replace("@CONTACT_FORCE_MAX@", &py_f(force_max))
        .replace("@TUBE_RADIUS@", &py_list(&[0.04 * r, 0.4 * r]))
        .replace("@BOUNDS@", &bounds)
        .replace("@FRAME_BOUNDS@", &frame_bounds)
        .replace("@VIEW@", &py_s(data.plan.kind))
        .replace("@VIEW_DIRECTION@", &py_list(&data.plan.direction))
        .replace("@VIEW_UP@", &py_list(&data.plan.up))
        .replace("@FRONT_WALLS@", &data.plan.front_walls.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(", "))
        .replace("@MAX_RADIUS@", &py_f(s.max_radius))
        .replace("@N_FRAMES@", &s.n_frames.to_string())
        .replace("@TIME_RANGE@", &py_list(&s.time_range))
        .replace("@TIME_FORMAT@", &py_s(&time_format(s.time_range, s.n_frames)))
        .replace("@RUN_DIR@", &py_s(&data.run_dir.display().to_string()))
}

/// Run the command: write `DIR/view.py` (through a temporary file) and say how to use it.
pub fn run(args: &ParaviewArgs) -> Result<(), PostError> {
    let run = RunDir::open(&args.dir)?;
    let survey = run.survey()?;
    let inputs = script_inputs(&run);
    if args.contacts && inputs.contacts.is_none() {
        return Err(PostError::Usage(format!(
            "--contacts: {} has no {CONTACTS_PVD} (set `contacts = true` in the scene's [output] and run it again)",
            args.dir.display()
        )));
    }
    if !inputs.fields.iter().any(|&(f, _)| f == args.color_by) {
        return Err(PostError::Usage(format!(
            "--color-by {}: the legacy .vtk frames hold only speed, angular-speed and radius",
            args.color_by.name()
        )));
    }
    let contacts = survey_contacts(&run.dir)?;
    let mut plan = view_plan(survey.max_particles, &run.walls(), run.scene.gravity);
    plan.front_walls = front_walls_in_files(&run, &plan)?;
    let abs = std::fs::canonicalize(&args.dir).unwrap_or_else(|_| args.dir.clone());
    let data = ScriptData {
        survey: &survey,
        inputs: &inputs,
        contacts: contacts.as_ref(),
        walls_bounds: walls_bounds(&run.dir)?,
        plan: &plan,
        materials: run.scene.materials.iter().map(|m| m.name.clone()).collect(),
        color_by: args.color_by,
        show_contacts: args.contacts,
        run_dir: &abs,
    };
    let text = view_script(&data);
    let out = args.dir.join("view.py");
    write_atomic(&out, text.as_bytes()).map_err(|e| PostError::io(format!("writing {}", out.display()), e))?;
    let [_, top] = field_range(&survey, args.color_by);
    grains_core::say!(
        "wrote {}: {} frames ({} to {} s) of {}, {} particles, coloured by {} up to {}{}{}, {} view",
        out.display(),
        survey.n_frames,
        grains_core::output::display_seconds(survey.time_range[0]),
        grains_core::output::display_seconds(survey.time_range[1]),
        inputs.particles,
        survey.n_particles_last,
        args.color_by.title(),
        display_number(top),
        if inputs.walls.is_some() { ", walls from walls.pvd" } else { "" },
        match &contacts {
            Some(c) => format!(
                ", contact network from {CONTACTS_PVD} (up to {} contacts, normal force up to {} N, tubes scaled to {} N{})",
                c.max_contacts,
                display_number(c.normal_force[1]),
                display_number(c.force_scale),
                if args.contacts { ", shown" } else { ", shown with --contacts" }
            ),
            None => String::new(),
        },
        plan.kind,
    );
    grains_core::say!("  interactive: paraview --script {}", out.display());
    grains_core::say!("  one picture: xvfb-run -a pvbatch {} --png frame.png [--time T]", out.display());
    grains_core::say!(
        "  animation:   xvfb-run -a pvbatch {} --animation movie.avi (or .ogv, or frames.png)",
        out.display()
    );
    Ok(())
}

/// A number for people: 4 significant digits.
fn display_number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let v: f64 = format!("{x:.3e}").parse().unwrap_or(x);
    format!("{v}")
}

const TEMPLATE: &str = include_str!("paraview_view.py.in");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::testdata::{temp_dir, write_run};
    use grains_core::output::vtp::{encode_contacts_vtp, write_pvd};
    use grains_core::ContactFrame;

    /// The value of the one-line assignment `NAME = value` in the script.
    fn assigned<'a>(text: &'a str, name: &str) -> &'a str {
        let key = format!("{name} = ");
        let line = text.lines().find(|l| l.starts_with(&key)).unwrap_or_else(|| panic!("no {name} in view.py"));
        let v = &line[key.len()..];
        v[..v.find("  #").unwrap_or(v.len())].trim()
    }

    fn floats(list: &str) -> Vec<f64> {
        list.trim_matches(|c| c == '[' || c == ']')
            .split(',')
            .filter(|x| !x.trim().is_empty())
            .map(|x| x.trim().parse().unwrap())
            .collect()
    }

    /// The baked colour range and title of field `name` in FIELDS.
    fn field_entry(text: &str, name: &str) -> Option<([f64; 2], String)> {
        let key = format!("    \"{name}\": {{");
        let line = text.lines().find(|l| l.starts_with(&key))?;
        let r = &line[line.find("\"range\": [").unwrap() + 10..];
        let r = floats(&r[..r.find(']').unwrap()]);
        let t = &line[line.find("\"title\": \"").unwrap() + 10..];
        Some(([r[0], r[1]], t[..t.find('"').unwrap()].to_string()))
    }

    fn write_view(d: &Path) -> String {
        run(&ParaviewArgs::new(d)).unwrap();
        std::fs::read_to_string(d.join("view.py")).unwrap()
    }

    /// The synthetic run of `testdata::write_run` with 5 frames k = 0..4: speeds 0.2 + 0.1·k·(4 − k)
    /// m/s (0.2 … 0.6), angular speed that over r = 0.01 m (20 … 60 rad/s), force 0.0981 N, one
    /// contact, material 0, id 0, radius 0.01 m; one particle at x = 0.01·k, y = 0.01, z = 0:
    /// bounds x −0.01..0.05, y 0..0.02, z −0.01..0.01; times 0.001·k s.
    #[test]
    fn script_for_a_vtp_run_bakes_every_fields_run_range() {
        let d = temp_dir("pv-vtp");
        write_run(&d, 5, true);
        let text = write_view(&d);
        assert_eq!(assigned(&text, "PARTICLES"), "\"particles.pvd\"");
        assert_eq!(assigned(&text, "PARTICLES_FORMAT"), "\"pvd\"");
        assert_eq!(assigned(&text, "WALLS"), "\"walls.pvd\"");
        assert_eq!(assigned(&text, "CONTACTS"), "None");
        assert_eq!(assigned(&text, "COLOR_BY"), "\"speed\"");
        assert_eq!(assigned(&text, "N_FRAMES"), "5");
        // Magnitudes from 0 (at rest) to the run's largest; other fields over their run range,
        // widened when constant ([0, v], or [0, 1] at 0). Tolerance 1e-12 (exact arithmetic).
        let want: [(&str, [f64; 2], &str); 7] = [
            ("speed", [0.0, 0.6], "speed (m/s)"),
            ("angular-speed", [0.0, 60.0], "angular speed (rad/s)"),
            ("contacts", [0.0, 1.0], "contacts"),
            ("force", [0.0, 0.0981], "contact force (N)"),
            ("material", [0.0, 1.0], "material"),
            ("id", [0.0, 1.0], "id"),
            ("radius", [0.0, 0.01], "radius (m)"),
        ];
        for (name, range, title) in want {
            let (r, t) = field_entry(&text, name).unwrap_or_else(|| panic!("no field {name}"));
            assert!(
                (r[0] - range[0]).abs() < 1e-12 && (r[1] - range[1]).abs() < 1e-12,
                "{name}: {r:?}, want {range:?}"
            );
            assert_eq!(t, title);
        }
        let b = floats(assigned(&text, "BOUNDS"));
        for (x, w) in b.iter().zip([-0.01, 0.05, 0.0, 0.02, -0.01, 0.01]) {
            assert!((x - w).abs() < 1e-12, "bounds {b:?}");
        }
        assert_eq!(assigned(&text, "TIME_RANGE"), "[0.0, 0.004]");
        assert_eq!(assigned(&text, "MATERIALS"), "[\"tutorial\"]");
        // One particle: the tutorial's side view; no walls left out.
        assert_eq!(assigned(&text, "VIEW"), "\"side\"");
        assert_eq!(assigned(&text, "FRONT_WALLS"), "[]");
        // The Point Gaussian settings of the clients README.
        for s in ["\"Point Gaussian\"", "ShaderPreset = \"Sphere\"", "UseScaleFunction = 0", "GaussianRadius = 1.0"] {
            assert!(text.contains(s), "missing {s}");
        }
        assert!(!d.join(".view.py.tmp").exists());
        let _ = std::fs::remove_dir_all(&d);
    }

    /// The GUI's animation scene starts in "Sequence" mode with 10 frames: the script must set
    /// "Snap To TimeSteps" in the GUI too, not only in pvbatch (the real GUI check is
    /// scripts/realtools/paraview.sh).
    #[test]
    fn the_animation_snaps_to_the_data_time_steps_in_the_gui_too() {
        let lines: Vec<&str> = TEMPLATE.lines().collect();
        let k = lines.iter().position(|l| l.trim() == "scene.PlayMode = \"Snap To TimeSteps\"").expect("PlayMode");
        let indent = |l: &str| l.len() - l.trim_start().len();
        // Not inside a `if not gui:` block: the nearest less-indented line above is not one.
        let above = lines[..k].iter().rev().find(|l| !l.trim().is_empty() && indent(l) < indent(lines[k])).unwrap();
        let conditional = above.trim_start().starts_with("if ") || above.trim_start().starts_with("else");
        assert!(!conditional, "PlayMode set only under `{}`", above.trim());
    }

    /// Times for people: the time label has as many decimals as tell frames apart, and the
    /// script's messages format times with 12 significant digits (0.3, not 0.30000000000000004).
    #[test]
    fn times_for_people() {
        assert_eq!(time_format([0.0, 0.299], 300), "t = {time:.3f} s");
        assert_eq!(time_format([0.0, 2.0], 21), "t = {time:.1f} s");
        assert_eq!(time_format([0.0, 0.0], 1), "t = {time:.3f} s");
        assert!(TEMPLATE.contains("return \"%.12g\" % t"));
        // Python's "%.12g" of 0.1 + 0.2 is what Rust's display_seconds gives.
        assert_eq!(grains_core::output::display_seconds(0.1 + 0.2), "0.3");
        assert_eq!(display_number(0.30000000000000004), "0.3");
        assert_eq!(display_number(0.123456), "0.1235");
    }

    /// Mesh walls need nothing of their own: the walls series is read with a PVDReader and its
    /// polygons (quads or triangles alike) shown as a surface. A run whose walls file holds one
    /// mesh of two triangles gets the same walls block, and the framing box takes in the mesh
    /// (0.1 m square at y = 0), beyond the particles.
    #[test]
    fn mesh_walls_are_shown_as_a_surface_and_framed() {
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
        assert_eq!(walls_bounds(&d).unwrap(), Some(([0.0; 3], [0.1, 0.0, 0.1])));
        let text = write_view(&d);
        assert_eq!(assigned(&text, "WALLS"), "\"walls.pvd\"");
        let block = &text[text.find("pv.PVDReader(registrationName=\"walls\"").expect("walls reader")..];
        assert!(block.contains("wd.SetRepresentationType(\"Surface\")"), "walls not shown as a surface");
        // Particles x −0.01..0.01, y 0..0.02, z −0.01..0.01 (frames 0, 1: x up to 0.02) and the
        // mesh 0..0.1 in x and z.
        let fb = floats(assigned(&text, "FRAME_BOUNDS"));
        for (x, w) in fb.iter().zip([-0.01, 0.1, 0.0, 0.02, -0.01, 0.1]) {
            assert!((x - w).abs() < 1e-12, "frame bounds {fb:?}");
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn script_for_a_legacy_run() {
        let d = temp_dir("pv-legacy");
        write_run(&d, 5, false);
        let text = write_view(&d);
        assert_eq!(assigned(&text, "PARTICLES"), "\"output/ptcl.vtk.series\"");
        assert_eq!(assigned(&text, "PARTICLES_FORMAT"), "\"series\"");
        assert_eq!(assigned(&text, "WALLS"), "None");
        assert!(text.contains("\"speed\": {\"array\": \"trans_velocity\""));
        assert!(text.contains("\"angular-speed\": {\"array\": \"rot_velocity\""));
        // The legacy files hold no force, contacts, material or id.
        for f in ["force", "contacts", "material", "id"] {
            assert!(field_entry(&text, f).is_none(), "{f} offered for legacy frames");
        }
        let (r, _) = field_entry(&text, "speed").unwrap();
        assert!((r[1] - 0.6).abs() < 1e-12, "{r:?}");
        let mut a = ParaviewArgs::new(&d);
        a.color_by = ColorField::Force;
        assert!(matches!(run(&a), Err(PostError::Usage(_))));
        let _ = std::fs::remove_dir_all(&d);
    }

    /// Frame k holds contacts with normal forces 0.5 + k and −0.2 N and 200 of 1 + k N: the
    /// range over the run is −0.2 .. 5 N; a frame's 99th percentile (entry ⌊0.99·201⌋ = 198 of
    /// the 202 sorted values) is 1 + k N, and their median over the 5 frames, 3 N, is the
    /// tubes' scale baked in.
    #[test]
    fn the_contact_network_is_found_and_its_force_range_baked() {
        let d = temp_dir("pv-contacts");
        write_run(&d, 5, true);
        // --contacts without a network is a usage error.
        let mut a = ParaviewArgs::new(&d);
        a.contacts = true;
        assert!(matches!(run(&a), Err(PostError::Usage(_))));
        std::fs::create_dir_all(d.join("contacts")).unwrap();
        let mut entries = Vec::new();
        for k in 0..5 {
            let mut c = ContactFrame {
                step: 100 * k as u64,
                time: k as f64 * 0.001,
                ids: vec![[0, 1], [1, 2]],
                ends: vec![[[0.0; 3], [0.02, 0.0, 0.0]], [[0.02, 0.0, 0.0], [0.04, 0.0, 0.0]]],
                normal_force: vec![0.5 + k as f64, -0.2],
                tangential_force: vec![0.1, 0.0],
                force: vec![[-(0.5 + k as f64), 0.0, 0.0], [0.2, 0.0, 0.0]],
                overlap: vec![1e-4, -1e-5],
                sliding: vec![0, 1],
            };
            for m in 0..200u64 {
                c.ids.push([10 + m, 11 + m]);
                c.ends.push([[0.0; 3], [0.0, 0.02, 0.0]]);
                c.normal_force.push(1.0 + k as f64);
                c.tangential_force.push(0.0);
                c.force.push([0.0, -(1.0 + k as f64), 0.0]);
                c.overlap.push(1e-4);
                c.sliding.push(0);
            }
            let mut buf = Vec::new();
            encode_contacts_vtp(&c, k % 2 == 1, &mut buf);
            let p = format!("contacts/contacts_{k:04}.vtp");
            std::fs::write(d.join(&p), buf).unwrap();
            entries.push((c.time, p));
        }
        write_pvd(&d.join(CONTACTS_PVD), &entries).unwrap();
        let s = survey_contacts(&d).unwrap().unwrap();
        assert_eq!((s.n_frames, s.max_contacts), (5, 202));
        assert!((s.normal_force[0] + 0.2).abs() < 1e-12 && (s.normal_force[1] - 5.0).abs() < 1e-12, "{s:?}");
        assert_eq!(s.force_scale, 3.0);
        let text = write_view(&d);
        assert_eq!(assigned(&text, "CONTACTS"), "\"contacts.pvd\"");
        assert_eq!(assigned(&text, "SHOW_CONTACTS"), "False");
        assert_eq!(assigned(&text, "CONTACT_FORCE_MAX"), "3.0");
        // Tubes from 0.04 to 0.4 of the largest particle radius (0.01 m).
        let tr = floats(assigned(&text, "TUBE_RADIUS"));
        assert!((tr[0] - 4e-4).abs() < 1e-15 && (tr[1] - 4e-3).abs() < 1e-15, "{tr:?}");
        run(&a).unwrap();
        let text = std::fs::read_to_string(d.join("view.py")).unwrap();
        assert_eq!(assigned(&text, "SHOW_CONTACTS"), "True");
        // The tubes take their radius from the normal force (Tube filter, By Absolute Scalar).
        for s in ["pv.Tube(", "VaryRadius = \"By Absolute Scalar\"", "normal_force"] {
            assert!(text.contains(s), "missing {s}");
        }
        assert!(survey_contacts(&temp_dir("pv-nocontacts")).unwrap().is_none());
        let _ = std::fs::remove_dir_all(&d);
    }

    /// The box of scripts/realtools/paraview.sh: planes with normals +y (floor), −y (lid), +x,
    /// −x, +z, −z, gravity −y. The three-quarter camera looks from +x, +y, +z (30° up, 35° from
    /// +z towards +x), so the lid, the right wall (−x) and the front wall (−z) turn their
    /// particle side away from it: left out. With z up (the drum's gravity −z) the camera is on
    /// the −y side: the walls with normals −x, +y and −z are the front ones. Meshes are never
    /// left out (their back faces are culled triangle by triangle).
    #[test]
    fn many_particles_get_the_three_quarter_view_without_the_front_walls() {
        let plane = |n: [f64; 3]| WallShape::Plane { point: [0.0; 3], normal: n };
        let normals =
            [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
        let walls: Vec<WallShape> = normals.iter().map(|&n| plane(n)).collect();
        let p = view_plan(1000, &walls, [0.0, -9.81, 0.0]);
        assert_eq!(p.kind, "three-quarter");
        assert_eq!(p.front_walls, vec![1, 3, 5]);
        assert_eq!(p.up, [0.0, 1.0, 0.0]);
        let (el, az) = (30f64.to_radians(), 35f64.to_radians());
        let want = [el.cos() * az.sin(), el.sin(), el.cos() * az.cos()];
        for (a, b) in p.direction.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{:?}", p.direction);
        }
        // The tutorial: one particle, side view; its floor is edge-on to the camera, not in front.
        let t = view_plan(1, &walls[..1], [0.0, -9.81, 0.0]);
        assert_eq!(t.kind, "side");
        assert!(t.front_walls.is_empty());
        let normals_z =
            [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
        let mut walls_z: Vec<WallShape> = normals_z.iter().map(|&n| plane(n)).collect();
        walls_z.push(WallShape::Mesh { vertices: vec![[0.0; 3]; 3], triangles: vec![[0, 1, 2]] });
        let z = view_plan(11, &walls_z, [0.0, 0.0, -9.81]);
        assert_eq!(z.front_walls, vec![1, 2, 5]);
        assert_eq!(z.up, [0.0, 0.0, 1.0]);
        // No gravity: y up.
        assert_eq!(view_plan(11, &[], [0.0; 3]).up, [0.0, 1.0, 0.0]);
    }

    /// The script sets the axes grid with titles in m over the framing box.
    #[test]
    fn axes_grid_in_metres() {
        for s in [
            "grid.ShowGrid = 1",
            "grid.XTitle = \"x (m)\"",
            "grid.YTitle = \"y (m)\"",
            "grid.ZTitle = \"z (m)\"",
            "grid.CustomBounds = FRAME_BOUNDS",
        ] {
            assert!(TEMPLATE.contains(s), "missing {s}");
        }
    }

    /// A walls file numbers the walls present at its time: with the hopper's plug (wall 5 of 7)
    /// gone at 0.4 s, the catch plane becomes number 5. Only numbers in front in every file
    /// are left out.
    #[test]
    fn front_walls_common_to_every_walls_file() {
        assert_eq!(common(&[vec![1, 2, 6], vec![1, 2, 5]]), vec![1, 2]);
        assert_eq!(common(&[vec![3, 1]]), vec![1, 3]);
        assert!(common(&[]).is_empty());
        // The synthetic tutorial run's walls files all hold the floor, never in front.
        let d = temp_dir("pv-front");
        write_run(&d, 3, true);
        let run = RunDir::open(&d).unwrap();
        let plan = view_plan(1000, &run.walls(), run.scene.gravity);
        assert_eq!(front_walls_in_files(&run, &plan).unwrap(), Vec::<usize>::new());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn the_99th_percentile() {
        assert_eq!(percentile_99(&[]), None);
        assert_eq!(percentile_99(&[3.0, 1.0, 2.0]), Some(2.0)); // index ⌊0.99·2⌋ = 1
        let v: Vec<f64> = (0..=1000).rev().map(|k| k as f64).collect();
        assert_eq!(percentile_99(&v), Some(990.0)); // index 990 of 0..=1000
        assert_eq!(percentile_99(&[f64::NAN, 5.0]), Some(5.0));
    }

    #[test]
    fn python_literals() {
        assert_eq!(py_f(0.5), "0.5");
        assert_eq!(py_f(1e-5), "1e-5");
        assert_eq!(py_f(f64::NAN), "0.0");
        assert_eq!(py_s("a\"b\\c"), r#""a\"b\\c""#);
        assert_eq!(py_list(&[1.0, 0.25]), "1.0, 0.25");
    }

    #[test]
    fn missing_folder_is_an_error() {
        let d = temp_dir("pv-missing").join("nope");
        assert!(matches!(run(&ParaviewArgs::new(d)), Err(PostError::Missing { .. })));
    }
}
