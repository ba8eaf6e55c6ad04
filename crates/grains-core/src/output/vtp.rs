//! Binary VTK XML PolyData (`.vtp`) frames and `.pvd` collections. (Being written.)
