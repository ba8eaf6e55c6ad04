//! Size distributions: the `size` key of `[[lattice]]`, `[[fill]]` and `[[pour]]`, their sampling and
//! the size report (asked vs inserted).
//!
//! Sampling uses [`crate::math::SplitMix64`] and only +, −, ×, ÷, √ and the bit-exact [`det_ln`] /
//! [`det_exp`] below (no platform `libm`), so the same seed gives the same radii on every platform and
//! with every crate version.

use super::keys::Tbl;
use crate::math::SplitMix64;
use crate::scene::locate::range_message;
use crate::scene::SceneError;

/// A checked size distribution of radii (m).
#[derive(Debug, Clone, PartialEq)]
pub enum SizeDist {
    /// Every radius the same.
    Constant(f64),
    /// Uniform in [min, max].
    Uniform {
        /// Smallest radius, m.
        min: f64,
        /// Largest radius, m.
        max: f64,
    },
    /// Normal (mean, std) truncated to [min, max].
    Normal {
        /// Mean of the untruncated normal, m.
        mean: f64,
        /// Standard deviation of the untruncated normal, m.
        std: f64,
        /// Lower bound, m (> 0).
        min: f64,
        /// Upper bound, m.
        max: f64,
    },
    /// ln r normal with median exp(μ) and standard deviation `sigma`, truncated to [min, max].
    LogNormal {
        /// Median of the untruncated distribution, m.
        median: f64,
        /// Standard deviation of ln r.
        sigma: f64,
        /// Lower bound, m.
        min: f64,
        /// Upper bound, m.
        max: f64,
    },
    /// A list of radii with number fractions (normalised, summing to 1).
    Discrete {
        /// Radii, m.
        radii: Vec<f64>,
        /// Number fraction of each radius.
        number_fractions: Vec<f64>,
        /// The fractions were given as mass fractions (for the report).
        by_mass: bool,
    },
}

// ---------------------------------------------------------------------------------------------
// Bit-exact elementary functions (only IEEE-exact operations).

/// ln 2 split as in fdlibm: the high part has 32 trailing zero bits, so k · LN2_HI is exact.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);

/// ln x for x > 0, to a few ulp, computed with +, −, ×, ÷ only (the same bits on every platform).
pub fn det_ln(x: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return f64::NEG_INFINITY;
    }
    if x.is_infinite() {
        return x;
    }
    // x = m · 2^e, m in [√½, √2).
    let (mut m, mut e) = {
        let bits = x.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as i64;
        if exp == 0 {
            // Subnormal: scale up first.
            let y = x * (1u64 << 54) as f64;
            let b = y.to_bits();
            (f64::from_bits((b & !(0x7ffu64 << 52)) | (1023u64 << 52)), ((b >> 52) & 0x7ff) as i64 - 1023 - 54)
        } else {
            (f64::from_bits((bits & !(0x7ffu64 << 52)) | (1023u64 << 52)), exp - 1023)
        }
    };
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    // 2 atanh(s) = 2 (s + s³/3 + s⁵/5 + …), |s| ≤ 0.1716: the s^23 term is below 1e-17 relative.
    let mut term = s;
    let mut sum = 0.0;
    let mut k = 1.0;
    for _ in 0..12 {
        sum += term / k;
        term *= s2;
        k += 2.0;
    }
    let e = e as f64;
    e * LN2_HI + (2.0 * sum + e * LN2_LO)
}

/// e^x to a few ulp, with +, −, ×, ÷ only (the same bits on every platform).
pub fn det_exp(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x > 709.7 {
        return f64::INFINITY;
    }
    if x < -745.0 {
        return 0.0;
    }
    let k = (x / std::f64::consts::LN_2).round();
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // Taylor series in Horner form, |r| ≤ 0.347: 18 terms reach 1e-20.
    let mut sum = 1.0;
    for n in (1..18).rev() {
        sum = 1.0 + r / n as f64 * sum;
    }
    // Multiply by 2^k in two steps (k may be outside the normal exponent range for one).
    let k = k as i64;
    let half = k / 2;
    let p = |j: i64| f64::from_bits(((1023 + j) as u64) << 52);
    sum * p(half) * p(k - half)
}

/// A standard normal deviate (Marsaglia's polar method; bit-exact).
pub(crate) fn std_normal(rng: &mut SplitMix64) -> f64 {
    loop {
        let u = 2.0 * rng.next_f64() - 1.0;
        let v = 2.0 * rng.next_f64() - 1.0;
        let s = u * u + v * v;
        if s > 0.0 && s < 1.0 {
            return u * (-2.0 * det_ln(s) / s).sqrt();
        }
    }
}

/// The complementary error function (Numerical Recipes' `erfcc`, fractional error < 1.2e-7).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let ans = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 {
        ans
    } else {
        2.0 - ans
    }
}

/// Standard normal cumulative distribution Φ.
pub(crate) fn phi_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// Standard normal density φ.
pub(crate) fn phi_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

// ---------------------------------------------------------------------------------------------
// Checking.

fn one_of(t: &Tbl, dist: &str) -> Result<(), SceneError> {
    let allowed: &[&str] = match dist {
        "constant" => &["distribution", "radius"],
        "uniform" => &["distribution", "min", "max"],
        "normal" => &["distribution", "mean", "std", "min", "max"],
        "lognormal" => &["distribution", "median", "sigma", "min", "max"],
        _ => &["distribution", "radii", "number_fractions", "mass_fractions"],
    };
    t.allow(allowed, &format!("a {dist} size distribution"))
}

/// Read the `size` key of `parent` (a number or a distribution table); `None` when absent.
pub(crate) fn parse_size(parent: &Tbl, key: &'static str) -> Result<Option<SizeDist>, SceneError> {
    match parent.t.get(key) {
        None => return Ok(None),
        Some(toml::Value::Float(_)) | Some(toml::Value::Integer(_)) => {
            let r = parent.req_pos(key, "size")?;
            return Ok(Some(SizeDist::Constant(parent.ctx.radius(&parent.at(key), r)?)));
        }
        _ => {}
    }
    let t = parent.sub(key)?.expect("present");
    let dist = t.string("distribution")?.ok_or_else(|| {
        t.err(
            "",
            "a size table needs `distribution`: \"constant\", \"uniform\", \"normal\", \"lognormal\" or \"discrete\"",
        )
    })?;
    let dist = match dist {
        "log-normal" | "log_normal" => "lognormal",
        d => d,
    };
    let what = format!("a {dist} size distribution");
    let d = match dist {
        "constant" => {
            one_of(&t, dist)?;
            SizeDist::Constant(t.req_pos("radius", &what)?)
        }
        "uniform" => {
            one_of(&t, dist)?;
            let min = t.req_pos("min", &what)?;
            let max = t.req_pos("max", &what)?;
            if max <= min {
                return Err(t.err("max", format!("max ({max}) must be > min ({min})")));
            }
            SizeDist::Uniform { min, max }
        }
        "normal" => {
            one_of(&t, dist)?;
            let mean = t.req_pos("mean", &what)?;
            let std = t.req_pos("std", &what)?;
            let min = match t.num("min")? {
                Some(m) => m,
                None => {
                    let m = mean - 3.0 * std;
                    if m <= 0.0 {
                        return Err(t.err(
                            "std",
                            format!(
                                "the default min = mean − 3 std = {m:.4e} is not > 0: give `min` (> 0) \
                                 explicitly"
                            ),
                        ));
                    }
                    m
                }
            };
            if min <= 0.0 {
                return Err(t.err("min", format!("min must be > 0 (radii are positive), got {min}")));
            }
            let max = t.num("max")?.unwrap_or(mean + 3.0 * std);
            if max <= min {
                return Err(t.err("max", format!("max ({max}) must be > min ({min})")));
            }
            let kept = phi_cdf((max - mean) / std) - phi_cdf((min - mean) / std);
            if kept < 1e-3 {
                return Err(t.err(
                    "min",
                    format!(
                        "[min, max] = [{min}, {max}] holds only {kept:.2e} of the normal distribution; at least 1e-3"
                    ),
                ));
            }
            SizeDist::Normal { mean, std, min, max }
        }
        "lognormal" => {
            one_of(&t, dist)?;
            let median = t.req_pos("median", &what)?;
            let sigma = t.req_pos("sigma", &what)?;
            let min = t.num("min")?.unwrap_or(median * (-3.0 * sigma).exp());
            if min <= 0.0 {
                return Err(t.err("min", format!("min must be > 0 (radii are positive), got {min}")));
            }
            let max = t.num("max")?.unwrap_or(median * (3.0 * sigma).exp());
            if max <= min {
                return Err(t.err("max", format!("max ({max}) must be > min ({min})")));
            }
            let m = median.ln();
            let kept = phi_cdf((max.ln() - m) / sigma) - phi_cdf((min.ln() - m) / sigma);
            if kept < 1e-3 {
                return Err(t.err(
                    "min",
                    format!(
                        "[min, max] = [{min}, {max}] holds only {kept:.2e} of the log-normal distribution; at least 1e-3"
                    ),
                ));
            }
            SizeDist::LogNormal { median, sigma, min, max }
        }
        "discrete" => {
            one_of(&t, dist)?;
            let radii = t.nums("radii")?.ok_or_else(|| t.err("", format!("{what} needs `radii`")))?;
            if radii.is_empty() {
                return Err(t.err("radii", "radii must list at least one radius"));
            }
            if let Some(r) = radii.iter().find(|r| **r <= 0.0) {
                return Err(t.err("radii", format!("every radius must be > 0, got {r}")));
            }
            let (key, fr, by_mass) = match (t.nums("number_fractions")?, t.nums("mass_fractions")?) {
                (Some(f), None) => ("number_fractions", f, false),
                (None, Some(f)) => ("mass_fractions", f, true),
                (Some(_), Some(_)) => {
                    return Err(t.err("mass_fractions", "give number_fractions or mass_fractions, not both"));
                }
                (None, None) => {
                    return Err(t.err("", format!("{what} needs `number_fractions` or `mass_fractions`")));
                }
            };
            if fr.len() != radii.len() {
                return Err(t.err(
                    key,
                    format!("{key} has {} entries but radii has {}: one fraction per radius", fr.len(), radii.len()),
                ));
            }
            if let Some(f) = fr.iter().find(|f| **f < 0.0) {
                return Err(t.err(key, format!("fractions must be ≥ 0, got {f}")));
            }
            let n: Vec<f64> =
                if by_mass { fr.iter().zip(&radii).map(|(w, r)| w / (r * r * r)).collect() } else { fr.clone() };
            let sum: f64 = n.iter().sum();
            if !(sum > 0.0 && sum.is_finite()) {
                return Err(t.err(key, "the fractions must not all be 0"));
            }
            SizeDist::Discrete { radii, number_fractions: n.iter().map(|x| x / sum).collect(), by_mass }
        }
        other => {
            return Err(t.err(
                "distribution",
                format!("unknown distribution `{other}`; allowed: constant, uniform, normal, lognormal, discrete"),
            ));
        }
    };
    // Every radius the distribution can give must be one a particle may have (issue 9, B13).
    let (lo, hi) = (d.min_radius(), d.max_radius());
    let (p, q) = (crate::scene::particles::MIN_RADIUS, crate::scene::particles::MAX_RADIUS);
    if !(lo >= p && hi <= q) {
        let bad = if lo < p { lo } else { hi };
        return Err(t.err(
            "",
            format!(
                "{} (this distribution gives radii in [{lo:e}, {hi:e}] m)",
                range_message("radius", bad, p, q, "m")
            ),
        ));
    }
    Ok(Some(d))
}

// ---------------------------------------------------------------------------------------------
// Sampling and moments.

impl SizeDist {
    /// Smallest radius the distribution can give, m.
    pub fn min_radius(&self) -> f64 {
        match self {
            SizeDist::Constant(r) => *r,
            SizeDist::Uniform { min, .. } | SizeDist::Normal { min, .. } | SizeDist::LogNormal { min, .. } => *min,
            SizeDist::Discrete { radii, number_fractions, .. } => radii
                .iter()
                .zip(number_fractions)
                .filter(|(_, f)| **f > 0.0)
                .map(|(r, _)| *r)
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Largest radius the distribution can give, m.
    pub fn max_radius(&self) -> f64 {
        match self {
            SizeDist::Constant(r) => *r,
            SizeDist::Uniform { max, .. } | SizeDist::Normal { max, .. } | SizeDist::LogNormal { max, .. } => *max,
            SizeDist::Discrete { radii, number_fractions, .. } => {
                radii.iter().zip(number_fractions).filter(|(_, f)| **f > 0.0).map(|(r, _)| *r).fold(0.0, f64::max)
            }
        }
    }

    /// One radius, m.
    pub fn sample(&self, rng: &mut SplitMix64) -> f64 {
        match self {
            SizeDist::Constant(r) => *r,
            SizeDist::Uniform { min, max } => min + (max - min) * rng.next_f64(),
            SizeDist::Normal { mean, std, min, max } => loop {
                // Rejection: at least 1e-3 of the draws are kept (checked).
                let r = mean + std * std_normal(rng);
                if r >= *min && r <= *max {
                    return r;
                }
            },
            SizeDist::LogNormal { median, sigma, min, max } => {
                let m = det_ln(*median);
                let (lo, hi) = (det_ln(*min), det_ln(*max));
                loop {
                    let y = m + sigma * std_normal(rng);
                    if y >= lo && y <= hi {
                        return det_exp(y).clamp(*min, *max);
                    }
                }
            }
            SizeDist::Discrete { radii, number_fractions, .. } => {
                let u = rng.next_f64();
                let mut c = 0.0;
                for (r, f) in radii.iter().zip(number_fractions) {
                    c += f;
                    if u < c && *f > 0.0 {
                        return *r;
                    }
                }
                // Rounding left u ≥ the last cumulative sum: the last radius with a fraction.
                radii.iter().zip(number_fractions).rev().find(|(_, f)| **f > 0.0).map(|(r, _)| *r).unwrap_or(radii[0])
            }
        }
    }

    /// E[r^k] of the (truncated) distribution, k = 0..=4, analytic.
    pub fn moment(&self, k: u32) -> f64 {
        let kf = k as f64;
        match self {
            SizeDist::Constant(r) => r.powi(k as i32),
            SizeDist::Uniform { min, max } => (max.powf(kf + 1.0) - min.powf(kf + 1.0)) / ((kf + 1.0) * (max - min)),
            SizeDist::Normal { mean, std, min, max } => {
                // Moments of the standard normal truncated to [a, b]: m_0 = 1,
                // m_j = (j−1) m_{j−2} + (a^{j−1} φ(a) − b^{j−1} φ(b)) / Z; then expand (μ + σ z)^k.
                let (a, b) = ((min - mean) / std, (max - mean) / std);
                let z = phi_cdf(b) - phi_cdf(a);
                let mut m = [0.0f64; 5];
                m[0] = 1.0;
                for j in 1..=4usize {
                    let prev2 = if j >= 2 { m[j - 2] } else { 0.0 };
                    m[j] = (j as f64 - 1.0) * prev2
                        + (a.powi(j as i32 - 1) * phi_pdf(a) - b.powi(j as i32 - 1) * phi_pdf(b)) / z;
                }
                let binom = |n: u32, j: u32| -> f64 { (1..=j).map(|i| (n - j + i) as f64 / i as f64).product() };
                (0..=k).map(|j| binom(k, j) * mean.powi((k - j) as i32) * std.powi(j as i32) * m[j as usize]).sum()
            }
            SizeDist::LogNormal { median, sigma, min, max } => {
                let mu = median.ln();
                let (a, b) = ((min.ln() - mu) / sigma, (max.ln() - mu) / sigma);
                let z = phi_cdf(b) - phi_cdf(a);
                (kf * mu + 0.5 * kf * kf * sigma * sigma).exp() * (phi_cdf(b - kf * sigma) - phi_cdf(a - kf * sigma))
                    / z
            }
            SizeDist::Discrete { radii, number_fractions, .. } => {
                radii.iter().zip(number_fractions).map(|(r, f)| f * r.powi(k as i32)).sum()
            }
        }
    }

    /// Unnormalised density of r (continuous kinds).
    fn density(&self, r: f64) -> f64 {
        match self {
            SizeDist::Uniform { .. } => 1.0,
            SizeDist::Normal { mean, std, .. } => (-0.5 * ((r - mean) / std).powi(2)).exp(),
            SizeDist::LogNormal { median, sigma, .. } => (-0.5 * ((r / median).ln() / sigma).powi(2)).exp() / r,
            _ => 0.0,
        }
    }

    /// A short description for the report.
    pub fn describe(&self) -> String {
        match self {
            SizeDist::Constant(r) => format!("radius {r:.4e} m"),
            SizeDist::Uniform { min, max } => format!("uniform radius in [{min:.4e}, {max:.4e}] m"),
            SizeDist::Normal { mean, std, min, max } => {
                format!("normal radius mean {mean:.4e} std {std:.4e} truncated to [{min:.4e}, {max:.4e}] m")
            }
            SizeDist::LogNormal { median, sigma, min, max } => format!(
                "log-normal radius median {median:.4e} m σ(ln r) {sigma:.4} truncated to [{min:.4e}, {max:.4e}] m"
            ),
            SizeDist::Discrete { radii, number_fractions, by_mass } => {
                let list: Vec<String> = radii
                    .iter()
                    .zip(number_fractions)
                    .map(|(r, f)| {
                        let m = f * r.powi(3) / self.moment(3);
                        format!("{r:.4e} m × {f:.4} by number ({m:.4} by mass)")
                    })
                    .collect();
                format!("discrete radii{}: {}", if *by_mass { " (given by mass)" } else { "" }, list.join(", "))
            }
        }
    }

    /// Statistics (diameters) of the distribution asked: moments analytic, quantiles by quadrature of
    /// the density on 20,000 intervals (continuous kinds) or exact (discrete).
    pub fn stats(&self) -> SizeStats {
        let d_mean = 2.0 * self.moment(1);
        let d43 = 2.0 * self.moment(4) / self.moment(3);
        let (number, mass) = match self {
            SizeDist::Constant(r) => ([2.0 * r; 3], [2.0 * r; 3]),
            SizeDist::Discrete { radii, number_fractions, .. } => {
                let mut pairs: Vec<(f64, f64)> = radii.iter().cloned().zip(number_fractions.iter().cloned()).collect();
                pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
                let q = |w: &dyn Fn(f64, f64) -> f64, p: f64| {
                    let total: f64 = pairs.iter().map(|(r, f)| w(*r, *f)).sum();
                    let mut c = 0.0;
                    for (r, f) in &pairs {
                        c += w(*r, *f);
                        if c >= p * total * (1.0 - 1e-12) && *f > 0.0 {
                            return 2.0 * r;
                        }
                    }
                    2.0 * pairs.last().map(|x| x.0).unwrap_or(0.0)
                };
                let wn = |_r: f64, f: f64| f;
                let wm = |r: f64, f: f64| f * r * r * r;
                ([q(&wn, 0.1), q(&wn, 0.5), q(&wn, 0.9)], [q(&wm, 0.1), q(&wm, 0.5), q(&wm, 0.9)])
            }
            _ => {
                let (lo, hi) = (self.min_radius(), self.max_radius());
                const N: usize = 20_000;
                let h = (hi - lo) / N as f64;
                let r: Vec<f64> = (0..=N).map(|i| lo + h * i as f64).collect();
                let f: Vec<f64> = r.iter().map(|&x| self.density(x)).collect();
                let cum = |w: &dyn Fn(f64) -> f64| -> Vec<f64> {
                    let mut c = vec![0.0; N + 1];
                    for i in 0..N {
                        c[i + 1] = c[i] + 0.5 * h * (f[i] * w(r[i]) + f[i + 1] * w(r[i + 1]));
                    }
                    c
                };
                let quant = |c: &[f64], p: f64| -> f64 {
                    let target = p * c[N];
                    let i = c.partition_point(|&x| x < target).clamp(1, N);
                    let (c0, c1) = (c[i - 1], c[i]);
                    let t = if c1 > c0 { (target - c0) / (c1 - c0) } else { 0.0 };
                    2.0 * (r[i - 1] + t * h)
                };
                let cn = cum(&|_| 1.0);
                let cm = cum(&|x| x * x * x);
                (
                    [quant(&cn, 0.1), quant(&cn, 0.5), quant(&cn, 0.9)],
                    [quant(&cm, 0.1), quant(&cm, 0.5), quant(&cm, 0.9)],
                )
            }
        };
        SizeStats { count: None, d_mean, d43, number, mass }
    }
}

/// Size statistics, diameters in m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeStats {
    /// Number of particles (None for a distribution).
    pub count: Option<usize>,
    /// Number-weighted mean diameter, m.
    pub d_mean: f64,
    /// Mass-weighted mean diameter Σd⁴/Σd³ (D[4,3]), m.
    pub d43: f64,
    /// d10, d50, d90 by number, m.
    pub number: [f64; 3],
    /// d10, d50, d90 by mass, m.
    pub mass: [f64; 3],
}

/// Statistics of the radii actually inserted.
pub fn sample_stats(radii: &[f64]) -> SizeStats {
    let n = radii.len();
    if n == 0 {
        return SizeStats { count: Some(0), d_mean: 0.0, d43: 0.0, number: [0.0; 3], mass: [0.0; 3] };
    }
    let mut r: Vec<f64> = radii.to_vec();
    r.sort_by(|a, b| a.total_cmp(b));
    let s1: f64 = r.iter().sum();
    let s3: f64 = r.iter().map(|x| x * x * x).sum();
    let s4: f64 = r.iter().map(|x| x * x * x * x).sum();
    let qn = |p: f64| 2.0 * r[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
    let mut cm = Vec::with_capacity(n);
    let mut c = 0.0;
    for x in &r {
        c += x * x * x;
        cm.push(c);
    }
    let qm = |p: f64| 2.0 * r[cm.partition_point(|&v| v < p * s3).min(n - 1)];
    SizeStats {
        count: Some(n),
        d_mean: 2.0 * s1 / n as f64,
        d43: 2.0 * s4 / s3,
        number: [qn(0.1), qn(0.5), qn(0.9)],
        mass: [qm(0.1), qm(0.5), qm(0.9)],
    }
}

impl std::fmt::Display for SizeStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(n) = self.count {
            write!(f, "{n} particles, ")?;
        }
        write!(
            f,
            "d_mean {:.4e} m, d43 {:.4e} m, by number d10/d50/d90 {:.4e}/{:.4e}/{:.4e} m, by mass {:.4e}/{:.4e}/{:.4e} m",
            self.d_mean, self.d43, self.number[0], self.number[1], self.number[2], self.mass[0], self.mass[1], self.mass[2]
        )
    }
}

/// The report block of one table: the distribution asked and the radii inserted.
pub fn report(label: &str, dist: &SizeDist, inserted: &[f64]) -> String {
    format!(
        "{label}: asked {}\n  asked:    {}\n  inserted: {}\n",
        dist.describe(),
        dist.stats(),
        sample_stats(inserted)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sample mean and standard deviation of `n` draws.
    fn draw(d: &SizeDist, n: usize, seed: u64) -> (Vec<f64>, f64, f64) {
        let mut rng = SplitMix64::new(seed);
        let v: Vec<f64> = (0..n).map(|_| d.sample(&mut rng)).collect();
        let m = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        (v, m, var.sqrt())
    }

    /// Check sample mean and std against the analytic moments with tolerance 5 standard errors: for
    /// a normal sampling distribution that is a 1 − 5.7e-7 confidence (two-sided) per check. The standard
    /// error of the sample variance is sqrt((μ4 − σ⁴)/n), μ4 the fourth central moment from the
    /// analytic raw moments.
    fn check_moments(d: &SizeDist, n: usize) {
        let (v, m, s) = draw(d, n, 7);
        assert!(v.iter().all(|r| *r >= d.min_radius() && *r <= d.max_radius()));
        let e1 = d.moment(1);
        let e2 = d.moment(2);
        let e3 = d.moment(3);
        let e4 = d.moment(4);
        let var = e2 - e1 * e1;
        let mu4 = e4 - 4.0 * e3 * e1 + 6.0 * e2 * e1 * e1 - 3.0 * e1.powi(4);
        let se_mean = (var / n as f64).sqrt();
        assert!((m - e1).abs() < 5.0 * se_mean, "{d:?}: mean {m} vs {e1} (se {se_mean})");
        let se_var = ((mu4 - var * var) / n as f64).sqrt();
        assert!((s * s - var).abs() < 5.0 * se_var, "{d:?}: var {} vs {var} (se {se_var})", s * s);
    }

    #[test]
    fn det_ln_exp_match_std() {
        // The bit-exact functions are within 1e-15 relative (≈ 5 ulp) of the platform's.
        for &x in &[1e-300, 1e-10, 0.3, 0.5, 1.0, 1.5, 2.0, 7.0, 1e3, 1e200] {
            let a = det_ln(x);
            assert!((a - x.ln()).abs() <= 1e-15 * x.ln().abs().max(1.0), "ln {x}: {a} vs {}", x.ln());
        }
        for &x in &[-700.0, -20.0, -1.0, -1e-8, 0.0, 0.3, 1.0, 5.5, 100.0, 700.0] {
            let a = det_exp(x);
            assert!((a / x.exp() - 1.0).abs() <= 1e-15, "exp {x}: {a} vs {}", x.exp());
        }
    }

    #[test]
    fn uniform_moments() {
        let d = SizeDist::Uniform { min: 1e-3, max: 3e-3 };
        // Analytic: mean 2e-3, variance (2e-3)²/12.
        assert!((d.moment(1) - 2e-3).abs() < 1e-15);
        assert!((d.moment(2) - d.moment(1).powi(2) - 4e-6 / 12.0).abs() < 1e-18);
        check_moments(&d, 100_000);
    }

    #[test]
    fn normal_truncated_moments() {
        // Default truncation ±3 std, and a one-sided strong truncation where the mean shifts.
        check_moments(&SizeDist::Normal { mean: 1e-3, std: 1e-4, min: 7e-4, max: 1.3e-3 }, 100_000);
        let d = SizeDist::Normal { mean: 1e-3, std: 2e-4, min: 1e-3, max: 2e-3 };
        // Half-normal: mean μ + σ √(2/π), variance σ² (1 − 2/π) (the far bound at 5σ changes that by < 1e-5).
        let hm = 1e-3 + 2e-4 * (2.0 / std::f64::consts::PI).sqrt();
        assert!((d.moment(1) - hm).abs() < 1e-4 * hm);
        let hv = 4e-8 * (1.0 - 2.0 / std::f64::consts::PI);
        assert!(((d.moment(2) - d.moment(1).powi(2)) - hv).abs() < 1e-4 * hv);
        check_moments(&d, 100_000);
    }

    #[test]
    fn lognormal_truncated_moments() {
        let d = SizeDist::LogNormal { median: 1e-3, sigma: 0.3, min: 1e-3 * (-0.9f64).exp(), max: 1e-3 * 0.9f64.exp() };
        check_moments(&d, 100_000);
        // Untruncated limit: E[r] = median·exp(σ²/2).
        let wide =
            SizeDist::LogNormal { median: 1e-3, sigma: 0.3, min: 1e-3 * (-4.0f64).exp(), max: 1e-3 * 4.0f64.exp() };
        assert!((wide.moment(1) / (1e-3 * 0.045f64.exp()) - 1.0).abs() < 1e-6);
        check_moments(&wide, 100_000);
    }

    #[test]
    fn discrete_number_fractions() {
        let d =
            SizeDist::Discrete { radii: vec![1e-3, 2e-3, 3e-3], number_fractions: vec![0.5, 0.3, 0.2], by_mass: false };
        check_moments(&d, 100_000);
        // Each count is binomial: tolerance 5 √(n p (1 − p)).
        let n = 100_000;
        let (v, _, _) = draw(&d, n, 3);
        for (r, p) in [(1e-3, 0.5), (2e-3, 0.3), (3e-3, 0.2)] {
            let c = v.iter().filter(|x| **x == r).count() as f64;
            let sd = (n as f64 * p * (1.0 - p)).sqrt();
            assert!((c - n as f64 * p).abs() < 5.0 * sd, "r {r}: {c}");
        }
    }

    #[test]
    fn discrete_mass_fractions_give_mass_split() {
        // Mass fractions 0.5/0.5 for radii 1 and 2 mm: number fractions 8/9 and 1/9.
        let t: toml::Table =
            toml::from_str("size = { distribution = \"discrete\", radii = [1e-3, 2e-3], mass_fractions = [0.5, 0.5] }")
                .unwrap();
        let ctx = crate::scene::locate::Ctx {
            text: "",
            name: "t",
            dir: std::path::Path::new("."),
            inputs: Default::default(),
            memory_check: false,
        };
        let d = parse_size(&Tbl::new(&ctx, &t, vec![]), "size").unwrap().unwrap();
        let SizeDist::Discrete { number_fractions, .. } = &d else { panic!() };
        assert!((number_fractions[0] - 8.0 / 9.0).abs() < 1e-15);
        let n = 200_000;
        let (v, _, _) = draw(&d, n, 11);
        let m_small: f64 = v.iter().filter(|r| **r == 1e-3).map(|r| r.powi(3)).sum();
        let m_all: f64 = v.iter().map(|r| r.powi(3)).sum();
        // Mass share of the small ones = 8k/(8k + 8·(n−k))… with k ~ Bin(n, 8/9): share s = k/(k + 8(n−k));
        // its standard error by the delta method: |ds/dk| · √(n p q), ds/dk = 8n/(k + 8(n−k))².
        let p = 8.0 / 9.0;
        let k = n as f64 * p;
        let se = 8.0 * n as f64 / (k + 8.0 * (n as f64 - k)).powi(2) * (n as f64 * p * (1.0 - p)).sqrt();
        assert!((m_small / m_all - 0.5).abs() < 5.0 * se, "mass split {}", m_small / m_all);
    }

    #[test]
    fn same_seed_same_radii() {
        let d = SizeDist::LogNormal { median: 1e-3, sigma: 0.5, min: 2e-4, max: 4e-3 };
        assert_eq!(draw(&d, 1000, 5).0, draw(&d, 1000, 5).0);
        assert_ne!(draw(&d, 1000, 5).0, draw(&d, 1000, 6).0);
    }

    #[test]
    fn stats_of_asked_and_inserted_agree() {
        // Uniform in [1, 3] mm: number median diameter 4 mm, d10 2.4 mm, d90 5.6 mm exactly; the
        // quadrature is within 1e-6 relative; a 100k sample's quantiles within 1 %.
        let d = SizeDist::Uniform { min: 1e-3, max: 3e-3 };
        let s = d.stats();
        for (got, want) in s.number.iter().zip([2.4e-3, 4e-3, 5.6e-3]) {
            assert!((got / want - 1.0).abs() < 1e-6, "{got} vs {want}");
        }
        // By mass: CDF (r⁴ − a⁴)/(b⁴ − a⁴): the median radius ((b⁴ + a⁴)/2)^{1/4}.
        let m50 = 2.0 * ((81e-12 + 1e-12) / 2.0f64).powf(0.25);
        assert!((s.mass[1] / m50 - 1.0).abs() < 1e-6);
        // d43 = 2 E[r⁴]/E[r³].
        assert!((s.d43 / (2.0 * (243.0 - 1.0) / 5.0 / ((81.0 - 1.0) / 4.0) * 1e-3) - 1.0).abs() < 1e-12);
        let (v, _, _) = draw(&d, 100_000, 2);
        let t = sample_stats(&v);
        for k in 0..3 {
            assert!((t.number[k] / s.number[k] - 1.0).abs() < 0.01);
            assert!((t.mass[k] / s.mass[k] - 1.0).abs() < 0.01);
        }
        assert!((t.d43 / s.d43 - 1.0).abs() < 0.01);
        let text = report("fill[0]", &d, &v);
        assert!(text.starts_with("fill[0]: asked uniform") && text.contains("inserted: 100000 particles"), "{text}");
    }
}
