//! The `[output]` and `[camera]` tables: what a run writes, and how `grains render` looks at it.

use super::locate::{Ctx, Seg};
use super::SceneError;
use serde::Deserialize;

/// `grains help scene`: these tables' keys.
pub(crate) const HELP: &str = r#"[output]                every series also gets the state at the last step, `steps`.
  output_frequency      steps    steps between output frames (default 100): output/ptcl_NNNN.vtk
                                 (the tutorial's layout: frames at the multiples below `steps`) and
                                 particles/particles_NNNN.vtp (those, and the end state).
  motion                –        write motion_data.txt (default true).
  motion_every          steps    steps between motion_data.txt rows (default 1 for ≤ 10 particles,
                                 else output_frequency).
  motion_velocities     –        add vx, vy, vz (m/s) and wx, wy, wz (rad/s) columns to
                                 motion_data.txt (default false; readers by column name still work).
  vtk                   –        legacy ASCII VTK frames + output/ptcl.vtk.series (default true).
  vtp                   –        binary VTK XML frames + particles.pvd, walls.pvd (default true).
  vtp_compress          –        zlib-compress the .vtp data (default false).
  contacts              –        the contact network at every .vtp frame: contacts.pvd and
                                 contacts/contacts_NNNN.vtp, a line between the centres of each
                                 touching pair with its normal and tangential force (N), overlap
                                 (m) and sliding flag (default false; needs vtp).
  stats                 –        write stats.csv (default true).
  stats_every           steps    steps between stats.csv rows (default 10).
  checkpoint_every      steps    steps between checkpoints in checkpoints/ (default 0: by wall time
                                 only); `grains run --resume DIR` continues from the newest.
  checkpoint_minutes    min      wall-clock minutes between checkpoints (default 30; 0: none by
                                 time). The last two are kept; an interrupted run writes one too.

[camera]                for `grains render` (default: framed automatically).
  position*             m        eye.
  look_at*              m        point looked at.
  up                    –        up direction, default [0, 1, 0].
  fov                   degrees  vertical field of view, default 40.
"#;

/// The `[output]` table as written.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OutputSpec {
    #[serde(default)]
    output_frequency: Option<u64>,
    #[serde(default)]
    motion: Option<bool>,
    #[serde(default)]
    motion_every: Option<u64>,
    #[serde(default)]
    motion_velocities: Option<bool>,
    #[serde(default)]
    vtk: Option<bool>,
    #[serde(default)]
    vtp: Option<bool>,
    #[serde(default)]
    vtp_compress: Option<bool>,
    #[serde(default)]
    contacts: Option<bool>,
    #[serde(default)]
    stats: Option<bool>,
    #[serde(default)]
    stats_every: Option<u64>,
    #[serde(default)]
    checkpoint_every: Option<u64>,
    #[serde(default)]
    checkpoint_minutes: Option<f64>,
}

/// The `[camera]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraSpec {
    position: [f64; 3],
    look_at: [f64; 3],
    #[serde(default)]
    up: Option<[f64; 3]>,
    #[serde(default)]
    fov: Option<f64>,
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
    /// Add velocity and angular velocity columns to `motion_data.txt`.
    pub motion_velocities: bool,
    /// Write legacy ASCII `output/ptcl_NNNN.vtk` and `output/ptcl.vtk.series`.
    pub vtk: bool,
    /// Write binary `particles/particles_NNNN.vtp` + `particles.pvd` (and the walls series).
    pub vtp: bool,
    /// Compress the `.vtp` data with zlib.
    pub vtp_compress: bool,
    /// Write the contact network (`contacts.pvd`, `contacts/contacts_NNNN.vtp`) at every `.vtp` frame.
    pub contacts: bool,
    /// Write `stats.csv`.
    pub stats: bool,
    /// Steps between rows of `stats.csv`.
    pub stats_every: u64,
    /// Steps between checkpoints (0: none by step count).
    pub checkpoint_every: u64,
    /// Wall-clock time between checkpoints, s (0: none by time).
    pub checkpoint_seconds: f64,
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

/// Check the `[output]` table; `n_particles` sets the default `motion_every`.
pub(crate) fn check_output(ctx: &Ctx, o: &OutputSpec, n_particles: usize) -> Result<OutputSettings, SceneError> {
    use Seg::Key as K;
    let out = K("output");
    let output_frequency = o.output_frequency.unwrap_or(100);
    if output_frequency == 0 {
        return Err(
            ctx.err(&[out, K("output_frequency")], "output_frequency must be an integer ≥ 1 (steps between frames)")
        );
    }
    let motion_every = o.motion_every.unwrap_or(if n_particles <= 10 { 1 } else { output_frequency });
    if motion_every == 0 {
        return Err(ctx.err(&[out, K("motion_every")], "motion_every must be an integer ≥ 1"));
    }
    let stats_every = o.stats_every.unwrap_or(10);
    if stats_every == 0 {
        return Err(ctx.err(&[out, K("stats_every")], "stats_every must be an integer ≥ 1"));
    }
    let vtp = o.vtp.unwrap_or(true);
    let contacts = o.contacts.unwrap_or(false);
    if contacts && !vtp {
        return Err(ctx.err(
            &[out, K("contacts")],
            "contacts = true needs vtp = true (the contact network is written beside the .vtp frames)",
        ));
    }
    let checkpoint_minutes = o.checkpoint_minutes.unwrap_or(30.0);
    // A week of minutes is the most any machine holds a run between checkpoints.
    if !(0.0..=10080.0).contains(&checkpoint_minutes) {
        return Err(ctx.err(
            &[out, K("checkpoint_minutes")],
            format!("checkpoint_minutes must be between 0 (none by time) and 10080 (a week), got {checkpoint_minutes}"),
        ));
    }
    Ok(OutputSettings {
        checkpoint_every: o.checkpoint_every.unwrap_or(0),
        checkpoint_seconds: checkpoint_minutes * 60.0,
        output_frequency,
        contacts,
        motion: o.motion.unwrap_or(true),
        motion_every,
        motion_velocities: o.motion_velocities.unwrap_or(false),
        vtk: o.vtk.unwrap_or(true),
        vtp,
        vtp_compress: o.vtp_compress.unwrap_or(false),
        stats: o.stats.unwrap_or(true),
        stats_every,
    })
}

/// Check the `[camera]` table.
pub(crate) fn check_camera(ctx: &Ctx, c: &Option<CameraSpec>) -> Result<Option<Camera>, SceneError> {
    use Seg::Key as K;
    let Some(c) = c else { return Ok(None) };
    let p = |k| [K("camera"), K(k)];
    let fov = c.fov.unwrap_or(40.0);
    if !(fov > 0.0 && fov < 180.0) {
        return Err(ctx.err(&p("fov"), format!("fov must be in (0, 180) degrees, got {fov}")));
    }
    let far = super::particles::MAX_COORD;
    let position = ctx.within3(&p("position"), c.position, far, "position", "m")?;
    let look_at = ctx.within3(&p("look_at"), c.look_at, far, "look_at", "m")?;
    let up = ctx.finite3(&p("up"), c.up.unwrap_or([0.0, 1.0, 0.0]), "up")?;
    // What `grains render` would refuse, refused here, before the run (issue 9, B17).
    let view = crate::math::V3::from_array(look_at) - crate::math::V3::from_array(position);
    let Some(view) = crate::math::unit_vector(view) else {
        return Err(ctx.err(&p("look_at"), "look_at is the camera position itself: the camera looks nowhere"));
    };
    let Some(up_u) = crate::math::unit_vector(crate::math::V3::from_array(up)) else {
        return Err(ctx.err(&p("up"), "up must not be the zero vector"));
    };
    if view.cross(up_u).length() < 1e-9 {
        return Err(ctx.err(
            &p("up"),
            format!("up {up:?} is parallel to the view direction (look_at − position): give another up"),
        ));
    }
    Ok(Some(Camera { position, look_at, up, fov_deg: fov }))
}
