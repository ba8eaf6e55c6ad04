//! Where a scene error is: file, line, column and dotted key, and the checks every table shares.

use super::{Material, SceneError};

// ---------------------------------------------------------------------------------------------
// Error location.

pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map(|s| s.chars().count()).unwrap_or(0) + 1;
    (line, col)
}

/// The dotted key at a byte offset: the nearest table header above and the key on that line.
fn key_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map(|i| i + 1).unwrap_or(0);
    let line_end = text[offset..].find('\n').map(|i| offset + i).unwrap_or(text.len());
    let line = &text[line_start..line_end];
    let header = |l: &str| {
        // `[table]  # comment` → `table`.
        let l = l.trim();
        let l = l.find(']').map(|i| &l[..i]).unwrap_or(l);
        l.trim_matches(|c| c == '[' || c == ']').trim().to_string()
    };
    if line.trim_start().starts_with('[') {
        return header(line);
    }
    let key = line.split('=').next().filter(|_| line.contains('=')).map(|k| k.trim().to_string());
    let mut table = String::new();
    for l in text[..line_start].lines().rev() {
        let t = l.trim();
        if t.starts_with('[') {
            table = header(t);
            break;
        }
    }
    match (table.is_empty(), key) {
        (_, None) => table,
        (true, Some(k)) => k,
        (false, Some(k)) => format!("{table}.{k}"),
    }
}

pub(crate) fn serde_error(text: &str, name: &str, e: &toml::de::Error) -> SceneError {
    let raw = e.message().trim().to_string();
    let (line, column, mut key) = match e.span() {
        Some(span) => {
            // An array left open is found only where the next line fails: point at the line that
            // opened it instead.
            let at = if raw.contains("invalid array") { open_array_before(text, span.start) } else { span.start };
            let (l, c) = line_col(text, at);
            (Some(l), Some(c), key_at(text, at))
        }
        None => (None, None, String::new()),
    };
    let mut message = plain_words(&raw, &mut key);
    if raw.is_empty() {
        // toml gives no message for a character it does not allow (a control character in a
        // comment, say): name the character.
        let c = e.span().and_then(|s| text.get(s.start..)).and_then(|t| t.chars().next());
        if let Some(c) = c.filter(|c| c.is_control()) {
            message = format!(
                "the character {c:?} (U+{:04X}) is not allowed here (TOML allows no control character but tab, \
                 not even in a comment)",
                c as u32
            );
        }
    }
    SceneError { file: name.to_string(), line, column, key, message }
}

/// The start of the last `key = [` line before `offset` whose brackets do not close on it (comments
/// left out), or `offset` when there is none.
fn open_array_before(text: &str, offset: usize) -> usize {
    let offset = offset.min(text.len());
    let mut start = 0;
    let mut found = offset;
    for line in text[..offset].split_inclusive('\n') {
        let code = line.split('#').next().unwrap_or("");
        let opens = code.matches('[').count();
        let closes = code.matches(']').count();
        if code.contains('=') && opens > closes {
            found = start + line.find('[').unwrap_or(0);
        }
        start += line.len();
    }
    found
}

/// What serde's type names mean to someone writing a scene.
fn wanted(expected: &str) -> String {
    let e = expected.trim();
    match e {
        "u8" | "u16" | "u32" | "u64" | "u128" | "usize" => "a whole number ≥ 0 (no decimal point or exponent)".into(),
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" => "a whole number (no decimal point or exponent)".into(),
        "f32" | "f64" => "a number".into(),
        "a boolean" => "true or false".into(),
        "a string" | "a borrowed string" => "a string in quotes, e.g. \"steel\"".into(),
        "a sequence" => "an array [ ... ]".into(),
        "a map" => "a table".into(),
        _ if e.starts_with("an array of length ") => {
            let n = e.trim_start_matches("an array of length ");
            if n == "3" {
                "three numbers [x, y, z]".into()
            } else {
                format!("an array of {n} values")
            }
        }
        _ if e.starts_with("struct ") || e.starts_with("a map") => "a table".into(),
        _ => e.trim_start_matches("a ").to_string(),
    }
}

/// serde's name for a value it got, in plain words.
fn got(unexpected: &str) -> String {
    let u = unexpected.trim();
    let inner = |s: &str| s.split('`').nth(1).map(str::to_string);
    if let Some(rest) = u.strip_prefix("floating point") {
        return format!("the number {}", inner(rest).unwrap_or_default());
    }
    if let Some(rest) = u.strip_prefix("integer") {
        return format!("the whole number {}", inner(rest).unwrap_or_default());
    }
    if let Some(rest) = u.strip_prefix("boolean") {
        return inner(rest).unwrap_or_else(|| "true or false".into());
    }
    if let Some(rest) = u.strip_prefix("string ") {
        return format!("the string {rest}");
    }
    match u {
        "sequence" => "an array".into(),
        "map" => "a table".into(),
        "unit value" => "nothing".into(),
        other => other.to_string(),
    }
}

/// Rewrite a serde or toml message in plain words (issue 9: "expected u64" for `steps = 3e4`),
/// completing `key` with the missing or unknown field where the message names one.
pub(crate) fn plain_words(raw: &str, key: &mut String) -> String {
    let ticked = |s: &str| s.split('`').nth(1).unwrap_or("").to_string();
    if let Some(rest) = raw.strip_prefix("missing field ") {
        let field = ticked(rest);
        *key = if key.is_empty() { field.clone() } else { format!("{key}.{field}") };
        return format!("the required key `{field}` is missing (see `grains help scene` for every key)");
    }
    if let Some(rest) = raw.strip_prefix("unknown field ") {
        let field = ticked(rest);
        if !key.ends_with(&field) {
            *key = if key.is_empty() { field.clone() } else { format!("{key}.{field}") };
        }
        let allowed: Vec<String> = match rest.split_once("expected one of ") {
            Some((_, list)) => list.split(',').map(|s| s.trim().trim_matches('`').to_string()).collect(),
            None => match rest.split_once("expected ") {
                Some((_, one)) => vec![one.trim().trim_matches('`').to_string()],
                None => Vec::new(),
            },
        };
        return if allowed.is_empty() {
            format!("unknown key `{field}`: this table takes no keys")
        } else {
            format!("unknown key `{field}`; allowed: {} (see `grains help scene`)", allowed.join(", "))
        };
    }
    if let Some(rest) = raw.strip_prefix("unknown variant ") {
        let v = ticked(rest);
        let allowed: Vec<String> = rest
            .split_once("expected one of ")
            .or_else(|| rest.split_once("expected "))
            .map(|(_, l)| l.split(',').map(|s| s.trim().trim_matches('`').to_string()).collect())
            .unwrap_or_default();
        return format!("unknown value `{v}`; allowed: {}", allowed.join(", "));
    }
    if let Some(rest) = raw.strip_prefix("invalid length ") {
        if let Some((n, exp)) = rest.split_once(", expected ") {
            return format!("this key wants {}, got {} value{}", wanted(exp), n, if n == "1" { "" } else { "s" });
        }
    }
    for prefix in ["invalid type: ", "invalid value: "] {
        if let Some(rest) = raw.strip_prefix(prefix) {
            if let Some((g, exp)) = rest.rsplit_once(", expected ") {
                let want = wanted(exp);
                let mut m = format!("this key wants {want}, got {}", got(g));
                let whole = want.starts_with("a whole number");
                if whole && g.starts_with("floating point") {
                    // `steps = 3e4`: a float with a whole value; suggest it written as an integer.
                    if let Ok(x) = ticked(g).parse::<f64>() {
                        if x.fract() == 0.0 && x.abs() < 9.0e15 {
                            m.push_str(&format!(" (write {} without a decimal point or exponent)", x as i64));
                        }
                    }
                } else if whole && g.starts_with("integer") && ticked(g).starts_with('-') {
                    m.push_str(" (it must not be negative)");
                }
                return m;
            }
        }
    }
    if raw.starts_with("data did not match any variant") {
        return "this value has none of the forms the key accepts (see `grains help scene`)".into();
    }
    // toml's own syntax messages are plain already; keep them on one line.
    let mut m = raw.split('\n').map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ");
    if m.is_empty() {
        m = "the file is not valid TOML".into();
    }
    if !m.starts_with("invalid") && !m.contains("TOML") {
        m = format!("TOML syntax error: {m}");
    } else if !m.contains("TOML") {
        m = format!("TOML: {m}");
    }
    m
}

/// "`what` = v is outside [lo, hi] unit, the range grains accepts", with the numbers as written.
pub(crate) fn range_message(what: &str, v: f64, lo: f64, hi: f64, unit: &str) -> String {
    let u = if unit.is_empty() || unit == "–" { String::new() } else { format!(" {unit}") };
    let show = |x: f64| if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) { format!("{x:e}") } else { format!("{x}") };
    format!("{what} = {}{u} is outside [{}, {}]{u}, the range grains accepts", show(v), show(lo), show(hi))
}

/// One step of a key path inside the document.
#[derive(Clone, Copy)]
pub(crate) enum Seg<'a> {
    Key(&'a str),
    Index(usize),
}

pub(crate) struct Ctx<'a> {
    pub(crate) text: &'a str,
    pub(crate) name: &'a str,
    /// Folder that file names in the scene are relative to (the scene file's folder).
    pub(crate) dir: &'a std::path::Path,
    /// Files the scene names: (as written, where they are), for the run folder's copy.
    pub(crate) inputs: std::cell::RefCell<Vec<(String, std::path::PathBuf)>>,
    /// Refuse a scene whose run would not fit in memory (off when reading a finished run's copy).
    pub(crate) memory_check: bool,
}

impl Ctx<'_> {
    /// A file named in the scene, relative to the scene file's folder unless absolute.
    pub(crate) fn path_of(&self, file: &str) -> std::path::PathBuf {
        let p = std::path::Path::new(file);
        let path = if p.is_absolute() { p.to_path_buf() } else { self.dir.join(p) };
        self.inputs.borrow_mut().push((file.to_string(), path.clone()));
        path
    }
}

impl Ctx<'_> {
    /// Locate a key path in the document with toml_edit's spans (the deepest part found).
    pub(crate) fn locate(&self, path: &[Seg]) -> Option<usize> {
        let doc = toml_edit::ImDocument::parse(self.text).ok()?;
        let mut item: &toml_edit::Item = doc.as_item();
        let mut best = None;
        for seg in path {
            let next = match seg {
                Seg::Key(k) => item.get(k),
                Seg::Index(i) => item.get(*i),
            };
            match next {
                Some(n) => {
                    if let Some(s) = n.span() {
                        best = Some(s.start);
                    }
                    item = n;
                }
                None => break,
            }
        }
        best
    }

    pub(crate) fn err(&self, path: &[Seg], message: impl Into<String>) -> SceneError {
        let key = path
            .iter()
            .map(|s| match s {
                Seg::Key(k) => format!(".{k}"),
                Seg::Index(i) => format!("[{i}]"),
            })
            .collect::<String>()
            .trim_start_matches('.')
            .to_string();
        let (line, column) = match self.locate(path) {
            Some(off) => {
                let (l, c) = line_col(self.text, off);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        SceneError { file: self.name.to_string(), line, column, key, message: message.into() }
    }

    pub(crate) fn positive(&self, path: &[Seg], v: f64, what: &str) -> Result<f64, SceneError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(path, format!("{what} must be a finite number > 0, got {v}")))
        }
    }

    pub(crate) fn non_negative(&self, path: &[Seg], v: f64, what: &str) -> Result<f64, SceneError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(path, format!("{what} must be a finite number ≥ 0, got {v}")))
        }
    }

    /// `v` (finite, each component within ±`max`, in `unit`): the ranges that keep every product
    /// the engine forms (energies, overlaps, file coordinates) finite (issue 9, B13).
    pub(crate) fn within3(
        &self,
        path: &[Seg],
        v: [f64; 3],
        max: f64,
        what: &str,
        unit: &str,
    ) -> Result<[f64; 3], SceneError> {
        let v = self.finite3(path, v, what)?;
        if v.iter().all(|x| x.abs() <= max) {
            Ok(v)
        } else {
            Err(self.err(path, format!("{what} {v:?} is beyond ±{max:e} {unit}, the range grains accepts")))
        }
    }

    /// `v` > 0, finite and at most `max` (in `unit`).
    pub(crate) fn positive_at_most(
        &self,
        path: &[Seg],
        v: f64,
        max: f64,
        what: &str,
        unit: &str,
    ) -> Result<f64, SceneError> {
        let v = self.positive(path, v, what)?;
        if v <= max {
            Ok(v)
        } else {
            Err(self.err(path, format!("{what} {v:e} {unit} is above {max:e} {unit}, the range grains accepts")))
        }
    }

    /// `v` finite and in [`lo`, `hi`] (in `unit`): the range in which every product the engine forms
    /// from it stays finite (issue 9, B13).
    pub(crate) fn in_range(
        &self,
        path: &[Seg],
        v: f64,
        lo: f64,
        hi: f64,
        what: &str,
        unit: &str,
    ) -> Result<f64, SceneError> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(self.err(path, range_message(what, v, lo, hi, unit)))
        }
    }

    /// A particle radius: > 0 and in [MIN_RADIUS, MAX_RADIUS], m.
    pub(crate) fn radius(&self, path: &[Seg], v: f64) -> Result<f64, SceneError> {
        use super::particles::{MAX_RADIUS, MIN_RADIUS};
        let v = self.positive(path, v, "radius")?;
        self.in_range(path, v, MIN_RADIUS, MAX_RADIUS, "radius", "m")
    }

    pub(crate) fn finite3(&self, path: &[Seg], v: [f64; 3], what: &str) -> Result<[f64; 3], SceneError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(v)
        } else {
            Err(self.err(path, format!("{what} must be three finite numbers, got {v:?}")))
        }
    }

    pub(crate) fn material_index(
        &self,
        path: &[Seg],
        name: &Option<String>,
        materials: &[Material],
    ) -> Result<usize, SceneError> {
        match name {
            None => Ok(0),
            Some(n) => materials.iter().position(|m| &m.name == n).ok_or_else(|| {
                let names: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
                self.err(path, format!("no material named `{n}`; defined: {}", names.join(", ")))
            }),
        }
    }

    pub(crate) fn choice<T: Copy>(
        &self,
        path: &[Seg],
        value: &Option<String>,
        default: T,
        options: &[(&str, T)],
    ) -> Result<T, SceneError> {
        match value {
            None => Ok(default),
            Some(v) => options.iter().find(|(n, _)| n == v).map(|(_, t)| *t).ok_or_else(|| {
                let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
                self.err(path, format!("unknown value `{v}`; allowed: {}", names.join(", ")))
            }),
        }
    }

    /// An error about a whole table or the file (no line to point at).
    pub(crate) fn whole(&self, key: &str, message: impl Into<String>) -> SceneError {
        SceneError { file: self.name.to_string(), line: None, column: None, key: key.into(), message: message.into() }
    }
}
