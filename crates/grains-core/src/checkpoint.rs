//! Checkpoints: the whole changing state of a run, so that `grains run --resume DIR` continues it
//! bit-identically.
//!
//! A checkpoint file is our own fixed header, then a postcard (serde) payload:
//!
//! | bytes  | what                                                                  |
//! |--------|-----------------------------------------------------------------------|
//! | 0..8   | magic `GRAINSCK`                                                      |
//! | 8..12  | format version, u32 little-endian ([`FORMAT_VERSION`])                |
//! | 12..20 | step of the state, u64                                                |
//! | 20..28 | FNV-1a hash of the run folder's `scene.toml` bytes, u64               |
//! | 28..36 | payload length, u64                                                   |
//! | 36..40 | CRC-32 of the payload, u32                                            |
//! | 40..   | payload: grains version, the simulation's state, the run writer's     |
//!
//! Files are `checkpoints/checkpoint_<step>.ckpt`, written to a temporary name, synced and
//! renamed; the newest two are kept.

use crate::output::run_dir::WriterSaved;
use crate::sim::{SimState, SimStateRef, Simulation};
use std::path::{Path, PathBuf};

/// The first bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"GRAINSCK";
/// Version of the layout; a checkpoint of another version is refused.
pub const FORMAT_VERSION: u32 = 1;
/// Size of the fixed header, bytes.
pub const HEADER_LEN: usize = 40;
/// The folder of a run's checkpoints.
pub const DIR: &str = "checkpoints";
/// How many checkpoints are kept.
pub const KEEP: usize = 2;

/// Why a checkpoint cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct CheckpointError(pub String);

/// A checkpoint whose header and checksum are good; its payload is read by [`Checkpoint::restore`].
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// Step of the state.
    pub step: u64,
    /// Hash of the `scene.toml` it was written for ([`scene_hash`]).
    pub scene_hash: u64,
    payload: Vec<u8>,
}

/// FNV-1a, 64 bit, of `bytes` (a fingerprint of the scene file; not for security).
pub fn scene_hash(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The bytes of a checkpoint of `sim` and the writer state `writer`, for scene hash `scene`.
pub fn encode(sim: &Simulation, writer: &WriterSaved, scene: u64) -> Result<Vec<u8>, CheckpointError> {
    encode_with(sim, writer, scene, &())
}

/// [`encode`] with `extra` after the writer's state in the payload (a rank's part of a decomposed
/// run adds its domain's state). `()` adds no byte, so [`encode`]'s files are unchanged.
pub fn encode_with<E: serde::Serialize>(
    sim: &Simulation,
    writer: &WriterSaved,
    scene: u64,
    extra: &E,
) -> Result<Vec<u8>, CheckpointError> {
    let state: (&str, SimStateRef, &WriterSaved, &E) = (crate::VERSION, sim.state(), writer, extra);
    let failed = |e: postcard::Error| CheckpointError(format!("cannot encode the state: {e}"));
    // Two passes, the first only counting bytes, so that the file is built in one buffer of exactly its
    // size: serialising into a growing vector and then copying it behind the header held up to three
    // times the state (at 100,000 particles about 110 MB more than the state while a checkpoint was
    // written; massif).
    let len = postcard::to_extend(&state, CountBytes(0)).map_err(failed)?.0;
    let mut out = Vec::with_capacity(HEADER_LEN + len);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&sim.step.to_le_bytes());
    out.extend_from_slice(&scene.to_le_bytes());
    out.extend_from_slice(&(len as u64).to_le_bytes());
    out.extend_from_slice(&[0; 4]); // the payload's CRC-32, filled in below
    let mut out = postcard::to_extend(&state, out).map_err(failed)?;
    if out.len() != HEADER_LEN + len {
        return Err(CheckpointError(format!(
            "cannot encode the state: it came to {} bytes, counted {len}",
            out.len() - HEADER_LEN
        )));
    }
    let crc = crc32fast::hash(&out[HEADER_LEN..]);
    out[HEADER_LEN - 4..HEADER_LEN].copy_from_slice(&crc.to_le_bytes());
    Ok(out)
}

/// Counts the bytes a serialiser gives it, keeping none.
struct CountBytes(usize);

impl Extend<u8> for CountBytes {
    fn extend<I: IntoIterator<Item = u8>>(&mut self, bytes: I) {
        self.0 += bytes.into_iter().count();
    }
}

fn le_u64(b: &[u8]) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[..8]);
    u64::from_le_bytes(a)
}

fn le_u32(b: &[u8]) -> u32 {
    let mut a = [0u8; 4];
    a.copy_from_slice(&b[..4]);
    u32::from_le_bytes(a)
}

/// Check a checkpoint's header, length and checksum.
pub fn decode(bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
    let bad = |why: String| Err(CheckpointError(why));
    if bytes.len() < HEADER_LEN {
        return bad(format!("it is {} bytes long, shorter than the {HEADER_LEN}-byte header", bytes.len()));
    }
    if &bytes[..8] != MAGIC {
        return bad("it does not start with GRAINSCK: not a grains checkpoint".into());
    }
    let version = le_u32(&bytes[8..]);
    if version != FORMAT_VERSION {
        return bad(format!("it has format version {version}; this grains reads version {FORMAT_VERSION}"));
    }
    let len = le_u64(&bytes[28..]);
    let have = (bytes.len() - HEADER_LEN) as u64;
    if len != have {
        return bad(format!("it is truncated or padded: the header says {len} payload bytes, the file has {have}"));
    }
    let payload = &bytes[HEADER_LEN..];
    if crc32fast::hash(payload) != le_u32(&bytes[36..]) {
        return bad("its checksum does not match: the file is damaged".into());
    }
    Ok(Checkpoint { step: le_u64(&bytes[12..]), scene_hash: le_u64(&bytes[20..]), payload: payload.to_vec() })
}

impl Checkpoint {
    /// Put the checkpoint's state into `sim` (made from the run's scene at step 0), giving the run
    /// writer's state.
    pub fn restore(self, sim: &mut Simulation) -> Result<WriterSaved, CheckpointError> {
        self.restore_with::<()>(sim).map(|(w, ())| w)
    }

    /// [`Checkpoint::restore`] of a checkpoint written by [`encode_with`], giving its `extra` too.
    pub fn restore_with<E: serde::de::DeserializeOwned>(
        self,
        sim: &mut Simulation,
    ) -> Result<(WriterSaved, E), CheckpointError> {
        let (_version, state, writer, extra): (String, SimState, WriterSaved, E) = postcard::from_bytes(&self.payload)
            .map_err(|e| CheckpointError(format!("its state cannot be read ({e}): the file is damaged")))?;
        sim.restore(state).map_err(|e| CheckpointError(format!("it does not fit the scene: {e}")))?;
        if sim.step != self.step {
            return Err(CheckpointError(format!("its state is at step {}, its header says {}", sim.step, self.step)));
        }
        Ok((writer, extra))
    }
}

/// The checkpoint file of `step` in run folder `dir`.
pub fn path_of(dir: &Path, step: u64) -> PathBuf {
    dir.join(DIR).join(format!("checkpoint_{step:012}.ckpt"))
}

/// The checkpoints in run folder `dir`, newest (highest step) first.
pub fn list(dir: &Path) -> Vec<(u64, PathBuf)> {
    let mut found: Vec<(u64, PathBuf)> = std::fs::read_dir(dir.join(DIR))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            let step = name.strip_prefix("checkpoint_")?.strip_suffix(".ckpt")?.parse().ok()?;
            Some((step, e.path()))
        })
        .collect();
    found.sort_by_key(|f| std::cmp::Reverse(f.0));
    found
}

/// Write `bytes` as the checkpoint of `step` in `dir` (temporary name, sync, rename), then remove
/// all but the newest [`KEEP`].
pub fn write(dir: &Path, step: u64, bytes: &[u8]) -> std::io::Result<PathBuf> {
    let path = path_of(dir, step);
    std::fs::create_dir_all(dir.join(DIR))?;
    // A run killed while writing one leaves its temporary file: remove any.
    remove_temp_files(dir, |_| true);
    write_synced(&path, bytes)?;
    for (_, old) in list(dir).into_iter().skip(KEEP) {
        let _ = std::fs::remove_file(old);
    }
    Ok(path)
}

/// The checkpoint file of rank `rank` of a run on `ranks` processes at `step` in run folder `dir`:
/// `checkpoints/checkpoint_<step>.rank<r>-of<P>.ckpt` (one process's [`list`] does not take it).
pub fn rank_path_of(dir: &Path, step: u64, rank: usize, ranks: usize) -> PathBuf {
    dir.join(DIR).join(format!("checkpoint_{step:012}.rank{rank:04}-of{ranks:04}.ckpt"))
}

/// The ranks' checkpoints in run folder `dir`, as (step, ranks of the run, the ranks whose file is
/// there, increasing), newest first, then by number of ranks.
pub fn rank_sets(dir: &Path) -> Vec<(u64, usize, Vec<usize>)> {
    let mut files: Vec<(u64, usize, usize)> = std::fs::read_dir(dir.join(DIR))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            let rest = name.strip_prefix("checkpoint_")?.strip_suffix(".ckpt")?;
            let (step, rest) = rest.split_once(".rank")?;
            let (rank, ranks) = rest.split_once("-of")?;
            Some((step.parse().ok()?, ranks.parse().ok()?, rank.parse().ok()?))
        })
        .collect();
    files.sort_by_key(|&(step, ranks, rank)| (std::cmp::Reverse(step), ranks, rank));
    let mut sets: Vec<(u64, usize, Vec<usize>)> = Vec::new();
    for (step, ranks, rank) in files {
        match sets.last_mut() {
            Some(s) if s.0 == step && s.1 == ranks => s.2.push(rank),
            _ => sets.push((step, ranks, vec![rank])),
        }
    }
    sets
}

/// Write `bytes` to `path` through its temporary name, synced to disk before the rename (a
/// checkpoint is what a crash must not lose).
pub fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let tmp = crate::output::atomic::temp_name(path);
    {
        let mut f = std::fs::File::create(&tmp)?;
        let written = f.write_all(bytes).and_then(|_| f.sync_all());
        if let Err(e) = written {
            let _ = std::fs::remove_file(&tmp);
            return Err(e);
        }
    }
    std::fs::rename(&tmp, path)
}

/// Read and check the checkpoint file `path`, written for the scene whose `scene.toml` hashes to
/// `scene` (why it cannot be used otherwise: unreadable, damaged, or for another scene).
pub fn read_for(path: &Path, scene: u64) -> Result<Checkpoint, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|e| CheckpointError(format!("cannot read it: {e}")))?;
    let c = decode(&bytes)?;
    if c.scene_hash != scene {
        return Err(CheckpointError("it was written for another scene.toml (the scene was edited since)".into()));
    }
    Ok(c)
}

/// Remove the temporary files a killed run left in `dir`'s checkpoint folder, those whose name
/// `which` takes.
pub fn remove_temp_files(dir: &Path, which: impl Fn(&str) -> bool) {
    for e in std::fs::read_dir(dir.join(DIR)).into_iter().flatten().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if crate::output::atomic::is_temp_name(&name) && which(&name) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// The newest checkpoint of `dir` that reads back and that `accept` takes (it restores it), with a
/// warning for each newer one that does not: a damaged newest checkpoint falls back to the one
/// before it.
pub fn newest_usable<T>(
    dir: &Path,
    scene: u64,
    warn: &mut dyn FnMut(&str),
    mut accept: impl FnMut(Checkpoint) -> Result<T, CheckpointError>,
) -> Option<(u64, T)> {
    for (_, path) in list(dir) {
        let used = read_for(&path, scene).and_then(|c| {
            let step = c.step;
            accept(c).map(|t| (step, t))
        });
        match used {
            Ok(t) => return Some(t),
            Err(e) => {
                warn(&format!("warning: checkpoint {} is not usable: {e}; trying the one before", path.display()))
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scene;

    const SCENE: &str = "[simulation]\ntime_step = 2e-5\nsteps = 1000\ngravity = [0, 0, -9.81]\n\
        [[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 500\nrestitution = 0.3\nsliding_friction = 0.5\nrolling_friction = 0.1\n\
        [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\n\
        [[pour]]\nregion = { shape = \"box\", min = [-0.005, -0.005, 0.002], max = [0.005, 0.005, 0.01] }\nrate = 5000\ncount = 40\nsize = 1e-3\nseed = 3\n";

    fn advance(sim: &mut Simulation, steps: u64) {
        for _ in 0..steps {
            sim.step().unwrap();
            if sim.next_event(sim.step - 1) == sim.step {
                sim.handle_events().unwrap();
            }
        }
    }

    /// A state written and read back goes on exactly as the original: the same positions, spins
    /// and contact springs, bit for bit, 400 steps later (with particles poured in between).
    #[test]
    fn a_restored_simulation_goes_on_bit_identically() {
        let scene = Scene::parse(SCENE, "ck.toml").unwrap();
        let mut a = Simulation::new(&scene);
        a.compute_forces().unwrap();
        advance(&mut a, 400);
        let bytes = encode(&a, &WriterSaved::default(), 7).unwrap();
        let c = decode(&bytes).unwrap();
        assert_eq!((c.step, c.scene_hash), (400, 7));
        let mut b = Simulation::new(&scene);
        assert_eq!(c.restore(&mut b).unwrap(), WriterSaved::default());
        advance(&mut a, 400);
        advance(&mut b, 400);
        let (pa, pb) = (&a.world.particles, &b.world.particles);
        assert!(pa.len() > 20, "the pour inserted {}", pa.len());
        assert_eq!(pa.id, pb.id);
        for i in 0..pa.len() {
            assert_eq!(pa.position[i].to_array().map(f64::to_bits), pb.position[i].to_array().map(f64::to_bits));
            assert_eq!(
                pa.angular_velocity[i].to_array().map(f64::to_bits),
                pb.angular_velocity[i].to_array().map(f64::to_bits)
            );
        }
        assert_eq!(a.list.spring.len(), b.list.spring.len());
        assert!(a.list.spring.iter().zip(&b.list.spring).all(|(x, y)| x.to_array() == y.to_array()));
    }

    /// Each kind of damage is named: length, magic, version, checksum.
    #[test]
    fn damage_is_reported_for_what_it_is() {
        let scene = Scene::parse(SCENE, "ck.toml").unwrap();
        let mut sim = Simulation::new(&scene);
        sim.compute_forces().unwrap();
        let good = encode(&sim, &WriterSaved::default(), 1).unwrap();
        let err = |b: &[u8]| decode(b).unwrap_err().0;
        assert!(err(&good[..10]).contains("shorter than the 40-byte header"));
        let mut m = good.clone();
        m[0] = b'X';
        assert!(err(&m).contains("not a grains checkpoint"));
        let mut v = good.clone();
        v[8] = 2;
        assert!(err(&v).contains("format version 2"));
        assert!(err(&good[..good.len() - 1]).contains("truncated"));
        let mut f = good.clone();
        *f.last_mut().unwrap() ^= 1;
        assert!(err(&f).contains("checksum"));
        // The scene hash is FNV-1a: its published test vector for "a".
        assert_eq!(scene_hash(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
