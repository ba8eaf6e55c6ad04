//! Tick positions and tick labels of the plots' axes.
//!
//! - Count axes (contacts) get whole-number ticks labelled without decimals: "2000", not "2000.0".
//! - Linear axes of physical values get ticks at multiples of 1, 2 or 5 × 10ᵏ. When the labels would
//!   need more than three digits or more than two leading zeros, the common power of ten goes into
//!   the axis label ("kinetic energy (10⁻⁴ J)") and the ticks read "0", "1", … "5".
//! - Log axes get ticks at powers of ten, "10⁻⁴" (and at 2 and 5 × 10ᵏ, "2×10⁻⁴", when the axis
//!   spans fewer than three decades).

/// Digits ⁰…⁹ as superscripts.
const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];

/// `n` written with superscript digits and a superscript minus: −4 → "⁻⁴".
pub fn superscript(n: i32) -> String {
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for d in n.unsigned_abs().to_string().bytes() {
        s.push(SUPERSCRIPT[(d - b'0') as usize]);
    }
    s
}

/// "10ⁿ" with a superscript exponent: −4 → "10⁻⁴".
pub fn power_of_ten(n: i32) -> String {
    format!("10{}", superscript(n))
}

/// The largest tick spacing of the form 1, 2 or 5 × 10ᵏ that is no smaller than `span / max_intervals`
/// (so that `span` holds at most `max_intervals` intervals). `span` > 0.
pub fn nice_step(span: f64, max_intervals: usize) -> f64 {
    let raw = span / max_intervals.max(1) as f64;
    let e = raw.log10().floor();
    let base = 10f64.powf(e);
    // Guard against log10 rounding: the mantissa m = raw / base lies in [1, 10).
    let m = raw / base;
    let f = if m <= 1.0 + 1e-9 {
        1.0
    } else if m <= 2.0 + 1e-9 {
        2.0
    } else if m <= 5.0 + 1e-9 {
        5.0
    } else {
        10.0
    };
    f * base
}

/// Ticks of a linear axis from `lo` to `hi` (lo < hi): the multiples of [`nice_step`] (at most 8
/// intervals) between them.
pub fn linear_ticks(lo: f64, hi: f64) -> Vec<f64> {
    ticks_with_step(lo, hi, nice_step(hi - lo, 8))
}

/// Ticks of a count axis from 0 to `top`: whole numbers, the step at least 1.
pub fn count_ticks(top: f64) -> Vec<f64> {
    ticks_with_step(0.0, top, nice_step(top, 8).max(1.0))
}

fn ticks_with_step(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let k0 = (lo / step - 1e-9).ceil() as i64;
    let k1 = (hi / step + 1e-9).floor() as i64;
    // k × step, not a running sum, so that the values carry no accumulated rounding.
    (k0..=k1).map(|k| k as f64 * step).collect()
}

/// Label of a count tick: the whole number, no decimals (2000 → "2000").
pub fn format_count(v: f64) -> String {
    format!("{}", v.round() as i64)
}

/// How the labels of a linear axis are written: `value / 10^exponent` with `decimals` decimals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scale {
    /// Power of ten taken out of the labels into the axis label (0: none).
    pub exponent: i32,
    /// Decimals of every label (the same for all ticks of the axis).
    pub decimals: usize,
}

/// The [`Scale`] of an axis with these ticks (evenly spaced, from 0). Plain decimals while the
/// largest tick is between 0.01 and 9999; otherwise its power of ten is taken out.
pub fn axis_scale(ticks: &[f64]) -> Scale {
    let largest = ticks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if largest == 0.0 || !largest.is_finite() {
        return Scale { exponent: 0, decimals: 0 };
    }
    let e = (largest.log10() + 1e-9).floor() as i32;
    let exponent = if (-2..=3).contains(&e) { 0 } else { e };
    let step = if ticks.len() >= 2 { (ticks[1] - ticks[0]).abs() } else { largest };
    // Decimals that write the scaled step exactly (1, 2 or 5 × 10ᵏ needs max(0, −k)).
    let scaled_step = step / 10f64.powi(exponent);
    let k = (scaled_step.log10() + 1e-9).floor() as i32;
    Scale { exponent, decimals: (-k).max(0) as usize }
}

/// Label of a tick at `v` on an axis of [`Scale`] `s`: `v / 10^exponent` with the scale's decimals
/// (a negative value with a typographic minus "−").
pub fn format_scaled(v: f64, s: Scale) -> String {
    let x = v / 10f64.powi(s.exponent);
    let text = format!("{:.*}", s.decimals, x.abs());
    // No "−0": a value that rounds to zero is written without sign.
    if x < 0.0 && text.bytes().any(|b| (b'1'..=b'9').contains(&b)) {
        format!("−{text}")
    } else {
        text
    }
}

/// The unit in an axis label for [`Scale`] `s`: "J" when nothing is taken out, else "10⁻⁴ J".
pub fn scaled_unit(unit: &str, s: Scale) -> String {
    if s.exponent == 0 {
        unit.to_string()
    } else {
        format!("{} {unit}", power_of_ten(s.exponent))
    }
}

/// Ticks of a log axis from `lo` to `hi` (0 < lo < hi): the powers of ten inside, and also 2 and 5 ×
/// 10ᵏ when the axis spans fewer than three decades.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let e0 = (lo.log10() - 1e-9).floor() as i32;
    let e1 = (hi.log10() + 1e-9).ceil() as i32;
    let mantissas: &[f64] = if hi / lo < 1e3 { &[1.0, 2.0, 5.0] } else { &[1.0] };
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let mut out = Vec::new();
    for e in e0..=e1 {
        for &m in mantissas {
            // Written as a decimal literal would be ("2e-4"), so the value is the closest double.
            let v: f64 = format!("{m}e{e}").parse().unwrap_or(m * 10f64.powi(e));
            if inside(v) {
                out.push(v);
            }
        }
    }
    // A span of under one decade might hold no tick: the ends then stand in.
    if out.is_empty() {
        out = vec![lo, hi];
    }
    out
}

/// Label of a log-axis tick: "10⁻⁴" for a power of ten, "2×10⁻⁴" for 2 × 10⁻⁴; other values (the
/// ends of a short axis) with three significant digits, "3.16×10⁻⁴".
pub fn format_log(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = (v.log10() + 1e-9).floor() as i32;
    let m = v / 10f64.powi(e);
    let whole = m.round();
    if (m - whole).abs() < 1e-6 * m && whole < 10.0 {
        if whole == 1.0 {
            power_of_ten(e)
        } else {
            format!("{}×{}", whole as i64, power_of_ten(e))
        }
    } else {
        format!("{m:.2}×{}", power_of_ten(e))
    }
}
