//! The fuzzing engine shared by the `fuzz_*` harnesses: proptest strategies that take seed files
//! (bytes) and mutate them, a TOML scene generator drawn from the real key list, and a runner that
//! turns a panic, a hang or a bad result into a saved reproducer.
//!
//! Bytes in, bytes out: a harness gives seeds as `Vec<u8>` and gets mutated `Vec<u8>`, so any reader
//! (scene, STL, particle files, checkpoints) can use it. Each case is a seed index and a list of
//! [`Mutation`]s; positions are stored as plain integers and reduced modulo the current length, so
//! every mutation applies to every input and proptest shrinks a failure by dropping mutations and
//! moving positions towards the start.
//!
//! Environment: `GRAINS_FUZZ_CASES` (cases per harness test; default [`DEFAULT_CASES`]),
//! `GRAINS_FUZZ_HANG_SECS` (a case running longer is a hang; default 20), `GRAINS_FUZZ_MEM_MB`
//! (address-space limit of the test process; default 4096), `GRAINS_FUZZ_SEED` (a fixed RNG seed for
//! a repeatable run), `GRAINS_FUZZ_SECS` (stop a campaign after this long). See docs/fuzzing.md.
#![allow(dead_code)]

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

/// Cases per harness test in a plain `cargo test`.
pub const DEFAULT_CASES: u32 = 300;

/// The repository root (the harnesses live in crates/grains-core/tests).
pub fn repo_root() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    p.canonicalize().unwrap_or(p)
}

/// The seed files of one target (`fuzz/seeds/<target>/`), sorted by name, whose names end with one
/// of `exts` (all files when empty): (file name, bytes).
pub fn seeds(target: &str, exts: &[&str]) -> Vec<(String, Vec<u8>)> {
    files_in(&repo_root().join("fuzz/seeds").join(target), exts)
}

/// The files of `dir` whose names end with one of `exts` (all when empty), sorted, hidden files
/// (`.gitkeep`) left out; none if `dir` is missing.
pub fn files_in(dir: &Path, exts: &[&str]) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(dir) else { return out };
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let wanted = exts.is_empty() || exts.iter().any(|x| name.ends_with(x));
        if !e.path().is_file() || name.starts_with('.') || !wanted {
            continue;
        }
        out.push((name, std::fs::read(e.path()).unwrap()));
    }
    out.sort();
    out
}

// ---------------------------------------------------------------------------------------------
// Mutations.

/// Number texts that break parsers: signed zero, the ends of f64, NaN and infinity spelled several
/// ways, integers at and past 2^32, 2^63 and 2^64, subnormals, and almost-numbers.
pub const EXTREME_NUMBERS: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e309",
    "1e-308",
    "-1e-308",
    "1e-320",
    "5e-324",
    "nan",
    "NaN",
    "-nan",
    "inf",
    "-inf",
    "Infinity",
    "1.7976931348623157e308",
    "18446744073709551616",
    "18446744073709551615",
    "-18446744073709551616",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775809",
    "4294967296",
    "4294967295",
    "2147483648",
    "340282366920938463463374607431768211456",
    "-1",
    "1",
    "2",
    "0.5",
    "1e6",
    "1e9",
    "100000000",
    "1e-12",
    "0x10",
    "1_000",
    "+1",
    ".5",
    "1.",
    "1e",
    "--1",
    "1e+",
    "00",
];

/// Tokens worth inserting into text formats (TOML punctuation, table headers, section names of the
/// particle formats, STL keywords).
pub const TOKENS: &[&str] = &[
    "\n",
    " ",
    "=",
    "\"",
    "'",
    "[",
    "]",
    "{",
    "}",
    ",",
    "#",
    ".",
    "\\",
    "\"\"\"",
    "[[wall]]\n",
    "[[particle]]\n",
    "[[material]]\n",
    "[[wall.motion]]\n",
    "[simulation]\n",
    "[output]\n",
    "[camera]\n",
    "[[fill]]\n",
    "[[pour]]\n",
    "[[read]]\n",
    "[[lattice]]\n",
    "[[outlet]]\n",
    "[[pair]]\n",
    "true",
    "false",
    "[]",
    "{}",
    "[0, 0, 0]",
    "[1e308, 1e308, 1e308]",
    "Atoms\n",
    "Velocities\n",
    " atoms\n",
    " atom types\n",
    "solid ",
    "facet normal 0 0 1\n",
    "outer loop\n",
    "vertex ",
    "endloop\n",
    "endfacet\n",
    "endsolid\n",
    "\u{feff}",
    "\u{0}",
    "é",
    "\r\n",
    "\t",
];

/// A 32-bit value for binary formats (STL triangle counts and coordinates).
#[derive(Clone, Copy, Debug)]
pub enum Word {
    /// An f32 (bit pattern): NaN, ±inf, ±0, the extremes, a subnormal.
    F32(f32),
    /// A u32: 0, 1, the maximum, near 2^31, small counts.
    U32(u32),
}

impl Word {
    fn bytes(self) -> [u8; 4] {
        match self {
            Word::F32(x) => x.to_le_bytes(),
            Word::U32(x) => x.to_le_bytes(),
        }
    }
}

/// One change to an input. Positions (`at`, `line`, …) are reduced modulo the input's current
/// length (bytes or lines), so a mutation never fails to apply.
#[derive(Clone, Debug)]
pub enum Mutation {
    /// Flip one bit of one byte.
    FlipBit { at: u32, bit: u8 },
    /// Set one byte.
    SetByte { at: u32, byte: u8 },
    /// Insert bytes.
    Insert { at: u32, bytes: Vec<u8> },
    /// Insert one of [`TOKENS`].
    InsertToken { at: u32, token: usize },
    /// Delete a run of bytes.
    Delete { at: u32, len: u16 },
    /// Copy a run of bytes to another place.
    Duplicate { at: u32, len: u16, to: u32 },
    /// Cut the input at a position.
    Truncate { at: u32 },
    /// Replace the n-th number-like token of the text by one of [`EXTREME_NUMBERS`].
    ReplaceNumber { which: u32, value: usize },
    /// Replace the n-th number-like token by a random finite or huge value.
    RandomNumber { which: u32, value: f64 },
    /// Write a 32-bit word at a position (`at == None`: the binary-STL triangle count at 80).
    SetWord { at: Option<u32>, word: Word },
    /// Duplicate one line (with its newline).
    DuplicateLine { line: u32 },
    /// Drop one line.
    DropLine { line: u32 },
    /// Swap two lines.
    SwapLines { a: u32, b: u32 },
    /// Duplicate the TOML table (a line starting with `[` up to the next one) holding a line.
    DuplicateTable { line: u32 },
    /// Drop the TOML table holding a line.
    DropTable { line: u32 },
    /// Insert lines `[from, from + n)` of another seed before a line of this input.
    SpliceLines { seed: u32, from: u32, n: u8, at: u32 },
    /// Keep the first part of this input and the last part of another seed (crossover).
    Crossover { seed: u32, at: u32, other_at: u32 },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = any::<u32>();
    prop_oneof![
        1 => (at, 0u8..8).prop_map(|(at, bit)| Mutation::FlipBit { at, bit }),
        1 => (at, any::<u8>()).prop_map(|(at, byte)| Mutation::SetByte { at, byte }),
        1 => (at, proptest::collection::vec(any::<u8>(), 1..16)).prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        1 => (at, 0..TOKENS.len()).prop_map(|(at, token)| Mutation::InsertToken { at, token }),
        1 => (at, 1u16..64).prop_map(|(at, len)| Mutation::Delete { at, len }),
        1 => (at, 1u16..256, any::<u32>()).prop_map(|(at, len, to)| Mutation::Duplicate { at, len, to }),
        1 => at.prop_map(|at| Mutation::Truncate { at }),
        3 => (any::<u32>(), 0..EXTREME_NUMBERS.len()).prop_map(|(which, value)| Mutation::ReplaceNumber { which, value }),
        1 => (any::<u32>(), prop_oneof![any::<f64>(), -1e3..1e3f64, 0.0..1e-3f64])
            .prop_map(|(which, value)| Mutation::RandomNumber { which, value }),
        1 => (proptest::option::of(at), word()).prop_map(|(at, word)| Mutation::SetWord { at, word }),
        1 => at.prop_map(|line| Mutation::DuplicateLine { line }),
        1 => at.prop_map(|line| Mutation::DropLine { line }),
        1 => (at, any::<u32>()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        1 => at.prop_map(|line| Mutation::DuplicateTable { line }),
        1 => at.prop_map(|line| Mutation::DropTable { line }),
        1 => (any::<u32>(), any::<u32>(), 1u8..8, any::<u32>())
            .prop_map(|(seed, from, n, at)| Mutation::SpliceLines { seed, from, n, at }),
        1 => (any::<u32>(), any::<u32>(), any::<u32>())
            .prop_map(|(seed, at, other_at)| Mutation::Crossover { seed, at, other_at }),
    ]
}

fn word() -> impl Strategy<Value = Word> {
    prop_oneof![
        prop::sample::select(vec![
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            0.0,
            -0.0,
            f32::MAX,
            f32::MIN,
            f32::MIN_POSITIVE,
            1e-45,
            1e30,
            -1e30,
        ])
        .prop_map(Word::F32),
        any::<f32>().prop_map(Word::F32),
        prop::sample::select(vec![0u32, 1, 2, 3, u32::MAX, u32::MAX / 50, 0x8000_0000, 0x7fff_ffff, 100_000_000])
            .prop_map(Word::U32),
    ]
}

/// Byte ranges of the number-like tokens of `b`: a digit, or a sign or dot followed by one, through
/// the following run of digits, `.`, `e`, `E`, `+`, `-` and `_`, not inside a word.
pub fn number_spans(b: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'+' || b[i] == b'.') && b.get(i + 1).is_some_and(|c| c.is_ascii_digit()));
        if starts && (i == 0 || !word(b[i - 1])) {
            let s = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b".eE+-_".contains(&b[i])) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Line ranges (with their newline) of `b`.
fn line_spans(b: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut s = 0;
    for (i, &c) in b.iter().enumerate() {
        if c == b'\n' {
            out.push((s, i + 1));
            s = i + 1;
        }
    }
    if s < b.len() {
        out.push((s, b.len()));
    }
    out
}

/// The table (from its header line through the line before the next header) holding line `k`.
fn table_span(b: &[u8], lines: &[(usize, usize)], k: usize) -> (usize, usize) {
    let header = |j: usize| b[lines[j].0..lines[j].1].trim_ascii_start().starts_with(b"[");
    let mut s = k;
    while s > 0 && !header(s) {
        s -= 1;
    }
    let mut e = k + 1;
    while e < lines.len() && !header(e) {
        e += 1;
    }
    (lines[s].0, lines[e - 1].1)
}

fn pos(at: u32, len: usize) -> usize {
    if len == 0 {
        0
    } else {
        at as usize % (len + 1)
    }
}

/// Apply one mutation; `seeds` are the other inputs for splicing.
pub fn apply(b: &mut Vec<u8>, m: &Mutation, seeds: &[Vec<u8>]) {
    let n = b.len();
    match *m {
        Mutation::FlipBit { at, bit } if n > 0 => b[at as usize % n] ^= 1 << bit,
        Mutation::SetByte { at, byte } if n > 0 => b[at as usize % n] = byte,
        Mutation::Insert { at, ref bytes } => {
            let p = pos(at, n);
            b.splice(p..p, bytes.iter().copied());
        }
        Mutation::InsertToken { at, token } => {
            let p = pos(at, n);
            b.splice(p..p, TOKENS[token % TOKENS.len()].bytes());
        }
        Mutation::Delete { at, len } if n > 0 => {
            let p = at as usize % n;
            b.drain(p..(p + len as usize).min(n));
        }
        Mutation::Duplicate { at, len, to } if n > 0 => {
            let p = at as usize % n;
            let run: Vec<u8> = b[p..(p + len as usize).min(n)].to_vec();
            let t = pos(to, n);
            b.splice(t..t, run);
        }
        Mutation::Truncate { at } => b.truncate(pos(at, n)),
        Mutation::ReplaceNumber { which, value } => {
            replace_number(b, which, EXTREME_NUMBERS[value % EXTREME_NUMBERS.len()])
        }
        Mutation::RandomNumber { which, value } => replace_number(b, which, &format!("{value:?}")),
        Mutation::SetWord { at, word } if n >= 4 => {
            let p = match at {
                None if n >= 84 => 80,
                None => 0,
                Some(a) => a as usize % (n - 3),
            };
            b[p..p + 4].copy_from_slice(&word.bytes());
        }
        Mutation::DuplicateLine { line } | Mutation::DropLine { line } => {
            let lines = line_spans(b);
            if !lines.is_empty() {
                let (s, e) = lines[line as usize % lines.len()];
                if matches!(m, Mutation::DropLine { .. }) {
                    b.drain(s..e);
                } else {
                    let run = with_newline(&b[s..e]);
                    b.splice(s..s, run);
                }
            }
        }
        Mutation::SwapLines { a, b: bb } => {
            let lines = line_spans(b);
            if lines.len() >= 2 {
                let (i, j) = (a as usize % lines.len(), bb as usize % lines.len());
                let (i, j) = (i.min(j), i.max(j));
                if i != j {
                    let (li, lj) = (lines[i], lines[j]);
                    let mut out = b[..li.0].to_vec();
                    out.extend(with_newline(&b[lj.0..lj.1]));
                    out.extend_from_slice(&b[li.1..lj.0]);
                    out.extend(with_newline(&b[li.0..li.1]));
                    out.extend_from_slice(&b[lj.1..]);
                    *b = out;
                }
            }
        }
        Mutation::DuplicateTable { line } | Mutation::DropTable { line } => {
            let lines = line_spans(b);
            if !lines.is_empty() {
                let (s, e) = table_span(b, &lines, line as usize % lines.len());
                if matches!(m, Mutation::DropTable { .. }) {
                    b.drain(s..e);
                } else {
                    let run = with_newline(&b[s..e]);
                    b.splice(e..e, run);
                }
            }
        }
        Mutation::SpliceLines { seed, from, n: count, at } if !seeds.is_empty() => {
            let other = &seeds[seed as usize % seeds.len()];
            let ol = line_spans(other);
            if !ol.is_empty() {
                let f = from as usize % ol.len();
                let t = (f + count as usize).min(ol.len());
                let run = with_newline(&other[ol[f].0..ol[t - 1].1]);
                let lines = line_spans(b);
                let p = if lines.is_empty() { 0 } else { lines[at as usize % lines.len()].0 };
                b.splice(p..p, run);
            }
        }
        Mutation::Crossover { seed, at, other_at } if !seeds.is_empty() => {
            let other = &seeds[seed as usize % seeds.len()];
            b.truncate(pos(at, n));
            b.extend_from_slice(&other[pos(other_at, other.len())..]);
        }
        _ => {}
    }
}

fn with_newline(s: &[u8]) -> Vec<u8> {
    let mut v = s.to_vec();
    if !v.ends_with(b"\n") {
        v.push(b'\n');
    }
    v
}

fn replace_number(b: &mut Vec<u8>, which: u32, text: &str) {
    let spans = number_spans(b);
    if !spans.is_empty() {
        let (s, e) = spans[which as usize % spans.len()];
        b.splice(s..e, text.bytes());
    }
}

/// One fuzz case: the seed it started from, the mutations, and the bytes they gave.
#[derive(Clone)]
pub struct Case {
    pub seed: String,
    pub mutations: Vec<Mutation>,
    pub bytes: Vec<u8>,
}

impl std::fmt::Debug for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "seed {} with {:?}", self.seed, self.mutations)?;
        write!(f, "{}", show(&self.bytes))
    }
}

/// The bytes as text when they are mostly printable, else as an escaped byte string.
pub fn show(b: &[u8]) -> String {
    match std::str::from_utf8(b) {
        Ok(s) if b.len() <= 4000 => format!("--- {} bytes ---\n{s}\n---", b.len()),
        _ => format!("--- {} bytes ---\n{:?}\n---", b.len(), String::from_utf8_lossy(&b[..b.len().min(600)])),
    }
}

/// Mutated seeds: a seed, then 0 to `max_mutations` mutations (splices draw from all the seeds).
pub fn mutated(seeds: Vec<(String, Vec<u8>)>, max_mutations: usize) -> impl Strategy<Value = Case> {
    assert!(!seeds.is_empty(), "no seed files");
    let bodies: std::sync::Arc<Vec<Vec<u8>>> = std::sync::Arc::new(seeds.iter().map(|s| s.1.clone()).collect());
    let names: std::sync::Arc<Vec<String>> = std::sync::Arc::new(seeds.iter().map(|s| s.0.clone()).collect());
    (0..bodies.len(), proptest::collection::vec(mutation(), 0..=max_mutations)).prop_map(move |(k, muts)| {
        let mut bytes = bodies[k].clone();
        for m in &muts {
            apply(&mut bytes, m, &bodies);
        }
        Case { seed: names[k].clone(), mutations: muts, bytes }
    })
}

// ---------------------------------------------------------------------------------------------
// Structured scenes from the key list.

/// Every (table, key) pair that `grains help scene` documents, with the table header as written
/// (`[simulation]`, `[[wall]]`, `[[wall.motion]]`, …).
pub fn scene_keys() -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut table = String::new();
    for line in grains_core::scene::scene_help().lines() {
        if line.starts_with('[') {
            table = line.split_whitespace().next().unwrap_or("").to_string();
            continue;
        }
        let t = line.trim_start();
        let indent = line.len() - t.len();
        if table.is_empty() || indent == 0 || indent > 20 {
            continue;
        }
        let key: String = t.chars().take_while(|c| c.is_ascii_lowercase() || *c == '_' || c.is_ascii_digit()).collect();
        // A key is followed by two spaces (then its unit and text); prose lines are not.
        let rest = t[key.len()..].strip_prefix('*').unwrap_or(&t[key.len()..]);
        if key.len() >= 2 && rest.starts_with("  ") && !out.iter().any(|(a, b)| *a == table && *b == key) {
            out.push((table.clone(), key));
        }
    }
    out
}

/// Words that appear in the help as allowed values (shapes, laws, …): any `"word"` or `a | b | c`.
pub fn scene_words() -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for line in grains_core::scene::scene_help().lines() {
        for w in line.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            if w.len() >= 2 && w.chars().all(|c| c.is_ascii_lowercase() || c == '_') && !out.iter().any(|o| o == w) {
                out.push(w.to_string());
            }
        }
    }
    out
}

/// A TOML value: numbers (ordinary and extreme), strings from the help's words and the material
/// and file names, booleans, vectors and inline region tables.
fn value(words: std::sync::Arc<Vec<String>>) -> impl Strategy<Value = String> {
    let number = prop_oneof![
        3 => prop::sample::select(vec![
            "0", "1", "2", "3", "10", "100", "0.5", "0.001", "0.01", "1e-3", "1e-4", "1e-5", "2500.0", "1e5", "-1", "0.3",
        ])
        .prop_map(str::to_string),
        1 => prop::sample::select(EXTREME_NUMBERS.to_vec()).prop_map(str::to_string),
        1 => (-1e3..1e3f64).prop_map(|x| format!("{x:e}")),
        1 => any::<i64>().prop_map(|x| x.to_string()),
    ];
    let number = number.boxed();
    let w = words.clone();
    let string = prop_oneof![
        (0..w.len()).prop_map(move |k| format!("\"{}\"", w[k])),
        prop::sample::select(vec!["\"m\"", "\"glass\"", "\"\"", "\"mesh.stl\"", "\"p.csv\"", "\"../x\"", "\"é\""])
            .prop_map(str::to_string),
    ];
    let vec3 = proptest::collection::vec(number.clone(), 0..5).prop_map(|v| format!("[{}]", v.join(", ")));
    let region = (
        prop::sample::select(vec!["box", "sphere", "cylinder", "mesh", "ball"]),
        vec3.clone(),
        vec3.clone(),
        number.clone(),
    )
        .prop_map(|(s, a, b, r)| format!("{{ shape = \"{s}\", min = {a}, max = {b}, center = {a}, radius = {r} }}"));
    prop_oneof![
        5 => number,
        2 => string,
        3 => vec3,
        1 => any::<bool>().prop_map(|b| b.to_string()),
        1 => region,
    ]
}

/// The values the seed scenes give each key (by the key's own name, at any depth), as TOML text:
/// the generator's values of the right kind.
pub fn seed_values() -> HashMap<String, Vec<String>> {
    fn walk(t: &toml::Table, out: &mut HashMap<String, Vec<String>>) {
        for (k, v) in t {
            match v {
                toml::Value::Table(inner) => walk(inner, out),
                toml::Value::Array(a) if a.iter().all(|x| x.is_table()) => {
                    a.iter().filter_map(|x| x.as_table()).for_each(|x| walk(x, out))
                }
                _ => {}
            }
            if !(v.is_array() && v.as_array().is_some_and(|a| a.iter().all(|x| x.is_table()))) {
                let list = out.entry(k.clone()).or_default();
                let text = v.to_string();
                if !list.contains(&text) {
                    list.push(text);
                }
            }
        }
    }
    let mut out = HashMap::new();
    for (_, bytes) in seeds("scene", &[".toml"]) {
        if let Ok(t) = toml::from_str::<toml::Table>(&String::from_utf8_lossy(&bytes)) {
            walk(&t, &mut out);
        }
    }
    out
}

/// A random scene: a `[simulation]` table with its required keys, (mostly) one material and one
/// particle, then up to `max_tables` tables whose keys are drawn from the documented list, each
/// once, and whose values are mostly of the key's kind (a seed's value, perhaps with one number
/// made extreme) and otherwise any TOML value; an unknown key now and then.
pub fn generated_scene(max_tables: usize) -> impl Strategy<Value = Case> {
    let keys = scene_keys();
    assert!(keys.len() > 40, "the help lists only {} keys", keys.len());
    let words = std::sync::Arc::new(scene_words());
    let known = std::sync::Arc::new(seed_values());
    let mut by_table: HashMap<String, Vec<String>> = HashMap::new();
    for (t, k) in &keys {
        by_table.entry(t.clone()).or_default().push(k.clone());
    }
    let mut tables: Vec<(String, Vec<String>)> = by_table.into_iter().collect();
    tables.sort();
    let tables = std::sync::Arc::new(tables);
    let t2 = tables.clone();
    // (key choice, value mode, value choice, number choice, a random value)
    let entry = (any::<usize>(), 0u8..10, any::<u32>(), any::<u32>(), value(words.clone()));
    let table = (0..tables.len(), proptest::collection::vec(entry, 0..8), 0u8..10);
    let base = (prop_oneof![4 => Just("1e-5".to_string()), 1 => value(words.clone())], 0u8..10, 0u8..10);
    (base, proptest::collection::vec(table, 0..=max_tables)).prop_map(move |((dt, material, particle), tabs)| {
        let value_of = |key: &str, mode: u8, choice: u32, which: u32, random: &str| -> String {
            match known.get(key) {
                Some(list) if mode < 7 => {
                    let mut v = list[choice as usize % list.len()].clone().into_bytes();
                    if mode >= 4 {
                        replace_number(&mut v, which, EXTREME_NUMBERS[choice as usize % EXTREME_NUMBERS.len()]);
                    }
                    String::from_utf8_lossy(&v).into_owned()
                }
                _ => random.to_string(),
            }
        };
        let body = |keys: &[String], entries: &[(usize, u8, u32, u32, String)], taken: &mut Vec<String>| {
            let mut s = String::new();
            for (ki, mode, choice, which, random) in entries {
                let k = &keys[ki % keys.len()];
                if !taken.contains(k) {
                    taken.push(k.clone());
                    s += &format!("{k} = {}\n", value_of(k, *mode, *choice, *which, random));
                }
            }
            s
        };
        let mut s = format!("[simulation]\ntime_step = {dt}\nsteps = 3\ngravity = [0, 0, -9.81]\n");
        let mut taken: Vec<String> = ["time_step", "steps", "gravity"].map(String::from).to_vec();
        for (ti, entries, _) in &tabs {
            let (header, keys) = &t2[*ti];
            if header == "[simulation]" {
                s += &body(keys, entries, &mut taken);
            }
        }
        if material < 8 {
            s += "[[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 1e4\nrestitution = 0.5\n\
                  sliding_friction = 0.3\n";
        }
        if particle < 7 {
            s += "[[particle]]\nradius = 1e-3\nposition = [0, 0, 0.05]\n";
        }
        for (ti, entries, unknown) in &tabs {
            let (header, keys) = &t2[*ti];
            if header == "[simulation]" {
                continue;
            }
            s += header;
            s.push('\n');
            s += &body(keys, entries, &mut Vec::new());
            if *unknown == 0 {
                s += "no_such_key = 1\n";
            }
        }
        Case { seed: "generated".into(), mutations: Vec::new(), bytes: s.into_bytes() }
    })
}

// ---------------------------------------------------------------------------------------------
// Running a target.

/// How one input was judged.
pub type Verdict = Result<(), String>;

struct Running {
    target: String,
    since: Instant,
    bytes: Vec<u8>,
}

fn running() -> &'static Mutex<HashMap<std::thread::ThreadId, Running>> {
    static R: OnceLock<Mutex<HashMap<std::thread::ThreadId, Running>>> = OnceLock::new();
    R.get_or_init(Default::default)
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// `fuzz/crashes/`, created.
pub fn crash_dir() -> PathBuf {
    let d = repo_root().join("fuzz/crashes");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Once per process: cap the address space (a scene asking for 50 million particles fails to
/// allocate instead of taking the machine's memory) and start the hang watchdog, which saves the
/// input of a case running past `GRAINS_FUZZ_HANG_SECS` into `fuzz/crashes/` and exits.
fn setup() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        let mb = env_u64("GRAINS_FUZZ_MEM_MB", 4096);
        if mb > 0 {
            let lim = libc::rlimit { rlim_cur: mb << 20, rlim_max: libc::RLIM_INFINITY };
            // SAFETY: setrlimit with a valid struct has no memory-safety requirement.
            unsafe {
                let mut old = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
                if libc::getrlimit(libc::RLIMIT_AS, &mut old) == 0 {
                    let lim = libc::rlimit { rlim_max: old.rlim_max, rlim_cur: lim.rlim_cur.min(old.rlim_max) };
                    libc::setrlimit(libc::RLIMIT_AS, &lim);
                }
            }
        }
        let hang = Duration::from_secs(env_u64("GRAINS_FUZZ_HANG_SECS", 20));
        std::thread::spawn(move || loop {
            std::thread::sleep(Duration::from_millis(500));
            let map = running().lock().unwrap_or_else(|e| e.into_inner());
            for r in map.values() {
                if r.since.elapsed() > hang {
                    let p = save(&r.target, "hang", &r.bytes);
                    eprintln!(
                        "FUZZ HANG target={} after {:.0} s: input saved to {}",
                        r.target,
                        r.since.elapsed().as_secs_f64(),
                        p.display()
                    );
                    std::process::exit(70);
                }
            }
        });
    });
}

/// Save a reproducer as `fuzz/crashes/<target>-<kind>-latest`: while proptest shrinks a failure
/// each smaller failing input replaces the last, so the file ends as the smallest. Returns its path.
pub fn save(target: &str, kind: &str, bytes: &[u8]) -> PathBuf {
    let p = crash_dir().join(format!("{target}-{kind}-latest"));
    let _ = std::fs::write(&p, bytes);
    p
}

/// Execution counts per target for the summary line.
fn counters() -> &'static Mutex<HashMap<String, (u64, Instant)>> {
    static C: OnceLock<Mutex<HashMap<String, (u64, Instant)>>> = OnceLock::new();
    C.get_or_init(Default::default)
}

static EXECS: AtomicU64 = AtomicU64::new(0);

/// Run `check` on one input: a panic is caught and reported as a failure (and saved), as is a
/// verdict of `Err`. During a campaign (`GRAINS_FUZZ_CASES` set) the input is also written to
/// `fuzz/crashes/<target>-current` first, so that an abort (a failed allocation) leaves it behind.
pub fn judge(target: &str, bytes: &[u8], check: impl FnOnce(&[u8]) -> Verdict) -> Result<(), TestCaseError> {
    setup();
    if std::env::var_os("GRAINS_FUZZ_CASES").is_some() {
        let _ = std::fs::write(crash_dir().join(format!("{target}-current")), bytes);
    }
    let id = std::thread::current().id();
    running()
        .lock()
        .unwrap()
        .insert(id, Running { target: target.to_string(), since: Instant::now(), bytes: bytes.to_vec() });
    let got = catch_unwind(AssertUnwindSafe(|| check(bytes)));
    running().lock().unwrap().remove(&id);
    EXECS.fetch_add(1, Ordering::Relaxed);
    counters().lock().unwrap().entry(target.to_string()).or_insert((0, Instant::now())).0 += 1;
    match got {
        Ok(Ok(())) => Ok(()),
        Ok(Err(why)) => {
            let p = save(target, "bad", bytes);
            Err(TestCaseError::fail(format!("{target}: {why} (input saved to {})", p.display())))
        }
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            let p = save(target, "panic", bytes);
            Err(TestCaseError::fail(format!("{target}: panic: {msg} (input saved to {})", p.display())))
        }
    }
}

/// Cases per proptest run of a campaign (the time limit is checked between them).
const ROUND: u64 = 250;

/// Run a campaign: `cases` inputs from `strategy` (GRAINS_FUZZ_CASES, else `default_cases`), each
/// judged by `check`, in rounds of [`ROUND`] cases until the cases are done or
/// `GRAINS_FUZZ_SECS` have passed; prints `FUZZ RESULT target=… execs=… secs=… crashes=…`. A
/// failure is shrunk by proptest and the smallest failing input is left in
/// `fuzz/crashes/<target>-<kind>-latest`.
pub fn campaign<S: Strategy<Value = Case>>(
    target: &str,
    default_cases: u32,
    strategy: S,
    check: impl Fn(&[u8]) -> Verdict,
) {
    let cases: u64 =
        std::env::var("GRAINS_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default_cases.into());
    let secs = std::env::var("GRAINS_FUZZ_SECS").ok().and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::INFINITY);
    let fixed = std::env::var("GRAINS_FUZZ_SEED").ok().and_then(|v| v.parse::<u64>().ok());
    let start = Instant::now();
    let before = counters().lock().unwrap().get(target).map_or(0, |c| c.0);
    let (mut left, mut round, mut result) = (cases, 0u64, Ok(()));
    let mut last_report = Instant::now();
    while left > 0 && start.elapsed().as_secs_f64() < secs && result.is_ok() {
        let n = left.min(ROUND);
        left -= n;
        let config = Config { cases: n as u32, failure_persistence: None, max_shrink_iters: 4096, ..Config::default() };
        let mut runner = match fixed {
            Some(seed) => {
                let mut key = [0u8; 32];
                key[..8].copy_from_slice(&seed.to_le_bytes());
                key[8..16].copy_from_slice(&round.to_le_bytes());
                TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key))
            }
            None => TestRunner::new(config),
        };
        result = runner.run(&strategy, |case| judge(target, &case.bytes, &check));
        round += 1;
        if cases > ROUND && last_report.elapsed() > Duration::from_secs(30) {
            last_report = Instant::now();
            let execs = counters().lock().unwrap().get(target).map_or(0, |c| c.0) - before;
            eprintln!("FUZZ PROGRESS target={target} execs={execs} secs={:.1}", start.elapsed().as_secs_f64());
        }
    }
    let execs = counters().lock().unwrap().get(target).map_or(0, |c| c.0) - before;
    let crashes = u32::from(result.is_err());
    eprintln!("FUZZ RESULT target={target} execs={execs} secs={:.1} crashes={crashes}", start.elapsed().as_secs_f64());
    if let Err(e) = result {
        panic!("{target}: {e}");
    }
}

/// Replay every file of `fuzz/seeds/<target>` and `fuzz/regressions/<target>` through `check`.
pub fn replay(target: &str, seed_dir: &str, exts: &[&str], check: impl Fn(&[u8]) -> Verdict) {
    let root = repo_root().join("fuzz");
    let mut files = files_in(&root.join("seeds").join(seed_dir), exts);
    files.extend(files_in(&root.join("regressions").join(target), &[]));
    assert!(!files.is_empty());
    for (name, bytes) in files {
        if let Err(e) = judge(target, &bytes, &check) {
            panic!("{name}: {e}");
        }
    }
}

/// A scratch folder for a target's files, one per process and thread.
pub fn scratch(target: &str) -> PathBuf {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    thread_local!(static ME: u64 = NEXT.fetch_add(1, Ordering::Relaxed));
    let d = std::env::temp_dir().join(format!("grains-fuzz-{}-{target}-{}", std::process::id(), ME.with(|m| *m)));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Step an accepted input's simulation three times (after the step-0 forces unless `forces_ready`),
/// stopping at the first physics error: what every harness asks of an input it accepts is that this
/// never panics.
pub fn step_a_few(sim: &mut grains_core::Simulation, forces_ready: bool) {
    if forces_ready || sim.compute_forces().is_ok() {
        for _ in 0..3 {
            if sim.step().is_err() {
                break;
            }
        }
    }
}
