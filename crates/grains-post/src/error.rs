//! Errors of the post-processing commands, written for people.

use std::path::PathBuf;

/// Anything that stops a post-processing command.
#[derive(Debug, thiserror::Error)]
pub enum PostError {
    /// The run folder lacks a file the command needs.
    #[error("{path}: {what} (run `grains run` first, or pass the folder it wrote)")]
    Missing { path: PathBuf, what: String },
    /// A file in the run folder could not be understood.
    #[error("{path}: {what}")]
    Format { path: PathBuf, what: String },
    /// An I/O error, with what was being done.
    #[error("{what}: {source}")]
    Io { what: String, source: std::io::Error },
    /// A bad option value.
    #[error("{0}")]
    Usage(String),
    /// An external program (ffmpeg, …) failed.
    #[error("{0}")]
    External(String),
    /// The scene copy in the run folder is not a valid scene.
    #[error("{0}")]
    Scene(#[from] grains_core::SceneError),
}

impl PostError {
    /// An I/O error with what was being done.
    pub fn io(what: impl Into<String>, source: std::io::Error) -> PostError {
        PostError::Io { what: what.into(), source }
    }
}
