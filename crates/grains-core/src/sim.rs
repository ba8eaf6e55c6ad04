//! (being written)
pub struct Simulation;
