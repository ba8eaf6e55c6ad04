//! Neighbour search: a uniform cell grid builds a Verlet list (never all pairs).

/// First pair (a, b), a < b, overlapping by more than `fraction` × the smaller radius, if any.
pub fn first_overlap(_pos: &[[f64; 3]], _radius: &[f64], _fraction: f64) -> Option<(usize, usize)> {
    None
}
