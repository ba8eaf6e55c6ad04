//! The run folder writer: every observer of a run, driven once per step.

use super::atomic::{write_atomic, write_atomic_with, AtomicFile};
use super::folder::RunFolder;
use super::{legacy_vtk, motion, pyfloat, vtp};

use crate::error::RunError;
use crate::scene::{OutputSettings, Scene};
use crate::sim::Simulation;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Header of `stats.csv` (units: s, J, J, J, m/s, m/s, rad/s, rad/s, count, count, m, count, count, kg):
/// the last three are the particles poured so far, and those removed by outlets and their mass.
pub const STATS_HEADER: &str = "step,time,n_particles,kinetic_translational,kinetic_rotational,potential_gravity,mean_speed,max_speed,mean_angular_speed,max_angular_speed,contacts,wall_contacts,max_overlap,inserted,removed,removed_mass\n";

/// Frame files are written by a background thread, so file-system latency overlaps the time steps.
/// Buffers up to [`SPARE_MAX`] travel back for reuse (larger ones are freed: a frame's buffer is not
/// kept through the steps between frames); the first write error is reported by the next frame or by
/// `finish`. Particle and contact frames are instead streamed to their files by [`FileWriter::write_now`].
struct FileWriter {
    jobs: Option<std::sync::mpsc::SyncSender<(PathBuf, Vec<u8>)>>,
    spare: std::sync::mpsc::Receiver<Vec<u8>>,
    thread: Option<std::thread::JoinHandle<Result<(), RunError>>>,
    /// Files handed to the thread so far.
    sent: usize,
    /// Files the thread has written (renamed into place) so far, in the order sent.
    written: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

/// One series (`.pvd` or `.vtk.series`): its entries, and for each the number of files that must
/// be on disk before it may be listed (issue 9, B4: a series named frames still queued for the
/// writer thread, and a kill left them missing).
#[derive(Default)]
struct Series {
    entries: Vec<(f64, String)>,
    needs: Vec<usize>,
}

impl Series {
    fn push(&mut self, time: f64, name: String, needs: usize) {
        self.entries.push((time, name));
        self.needs.push(needs);
    }

    fn len(&self) -> usize {
        self.entries.len()
    }

    fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// A series of entries already on disk (read back from a checkpoint).
    fn on_disk(entries: Vec<(f64, String)>) -> Series {
        Series { needs: vec![0; entries.len()], entries }
    }

    /// The entries whose files are all on disk once `written` files are.
    fn listed(&self, written: usize) -> &[(f64, String)] {
        &self.entries[..self.needs.partition_point(|&n| n <= written)]
    }
}

/// Largest particle frame, in particles, encoded into a buffer and handed to the writer thread;
/// larger frames are streamed to their file on the stepping thread (no copy of a large frame). A
/// small frame's system calls (create, write, rename: about 60 µs on ext4 here) then overlap the
/// steps: the tutorial's 301 frames of one sphere cost its stepping thread no file-system time.
const BUFFERED_FRAME_MAX: usize = 1000;

/// Largest buffer the writer thread hands back for reuse, bytes.
const SPARE_MAX: usize = 1 << 20;

impl FileWriter {
    fn start() -> FileWriter {
        let (jobs, rx) = std::sync::mpsc::sync_channel::<(PathBuf, Vec<u8>)>(8);
        let (give_back, spare) = std::sync::mpsc::channel::<Vec<u8>>();
        let written = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let count = written.clone();
        let thread = std::thread::spawn(move || {
            // The first failure ends the thread: the next send, drain or join reports it.
            for (path, bytes) in rx {
                write_atomic(&path, &bytes).map_err(io(format!("cannot write {}", path.display())))?;
                count.fetch_add(1, std::sync::atomic::Ordering::Release);
                if bytes.capacity() <= SPARE_MAX {
                    let _ = give_back.send(bytes);
                }
            }
            Ok(())
        });
        FileWriter { jobs: Some(jobs), spare, thread: Some(thread), sent: 0, written }
    }

    /// A cleared buffer (a returned one when available).
    fn buffer(&self) -> Vec<u8> {
        let mut b = self.spare.try_recv().unwrap_or_default();
        b.clear();
        b
    }

    /// Queue a file; gives the number of files that are on disk once this one is.
    fn send(&mut self, path: PathBuf, bytes: Vec<u8>) -> Result<usize, RunError> {
        let sent = self.jobs.as_ref().map(|j| j.send((path, bytes)).is_ok()).unwrap_or(false);
        if sent {
            self.sent += 1;
            Ok(self.sent)
        } else {
            self.join().map(|_| self.sent)
        }
    }

    /// Write a file now on this thread, streamed by `fill` through a buffered writer to its
    /// temporary name and renamed into place (no buffer of the whole file), after every file sent
    /// before it is on disk, so the count of files on disk stays in the order they were queued; gives
    /// that count, as [`FileWriter::send`] does.
    fn write_now(
        &mut self,
        path: &Path,
        fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
    ) -> Result<usize, RunError> {
        self.drain()?;
        write_atomic_with(path, fill).map_err(io(format!("cannot write {}", path.display())))?;
        self.sent += 1;
        self.written.fetch_add(1, std::sync::atomic::Ordering::Release);
        Ok(self.sent)
    }

    /// Wait until every file sent is on disk (or the thread has failed: then its error).
    fn drain(&mut self) -> Result<(), RunError> {
        while self.written() < self.sent {
            if self.thread.as_ref().is_none_or(|t| t.is_finished()) {
                return self.join();
            }
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
        Ok(())
    }

    /// Files on disk so far.
    fn written(&self) -> usize {
        self.written.load(std::sync::atomic::Ordering::Acquire)
    }

    fn join(&mut self) -> Result<(), RunError> {
        self.jobs = None;
        match self.thread.take() {
            Some(t) => t
                .join()
                .unwrap_or_else(|_| Err(RunError::io("frame writer", std::io::Error::other("writer thread failed")))),
            None => Ok(()),
        }
    }
}

/// What a checkpoint keeps of the run writer: the series so far, the walls file, and how long the
/// text files were, so that a resumed run cuts them back and goes on.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WriterSaved {
    vtk: Vec<(f64, String)>,
    vtp: Vec<(f64, String)>,
    walls: Vec<(f64, String)>,
    contacts: Vec<(f64, String)>,
    /// m.
    wall_region: Option<([f64; 3], [f64; 3])>,
    wall_file: String,
    /// Bytes of motion_data.txt, stats.csv and walls.csv.
    motion_len: u64,
    stats_len: u64,
    walls_len: u64,
}

/// Writes a run folder (layout in [`crate::output`]).
pub struct RunWriter {
    /// The claimed folder: its lock, held while the writer lives, and its manifest, which lists every
    /// file before it is created.
    folder: RunFolder,
    settings: OutputSettings,
    steps: u64,
    motion: Option<AtomicFile>,
    /// motion_data.txt rows start with the particle's id (more than one particle, now or later).
    motion_ids: bool,
    stats: Option<AtomicFile>,
    text: Vec<u8>,
    stats_text: Vec<u8>,
    files: FileWriter,
    vtk_entries: Series,
    vtp_entries: Series,
    wall_entries: Series,
    /// Digits of the frame numbers in file names ([`legacy_vtk::frame_number_width`]).
    width: usize,
    /// The contact network of the frame being written, and the series of its files.
    contacts: crate::frame::ContactFrame,
    contact_entries: Series,
    /// The scene's walls (drawn at each frame's time when they move).
    scene_walls: Scene,
    walls_move: bool,
    wall_region: Option<([f64; 3], [f64; 3])>,
    wall_file: String,
    /// Files on disk once the last walls file is.
    wall_needs: usize,
    walls_csv: Option<AtomicFile>,
    walls_text: Vec<u8>,
    /// When the series files were last rewritten.
    series_written: Option<std::time::Instant>,
}

fn io(what: String) -> impl FnOnce(std::io::Error) -> RunError {
    move |e| RunError::io(what, e)
}

/// A text file of the run: started with `header`, or gone on with from its first `len` bytes.
fn text_file(path: &Path, header: &str, len: Option<u64>) -> Result<AtomicFile, RunError> {
    match len {
        Some(len) if len > 0 => {
            AtomicFile::resume(path, len).map_err(io(format!("cannot go on writing {}", path.display())))
        }
        _ => {
            let mut f = AtomicFile::create(path).map_err(io(format!("cannot create {}", path.display())))?;
            f.write_all(header.as_bytes()).map_err(io(format!("cannot write {}", path.display())))?;
            Ok(f)
        }
    }
}

/// Remove the frame files (`ext`) in `dir/sub` that no series entry in `keep` names (a resumed run
/// writes them again).
fn remove_unlisted(dir: &Path, sub: &str, ext: &str, keep: &std::collections::HashSet<String>) {
    for e in std::fs::read_dir(dir.join(sub)).into_iter().flatten().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let listed = keep.contains(&format!("{sub}/{name}")) || keep.contains(&name);
        // A killed run can leave a frame's temporary file too.
        let temporary = super::atomic::is_temp_name(&name);
        if (temporary || name.ends_with(ext) && !listed) && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Flush a text file's buffer and give its length so far, bytes (0 when the file is not written).
fn flush_text(f: &mut Option<AtomicFile>, buf: &mut Vec<u8>, name: &str) -> Result<u64, RunError> {
    let Some(f) = f.as_mut() else { return Ok(0) };
    f.write_all(buf).map_err(io(format!("cannot write {name}")))?;
    buf.clear();
    f.flushed_len().map_err(io(format!("cannot write {name}")))
}

impl RunWriter {
    /// Create the files of `scene` in the claimed run folder ([`super::folder::claim`]).
    pub fn create(mut folder: RunFolder, scene: &Scene) -> Result<RunWriter, RunError> {
        let dir = folder.dir().to_path_buf();
        let d = dir.display();
        // The scene as run, with the files it names copied into inputs/ so the folder stands alone.
        let (text, copies) = scene.relocated();
        if !copies.is_empty() {
            folder.create_dir("inputs")?;
            for (src, name) in copies {
                let bytes = std::fs::read(&src).map_err(io(format!("cannot read {}", src.display())))?;
                let path = folder.record(&format!("inputs/{name}"))?;
                write_atomic(&path, &bytes).map_err(io(format!("cannot write inputs/{name}")))?;
            }
        }
        let path = folder.record("scene.toml")?;
        write_atomic(&path, text.as_bytes()).map_err(io(format!("cannot write into the output folder {d}")))?;
        RunWriter::open(folder, scene, None)
    }

    /// Go on writing the claimed run folder of `scene` from a checkpoint's writer state (`None`:
    /// from the start): frames after it are removed, the series and text files cut back to it.
    pub fn resume(folder: RunFolder, scene: &Scene, saved: Option<WriterSaved>) -> Result<RunWriter, RunError> {
        let saved = saved.unwrap_or_default();
        let keep: std::collections::HashSet<String> = [&saved.vtk, &saved.vtp, &saved.walls, &saved.contacts]
            .into_iter()
            .flatten()
            .map(|(_, name)| name.clone())
            .collect();
        for (sub, ext) in [("output", ".vtk"), ("particles", ".vtp"), ("walls", ".vtp"), ("contacts", ".vtp")] {
            remove_unlisted(folder.dir(), sub, ext, &keep);
        }
        let mut w = RunWriter::open(folder, scene, Some(&saved))?;
        w.vtk_entries = Series::on_disk(saved.vtk);
        w.vtp_entries = Series::on_disk(saved.vtp);
        w.wall_entries = Series::on_disk(saved.walls);
        w.contact_entries = Series::on_disk(saved.contacts);
        w.wall_region = saved.wall_region;
        w.wall_file = saved.wall_file;
        w.write_series()?;
        Ok(w)
    }

    /// The writer of a claimed run folder; text files go on from `saved`'s lengths, or start anew.
    fn open(mut folder: RunFolder, scene: &Scene, saved: Option<&WriterSaved>) -> Result<RunWriter, RunError> {
        let s = scene.output.clone();
        if s.vtk {
            folder.create_dir("output")?;
        }
        if s.vtp {
            for sub in ["particles", "walls", "contacts"] {
                if sub == "contacts" && !s.contacts {
                    continue;
                }
                folder.create_dir(sub)?;
            }
        }
        // Pours make more particles later: then every row names its particle.
        let n = if scene.pours.is_empty() { scene.n_particles() } else { usize::MAX };
        let motion = if s.motion {
            let path = folder.record("motion_data.txt")?;
            Some(text_file(&path, &motion::header(n, s.motion_velocities), saved.map(|w| w.motion_len))?)
        } else {
            None
        };
        let stats = if s.stats {
            let path = folder.record("stats.csv")?;
            Some(text_file(&path, STATS_HEADER, saved.map(|w| w.stats_len))?)
        } else {
            None
        };
        let walls_csv = if s.stats && !scene.walls.is_empty() {
            let path = folder.record("walls.csv")?;
            Some(text_file(&path, &walls_header(scene), saved.map(|w| w.walls_len))?)
        } else {
            None
        };
        // The motion rows' buffer (flushed at 1 MiB), only when motion_data.txt is written.
        let text = Vec::with_capacity(if s.motion { 1 << 20 } else { 0 });
        Ok(RunWriter {
            folder,
            settings: s,
            steps: scene.steps,
            motion,
            motion_ids: n > 1,
            stats,
            text,
            stats_text: Vec::with_capacity(1 << 16),
            files: FileWriter::start(),
            vtk_entries: Series::default(),
            vtp_entries: Series::default(),
            wall_entries: Series::default(),
            width: legacy_vtk::frame_number_width(scene.steps, scene.output.output_frequency),
            contacts: Default::default(),
            contact_entries: Series::default(),
            scene_walls: Scene { particles: Default::default(), source_text: String::new(), ..scene.clone() },
            walls_move: scene.walls_move(),
            wall_region: None,
            wall_file: String::new(),
            wall_needs: 0,
            walls_csv,
            walls_text: Vec::new(),
            series_written: None,
        })
    }

    /// The claimed run folder: a writer of other files in it (checkpoints) lists each with
    /// [`RunFolder::record`] before creating it.
    pub fn folder_mut(&mut self) -> &mut RunFolder {
        &mut self.folder
    }

    /// The first step after `step` at which [`RunWriter::observe`] writes anything.
    pub fn next_observation(&self, step: u64) -> u64 {
        use crate::run::next_multiple;
        let s = &self.settings;
        let mut next = next_multiple(step, s.output_frequency);
        if self.motion.is_some() {
            next = next.min(next_multiple(step, s.motion_every));
        }
        if self.stats.is_some() {
            next = next.min(next_multiple(step, s.stats_every));
        }
        next
    }

    /// Record the state after a step (call once for step 0 too).
    pub fn observe(&mut self, sim: &Simulation) -> Result<(), RunError> {
        let step = sim.step;
        let time = sim.time();
        let s = &self.settings;
        if let Some(f) = self.motion.as_mut() {
            if step.is_multiple_of(s.motion_every) || step == self.steps {
                motion::push_rows(
                    &mut self.text,
                    step,
                    time,
                    &sim.world.particles,
                    sim.id_order(),
                    s.motion_velocities,
                    self.motion_ids,
                );
                if self.text.len() > (1 << 20) {
                    f.write_all(&self.text).map_err(io("cannot write motion_data.txt".into()))?;
                    self.text.clear();
                }
            }
        }
        if let Some(f) = self.stats.as_mut() {
            if step.is_multiple_of(s.stats_every) || step == self.steps {
                let st = sim.stats();
                let t = &mut self.stats_text;
                let _ = write!(t, "{step},");
                pyfloat::push(t, time);
                let _ = write!(t, ",{}", sim.world.particles.len());
                for v in [
                    st.kinetic_translational,
                    st.kinetic_rotational,
                    st.potential_gravity,
                    st.mean_speed,
                    st.max_speed,
                    st.mean_angular_speed,
                    st.max_angular_speed,
                ] {
                    t.push(b',');
                    pyfloat::push(t, v);
                }
                let _ = write!(t, ",{},{},", st.contacts, st.wall_contacts);
                pyfloat::push(t, st.max_overlap);
                let (removed, removed_mass) = sim.removed.iter().fold((0u64, 0.0), |a, r| (a.0 + r.0, a.1 + r.1));
                let _ = write!(t, ",{},{removed},", sim.inserted());
                pyfloat::push(t, removed_mass);
                t.push(b'\n');
                if self.stats_text.len() > (1 << 16) {
                    f.write_all(&self.stats_text).map_err(io("cannot write stats.csv".into()))?;
                    self.stats_text.clear();
                }
            }
        }
        if let Some(f) = self.walls_csv.as_mut() {
            if step.is_multiple_of(s.stats_every) || step == self.steps {
                let t = &mut self.walls_text;
                let _ = write!(t, "{step},");
                pyfloat::push(t, time);
                for [force, torque] in sim.wall_loads() {
                    for v in force.to_array().into_iter().chain(torque.to_array()) {
                        t.push(b',');
                        pyfloat::push(t, v);
                    }
                }
                t.push(b'\n');
                if self.walls_text.len() > (1 << 16) {
                    f.write_all(&self.walls_text).map_err(io("cannot write walls.csv".into()))?;
                    self.walls_text.clear();
                }
            }
        }
        // Frames at the multiples of output_frequency, and the end state in the .vtp series; the legacy
        // series keeps the tutorial's layout (formats.md: iterations / output_frequency files).
        let regular = step.is_multiple_of(s.output_frequency) && step < self.steps;
        if regular || step == self.steps {
            self.write_frame(sim, regular)?;
        }
        Ok(())
    }

    fn write_frame(&mut self, sim: &Simulation, legacy: bool) -> Result<(), RunError> {
        let k = self.vtp_entries.len().max(self.vtk_entries.len());
        let time = sim.time();
        let p = &sim.world.particles;
        if self.settings.vtk && legacy {
            let name = legacy_vtk::file_name(k, self.width);
            let path = self.folder.record(&format!("output/{name}"))?;
            let mut buf = self.files.buffer();
            legacy_vtk::encode(&mut buf, k, sim.step, time, p, sim.id_order());
            let needs = self.files.send(path, buf)?;
            self.vtk_entries.push(time, name, needs);
        }
        if self.settings.vtp {
            let width = self.width;
            let name = format!("particles_{k:0width$}.vtp");
            let path = self.folder.record(&format!("particles/{name}"))?;
            let view = sim.particles_view();
            let compress = self.settings.vtp_compress;
            let needs = if p.len() <= BUFFERED_FRAME_MAX {
                let mut buf = self.files.buffer();
                vtp::write_particles_view(&view, compress, &mut buf)
                    .map_err(io(format!("cannot encode {}", path.display())))?;
                self.files.send(path, buf)?
            } else {
                // Streamed from the simulation's arrays to the file: no copy of the frame, no buffer of it.
                self.files.write_now(&path, |w| vtp::write_particles_view(&view, compress, w))?
            };
            self.vtp_entries.push(time, format!("particles/{name}"), needs);
            if self.settings.contacts {
                sim.fill_contacts(&mut self.contacts);
                let cname = format!("contacts_{k:0width$}.vtp");
                let path = self.folder.record(&format!("contacts/{cname}"))?;
                let contacts = &self.contacts;
                let needs = self.files.write_now(&path, |w| vtp::write_contacts_to(contacts, compress, w))?;
                self.contact_entries.push(time, format!("contacts/{cname}"), needs);
                // Not kept through the steps to the next frame when large.
                if self.contacts.len() * std::mem::size_of::<[[f64; 3]; 2]>() > vtp::KEEP_SCRATCH {
                    self.contacts = Default::default();
                }
            }
            if !self.scene_walls.walls.is_empty() {
                // Planes are drawn over the region the particles have occupied so far (grown by a
                // quarter), so the floor stays put; still walls share one file, rewritten only when that
                // region grows (and at the end, over the whole run). Moving walls get a file per frame.
                let (lo, hi) = region(&p.position, &p.radius);
                let inside = self.wall_region.is_some_and(|(a, b)| (0..3).all(|k| lo[k] >= a[k] && hi[k] <= b[k]));
                if !inside {
                    let (lo, hi) = crate::faces::grow(lo, hi, crate::faces::REGION_GROWTH);
                    let (lo, hi) = match self.wall_region {
                        Some((a, b)) => ([0, 1, 2].map(|k| lo[k].min(a[k])), [0, 1, 2].map(|k| hi[k].max(b[k]))),
                        None => (lo, hi),
                    };
                    self.wall_region = Some((lo, hi));
                }
                if self.walls_move || !inside || self.wall_file.is_empty() {
                    let (lo, hi) = self.wall_region.unwrap_or(([0.0; 3], [0.0; 3]));
                    let wname =
                        if self.walls_move { format!("walls_{k:0width$}.vtp") } else { "walls_still.vtp".to_string() };
                    let rel = format!("walls/{wname}");
                    let path = self.folder.record(&rel)?;
                    let mut buf = self.files.buffer();
                    vtp::encode_walls_vtp(&self.scene_walls.wall_shapes_at(time), lo, hi, &mut buf);
                    self.wall_needs = self.files.send(path, buf)?;
                    self.wall_file = rel;
                }
                self.wall_entries.push(time, self.wall_file.clone(), self.wall_needs);
            }
        }
        // Keep the series files current so an interrupted run stays readable: after the first frame, then
        // at most once a second (replacing a file costs a flush on ext4, so not at every frame).
        let due = self.series_written.is_none_or(|t| t.elapsed().as_secs_f64() >= 1.0);
        if due {
            self.write_series()?;
            self.series_written = Some(std::time::Instant::now());
        }
        Ok(())
    }

    fn write_series(&mut self) -> Result<(), RunError> {
        let written = self.files.written();
        if self.settings.vtk {
            let path = self.folder.record("output/ptcl.vtk.series")?;
            write_atomic(&path, legacy_vtk::series_json(self.vtk_entries.listed(written)).as_bytes())
                .map_err(io(format!("cannot write {}", path.display())))?;
        }
        if self.settings.vtp {
            let path = self.folder.record("particles.pvd")?;
            vtp::write_pvd(&path, self.vtp_entries.listed(written))
                .map_err(io(format!("cannot write {}", path.display())))?;
            if !self.wall_entries.is_empty() {
                let path = self.folder.record("walls.pvd")?;
                vtp::write_pvd(&path, self.wall_entries.listed(written))
                    .map_err(io(format!("cannot write {}", path.display())))?;
            }
            if self.settings.contacts {
                let path = self.folder.record("contacts.pvd")?;
                vtp::write_pvd(&path, self.contact_entries.listed(written))
                    .map_err(io(format!("cannot write {}", path.display())))?;
            }
        }
        Ok(())
    }

    /// Bring every file up to the current step (frames on disk, text files flushed, series
    /// rewritten) and give what a checkpoint keeps of the writer.
    pub fn save(&mut self) -> Result<WriterSaved, RunError> {
        self.files.drain()?;
        let motion_len = flush_text(&mut self.motion, &mut self.text, "motion_data.txt")?;
        let stats_len = flush_text(&mut self.stats, &mut self.stats_text, "stats.csv")?;
        let walls_len = flush_text(&mut self.walls_csv, &mut self.walls_text, "walls.csv")?;
        self.write_series()?;
        self.series_written = Some(std::time::Instant::now());
        Ok(WriterSaved {
            vtk: self.vtk_entries.entries.clone(),
            vtp: self.vtp_entries.entries.clone(),
            walls: self.wall_entries.entries.clone(),
            contacts: self.contact_entries.entries.clone(),
            wall_region: self.wall_region,
            wall_file: self.wall_file.clone(),
            motion_len,
            stats_len,
            walls_len,
        })
    }

    /// Write `run.log` now (a run keeps it current as it goes).
    pub fn write_log(&mut self, log: &str) -> Result<(), RunError> {
        let path = self.folder.record("run.log")?;
        write_atomic(&path, log.as_bytes()).map_err(io(format!("cannot write {}", path.display())))
    }

    /// Close every file (renaming it into place) and write `run.log`. Each step is tried even when
    /// one before it failed, so a run that stops on a write error still leaves what it can, and no
    /// temporary file; the first error is returned.
    pub fn finish(mut self, log: &str) -> Result<(), RunError> {
        let mut first: Result<(), RunError> = self.files.join();
        let mut keep = |r: Result<(), RunError>| {
            if first.is_ok() {
                first = r;
            }
        };
        let texts = [
            (self.motion.take(), std::mem::take(&mut self.text), "motion_data.txt"),
            (self.walls_csv.take(), std::mem::take(&mut self.walls_text), "walls.csv"),
            (self.stats.take(), std::mem::take(&mut self.stats_text), "stats.csv"),
        ];
        for (f, text, name) in texts {
            if let Some(mut f) = f {
                let done = f.write_all(&text).and_then(|_| f.commit());
                keep(done.map_err(io(format!("cannot write {name}"))));
            }
        }
        keep(self.write_series());
        keep(self.write_log(log));
        first
    }
}

/// Header of `walls.csv`: step, time (s), then per wall `NAME_fx,NAME_fy,NAME_fz` (N, the force the
/// particles put on it) and `NAME_tx,NAME_ty,NAME_tz` (N·m, their torque about its `torque_point`).
pub fn walls_header(scene: &Scene) -> String {
    let mut h = String::from("step,time");
    for w in &scene.walls {
        for c in ["fx", "fy", "fz", "tx", "ty", "tz"] {
            h.push_str(&format!(",{}_{c}", w.name));
        }
    }
    h.push('\n');
    h
}

/// Bounding box of the particles (centres ± radius), m, padded by 5 % of its size (at least 2 radii).
fn region(pos: &[crate::math::V3], radius: &[f64]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut rmax = 0.0f64;
    for (x, &r) in pos.iter().zip(radius) {
        rmax = rmax.max(r);
        for k in 0..3 {
            lo[k] = lo[k].min(x[k] - r);
            hi[k] = hi[k].max(x[k] + r);
        }
    }
    let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let pad = (0.05 * size).max(2.0 * rmax);
    for k in 0..3 {
        lo[k] -= pad;
        hi[k] += pad;
    }
    (lo, hi)
}

#[cfg(test)]
mod series_tests {
    use super::*;

    /// Issue 9, B4: a series lists an entry only once every file queued up to it is on disk.
    /// Three frames queued as files 1, 2, 3 (a walls entry needing file 2 beside them): with 0, 1
    /// and 3 files written, 0, 1 and 3 entries are listed.
    #[test]
    fn a_series_lists_only_frames_on_disk() {
        let mut s = Series::default();
        for (k, needs) in [1usize, 2, 3].into_iter().enumerate() {
            s.push(k as f64 * 0.1, format!("f{k}"), needs);
        }
        assert_eq!(s.listed(0).len(), 0);
        assert_eq!(s.listed(1), &[(0.0, "f0".to_string())]);
        assert_eq!(s.listed(3).len(), 3);
        assert_eq!(s.listed(99).len(), 3);
    }

    /// The writer thread counts what it has renamed into place: after `join`, every file sent.
    #[test]
    fn the_writer_counts_the_files_it_wrote() {
        let d = std::env::temp_dir().join(format!("grains-writer-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let mut w = FileWriter::start();
        let mut last = 0;
        for k in 0..20 {
            last = w.send(d.join(format!("f{k}")), vec![k as u8; 1000]).unwrap();
            // Whatever the thread has done so far is on disk.
            let done = w.written();
            assert!(done <= last);
            for j in 0..done {
                assert!(d.join(format!("f{j}")).is_file(), "file {j} counted but missing");
            }
        }
        w.join().unwrap();
        assert_eq!((last, w.written()), (20, 20));
        let _ = std::fs::remove_dir_all(&d);
    }
}
