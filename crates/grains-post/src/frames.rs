//! Reading a run folder: the scene copy and the frame series, from `particles.pvd` (binary
//! `.vtp` frames) or, when a run wrote no `.vtp`, from `output/ptcl.vtk.series` (legacy ASCII
//! `.vtk` frames, which hold only position, velocity, angular velocity and radius).

use crate::PostError;
use grains_core::output::vtp::{decode_particles_vtp, xml_tags};
use grains_core::{Frame, Scene, WallShape};
use std::path::{Path, PathBuf};

/// One frame listed in the run folder.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameEntry {
    /// Simulation time, s.
    pub time: f64,
    /// The frame file.
    pub path: PathBuf,
}

/// Which series a run folder's frames come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// `particles.pvd` listing binary `.vtp` frames.
    Vtp,
    /// `output/ptcl.vtk.series` listing legacy ASCII `.vtk` frames.
    LegacyVtk,
}

/// A run folder written by `grains run`.
#[derive(Debug, Clone)]
pub struct RunDir {
    /// The folder.
    pub dir: PathBuf,
    /// The scene, read from `DIR/scene.toml`.
    pub scene: Scene,
    /// Frames in time order.
    pub frames: Vec<FrameEntry>,
}

/// The `.pvd` of the particle frames, relative to the run folder.
pub const PARTICLES_PVD: &str = "particles.pvd";
/// The `.pvd` of the wall quads, relative to the run folder.
pub const WALLS_PVD: &str = "walls.pvd";
/// The legacy series file, relative to the run folder.
pub const LEGACY_SERIES: &str = "output/ptcl.vtk.series";

impl RunDir {
    /// Open a run folder: read `scene.toml` and list the frames (from `particles.pvd`, else
    /// `output/ptcl.vtk.series`).
    pub fn open(dir: &Path) -> Result<RunDir, PostError> {
        if !dir.is_dir() {
            return Err(PostError::Missing { path: dir.to_path_buf(), what: "no such run folder".into() });
        }
        let scene_path = dir.join("scene.toml");
        if !scene_path.is_file() {
            return Err(PostError::Missing { path: scene_path, what: "the run folder has no scene.toml".into() });
        }
        let scene = Scene::load_run_copy(&scene_path)?;
        let pvd = dir.join(PARTICLES_PVD);
        let series = dir.join(LEGACY_SERIES);
        let frames = if pvd.is_file() {
            read_pvd(&pvd)?
        } else if series.is_file() {
            read_series(&series)?
        } else {
            return Err(PostError::Missing {
                path: dir.to_path_buf(),
                what: format!("no frames: neither {PARTICLES_PVD} nor {LEGACY_SERIES} is there"),
            });
        };
        let list = if pvd.is_file() { pvd } else { series };
        if frames.is_empty() {
            return Err(PostError::Missing { path: list, what: "the series lists no frames".into() });
        }
        Ok(RunDir { dir: dir.to_path_buf(), scene, frames })
    }

    /// Read frame `i` (index into [`RunDir::frames`]). A legacy `.vtk` frame has the identity
    /// orientation, zero force and contacts, material 0 and ids 0, 1, …; its step is
    /// time / time step, rounded.
    pub fn read_frame(&self, i: usize) -> Result<Frame, PostError> {
        let entry = self.frames.get(i).ok_or_else(|| {
            PostError::Usage(format!(
                "frame {i} does not exist: {} has {} frames (0 to {})",
                self.dir.display(),
                self.frames.len(),
                self.frames.len().saturating_sub(1)
            ))
        })?;
        let mut f = read_frame_file(&entry.path)?;
        if self.series_kind() == SeriesKind::LegacyVtk || !has_time(&f) {
            f.time = entry.time;
            f.step = (entry.time / self.scene.time_step).round().max(0.0) as u64;
        }
        Ok(f)
    }

    /// Which series the frames come from (by the first frame's extension).
    pub fn series_kind(&self) -> SeriesKind {
        match self.frames.first().and_then(|e| e.path.extension()).and_then(|e| e.to_str()) {
            Some("vtk") => SeriesKind::LegacyVtk,
            _ => SeriesKind::Vtp,
        }
    }

    /// The walls of the scene at the start of the run (t = 0 s).
    pub fn walls(&self) -> Vec<WallShape> {
        self.scene.wall_shapes()
    }

    /// The walls of the scene at simulation time `time` (s): planes as planes, finite walls as
    /// their triangles where they are then (m).
    pub fn walls_at(&self, time: f64) -> Vec<WallShape> {
        self.scene.wall_shapes_at(time)
    }

    /// Whether any wall moves, so that [`RunDir::walls_at`] differs from frame to frame.
    pub fn walls_move(&self) -> bool {
        self.scene.walls_move()
    }
}

/// A `.vtp` without `TimeValue`/`step` field data decodes with time 0 and step 0.
fn has_time(f: &Frame) -> bool {
    f.time != 0.0 || f.step != 0
}

/// Read one frame file: `.vtp` (our binary format) or legacy ASCII `.vtk`, by extension.
pub fn read_frame_file(path: &Path) -> Result<Frame, PostError> {
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => PostError::Missing {
            path: path.to_path_buf(),
            what: "the frame file listed in the series is missing".into(),
        },
        _ => PostError::io(format!("reading {}", path.display()), e),
    })?;
    let legacy = path.extension().and_then(|e| e.to_str()) == Some("vtk");
    let r = if legacy { parse_legacy_vtk(&bytes) } else { decode_particles_vtp(&bytes).map_err(|e| e.0) };
    r.map_err(|what| PostError::Format { path: path.to_path_buf(), what })
}

/// The (time, file) entries of a `.pvd` collection, files resolved against its folder, sorted
/// by time.
pub fn read_pvd(pvd: &Path) -> Result<Vec<FrameEntry>, PostError> {
    let text = std::fs::read_to_string(pvd).map_err(|e| PostError::io(format!("reading {}", pvd.display()), e))?;
    let fmt = |what: String| PostError::Format { path: pvd.to_path_buf(), what };
    let tags = xml_tags(&text).map_err(|e| fmt(e.0))?;
    match tags.iter().find(|t| t.name == "VTKFile") {
        Some(t) if t.attr("type") == Some("Collection") => {}
        Some(t) => return Err(fmt(format!("a VTK `{}` file, not a Collection (.pvd)", t.attr("type").unwrap_or("?")))),
        None => return Err(fmt("not a ParaView collection: no <VTKFile type=\"Collection\">".into())),
    }
    let base = pvd.parent().unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for (k, t) in tags.iter().filter(|t| t.name == "DataSet" && !t.closing).enumerate() {
        let file = t.attr("file").ok_or_else(|| fmt(format!("DataSet {k} has no file attribute")))?;
        let time = match t.attr("timestep") {
            None => k as f64,
            Some(s) => s
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| fmt(format!("DataSet {k} ({file}): timestep `{s}` is not a number")))?,
        };
        out.push(FrameEntry { time, path: base.join(file) });
    }
    out.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(out)
}

/// The entries of a ParaView `.series` file (JSON: `{"files": [{"name", "time"}]}`), files
/// resolved against its folder, sorted by time.
pub fn read_series(series: &Path) -> Result<Vec<FrameEntry>, PostError> {
    let text =
        std::fs::read_to_string(series).map_err(|e| PostError::io(format!("reading {}", series.display()), e))?;
    let fmt = |what: String| PostError::Format { path: series.to_path_buf(), what };
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| fmt(format!("not valid JSON: {e}")))?;
    let files = v.get("files").and_then(|f| f.as_array()).ok_or_else(|| {
        fmt("no \"files\" list (expected {\"file-series-version\": \"1.0\", \"files\": [...]})".into())
    })?;
    let base = series.parent().unwrap_or(Path::new("."));
    let mut out = Vec::with_capacity(files.len());
    for (k, f) in files.iter().enumerate() {
        let name =
            f.get("name").and_then(|n| n.as_str()).ok_or_else(|| fmt(format!("entry {k} has no \"name\" string")))?;
        let time = match f.get("time") {
            None => k as f64,
            Some(t) => t
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| fmt(format!("entry {k} ({name}): \"time\" is not a number")))?,
        };
        out.push(FrameEntry { time, path: base.join(name) });
    }
    out.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(out)
}

/// Parse a legacy ASCII VTK PolyData particle file as written to `output/` (formats.md,
/// "output/ptcl_NNNN.vtk"): `POINTS`, optional `VERTICES`, and point data `VECTORS
/// trans_velocity`, `VECTORS rot_velocity`, `SCALARS radius` (other arrays are skipped; a
/// scalar `id` is used when present). Time and step are left 0 for the caller to set.
pub fn parse_legacy_vtk(bytes: &[u8]) -> Result<Frame, String> {
    let text =
        std::str::from_utf8(bytes).map_err(|_| "not a text file: a binary legacy .vtk is not supported".to_string())?;
    let mut lines = text.lines();
    let magic = lines.next().unwrap_or("");
    if !magic.starts_with("# vtk DataFile Version") {
        return Err("not a legacy VTK file: the first line is not `# vtk DataFile Version …`".into());
    }
    let _title = lines.next().ok_or("the file ends after its first line")?;
    match lines.next().map(str::trim) {
        Some(f) if f.eq_ignore_ascii_case("ASCII") => {}
        Some(f) if f.eq_ignore_ascii_case("BINARY") => return Err("binary legacy .vtk files are not supported".into()),
        other => return Err(format!("third line `{}` is neither ASCII nor BINARY", other.unwrap_or(""))),
    }
    let mut tok = lines.flat_map(str::split_whitespace).peekable();
    let expect_kw = |tok: &mut dyn Iterator<Item = &str>, kw: &str| -> Result<(), String> {
        match tok.next() {
            Some(t) if t.eq_ignore_ascii_case(kw) => Ok(()),
            Some(t) => Err(format!("expected `{kw}`, found `{t}`")),
            None => Err(format!("the file ends where `{kw}` is expected")),
        }
    };
    expect_kw(&mut tok, "DATASET")?;
    match tok.next() {
        Some(t) if t.eq_ignore_ascii_case("POLYDATA") => {}
        Some(t) => return Err(format!("dataset `{t}` is not POLYDATA")),
        None => return Err("the file ends after DATASET".into()),
    }
    let count = |t: Option<&str>, what: &str| -> Result<usize, String> {
        t.and_then(|s| s.parse().ok()).ok_or_else(|| format!("{what}: expected a count"))
    };
    let num = |tok: &mut dyn Iterator<Item = &str>, what: &str| -> Result<f64, String> {
        match tok.next() {
            Some(s) => s.parse::<f64>().map_err(|_| format!("{what}: `{s}` is not a number")),
            None => Err(format!("the file ends inside {what}")),
        }
    };
    let mut f = Frame::default();
    let mut n_data: Option<usize> = None;
    let mut have_id = false;
    let mut have_radius = false;
    while let Some(kw) = tok.next() {
        match kw.to_ascii_uppercase().as_str() {
            "POINTS" => {
                let n = count(tok.next(), "POINTS")?;
                let _ty = tok.next();
                // Capacity bounded by the text: each value takes at least two bytes.
                f.position.reserve(n.min(bytes.len() / 6));
                for _ in 0..n {
                    let p = [num(&mut tok, "POINTS")?, num(&mut tok, "POINTS")?, num(&mut tok, "POINTS")?];
                    f.position.push(p);
                }
            }
            "VERTICES" | "LINES" | "POLYGONS" | "TRIANGLE_STRIPS" => {
                let _cells = count(tok.next(), kw)?;
                let size = count(tok.next(), kw)?;
                for _ in 0..size {
                    num(&mut tok, kw)?;
                }
            }
            "POINT_DATA" => {
                let n = count(tok.next(), "POINT_DATA")?;
                if n != f.position.len() {
                    return Err(format!("POINT_DATA {n} does not match POINTS {}", f.position.len()));
                }
                n_data = Some(n);
            }
            "CELL_DATA" => return Err("CELL_DATA is not expected in a particle file".into()),
            "VECTORS" | "NORMALS" => {
                let n = n_data.ok_or_else(|| format!("{kw} before POINT_DATA"))?;
                let name = tok.next().ok_or("the file ends after VECTORS")?.to_string();
                let _ty = tok.next();
                let what = format!("VECTORS {name}");
                let mut v = Vec::with_capacity(n);
                for _ in 0..n {
                    v.push([num(&mut tok, &what)?, num(&mut tok, &what)?, num(&mut tok, &what)?]);
                }
                match name.as_str() {
                    "trans_velocity" | "velocity" => f.velocity = v,
                    "rot_velocity" | "angular_velocity" => f.angular_velocity = v,
                    "force" => f.force = v,
                    _ => {}
                }
            }
            "SCALARS" => {
                let n = n_data.ok_or("SCALARS before POINT_DATA")?;
                let name = tok.next().ok_or("the file ends after SCALARS")?.to_string();
                let _ty = tok.next();
                // Optional component count, then an optional LOOKUP_TABLE line.
                let mut comps = 1usize;
                if let Some(c) = tok.peek().and_then(|s| s.parse::<usize>().ok()) {
                    comps = c.max(1);
                    tok.next();
                }
                if tok.peek().is_some_and(|s| s.eq_ignore_ascii_case("LOOKUP_TABLE")) {
                    tok.next();
                    tok.next();
                }
                let what = format!("SCALARS {name}");
                let mut v = Vec::with_capacity(n);
                for _ in 0..n {
                    let x = num(&mut tok, &what)?;
                    for _ in 1..comps {
                        num(&mut tok, &what)?;
                    }
                    v.push(x);
                }
                match name.as_str() {
                    "radius" => {
                        f.radius = v;
                        have_radius = true;
                    }
                    "id" => {
                        f.id = v.iter().map(|&x| x.max(0.0) as u64).collect();
                        have_id = true;
                    }
                    "material" => f.material = v.iter().map(|&x| x.max(0.0) as u32).collect(),
                    "n_contacts" => f.n_contacts = v.iter().map(|&x| x.max(0.0) as u32).collect(),
                    _ => {}
                }
            }
            "FIELD" => return Err("FIELD data is not supported in a particle file".into()),
            other => return Err(format!("unexpected keyword `{other}`")),
        }
    }
    let n = f.position.len();
    if !have_radius {
        return Err("no `SCALARS radius` section: not a grains particle file".into());
    }
    if !have_id {
        f.id = (0..n as u64).collect();
    }
    let fill3 = |v: &mut Vec<[f64; 3]>| {
        if v.is_empty() {
            *v = vec![[0.0; 3]; n];
        }
    };
    fill3(&mut f.velocity);
    fill3(&mut f.angular_velocity);
    fill3(&mut f.force);
    f.orientation = vec![[1.0, 0.0, 0.0, 0.0]; n];
    if f.n_contacts.is_empty() {
        f.n_contacts = vec![0; n];
    }
    if f.material.is_empty() {
        f.material = vec![0; n];
    }
    Ok(f)
}

/// Test helpers: a synthetic run folder written with the engine's own writers.
#[cfg(test)]
pub(crate) mod testdata {
    use grains_core::output::vtp::{write_particles_vtp, write_pvd, write_walls_vtp};
    use grains_core::Frame;
    use std::path::{Path, PathBuf};

    /// A fresh empty folder under the system temp folder.
    pub fn temp_dir(tag: &str) -> PathBuf {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static N: AtomicUsize = AtomicUsize::new(0);
        let d = std::env::temp_dir().join(format!(
            "grains-post-{tag}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Frame `k` of the synthetic tutorial-like run: one particle of radius 0.01 m at
    /// x = 0.01·k m, speed 0.2 + 0.1·k·(4 − k) m/s along x (largest, 0.6, at k = 2), time k·0.001 s.
    pub fn frame(k: usize) -> Frame {
        let v = 0.2 + 0.1 * (k as f64) * (4.0 - k as f64);
        Frame {
            step: 100 * k as u64,
            time: k as f64 * 0.001,
            id: vec![0],
            radius: vec![0.01],
            position: vec![[0.01 * k as f64, 0.01, 0.0]],
            velocity: vec![[v, 0.0, 0.0]],
            angular_velocity: vec![[0.0, 0.0, -v / 0.01]],
            orientation: vec![[1.0, 0.0, 0.0, 0.0]],
            force: vec![[0.0, 0.0981, 0.0]],
            n_contacts: vec![1],
            material: vec![0],
        }
    }

    /// A legacy ASCII frame in the layout of formats.md.
    pub fn legacy_text(f: &Frame) -> String {
        let n = f.len();
        let mut s = format!("# vtk DataFile Version 3.0\ngrains test\nASCII\nDATASET POLYDATA\nPOINTS {n} float\n");
        for p in &f.position {
            s += &format!("{} {} {}\n", p[0], p[1], p[2]);
        }
        s += &format!("VERTICES {n} {}\n", 2 * n);
        for i in 0..n {
            s += &format!("1 {i}\n");
        }
        s += &format!("POINT_DATA {n}\nVECTORS trans_velocity float\n");
        for p in &f.velocity {
            s += &format!("{} {} {}\n", p[0], p[1], p[2]);
        }
        s += "VECTORS rot_velocity float\n";
        for p in &f.angular_velocity {
            s += &format!("{} {} {}\n", p[0], p[1], p[2]);
        }
        s += "SCALARS radius float 1\nLOOKUP_TABLE default\n";
        for r in &f.radius {
            s += &format!("{r}\n");
        }
        s
    }

    /// Write a run folder with `n` frames (the tutorial scene, a floor wall): `.vtp` + `.pvd`
    /// when `vtp`, and always the legacy `.vtk` series.
    pub fn write_run(dir: &Path, n: usize, vtp: bool) {
        std::fs::write(dir.join("scene.toml"), grains_core::scene::TUTORIAL_TOML).unwrap();
        std::fs::create_dir_all(dir.join("output")).unwrap();
        let mut series = Vec::new();
        let (mut pe, mut we) = (Vec::new(), Vec::new());
        if vtp {
            std::fs::create_dir_all(dir.join("particles")).unwrap();
            std::fs::create_dir_all(dir.join("walls")).unwrap();
        }
        let walls = vec![grains_core::WallShape::Plane { point: [0.0; 3], normal: [0.0, 1.0, 0.0] }];
        for k in 0..n {
            let f = frame(k);
            let name = format!("ptcl_{k:04}.vtk");
            std::fs::write(dir.join("output").join(&name), legacy_text(&f)).unwrap();
            series.push(format!("{{\"name\": \"{name}\", \"time\": {}}}", f.time));
            if vtp {
                let p = format!("particles/particles_{k:04}.vtp");
                write_particles_vtp(&dir.join(&p), &f, k % 2 == 1).unwrap();
                pe.push((f.time, p));
                let w = format!("walls/walls_{k:04}.vtp");
                write_walls_vtp(&dir.join(&w), &walls, [-0.01, 0.0, -0.01], [0.01 * k as f64 + 0.01, 0.02, 0.01])
                    .unwrap();
                we.push((f.time, w));
            }
        }
        let json = format!("{{\"file-series-version\": \"1.0\", \"files\": [{}]}}", series.join(", "));
        std::fs::write(dir.join("output/ptcl.vtk.series"), json).unwrap();
        if vtp {
            write_pvd(&dir.join("particles.pvd"), &pe).unwrap();
            write_pvd(&dir.join("walls.pvd"), &we).unwrap();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::testdata::*;
    use super::*;

    #[test]
    fn opens_a_vtp_run_and_reads_frames_exactly() {
        let d = temp_dir("vtp");
        write_run(&d, 4, true);
        let run = RunDir::open(&d).unwrap();
        assert_eq!(run.series_kind(), SeriesKind::Vtp);
        assert_eq!(run.frames.len(), 4);
        for k in 0..4 {
            // Times as written: k × 0.001 s, the pvd's shortest round-trip text parsed back.
            assert_eq!(run.frames[k].time, k as f64 * 0.001);
            assert_eq!(run.frames[k].path, d.join(format!("particles/particles_{k:04}.vtp")));
            // Odd frames are compressed, even ones raw: both give the written frame back.
            assert_eq!(run.read_frame(k).unwrap(), frame(k));
        }
        assert_eq!(run.walls().len(), 1);
        // The tutorial's one wall, the fixed floor y = 0 with normal +y (examples/tutorial.toml),
        // is the same at every time.
        let floor = WallShape::Plane { point: [0.0; 3], normal: [0.0, 1.0, 0.0] };
        assert!(!run.walls_move());
        for t in [0.0, 0.0015, 2.0] {
            assert_eq!(run.walls_at(t), vec![floor.clone()], "walls at t = {t} s");
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn falls_back_to_the_legacy_series() {
        let d = temp_dir("legacy");
        write_run(&d, 3, false);
        let run = RunDir::open(&d).unwrap();
        assert_eq!(run.series_kind(), SeriesKind::LegacyVtk);
        assert_eq!(run.frames.len(), 3);
        let f = run.read_frame(2).unwrap();
        let want = frame(2);
        assert_eq!(f.time, 0.002);
        // step = time / Δt = 0.002 / 1e-5 = 200.
        assert_eq!(f.step, 200);
        assert_eq!(f.position, want.position);
        assert_eq!(f.velocity, want.velocity);
        assert_eq!(f.angular_velocity, want.angular_velocity);
        assert_eq!(f.radius, vec![0.01]);
        assert_eq!(f.id, vec![0]);
        assert_eq!(f.orientation, vec![[1.0, 0.0, 0.0, 0.0]]);
        assert_eq!(f.force, vec![[0.0; 3]]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn legacy_parser_reads_the_spec_layout() {
        // The layout of formats.md, typed by hand (no VERTICES section, as the tutorial writes).
        let text = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0.01 0\n1.5 2 -3\n\
                    POINT_DATA 2\nVECTORS trans_velocity float\n0.5 0 0\n0 -1 0\nVECTORS rot_velocity float\n\
                    0 0 -50\n1 2 3\nSCALARS radius float 1\nLOOKUP_TABLE default\n0.01\n0.02\n";
        let f = parse_legacy_vtk(text.as_bytes()).unwrap();
        assert_eq!(f.position, vec![[0.0, 0.01, 0.0], [1.5, 2.0, -3.0]]);
        assert_eq!(f.velocity, vec![[0.5, 0.0, 0.0], [0.0, -1.0, 0.0]]);
        assert_eq!(f.angular_velocity, vec![[0.0, 0.0, -50.0], [1.0, 2.0, 3.0]]);
        assert_eq!(f.radius, vec![0.01, 0.02]);
        assert_eq!(f.id, vec![0, 1]);
        assert!(
            parse_legacy_vtk(b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0").is_err()
        );
        assert!(parse_legacy_vtk(b"hello").is_err());
    }

    #[test]
    fn errors_name_the_problem() {
        let d = temp_dir("errors");
        // No scene.toml.
        match RunDir::open(&d) {
            Err(PostError::Missing { path, .. }) => assert_eq!(path, d.join("scene.toml")),
            other => panic!("expected Missing, got {other:?}"),
        }
        // A scene but no series.
        std::fs::write(d.join("scene.toml"), grains_core::scene::TUTORIAL_TOML).unwrap();
        assert!(matches!(RunDir::open(&d), Err(PostError::Missing { .. })));
        // A damaged frame: a Format error naming the file; an index out of range: Usage.
        write_run(&d, 2, true);
        std::fs::write(d.join("particles/particles_0001.vtp"), b"<?xml version=\"1.0\"?><VTKFile type=\"PolyData\">")
            .unwrap();
        let run = RunDir::open(&d).unwrap();
        match run.read_frame(1) {
            Err(PostError::Format { path, .. }) => assert_eq!(path, d.join("particles/particles_0001.vtp")),
            other => panic!("expected Format, got {other:?}"),
        }
        assert!(matches!(run.read_frame(2), Err(PostError::Usage(_))));
        std::fs::remove_file(d.join("particles/particles_0000.vtp")).unwrap();
        assert!(matches!(run.read_frame(0), Err(PostError::Missing { .. })));
        // A pvd that is not a collection.
        std::fs::write(d.join("particles.pvd"), "<VTKFile type=\"PolyData\"></VTKFile>").unwrap();
        assert!(matches!(RunDir::open(&d), Err(PostError::Format { .. })));
        let _ = std::fs::remove_dir_all(&d);
    }
}
