//! What the particles can be coloured by, and the survey of a whole run that gives every colour
//! map one range over all frames (so a frame looks the same whichever frames are drawn with it).
//!
//! The fields are those of the `.vtp` frames (see `grains_core::output::vtp`): speed |v| (m/s),
//! angular speed |ω| (rad/s), contact count, force magnitude |F| (N), material index, id and
//! radius (m). `grains render`, `view.py` and the Blender export all take these names.

use crate::frames::RunDir;
use crate::PostError;
use grains_core::Frame;
use rayon::prelude::*;

/// Runs of at most this many particles (the tutorial's one ball) keep the tutorial's pictures:
/// a side view along −z and the textured ball. Larger runs get the many-particle defaults: an
/// oblique three-quarter view with the front walls left out, and colour by speed.
pub const SMALL_RUN: usize = 10;

/// Whether a run with at most `max_particles` particles in a frame gets the many-particle
/// defaults (see [`SMALL_RUN`]).
pub fn many_particles(max_particles: usize) -> bool {
    max_particles > SMALL_RUN
}

/// The three-quarter view's direction from the scene's centre to the camera (unit vector) for
/// the `up` direction (against gravity): 30° above the horizontal, from 35° off the +z side
/// towards +x (for y up; for z up the horizontal axes are x and −y, so the camera stands on the
/// −y side). Every tool uses this one direction, so the pictures agree.
pub fn three_quarter_direction(up: [f64; 3]) -> [f64; 3] {
    let l = (up[0] * up[0] + up[1] * up[1] + up[2] * up[2]).sqrt();
    let u = if l.is_finite() && l > 0.0 { up.map(|x| x / l) } else { [0.0, 1.0, 0.0] };
    // "Front": the coordinate axis least aligned with up among z, then −y, then x.
    let candidates = [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]];
    let f = candidates
        .into_iter()
        .find(|c| (c[0] * u[0] + c[1] * u[1] + c[2] * u[2]).abs() < 0.7)
        .unwrap_or([1.0, 0.0, 0.0]);
    let fd = f[0] * u[0] + f[1] * u[1] + f[2] * u[2];
    let front = [f[0] - fd * u[0], f[1] - fd * u[1], f[2] - fd * u[2]];
    let fl = (front[0] * front[0] + front[1] * front[1] + front[2] * front[2]).sqrt();
    let front = front.map(|x| x / fl);
    // side = up × front (for y up and front +z: +x).
    let side =
        [u[1] * front[2] - u[2] * front[1], u[2] * front[0] - u[0] * front[2], u[0] * front[1] - u[1] * front[0]];
    let (el, az) = (30f64.to_radians(), 35f64.to_radians());
    [0, 1, 2].map(|k| el.cos() * (az.cos() * front[k] + az.sin() * side[k]) + el.sin() * u[k])
}

/// A per-particle quantity to colour by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum ColorField {
    /// Speed |v|, m/s.
    Speed,
    /// Angular speed |ω|, rad/s.
    AngularSpeed,
    /// Number of contacts (particles and walls).
    Contacts,
    /// Magnitude of the contact force |F|, N.
    Force,
    /// Material index (in the scene's material list).
    Material,
    /// Particle id.
    Id,
    /// Radius, m.
    Radius,
}

impl ColorField {
    /// Every field, in the order of [`RunSurvey::ranges`].
    pub const ALL: [ColorField; 7] = [
        ColorField::Speed,
        ColorField::AngularSpeed,
        ColorField::Contacts,
        ColorField::Force,
        ColorField::Material,
        ColorField::Id,
        ColorField::Radius,
    ];

    /// Position in [`ColorField::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name on the command line (`angular-speed`) and in `view.py`.
    pub fn name(self) -> &'static str {
        match self {
            ColorField::Speed => "speed",
            ColorField::AngularSpeed => "angular-speed",
            ColorField::Contacts => "contacts",
            ColorField::Force => "force",
            ColorField::Material => "material",
            ColorField::Id => "id",
            ColorField::Radius => "radius",
        }
    }

    /// The colour bar's title, with the unit.
    pub fn title(self) -> &'static str {
        match self {
            ColorField::Speed => "speed (m/s)",
            ColorField::AngularSpeed => "angular speed (rad/s)",
            ColorField::Contacts => "contacts",
            ColorField::Force => "contact force (N)",
            ColorField::Material => "material",
            ColorField::Id => "id",
            ColorField::Radius => "radius (m)",
        }
    }

    /// The `.vtp` point array the field comes from, and whether it is the magnitude of a vector.
    pub fn vtk_array(self) -> (&'static str, bool) {
        match self {
            ColorField::Speed => ("velocity", true),
            ColorField::AngularSpeed => ("angular_velocity", true),
            ColorField::Contacts => ("n_contacts", false),
            ColorField::Force => ("force", true),
            ColorField::Material => ("material", false),
            ColorField::Id => ("id", false),
            ColorField::Radius => ("radius", false),
        }
    }

    /// Whether the values are whole numbers (contacts, material, id): a colour bar of integers.
    pub fn is_integer(self) -> bool {
        matches!(self, ColorField::Contacts | ColorField::Material | ColorField::Id)
    }

    /// Whether the field is a magnitude or a count (never negative, zero at rest).
    pub fn is_magnitude(self) -> bool {
        matches!(self, ColorField::Speed | ColorField::AngularSpeed | ColorField::Contacts | ColorField::Force)
    }

    /// Whether the values name categories (material, id), best shown in distinct colours.
    pub fn is_category(self) -> bool {
        matches!(self, ColorField::Material | ColorField::Id)
    }

    /// The field's value for particle `i` of `frame` (missing arrays read as 0).
    pub fn value(self, frame: &Frame, i: usize) -> f64 {
        let norm = |v: Option<&[f64; 3]>| v.map_or(0.0, |v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
        match self {
            ColorField::Speed => norm(frame.velocity.get(i)),
            ColorField::AngularSpeed => norm(frame.angular_velocity.get(i)),
            ColorField::Contacts => frame.n_contacts.get(i).copied().unwrap_or(0) as f64,
            ColorField::Force => norm(frame.force.get(i)),
            ColorField::Material => frame.material.get(i).copied().unwrap_or(0) as f64,
            ColorField::Id => frame.id.get(i).copied().unwrap_or(i as u64) as f64,
            ColorField::Radius => frame.radius.get(i).copied().unwrap_or(0.0),
        }
    }
}

/// What every picture of a run needs to know about all its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSurvey {
    /// Number of frames.
    pub n_frames: usize,
    /// Time of the first and last frame, s.
    pub time_range: [f64; 2],
    /// Bounding box of the particles (centre ± radius) over all frames: min corner, m (zero when
    /// no frame holds a particle).
    pub lo: [f64; 3],
    /// Bounding box of the particles over all frames: max corner, m.
    pub hi: [f64; 3],
    /// Largest particle radius, m.
    pub max_radius: f64,
    /// Largest number of particles in one frame.
    pub max_particles: usize,
    /// Number of particles in the last frame.
    pub n_particles_last: usize,
    /// Smallest and largest value of each field of [`ColorField::ALL`] over all frames (finite
    /// values only; `[0, 0]` when there is none), in the field's unit.
    pub ranges: [[f64; 2]; 7],
}

impl RunSurvey {
    /// The colour map's range for `field` over the run: `[0, max]` for the magnitudes (speed,
    /// angular speed, contacts, force: zero is their natural bottom, as in ParaView's view of
    /// the tutorial), `[min, max]` for material, id and radius; widened so that it is never
    /// empty (a constant field gets `[0, value]`, or `[0, 1]` at 0).
    pub fn color_range(&self, field: ColorField) -> [f64; 2] {
        let [lo, hi] = self.ranges[field.index()];
        let lo = if field.is_magnitude() { 0.0 } else { lo };
        if hi > lo {
            [lo, hi]
        } else if hi > 0.0 {
            [0.0, hi]
        } else if hi < 0.0 {
            [hi, 0.0]
        } else {
            [0.0, 1.0]
        }
    }
}

struct Acc {
    lo: [f64; 3],
    hi: [f64; 3],
    max_radius: f64,
    max_particles: usize,
    ranges: [[f64; 2]; 7],
}

impl Acc {
    fn empty() -> Acc {
        Acc {
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
            max_radius: 0.0,
            max_particles: 0,
            ranges: [[f64::INFINITY, f64::NEG_INFINITY]; 7],
        }
    }

    fn add(&mut self, f: &Frame) {
        self.max_particles = self.max_particles.max(f.len());
        for (k, x) in f.position.iter().enumerate() {
            let r = f.radius.get(k).copied().unwrap_or(0.0);
            if r.is_finite() {
                self.max_radius = self.max_radius.max(r);
            }
            for (d, &xd) in x.iter().enumerate() {
                if xd.is_finite() && r.is_finite() {
                    self.lo[d] = self.lo[d].min(xd - r);
                    self.hi[d] = self.hi[d].max(xd + r);
                }
            }
            for field in ColorField::ALL {
                let v = field.value(f, k);
                if v.is_finite() {
                    let r = &mut self.ranges[field.index()];
                    r[0] = r[0].min(v);
                    r[1] = r[1].max(v);
                }
            }
        }
    }

    fn join(mut self, b: Acc) -> Acc {
        for d in 0..3 {
            self.lo[d] = self.lo[d].min(b.lo[d]);
            self.hi[d] = self.hi[d].max(b.hi[d]);
        }
        self.max_radius = self.max_radius.max(b.max_radius);
        self.max_particles = self.max_particles.max(b.max_particles);
        for (a, b) in self.ranges.iter_mut().zip(b.ranges) {
            a[0] = a[0].min(b[0]);
            a[1] = a[1].max(b[1]);
        }
        self
    }
}

impl RunDir {
    /// Read every frame of the run (in parallel) and survey it: bounds, largest radius, and the
    /// range of every colour field over the whole run.
    pub fn survey(&self) -> Result<RunSurvey, PostError> {
        let acc = (0..self.frames.len())
            .into_par_iter()
            .map(|i| -> Result<Acc, PostError> {
                let mut a = Acc::empty();
                a.add(&self.read_frame(i)?);
                Ok(a)
            })
            .try_reduce(Acc::empty, |a, b| Ok(a.join(b)))?;
        let n = self.frames.len();
        let last = self.read_frame(n - 1)?;
        let (lo, hi) = if acc.lo[0].is_finite() { (acc.lo, acc.hi) } else { ([0.0; 3], [0.0; 3]) };
        let ranges = acc.ranges.map(|r| if r[0] <= r[1] { r } else { [0.0, 0.0] });
        Ok(RunSurvey {
            n_frames: n,
            time_range: [self.frames[0].time, self.frames[n - 1].time],
            lo,
            hi,
            max_radius: acc.max_radius,
            max_particles: acc.max_particles,
            n_particles_last: last.len(),
            ranges,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::testdata::{temp_dir, write_run};

    /// `testdata::write_run`'s 5 frames: one particle, r = 0.01 m, at x = 0.01·k, speeds
    /// 0.2 + 0.1·k·(4 − k) m/s (0.2 … 0.6).
    #[test]
    fn survey_covers_every_frame() {
        let d = temp_dir("survey");
        write_run(&d, 5, true);
        let s = RunDir::open(&d).unwrap().survey().unwrap();
        assert_eq!(s.n_frames, 5);
        let [a, b] = s.ranges[ColorField::Speed.index()];
        assert!((a - 0.2).abs() < 1e-12 && (b - 0.6).abs() < 1e-12, "speed {a} .. {b}");
        assert!((s.lo[0] + 0.01).abs() < 1e-12 && (s.hi[0] - 0.05).abs() < 1e-12, "x {} .. {}", s.lo[0], s.hi[0]);
        assert_eq!(s.ranges[ColorField::Radius.index()], [0.01, 0.01]);
        // Speed is a magnitude: its map starts at 0. A constant field gets [0, value]; an all-zero
        // one [0, 1].
        assert_eq!(s.color_range(ColorField::Speed), [0.0, b]);
        assert_eq!(s.color_range(ColorField::Radius), [0.0, 0.01]);
        let mut z = s.clone();
        z.ranges[ColorField::Force.index()] = [0.0, 0.0];
        assert_eq!(z.color_range(ColorField::Force), [0.0, 1.0]);
    }

    #[test]
    fn values_are_the_fields_of_the_frame() {
        let f = Frame {
            id: vec![7],
            radius: vec![0.5],
            position: vec![[0.0; 3]],
            velocity: vec![[3.0, 4.0, 0.0]],
            angular_velocity: vec![[0.0, 0.0, -2.0]],
            force: vec![[0.0, 6.0, 8.0]],
            n_contacts: vec![3],
            material: vec![1],
            ..Frame::default()
        };
        let want = [5.0, 2.0, 3.0, 10.0, 1.0, 7.0, 0.5];
        for (field, w) in ColorField::ALL.into_iter().zip(want) {
            assert_eq!(field.value(&f, 0), w, "{}", field.name());
        }
        assert_eq!(ColorField::ALL.map(|c| c.index()), [0, 1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn three_quarter_view_is_30_degrees_up_and_35_degrees_round() {
        let d = three_quarter_direction([0.0, 9.81, 0.0]);
        let (el, az) = (30f64.to_radians(), 35f64.to_radians());
        let want = [el.cos() * az.sin(), el.sin(), el.cos() * az.cos()];
        for k in 0..3 {
            assert!((d[k] - want[k]).abs() < 1e-12, "{d:?} want {want:?}");
        }
        // z up: 30° above the x–y plane, on the −y side.
        let d = three_quarter_direction([0.0, 0.0, 1.0]);
        assert!((d[2] - 0.5).abs() < 1e-12 && d[1] < 0.0, "{d:?}");
        assert!(!many_particles(1) && many_particles(11));
    }
}
