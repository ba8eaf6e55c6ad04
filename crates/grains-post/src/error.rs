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
    /// The exit status `grains` gives for this error (README, "Exit status"): 2 for bad input (a
    /// missing or invalid run folder, a bad option value, a file that cannot be understood), 1 for
    /// anything else (an external program failing, an I/O error while working).
    pub fn exit_code(&self) -> u8 {
        match self {
            PostError::Missing { .. } | PostError::Format { .. } | PostError::Usage(_) | PostError::Scene(_) => 2,
            // An input file of the run that is gone or not text: the folder the user gave is bad.
            PostError::Io { what, source }
                if what.starts_with("reading ")
                    && matches!(source.kind(), std::io::ErrorKind::NotFound | std::io::ErrorKind::InvalidData) =>
            {
                2
            }
            PostError::Io { .. } | PostError::External(_) => 1,
        }
    }

    /// An I/O error with what was being done.
    pub fn io(what: impl Into<String>, source: std::io::Error) -> PostError {
        PostError::Io { what: what.into(), source }
    }
}
