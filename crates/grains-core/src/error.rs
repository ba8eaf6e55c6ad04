//! Errors of a run: bad input, physics failures, I/O.

use std::fmt;

/// A physics failure that stops the run: the step, the particle and the cause.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicsError {
    /// Step at which it was detected.
    pub step: u64,
    /// Simulation time, s.
    pub time: f64,
    /// Particle index (scene order).
    pub particle: usize,
    /// What happened.
    pub cause: String,
}

impl fmt::Display for PhysicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "physics failure at step {} (t = {:.6e} s), particle {}: {}",
            self.step, self.time, self.particle, self.cause
        )
    }
}

impl std::error::Error for PhysicsError {}

/// Anything that stops a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Scene(#[from] crate::scene::SceneError),
    #[error("{0}")]
    Physics(#[from] PhysicsError),
    #[error("{what}: {source}")]
    Io { what: String, source: std::io::Error },
    #[error("{0}")]
    Unstable(String),
    /// Stopped by SIGINT or SIGTERM after a checkpoint; the message says how to resume.
    #[error("{message}")]
    Interrupted { signal: i32, message: String },
    /// A checkpoint or run folder that cannot be resumed.
    #[error("{0}")]
    Resume(String),
    /// The run folder cannot be used as it is: in use by another run, holding an earlier run or
    /// files grains did not write ([`crate::output::folder::claim`]).
    #[error("{0}")]
    Folder(String),
}

impl RunError {
    /// An I/O error with what was being done.
    pub fn io(what: impl Into<String>, source: std::io::Error) -> RunError {
        RunError::Io { what: what.into(), source }
    }
}
