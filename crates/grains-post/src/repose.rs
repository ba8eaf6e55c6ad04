//! Angle of repose of a heap (`grains repose DIR`): the heap's surface is the highest particle top
//! in each radial bin about the heap's axis (vertical, +z up, through the particles' mean x, y);
//! a least-squares line of that height against the bin's mid radius, over the bins whose height
//! lies in the middle half of the heap (25 % to 75 % of the way from its base, the lowest particle
//! bottom, to its top), gives the slope; the angle is atan(−slope), in degrees.

use crate::frames::RunDir;
use crate::PostError;
use std::path::PathBuf;

/// The fitted heap.
#[derive(Debug, Clone, PartialEq)]
pub struct Repose {
    /// Angle of repose, degrees.
    pub angle_deg: f64,
    /// Height of the heap's top above its base, m.
    pub height: f64,
    /// Radial bins used in the fit.
    pub bins_used: usize,
    /// Width of a radial bin, m (the mean particle diameter).
    pub bin_width: f64,
}

/// The angle of repose of particles at `positions` (m) with `radii` (m), gravity along −z.
/// Particles whose bottom is below `base` (m), when given, are left out (those that fell off).
pub fn angle_of_repose(positions: &[[f64; 3]], radii: &[f64], base: Option<f64>) -> Result<Repose, String> {
    if radii.len() != positions.len() {
        return Err("positions and radii differ in length".into());
    }
    let keep: Vec<usize> =
        (0..positions.len()).filter(|&i| base.is_none_or(|b| positions[i][2] - radii[i] >= b - 1e-9)).collect();
    let positions: Vec<[f64; 3]> = keep.iter().map(|&i| positions[i]).collect();
    let radii: Vec<f64> = keep.iter().map(|&i| radii[i]).collect();
    let n = positions.len();
    if n < 10 {
        return Err(format!("{n} particles: too few for a heap"));
    }
    let (cx, cy) = positions.iter().fold((0.0, 0.0), |(x, y), p| (x + p[0] / n as f64, y + p[1] / n as f64));
    let bin_width = 2.0 * radii.iter().sum::<f64>() / n as f64;
    let rho: Vec<f64> = positions.iter().map(|p| ((p[0] - cx).powi(2) + (p[1] - cy).powi(2)).sqrt()).collect();
    let nbins = (rho.iter().cloned().fold(0.0, f64::max) / bin_width) as usize + 1;
    let mut top = vec![f64::NEG_INFINITY; nbins];
    for i in 0..n {
        let b = (rho[i] / bin_width) as usize;
        top[b] = top[b].max(positions[i][2] + radii[i]);
    }
    let base = (0..n).map(|i| positions[i][2] - radii[i]).fold(f64::INFINITY, f64::min);
    let peak = top.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let height = peak - base;
    let (lo, hi) = (base + 0.25 * height, base + 0.75 * height);
    let pts: Vec<(f64, f64)> = top
        .iter()
        .enumerate()
        .filter(|(_, &h)| h >= lo && h <= hi)
        .map(|(b, &h)| ((b as f64 + 0.5) * bin_width, h))
        .collect();
    if pts.len() < 3 {
        return Err(format!("only {} radial bins on the heap's slope: not a heap?", pts.len()));
    }
    let m = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / m, sy / m);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = sxy / sxx;
    Ok(Repose { angle_deg: (-slope).atan().to_degrees(), height, bins_used: pts.len(), bin_width })
}

/// Options of `grains repose`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReposeArgs {
    /// The run folder written by `grains run`.
    pub dir: PathBuf,
    /// Height of the heap's floor, m: particles below it (fallen off) are left out. Default: keep all.
    #[arg(long)]
    pub base: Option<f64>,
}

/// Print the angle of repose of the run folder's last frame.
pub fn run(args: &ReposeArgs) -> Result<(), PostError> {
    let run = RunDir::open(&args.dir)?;
    let last = run.frames.len() - 1;
    let f = run.read_frame(last)?;
    let r = angle_of_repose(&f.position, &f.radius, args.base)
        .map_err(|what| PostError::Format { path: run.frames[last].path.clone(), what })?;
    grains_core::say!(
        "angle of repose {:.1}° at t = {} s ({} particles; heap {:.2} mm high, {} bins of {:.2} mm fitted)",
        r.angle_deg,
        f.time,
        f.position.len(),
        r.height * 1e3,
        r.bins_used,
        r.bin_width * 1e3
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic cone: particles of radius r on a square grid whose tops lie on z = H − ρ tan θ,
    /// three layers deep, on a base at z = 0.
    fn cone(theta_deg: f64, r: f64) -> (Vec<[f64; 3]>, Vec<f64>) {
        let (t, big_r) = (theta_deg.to_radians().tan(), 0.03);
        let h = big_r * t;
        let (mut p, mut rad) = (Vec::new(), Vec::new());
        let k = (big_r / (2.0 * r)) as i64;
        for i in -k..=k {
            for j in -k..=k {
                let (x, y) = (i as f64 * 2.0 * r, j as f64 * 2.0 * r);
                let top = h - (x * x + y * y).sqrt() * t;
                if top < 2.0 * r {
                    continue;
                }
                for layer in 0..3 {
                    let z = top - r - layer as f64 * 2.0 * r;
                    if z - r >= 0.0 {
                        p.push([x + 0.01, y - 0.02, z]);
                        rad.push(r);
                    }
                }
            }
        }
        (p, rad)
    }

    #[test]
    fn a_synthetic_cone_gives_its_angle_within_one_degree() {
        for theta in [20.0, 30.0, 40.0] {
            let (p, r) = cone(theta, 1e-3);
            let got = angle_of_repose(&p, &r, None).unwrap();
            assert!((got.angle_deg - theta).abs() < 1.0, "θ = {theta}°: got {got:?}");
        }
    }

    #[test]
    fn particles_below_the_base_are_left_out() {
        let (mut p, mut r) = cone(30.0, 1e-3);
        for i in 0..200 {
            p.push([0.05 + (i % 20) as f64 * 2e-3, (i / 20) as f64 * 2e-3, -0.049]);
            r.push(1e-3);
        }
        let got = angle_of_repose(&p, &r, Some(0.0)).unwrap();
        assert!((got.angle_deg - 30.0).abs() < 1.0, "{got:?}");
    }

    #[test]
    fn a_flat_layer_is_not_a_heap() {
        let p: Vec<[f64; 3]> = (0..100).map(|i| [(i % 10) as f64 * 2e-3, (i / 10) as f64 * 2e-3, 1e-3]).collect();
        assert!(angle_of_repose(&p, &[1e-3; 100], None).is_err());
    }
}
