//! The `grains` command line.

use clap::{Args, FromArgMatches, Parser, Subcommand};
use grains_core::output::folder::FolderMode;
use grains_core::run::{run_scene_owned, RunOptions};
use grains_core::{RunError, Scene};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[cfg(feature = "mpi")]
mod mpi_run;

#[derive(Parser)]
#[command(
    name = "grains",
    version,
    about = "grains: a discrete element method simulator for granular materials",
    after_help = "Start with `grains run` (the tutorial case) and `grains help scene` (every scene key)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene (the built-in tutorial case when no file is given) into a run folder.
    Run(RunArgs),
    /// Print every scene-file key with its unit (`grains help scene` shows the same).
    #[command(long_about = grains_core::scene::scene_help())]
    Scene,
    /// Write ParaView's view script DIR/view.py for a run folder.
    Paraview(grains_post::paraview::ParaviewArgs),
    /// Plot DIR/stats.csv to PNG and SVG in DIR/plots/.
    Plot(grains_post::plot::PlotArgs),
    /// Ray-trace the run's frames to PNG and a video.
    Render(grains_post::render::RenderArgs),
    /// Print the angle of repose of a run folder's last frame (a heap on a floor, gravity along −z).
    Repose(grains_post::repose::ReposeArgs),
    /// Run the verification suite: analytic contacts, Chung & Ooi (2011), packings, repose, hopper,
    /// drum and peer cases against their references; writes DIR/report.md and DIR/index.html, and exits
    /// 1 when a case fails.
    Verify(grains_verify::VerifyArgs),
    /// Export a run for other programs.
    #[command(subcommand)]
    Export(ExportCommand),
}

#[derive(Subcommand)]
enum ExportCommand {
    /// Write DIR/blender/scene.glb and DIR/blender/open.py.
    Blender(grains_post::gltf::GltfArgs),
}

#[derive(Args)]
struct RunArgs {
    /// Scene file (TOML). Without one, the built-in tutorial case (examples/tutorial.toml) runs.
    scene: Option<PathBuf>,
    /// Run folder [default: the scene file's name without extension, in the current directory].
    /// It must be new or empty, unless --force is given.
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Replace an earlier grains run in the folder: first remove the files its manifest
    /// (DIR/.grains-manifest) lists, and its plots/, render/, blender/ and view.py. Files grains did
    /// not write stay; a run that would overwrite one is refused.
    #[arg(long)]
    force: bool,
    /// Run even when the time step exceeds the stability limit.
    #[arg(long)]
    allow_unstable: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// After the run, also plot and render a video (`grains plot` + `grains render`).
    #[arg(long)]
    render: bool,
    /// Go on with the run in DIR from its newest usable checkpoint (the scene is DIR/scene.toml).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scene", "out"])]
    resume: Option<PathBuf>,
    /// Stop at this step with a checkpoint, to go on later with --resume.
    #[arg(long, value_name = "STEP")]
    stop_at: Option<u64>,
    /// Time each stage of the run (neighbour search, pair forces, walls, integration, output,
    /// checkpoints), with the list builds and contacts per particle: printed at the end and
    /// appended to DIR/run.log.
    #[arg(long)]
    profile: bool,
    /// Seconds between status lines when stderr is not a terminal (a batch job).
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    status_every: f64,
    /// Under `mpirun -np P`: the grid of subdomains, NXxNYxNZ with NX·NY·NZ = P [default: chosen
    /// from the box's shape].
    #[cfg(feature = "mpi")]
    #[arg(long, value_name = "NXxNYxNZ")]
    decomposition: Option<String>,
}

/// Build a post-processing command's options as if typed on the command line.
fn post_args<T: Args + FromArgMatches>(argv: &[&std::ffi::OsStr]) -> Result<T, String> {
    let cmd = T::augment_args(clap::Command::new("grains"));
    let m = cmd.try_get_matches_from(argv).map_err(|e| e.to_string())?;
    T::from_arg_matches(&m).map_err(|e| e.to_string())
}

/// Run a post-processing command on `argv` as `--render` does: its exit status and message on failure.
fn post_step<T: Args + FromArgMatches>(
    what: &str,
    argv: &[&std::ffi::OsStr],
    run: fn(&T) -> Result<(), grains_post::PostError>,
) -> Result<(), (u8, String)> {
    let args = post_args::<T>(argv).map_err(|e| (2, format!("{what}: {e}")))?;
    run(&args).map_err(|e| (e.exit_code(), format!("{what}: {e}")))
}

fn run(a: &RunArgs) -> ExitCode {
    if let Some(t) = a.threads {
        if t == 0 {
            grains_core::warn!("error: --threads must be ≥ 1");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(t).build_global() {
            grains_core::warn!("error: cannot start {t} threads: {e}");
            return ExitCode::from(2);
        }
    }
    if !(a.status_every > 0.0 && a.status_every.is_finite()) {
        grains_core::warn!("error: --status-every must be a positive number of seconds, got {}", a.status_every);
        return ExitCode::from(2);
    }
    let resume_scene = a.resume.as_ref().map(|d| d.join("scene.toml"));
    if let Some(d) = &a.resume {
        let log = std::fs::read_to_string(d.join("run.log")).unwrap_or_default();
        if log.lines().any(|l| l == "status: completed") {
            grains_core::say!("grains: {} holds a completed run: nothing to resume", d.display());
            return ExitCode::SUCCESS;
        }
        if !resume_scene.as_ref().is_some_and(|p| p.is_file()) {
            grains_core::warn!(
                "error: --resume {}: there is no scene.toml in it, so it is not a grains run folder",
                d.display()
            );
            return ExitCode::from(2);
        }
    }
    let scene = match resume_scene.as_ref().or(a.scene.as_ref()) {
        Some(p) => match Scene::load(p) {
            Ok(s) => s,
            Err(e) => {
                grains_core::warn!("error: {e}");
                return ExitCode::from(2);
            }
        },
        None => Scene::tutorial(),
    };
    let dir = a
        .resume
        .clone()
        .or_else(|| a.out.clone())
        .unwrap_or_else(|| grains_core::scene::default_out_dir(a.scene.as_deref()));
    #[cfg(feature = "mpi")]
    if let Some(code) = mpi_run::run_if_several(a, &scene, &dir) {
        return code;
    }
    let tty = std::io::stderr().is_terminal();
    let bar = if tty {
        let b = indicatif::ProgressBar::new(scene.steps);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40.cyan/blue} {pos}/{len} steps  {per_sec}  eta {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let mut on_progress = |s: u64| {
        if let Some(b) = &bar {
            b.set_position(s);
        }
    };
    let mut warn = |w: &str| {
        if let Some(b) = &bar {
            b.suspend(|| grains_core::warn!("{w}"));
        } else {
            grains_core::warn!("{w}");
        }
    };
    let mut on_status = |line: &str| grains_core::warn!("{line}");
    let every = (scene.steps / 200).max(1);
    let mode = match (&a.resume, a.force) {
        (Some(_), _) => FolderMode::Resume,
        (None, true) => FolderMode::Force,
        (None, false) => FolderMode::New,
    };
    grains_core::run::catch_interrupts();
    let steps = scene.steps;
    // The run owns the scene, so it can free the scene's particles once the simulation holds them.
    let result = run_scene_owned(
        scene,
        &dir,
        RunOptions {
            allow_unstable: a.allow_unstable,
            progress: if tty { Some(&mut on_progress) } else { None },
            progress_every: every,
            warn: &mut warn,
            status: if tty { None } else { Some(&mut on_status) },
            status_seconds: a.status_every,
            mode,
            stop_at: a.stop_at,
            profile: a.profile,
        },
    );
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    match result {
        Ok(s) if !s.complete => {
            grains_core::say!(
                "grains: stopped at step {} of {} with a checkpoint (--stop-at); go on with `grains run --resume {}`",
                s.steps,
                steps,
                dir.display()
            );
            return ExitCode::SUCCESS;
        }
        Ok(s) => {
            grains_core::say!(
                "grains: {} steps of {} particle{} ({} s simulated) in {:.3} s wall time, {:.0} steps/s; wrote {}",
                s.steps,
                s.particles,
                if s.particles == 1 { "" } else { "s" },
                grains_core::output::display_seconds(s.final_time),
                s.wall_seconds,
                s.steps_per_second,
                dir.display()
            );
            if let Some(p) = &s.profile {
                grains_core::say::say_raw(&p.report(s.wall_seconds, s.neighbour_builds, s.contacts, s.particles));
            }
        }
        Err(e) => {
            grains_core::warn!("error: {e}");
            return ExitCode::from(match e {
                RunError::Scene(_) | RunError::Unstable(_) => 2,
                RunError::Io { .. } | RunError::Folder(_) => 2,
                RunError::Physics(_) => 3,
                RunError::Resume(_) => 2,
                RunError::Interrupted { signal, .. } => (128 + signal).clamp(0, 255) as u8,
            });
        }
    }
    if a.render {
        return plot_and_render(&dir);
    }
    ExitCode::SUCCESS
}

/// `--render`: `grains plot` then `grains render` on the finished run folder `dir`; a failure gets
/// the exit status its own command would give.
fn plot_and_render(dir: &std::path::Path) -> ExitCode {
    // The folder goes through as an OsStr: a name that is not UTF-8 must reach plot and render as
    // it is (issue 9, B15).
    let argv = [std::ffi::OsStr::new("grains"), dir.as_os_str()];
    let plot = post_step("plot", &argv, grains_post::plot::run);
    if let Err((code, e)) = plot.and_then(|_| post_step("render", &argv, grains_post::render::run)) {
        grains_core::warn!("error: {e}");
        return ExitCode::from(code);
    }
    ExitCode::SUCCESS
}

fn main() -> ExitCode {
    // Like other Unix tools, end quietly when the reader of our output goes away (`grains … | head`),
    // instead of Rust's default of ignoring SIGPIPE and then panicking in println!.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // `grains help scene` is the scene reference itself; clap would append a usage block for the
    // `scene` subcommand to it.
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    if argv.len() == 3 && argv[1] == "help" && argv[2] == "scene" {
        grains_core::say::say_raw(grains_core::scene::scene_help());
        return ExitCode::SUCCESS;
    }
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run(a) => return run(a),
        Command::Verify(a) => return ExitCode::from(grains_verify::run(a)),
        Command::Scene => {
            grains_core::say::say_raw(grains_core::scene::scene_help());
            Ok(())
        }
        Command::Paraview(a) => grains_post::paraview::run(a),
        Command::Plot(a) => grains_post::plot::run(a),
        Command::Render(a) => grains_post::render::run(a),
        Command::Repose(a) => grains_post::repose::run(a),
        Command::Export(ExportCommand::Blender(a)) => grains_post::gltf::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            grains_core::warn!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
