//! Tangential force models: a spring with history and a Coulomb limit (physics.md, "Tangential force";
//! Cundall & Strack 1979). The spring each contact keeps means a displacement δ_t (m) for the linear
//! spring and an elastic force F_s (N) for Mindlin's incremental one.

pub mod linear;
pub mod mindlin;

use crate::math::V3;

/// Rotate the stored spring into the tangent plane of the current normal `n`, keeping its length
/// (the contact frame turns as the particles move).
#[inline(always)]
pub fn rotate_into_plane(spring: V3, n: V3) -> V3 {
    let len2 = spring.length_squared();
    if len2 == 0.0 {
        return spring;
    }
    let along = spring.dot(n);
    let projected = spring - n * along;
    // |projected|² = len2 (1 − ε), ε = along²/len2: the factor back to the old length is (1 − ε)^{−1/2}.
    // A contact frame turns by far less than 1e-3 rad a step, so ε < 1e-6 and the series
    // 1 + ε/2 + 3ε²/8 is exact to rounding (next term 5ε³/16 < 4e-19); √ otherwise.
    let eps = along * along / len2;
    if eps < 1e-6 {
        return projected * (1.0 + eps * (0.5 + 0.375 * eps));
    }
    let plen2 = projected.length_squared();
    if plen2 == 0.0 {
        return V3::ZERO;
    }
    projected * (len2 / plen2).sqrt()
}

/// The Coulomb limit: `None` while |F_trial| ≤ μ|F_n| (`limit`, N) sticks, else the sliding force of
/// magnitude μ|F_n| along the trial force (N).
#[inline(always)]
pub fn slide(trial: V3, limit: f64) -> Option<V3> {
    // Compared squared: a sticking contact needs no square root.
    let mag2 = trial.length_squared();
    if mag2 <= limit * limit {
        return None;
    }
    Some(trial * (limit / mag2.sqrt()))
}
