//! `grains run` under `mpirun -np P` (feature `mpi`): with more than one process the scene is cut
//! into subdomains (grains-domain) and rank 0 writes the run folder.

use crate::RunArgs;
use grains_core::output::folder::FolderMode;
use grains_core::{RunError, Scene};
use grains_domain::mpi_comm::MpiRun;
use grains_domain::{parse_dims, run_ranks, Comm, RanksOptions};
use std::path::Path;
use std::process::ExitCode;

/// Run `scene` on every process when MPI gives more than one; `None`: one process, run it as usual.
pub fn run_if_several(a: &RunArgs, scene: &Scene, dir: &Path) -> Option<ExitCode> {
    let mut mpi = MpiRun::start()?;
    let (rank, size) = (mpi.comm.rank(), mpi.comm.size());
    if size < 2 {
        return None;
    }
    let say_error = |e: &str| {
        if rank == 0 {
            grains_core::warn!("error: {e}");
        }
    };
    let dims = match a.decomposition.as_deref().map(parse_dims).transpose() {
        Ok(d) => d,
        Err(e) => {
            say_error(&format!("--decomposition: {e}"));
            return Some(ExitCode::from(2));
        }
    };
    let mode = match (&a.resume, a.force) {
        (Some(_), _) => FolderMode::Resume,
        (None, true) => FolderMode::Force,
        (None, false) => FolderMode::New,
    };
    let mut warn = |w: &str| grains_core::warn!("{w}");
    let result = run_ranks(
        scene,
        dir,
        &mut mpi.comm,
        RanksOptions {
            allow_unstable: a.allow_unstable,
            mode,
            dims,
            stop_at: a.stop_at,
            profile: a.profile,
            warn: &mut warn,
        },
    );
    let mut render = false;
    let code = match result {
        Ok(s) if !s.complete => {
            if rank == 0 {
                grains_core::say!(
                    "grains: stopped at step {} of {} with a checkpoint on each of the {size} processes (--stop-at); go on with `mpirun -np {size} grains run --resume {}`",
                    s.steps,
                    scene.steps,
                    dir.display()
                );
            }
            ExitCode::SUCCESS
        }
        Ok(s) => {
            if rank == 0 {
                grains_core::say!(
                    "grains: {} steps of {} particle{} on {} processes (subdomains {}×{}×{}) in {:.3} s wall time, {:.0} steps/s; wrote {}",
                    s.steps,
                    s.particles,
                    if s.particles == 1 { "" } else { "s" },
                    s.ranks,
                    s.dims[0],
                    s.dims[1],
                    s.dims[2],
                    s.wall_seconds,
                    if s.wall_seconds > 0.0 { s.steps as f64 / s.wall_seconds } else { 0.0 },
                    dir.display()
                );
                if let Some(t) = &s.profile {
                    grains_core::say::say_raw(t);
                }
                render = a.render;
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            // The same error on every rank: rank 0 says it; a failure of communication each says.
            match &e {
                RunError::Io { .. } => grains_core::warn!("error (process {rank} of {size}): {e}"),
                _ => say_error(&e.to_string()),
            }
            ExitCode::from(match e {
                RunError::Physics(_) => 3,
                RunError::Interrupted { signal, .. } => (128 + signal).clamp(0, 255) as u8,
                _ => 2,
            })
        }
    };
    // `--render`: process 0 plots and renders the folder once MPI has ended on every process (the
    // others would wait for it in MPI_Finalize, and could spin on the cores the renderer uses).
    drop(mpi);
    Some(if render { crate::plot_and_render(dir) } else { code })
}
