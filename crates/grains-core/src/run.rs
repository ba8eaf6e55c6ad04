//! Running a scene into a run folder: checks, the step loop, observers, the run log.

use crate::error::RunError;
use crate::output::folder::{claim, FolderMode, RunFolder};
use crate::output::run_dir::RunWriter;
use crate::profile::{tick, Profile};
use crate::progress::{Eta, Status};
use crate::scene::Scene;
use crate::sim::{Simulation, TimeStepLimits};
use std::borrow::Cow;
use std::path::Path;
use std::sync::atomic::{AtomicI32, AtomicPtr, Ordering};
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
    /// The run reached its last step (not stopped by `--stop-at`).
    pub complete: bool,
    /// The step it was resumed from (0: it started at the beginning).
    pub resumed_from: u64,
    /// Particle–particle contacts at the end.
    pub contacts: u64,
    /// Wall time per stage, with [`RunOptions::profile`].
    pub profile: Option<Profile>,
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
    /// Called with a status line (step, time, speed, ETA, particles, contacts, overlap) every
    /// `status_seconds` of wall time: for batch jobs, where no progress bar shows.
    pub status: Option<&'a mut dyn FnMut(&str)>,
    /// Seconds between status lines.
    pub status_seconds: f64,
    /// How the run folder is claimed: new, replacing an earlier run (`--force`), or resumed from
    /// its newest usable checkpoint (`--resume`).
    pub mode: FolderMode,
    /// Stop at this step with a checkpoint, as an interruption would (to continue later).
    pub stop_at: Option<u64>,
    /// Time each stage of the step loop (`grains run --profile`); the report goes to `run.log`.
    pub profile: bool,
}

impl<'a> RunOptions<'a> {
    /// Options of a plain run: no progress calls, warnings to `warn`.
    pub fn new(warn: &'a mut dyn FnMut(&str)) -> RunOptions<'a> {
        RunOptions {
            allow_unstable: false,
            progress: None,
            progress_every: 1000,
            warn,
            status: None,
            status_seconds: 10.0,
            mode: FolderMode::New,
            stop_at: None,
            profile: false,
        }
    }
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
            scene.key_position(&["simulation", "time_step"]),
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

/// The signal (SIGINT or SIGTERM) a run was asked to stop by; 0: none. Set by the handler that
/// [`catch_interrupts`] installs; [`run_scene`] finishes the frame, writes a checkpoint and stops.
pub static INTERRUPT: AtomicI32 = AtomicI32::new(0);

/// The message a process of a run on several processes writes to stderr when SIGINT or SIGTERM
/// ends it (null: none; the process then stops cleanly as one process's run does). mpirun ends the
/// other processes with SIGTERM when one fails, while they may wait on it inside MPI: they cannot
/// finish a step, so each says this and ends at once.
static ABORT_MESSAGE: AtomicPtr<Vec<u8>> = AtomicPtr::new(std::ptr::null_mut());

/// Make SIGINT and SIGTERM end this process at once with `message` on stderr (see
/// [`ABORT_MESSAGE`]; for a process of a run on several processes). Each call's text replaces the
/// last; the old text is left in memory (a few hundred bytes a checkpoint), so that a handler
/// reading it never sees it freed.
pub fn set_abort_message(message: &str) {
    let text: &'static mut Vec<u8> = Box::leak(Box::new(message.as_bytes().to_vec()));
    ABORT_MESSAGE.store(text, Ordering::SeqCst);
}

#[cfg(unix)]
extern "C" fn on_interrupt(signal: libc::c_int) {
    let m = ABORT_MESSAGE.load(Ordering::SeqCst);
    if !m.is_null() {
        // SAFETY: the pointer is a leaked, never-freed Vec (set_abort_message); write and _exit are
        // async-signal-safe.
        unsafe {
            let v: &Vec<u8> = &*m;
            libc::write(2, v.as_ptr().cast(), v.len());
            libc::_exit(128 + signal)
        }
    }
    // A second signal while the first is handled ends the process at once. Both calls are
    // async-signal-safe (a lock-free atomic and _exit).
    if INTERRUPT.swap(signal, Ordering::SeqCst) != 0 {
        // SAFETY: _exit is async-signal-safe.
        unsafe { libc::_exit(128 + signal) }
    }
}

/// Make SIGINT and SIGTERM ask the run to stop cleanly (see [`INTERRUPT`]).
pub fn catch_interrupts() {
    #[cfg(unix)]
    // SAFETY: installing a handler that only touches an atomic (and _exit) before threads start.
    unsafe {
        let handler = on_interrupt as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// Name of a signal for messages.
pub fn signal_name(signal: i32) -> String {
    match signal {
        2 => "SIGINT".into(),
        15 => "SIGTERM".into(),
        s => format!("signal {s}"),
    }
}

/// Most seconds between rewrites of `run.log` while a run goes (more often with shorter status
/// intervals).
pub const LOG_SECONDS: f64 = 10.0;

/// How a run ended short of its last step without a failure.
enum Stop {
    Signal(i32),
    At(u64),
}

/// The run's simulation and writer, from the start or from the newest usable checkpoint.
struct Started {
    sim: Simulation,
    writer: RunWriter,
    /// The checkpoint's step (0: from the start).
    resumed_from: u64,
    /// [`crate::checkpoint::scene_hash`] of the folder's `scene.toml`.
    scene_hash: u64,
}

/// The hash of the run folder's `scene.toml` that checkpoints are written for.
pub fn hash_scene_file(dir: &Path) -> Result<u64, RunError> {
    let path = dir.join("scene.toml");
    let bytes = std::fs::read(&path).map_err(|e| RunError::io(format!("cannot read {}", path.display()), e))?;
    Ok(crate::checkpoint::scene_hash(&bytes))
}

fn start_or_resume(
    scene: &Scene,
    folder: RunFolder,
    resume: bool,
    warn: &mut dyn FnMut(&str),
) -> Result<Started, RunError> {
    let dir = folder.dir().to_path_buf();
    let dir = dir.as_path();
    let resume_hash = if resume { Some(hash_scene_file(dir)?) } else { None };
    let checkpoint = if let Some(hash) = resume_hash {
        crate::checkpoint::newest_usable(dir, hash, warn, |c| {
            let mut sim = Simulation::new(scene);
            let saved = c.restore(&mut sim)?;
            Ok((sim, saved))
        })
    } else {
        None
    };
    if let Some((step, (sim, saved))) = checkpoint {
        warn(&format!("resuming {} from its checkpoint at step {step} of {}", dir.display(), scene.steps));
        let writer = RunWriter::resume(folder, scene, Some(saved))?;
        let scene_hash = resume_hash.unwrap_or_default();
        return Ok(Started { sim, writer, resumed_from: step, scene_hash });
    }
    let has_checkpoints = resume && !crate::checkpoint::list(dir).is_empty();
    if resume && !has_checkpoints {
        if let Some((step, ranks, _)) = crate::checkpoint::rank_sets(dir).first() {
            return Err(RunError::Resume(format!(
                "cannot resume {} in one process: its checkpoints (the newest at step {step}) were written \
                 by a run on {ranks} processes, and are read back by {ranks} processes: \
                 `mpirun -np {ranks} grains run --resume {}`; nothing was changed",
                dir.display(),
                dir.display()
            )));
        }
    }
    if has_checkpoints {
        return Err(RunError::Resume(format!(
            "cannot resume {}: none of its checkpoints can be used (the reasons are above); nothing was \
             changed. Move {}/ away to run it again from step 0",
            dir.display(),
            dir.join(crate::checkpoint::DIR).display()
        )));
    }
    let writer = if resume {
        warn(&format!("{}: no checkpoint yet: the run starts again from step 0", dir.display()));
        RunWriter::resume(folder, scene, None)?
    } else {
        RunWriter::create(folder, scene)?
    };
    let sim = Simulation::new(scene);
    // A new run's scene.toml was just written by the writer.
    let scene_hash = match resume_hash {
        Some(h) => h,
        None => hash_scene_file(dir)?,
    };
    Ok(Started { sim, writer, resumed_from: 0, scene_hash })
}

/// Write a checkpoint of the run at its current step.
fn write_checkpoint(sim: &Simulation, writer: &mut RunWriter, dir: &Path, scene_hash: u64) -> Result<(), RunError> {
    let saved = writer.save()?;
    let bytes = crate::checkpoint::encode(sim, &saved, scene_hash).map_err(|e| RunError::Resume(e.to_string()))?;
    // Listed in the folder's manifest before it exists, like every file of the run.
    let path = crate::checkpoint::path_of(dir, sim.step);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    writer.folder_mut().record(&format!("{}/", crate::checkpoint::DIR))?;
    writer.folder_mut().record(&format!("{}/{name}", crate::checkpoint::DIR))?;
    crate::checkpoint::write(dir, sim.step, &bytes)
        .map(|_| ())
        .map_err(|e| RunError::io(format!("cannot write the checkpoint of step {} in {}", sim.step, dir.display()), e))
}

/// The first lines of `run.log`: version, scene, status, particles, steps, times, speed (`done` steps
/// in `wall` s), list builds, then `how` (the line that says what ran it: threads, or processes).
pub fn log_head(scene: &Scene, sim: &Simulation, status: &str, wall: f64, done: u64, how: &str) -> String {
    format!(
        "grains {}\nscene: {}\nstatus: {status}\nparticles: {}\nsteps: {} of {}\nsimulated time: {} s\nwall time: {:.6} s\nsteps per second: {:.1}\nneighbour list builds: {}\n{how}\n",
        crate::VERSION,
        scene.source_name,
        sim.world.particles.len(),
        sim.step,
        scene.steps,
        crate::output::display_seconds(sim.time()),
        wall,
        if wall > 0.0 { done as f64 / wall } else { 0.0 },
        sim.list.builds,
    )
}

/// The text of `run.log`.
fn log_text(scene: &Scene, sim: &Simulation, status: &str, wall: f64, resumed_from: u64) -> String {
    let done = sim.step.saturating_sub(resumed_from);
    let mut log = log_head(scene, sim, status, wall, done, &format!("threads: {}", rayon::current_num_threads()));
    if resumed_from > 0 {
        log.push_str(&format!("resumed from the checkpoint at step {resumed_from}\n"));
    }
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
    if let Some(p) = &sim.profile {
        log.push_str(&p.report(wall, sim.list.builds, sim.stats().contacts, sim.world.particles.len()));
    }
    log
}

/// A status line of the run now.
fn status_of(sim: &Simulation, steps: u64, eta: &Eta) -> Status {
    let st = sim.stats();
    Status {
        step: sim.step,
        steps,
        time: sim.time(),
        rate: eta.rate(),
        eta: eta.seconds_left(steps),
        particles: sim.world.particles.len(),
        contacts: st.contacts + st.wall_contacts,
        max_overlap: st.max_overlap,
    }
}

/// Run `scene` into folder `dir` (or, with [`RunOptions::resume`], go on with the run in `dir`
/// from its newest usable checkpoint).
pub fn run_scene(scene: &Scene, dir: &Path, opts: RunOptions) -> Result<RunSummary, RunError> {
    run(Cow::Borrowed(scene), dir, opts)
}

/// [`run_scene`] of a scene it owns: once the simulation holds the particles, the scene's copy of
/// them (what the data file or the tables gave) is freed, so it does not stay in memory for the
/// whole run.
pub fn run_scene_owned(scene: Scene, dir: &Path, opts: RunOptions) -> Result<RunSummary, RunError> {
    run(Cow::Owned(scene), dir, opts)
}

fn run(mut scene: Cow<'_, Scene>, dir: &Path, opts: RunOptions) -> Result<RunSummary, RunError> {
    check_time_step(&scene, opts.allow_unstable, opts.warn)?;
    // The folder is claimed only once the scene's checks have passed, so a refused scene touches none.
    let folder = claim(dir, opts.mode)?;
    let start = Instant::now();
    let resume = opts.mode == FolderMode::Resume;
    let Started { mut sim, mut writer, resumed_from, scene_hash } = start_or_resume(&scene, folder, resume, opts.warn)?;
    // Nothing after the start reads the initial particles (the writer keeps the walls only): freed
    // before the first list build, so that they do not add to its peak of memory.
    if let Cow::Owned(s) = &mut scene {
        s.particles = Default::default();
    }
    let scene: &Scene = &scene;
    // From step 0 (a new run, or a resume without a checkpoint yet): forces at step 0 so the first
    // frame reports contacts and forces.
    let mut failure = None;
    if resumed_from == 0 {
        failure = sim.compute_forces().err().map(RunError::from);
        if failure.is_none() {
            writer.observe(&sim)?;
        }
    }
    if opts.profile {
        sim.profile = Some(Profile::default());
    }
    let mut progress = opts.progress;
    let mut status = opts.status;
    let every = opts.progress_every.max(1);
    let out = &scene.output;
    let stop_at = opts.stop_at.filter(|&s| s > sim.step && s < scene.steps);
    let mut last_checkpoint = (Instant::now(), (resumed_from > 0).then_some(resumed_from));
    let mut last_status = Instant::now();
    let mut last_log = Instant::now();
    let mut eta = Eta::default();
    eta.record(0.0, sim.step);
    let mut stopped = None;
    while failure.is_none() && sim.step < scene.steps {
        // Run straight to the next step anything is written or reported at.
        let mut next = writer
            .next_observation(sim.step)
            .min(next_multiple(sim.step, every))
            .min(sim.next_event(sim.step))
            .min(scene.steps);
        if out.checkpoint_every > 0 {
            next = next.min(next_multiple(sim.step, out.checkpoint_every));
        }
        if let Some(s) = stop_at {
            next = next.min(s);
        }
        if let Err(e) = sim.advance(next - sim.step) {
            failure = Some(e.into());
            break;
        }
        if next == scene.steps || sim.next_event(next - 1) == next {
            if let Err(e) = sim.handle_events() {
                failure = Some(e.into());
                if let Err(w) = writer.observe(&sim) {
                    (opts.warn)(&format!("warning: {w}"));
                }
                break;
            }
        }
        let t_out = tick(opts.profile);
        let observed = writer.observe(&sim);
        if let (Some(p), Some(t)) = (sim.profile.as_mut(), t_out) {
            p.output += t.elapsed().as_secs_f64();
        }
        if let Err(e) = observed {
            failure = Some(e);
            break;
        }
        if sim.step.is_multiple_of(every) {
            if let Some(p) = progress.as_mut() {
                p(sim.step);
            }
        }
        let signal = INTERRUPT.load(Ordering::SeqCst);
        let stop_here = signal != 0 || stop_at == Some(sim.step);
        // One clock reading serves the checks below (the tutorial case observes every step).
        let now = Instant::now();
        let since = |t: Instant| now.saturating_duration_since(t).as_secs_f64();
        let due = stop_here
            || (out.checkpoint_every > 0 && sim.step.is_multiple_of(out.checkpoint_every))
            || (out.checkpoint_seconds > 0.0 && since(last_checkpoint.0) >= out.checkpoint_seconds);
        if due && sim.step < scene.steps {
            let t_ck = tick(opts.profile);
            let written = write_checkpoint(&sim, &mut writer, dir, scene_hash);
            if let (Some(p), Some(t)) = (sim.profile.as_mut(), t_ck) {
                p.checkpoints += t.elapsed().as_secs_f64();
            }
            if let Err(e) = written {
                failure = Some(e);
                break;
            }
            last_checkpoint = (Instant::now(), Some(sim.step));
        }
        if stop_here {
            stopped = Some(if signal != 0 { Stop::Signal(signal) } else { Stop::At(sim.step) });
            break;
        }
        let wall = since(start);
        eta.record(wall, sim.step);
        if let Some(s) = status.as_mut() {
            if since(last_status) >= opts.status_seconds {
                s(&status_of(&sim, scene.steps, &eta).to_string());
                last_status = Instant::now();
            }
        }
        if since(last_log) >= LOG_SECONDS.min(opts.status_seconds) {
            let line = format!("running: {}", status_of(&sim, scene.steps, &eta));
            if let Err(e) = writer.write_log(&log_text(scene, &sim, &line, wall, resumed_from)) {
                failure = Some(e);
                break;
            }
            last_log = Instant::now();
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let summary = RunSummary {
        steps: sim.step,
        wall_seconds: wall,
        steps_per_second: if wall > 0.0 { sim.step.saturating_sub(resumed_from) as f64 / wall } else { 0.0 },
        final_time: sim.time(),
        particles: sim.world.particles.len(),
        neighbour_builds: sim.list.builds,
        complete: failure.is_none() && stopped.is_none(),
        resumed_from,
        contacts: sim.stats().contacts,
        profile: sim.profile,
    };
    let resume_hint = format!("go on with `grains run --resume {}`", dir.display());
    let last_good = match last_checkpoint.1 {
        Some(k) => format!("the last checkpoint is at step {k} ({resume_hint})"),
        None => "no checkpoint was written".to_string(),
    };
    let status_line = match (&failure, &stopped) {
        (Some(e), _) => format!("stopped at step {} of {}: {e}; {last_good}", sim.step, scene.steps),
        (None, Some(Stop::Signal(s))) => format!(
            "interrupted by {} at step {} of {}: checkpoint written; {resume_hint}",
            signal_name(*s),
            sim.step,
            scene.steps
        ),
        (None, Some(Stop::At(s))) => format!("stopped at step {s} of {} (--stop-at); {resume_hint}", scene.steps),
        (None, None) => "completed".to_string(),
    };
    let finished = writer.finish(&log_text(scene, &sim, &status_line, wall, resumed_from));
    if let Some(e) = failure {
        if let Err(f) = finished {
            (opts.warn)(&format!("warning: {f}"));
        }
        return Err(e);
    }
    finished?;
    match stopped {
        Some(Stop::Signal(signal)) => Err(RunError::Interrupted {
            signal,
            message: format!(
                "interrupted by {} at step {} of {}: a checkpoint is written and every file closed; {resume_hint}",
                signal_name(signal),
                sim.step,
                scene.steps
            ),
        }),
        _ => Ok(summary),
    }
}

/// The smallest multiple of `every` (≥ 1) after `step`.
pub fn next_multiple(step: u64, every: u64) -> u64 {
    let every = every.max(1);
    (step / every + 1) * every
}
