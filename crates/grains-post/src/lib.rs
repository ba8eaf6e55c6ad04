//! grains-post: what happens after a run — reading the run folder, plots, the built-in renderer,
//! ParaView and Blender export. Every command works on the folder `grains run` wrote.

pub mod error;
pub mod field;
pub mod frames;
pub mod gltf;
pub mod paraview;
pub mod plot;
pub mod render;
pub mod repose;

pub use error::PostError;
pub use field::{ColorField, RunSurvey};
pub use frames::RunDir;
