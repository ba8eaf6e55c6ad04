//! (being written)

use crate::PostError;
use std::path::PathBuf;

/// Options of the command.
#[derive(Debug, Clone, clap::Args)]
pub struct GltfArgs {
    /// The run folder written by `grains run`.
    pub dir: PathBuf,
}

/// Run the command.
pub fn run(args: &GltfArgs) -> Result<(), PostError> {
    Err(PostError::Usage(format!("not written yet: {}", args.dir.display())))
}
