//! The tutorial's two moments, found in a one-particle run's statistics: t₁, when sliding ends and
//! rolling starts (|v| = r|ω|), and t₂, when the sphere stops (|v| = 0).

use super::StatsRow;

/// Times of the phase changes of a one-particle run, s (`None`: not reached in the run).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Phases {
    /// End of sliding, start of pure rolling, s.
    pub t1: Option<f64>,
    /// The sphere stops, s.
    pub t2: Option<f64>,
}

/// Fraction of a quantity's largest value below which it counts as zero ("settled").
pub const SETTLED: f64 = 0.01;

/// Find t₁ and t₂ in `rows` for a sphere of radius `radius` (m), from the `mean_speed` (|v|, m/s) and
/// `mean_angular_speed` (|ω|, rad/s) columns.
///
/// - The slip speed s = |v| − r|ω| (m/s) falls linearly while the sphere slides and stays near 0 while
///   it rolls. t₁ is where s reaches 0: after the last row with s above [`SETTLED`] × its largest
///   value, the line through the rows just before is continued down to s = 0.
/// - t₂ is found the same way from |v| after t₁ (|v| falls linearly while the sphere rolls).
///
/// The extrapolation makes the times independent of the threshold: between rows they are exact for
/// a linear fall, where the first row under the threshold is late by threshold / slope.
pub fn detect_phases(rows: &[StatsRow], radius: f64) -> Phases {
    let t: Vec<f64> = rows.iter().map(|r| r.time).collect();
    let slip: Vec<f64> = rows.iter().map(|r| r.mean_speed - radius * r.mean_angular_speed).collect();
    let speed: Vec<f64> = rows.iter().map(|r| r.mean_speed).collect();
    let t1 = settle_time(&t, &slip, 0);
    let start = t1.map_or(0, |t1| t.partition_point(|&x| x < t1));
    let t2 = settle_time(&t, &speed, start);
    Phases { t1, t2 }
}

/// Time (s) at which `y` falls to zero for good, from index `start` on: None when `y` never rises
/// above the threshold, or is still above it at the last row.
fn settle_time(t: &[f64], y: &[f64], start: usize) -> Option<f64> {
    let n = t.len();
    if start >= n {
        return None;
    }
    let top = y[start..].iter().fold(0.0f64, |m, v| m.max(*v));
    if top <= 0.0 {
        return None;
    }
    let eps = SETTLED * top;
    // The last row above the threshold, and the first one after it (at or below it).
    let j = start + y[start..].iter().rposition(|&v| v > eps)?;
    if j + 1 >= n {
        return None;
    }
    // The straight line through row j and a row up to 10 rows before it (the fall is linear).
    let i = j.saturating_sub(10).max(start);
    let root = if i < j && y[j] < y[i] && t[j] > t[i] {
        let slope = (y[j] - y[i]) / (t[j] - t[i]);
        t[j] - y[j] / slope
    } else {
        t[j + 1]
    };
    Some(root.clamp(t[j], t[n - 1]))
}
