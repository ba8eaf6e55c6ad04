//! Scene files (TOML): what a user writes, checked into a [`Scene`] the engine can run.
//!
//! Every key is documented in [`SCENE_HELP`] (printed by `grains help scene`) with its unit.
//! Errors name the file, the line, the key, what is wrong and what is allowed.

use serde::Deserialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// The tutorial's one-particle case, compiled in (`grains run` with no scene file runs it).
pub const TUTORIAL_TOML: &str = include_str!("../../../examples/tutorial.toml");

/// Reference text for every scene key, with units; `grains help scene` prints it.
pub const SCENE_HELP: &str = include_str!("scene_help.txt");

/// A scene file that could not be read or is not a valid scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// The scene file as the user named it (or `<built-in tutorial>`).
    pub file: String,
    /// 1-based line of the offending key or value, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// Dotted key path, e.g. `material[0].density`.
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        if self.key.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": key `{}`: {}", self.key, self.message)
        }
    }
}

impl std::error::Error for SceneError {}

// ---------------------------------------------------------------------------------------------
// The file as written (serde).

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    simulation: SimulationSpec,
    #[serde(default, rename = "material")]
    materials: Vec<MaterialSpec>,
    #[serde(default, rename = "wall")]
    walls: Vec<WallSpec>,
    #[serde(default, rename = "particle")]
    particles: Vec<ParticleSpec>,
    #[serde(default, rename = "lattice")]
    lattices: Vec<LatticeSpec>,
    #[serde(default)]
    output: OutputSpec,
    #[serde(default)]
    camera: Option<CameraSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulationSpec {
    time_step: f64,
    steps: u64,
    #[serde(default)]
    gravity: Option<[f64; 3]>,
    #[serde(default)]
    integrator: Option<String>,
    #[serde(default)]
    tangential: Option<String>,
    #[serde(default)]
    rolling: Option<String>,
    #[serde(default)]
    normal_damping: Option<String>,
    #[serde(default)]
    max_initial_overlap: Option<f64>,
    #[serde(default)]
    max_overlap: Option<f64>,
    #[serde(default)]
    neighbour_skin: Option<f64>,
    #[serde(default)]
    domain_min: Option<[f64; 3]>,
    #[serde(default)]
    domain_max: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialSpec {
    name: String,
    density: f64,
    #[serde(alias = "k_n")]
    normal_stiffness: f64,
    #[serde(alias = "k_t", default)]
    tangential_stiffness: Option<f64>,
    #[serde(alias = "e")]
    restitution: f64,
    #[serde(alias = "mu")]
    sliding_friction: f64,
    #[serde(alias = "mu_r", default)]
    rolling_friction: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WallSpec {
    #[serde(default)]
    name: Option<String>,
    point: [f64; 3],
    normal: [f64; 3],
    #[serde(default)]
    material: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParticleSpec {
    radius: f64,
    position: [f64; 3],
    #[serde(default)]
    velocity: Option<[f64; 3]>,
    #[serde(default)]
    angular_velocity: Option<[f64; 3]>,
    #[serde(default)]
    material: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LatticeSpec {
    min: [f64; 3],
    max: [f64; 3],
    spacing: f64,
    radius: f64,
    #[serde(default)]
    material: Option<String>,
    #[serde(default)]
    velocity: Option<[f64; 3]>,
    #[serde(default)]
    random_velocity: Option<f64>,
    #[serde(default)]
    seed: Option<u64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSpec {
    #[serde(default)]
    output_frequency: Option<u64>,
    #[serde(default)]
    motion: Option<bool>,
    #[serde(default)]
    motion_every: Option<u64>,
    #[serde(default)]
    vtk: Option<bool>,
    #[serde(default)]
    vtp: Option<bool>,
    #[serde(default)]
    vtp_compress: Option<bool>,
    #[serde(default)]
    stats: Option<bool>,
    #[serde(default)]
    stats_every: Option<u64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraSpec {
    position: [f64; 3],
    look_at: [f64; 3],
    #[serde(default)]
    up: Option<[f64; 3]>,
    #[serde(default)]
    fov: Option<f64>,
}

// ---------------------------------------------------------------------------------------------
// The checked scene.

/// Time integration scheme (physics.md, "Equations of motion and time integration").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Positions advanced with the old velocity, forces at the new positions, then velocities:
    /// the tutorial program's scheme (default).
    SymplecticEuler,
    /// Velocity Verlet: half kick, drift, forces, half kick.
    VelocityVerlet,
}

/// What happens to the tangential spring when a contact slides (physics.md, "Tangential force").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TangentialModel {
    /// Cundall–Strack: the spring is cut back so that k_t δ_t equals the sliding force (default).
    CundallStrack,
    /// The tutorial program's behaviour: the spring is reset to zero while sliding.
    Reset,
}

/// Rolling resistance model (physics.md, "Rolling resistance").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RollingModel {
    /// Constant directional torque, limited so it never reverses the relative rotation (default).
    Cdt,
    /// No rolling resistance, whatever the materials say.
    None,
}

/// A contact material.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name used by particles and walls to refer to it.
    pub name: String,
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Normal spring stiffness k_n, N/m.
    pub normal_stiffness: f64,
    /// Tangential spring stiffness k_t, N/m.
    pub tangential_stiffness: f64,
    /// Coefficient of restitution e, dimensionless, 0 < e ≤ 1.
    pub restitution: f64,
    /// Sliding (Coulomb) friction coefficient μ, dimensionless, ≥ 0.
    pub sliding_friction: f64,
    /// Rolling friction coefficient μ_r, dimensionless, ≥ 0.
    pub rolling_friction: f64,
}

/// An infinite plane wall.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Name for messages and output.
    pub name: String,
    /// A point on the plane, m.
    pub point: [f64; 3],
    /// Unit normal, pointing to the side the particles are on.
    pub normal: [f64; 3],
    /// Index into [`Scene::materials`].
    pub material: usize,
}

/// Initial particle state, structure-of-arrays.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParticleInit {
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Centre position, m.
    pub position: Vec<[f64; 3]>,
    /// Velocity, m/s.
    pub velocity: Vec<[f64; 3]>,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vec<[f64; 3]>,
    /// Index into [`Scene::materials`].
    pub material: Vec<usize>,
}

/// Output settings.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSettings {
    /// Steps between output frames (the tutorial's `output_frequency`).
    pub output_frequency: u64,
    /// Write `motion_data.txt`.
    pub motion: bool,
    /// Steps between rows of `motion_data.txt`.
    pub motion_every: u64,
    /// Write legacy ASCII `output/ptcl_NNNN.vtk` and `output/ptcl.vtk.series`.
    pub vtk: bool,
    /// Write binary `particles/particles_NNNN.vtp` + `particles.pvd` (and the walls series).
    pub vtp: bool,
    /// Compress the `.vtp` data with zlib.
    pub vtp_compress: bool,
    /// Write `stats.csv`.
    pub stats: bool,
    /// Steps between rows of `stats.csv`.
    pub stats_every: u64,
}

/// A pinhole camera for the renderer.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    /// Eye position, m.
    pub position: [f64; 3],
    /// Point looked at, m.
    pub look_at: [f64; 3],
    /// Up direction (need not be unit).
    pub up: [f64; 3],
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
}

/// A checked scene, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Time step Δt, s.
    pub time_step: f64,
    /// Number of steps to run.
    pub steps: u64,
    /// Gravitational acceleration, m/s².
    pub gravity: [f64; 3],
    /// Time integration scheme.
    pub integrator: Integrator,
    /// Tangential spring behaviour when sliding.
    pub tangential: TangentialModel,
    /// Rolling resistance model.
    pub rolling: RollingModel,
    /// How the normal damping follows from the restitution coefficient.
    pub normal_damping: crate::world::NormalDamping,
    /// Largest allowed initial overlap, as a fraction of the smaller radius.
    pub max_initial_overlap: f64,
    /// Overlap beyond which the run stops ("exploding overlap"), fraction of the smaller radius.
    pub max_overlap: f64,
    /// Neighbour-list skin, as a fraction of the largest radius.
    pub neighbour_skin: f64,
    /// Optional domain box (min, max), m: a particle leaving it stops the run as lost.
    pub domain: Option<([f64; 3], [f64; 3])>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Initial particles.
    pub particles: ParticleInit,
    /// Output settings.
    pub output: OutputSettings,
    /// Camera for the renderer, if the scene gives one.
    pub camera: Option<Camera>,
    /// The scene text as read (copied into the run folder).
    pub source_text: String,
    /// The scene file name as the user gave it, or `<built-in tutorial>`.
    pub source_name: String,
}

impl Scene {
    /// Read and check a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SceneError {
            file: name.clone(),
            line: None,
            column: None,
            key: String::new(),
            message: format!("cannot read the scene file: {e}"),
        })?;
        Scene::parse(&text, &name)
    }

    /// The built-in tutorial case.
    pub fn tutorial() -> Scene {
        Scene::parse(TUTORIAL_TOML, "<built-in tutorial>").expect("built-in tutorial scene is valid")
    }

    /// Parse and check scene text; `name` is used in error messages.
    pub fn parse(text: &str, name: &str) -> Result<Scene, SceneError> {
        let file: SceneFile = toml::from_str(text).map_err(|e| serde_error(text, name, &e))?;
        let ctx = Ctx { text, name };
        ctx.check(file)
    }

    /// Number of particles.
    pub fn n_particles(&self) -> usize {
        self.particles.radius.len()
    }

    /// Walls as the post-processing tools see them.
    pub fn wall_shapes(&self) -> Vec<crate::frame::WallShape> {
        self.walls.iter().map(|w| crate::frame::WallShape::Plane { point: w.point, normal: w.normal }).collect()
    }
}

/// Default run folder for a scene file: its stem in the current directory.
pub fn default_out_dir(scene_path: Option<&Path>) -> PathBuf {
    match scene_path.and_then(|p| p.file_stem()) {
        Some(stem) => PathBuf::from(stem),
        None => PathBuf::from("tutorial"),
    }
}

// ---------------------------------------------------------------------------------------------
// Error location.

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map(|s| s.chars().count()).unwrap_or(0) + 1;
    (line, col)
}

/// The dotted key at a byte offset: the nearest table header above and the key on that line.
fn key_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map(|i| i + 1).unwrap_or(0);
    let line_end = text[offset..].find('\n').map(|i| offset + i).unwrap_or(text.len());
    let line = &text[line_start..line_end];
    if line.trim_start().starts_with('[') {
        return line.trim().trim_matches(|c| c == '[' || c == ']').trim().to_string();
    }
    let key = line.split('=').next().filter(|_| line.contains('=')).map(|k| k.trim().to_string());
    let mut table = String::new();
    for l in text[..line_start].lines().rev() {
        let t = l.trim();
        if t.starts_with('[') {
            table = t.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            break;
        }
    }
    match (table.is_empty(), key) {
        (_, None) => table,
        (true, Some(k)) => k,
        (false, Some(k)) => format!("{table}.{k}"),
    }
}

fn serde_error(text: &str, name: &str, e: &toml::de::Error) -> SceneError {
    let (line, column, key) = match e.span() {
        Some(span) => {
            let (l, c) = line_col(text, span.start);
            (Some(l), Some(c), key_at(text, span.start))
        }
        None => (None, None, String::new()),
    };
    let mut message = e.message().trim().to_string();
    if message.starts_with("missing field") {
        message.push_str(" (see `grains help scene` for every key)");
    }
    SceneError { file: name.to_string(), line, column, key, message }
}

/// One step of a key path inside the document.
#[derive(Clone, Copy)]
enum Seg<'a> {
    Key(&'a str),
    Index(usize),
}

struct Ctx<'a> {
    text: &'a str,
    name: &'a str,
}

impl Ctx<'_> {
    /// Locate a key path in the document with toml_edit's spans (the deepest part found).
    fn locate(&self, path: &[Seg]) -> Option<usize> {
        let doc = toml_edit::ImDocument::parse(self.text).ok()?;
        let mut item: &toml_edit::Item = doc.as_item();
        let mut best = None;
        for seg in path {
            let next = match seg {
                Seg::Key(k) => item.get(k),
                Seg::Index(i) => item.get(*i),
            };
            match next {
                Some(n) => {
                    if let Some(s) = n.span() {
                        best = Some(s.start);
                    }
                    item = n;
                }
                None => break,
            }
        }
        best
    }

    fn err(&self, path: &[Seg], message: impl Into<String>) -> SceneError {
        let key = path
            .iter()
            .map(|s| match s {
                Seg::Key(k) => format!(".{k}"),
                Seg::Index(i) => format!("[{i}]"),
            })
            .collect::<String>()
            .trim_start_matches('.')
            .to_string();
        let (line, column) = match self.locate(path) {
            Some(off) => {
                let (l, c) = line_col(self.text, off);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        SceneError { file: self.name.to_string(), line, column, key, message: message.into() }
    }

    fn positive(&self, path: &[Seg], v: f64, what: &str) -> Result<f64, SceneError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(path, format!("{what} must be a finite number > 0, got {v}")))
        }
    }

    fn non_negative(&self, path: &[Seg], v: f64, what: &str) -> Result<f64, SceneError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(path, format!("{what} must be a finite number ≥ 0, got {v}")))
        }
    }

    fn finite3(&self, path: &[Seg], v: [f64; 3], what: &str) -> Result<[f64; 3], SceneError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(v)
        } else {
            Err(self.err(path, format!("{what} must be three finite numbers, got {v:?}")))
        }
    }

    fn material_index(&self, path: &[Seg], name: &Option<String>, materials: &[Material]) -> Result<usize, SceneError> {
        match name {
            None => Ok(0),
            Some(n) => materials.iter().position(|m| &m.name == n).ok_or_else(|| {
                let names: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
                self.err(path, format!("no material named `{n}`; defined: {}", names.join(", ")))
            }),
        }
    }

    fn choice<T: Copy>(
        &self,
        path: &[Seg],
        value: &Option<String>,
        default: T,
        options: &[(&str, T)],
    ) -> Result<T, SceneError> {
        match value {
            None => Ok(default),
            Some(v) => options.iter().find(|(n, _)| n == v).map(|(_, t)| *t).ok_or_else(|| {
                let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
                self.err(path, format!("unknown value `{v}`; allowed: {}", names.join(", ")))
            }),
        }
    }

    fn check(&self, f: SceneFile) -> Result<Scene, SceneError> {
        use Seg::{Index as I, Key as K};
        let s = &f.simulation;
        let sim = K("simulation");
        let time_step = self.positive(&[sim, K("time_step")], s.time_step, "the time step")?;
        if s.steps == 0 {
            return Err(self.err(&[sim, K("steps")], "steps must be an integer ≥ 1"));
        }
        let gravity = self.finite3(&[sim, K("gravity")], s.gravity.unwrap_or([0.0; 3]), "gravity")?;
        let integrator = self.choice(
            &[sim, K("integrator")],
            &s.integrator,
            Integrator::SymplecticEuler,
            &[("symplectic_euler", Integrator::SymplecticEuler), ("velocity_verlet", Integrator::VelocityVerlet)],
        )?;
        let tangential = self.choice(
            &[sim, K("tangential")],
            &s.tangential,
            TangentialModel::CundallStrack,
            &[("cundall_strack", TangentialModel::CundallStrack), ("reset", TangentialModel::Reset)],
        )?;
        let rolling = self.choice(
            &[sim, K("rolling")],
            &s.rolling,
            RollingModel::Cdt,
            &[("cdt", RollingModel::Cdt), ("none", RollingModel::None)],
        )?;
        let normal_damping = self.choice(
            &[sim, K("normal_damping")],
            &s.normal_damping,
            crate::world::NormalDamping::Exact,
            &[("exact", crate::world::NormalDamping::Exact), ("formula", crate::world::NormalDamping::Formula)],
        )?;
        let max_initial_overlap = self.non_negative(
            &[sim, K("max_initial_overlap")],
            s.max_initial_overlap.unwrap_or(0.01),
            "max_initial_overlap",
        )?;
        let max_overlap = self.positive(&[sim, K("max_overlap")], s.max_overlap.unwrap_or(0.5), "max_overlap")?;
        let neighbour_skin =
            self.positive(&[sim, K("neighbour_skin")], s.neighbour_skin.unwrap_or(0.3), "neighbour_skin")?;
        let domain = match (s.domain_min, s.domain_max) {
            (None, None) => None,
            (Some(a), Some(b)) => {
                let a = self.finite3(&[sim, K("domain_min")], a, "domain_min")?;
                let b = self.finite3(&[sim, K("domain_max")], b, "domain_max")?;
                if (0..3).any(|k| a[k] >= b[k]) {
                    return Err(self.err(&[sim, K("domain_max")], "domain_max must exceed domain_min on every axis"));
                }
                Some((a, b))
            }
            (Some(_), None) => return Err(self.err(&[sim, K("domain_min")], "domain_min needs domain_max too")),
            (None, Some(_)) => return Err(self.err(&[sim, K("domain_max")], "domain_max needs domain_min too")),
        };

        // Materials.
        if f.materials.is_empty() {
            return Err(SceneError {
                file: self.name.to_string(),
                line: None,
                column: None,
                key: "material".into(),
                message: "the scene needs at least one [[material]] table".into(),
            });
        }
        let mut materials = Vec::new();
        for (i, m) in f.materials.iter().enumerate() {
            let p = |k| [K("material"), I(i), K(k)];
            if materials.iter().any(|x: &Material| x.name == m.name) {
                return Err(self.err(&p("name"), format!("material name `{}` is used twice", m.name)));
            }
            let k_n = self.positive(&p("normal_stiffness"), m.normal_stiffness, "normal_stiffness")?;
            let k_t = match m.tangential_stiffness {
                Some(v) => self.non_negative(&p("tangential_stiffness"), v, "tangential_stiffness")?,
                None => k_n,
            };
            let e = m.restitution;
            if !(e > 0.0 && e <= 1.0) {
                return Err(self.err(&p("restitution"), format!("restitution must be in (0, 1], got {e}")));
            }
            materials.push(Material {
                name: m.name.clone(),
                density: self.positive(&p("density"), m.density, "density")?,
                normal_stiffness: k_n,
                tangential_stiffness: k_t,
                restitution: e,
                sliding_friction: self.non_negative(&p("sliding_friction"), m.sliding_friction, "sliding_friction")?,
                rolling_friction: self.non_negative(
                    &p("rolling_friction"),
                    m.rolling_friction.unwrap_or(0.0),
                    "rolling_friction",
                )?,
            });
        }

        // Walls.
        let mut walls = Vec::new();
        for (i, w) in f.walls.iter().enumerate() {
            let p = |k| [K("wall"), I(i), K(k)];
            let point = self.finite3(&p("point"), w.point, "point")?;
            let n = self.finite3(&p("normal"), w.normal, "normal")?;
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if len <= 0.0 {
                return Err(self.err(&p("normal"), "normal must not be the zero vector"));
            }
            walls.push(Wall {
                name: w.name.clone().unwrap_or_else(|| format!("wall{i}")),
                point,
                normal: [n[0] / len, n[1] / len, n[2] / len],
                material: self.material_index(&p("material"), &w.material, &materials)?,
            });
        }

        // Particles.
        let mut parts = ParticleInit::default();
        let mut origin: Vec<Vec<Seg>> = Vec::new();
        for (i, q) in f.particles.iter().enumerate() {
            let p = |k| [K("particle"), I(i), K(k)];
            parts.radius.push(self.positive(&p("radius"), q.radius, "radius")?);
            parts.position.push(self.finite3(&p("position"), q.position, "position")?);
            parts.velocity.push(self.finite3(&p("velocity"), q.velocity.unwrap_or([0.0; 3]), "velocity")?);
            parts.angular_velocity.push(self.finite3(
                &p("angular_velocity"),
                q.angular_velocity.unwrap_or([0.0; 3]),
                "angular_velocity",
            )?);
            parts.material.push(self.material_index(&p("material"), &q.material, &materials)?);
            origin.push(vec![K("particle"), I(i)]);
        }
        for (i, l) in f.lattices.iter().enumerate() {
            let p = |k| [K("lattice"), I(i), K(k)];
            let radius = self.positive(&p("radius"), l.radius, "radius")?;
            let spacing = self.positive(&p("spacing"), l.spacing, "spacing")?;
            let lo = self.finite3(&p("min"), l.min, "min")?;
            let hi = self.finite3(&p("max"), l.max, "max")?;
            let mat = self.material_index(&p("material"), &l.material, &materials)?;
            let v0 = self.finite3(&p("velocity"), l.velocity.unwrap_or([0.0; 3]), "velocity")?;
            let amp = self.non_negative(&p("random_velocity"), l.random_velocity.unwrap_or(0.0), "random_velocity")?;
            let mut counts = [0usize; 3];
            for k in 0..3 {
                let span = hi[k] - lo[k] - 2.0 * radius;
                if span < 0.0 {
                    return Err(self.err(
                        &p("max"),
                        format!("the box is narrower than one particle along axis {k}: max − min must be ≥ 2 × radius"),
                    ));
                }
                counts[k] = (span / spacing + 1e-9).floor() as usize + 1;
            }
            let total = counts[0].saturating_mul(counts[1]).saturating_mul(counts[2]);
            if total > 50_000_000 {
                return Err(
                    self.err(&p("spacing"), format!("the lattice would hold {total} particles; at most 50,000,000"))
                );
            }
            let mut rng = crate::math::SplitMix64::new(l.seed.unwrap_or(1));
            for iz in 0..counts[2] {
                for iy in 0..counts[1] {
                    for ix in 0..counts[0] {
                        let c = [ix as f64, iy as f64, iz as f64];
                        let pos = [
                            lo[0] + radius + c[0] * spacing,
                            lo[1] + radius + c[1] * spacing,
                            lo[2] + radius + c[2] * spacing,
                        ];
                        let mut v = v0;
                        if amp > 0.0 {
                            for vk in v.iter_mut() {
                                *vk += amp * (2.0 * rng.next_f64() - 1.0);
                            }
                        }
                        parts.radius.push(radius);
                        parts.position.push(pos);
                        parts.velocity.push(v);
                        parts.angular_velocity.push([0.0; 3]);
                        parts.material.push(mat);
                        origin.push(vec![K("lattice"), I(i)]);
                    }
                }
            }
        }
        if parts.radius.is_empty() {
            return Err(SceneError {
                file: self.name.to_string(),
                line: None,
                column: None,
                key: "particle".into(),
                message: "the scene has no particles: add [[particle]] or [[lattice]] tables".into(),
            });
        }

        // Initial overlaps with walls and between particles.
        for (i, (&r, x)) in parts.radius.iter().zip(&parts.position).enumerate() {
            for w in &walls {
                let d = (0..3).map(|k| (x[k] - w.point[k]) * w.normal[k]).sum::<f64>();
                if r - d > max_initial_overlap * r {
                    return Err(self.err(&origin[i], format!(
                        "particle {i} at {x:?} overlaps wall `{}` by {:.3e} m, more than max_initial_overlap = {} × radius",
                        w.name, r - d, max_initial_overlap
                    )));
                }
            }
        }
        if let Some((a, b)) = crate::neighbour::first_overlap(&parts.position, &parts.radius, max_initial_overlap) {
            let d = crate::math::dist(parts.position[a], parts.position[b]);
            return Err(self.err(
                &origin[b],
                format!(
                    "particles {a} and {b} start overlapping by {:.3e} m, more than max_initial_overlap = {} × radius",
                    parts.radius[a] + parts.radius[b] - d,
                    max_initial_overlap
                ),
            ));
        }

        // Output.
        let o = &f.output;
        let out = K("output");
        let output_frequency = o.output_frequency.unwrap_or(100);
        if output_frequency == 0 {
            return Err(self
                .err(&[out, K("output_frequency")], "output_frequency must be an integer ≥ 1 (steps between frames)"));
        }
        let motion_every = o.motion_every.unwrap_or(if parts.radius.len() <= 10 { 1 } else { output_frequency });
        if motion_every == 0 {
            return Err(self.err(&[out, K("motion_every")], "motion_every must be an integer ≥ 1"));
        }
        let stats_every = o.stats_every.unwrap_or(10);
        if stats_every == 0 {
            return Err(self.err(&[out, K("stats_every")], "stats_every must be an integer ≥ 1"));
        }
        let output = OutputSettings {
            output_frequency,
            motion: o.motion.unwrap_or(true),
            motion_every,
            vtk: o.vtk.unwrap_or(true),
            vtp: o.vtp.unwrap_or(true),
            vtp_compress: o.vtp_compress.unwrap_or(false),
            stats: o.stats.unwrap_or(true),
            stats_every,
        };

        let camera = match &f.camera {
            None => None,
            Some(c) => {
                let p = |k| [K("camera"), K(k)];
                let fov = c.fov.unwrap_or(40.0);
                if !(fov > 0.0 && fov < 180.0) {
                    return Err(self.err(&p("fov"), format!("fov must be in (0, 180) degrees, got {fov}")));
                }
                Some(Camera {
                    position: self.finite3(&p("position"), c.position, "position")?,
                    look_at: self.finite3(&p("look_at"), c.look_at, "look_at")?,
                    up: self.finite3(&p("up"), c.up.unwrap_or([0.0, 1.0, 0.0]), "up")?,
                    fov_deg: fov,
                })
            }
        };

        Ok(Scene {
            time_step,
            steps: s.steps,
            gravity,
            integrator,
            tangential,
            rolling,
            normal_damping,
            max_initial_overlap,
            max_overlap,
            neighbour_skin,
            domain,
            materials,
            walls,
            particles: parts,
            output,
            camera,
            source_text: self.text.to_string(),
            source_name: self.name.to_string(),
        })
    }
}
