//! Cohesion models (physics.md, "Cohesion"): SJKR, an attraction k_c A added to the normal force, and
//! JKR, which replaces the Hertz force and holds a contact beyond touching.

pub mod jkr;
pub mod sjkr;
