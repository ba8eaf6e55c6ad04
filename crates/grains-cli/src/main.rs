//! The `grains` command line.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "grains", version, about = "grains: a discrete element method simulator for granular materials")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write ParaView's view script DIR/view.py for a run folder.
    Paraview(grains_post::paraview::ParaviewArgs),
    /// Plot DIR/stats.csv to PNG and SVG.
    Plot(grains_post::plot::PlotArgs),
    /// Ray-trace the run's frames to PNG and a video.
    Render(grains_post::render::RenderArgs),
    /// Export a run for other programs.
    #[command(subcommand)]
    Export(ExportCommand),
}

#[derive(Subcommand)]
enum ExportCommand {
    /// Write DIR/blender/scene.glb and DIR/blender/open.py.
    Blender(grains_post::gltf::GltfArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Paraview(a) => grains_post::paraview::run(a),
        Command::Plot(a) => grains_post::plot::run(a),
        Command::Render(a) => grains_post::render::run(a),
        Command::Export(ExportCommand::Blender(a)) => grains_post::gltf::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
