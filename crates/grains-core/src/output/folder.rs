//! A run folder that is always one run (issue 9, item 1; defects B2, B3, B6, B7).
//!
//! Before a run looks at or changes anything in its folder it takes the folder's lock,
//! `DIR/.grains.lock` (an advisory lock on the file, held by the [`RunFolder`] for the whole run and
//! released by the operating system when the process ends, however it ends). A second run into the
//! folder is refused at once, with the pid of the run that holds it.
//!
//! Every file and folder the run writes is first appended to the manifest, `DIR/.grains-manifest`:
//! one path relative to the folder per line, folders ending in `/`, written (unbuffered) before the
//! file is created, so that a run killed at any moment leaves no file the manifest does not name. A
//! listed file also covers its temporary name `.NAME.tmp` ([`super::atomic::temp_name`]). The
//! post-processing outputs of a run folder (`plots/`, `render/`, `blender/`, `view.py`) count as the
//! run's own when the folder has a manifest.
//!
//! A new run ([`FolderMode::New`]) takes a folder that is missing or empty. `--force`
//! ([`FolderMode::Force`]) first removes what the manifest lists and the post-processing outputs,
//! never anything else, and never through a symbolic link; it refuses, before removing anything,
//! when a file grains did not write has a name a run writes. [`FolderMode::Resume`] continues a
//! grains run folder as it is.

use crate::error::RunError;
use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The lock file of a run folder.
pub const LOCK: &str = ".grains.lock";
/// The manifest of a run folder: every file and folder its run wrote.
pub const MANIFEST: &str = ".grains-manifest";
/// First line of a manifest (its format version).
pub const MANIFEST_HEADER: &str = "# grains run folder manifest, version 1";

/// The names a grains run writes at the top of its folder (folders end in `/`). A file of one of
/// these names (or its temporary name) that the manifest does not list is never overwritten. A new
/// kind of file at the top of the folder must be added here, and listed with [`RunFolder::record`].
pub const RUN_NAMES: &[&str] = &[
    "scene.toml",
    "run.log",
    "motion_data.txt",
    "stats.csv",
    "walls.csv",
    "particles.pvd",
    "walls.pvd",
    "contacts.pvd",
    "output/",
    "particles/",
    "walls/",
    "contacts/",
    "checkpoints/",
    "inputs/",
];

/// What the post-processing commands write into a run folder (`grains plot`, `render`,
/// `export blender`, `paraview`): the run's own when the folder has a manifest.
pub const POST_NAMES: &[&str] = &["plots/", "render/", "blender/", "view.py"];

/// How [`claim`] treats what is already in the folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FolderMode {
    /// The folder must be missing or empty (it may hold only the lock file).
    New,
    /// Replace an earlier grains run: remove what its manifest lists (and its post-processing
    /// outputs); files grains did not write stay, and a run that would overwrite one is refused.
    Force,
    /// Continue the grains run in the folder: it must have a manifest; nothing is removed.
    Resume,
}

/// A claimed run folder: its lock (held until this value is dropped) and its manifest.
#[derive(Debug)]
pub struct RunFolder {
    dir: PathBuf,
    _lock: File,
    manifest: File,
    listed: HashSet<String>,
}

impl RunFolder {
    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// List `rel` (a path relative to the folder with `/` separators; a folder ends in `/`) in the
    /// manifest, unless it is listed already, and give its path. Call before creating it.
    pub fn record(&mut self, rel: &str) -> Result<PathBuf, RunError> {
        if !self.listed.contains(rel) {
            let line = format!("{}\n", escape(rel));
            self.manifest.write_all(line.as_bytes()).map_err(|e| {
                RunError::io(format!("cannot write the run folder's manifest {}", self.dir.join(MANIFEST).display()), e)
            })?;
            self.listed.insert(rel.to_string());
        }
        Ok(self.dir.join(rel.trim_end_matches('/')))
    }

    /// List the folder `rel` (without a trailing `/`) and create it.
    pub fn create_dir(&mut self, rel: &str) -> Result<PathBuf, RunError> {
        let path = self.record(&format!("{rel}/"))?;
        std::fs::create_dir_all(&path).map_err(|e| RunError::io(format!("cannot create {}", path.display()), e))?;
        Ok(path)
    }

    /// Whether `rel` is listed.
    pub fn is_listed(&self, rel: &str) -> bool {
        self.listed.contains(rel)
    }
}

/// The paths the manifest of `dir` lists, in order; `None` when it has none.
pub fn read_manifest(dir: &Path) -> Result<Option<Vec<String>>, RunError> {
    let path = dir.join(MANIFEST);
    match std::fs::symlink_metadata(&path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(RunError::io(format!("cannot read {}", path.display()), e)),
        Ok(m) if !m.is_file() => return Err(not_ours(dir, MANIFEST)),
        Ok(_) => {}
    }
    let bytes = std::fs::read(&path).map_err(|e| RunError::io(format!("cannot read {}", path.display()), e))?;
    let text = String::from_utf8(bytes).map_err(|_| not_ours(dir, MANIFEST))?;
    let mut lines = text.split('\n');
    if lines.next() != Some(MANIFEST_HEADER) {
        return Err(not_ours(dir, MANIFEST));
    }
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.is_empty() {
            continue;
        }
        let rel = unescape(line);
        if !is_inside(&rel) {
            return Err(RunError::Folder(format!(
                "{}, line {}: `{line}` is not a path inside the folder, so grains did not write this \
                 manifest; remove the folder's files yourself, or choose another folder with --out",
                path.display(),
                k + 2
            )));
        }
        out.push(rel);
    }
    Ok(Some(out))
}

fn not_ours(dir: &Path, name: &str) -> RunError {
    RunError::Folder(format!(
        "the run folder {} holds {name}, which grains did not write (it is not a grains {}); \
         remove it, or choose another folder with --out",
        dir.display(),
        if name == LOCK { "lock file" } else { "manifest" }
    ))
}

/// A relative path with `/` separators and no `.`, `..` or empty part (a trailing `/` allowed).
fn is_inside(rel: &str) -> bool {
    let body = rel.strip_suffix('/').unwrap_or(rel);
    !body.is_empty() && !body.contains('\0') && body.split('/').all(|c| !c.is_empty() && c != "." && c != "..")
}

/// One manifest line for `rel`: `\` and line breaks escaped, so that any file name fits on one line.
fn escape(rel: &str) -> String {
    rel.replace('\\', "\\\\").replace('\n', "\\n").replace('\r', "\\r")
}

fn unescape(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut it = line.chars();
    while let Some(c) = it.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match it.next() {
            Some('n') => out.push('\n'),
            Some('r') => out.push('\r'),
            Some(o) => out.push(o),
            None => out.push('\\'),
        }
    }
    out
}

/// Names for people: at most five of `names`, then how many more.
fn some_of(names: &[String]) -> String {
    let mut s = names.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
    if names.len() > 5 {
        s.push_str(&format!(" and {} more", names.len() - 5));
    }
    s
}

/// The entries of `dir` (names, folders with a trailing `/`), sorted.
fn entries(dir: &Path) -> Result<Vec<String>, RunError> {
    let rd =
        std::fs::read_dir(dir).map_err(|e| RunError::io(format!("cannot read the run folder {}", dir.display()), e))?;
    let mut out = Vec::new();
    for e in rd {
        let e = e.map_err(|e| RunError::io(format!("cannot read the run folder {}", dir.display()), e))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let is_dir = e.file_type().map(|t| t.is_dir()).unwrap_or(false);
        out.push(if is_dir { format!("{name}/") } else { name });
    }
    out.sort();
    Ok(out)
}

/// The file-system root or the user's home folder: never a run folder, whatever the mode.
fn refuse_special(dir: &Path) -> Result<(), RunError> {
    let Ok(canon) = dir.canonicalize() else { return Ok(()) };
    let what = if canon.parent().is_none() {
        "the file-system root"
    } else if std::env::var_os("HOME").and_then(|h| Path::new(&h).canonicalize().ok()).is_some_and(|h| h == canon) {
        "your home folder"
    } else {
        return Ok(());
    };
    Err(RunError::Folder(format!(
        "refusing to use {} as a run folder: it is {what}; give the run a folder of its own, \
         such as --out {}",
        dir.display(),
        dir.join("run").display()
    )))
}

/// Take the lock of `dir` (the lock file created when missing) and write our pid into it. Gives the
/// lock file and its text before (`None` when this call created it).
fn lock(dir: &Path) -> Result<(File, Option<Vec<u8>>), RunError> {
    let path = dir.join(LOCK);
    let what = || format!("cannot lock the run folder {} ({})", dir.display(), path.display());
    for _ in 0..5 {
        if std::fs::symlink_metadata(&path).is_ok_and(|m| !m.is_file()) {
            return Err(not_ours(dir, LOCK));
        }
        let (mut file, created) = match OpenOptions::new().read(true).write(true).create_new(true).open(&path) {
            Ok(f) => (f, true),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                (OpenOptions::new().read(true).write(true).open(&path).map_err(|e| RunError::io(what(), e))?, false)
            }
            Err(e) => return Err(RunError::io(what(), e)),
        };
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                let pid = text.trim();
                let by = if pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
                    "another grains run".to_string()
                } else {
                    format!("another grains run (pid {pid})")
                };
                return Err(RunError::Folder(format!(
                    "the run folder {} is in use by {by}; wait for it to end, or choose another folder with --out",
                    dir.display()
                )));
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(RunError::io(what(), e)),
        }
        // A lock file removed and made anew between our open and our lock is not the folder's lock:
        // take the lock of the file now at the path.
        if same_file(&file, &path) {
            let mut before = Vec::new();
            if !created {
                file.read_to_end(&mut before).map_err(|e| RunError::io(what(), e))?;
            }
            file.set_len(0).and_then(|_| file.rewind()).map_err(|e| RunError::io(what(), e))?;
            writeln!(file, "{}", std::process::id()).map_err(|e| RunError::io(what(), e))?;
            return Ok((file, (!created).then_some(before)));
        }
    }
    Err(RunError::io(what(), std::io::Error::other("the lock file keeps being replaced")))
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::symlink_metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.is_file()
}

/// Claim `dir` for a run: take its lock, then check (and with [`FolderMode::Force`] clear) what it
/// holds, and start its manifest. The folder is created when missing.
pub fn claim(dir: &Path, mode: FolderMode) -> Result<RunFolder, RunError> {
    refuse_special(dir)?;
    let d = dir.display();
    std::fs::create_dir_all(dir).map_err(|e| RunError::io(format!("cannot create the output folder {d}"), e))?;
    let (lock_file, before) = lock(dir)?;
    match prepare(dir, mode) {
        Ok((manifest, listed)) => Ok(RunFolder { dir: dir.to_path_buf(), _lock: lock_file, manifest, listed }),
        Err(e) => {
            // A refused folder is left as it was found: the lock file removed, or its text put back.
            match before {
                None => {
                    let _ = std::fs::remove_file(dir.join(LOCK));
                }
                Some(text) => {
                    let mut f = &lock_file;
                    let _ = f.set_len(0).and_then(|_| f.rewind()).and_then(|_| f.write_all(&text));
                }
            }
            Err(e)
        }
    }
}

/// Everything after the lock: check (and clear) the folder; gives the manifest, open for appending,
/// and the paths it lists already.
fn prepare(dir: &Path, mode: FolderMode) -> Result<(File, HashSet<String>), RunError> {
    let d = dir.display();
    let found: Vec<String> = entries(dir)?.into_iter().filter(|n| n != LOCK).collect();
    let manifest = read_manifest(dir)?;
    let manifest_path = dir.join(MANIFEST);
    let open_err = |e| RunError::io(format!("cannot write the run folder's manifest {}", manifest_path.display()), e);
    match mode {
        FolderMode::New => {
            if let Some(listed) = &manifest {
                let listed: HashSet<String> = listed.iter().cloned().collect();
                let (run, others): (Vec<String>, Vec<String>) = found
                    .iter()
                    .filter(|n| *n != MANIFEST)
                    .cloned()
                    .partition(|n| covers(&listed, n) || POST_NAMES.contains(&n.as_str()));
                let beside = if others.is_empty() {
                    String::new()
                } else {
                    format!(", beside files grains did not write ({}), which --force leaves in place", some_of(&others))
                };
                return Err(RunError::Folder(format!(
                    "the run folder {d} already holds a grains run ({}){beside}; pass --force to replace it \
                     (grains then removes only what that run wrote), or choose another folder with --out",
                    if run.is_empty() { MANIFEST.to_string() } else { some_of(&run) }
                )));
            }
            if !found.is_empty() {
                return Err(RunError::Folder(format!(
                    "the run folder {d} holds files grains did not write ({}); choose a new or empty \
                     folder with --out (--force runs beside them but replaces only an earlier grains run: \
                     it never removes or overwrites a file grains did not write)",
                    some_of(&found)
                )));
            }
        }
        FolderMode::Resume => {
            let Some(listed) = manifest else {
                return Err(RunError::Folder(format!(
                    "{d} is not a grains run folder (it has no {MANIFEST}); give the folder of the run to resume"
                )));
            };
            let file = OpenOptions::new().append(true).open(&manifest_path).map_err(open_err)?;
            return Ok((file, listed.into_iter().collect()));
        }
        FolderMode::Force => {
            let listed: HashSet<String> = manifest.iter().flatten().cloned().collect();
            let clashes = clashes(dir, &listed, manifest.is_some())?;
            if !clashes.is_empty() {
                return Err(RunError::Folder(format!(
                    "the run folder {d} holds {}, which grains did not write (not listed in its {MANIFEST}) \
                     and a grains run writes; even with --force grains overwrites no file it did not write: \
                     move {} away, or choose another folder with --out",
                    some_of(&clashes),
                    if clashes.len() == 1 { "it" } else { "them" }
                )));
            }
            if let Some(listed) = &manifest {
                remove_run(dir, listed)?;
            }
        }
    }
    let mut file = File::create(&manifest_path).map_err(open_err)?;
    writeln!(file, "{MANIFEST_HEADER}").map_err(open_err)?;
    Ok((file, HashSet::new()))
}

/// Whether `rel` (a file) is covered by `listed`: listed itself, or the temporary name of a listed file.
fn covers(listed: &HashSet<String>, rel: &str) -> bool {
    if listed.contains(rel) {
        return true;
    }
    let (parent, name) = rel.rsplit_once('/').map(|(p, n)| (format!("{p}/"), n)).unwrap_or((String::new(), rel));
    name.strip_prefix('.')
        .and_then(|n| n.strip_suffix(".tmp"))
        .is_some_and(|orig| !orig.is_empty() && listed.contains(&format!("{parent}{orig}")))
}

/// The reserved top-level names and their temporary names.
fn reserved(name: &str) -> bool {
    let plain = name.strip_prefix('.').and_then(|n| n.strip_suffix(".tmp")).unwrap_or(name);
    RUN_NAMES.iter().chain(POST_NAMES).any(|r| r.trim_end_matches('/') == plain.trim_end_matches('/'))
        || name == MANIFEST
}

/// Files grains did not write at names a run writes: the reserved names at the top of the folder
/// that the manifest does not cover, and anything unlisted inside the run's own folders (`output/`,
/// `particles/`, ...). Folders end in `/`.
fn clashes(dir: &Path, listed: &HashSet<String>, has_manifest: bool) -> Result<Vec<String>, RunError> {
    let mut out = Vec::new();
    for name in entries(dir)? {
        if name == LOCK || name == MANIFEST || !reserved(&name) {
            continue;
        }
        let plain = name.trim_end_matches('/');
        if has_manifest && POST_NAMES.iter().any(|p| p.trim_end_matches('/') == plain) {
            continue;
        }
        let is_dir = name.ends_with('/');
        if is_dir && listed.contains(&name) {
            // The run's own folder: everything in it must be the run's.
            let sub = dir.join(plain);
            for inner in entries(&sub)? {
                let rel = format!("{name}{inner}");
                if inner.ends_with('/') || !covers(listed, &rel) {
                    out.push(rel);
                }
            }
        } else if is_dir || !covers(listed, &name) {
            out.push(name);
        }
    }
    Ok(out)
}

/// Whether every folder on the way from `dir` to `rel` is a real folder (not a symbolic link).
fn no_link_on_the_way(dir: &Path, rel: &str) -> bool {
    let mut p = dir.to_path_buf();
    let parts: Vec<&str> = rel.trim_end_matches('/').split('/').collect();
    for part in &parts[..parts.len() - 1] {
        p.push(part);
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.is_dir() => {}
            _ => return false,
        }
    }
    true
}

/// Remove an earlier run: the files its manifest lists (and their temporary names), its
/// post-processing outputs, then its folders once empty, then the manifest. A symbolic link is
/// removed as a link, never followed.
fn remove_run(dir: &Path, listed: &[String]) -> Result<(), RunError> {
    let err = |p: &Path| {
        let p = p.to_path_buf();
        move |e| RunError::io(format!("cannot remove {} (left by the earlier run)", p.display()), e)
    };
    let remove_file = |p: &Path| match std::fs::remove_file(p) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(err(p)(e)),
        _ => Ok(()),
    };
    for rel in listed.iter().filter(|r| !r.ends_with('/')) {
        if !no_link_on_the_way(dir, rel) {
            continue;
        }
        let path = dir.join(rel);
        let tmp = super::atomic::temp_name(&path);
        for p in [&path, &tmp] {
            if std::fs::symlink_metadata(p).is_ok_and(|m| !m.is_dir()) {
                remove_file(p)?;
            }
        }
    }
    for post in POST_NAMES {
        let path = dir.join(post.trim_end_matches('/'));
        let tmp = super::atomic::temp_name(&path);
        for p in [&path, &tmp] {
            match std::fs::symlink_metadata(p) {
                Ok(m) if m.is_dir() => std::fs::remove_dir_all(p).map_err(err(p))?,
                Ok(_) => remove_file(p)?,
                Err(_) => {}
            }
        }
    }
    // Folders deepest first; one that still holds something (not the run's) stays.
    let mut dirs: Vec<&String> = listed.iter().filter(|r| r.ends_with('/')).collect();
    dirs.sort_by_key(|r| std::cmp::Reverse(r.matches('/').count()));
    for rel in dirs {
        let path = dir.join(rel.trim_end_matches('/'));
        if !no_link_on_the_way(dir, rel) {
            continue;
        }
        match std::fs::symlink_metadata(&path) {
            Ok(m) if m.is_dir() => {
                let _ = std::fs::remove_dir(&path);
            }
            Ok(_) => remove_file(&path)?,
            Err(_) => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("grains-folder-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    /// Every file and folder in `dir` (relative, folders with a trailing `/`), sorted.
    fn tree(dir: &Path) -> Vec<String> {
        let mut out = Vec::new();
        let mut stack = vec![(dir.to_path_buf(), String::new())];
        while let Some((d, prefix)) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap().flatten() {
                let name = format!("{prefix}{}", e.file_name().to_string_lossy());
                if e.file_type().unwrap().is_dir() {
                    stack.push((e.path(), format!("{name}/")));
                    out.push(format!("{name}/"));
                } else {
                    out.push(name);
                }
            }
        }
        out.sort();
        out
    }

    /// A completed run's manifest lists every file and folder in the folder (besides the lock and the
    /// manifest), and every path it lists exists. The scene has walls, contacts and an STL input, so
    /// every kind of file is written: legacy frames, .vtp frames, walls, contacts, inputs/, the series.
    #[test]
    fn the_manifest_lists_exactly_what_a_run_wrote() {
        let d = temp("manifest");
        std::fs::create_dir_all(&d).unwrap();
        let src = d.join("src");
        std::fs::create_dir_all(&src).unwrap();
        // One triangle as an ASCII STL, a floor to land on.
        std::fs::write(
            src.join("tri.stl"),
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex -1 -1 0\nvertex 1 -1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
        )
        .unwrap();
        let scene_text = r#"
[simulation]
time_step = 1e-5
steps = 200
gravity = [0.0, 0.0, -9.81]

[[material]]
name = "m"
density = 1000.0
normal_stiffness = 1e4
restitution = 0.5
sliding_friction = 0.3

[[wall]]
name = "floor"
point = [0.0, 0.0, -0.5]
normal = [0.0, 0.0, 1.0]

[[wall]]
name = "mesh"
shape = "mesh"
file = "tri.stl"

[[particle]]
radius = 0.01
position = [0.0, 0.0, 0.0101]

[[particle]]
radius = 0.01
position = [0.0, 0.0, 0.0302]

[output]
output_frequency = 50
contacts = true
"#;
        std::fs::write(src.join("scene.toml"), scene_text).unwrap();
        let scene = crate::scene::Scene::load(&src.join("scene.toml")).unwrap_or_else(|e| panic!("{e}"));
        let run = d.join("run");
        let mut warn = |_: &str| {};
        crate::run::run_scene(&scene, &run, crate::run::RunOptions::new(&mut warn)).unwrap_or_else(|e| panic!("{e}"));
        let listed = read_manifest(&run).unwrap().expect("a manifest");
        let mut expected: Vec<String> = listed.clone();
        expected.push(LOCK.into());
        expected.push(MANIFEST.into());
        expected.sort();
        assert_eq!(tree(&run), expected, "the folder holds exactly what the manifest lists");
        // Listed once each.
        assert_eq!(listed.iter().collect::<HashSet<_>>().len(), listed.len());
        for want in [
            "scene.toml",
            "run.log",
            "inputs/",
            "inputs/tri.stl",
            "output/",
            "output/ptcl_0000.vtk",
            "output/ptcl.vtk.series",
            "particles/particles_0004.vtp",
            "particles.pvd",
            "walls/walls_still.vtp",
            "walls.pvd",
            "contacts/contacts_0000.vtp",
            "contacts.pvd",
            "stats.csv",
            "walls.csv",
            "motion_data.txt",
        ] {
            assert!(listed.iter().any(|l| l == want), "{want} not listed: {listed:?}");
        }
        // A folder is listed before anything in it.
        for (k, l) in listed.iter().enumerate() {
            if let Some((parent, _)) = l.trim_end_matches('/').rsplit_once('/') {
                let p = listed.iter().position(|x| *x == format!("{parent}/")).expect("parent listed");
                assert!(p < k, "{l} listed before its folder");
            }
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn manifest_lines_escape_any_file_name() {
        for name in ["inputs/a b.stl", "inputs/new\nline", "inputs/back\\slash\\n", "x\r"] {
            assert_eq!(unescape(&escape(name)), name);
            assert!(!escape(name).contains('\n'));
        }
    }

    #[test]
    fn manifest_paths_must_stay_inside_the_folder() {
        for bad in ["", "/etc/passwd", "../x", "a/../../b", "a//b", "./a", "/"] {
            assert!(!is_inside(bad), "{bad:?}");
        }
        for good in ["a", "output/", "output/ptcl_0000.vtk", ".a.tmp"] {
            assert!(is_inside(good), "{good:?}");
        }
        let d = temp("escape");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join(MANIFEST), format!("{MANIFEST_HEADER}\nscene.toml\n../../outside\n")).unwrap();
        let e = claim(&d, FolderMode::Force).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("not a path inside the folder"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn temporary_names_are_covered_by_their_file() {
        let listed: HashSet<String> = ["stats.csv", "output/ptcl_0001.vtk"].map(String::from).into_iter().collect();
        assert!(covers(&listed, "stats.csv"));
        assert!(covers(&listed, ".stats.csv.tmp"));
        assert!(covers(&listed, "output/.ptcl_0001.vtk.tmp"));
        assert!(!covers(&listed, ".run.log.tmp"));
        assert!(!covers(&listed, "output/.ptcl_0002.vtk.tmp"));
        assert!(!covers(&listed, ".tmp"));
    }

    /// `--force` never follows a symbolic link out of the folder. A link where the run's `output/`
    /// was is not the run's: refused, nothing removed. Links at listed names (a file, a file in the
    /// run's folder, `plots`) are removed as links, and what they point to stays.
    #[cfg(unix)]
    #[test]
    fn force_removes_links_and_never_what_they_point_to() {
        use std::os::unix::fs::symlink;
        let d = temp("links");
        let outside = d.join("outside");
        std::fs::create_dir_all(&outside).unwrap();
        std::fs::write(outside.join("ptcl_0000.vtk"), "keep").unwrap();
        std::fs::write(outside.join("keep.txt"), "keep").unwrap();
        let run = d.join("run");
        std::fs::create_dir_all(&run).unwrap();
        symlink(&outside, run.join("output")).unwrap();
        symlink(outside.join("keep.txt"), run.join("stats.csv")).unwrap();
        symlink(&outside, run.join("plots")).unwrap();
        let manifest = format!("{MANIFEST_HEADER}\noutput/\noutput/ptcl_0000.vtk\nstats.csv\n");
        std::fs::write(run.join(MANIFEST), &manifest).unwrap();
        let e = claim(&run, FolderMode::Force).unwrap_err().to_string();
        assert!(e.contains("holds output,") && e.contains("did not write"), "{e}");
        assert!(std::fs::symlink_metadata(run.join("stats.csv")).is_ok(), "a refusal removes nothing");
        // The run's own output/ folder with a link in it.
        std::fs::remove_file(run.join("output")).unwrap();
        std::fs::create_dir(run.join("output")).unwrap();
        symlink(outside.join("ptcl_0000.vtk"), run.join("output/ptcl_0000.vtk")).unwrap();
        drop(claim(&run, FolderMode::Force).unwrap_or_else(|e| panic!("{e}")));
        assert_eq!(std::fs::read_to_string(outside.join("ptcl_0000.vtk")).unwrap(), "keep");
        assert_eq!(std::fs::read_to_string(outside.join("keep.txt")).unwrap(), "keep");
        for gone in ["output", "stats.csv", "plots"] {
            assert!(std::fs::symlink_metadata(run.join(gone)).is_err(), "{gone} left");
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn resume_needs_a_grains_run_and_keeps_its_files() {
        let d = temp("resume");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        let e = claim(&d, FolderMode::Resume).unwrap_err().to_string();
        assert!(e.contains("not a grains run folder"), "{e}");
        assert!(!d.join(LOCK).exists(), "a refused folder is left as it was");
        std::fs::write(d.join(MANIFEST), format!("{MANIFEST_HEADER}\nstats.csv\n")).unwrap();
        std::fs::write(d.join("stats.csv"), "old").unwrap();
        let mut f = claim(&d, FolderMode::Resume).unwrap_or_else(|e| panic!("{e}"));
        assert!(f.is_listed("stats.csv"));
        f.record("stats.csv").unwrap();
        f.record("run.log").unwrap();
        drop(f);
        assert_eq!(read_manifest(&d).unwrap().unwrap(), ["stats.csv", "run.log"]);
        assert_eq!(std::fs::read_to_string(d.join("stats.csv")).unwrap(), "old");
        assert_eq!(std::fs::read_to_string(d.join("notes.txt")).unwrap(), "mine");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn the_root_folder_is_never_a_run_folder() {
        for mode in [FolderMode::New, FolderMode::Force] {
            let e = claim(Path::new("/"), mode).unwrap_err().to_string();
            assert!(e.contains("file-system root"), "{e}");
        }
    }
}
