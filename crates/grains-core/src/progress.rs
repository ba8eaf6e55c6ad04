//! Progress of a run for batch jobs: status lines and an ETA that follows the run's current speed.
//!
//! A DEM run is cheap at the start (particles falling freely, few contacts) and dearer once packed;
//! an ETA from the average speed since the start is then far too low (issue 9: about 3× on the
//! throughput deck). [`Eta`] uses the speed over the recent part of the run instead.

use std::collections::VecDeque;

/// Estimates the time left from the speed over the last [`Eta::WINDOW`] of the wall time so far.
#[derive(Debug, Clone, Default)]
pub struct Eta {
    /// (wall time s, step) samples, oldest first.
    samples: VecDeque<(f64, u64)>,
}

impl Eta {
    /// Share of the elapsed wall time the speed is measured over.
    pub const WINDOW: f64 = 0.25;

    /// Record that `step` was reached at wall time `wall` (s since the run, or this part of it,
    /// began).
    pub fn record(&mut self, wall: f64, step: u64) {
        self.samples.push_back((wall, step));
        // Keep what the window needs, and at least two samples.
        while self.samples.len() > 2 && self.samples[1].0 < wall * (1.0 - Self::WINDOW) {
            self.samples.pop_front();
        }
    }

    /// Steps per second over the window (`None` before two samples).
    pub fn rate(&self) -> Option<f64> {
        let (&(t0, s0), &(t1, s1)) = (self.samples.front()?, self.samples.back()?);
        (t1 > t0 && s1 > s0).then(|| (s1 - s0) as f64 / (t1 - t0))
    }

    /// Seconds left to reach step `total`.
    pub fn seconds_left(&self, total: u64) -> Option<f64> {
        let &(_, now) = self.samples.back()?;
        Some(total.saturating_sub(now) as f64 / self.rate()?)
    }
}

/// A duration for people: `42 s`, `3 min 05 s`, `2 h 07 min`, `3 d 04 h`.
pub fn human_duration(seconds: f64) -> String {
    if !seconds.is_finite() || seconds < 0.0 {
        return "?".into();
    }
    let s = seconds.round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        3600..86400 => format!("{} h {:02} min", s / 3600, s % 3600 / 60),
        _ => format!("{} d {:02} h", s / 86400, s % 86400 / 3600),
    }
}

/// One status line, as LIGGGHTS prints every N steps: step, simulated time (s), speed (steps/s), ETA,
/// particles, contacts and the largest overlap (m).
pub struct Status {
    /// Steps done.
    pub step: u64,
    /// Steps of the run.
    pub steps: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Steps per second lately.
    pub rate: Option<f64>,
    /// Seconds left.
    pub eta: Option<f64>,
    /// Particles now.
    pub particles: usize,
    /// Particle–particle and particle–wall contacts now.
    pub contacts: u64,
    /// Largest overlap now, m.
    pub max_overlap: f64,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let pct = if self.steps > 0 { 100.0 * self.step as f64 / self.steps as f64 } else { 100.0 };
        write!(
            f,
            "step {}/{} ({pct:.1} %)  t = {:.6e} s  {} steps/s  eta {}  particles {}  contacts {}  max overlap {:.3e} m",
            self.step,
            self.steps,
            self.time,
            self.rate.map_or("?".to_string(), |r| format!("{r:.0}")),
            self.eta.map_or("?".to_string(), human_duration),
            self.particles,
            self.contacts,
            self.max_overlap
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wall time at each step of a run whose steps cost `cost(step)` seconds.
    fn clock(steps: u64, cost: impl Fn(u64) -> f64) -> Vec<f64> {
        let mut t = 0.0;
        (0..=steps)
            .map(|s| {
                let now = t;
                t += cost(s);
                now
            })
            .collect()
    }

    /// Issue 9: "an ETA right within 20 % after the first 5 % of the run". A run whose first 3 % of
    /// steps (free fall) cost a sixth of the later ones, sampled every 1 % of the steps: from 5 %
    /// on, the windowed ETA is within 20 % of the true time left; the ETA from the average speed
    /// since the start (what the progress bar gave) is not.
    #[test]
    fn the_eta_is_within_20_percent_after_5_percent_of_a_run_that_slows_down() {
        let steps = 10_000u64;
        let cost = |s: u64| if s < 300 { 1e-3 } else { 6e-3 };
        let wall = clock(steps, cost);
        let total = wall[steps as usize];
        let mut eta = Eta::default();
        let mut worst_average: f64 = 0.0;
        for s in (0..=steps).step_by(100) {
            let now = wall[s as usize];
            eta.record(now, s);
            if s < steps / 20 || s == steps {
                continue;
            }
            let truth = total - now;
            let got = eta.seconds_left(steps).unwrap();
            assert!((got - truth).abs() <= 0.2 * truth, "step {s}: eta {got:.2} s, truly {truth:.2} s");
            let average = (steps - s) as f64 / (s as f64 / now);
            worst_average = worst_average.max((average - truth).abs() / truth);
        }
        assert!(worst_average > 0.2, "the average-speed ETA was good enough ({worst_average}): the test shows nothing");
    }

    /// A steady run: the ETA is the exact time left.
    #[test]
    fn a_steady_run_gets_the_exact_eta() {
        let mut eta = Eta::default();
        for s in 0..=50u64 {
            eta.record(s as f64 * 0.5, s * 10);
        }
        // 500 steps done at 20 steps/s; 500 left.
        assert!((eta.rate().unwrap() - 20.0).abs() < 1e-9);
        assert!((eta.seconds_left(1000).unwrap() - 25.0).abs() < 1e-9);
    }

    #[test]
    fn durations_read_as_people_write_them() {
        assert_eq!(human_duration(42.4), "42 s");
        assert_eq!(human_duration(185.0), "3 min 05 s");
        assert_eq!(human_duration(2.0 * 3600.0 + 7.0 * 60.0), "2 h 07 min");
        assert_eq!(human_duration(3.0 * 86400.0 + 4.0 * 3600.0), "3 d 04 h");
        assert_eq!(human_duration(f64::NAN), "?");
    }
}
