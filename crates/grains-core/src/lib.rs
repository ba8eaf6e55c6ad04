//! grains-core: the discrete element method engine of grains.
//!
//! Data flow (one module per stage):
//! `scene` (TOML) → `world` (particles as structure-of-arrays, walls, materials) → `step`:
//! `neighbour` (cell grid, Verlet list) → `contact` (geometry → normal → tangential → rolling) →
//! `integrate` → `output` (motion file, legacy VTK, VTP, statistics).
//! Physics follows `shared/spec/physics.md`; each function cites the section it implements.

pub mod checkpoint;
pub mod contact;
pub mod error;
pub mod faces;
pub mod frame;
pub mod geometry;
pub mod integrate;
pub mod math;
pub mod neighbour;
pub mod output;
pub mod profile;
pub mod progress;
pub mod run;
pub mod say;
pub mod scene;
pub mod sim;
pub mod wall;
pub mod wall_slots;
pub mod world;

pub use error::{PhysicsError, RunError};
pub use frame::{ContactFrame, Frame, WallShape};
pub use scene::{Scene, SceneError};
pub use sim::Simulation;

/// The version of grains, as written into run logs and file headers.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
