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
    if line.trim_start().starts_with('[') {
        return line.trim().trim_matches(|c| c == '[' || c == ']').trim().to_string();
    }
    let key = line.split('=').next().filter(|_| line.contains('=')).map(|k| k.trim().to_string());
    let mut table = String::new();
    for l in text[..line_start].lines().rev() {
        let t = l.trim();
        if t.starts_with('[') {
            table = t.trim_matches(|c| c == '[' || c == ']').trim().to_string();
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
    let (line, column, key) = match e.span() {
        Some(span) => {
            let (l, c) = line_col(text, span.start);
            (Some(l), Some(c), key_at(text, span.start))
        }
        None => (None, None, String::new()),
    };
    let mut message = e.message().trim().to_string();
    if message.is_empty() {
        // toml gives no message for a character it does not allow (a control character in a
        // comment, say): name the character.
        let c = e.span().and_then(|s| text.get(s.start..)).and_then(|t| t.chars().next());
        message = match c {
            Some(c) => format!(
                "the character {c:?} (U+{:04X}) is not allowed here (TOML allows no control character but tab, \
                 not even in a comment)",
                c as u32
            ),
            None => "not valid TOML".to_string(),
        };
    }
    if message.starts_with("missing field") {
        message.push_str(" (see `grains help scene` for every key)");
    }
    SceneError { file: name.to_string(), line, column, key, message }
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
