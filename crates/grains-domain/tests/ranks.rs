//! A decomposed run (ranks as threads, [`ThreadComm`]) against the same scene in one process.
//!
//! The expectation is bit-for-bit equality: every rank keeps its particles in id order, so each owned
//! particle's pairs are summed in the order one process sums them, from the same inputs (ghosts carry
//! their owners' bits), and the lists are rebuilt at the same steps. So the tests compare with `==`;
//! where a sum runs over ranks (wall loads) they allow 1e-12 relative.

use grains_core::math::V3;
use grains_core::output::folder::FolderMode;
use grains_core::sim::ranks::ParticleRecord;
use grains_core::{Scene, Simulation};
use grains_domain::{run_ranks, Comm, Domain, DomainError, RanksOptions, ThreadComm};

fn scene(text: &str) -> Scene {
    Scene::parse(text, "<test>").unwrap_or_else(|e| panic!("{e}"))
}

/// A box of plane walls 0.12 m wide (y up, gravity −y) with a lattice of `n`³ spheres of radius
/// 5 mm launched at random velocities up to 0.1 m/s.
fn lattice_box(n: usize, steps: u64) -> Scene {
    let top = 0.0105 * n as f64 + 0.01;
    scene(&format!(
        "[simulation]\ntime_step = 2e-5\nsteps = {steps}\ngravity = [0.0, -9.81, 0.0]\n\
         [[material]]\nname = \"glass\"\ndensity = 2500.0\nnormal_stiffness = 1e4\ntangential_stiffness = 1e4\n\
         restitution = 0.5\nsliding_friction = 0.5\nrolling_friction = 0.1\n\
         [[wall]]\nname = \"floor\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n\
         [[wall]]\nname = \"lid\"\npoint = [0.0, 0.2, 0.0]\nnormal = [0.0, -1.0, 0.0]\n\
         [[wall]]\nname = \"left\"\npoint = [0.0, 0.0, 0.0]\nnormal = [1.0, 0.0, 0.0]\n\
         [[wall]]\nname = \"right\"\npoint = [0.12, 0.0, 0.0]\nnormal = [-1.0, 0.0, 0.0]\n\
         [[wall]]\nname = \"back\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n\
         [[wall]]\nname = \"front\"\npoint = [0.0, 0.0, 0.12]\nnormal = [0.0, 0.0, -1.0]\n\
         [[lattice]]\nmin = [0.005, 0.005, 0.005]\nmax = [{top}, {top}, {top}]\nspacing = 0.0105\nradius = 0.005\n\
         random_velocity = 0.1\nseed = 12345\n"
    ))
}

/// The state of one process after `steps` steps (forces at step 0 first, as a run does).
fn one_process(scene: &Scene, steps: u64) -> Vec<ParticleRecord> {
    let mut sim = Simulation::new(scene);
    sim.compute_forces().unwrap();
    sim.advance(steps).unwrap();
    sim.records()
}

/// What a decomposed run gives: every particle (sorted by id), and per rank the particles it handed
/// on and its re-decompositions.
struct Ranked {
    particles: Vec<ParticleRecord>,
    migrated: Vec<u64>,
    redecompositions: u64,
    count: u64,
}

fn ranked(scene: &Scene, ranks: usize, dims: Option<[usize; 3]>, steps: u64) -> Ranked {
    let out = ThreadComm::run(ranks, |comm| {
        let mut d = Domain::new(scene, comm, dims).unwrap();
        d.compute_forces();
        d.sync().unwrap();
        d.advance(steps).unwrap();
        let count = d.global_count().unwrap();
        let mine: Vec<ParticleRecord> =
            d.sim.records().into_iter().zip(d.owned_mask()).filter(|(_, &o)| o).map(|(r, _)| r).collect();
        (mine, d.migrated, d.redecompositions, count)
    });
    let mut r = Ranked { particles: Vec::new(), migrated: Vec::new(), redecompositions: 0, count: 0 };
    for o in out {
        let (mine, migrated, redecompositions, count) = o.expect("a rank panicked");
        r.particles.extend(mine);
        r.migrated.push(migrated);
        r.redecompositions = redecompositions;
        r.count = count;
    }
    r.particles.sort_by_key(|p| p.id);
    r
}

/// Position, velocity, angular velocity and contact force of every particle, bit for bit.
fn assert_same(a: &[ParticleRecord], b: &[ParticleRecord], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: particle counts differ");
    let mut worst = 0.0f64;
    let mut differ = 0;
    for (p, q) in a.iter().zip(b) {
        assert_eq!(p.id, q.id);
        if (p.position, p.velocity, p.angular_velocity, p.force)
            != (q.position, q.velocity, q.angular_velocity, q.force)
        {
            differ += 1;
            worst = worst.max((p.position - q.position).length());
        }
    }
    assert_eq!(differ, 0, "{what}: {differ} particles differ from one process (largest position gap {worst:e} m)");
}

#[test]
fn a_lattice_box_on_2_and_4_ranks_gives_the_bits_of_one_process() {
    let steps = 3000;
    let s = lattice_box(10, steps);
    let one = one_process(&s, steps);
    // The grids chosen for 2 and 4 ranks, and cuts across gravity (the particles fall through them).
    for (ranks, dims) in [(2, None), (2, Some([1, 2, 1])), (4, None), (4, Some([1, 4, 1]))] {
        let r = ranked(&s, ranks, dims, steps);
        let what = format!("{ranks} ranks, grid {dims:?}");
        assert_eq!(r.count, 1000, "{what}");
        assert_eq!(one.len(), 1000);
        assert!(r.redecompositions > 5, "{what}: only {} re-decompositions", r.redecompositions);
        if dims.is_some() {
            assert!(r.migrated.iter().sum::<u64>() > 50, "{what}: only {:?} particles changed rank", r.migrated);
        }
        assert_same(&one, &r.particles, &what);
        eprintln!("{what}: {} re-decompositions, {:?} particles handed on", r.redecompositions, r.migrated);
    }
    // The case is not trivial: the spheres touch each other at the end.
    let contacts: u32 = one.iter().map(|p| p.n_contacts).sum();
    assert!(contacts > 500, "only {contacts} contacts");
}

/// Σ m v (kg·m/s) and Σ m |v| (the scale of its rounding).
fn momentum(p: &[ParticleRecord]) -> (V3, f64) {
    p.iter().fold((V3::ZERO, 0.0), |(s, a), r| (s + r.mass * r.velocity, a + r.mass * r.velocity.length()))
}

#[test]
fn particles_and_momentum_are_kept_across_migration_in_a_periodic_box() {
    // A colliding gas in a box periodic along x, y, z: the ranks' bricks meet across the periodic
    // faces too. Expectations: the count stays 1000, Σ m v stays at its start value to rounding (1e-12
    // of Σ m |v|: pair forces are equal and opposite), and the state is that of one process.
    let steps = 4000;
    let s = scene(&format!(
        "[simulation]\ntime_step = 1e-5\nsteps = {steps}\nperiodic = [\"x\", \"y\", \"z\"]\n\
         domain_min = [0, 0, 0]\ndomain_max = [0.03, 0.03, 0.03]\n\
         [[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 1e3\ntangential_stiffness = 1e3\n\
         restitution = 0.8\nsliding_friction = 0.4\nrolling_friction = 0.05\n\
         [[lattice]]\nmin = [0, 0, 0]\nmax = [0.03, 0.03, 0.03]\nspacing = 0.003\nradius = 1e-3\nrandom_velocity = 0.5\nseed = 4\n"
    ));
    let start = Simulation::new(&s).records();
    let (p0, scale) = momentum(&start);
    let one = one_process(&s, steps);
    for (ranks, dims) in [(2, None), (4, None), (4, Some([4, 1, 1]))] {
        let r = ranked(&s, ranks, dims, steps);
        let what = format!("{ranks} ranks, grid {dims:?}");
        assert_eq!(r.count, start.len() as u64, "{what}");
        assert_eq!(r.particles.len(), start.len(), "{what}");
        let moved: u64 = r.migrated.iter().sum();
        assert!(moved > 100, "{what}: only {moved} particles changed rank");
        let (p1, _) = momentum(&r.particles);
        assert!((p1 - p0).length() < 1e-12 * scale, "{what}: momentum {p0} → {p1} (scale {scale})");
        assert_same(&one, &r.particles, &what);
    }
}

#[test]
fn a_contact_that_crosses_a_subdomain_boundary_keeps_its_tangential_history() {
    // Two soft spheres pressed together and sheared (relative tangential velocity 4 mm/s along z) drift
    // at 0.5 m/s along x across the cut at x = 0 between ranks 0 and 1: first B crosses (the contact is
    // then between ranks), then A (it migrates mid-contact, its pair history with it). Expectations:
    // A's force at every step is that of one process, bit for bit; and it is continuous where A
    // crosses: its tangential part stays within 1 % of its value the step before (dropping the
    // history would zero it).
    let steps = 1000;
    let s = scene(&format!(
        "[simulation]\ntime_step = 1e-5\nsteps = {steps}\ngravity = [0, 0, 0]\nbalance = 0\n\
         domain_min = [-0.05, -0.05, -0.05]\ndomain_max = [0.05, 0.05, 0.05]\n\
         [[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 20\ntangential_stiffness = 20\n\
         restitution = 0.9\nsliding_friction = 0.9\nrolling_friction = 0.0\n\
         [[particle]]\nradius = 0.005\nposition = [-0.003, 0, 0]\nvelocity = [0.5, 0, 0.002]\n\
         [[particle]]\nradius = 0.005\nposition = [-0.001, 0.009757, 0]\nvelocity = [0.5, 0, -0.002]\n"
    ));
    let mut sim = Simulation::new(&s);
    sim.compute_forces().unwrap();
    let mut one = Vec::new();
    for _ in 0..steps {
        sim.step().unwrap();
        one.push(sim.records());
    }
    let out = ThreadComm::run(2, |comm| {
        let mut d = Domain::new(&s, comm, Some([2, 1, 1])).unwrap();
        let mut mirror = (d.rank() == 0).then(|| Simulation::new(&s));
        d.compute_forces();
        d.sync().unwrap();
        let mut seen = Vec::new();
        for _ in 0..steps {
            d.step().unwrap();
            d.sync().unwrap();
            d.gather(mirror.as_mut()).unwrap();
            if let Some(m) = &mirror {
                seen.push(m.records());
            }
        }
        (seen, d.migrated)
    });
    let mut out = out.into_iter().map(|o| o.expect("a rank panicked"));
    let (ranked, migrated0) = out.next().unwrap();
    let (_, migrated1) = out.next().unwrap();
    assert_eq!(ranked.len(), steps as usize);
    assert_eq!((migrated0, migrated1), (2, 0), "A and B each go from rank 0 to rank 1 once");
    let tangential = |r: &[ParticleRecord]| {
        let n = (r[1].position - r[0].position).normalize();
        let f = r[0].force;
        (f - f.dot(n) * n).length()
    };
    let mut between = 0;
    let mut crossing = None;
    for (k, (a, b)) in one.iter().zip(&ranked).enumerate() {
        assert_eq!(a.len(), 2);
        assert_eq!(b.len(), 2);
        assert_eq!(a[0].force, b[0].force, "step {}: the force on A differs from one process", k + 1);
        assert_eq!(a[1].force, b[1].force, "step {}: the force on B differs from one process", k + 1);
        assert_eq!((a[0].position, a[1].position), (b[0].position, b[1].position), "step {}", k + 1);
        let touching = b[0].n_contacts == 1;
        if touching && b[0].position.x < 0.0 && b[1].position.x >= 0.0 {
            between += 1;
        }
        if k > 0 && touching && ranked[k - 1][0].position.x < 0.0 && b[0].position.x >= 0.0 {
            crossing = Some(k);
        }
    }
    assert!(between > 100, "the contact was between ranks for only {between} steps");
    let k = crossing.expect("A did not cross the cut while touching B");
    let (before, after) = (tangential(&ranked[k - 1]), tangential(&ranked[k]));
    assert!(before > 1e-5, "no tangential force before the crossing ({before:e} N)");
    assert!((after - before).abs() < 0.01 * before, "tangential force {before:e} N → {after:e} N at the crossing");
}

fn tempdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("grains-ranks-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run `scene` in one process into `dir/one`, and on `ranks` thread ranks into `dir/ranks`.
fn both_folders(scene: &Scene, ranks: usize, dir: &std::path::Path) {
    both_folders_with(scene, ranks, dir, false);
}

/// [`both_folders`], the ranks with `--profile` when `profile`; each rank's summary.
fn both_folders_with(
    scene: &Scene,
    ranks: usize,
    dir: &std::path::Path,
    profile: bool,
) -> Vec<grains_domain::RanksSummary> {
    let mut warn = |_: &str| {};
    grains_core::run::run_scene(scene, &dir.join("one"), grains_core::run::RunOptions::new(&mut warn)).unwrap();
    ranks_run_with(scene, ranks, &dir.join("ranks"), FolderMode::New, None, profile)
        .into_iter()
        .map(|r| r.unwrap())
        .collect()
}

/// Every file of the two folders but `run.log` (wall times, the ranks) and the lock, byte for byte.
/// Where the runs wrote checkpoints (one file a process, one a rank), those and the manifests that
/// list them are left out.
fn assert_same_folders(dir: &std::path::Path) {
    let checkpoints = dir.join("one/checkpoints").exists() || dir.join("ranks/checkpoints").exists();
    let files = |d: &std::path::Path, base: &std::path::Path, out: &mut Vec<std::path::PathBuf>| {
        files_in(d, base, out);
        if checkpoints {
            out.retain(|p| !p.starts_with("checkpoints") && p.as_os_str() != ".grains-manifest");
        }
    };
    fn files_in(d: &std::path::Path, base: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                files_in(&p, base, out);
            } else {
                out.push(p.strip_prefix(base).unwrap().to_path_buf());
            }
        }
    }
    let (a, b) = (dir.join("one"), dir.join("ranks"));
    let (mut fa, mut fb) = (Vec::new(), Vec::new());
    files(&a, &a, &mut fa);
    files(&b, &b, &mut fb);
    fa.sort();
    fb.sort();
    assert_eq!(fa, fb, "the folders hold different files");
    let mut compared = 0;
    for f in &fa {
        let name = f.to_string_lossy();
        if name == "run.log" || name == ".grains.lock" {
            continue;
        }
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        if x != y {
            let (x, y) = (String::from_utf8_lossy(&x), String::from_utf8_lossy(&y));
            let first = x.lines().zip(y.lines()).position(|(a, b)| a != b);
            let show = |t: &str| first.and_then(|k| t.lines().nth(k)).unwrap_or("").to_string();
            panic!("{name} differs from one process's, first at line {first:?}:\n{}\n{}", show(&x), show(&y));
        }
        compared += 1;
    }
    assert!(compared > 5, "only {compared} files compared");
    let log = std::fs::read_to_string(b.join("run.log")).unwrap();
    assert!(log.contains("status: completed") && log.contains("processes: "), "{log}");
}

#[test]
fn a_run_folder_on_ranks_is_that_of_one_process() {
    // The lattice box with frames, stats.csv, walls.csv and motion_data.txt, on 3 ranks (a grid of
    // 3 × 1 × 1), and the tutorial's one sphere on 2: every file the same bytes.
    let dir = tempdir("folder");
    let mut s = lattice_box(10, 1500);
    s.output.output_frequency = 500;
    s.output.stats_every = 50;
    s.output.motion_every = 100;
    both_folders(&s, 3, &dir.join("box"));
    assert_same_folders(&dir.join("box"));
    let t = Scene::tutorial();
    both_folders(&t, 2, &dir.join("tutorial"));
    assert_same_folders(&dir.join("tutorial"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_outlet_across_ranks_removes_what_one_process_removes() {
    // The lattice box with an outlet over the lower layers of its middle (x 0.03–0.09 m, across the
    // cut of 2 ranks): the folders (stats.csv counts the removed particles and their mass) are the
    // same bytes as one process's.
    let dir = tempdir("outlet");
    let text = lattice_box(10, 1500).source_text
        + "[[outlet]]\nname = \"hole\"\nregion = { shape = \"box\", min = [0.03, -0.01, -0.01], max = [0.09, 0.02, 0.13] }\nevery = 10\n\
           [output]\noutput_frequency = 500\nstats_every = 50\nmotion_every = 100\n";
    let s = scene(&text);
    both_folders(&s, 2, &dir);
    assert_same_folders(&dir);
    let stats = std::fs::read_to_string(dir.join("ranks/stats.csv")).unwrap();
    let log = std::fs::read_to_string(dir.join("ranks/run.log")).unwrap();
    let removed: u64 = log
        .lines()
        .find_map(|l| l.strip_prefix("outlet hole: removed "))
        .and_then(|l| l.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no outlet line in {log}"));
    // Two layers of the middle six columns of ten: 2 × 6 × 10 = 120 of the 1000 at least.
    assert!(removed >= 100, "only {removed} removed; stats:\n{stats}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_pour_across_ranks_places_what_one_process_places() {
    // 216 spheres of 5 mm, and a pour of 150 more of 4–6 mm radius (larger than the lattice's: the
    // halo must be sized for them) into a region across the cut of 2 ranks, stopped half-way with a
    // checkpoint and resumed. Expectation: the folder (frames, stats.csv with its inserted column,
    // walls.csv, motion_data.txt) is one process's, byte for byte.
    let dir = tempdir("pour");
    let text = lattice_box(6, 2400).source_text
        + "[[pour]]\nregion = { shape = \"box\", min = [0.01, 0.11, 0.01], max = [0.11, 0.19, 0.11] }\n\
           rate = 20000\ncount = 150\nsize = { distribution = \"uniform\", min = 0.004, max = 0.006 }\n\
           velocity = [0.0, -0.5, 0.0]\nseed = 7\n\
           [output]\noutput_frequency = 400\nstats_every = 50\nmotion_every = 100\ncheckpoint_every = 600\n";
    let s = scene(&text);
    let mut warn = |_: &str| {};
    grains_core::run::run_scene(&s, &dir.join("one"), grains_core::run::RunOptions::new(&mut warn)).unwrap();
    let ranks = dir.join("ranks");
    for r in ranks_run(&s, 2, &ranks, FolderMode::New, Some(700)) {
        assert_eq!(r.unwrap().steps, 700);
    }
    for r in ranks_run(&s, 2, &ranks, FolderMode::Resume, None) {
        let r = r.unwrap();
        assert_eq!((r.resumed_from, r.particles), (700, 366));
    }
    assert_same_folders(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_contact_network_across_ranks_is_that_of_one_process() {
    // The lattice box writing its contact network every 300 steps (a line per touching pair with
    // its forces, overlap and sliding flag), on 3 ranks: contacts.pvd and every contacts_NNNN.vtp
    // the same bytes as one process's (the pairs gathered and put in id order).
    let dir = tempdir("contacts");
    let s = scene(&(lattice_box(8, 1200).source_text + "[output]\noutput_frequency = 300\ncontacts = true\n"));
    both_folders(&s, 3, &dir);
    assert_same_folders(&dir);
    let frame = std::fs::read_dir(dir.join("ranks/contacts")).unwrap().count();
    assert_eq!(frame, 5, "frames at steps 0, 300, …, 1200");
    // The header of the last frame counts its lines (one a contact): pairs collide and touch.
    let last = std::fs::read(dir.join("ranks/contacts/contacts_0004.vtp")).unwrap();
    let head = String::from_utf8_lossy(&last[..last.len().min(2000)]).into_owned();
    let lines: usize = head
        .split("NumberOfLines=\"")
        .nth(1)
        .and_then(|t| t.split('"').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no NumberOfLines in {head}"));
    assert!(lines >= 10, "only {lines} contacts in the last frame");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failure_on_one_rank_stops_every_rank_with_its_message() {
    // Two spheres rush into each other at 20 m/s on rank 1 (x > 0) with a stiff contact: the overlap
    // passes its limit there. Rank 0 holds one sphere at rest. Expectation: both ranks return the
    // same physics error as one process (step, particle id, cause), the rank named in the cause.
    let s = scene(
        "[simulation]\ntime_step = 1e-5\nsteps = 200\ngravity = [0, 0, 0]\nbalance = 0\n\
         domain_min = [-0.1, -0.1, -0.1]\ndomain_max = [0.1, 0.1, 0.1]\n\
         [[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 1e2\ntangential_stiffness = 1e2\n\
         restitution = 0.9\nsliding_friction = 0.5\nrolling_friction = 0.0\n\
         [[particle]]\nradius = 0.005\nposition = [-0.05, 0, 0]\n\
         [[particle]]\nradius = 0.005\nposition = [0.03, 0, 0]\nvelocity = [20, 0, 0]\n\
         [[particle]]\nradius = 0.005\nposition = [0.045, 0, 0]\nvelocity = [-20, 0, 0]\n",
    );
    let mut sim = Simulation::new(&s);
    sim.compute_forces().unwrap();
    let expected = sim.advance(200).unwrap_err();
    let out = ThreadComm::run(2, |comm| {
        let mut d = Domain::new(&s, comm, Some([2, 1, 1])).unwrap();
        d.compute_forces();
        d.sync().unwrap();
        d.advance(200).unwrap_err()
    });
    for o in out {
        match o.expect("a rank panicked") {
            DomainError::Physics(e) => {
                assert_eq!((e.step, e.particle), (expected.step, expected.particle));
                assert_eq!(e.cause, format!("{} (on rank 1)", expected.cause));
            }
            e => panic!("not a physics failure: {e}"),
        }
    }
}

#[test]
fn a_rank_that_ends_makes_the_others_fail_with_a_clear_error() {
    let s = lattice_box(4, 10);
    let out = ThreadComm::run(2, |comm| {
        if comm.rank() == 1 {
            // Gone before the first exchange (as a killed process would be).
            return None;
        }
        let mut d = Domain::new(&s, comm, None).unwrap();
        d.compute_forces();
        Some(d.advance(10).unwrap_err())
    });
    let e = out.into_iter().next().unwrap().expect("rank 0 panicked").expect("rank 0 returned no error");
    assert_eq!(e, DomainError::Comm("rank 1 has ended".into()));
    assert_eq!(e.to_string(), "communication between the processes failed: rank 1 has ended");
}

#[test]
fn the_scene_sets_the_grid_of_subdomains_and_a_wrong_one_is_refused() {
    let base = lattice_box(4, 20);
    let text = base.source_text.replace("[simulation]\n", "[simulation]\ndecomposition = [1, 2, 1]\n");
    let s = scene(&text);
    assert_eq!(s.decomposition, Some([1, 2, 1]));
    let dir = tempdir("grid");
    let run = |ranks: usize, out: &str| {
        ThreadComm::run(ranks, |comm| {
            let mut warn = |_: &str| {};
            let opts = RanksOptions {
                allow_unstable: false,
                mode: FolderMode::New,
                dims: None,
                stop_at: None,
                profile: false,
                warn: &mut warn,
            };
            run_ranks(&s, &dir.join(out), comm, opts).map(|r| r.dims).map_err(|e| e.to_string())
        })
        .into_iter()
        .map(|o| o.expect("a rank panicked"))
        .collect::<Vec<_>>()
    };
    assert_eq!(run(2, "two"), vec![Ok([1, 2, 1]); 2]);
    let log = std::fs::read_to_string(dir.join("two/run.log")).unwrap();
    assert!(log.contains("processes: 2 (subdomains 1×2×1)"), "{log}");
    for r in run(3, "three") {
        let e = r.unwrap_err();
        assert!(
            e.contains("key `simulation.decomposition`: the grid of subdomains 1×2×1 has 2 bricks, but the run has 3 processes"),
            "{e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn hertz_mindlin_epsd_and_jkr_history_moves_with_its_particles() {
    // The lattice box with every part of the law that keeps extra history (Mindlin's incremental
    // spring, EPSD's rolling spring, JKR's bond) and velocity Verlet, cut across gravity on 2 ranks:
    // the same bits as one process.
    let steps = 2000;
    let text = lattice_box(8, steps)
        .source_text
        .replace(
            "[simulation]\n",
            "[simulation]\nintegrator = \"velocity_verlet\"\nnormal = \"hertz\"\ntangential = \"mindlin\"\n\
             rolling = \"epsd\"\ncohesion = \"jkr\"\n",
        )
        .replace(
            "rolling_friction = 0.1\n",
            "rolling_friction = 0.1\nyoungs_modulus = 1e6\npoisson_ratio = 0.3\nwork_of_adhesion = 0.05\n",
        );
    let s = scene(&text);
    let one = one_process(&s, steps);
    let r = ranked(&s, 2, Some([1, 2, 1]), steps);
    assert!(r.migrated.iter().sum::<u64>() > 20, "only {:?} particles changed rank", r.migrated);
    let contacts: u32 = one.iter().map(|p| p.n_contacts).sum();
    assert!(contacts > 200, "only {contacts} contacts");
    assert_same(&one, &r.particles, "Hertz–Mindlin, EPSD, JKR on 2 ranks");
}

/// Run `scene` on `ranks` thread ranks into `dir` with `mode` and `stop_at`; each rank's summary or
/// error message.
fn ranks_run(
    scene: &Scene,
    ranks: usize,
    dir: &std::path::Path,
    mode: FolderMode,
    stop_at: Option<u64>,
) -> Vec<Result<grains_domain::RanksSummary, String>> {
    ranks_run_with(scene, ranks, dir, mode, stop_at, false)
}

/// [`ranks_run`] with `--profile` when `profile`.
fn ranks_run_with(
    scene: &Scene,
    ranks: usize,
    dir: &std::path::Path,
    mode: FolderMode,
    stop_at: Option<u64>,
    profile: bool,
) -> Vec<Result<grains_domain::RanksSummary, String>> {
    ThreadComm::run(ranks, |comm| {
        let mut warn = |_: &str| {};
        let opts = RanksOptions { allow_unstable: false, mode, dims: None, stop_at, profile, warn: &mut warn };
        run_ranks(scene, dir, comm, opts).map_err(|e| e.to_string())
    })
    .into_iter()
    .map(|o| o.expect("a rank panicked"))
    .collect()
}

#[test]
fn a_run_on_ranks_stopped_and_resumed_from_its_checkpoints_writes_the_folder_of_one_process() {
    // The lattice box with every writer and a checkpoint every 400 steps, on 2 ranks: stopped at
    // step 700 (a checkpoint set there), resumed to the end. Expectation: one process's uninterrupted
    // folder, byte for byte (checkpoints aside). Then the same from a damaged newest set: the resume
    // falls back to the set before (step 400) and still ends with the same bytes.
    let dir = tempdir("resume");
    let mut s = lattice_box(8, 1200);
    s.output.output_frequency = 300;
    s.output.stats_every = 50;
    s.output.motion_every = 100;
    s.output.checkpoint_every = 400;
    let mut warn = |_: &str| {};
    grains_core::run::run_scene(&s, &dir.join("one"), grains_core::run::RunOptions::new(&mut warn)).unwrap();
    let ranks = dir.join("ranks");
    for r in ranks_run(&s, 2, &ranks, FolderMode::New, Some(700)) {
        let r = r.unwrap();
        assert_eq!((r.steps, r.complete), (700, false));
    }
    let sets = grains_core::checkpoint::rank_sets(&ranks);
    assert_eq!(sets, vec![(700, 2, vec![0, 1]), (400, 2, vec![0, 1])]);
    let log = std::fs::read_to_string(ranks.join("run.log")).unwrap();
    assert!(log.contains("status: stopped at step 700 of 1200 (--stop-at)"), "{log}");
    // Another number of processes, or one, is told how many it takes; nothing changes.
    for r in ranks_run(&s, 3, &ranks, FolderMode::Resume, None) {
        let e = r.unwrap_err();
        assert!(e.contains("were written by a run on 2 processes") && e.contains("mpirun -np 2"), "{e}");
    }
    let one = grains_core::run::run_scene(
        &s,
        &ranks,
        grains_core::run::RunOptions { mode: FolderMode::Resume, ..grains_core::run::RunOptions::new(&mut warn) },
    );
    let e = one.unwrap_err().to_string();
    assert!(e.contains("cannot resume") && e.contains("`mpirun -np 2 grains run --resume"), "{e}");
    let stopped = dir.join("stopped");
    copy_dir(&ranks, &stopped);
    for r in ranks_run(&s, 2, &ranks, FolderMode::Resume, None) {
        let r = r.unwrap();
        assert_eq!((r.steps, r.complete, r.resumed_from), (1200, true, 700));
    }
    assert_same_folders(&dir);
    // Damage rank 1's file of step 700 in the copy of the stopped run, and resume that.
    let _ = std::fs::remove_dir_all(&ranks);
    std::fs::rename(&stopped, &ranks).unwrap();
    let bad = grains_core::checkpoint::rank_path_of(&ranks, 700, 1, 2);
    let mut bytes = std::fs::read(&bad).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0xff;
    std::fs::write(&bad, bytes).unwrap();
    for r in ranks_run(&s, 2, &ranks, FolderMode::Resume, None) {
        assert_eq!(r.unwrap().resumed_from, 400);
    }
    assert_same_folders(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let q = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &q);
        } else {
            std::fs::copy(&p, &q).unwrap();
        }
    }
}

#[test]
fn the_planes_between_subdomains_follow_the_particles_and_change_no_bit() {
    // 512 spheres launched in the upper part of the box settle on its floor; the box is cut across
    // y (gravity's axis) into 2 slabs at first equal. Expectation: without balancing the upper slab
    // empties (imbalance above 1.5 at the end); with it (threshold 1.2) the plane moves down and the
    // counts stay within 1.2 of the mean; and both give one process's bits.
    let top = 0.0105 * 8.0 + 0.01;
    let text = lattice_box(8, 6000).source_text.replace(
        &format!("min = [0.005, 0.005, 0.005]\nmax = [{top}, {top}, {top}]"),
        &format!("min = [0.005, 0.06, 0.005]\nmax = [{top}, 0.145, {top}]"),
    );
    let one = one_process(&scene(&text), 6000);
    assert_eq!(one.len(), 512, "8 × 8 × 8 spheres");
    for (balance, imbalanced) in [("0", true), ("1.2", false)] {
        let s = scene(&text.replace("[simulation]\n", &format!("[simulation]\nbalance = {balance}\n")));
        let out = ThreadComm::run(2, |comm| {
            let mut d = Domain::new(&s, comm, Some([1, 2, 1])).unwrap();
            d.compute_forces();
            d.sync().unwrap();
            d.advance(6000).unwrap();
            let mine: Vec<ParticleRecord> =
                d.sim.records().into_iter().zip(d.owned_mask()).filter(|(_, &o)| o).map(|(r, _)| r).collect();
            (mine, d.rebalances, d.grid().cuts[1].clone())
        });
        let mut all = Vec::new();
        let mut counts = Vec::new();
        let mut seen = None;
        for o in out {
            let (mine, moved, cuts) = o.expect("a rank panicked");
            counts.push(mine.len());
            all.extend(mine);
            seen = Some((moved, cuts));
        }
        let (moved, cuts) = seen.unwrap();
        // The owners of the last re-decomposition: most on a rank over the mean.
        let imbalance = *counts.iter().max().unwrap() as f64 * 2.0 / all.len() as f64;
        all.sort_by_key(|p| p.id);
        assert_same(&one, &all, &format!("balance = {balance}"));
        if imbalanced {
            assert_eq!(moved, 0);
            assert!(imbalance > 1.5, "imbalance {imbalance}");
        } else {
            assert!(moved >= 1, "the planes never moved");
            assert!(imbalance <= 1.2, "imbalance {imbalance} ({counts:?}) after {moved} moves, planes {cuts:?}");
            assert!(cuts[1] < 0.5, "the plane should have moved down: {cuts:?}");
        }
    }
}

#[test]
fn a_profiled_run_on_ranks_changes_no_bit_and_tables_every_process() {
    // The lattice box on 2 ranks with --profile (which takes the two-pass force path): the folder of
    // an unprofiled one-process run, byte for byte; rank 0's table has a column per process, whose
    // particles at the end add up to the run's, and each process spent time on its pairs.
    let dir = tempdir("profile");
    let mut s = lattice_box(8, 600);
    s.output.output_frequency = 300;
    s.output.stats_every = 50;
    let sums = both_folders_with(&s, 2, &dir, true);
    let out = dir.join("ranks");
    assert_same_folders(&dir);
    assert!(sums[1].profile.is_none());
    let table = sums[0].profile.as_deref().expect("rank 0 has the table");
    let row = |name: &str| -> Vec<String> {
        let line = table.lines().find(|l| l.trim_start().starts_with(name)).unwrap_or_else(|| panic!("{table}"));
        line.split(" | ").skip(1).map(|c| c.trim().to_string()).collect()
    };
    assert_eq!(row("stage"), vec!["process 0", "process 1"], "{table}");
    let owned: u64 = row("particles it owns at the end").iter().map(|c| c.parse::<u64>().unwrap()).sum();
    assert_eq!(owned, sums[0].particles, "{table}");
    for cell in row("particle-particle contacts and forces") {
        let secs: f64 = cell.split(' ').next().unwrap().parse().unwrap();
        assert!(secs > 0.0, "{table}");
    }
    let log = std::fs::read_to_string(out.join("run.log")).unwrap();
    assert!(log.contains("profile (wall time per stage and process"), "{log}");
    let _ = std::fs::remove_dir_all(&dir);
}
