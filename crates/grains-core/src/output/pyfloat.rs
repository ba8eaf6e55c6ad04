//! Floats written as Python's `repr` writes them (`1e-05`, `0.00030000000000000003`, `0.0`), so our
//! text files read like the tutorial program's. Shortest round-trip digits come from Rust's `{:e}`.

use std::io::Write;

/// Append the Python `repr` of `x` to `out`.
pub fn push(out: &mut Vec<u8>, x: f64) {
    if !x.is_finite() {
        out.extend_from_slice(if x.is_nan() {
            b"nan"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    // Shortest round-trip digits from ryu (several times faster than core's `{:e}`), then laid out
    // as Python does. ryu writes "1e-5", "0.0001", "123.0" or "5.468e-9": read digits and exponent.
    let mut buf = ryu::Buffer::new();
    let s = buf.format_finite(x).as_bytes();
    let (neg, s) = if s[0] == b'-' { (true, &s[1..]) } else { (false, s) };
    let epos = s.iter().position(|&c| c == b'e').unwrap_or(s.len());
    let mant = &s[..epos];
    let e10: i32 = std::str::from_utf8(s.get(epos + 1..).unwrap_or(b"")).ok().and_then(|e| e.parse().ok()).unwrap_or(0);
    let point = mant.iter().position(|&c| c == b'.').unwrap_or(mant.len()) as i32;
    let mut digits = [0u8; 24];
    let mut nd = 0;
    let mut lead = 0i32;
    for &c in mant {
        if c == b'.' {
            continue;
        }
        if nd == 0 && c == b'0' {
            lead += 1;
            continue;
        }
        if nd < digits.len() {
            digits[nd] = c;
            nd += 1;
        }
    }
    while nd > 1 && digits[nd - 1] == b'0' {
        nd -= 1;
    }
    if nd == 0 {
        digits[0] = b'0';
        nd = 1;
        lead = point - 1;
    }
    // Scientific exponent: value = d.ddd × 10^exp.
    let exp = point - 1 - lead + e10;
    let digits = &digits[..nd];
    if neg {
        out.push(b'-');
    }
    if (-4..16).contains(&exp) {
        if exp >= 0 {
            let int_len = exp as usize + 1;
            for k in 0..int_len {
                out.push(if k < digits.len() { digits[k] } else { b'0' });
            }
            out.push(b'.');
            if digits.len() > int_len {
                out.extend_from_slice(&digits[int_len..]);
            } else {
                out.push(b'0');
            }
        } else {
            out.extend_from_slice(b"0.");
            for _ in 0..(-exp - 1) {
                out.push(b'0');
            }
            out.extend_from_slice(digits);
        }
    } else {
        out.push(digits[0]);
        if digits.len() > 1 {
            out.push(b'.');
            out.extend_from_slice(&digits[1..]);
        }
        out.push(b'e');
        out.push(if exp < 0 { b'-' } else { b'+' });
        let a = exp.unsigned_abs();
        if a < 10 {
            out.push(b'0');
        }
        let _ = write!(out, "{a}");
    }
}

#[cfg(test)]
mod tests {
    fn repr(x: f64) -> String {
        let mut v = Vec::new();
        super::push(&mut v, x);
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn matches_python_repr() {
        // Expected strings are what CPython 3.11 prints for repr(x).
        assert_eq!(repr(0.0), "0.0");
        assert_eq!(repr(1e-05), "1e-05");
        assert_eq!(repr(30.0 * 1e-05), "0.00030000000000000003");
        assert_eq!(repr(0.01), "0.01");
        assert_eq!(repr(5e-06), "5e-06");
        assert_eq!(repr(-5.4681457702203414e-09), "-5.4681457702203414e-09");
        assert_eq!(repr(0.0001), "0.0001");
        assert_eq!(repr(123456.0), "123456.0");
        assert_eq!(repr(1e16), "1e+16");
        assert_eq!(repr(-0.5), "-0.5");
        assert_eq!(repr(0.009999956053776885), "0.009999956053776885");
        assert_eq!(repr(100.0), "100.0");
        assert_eq!(repr(1e22), "1e+22");
        assert_eq!(repr(1.5e-7), "1.5e-07");
        assert_eq!(repr(1e15), "1000000000000000.0");
        assert_eq!(repr(1234567890123456.0), "1234567890123456.0");
        assert_eq!(repr(1.2345678901234568e17), "1.2345678901234568e+17");
        assert_eq!(repr(0.001), "0.001");
        assert_eq!(repr(-0.0), "-0.0");
        assert_eq!(repr(2.5e-300), "2.5e-300");
    }
}
