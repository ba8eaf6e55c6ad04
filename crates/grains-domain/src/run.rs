//! A scene run on several ranks into one run folder: rank 0 claims the folder and writes every file
//! with grains-core's writers, from the state gathered at each step it writes at, so the folder
//! looks like that of a run in one process (`run.log` adds the ranks and the grid).

use crate::comm::Comm;
use crate::domain::DomainSaved;
use crate::domain::{Domain, DomainError};
use grains_core::checkpoint::{self, CheckpointError};
use grains_core::output::folder::{claim, FolderMode};
use grains_core::output::run_dir::{RunWriter, WriterSaved};
use grains_core::run::{check_time_step, hash_scene_file, next_multiple};
use grains_core::{RunError, Scene, SceneError, Simulation};
use std::path::Path;
use std::time::Instant;

/// Options of a run on several ranks.
pub struct RanksOptions<'a> {
    /// Run even above the stability limit of the time step.
    pub allow_unstable: bool,
    /// New folder, replace an earlier run (`--force`), or go on from the newest checkpoint that
    /// every rank can read (`--resume`; the run must have as many ranks as the one that wrote it).
    pub mode: FolderMode,
    /// The grid of subdomains (`None`: the scene's `simulation.decomposition`, else chosen from the
    /// box's shape). Ignored on resume: the checkpoint keeps the grid.
    pub dims: Option<[usize; 3]>,
    /// Stop at this step with a checkpoint (`--stop-at`).
    pub stop_at: Option<u64>,
    /// Time each stage on every process (`--profile`): [`RanksSummary::profile`] gives rank 0 the
    /// table, which `run.log` ends with too.
    pub profile: bool,
    /// Called with each warning (on rank 0 only).
    pub warn: &'a mut dyn FnMut(&str),
}

/// Read a grid of subdomains written `NXxNYxNZ` (e.g. `2x1x1`).
pub fn parse_dims(text: &str) -> Result<[usize; 3], String> {
    let parts: Vec<&str> = text.split(['x', 'X', '×']).collect();
    let bad = || format!("`{text}` is not a grid of subdomains: write three counts as NXxNYxNZ, e.g. 2x1x1");
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut d = [0usize; 3];
    for (k, p) in parts.iter().enumerate() {
        d[k] = p.trim().parse().map_err(|_| bad())?;
        if d[k] == 0 {
            return Err(bad());
        }
    }
    Ok(d)
}

/// What a finished run reports.
#[derive(Debug, Clone, PartialEq)]
pub struct RanksSummary {
    /// Steps done.
    pub steps: u64,
    /// Particles over all ranks at the end.
    pub particles: u64,
    /// Wall time of the step loop including output, s.
    pub wall_seconds: f64,
    /// Ranks and their grid.
    pub ranks: usize,
    /// Bricks along x, y, z.
    pub dims: [usize; 3],
    /// Neighbour-list builds (each one a re-decomposition).
    pub builds: u64,
    /// Rank 0's time by part of the step.
    pub times: crate::domain::Times,
    /// The run reached its last step (false: it stopped at `--stop-at` with a checkpoint).
    pub complete: bool,
    /// The checkpoint's step it went on from (0: from the start).
    pub resumed_from: u64,
    /// With [`RanksOptions::profile`], on rank 0: every process's time per stage ([`profile_table`]).
    pub profile: Option<String>,
}

/// A scene error (so it gets the exit status of a bad scene).
fn refusal(scene: &Scene, message: String) -> RunError {
    RunError::Scene(SceneError {
        file: scene.source_name.clone(),
        line: None,
        column: None,
        key: String::new(),
        message,
    })
}

fn comm_error(e: DomainError) -> RunError {
    match e {
        DomainError::Physics(p) => RunError::Physics(p),
        DomainError::Comm(m) => RunError::io("running on several processes", std::io::Error::other(m)),
    }
}

/// Every rank learns whether some rank failed (`mine`: this rank's failure); all then return an
/// error: its own, or one saying that another process failed at `what`.
fn agree<C: Comm>(comm: &mut C, mine: Option<RunError>, what: &str) -> Result<(), RunError> {
    let flag = comm.or_all(u64::from(mine.is_some())).map_err(|e| comm_error(e.into()))?;
    match (flag, mine) {
        (0, _) => Ok(()),
        (_, Some(e)) => Err(e),
        (_, None) => Err(RunError::io(
            what,
            std::io::Error::other(
                "another process failed there (its message, on rank 0's output or its own, says why)",
            ),
        )),
    }
}

/// How the ranks start: a new run, or one going on from its checkpoint.
struct Start<C: Comm> {
    domain: Domain<C>,
    /// Rank 0's writer state of the checkpoint (`None`: from the start).
    saved: Option<WriterSaved>,
    removed: Vec<(u64, f64)>,
    resumed_from: u64,
    /// The hash of the folder's `scene.toml` the checkpoint was checked against (`None`: from the
    /// start, hashed once the writer has written it).
    scene_hash: Option<u64>,
}

/// Find the newest checkpoint of a run on this many ranks that every rank can read, and restore it.
/// Every rank reads its own file; a set that one rank cannot use makes all of them try the one
/// before. `Ok(None)`: the folder has no checkpoint of any kind (the run starts again).
fn resume_ranks<C: Comm>(
    scene: &Scene,
    dir: &Path,
    mut comm: C,
    warn: &mut dyn FnMut(&str),
) -> Result<Result<Start<C>, C>, RunError> {
    let (me, p) = (comm.rank(), comm.size());
    let hash = hash_scene_file(dir);
    let hash_err = hash.as_ref().err().map(|e| RunError::Resume(e.to_string()));
    agree(&mut comm, hash_err, "reading the run folder's scene.toml")?;
    let hash = hash.unwrap_or_default();
    let sets = checkpoint::rank_sets(dir);
    let candidates: Vec<u64> = sets.iter().filter(|s| s.1 == p).map(|s| s.0).collect();
    for &step in &candidates {
        let path = checkpoint::rank_path_of(dir, step, me, p);
        let tried = checkpoint::read_for(&path, hash).and_then(|c| {
            let mut sim = Simulation::new(scene);
            let (saved, domain) = c.restore_with::<DomainSaved>(&mut sim)?;
            domain.check(me, p, sim.world.particles.len()).map_err(CheckpointError)?;
            Ok((sim, saved, domain))
        });
        if let Err(e) = &tried {
            grains_core::warn!(
                "warning (process {me} of {p}): checkpoint {} is not usable: {e}; trying the one before",
                path.display()
            );
        }
        let flag = comm.or_all(u64::from(tried.is_err())).map_err(|e| comm_error(e.into()))?;
        if flag != 0 {
            continue;
        }
        let Ok((sim, saved, domain)) = tried else { continue };
        let removed = domain.removed.clone();
        let domain = Domain::resume(scene, comm, sim, domain).map_err(RunError::Resume)?;
        warn(&format!(
            "resuming {} on {p} processes from its checkpoint at step {step} of {}",
            dir.display(),
            scene.steps
        ));
        return Ok(Ok(Start { domain, saved: Some(saved), removed, resumed_from: step, scene_hash: Some(hash) }));
    }
    let d = dir.display();
    if !candidates.is_empty() {
        return Err(RunError::Resume(format!(
            "cannot resume {d}: none of its checkpoints can be used by every process (the reasons are above); \
             nothing was changed. Move {d}/{}/ away to run it again from step 0",
            checkpoint::DIR
        )));
    }
    if let Some((step, ranks, _)) = sets.first() {
        return Err(RunError::Resume(format!(
            "cannot resume {d} on {p} processes: its checkpoints (the newest at step {step}) were written by a run on \
             {ranks} processes and are read back by as many: `mpirun -np {ranks} grains run --resume {d}`; nothing was changed"
        )));
    }
    if let Some((step, _)) = checkpoint::list(dir).first() {
        return Err(RunError::Resume(format!(
            "cannot resume {d} on {p} processes: its checkpoints (the newest at step {step}) were written by one \
             process and are read back by one: `grains run --resume {d}` without mpirun; nothing was changed"
        )));
    }
    warn(&format!("{d}: no checkpoint yet: the run starts again from step 0"));
    Ok(Err(comm))
}

/// The text every process writes when mpirun ends it with a signal (see
/// [`grains_core::run::set_abort_message`]), naming the last checkpoint.
fn abort_message(me: usize, p: usize, dir: &Path, last: Option<u64>) -> String {
    let d = dir.display();
    let after = match last {
        Some(k) => {
            format!("the last checkpoint, at step {k}, is usable: go on with `mpirun -np {p} grains run --resume {d}`")
        }
        None => "no checkpoint was written yet (`output.checkpoint_every` writes them)".to_string(),
    };
    format!(
        "error (process {me} of {p}): stopped by SIGTERM or SIGINT. mpirun ends every process when one of them \
         fails or is killed, or when it is interrupted (its message, or that process's, says which); {after}\n"
    )
}

/// Run `scene` into `dir` on the ranks of `comm` (every rank calls this with the same scene and
/// options). Rank 0 writes the folder; every rank returns the same error when the run fails.
pub fn run_ranks<C: Comm>(
    scene: &Scene,
    dir: &Path,
    mut comm: C,
    opts: RanksOptions,
) -> Result<RanksSummary, RunError> {
    let mut quiet = |_: &str| {};
    let (me, p) = (comm.rank(), comm.size());
    let warn: &mut dyn FnMut(&str) = if me == 0 { opts.warn } else { &mut quiet };
    check_time_step(scene, opts.allow_unstable, warn)?;
    let start = Instant::now();
    // Rank 0 claims the folder; the others learn whether it could.
    let mut folder = None;
    let mut failure = None;
    if me == 0 {
        match claim(dir, opts.mode) {
            Ok(f) => folder = Some(f),
            Err(e) => failure = Some(e),
        }
    }
    agree(&mut comm, failure, &format!("claiming the run folder {}", dir.display()))?;
    let resumed = if opts.mode == FolderMode::Resume { resume_ranks(scene, dir, comm, warn)? } else { Err(comm) };
    let started = match resumed {
        Ok(s) => s,
        Err(comm) => {
            let dims = opts.dims.or(scene.decomposition);
            let domain = Domain::new(scene, comm, dims).map_err(|m| {
                let from = if opts.dims.is_some() { "--decomposition" } else { "key `simulation.decomposition`" };
                refusal(scene, format!("{from}: {m}"))
            })?;
            Start {
                domain,
                saved: None,
                removed: vec![(0, 0.0); scene.outlets.len()],
                resumed_from: 0,
                scene_hash: None,
            }
        }
    };
    let Start { mut domain, saved, mut removed, resumed_from, scene_hash } = started;
    if opts.profile {
        domain.sim.profile = Some(grains_core::profile::Profile::default());
    }
    let mut writer = None;
    let mut failure = None;
    if let Some(f) = folder {
        let made = if opts.mode == FolderMode::Resume {
            RunWriter::resume(f, scene, saved)
        } else {
            RunWriter::create(f, scene)
        };
        match made {
            Ok(w) => writer = Some(w),
            Err(e) => failure = Some(e),
        }
    }
    agree(domain.comm_mut(), failure, &format!("opening the run folder {}", dir.display()))?;
    grains_core::run::catch_interrupts();
    grains_core::run::set_abort_message(&abort_message(me, p, dir, (resumed_from > 0).then_some(resumed_from)));
    let scene_hash = scene_hash.unwrap_or_else(|| hash_scene_file(dir).unwrap_or_default());
    let mut mirror = (me == 0).then(|| Simulation::new(scene));
    if resumed_from == 0 {
        domain.compute_forces();
    }
    let ctx =
        Loop { scene, dir, scene_hash, stop_at: opts.stop_at.filter(|&s| s > domain.sim.step && s < scene.steps) };
    let result = run_loop(&ctx, &mut domain, writer.as_mut(), mirror.as_mut(), &mut removed, resumed_from);
    let wall = start.elapsed().as_secs_f64();
    let particles = domain.global_count().unwrap_or(0);
    // Every process's stages to rank 0 (only when the run itself went through: a failed exchange
    // would fail again here).
    let profile = match (&result, domain.sim.profile) {
        (Ok(_), Some(prof)) => gather_profile(&mut domain, &prof, wall).map_err(comm_error)?,
        _ => None,
    };
    let dims = domain.grid().dims;
    let ranks = dims.iter().product();
    let resume_hint = format!("go on with `mpirun -np {p} grains run --resume {}`", dir.display());
    let status = match &result {
        Ok(true) => "completed".to_string(),
        Ok(false) => format!("stopped at step {} of {} (--stop-at); {resume_hint}", domain.sim.step, scene.steps),
        Err(e) => format!("stopped at step {} of {}: {e}", domain.sim.step, scene.steps),
    };
    if let (Some(w), Some(m)) = (writer, mirror.as_ref()) {
        let mut log = log_text(scene, m, &status, wall, resumed_from, &domain);
        if let Some(t) = &profile {
            log.push_str(t);
        }
        let finished = w.finish(&log);
        if result.is_ok() {
            finished?;
        }
    }
    let complete = result?;
    Ok(RanksSummary {
        steps: domain.sim.step,
        particles,
        wall_seconds: wall,
        ranks,
        dims,
        builds: domain.sim.list.builds,
        times: domain.times,
        complete,
        resumed_from,
        profile,
    })
}

/// One process's figures for [`profile_table`], in its columns' order (s, but the last two: list
/// builds and the particles it owns at the end).
fn profile_row<C: Comm>(domain: &Domain<C>, prof: &grains_core::profile::Profile, wall: f64) -> [f64; 10] {
    let t = &domain.times;
    // The rank's own work is its force evaluations (timed by stage) and its integration.
    let integration = (t.compute - prof.forces()).max(0.0);
    let timed = t.compute + t.exchange + t.redecompose + t.gather;
    [
        prof.neighbour,
        prof.pairs,
        prof.walls,
        integration,
        t.exchange,
        t.redecompose,
        t.gather,
        (wall - timed).max(0.0),
        domain.sim.list.builds as f64,
        domain.owned().len() as f64,
    ]
}

/// Every rank's [`profile_row`] to every rank; rank 0 gives the table (the others `None`).
fn gather_profile<C: Comm>(
    domain: &mut Domain<C>,
    prof: &grains_core::profile::Profile,
    wall: f64,
) -> Result<Option<String>, crate::domain::DomainError> {
    let row = profile_row(domain, prof, wall).map(f64::to_bits);
    let all = domain.words_from_all(&row)?;
    if domain.rank() != 0 {
        return Ok(None);
    }
    let rows: Vec<Vec<f64>> = all.iter().map(|w| w.iter().map(|&b| f64::from_bits(b)).collect()).collect();
    Ok(Some(profile_table(&rows, wall)))
}

/// The `--profile` table of a run on several processes: one column per process, one row per stage
/// (wall time, s, and its share of the run's `wall`), then each process's list builds and particles.
pub fn profile_table(rows: &[Vec<f64>], wall: f64) -> String {
    const STAGES: [&str; 8] = [
        "neighbour search (list builds)",
        "particle-particle contacts and forces",
        "particle-wall contacts (with the per-particle sums)",
        "integration (the rest of its own work)",
        "ghost exchange and waiting for the others",
        "re-decompositions (migration, ghosts, balance)",
        "gathers for output",
        "other (setup, output on process 0, log)",
    ];
    let mut out = format!(
        "profile (wall time per stage and process, of {wall:.3} s):
"
    );
    out.push_str("  stage");
    for r in 0..rows.len() {
        out.push_str(&format!(" | process {r}"));
    }
    out.push('\n');
    for (k, name) in STAGES.iter().enumerate() {
        out.push_str(&format!("  {name}"));
        for row in rows {
            let s = row.get(k).copied().unwrap_or(0.0);
            let share = if wall > 0.0 { 100.0 * s / wall } else { 0.0 };
            out.push_str(&format!(" | {s:.3} s ({share:.1} %)"));
        }
        out.push('\n');
    }
    for (k, name) in [(8, "list builds"), (9, "particles it owns at the end")] {
        out.push_str(&format!("  {name}"));
        for row in rows {
            out.push_str(&format!(" | {}", row.get(k).copied().unwrap_or(0.0) as u64));
        }
        out.push('\n');
    }
    out
}

/// What the step loop needs to know of the run.
struct Loop<'a> {
    scene: &'a Scene,
    dir: &'a Path,
    /// [`grains_core::checkpoint::scene_hash`] of the folder's `scene.toml`.
    scene_hash: u64,
    stop_at: Option<u64>,
}

/// The steps, with a gather and the writers at every step anything is written at, and the
/// checkpoints. `Ok(false)`: stopped at `--stop-at`.
fn run_loop<C: Comm>(
    ctx: &Loop,
    domain: &mut Domain<C>,
    mut writer: Option<&mut RunWriter>,
    mut mirror: Option<&mut Simulation>,
    removed: &mut Vec<(u64, f64)>,
    resumed_from: u64,
) -> Result<bool, RunError> {
    let scene = ctx.scene;
    let out = &scene.output;
    domain.sync().map_err(comm_error)?;
    if resumed_from == 0 {
        observe(domain, writer.as_deref_mut(), mirror.as_deref_mut())?;
    } else {
        // The folder holds this step's output already; the mirror is filled for the log.
        domain.gather(mirror.as_deref_mut()).map_err(comm_error)?;
    }
    let mut last_checkpoint = Instant::now();
    while domain.sim.step < scene.steps {
        // Rank 0 knows the writers' schedule; the others take its next step. As in one process's
        // run, the steps also stop at each outlet's, at checkpoints and at `--stop-at`.
        let step = domain.sim.step;
        let mine = writer.as_ref().map_or(0, |w| {
            let mut n = w.next_observation(step).min(domain.sim.next_event(step)).min(scene.steps);
            if out.checkpoint_every > 0 {
                n = n.min(next_multiple(step, out.checkpoint_every));
            }
            ctx.stop_at.map_or(n, |s| n.min(s))
        });
        let next = domain.or_all(mine).map_err(comm_error)?;
        domain.advance(next.saturating_sub(step)).map_err(comm_error)?;
        if next == scene.steps || domain.sim.next_event(next - 1) == next {
            domain.outlets(mirror.is_some().then_some(&mut *removed)).map_err(comm_error)?;
            domain.pours().map_err(comm_error)?;
            domain.sync().map_err(comm_error)?;
        }
        if let Some(m) = mirror.as_deref_mut() {
            m.removed.clone_from(removed);
            // The pours' counts (stats.csv's inserted column, run.log's sizes): every rank's are the same.
            m.pours.clone_from(&domain.sim.pours);
        }
        observe(domain, writer.as_deref_mut(), mirror.as_deref_mut())?;
        let step = domain.sim.step;
        let stop_here = ctx.stop_at == Some(step);
        let due = writer.is_some()
            && (stop_here
                || (out.checkpoint_every > 0 && step.is_multiple_of(out.checkpoint_every))
                || (out.checkpoint_seconds > 0.0 && last_checkpoint.elapsed().as_secs_f64() >= out.checkpoint_seconds));
        let due = domain.or_all(u64::from(due)).map_err(comm_error)? != 0;
        if due && step < scene.steps {
            write_checkpoint(ctx, domain, writer.as_deref_mut(), removed)?;
            last_checkpoint = Instant::now();
        }
        if stop_here {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Every rank writes its part of the checkpoint of this step: its simulation and its domain state
/// (rank 0 adds the writer's), in `checkpoints/checkpoint_<step>.rank<r>-of<P>.ckpt`, each synced and
/// renamed into place. A step's set is usable once all P files are there; rank 0 then removes the
/// sets before the newest [`checkpoint::KEEP`].
fn write_checkpoint<C: Comm>(
    ctx: &Loop,
    domain: &mut Domain<C>,
    writer: Option<&mut RunWriter>,
    removed: &[(u64, f64)],
) -> Result<(), RunError> {
    let (me, p) = (domain.rank(), domain.comm_mut().size());
    let step = domain.sim.step;
    let dir = ctx.dir;
    let mut saved = WriterSaved::default();
    let mut failed = None;
    if let Some(w) = writer {
        // Every rank's file is listed in the folder's manifest before any exists.
        let listed = w.save().and_then(|s| {
            saved = s;
            w.folder_mut().record(&format!("{}/", checkpoint::DIR))?;
            for r in 0..p {
                let path = checkpoint::rank_path_of(dir, step, r, p);
                let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                w.folder_mut().record(&format!("{}/{name}", checkpoint::DIR))?;
            }
            Ok(())
        });
        failed = listed.err();
    }
    agree(domain.comm_mut(), failed, &format!("listing the checkpoint of step {step}"))?;
    let path = checkpoint::rank_path_of(dir, step, me, p);
    let bytes = checkpoint::encode_with(&domain.sim, &saved, ctx.scene_hash, &domain.save(removed))
        .map_err(|e| RunError::Resume(e.to_string()));
    let written = bytes.and_then(|b| {
        std::fs::create_dir_all(dir.join(checkpoint::DIR))
            .and_then(|_| checkpoint::write_synced(&path, &b))
            .map_err(|e| RunError::io(format!("cannot write the checkpoint {}", path.display()), e))
    });
    agree(domain.comm_mut(), written.err(), &format!("writing the checkpoint of step {step}"))?;
    if me == 0 {
        prune(dir, p);
    }
    grains_core::run::set_abort_message(&abort_message(me, p, dir, Some(step)));
    Ok(())
}

/// Remove the ranks' checkpoint sets of a run on `p` ranks before the newest [`checkpoint::KEEP`],
/// and the temporary files a killed run left (every rank has renamed its file when this runs).
fn prune(dir: &Path, p: usize) {
    let steps: Vec<u64> = checkpoint::rank_sets(dir).into_iter().filter(|s| s.1 == p).map(|s| s.0).collect();
    for &step in steps.iter().skip(checkpoint::KEEP) {
        for r in 0..p {
            let _ = std::fs::remove_file(checkpoint::rank_path_of(dir, step, r, p));
        }
    }
    checkpoint::remove_temp_files(dir, |name| name.contains(".rank"));
}

/// Gather to rank 0 and write there; a writer's failure on rank 0 stops every rank.
fn observe<C: Comm>(
    domain: &mut Domain<C>,
    writer: Option<&mut RunWriter>,
    mut mirror: Option<&mut Simulation>,
) -> Result<(), RunError> {
    domain.gather(mirror.as_deref_mut()).map_err(comm_error)?;
    let mut failed = None;
    if let (Some(w), Some(m)) = (writer, mirror) {
        failed = w.observe(m).err();
    }
    let flag = domain.or_all(u64::from(failed.is_some())).map_err(comm_error)?;
    match (flag, failed) {
        (0, _) => Ok(()),
        (_, Some(e)) => Err(e),
        (_, None) => Err(RunError::io("writing the run folder", std::io::Error::other("rank 0 could not write"))),
    }
}

/// The text of `run.log` for a run on several ranks.
fn log_text<C: Comm>(
    scene: &Scene,
    sim: &Simulation,
    status: &str,
    wall: f64,
    resumed_from: u64,
    domain: &Domain<C>,
) -> String {
    let dims = domain.grid().dims;
    let t = &domain.times;
    let ranks: usize = dims.iter().product();
    let how = format!("processes: {ranks} (subdomains {}×{}×{})", dims[0], dims[1], dims[2]);
    let done = sim.step.saturating_sub(resumed_from);
    let mut log = grains_core::run::log_head(scene, sim, status, wall, done, &how);
    if resumed_from > 0 {
        log.push_str(&format!("resumed from the checkpoint at step {resumed_from}\n"));
    }
    let balance = if scene.balance > 0.0 { format!("threshold {}", scene.balance) } else { "off".to_string() };
    log.push_str(&format!(
        "load balance ({balance}): planes moved {} times; most particles on a process over the mean at the last list build: {:.3}\n",
        domain.rebalances, domain.imbalance
    ));
    for p in &sim.pours {
        log.push_str(&p.size_report());
        if !log.ends_with('\n') {
            log.push('\n');
        }
    }
    for (o, (n, m)) in scene.outlets.iter().zip(&sim.removed) {
        log.push_str(&format!("outlet {}: removed {n} particles, {m:e} kg\n", o.name));
    }
    log.push_str(&format!(
        "rank 0's time: own work {:.3} s (CPU {:.3} s), ghost exchange and waiting {:.3} s, re-decompositions {:.3} s, gathers for output {:.3} s\n",
        t.compute, t.compute_cpu, t.exchange, t.redecompose, t.gather
    ));
    log
}
