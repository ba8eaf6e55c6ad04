//! Reading the creation tables' keys by hand from their TOML values, so that every error names the
//! file, line, key and what is allowed (the tables' shapes depend on `distribution` and `shape`).

use super::super::locate::{Ctx, Seg};
use super::super::SceneError;

/// One TOML table (or inline table) of the scene with its key path.
pub(crate) struct Tbl<'a> {
    pub(crate) ctx: &'a Ctx<'a>,
    pub(crate) t: &'a toml::Table,
    pub(crate) path: Vec<Seg<'a>>,
}

fn kind(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

fn as_num(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

impl<'a> Tbl<'a> {
    pub(crate) fn new(ctx: &'a Ctx<'a>, t: &'a toml::Table, path: Vec<Seg<'a>>) -> Tbl<'a> {
        Tbl { ctx, t, path }
    }

    pub(crate) fn at(&self, key: &'a str) -> Vec<Seg<'a>> {
        let mut p = self.path.clone();
        p.push(Seg::Key(key));
        p
    }

    pub(crate) fn has(&self, key: &str) -> bool {
        self.t.contains_key(key)
    }

    /// An error at `key` of this table (at the table itself when `key` is empty).
    pub(crate) fn err(&self, key: &'a str, message: impl Into<String>) -> SceneError {
        if key.is_empty() {
            self.ctx.err(&self.path, message)
        } else {
            self.ctx.err(&self.at(key), message)
        }
    }

    /// Refuse keys outside `allowed`.
    pub(crate) fn allow(&self, allowed: &[&str], what: &str) -> Result<(), SceneError> {
        for k in self.t.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(
                    self.err(k.as_str(), format!("unknown key `{k}` in {what}; allowed: {}", allowed.join(", ")))
                );
            }
        }
        Ok(())
    }

    pub(crate) fn num(&self, key: &'a str) -> Result<Option<f64>, SceneError> {
        match self.t.get(key) {
            None => Ok(None),
            Some(v) => match as_num(v) {
                Some(x) if x.is_finite() => Ok(Some(x)),
                Some(x) => Err(self.err(key, format!("`{key}` must be a finite number, got {x}"))),
                None => Err(self.err(key, format!("`{key}` must be a number, got {}", kind(v)))),
            },
        }
    }

    /// A finite number > 0, if given.
    pub(crate) fn pos(&self, key: &'a str) -> Result<Option<f64>, SceneError> {
        match self.num(key)? {
            Some(x) if x > 0.0 => Ok(Some(x)),
            Some(x) => Err(self.err(key, format!("`{key}` must be > 0, got {x}"))),
            None => Ok(None),
        }
    }

    pub(crate) fn req_pos(&self, key: &'a str, what: &str) -> Result<f64, SceneError> {
        self.pos(key)?.ok_or_else(|| self.err("", format!("{what} needs `{key}`")))
    }

    pub(crate) fn nums(&self, key: &'a str) -> Result<Option<Vec<f64>>, SceneError> {
        match self.t.get(key) {
            None => Ok(None),
            Some(toml::Value::Array(a)) => {
                let mut out = Vec::with_capacity(a.len());
                for (j, v) in a.iter().enumerate() {
                    match as_num(v) {
                        Some(x) if x.is_finite() => out.push(x),
                        _ => {
                            return Err(self.err(key, format!("`{key}`[{j}] must be a finite number, got {v}")));
                        }
                    }
                }
                Ok(Some(out))
            }
            Some(v) => Err(self.err(key, format!("`{key}` must be an array of numbers, got {}", kind(v)))),
        }
    }

    pub(crate) fn vec3(&self, key: &'a str) -> Result<Option<[f64; 3]>, SceneError> {
        match self.nums(key)? {
            None => Ok(None),
            Some(v) if v.len() == 3 => Ok(Some([v[0], v[1], v[2]])),
            Some(v) => Err(self.err(key, format!("`{key}` must be three numbers [x, y, z], got {}", v.len()))),
        }
    }

    /// Three numbers each within ±`max` (in `unit`), if given.
    pub(crate) fn vec3_within(&self, key: &'a str, max: f64, unit: &str) -> Result<Option<[f64; 3]>, SceneError> {
        match self.vec3(key)? {
            None => Ok(None),
            Some(v) => self.ctx.within3(&self.at(key), v, max, key, unit).map(Some),
        }
    }

    /// A number in [`lo`, `hi`] (in `unit`), if given.
    pub(crate) fn in_range(&self, key: &'a str, lo: f64, hi: f64, unit: &str) -> Result<Option<f64>, SceneError> {
        match self.num(key)? {
            None => Ok(None),
            Some(x) => self.ctx.in_range(&self.at(key), x, lo, hi, key, unit).map(Some),
        }
    }

    pub(crate) fn req_vec3(&self, key: &'a str, what: &str) -> Result<[f64; 3], SceneError> {
        self.vec3(key)?.ok_or_else(|| self.err("", format!("{what} needs `{key}` = [x, y, z]")))
    }

    pub(crate) fn string(&self, key: &'a str) -> Result<Option<&'a str>, SceneError> {
        match self.t.get(key) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.as_str())),
            Some(v) => Err(self.err(key, format!("`{key}` must be a string, got {}", kind(v)))),
        }
    }

    pub(crate) fn strings(&self, key: &'a str) -> Result<Option<Vec<String>>, SceneError> {
        match self.t.get(key) {
            None => Ok(None),
            Some(toml::Value::Array(a)) => {
                let mut out = Vec::with_capacity(a.len());
                for (j, v) in a.iter().enumerate() {
                    match v {
                        toml::Value::String(s) => out.push(s.clone()),
                        _ => return Err(self.err(key, format!("`{key}`[{j}] must be a string, got {}", kind(v)))),
                    }
                }
                Ok(Some(out))
            }
            Some(v) => Err(self.err(key, format!("`{key}` must be an array of strings, got {}", kind(v)))),
        }
    }

    /// A non-negative integer, if given.
    pub(crate) fn uint(&self, key: &'a str) -> Result<Option<u64>, SceneError> {
        match self.t.get(key) {
            None => Ok(None),
            Some(toml::Value::Integer(i)) if *i >= 0 => Ok(Some(*i as u64)),
            Some(v) => Err(self.err(key, format!("`{key}` must be an integer ≥ 0, got {v}"))),
        }
    }

    /// The inline table or table at `key`, if given.
    pub(crate) fn sub(&self, key: &'a str) -> Result<Option<Tbl<'a>>, SceneError> {
        match self.t.get(key) {
            None => Ok(None),
            Some(toml::Value::Table(t)) => Ok(Some(Tbl::new(self.ctx, t, self.at(key)))),
            Some(v) => Err(self.err(key, format!("`{key}` must be a table {{ ... }}, got {}", kind(v)))),
        }
    }
}
