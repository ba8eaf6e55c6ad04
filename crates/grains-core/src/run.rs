//! Running a scene into a run folder: checks, the step loop, observers, the run log.

use crate::error::RunError;
use crate::output::folder::{claim, FolderMode};
use crate::output::run_dir::RunWriter;
use crate::scene::Scene;
use crate::sim::{Simulation, TimeStepLimits};
use std::path::Path;
use std::time::Instant;

/// What a finished (or stopped) run reports.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Steps done.
    pub steps: u64,
    /// Wall time of the step loop including output, s.
    pub wall_seconds: f64,
    /// Steps per second of wall time.
    pub steps_per_second: f64,
    /// Simulation time reached, s.
    pub final_time: f64,
    /// Number of particles.
    pub particles: usize,
    /// Neighbour-list builds.
    pub neighbour_builds: u64,
}

/// Options of a run.
pub struct RunOptions<'a> {
    /// Run even above the stability limit of the time step.
    pub allow_unstable: bool,
    /// Called with the number of steps done, every `progress_every` steps.
    pub progress: Option<&'a mut dyn FnMut(u64)>,
    /// Steps between progress calls.
    pub progress_every: u64,
    /// Called with each warning.
    pub warn: &'a mut dyn FnMut(&str),
}

/// Check the time step against the scene's limits: a warning above the tutorial's recommendation,
/// an error above the stability limit unless allowed.
pub fn check_time_step(scene: &Scene, allow_unstable: bool, warn: &mut dyn FnMut(&str)) -> Result<(), RunError> {
    let lim = TimeStepLimits::of(scene);
    let dt = scene.time_step;
    if dt > lim.stability {
        // The suggestion must itself pass: the smaller of the rule and the limit, rounded down
        // (with e → 0 the damped limit falls below π/10·√(m/k_n); issue 9, B11).
        let (suggest, why) = if lim.recommended <= lim.stability {
            (floor_digits(lim.recommended, 4), lim.rule.to_string())
        } else {
            (floor_digits(lim.stability, 4), "the stability limit, rounded down".to_string())
        };
        let msg = format!(
            "{}: key `simulation.time_step`: Δt = {dt:e} s exceeds the stability limit {:.4e} s of the \
             stiffest, lightest contact (2/ω₀·(√(1+ζ²)−ζ)); use Δt ≤ {suggest:e} s ({why}), or pass --allow-unstable",
            scene.source_name,
            floor_digits(lim.stability, 5)
        );
        if !allow_unstable {
            return Err(RunError::Unstable(msg));
        }
        warn(&format!("warning: {msg}; running anyway (--allow-unstable)"));
    } else if dt > lim.recommended {
        warn(&format!("warning: Δt = {dt:e} s is above the recommended {:.3e} s ({})", lim.recommended, lim.rule));
    }
    Ok(())
}

/// `x` (> 0) rounded down to `digits` significant digits, so that a limit printed is never above
/// the true one.
pub fn floor_digits(x: f64, digits: i32) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.log10().floor() as i32);
    let y = (x * scale).floor() / scale;
    // Division can land a hair above x; step down one unit in the last digit if it does.
    if y > x {
        ((x * scale).floor() - 1.0) / scale
    } else {
        y
    }
}

/// Run `scene` into folder `dir`, which must be new or empty ([`FolderMode::New`]).
pub fn run_scene(scene: &Scene, dir: &Path, opts: RunOptions) -> Result<RunSummary, RunError> {
    run_scene_in(scene, dir, FolderMode::New, opts)
}

/// Run `scene` into folder `dir`, claimed in `mode` ([`claim`]) once the scene's checks have passed,
/// so that a refused scene touches no folder.
pub fn run_scene_in(scene: &Scene, dir: &Path, mode: FolderMode, opts: RunOptions) -> Result<RunSummary, RunError> {
    check_time_step(scene, opts.allow_unstable, opts.warn)?;
    let folder = claim(dir, mode)?;
    let mut writer = RunWriter::create(folder, scene)?;
    let mut sim = Simulation::new(scene);
    let start = Instant::now();
    let mut progress = opts.progress;
    let every = opts.progress_every.max(1);
    let mut failure = None;
    // Forces at step 0 so the first frame reports contacts and forces.
    if let Err(e) = sim.compute_forces() {
        failure = Some(e);
    }
    if failure.is_none() {
        writer.observe(&sim)?;
        while sim.step < scene.steps {
            // Run straight to the next step anything is written or reported at.
            let next = writer
                .next_observation(sim.step)
                .min(next_multiple(sim.step, every))
                .min(sim.next_event(sim.step))
                .min(scene.steps);
            if let Err(e) = sim.advance(next - sim.step) {
                failure = Some(e);
                break;
            }
            if next == scene.steps || sim.next_event(next - 1) == next {
                if let Err(e) = sim.handle_events() {
                    failure = Some(e);
                    writer.observe(&sim)?;
                    break;
                }
            }
            writer.observe(&sim)?;
            if sim.step.is_multiple_of(every) {
                if let Some(p) = progress.as_mut() {
                    p(sim.step);
                }
            }
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let summary = RunSummary {
        steps: sim.step,
        wall_seconds: wall,
        steps_per_second: if wall > 0.0 { sim.step as f64 / wall } else { 0.0 },
        final_time: sim.time(),
        particles: sim.world.particles.len(),
        neighbour_builds: sim.list.builds,
    };
    let status = match &failure {
        None => "completed".to_string(),
        Some(e) => format!("stopped: {e}"),
    };
    let log = format!(
        "grains {}\nscene: {}\nstatus: {status}\nparticles: {}\nsteps: {} of {}\nsimulated time: {} s\nwall time: {:.6} s\nsteps per second: {:.1}\nneighbour list builds: {}\nthreads: {}\n",
        crate::VERSION,
        scene.source_name,
        summary.particles,
        summary.steps,
        scene.steps,
        crate::output::display_seconds(summary.final_time),
        summary.wall_seconds,
        summary.steps_per_second,
        summary.neighbour_builds,
        rayon::current_num_threads(),
    );
    let mut log = log;
    if !scene.size_report.is_empty() {
        log.push_str("sizes (radii asked and inserted):\n");
        log.push_str(&scene.size_report);
        if !scene.size_report.ends_with('\n') {
            log.push('\n');
        }
    }
    for p in &sim.pours {
        log.push_str(&p.size_report());
        if !log.ends_with('\n') {
            log.push('\n');
        }
    }
    for (o, (n, m)) in scene.outlets.iter().zip(&sim.removed) {
        log.push_str(&format!("outlet {}: removed {n} particles, {m:e} kg\n", o.name));
    }
    writer.finish(&log)?;
    match failure {
        None => Ok(summary),
        Some(e) => Err(e.into()),
    }
}

/// The smallest multiple of `every` (≥ 1) after `step`.
pub(crate) fn next_multiple(step: u64, every: u64) -> u64 {
    let every = every.max(1);
    (step / every + 1) * every
}
