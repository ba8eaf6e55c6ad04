//! Floats written as Python's `repr` writes them (`1e-05`, `0.00030000000000000003`, `0.0`), so our
//! text files read like the tutorial program's. Shortest round-trip digits come from zmij.

/// Append the decimal digits of `n` to `out` (itoa: no formatter machinery per number).
pub fn push_int(out: &mut Vec<u8>, n: u64) {
    out.extend_from_slice(itoa::Buffer::new().format(n).as_bytes());
}

/// Append the Python `repr` of `x` to `out`.
///
/// zmij (Żmij, about 1.7 times as fast as ryu here) gives the shortest round-trip digits already laid
/// out much as Python lays them out: plain decimals for scientific exponents −5 ..= 15 (Python:
/// −4 ..= 15), otherwise `1.5e-7` or `1e+16` (Python: `1.5e-07`, `1e+16`). So its text is copied,
/// with the exponent written as Python writes it (a sign and at least two digits) and exponent −5
/// turned from `0.0000ddd` into `d.dde-05`.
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
    let mut buf = zmij::Buffer::new();
    let s = buf.format_finite(x).as_bytes();
    if let Some(e) = s.iter().position(|&c| c == b'e') {
        out.extend_from_slice(&s[..=e]);
        let (sign, digits) = match s[e + 1] {
            b'-' => (b'-', &s[e + 2..]),
            b'+' => (b'+', &s[e + 2..]),
            _ => (b'+', &s[e + 1..]),
        };
        out.push(sign);
        if digits.len() < 2 {
            out.push(b'0');
        }
        out.extend_from_slice(digits);
        return;
    }
    let (neg, body) = if s[0] == b'-' { (true, &s[1..]) } else { (false, s) };
    if let Some(digits) = body.strip_prefix(b"0.0000") {
        // 1e-5 <= |x| < 1e-4: zmij writes 0.0000ddd, Python d.dde-05.
        if neg {
            out.push(b'-');
        }
        out.push(digits[0]);
        if digits.len() > 1 {
            out.push(b'.');
            out.extend_from_slice(&digits[1..]);
        }
        out.extend_from_slice(b"e-05");
        return;
    }
    out.extend_from_slice(s);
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

    /// Python's layout of core's shortest digits (`{:e}`, a digit generator independent of zmij):
    /// scientific exponent e in −4 ..= 15 plain (`.0` after an integer), else `d.ddde±XX`.
    fn python_layout(x: f64) -> String {
        let sci = format!("{x:e}");
        let (mant, exp) = sci.split_once('e').unwrap();
        let e: i32 = exp.parse().unwrap();
        let (neg, mant) = mant.strip_prefix('-').map_or((false, mant), |m| (true, m));
        let digits: String = mant.chars().filter(|c| *c != '.').collect();
        let sign = if neg { "-" } else { "" };
        if (-4..16).contains(&e) {
            if e >= 0 {
                let int_len = e as usize + 1;
                let padded = format!("{digits:0<int_len$}");
                let (int, frac) = padded.split_at(int_len);
                format!("{sign}{int}.{}", if frac.is_empty() { "0" } else { frac })
            } else {
                format!("{sign}0.{}{digits}", "0".repeat((-e - 1) as usize))
            }
        } else {
            let (d0, rest) = digits.split_at(1);
            let rest = if rest.is_empty() { String::new() } else { format!(".{rest}") };
            format!("{sign}{d0}{rest}e{}{:02}", if e < 0 { '-' } else { '+' }, e.unsigned_abs())
        }
    }

    /// Over 200,000 doubles of every magnitude (random bit patterns, and decimals near the layout's
    /// edges): the text is Python's layout of the shortest digits and reads back to the same double.
    #[test]
    fn agrees_with_core_digits_in_python_layout() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let edges = [1e-5, 1e-4, 1e15, 1e16, 1.0, 0.1, 123.456];
        let mut ties = 0;
        for k in 0..200_000 {
            let x = if k % 2 == 0 {
                f64::from_bits(next())
            } else {
                let scale = edges[(next() % edges.len() as u64) as usize];
                scale * (1.0 + ((next() % 2001) as f64 - 1000.0) * 1e-4) * if next() % 2 == 0 { 1.0 } else { -1.0 }
            };
            if !x.is_finite() {
                continue;
            }
            let (got, want) = (repr(x), python_layout(x));
            assert_eq!(got.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{got}");
            if got != want {
                // Two shortest candidates equally near x (x's exact value ends in 5 just past them):
                // core rounds the tie up, Python (and zmij) to the even digit.
                let (a, b) = (got.as_bytes(), want.as_bytes());
                let d = a.iter().zip(b).position(|(p, q)| p != q).unwrap();
                assert!(
                    a.len() == b.len() && a[d].abs_diff(b[d]) == 1 && a[d] % 2 == 0,
                    "x = {x:e}: {got} against {want}"
                );
                assert!(
                    a[d + 1..].iter().all(|c| !c.is_ascii_digit()) || a[d + 1] == b'e',
                    "x = {x:e}: {got} against {want}"
                );
                assert_eq!(want.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{want}");
                ties += 1;
            }
        }
        assert!(ties < 100, "{ties} ties");
    }

    /// 20,000 doubles (random bit patterns and decimals near the layout's edges) against CPython's own
    /// `repr`, when `python3` runs here (it is skipped with a message when it does not).
    #[test]
    fn matches_cpython_repr_on_random_doubles() {
        use std::io::Write;
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut xs = Vec::new();
        while xs.len() < 20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = if xs.len() % 2 == 0 {
                f64::from_bits(state)
            } else {
                let e = (state % 44) as i32 - 22;
                10f64.powi(e) * (1.0 + ((state >> 8) % 20_001) as f64 * 1e-4 - 1.0)
            };
            if x.is_finite() {
                xs.push(x);
            }
        }
        let child = std::process::Command::new("python3")
            .args([
                "-c",
                "import sys,struct\nfor l in sys.stdin: print(repr(struct.unpack('<d', bytes.fromhex(l.strip()))[0]))",
            ])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn();
        let Ok(mut child) = child else {
            eprintln!("skipped: python3 is not installed");
            return;
        };
        let input: String =
            xs.iter().map(|x| x.to_le_bytes().iter().map(|b| format!("{b:02x}")).collect::<String>() + "\n").collect();
        // Written from a thread: Python's answers fill the pipe while the input is still going in.
        let mut stdin = child.stdin.take().unwrap();
        let feeder = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
        let out = child.wait_with_output().unwrap();
        feeder.join().unwrap().unwrap();
        assert!(out.status.success());
        let lines: Vec<&str> = std::str::from_utf8(&out.stdout).unwrap().lines().collect();
        assert_eq!(lines.len(), xs.len());
        for (x, want) in xs.iter().zip(lines) {
            assert_eq!(repr(*x), want, "x = {x:e}");
        }
    }
}
