//! Reading a run folder: the scene copy and the `.vtp` frame series listed in `particles.pvd`.
//! (API fixed; implementation being written.)

use crate::PostError;
use grains_core::{Frame, Scene, WallShape};
use std::path::{Path, PathBuf};

/// One frame listed in the run folder.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameEntry {
    /// Simulation time, s.
    pub time: f64,
    /// The frame file.
    pub path: PathBuf,
}

/// A run folder written by `grains run`.
#[derive(Debug, Clone)]
pub struct RunDir {
    /// The folder.
    pub dir: PathBuf,
    /// The scene, read from `DIR/scene.toml`.
    pub scene: Scene,
    /// Frames in time order.
    pub frames: Vec<FrameEntry>,
}

impl RunDir {
    /// Open a run folder: read `scene.toml` and list the frames.
    pub fn open(dir: &Path) -> Result<RunDir, PostError> {
        Err(PostError::Missing { path: dir.to_path_buf(), what: "reader not written yet".into() })
    }

    /// Read frame `i` (index into [`RunDir::frames`]).
    pub fn read_frame(&self, i: usize) -> Result<Frame, PostError> {
        Err(PostError::Missing { path: self.frames[i].path.clone(), what: "reader not written yet".into() })
    }

    /// The walls of the scene.
    pub fn walls(&self) -> Vec<WallShape> {
        self.scene.wall_shapes()
    }
}
