//! Observers: the files a run writes into its folder.
//!
//! Run folder layout (`grains run SCENE --out DIR`):
//! - `motion_data.txt` — the tutorial's motion file (`step,time,radius,x,y,z,rx,ry,rz`, plus `id`).
//! - `output/ptcl_NNNN.vtk` + `output/ptcl.vtk.series` — legacy ASCII VTK frames with real times.
//! - `particles/particles_NNNN.vtp` + `particles.pvd` — binary VTK XML frames (all per-particle data).
//! - `walls/walls_NNNN.vtp` + `walls.pvd` — the walls as finite quads around the particles.
//! - `stats.csv` — per-step statistics (energies, speeds, contacts).
//! - `scene.toml` — a copy of the scene; `run.log` — version, wall time, steps/s.
//!
//! Every file is written to a temporary name and renamed, so no reader ever sees half a file.

pub mod atomic;
pub mod legacy_vtk;
pub mod motion;
pub mod pyfloat;
pub mod run_dir;
pub mod vtp;
