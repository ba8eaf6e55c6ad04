//! One rank's part of a decomposed run: its [`Simulation`] (owned particles and ghosts, in id order),
//! the step with its ghost exchange, re-decomposition (migration with history) at every list build,
//! and the gather to rank 0.
//!
//! A step: the drift (and velocity Verlet's opening half kick) on every rank; one OR over all ranks of
//! "some owned particle moved beyond half the skin" and "this rank failed"; then either the ghosts'
//! state is copied from their owners (most steps), or, when some particle moved far, every rank
//! sends each owned particle to its new owner with its pair and wall histories, and to every rank
//! whose brick is within the halo as a ghost (all ranks rebuild their lists at the same steps, as one
//! process would); then the force evaluation and the closing kick. The halo is 2 r_max + skin: at a
//! build, every pair closer than r_i + r_j + skin of an owned particle has its partner on the rank,
//! and between builds no particle moves more than half the skin.

use crate::comm::{Comm, CommError};
use crate::grid::Grid;
use grains_core::frame::ContactFrame;
use grains_core::math::V3;
use grains_core::sim::ranks::{PairRecord, ParticleRecord, WallEntryRecord};
use grains_core::{PhysicsError, Scene, Simulation};
use std::fmt;
use std::time::Instant;

/// Why a decomposed run stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum DomainError {
    /// A physics failure on some rank (the same on every rank; its particle is an id).
    Physics(PhysicsError),
    /// Communication failed or the ranks fell out of step.
    Comm(String),
}

impl fmt::Display for DomainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DomainError::Physics(e) => write!(f, "{e}"),
            DomainError::Comm(e) => write!(f, "communication between the processes failed: {e}"),
        }
    }
}

impl std::error::Error for DomainError {}

impl From<CommError> for DomainError {
    fn from(e: CommError) -> DomainError {
        DomainError::Comm(e.0)
    }
}

/// What a rank sends another at a re-decomposition.
#[derive(Debug, Default, serde::Serialize, serde::Deserialize)]
struct Moving {
    /// Particles the receiver owns from now on.
    owned: Vec<ParticleRecord>,
    /// Particles it holds as ghosts.
    ghosts: Vec<ParticleRecord>,
    /// Histories of pairs with a particle it owns from now on.
    pairs: Vec<PairRecord>,
    /// Wall histories of particles it owns from now on.
    walls: Vec<WallEntryRecord>,
}

/// What each rank sends rank 0 for output.
#[derive(Debug, Default, serde::Serialize, serde::Deserialize)]
struct Gathered {
    particles: Vec<ParticleRecord>,
    overlaps: Vec<f64>,
    loads: Vec<(u64, u32, [V3; 2])>,
    /// The contact network of the owned pairs (empty unless the scene writes it).
    contacts: ContactFrame,
}

/// Bytes per ghost in the per-step exchange: id, position (m), velocity (m/s), angular velocity
/// (rad/s), contact count, as 11 little-endian 8-byte words.
const GHOST_BYTES: usize = 88;

/// Wall time of one rank by part of the step, s (from [`std::time::Instant`], a few reads per step).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Times {
    /// The rank's own work: drift, kicks, force evaluations with their list builds.
    pub compute: f64,
    /// Waiting for and exchanging flags and ghosts each step (includes waiting for slower ranks).
    pub exchange: f64,
    /// Re-decompositions: records, encoding, the exchange, installing.
    pub redecompose: f64,
    /// Gathers to rank 0 for output.
    pub gather: f64,
    /// CPU time of the process during its own work, s: on a machine shared with other work the wall
    /// time above includes time the process waited for a core; this does not.
    pub compute_cpu: f64,
}

/// CPU time of this process so far, s (0 where the clock cannot be read).
fn cpu_seconds() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the timespec it is given.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) } == 0;
    if ok {
        t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
    } else {
        0.0
    }
}

/// One rank of a decomposed run.
pub struct Domain<C: Comm> {
    /// This rank's simulation: owned particles and ghosts, in id order.
    pub sim: Simulation,
    comm: C,
    grid: Grid,
    /// Halo width, m: 2 × the largest radius + the skin.
    halo: f64,
    /// Per local particle: owned here.
    owned_mask: Vec<bool>,
    /// Owned local indices, increasing.
    owned: Vec<u32>,
    /// Per rank: the owned local indices whose state it holds as ghosts, in id order.
    send: Vec<Vec<u32>>,
    /// Per rank: the local ghosts it owns, in id order.
    recv: Vec<Vec<u32>>,
    out: Vec<Vec<u8>>,
    inb: Vec<Vec<u8>>,
    /// A failure here not yet told to the other ranks.
    pending: Option<PhysicsError>,
    /// Re-decompositions so far.
    pub redecompositions: u64,
    /// Particles this rank has handed to another owner so far.
    pub migrated: u64,
    /// Where this rank's time went.
    pub times: Times,
    /// After an outlet removed particles and before the next force evaluation: the overlaps of the
    /// owned pairs in contact at the last evaluation (what one process's statistics count then).
    last_overlaps: Option<Vec<f64>>,
    /// The imbalance (most owned particles on a rank / the mean) at a re-decomposition that moves
    /// the grid's planes (0: never; the scene's `simulation.balance`).
    balance: f64,
    /// Times the planes were moved.
    pub rebalances: u64,
    /// The imbalance at the last re-decomposition (1: even).
    pub imbalance: f64,
    hist: Vec<u64>,
    /// The scene writes the contact network: gathers carry it.
    contacts: bool,
}

impl DomainSaved {
    /// Whether this state is rank `rank`'s of a run on `ranks`, with lists that fit a simulation of
    /// `n` local particles (a message saying why not).
    pub fn check(&self, rank: usize, ranks: usize, n: usize) -> Result<(), String> {
        if self.ranks != ranks || self.rank != rank {
            return Err(format!(
                "it is the part of rank {} of a run on {} processes, read by rank {rank} of {ranks}",
                self.rank, self.ranks
            ));
        }
        let fits = self
            .grid
            .as_ref()
            .is_some_and(|g| g.ranks() == ranks && g.cuts.iter().zip(g.dims).all(|(c, d)| c.len() == d + 1))
            && self.send.len() == ranks
            && self.recv.len() == ranks
            && self.owned.windows(2).all(|w| w[0] < w[1])
            && self
                .owned
                .iter()
                .chain(self.send.iter().flatten())
                .chain(self.recv.iter().flatten())
                .all(|&i| (i as usize) < n);
        if fits {
            Ok(())
        } else {
            Err("its grid or its lists of owned particles and ghosts do not fit its particles".into())
        }
    }
}

/// What a rank's checkpoint keeps of its domain, beside its simulation (whose local set it
/// describes): enough to go on with the same bits as the run that wrote it.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DomainSaved {
    /// The rank that wrote it, and the run's number of ranks.
    pub rank: usize,
    /// Ranks of the run.
    pub ranks: usize,
    grid: Option<Grid>,
    /// m.
    halo: f64,
    owned: Vec<u32>,
    send: Vec<Vec<u32>>,
    recv: Vec<Vec<u32>>,
    redecompositions: u64,
    migrated: u64,
    rebalances: u64,
    imbalance: f64,
    last_overlaps: Option<Vec<f64>>,
    /// Rank 0: per outlet, particles removed and their mass (kg) so far.
    pub removed: Vec<(u64, f64)>,
}

impl<C: Comm> Domain<C> {
    /// This rank's part of `scene` on the grid of `dims` bricks (chosen by [`Grid::choose`] when
    /// `None`). Every rank reads the whole scene and keeps its own part; nothing is exchanged yet.
    pub fn new(scene: &Scene, comm: C, dims: Option<[usize; 3]>) -> Result<Domain<C>, String> {
        let mut sim = Simulation::new(scene);
        let p = comm.size();
        let (lo, hi) = box_of(scene, &sim);
        let len = [0, 1, 2].map(|k| hi[k] - lo[k]);
        let dims = dims.unwrap_or_else(|| Grid::choose(p, len, scene.periodic));
        if dims.iter().product::<usize>() != p {
            return Err(format!(
                "the grid of subdomains {}×{}×{} has {} bricks, but the run has {p} processes",
                dims[0],
                dims[1],
                dims[2],
                dims.iter().product::<usize>()
            ));
        }
        let grid = Grid::new(dims, lo, hi, scene.periodic);
        // The pours' largest radius too: the halo must hold the pairs of particles not yet poured.
        let halo = 2.0 * sim.largest_radius() + sim.list.skin;
        let me = comm.rank();
        let records: Vec<ParticleRecord> = sim
            .records()
            .into_iter()
            .filter(|r| {
                let x = r.position.to_array();
                grid.owner(x) == me || grid.near(x, me, halo)
            })
            .collect();
        sim.install_local(&records, &[], &[]);
        let mut d = Domain {
            sim,
            comm,
            grid,
            halo,
            owned_mask: Vec::new(),
            owned: Vec::new(),
            send: vec![Vec::new(); p],
            recv: vec![Vec::new(); p],
            out: vec![Vec::new(); p],
            inb: vec![Vec::new(); p],
            pending: None,
            redecompositions: 0,
            migrated: 0,
            times: Times::default(),
            last_overlaps: None,
            balance: scene.balance,
            rebalances: 0,
            imbalance: 1.0,
            hist: Vec::new(),
            contacts: scene.output.contacts,
        };
        d.find_lists();
        Ok(d)
    }

    /// This rank's state for its checkpoint (`removed`: rank 0's outlet totals).
    pub fn save(&self, removed: &[(u64, f64)]) -> DomainSaved {
        DomainSaved {
            rank: self.comm.rank(),
            ranks: self.comm.size(),
            grid: Some(self.grid.clone()),
            halo: self.halo,
            owned: self.owned.clone(),
            send: self.send.clone(),
            recv: self.recv.clone(),
            redecompositions: self.redecompositions,
            migrated: self.migrated,
            rebalances: self.rebalances,
            imbalance: self.imbalance,
            last_overlaps: self.last_overlaps.clone(),
            removed: removed.to_vec(),
        }
    }

    /// The rank of a run that goes on from its checkpoint: `sim` restored from the rank's file,
    /// `saved` what [`Domain::save`] kept. Refuses a state of another rank or number of ranks, or
    /// one whose lists do not fit the simulation.
    pub fn resume(scene: &Scene, comm: C, mut sim: Simulation, saved: DomainSaved) -> Result<Domain<C>, String> {
        let (me, p) = (comm.rank(), comm.size());
        let n = sim.world.particles.len();
        saved.check(me, p, n)?;
        let grid = saved.grid.ok_or("it holds no grid of subdomains")?;
        sim.keep_id_order();
        let mut owned_mask = vec![false; n];
        for &i in &saved.owned {
            owned_mask[i as usize] = true;
        }
        Ok(Domain {
            sim,
            comm,
            grid,
            halo: saved.halo,
            owned_mask,
            owned: saved.owned,
            send: saved.send,
            recv: saved.recv,
            out: vec![Vec::new(); p],
            inb: vec![Vec::new(); p],
            pending: None,
            redecompositions: saved.redecompositions,
            migrated: saved.migrated,
            times: Times::default(),
            last_overlaps: saved.last_overlaps,
            balance: scene.balance,
            rebalances: saved.rebalances,
            imbalance: saved.imbalance,
            hist: Vec::new(),
            contacts: scene.output.contacts,
        })
    }

    /// At a re-decomposition: the imbalance of the owned counts, and when it passes the threshold,
    /// the grid's planes moved to the quantiles of the particles' positions (two exchanges of a few
    /// bytes a rank, three when it moves them). Every rank computes the same planes from the same
    /// sums.
    fn rebalance(&mut self) -> Result<(), DomainError> {
        let np = self.comm.size();
        if np < 2 {
            return Ok(());
        }
        // Each rank's count and the lowest and highest fraction of the box its particles reach along
        // each axis, as 7 little-endian words.
        let x = &self.sim.world.particles.position;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        // The mask, not the index list: after an outlet removed particles only the mask is current.
        let mine_idx: Vec<usize> = self.owned_mask.iter().enumerate().filter(|(_, &o)| o).map(|(i, _)| i).collect();
        for &i in &mine_idx {
            let xi = x[i].to_array();
            for k in 0..3 {
                let u = self.grid.fraction(k, xi[k]);
                lo[k] = lo[k].min(u);
                hi[k] = hi[k].max(u);
            }
        }
        let mut mine = vec![mine_idx.len() as u64];
        mine.extend(lo.iter().chain(&hi).map(|v| v.to_bits()));
        let all = self.words_from_all(&mine)?;
        let word = |w: &[u64], k: usize| w.get(k).copied().unwrap_or(0);
        let counts: Vec<u64> = all.iter().map(|w| word(w, 0)).collect();
        let total: u64 = counts.iter().sum();
        let most = counts.iter().copied().max().unwrap_or(0);
        self.imbalance = if total == 0 { 1.0 } else { most as f64 * np as f64 / total as f64 };
        if self.balance == 0.0 || self.imbalance <= self.balance {
            return Ok(());
        }
        let mut span = [(0.0, 1.0); 3];
        for (k, s) in span.iter_mut().enumerate() {
            let a = all.iter().map(|w| f64::from_bits(word(w, 1 + k))).fold(f64::INFINITY, f64::min);
            let b = all.iter().map(|w| f64::from_bits(word(w, 4 + k))).fold(f64::NEG_INFINITY, f64::max);
            *s = self.grid.span(k, a, b);
        }
        let x = &self.sim.world.particles.position;
        let positions: Vec<[f64; 3]> = mine_idx.iter().map(|&i| x[i].to_array()).collect();
        self.grid.histogram(positions.iter(), &span, &mut self.hist);
        let hist = std::mem::take(&mut self.hist);
        let all = self.words_from_all(&hist);
        self.hist = hist;
        let mut sum = vec![0u64; self.hist.len()];
        for (r, w) in all?.iter().enumerate() {
            if w.len() != sum.len() {
                return Err(DomainError::Comm(format!(
                    "rank {r} sent a histogram of {} bytes, {} expected: the ranks are out of step",
                    8 * w.len(),
                    8 * sum.len()
                )));
            }
            for (s, c) in sum.iter_mut().zip(w) {
                *s += c;
            }
        }
        self.grid.balance(&sum, &span);
        self.rebalances += 1;
        Ok(())
    }

    /// The ranks' communicator.
    pub fn comm_mut(&mut self) -> &mut C {
        &mut self.comm
    }

    /// This rank.
    pub fn rank(&self) -> usize {
        self.comm.rank()
    }

    /// The grid of subdomains.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Halo width, m.
    pub fn halo(&self) -> f64 {
        self.halo
    }

    /// Owned particles (local indices, increasing).
    pub fn owned(&self) -> &[u32] {
        &self.owned
    }

    /// Per local particle: owned here.
    pub fn owned_mask(&self) -> &[bool] {
        &self.owned_mask
    }

    /// Ghosts held here.
    pub fn ghosts(&self) -> usize {
        self.owned_mask.len() - self.owned.len()
    }

    /// Which particles are owned, and the ghost lists of the per-step exchange, from the positions:
    /// a particle is owned by the brick it is in, and is a ghost on every other rank within the halo.
    /// The old owner decided the same from the same positions when it sent them.
    fn find_lists(&mut self) {
        let me = self.comm.rank();
        let p = self.comm.size();
        let x = &self.sim.world.particles.position;
        self.owned_mask.clear();
        self.owned.clear();
        for l in self.send.iter_mut().chain(self.recv.iter_mut()) {
            l.clear();
        }
        for (i, xi) in x.iter().enumerate() {
            let xi = xi.to_array();
            let owner = self.grid.owner(xi);
            self.owned_mask.push(owner == me);
            if owner == me {
                self.owned.push(i as u32);
                for r in (0..p).filter(|&r| r != me) {
                    if self.grid.near(xi, r, self.halo) {
                        self.send[r].push(i as u32);
                    }
                }
            } else {
                self.recv[owner].push(i as u32);
            }
        }
    }

    /// The forces of the current state (the step-0 evaluation of a run); a failure is kept until
    /// the next [`Domain::sync`].
    pub fn compute_forces(&mut self) {
        if let Err(e) = self.sim.compute_forces() {
            self.pending = Some(e);
        }
    }

    /// Tell every rank whether some rank has failed; then all return the same error (that of the
    /// lowest failing rank).
    pub fn sync(&mut self) -> Result<(), DomainError> {
        let flags = self.comm.or_all(u64::from(self.pending.is_some()) << 1)?;
        self.fail_if(flags)
    }

    fn fail_if(&mut self, flags: u64) -> Result<(), DomainError> {
        if flags & 2 == 0 {
            return Ok(());
        }
        // Every rank sends its failure (or nothing) to every rank.
        let mine = match &self.pending {
            Some(e) => postcard::to_stdvec(&(
                e.step,
                e.time,
                e.particle as u64,
                format!("{} (on rank {})", e.cause, self.rank()),
            ))
            .unwrap_or_default(),
            None => Vec::new(),
        };
        self.send_to_all(&mine)?;
        for b in &self.inb {
            if !b.is_empty() {
                let (step, time, particle, cause): (u64, f64, u64, String) = postcard::from_bytes(b)
                    .map_err(|e| DomainError::Comm(format!("a failure report does not read: {e}")))?;
                return Err(DomainError::Physics(PhysicsError { step, time, particle: particle as usize, cause }));
            }
        }
        Err(DomainError::Comm("a rank reported a failure but sent no report".into()))
    }

    /// One time step on every rank.
    pub fn step(&mut self) -> Result<(), DomainError> {
        self.last_overlaps = None;
        let c0 = cpu_seconds();
        let t0 = Instant::now();
        let mut moved = false;
        if self.pending.is_none() {
            match self.sim.begin_step(&self.owned) {
                Ok(m) => moved = m,
                Err(e) => self.pending = Some(e),
            }
        }
        let t1 = Instant::now();
        let c1 = cpu_seconds();
        let flags = self.comm.or_all(u64::from(moved) | u64::from(self.pending.is_some()) << 1)?;
        self.fail_if(flags)?;
        let rebuild = flags & 1 != 0;
        if rebuild {
            self.redecompose()?;
        } else {
            self.refresh_ghosts()?;
        }
        let t2 = Instant::now();
        let c2 = cpu_seconds();
        if let Err(e) = self.sim.finish_step(rebuild) {
            self.pending = Some(e);
        }
        let t3 = Instant::now();
        self.times.compute_cpu += (c1 - c0) + (cpu_seconds() - c2);
        self.times.compute += (t1 - t0).as_secs_f64() + (t3 - t2).as_secs_f64();
        let part = (t2 - t1).as_secs_f64();
        if rebuild {
            self.times.redecompose += part;
        } else {
            self.times.exchange += part;
        }
        Ok(())
    }

    /// `k` steps, then a [`Domain::sync`].
    pub fn advance(&mut self, k: u64) -> Result<(), DomainError> {
        for _ in 0..k {
            self.step()?;
        }
        self.sync()
    }

    /// Copy each owned particle's state to the ranks that hold it as a ghost (no allocation once the
    /// buffers have grown).
    fn refresh_ghosts(&mut self) -> Result<(), DomainError> {
        let me = self.comm.rank();
        let p = &self.sim.world.particles;
        for (r, list) in self.send.iter().enumerate() {
            let o = &mut self.out[r];
            o.clear();
            for &i in list {
                let i = i as usize;
                o.extend_from_slice(&p.id[i].to_le_bytes());
                for v in [p.position[i], p.velocity[i], p.angular_velocity[i]] {
                    for c in v.to_array() {
                        o.extend_from_slice(&c.to_le_bytes());
                    }
                }
                o.extend_from_slice(&u64::from(p.n_contacts[i]).to_le_bytes());
            }
        }
        self.comm.exchange(&self.out, &mut self.inb)?;
        let p = &mut self.sim.world.particles;
        for (r, list) in self.recv.iter().enumerate() {
            if r == me {
                continue;
            }
            let b = &self.inb[r];
            if b.len() != list.len() * GHOST_BYTES {
                return Err(DomainError::Comm(format!(
                    "rank {r} sent {} bytes of ghosts, {} expected for its {} ghosts here: the ranks are out of step",
                    b.len(),
                    list.len() * GHOST_BYTES,
                    list.len()
                )));
            }
            for (chunk, &g) in b.chunks_exact(GHOST_BYTES).zip(list) {
                let word = |k: usize| u64::from_le_bytes(chunk[8 * k..8 * k + 8].try_into().unwrap_or_default());
                let f = |k: usize| f64::from_bits(word(k));
                let g = g as usize;
                if word(0) != p.id[g] {
                    return Err(DomainError::Comm(format!(
                        "rank {r} sent particle {} where particle {} was expected: the ranks are out of step",
                        word(0),
                        p.id[g]
                    )));
                }
                p.position[g] = V3::new(f(1), f(2), f(3));
                p.velocity[g] = V3::new(f(4), f(5), f(6));
                p.angular_velocity[g] = V3::new(f(7), f(8), f(9));
                p.n_contacts[g] = word(10) as u32;
            }
        }
        Ok(())
    }

    /// Send every owned particle to its owner now, with its histories, and to the ranks near it as a
    /// ghost; install what arrives.
    fn redecompose(&mut self) -> Result<(), DomainError> {
        self.rebalance()?;
        let me = self.comm.rank();
        let np = self.comm.size();
        let records = self.sim.records();
        let dest: Vec<usize> = records
            .iter()
            .zip(&self.owned_mask)
            .map(|(r, &o)| if o { self.grid.owner(r.position.to_array()) } else { usize::MAX })
            .collect();
        let mut msgs: Vec<Moving> = (0..np).map(|_| Moving::default()).collect();
        for (i, r) in records.iter().enumerate() {
            let d = dest[i];
            if d == usize::MAX {
                continue;
            }
            if d != me {
                self.migrated += 1;
            }
            msgs[d].owned.push(*r);
            let x = r.position.to_array();
            for (q, m) in msgs.iter_mut().enumerate() {
                if q != d && self.grid.near(x, q, self.halo) {
                    m.ghosts.push(*r);
                }
            }
        }
        self.sim.pair_records(|i, j, rec| {
            let (a, b) = (dest[i], dest[j]);
            if a != usize::MAX {
                msgs[a].pairs.push(rec);
            }
            if b != usize::MAX && b != a {
                msgs[b].pairs.push(rec);
            }
        });
        self.sim.wall_records(|i, rec| {
            if dest[i] != usize::MAX {
                msgs[dest[i]].walls.push(rec);
            }
        });
        let mut own = std::mem::take(&mut msgs[me]);
        for (r, m) in msgs.iter().enumerate() {
            self.out[r] = if r == me {
                Vec::new()
            } else {
                postcard::to_stdvec(m).map_err(|e| DomainError::Comm(format!("cannot encode particles: {e}")))?
            };
        }
        self.comm.exchange(&self.out, &mut self.inb)?;
        for (r, b) in self.inb.iter().enumerate() {
            if r == me {
                continue;
            }
            let m: Moving = postcard::from_bytes(b)
                .map_err(|e| DomainError::Comm(format!("the particles from rank {r} do not read: {e}")))?;
            own.owned.extend(m.owned);
            own.ghosts.extend(m.ghosts);
            own.pairs.extend(m.pairs);
            own.walls.extend(m.walls);
        }
        let mut local = own.owned;
        local.extend(own.ghosts);
        local.sort_by_key(|r| r.id);
        if let Some(w) = local.windows(2).find(|w| w[0].id == w[1].id) {
            return Err(DomainError::Comm(format!("particle {} arrived twice on rank {me}", w[0].id)));
        }
        self.sim.install_local(&local, &own.pairs, &own.walls);
        self.find_lists();
        self.redecompositions += 1;
        Ok(())
    }

    /// Bitwise OR of `x` over all ranks (the run's control messages).
    pub fn or_all(&mut self, x: u64) -> Result<u64, DomainError> {
        Ok(self.comm.or_all(x)?)
    }

    /// The outlets due at this step (call at the steps one process handles its events): each rank
    /// removes its owned particles in their regions; when any rank removed one, every rank
    /// re-decomposes (the ghosts of the removed go). On rank 0, `totals` (per outlet: particles and
    /// their mass, kg) grows by every rank's removals, added in one process's order (outlet by
    /// outlet, ids increasing), so the sums have its bits.
    pub fn outlets(&mut self, totals: Option<&mut Vec<(u64, f64)>>) -> Result<(), DomainError> {
        let me = self.comm.rank();
        let mut mine = Vec::new();
        let p = &self.sim.world.particles;
        let owned_ids: Vec<u64> = self.owned.iter().map(|&i| p.id[i as usize]).collect();
        let mut before = Vec::new();
        self.sim.owned_pair_overlaps(&self.owned_mask, &mut before);
        self.sim.outlets_on_owned(&self.owned_mask, &mut mine);
        if !mine.is_empty() {
            // The same particles stay owned here (ownership changes only at re-decompositions).
            let id = &self.sim.world.particles.id;
            self.owned_mask.clear();
            self.owned_mask.extend(id.iter().map(|i| owned_ids.binary_search(i).is_ok()));
        }
        let any = self.comm.or_all(u64::from(!mine.is_empty()))?;
        if any == 0 {
            return Ok(());
        }
        for o in self.out.iter_mut() {
            o.clear();
        }
        if me != 0 {
            self.out[0] = postcard::to_stdvec(&mine).map_err(|e| DomainError::Comm(format!("cannot encode: {e}")))?;
        }
        self.comm.exchange(&self.out, &mut self.inb)?;
        if let (0, Some(totals)) = (me, totals) {
            for (r, b) in self.inb.iter().enumerate().skip(1) {
                let theirs: Vec<(u32, u64, f64)> = postcard::from_bytes(b)
                    .map_err(|e| DomainError::Comm(format!("the removals of rank {r} do not read: {e}")))?;
                mine.extend(theirs);
            }
            mine.sort_by_key(|&(k, id, _)| (k, id));
            for (k, _, m) in mine {
                if let Some(t) = totals.get_mut(k as usize) {
                    t.0 += 1;
                    t.1 += m;
                }
            }
        }
        // The owners' records make the ghosts anew (and the lists are rebuilt at the next step).
        self.last_overlaps = Some(before);
        self.redecompose()
    }

    /// The pours due at this step (call after [`Domain::outlets`], at the steps one process handles
    /// its events): every rank sends every other its owned particles within reach of the due pours'
    /// regions (twice the largest radius of the run) and its largest radius; each then places the
    /// same new particles among the same particles, in id order, as one process places them among
    /// all (ids, random streams and counts stay in step on every rank), keeps those in its brick as
    /// its own, and all re-decompose. Nothing is exchanged at a step no pour is due.
    pub fn pours(&mut self) -> Result<(), DomainError> {
        let t = self.sim.time();
        let boxes = self.sim.pour_boxes_due(t);
        if boxes.is_empty() {
            return Ok(());
        }
        let me = self.comm.rank();
        let reach = 2.0 * self.sim.largest_radius();
        let p = &self.sim.world.particles;
        let mut mine: (f64, Vec<(u64, V3, f64)>) = (0.0, Vec::new());
        for (i, &o) in self.owned_mask.iter().enumerate() {
            if !o {
                continue;
            }
            mine.0 = mine.0.max(p.radius[i]);
            let x = p.position[i];
            let near = boxes
                .iter()
                .any(|(lo, hi)| x.cmpge(*lo - V3::splat(reach)).all() && x.cmple(*hi + V3::splat(reach)).all());
            if near {
                mine.1.push((p.id[i], x, p.radius[i]));
            }
        }
        let bytes = postcard::to_stdvec(&mine).map_err(|e| DomainError::Comm(format!("cannot encode: {e}")))?;
        self.send_to_all(&bytes)?;
        let mut r_old = 0.0f64;
        let mut near = Vec::new();
        for (r, b) in self.inb.iter().enumerate() {
            let theirs: (f64, Vec<(u64, V3, f64)>) = if r == me {
                std::mem::take(&mut mine)
            } else {
                postcard::from_bytes(b).map_err(|e| {
                    DomainError::Comm(format!("the particles near the pours from rank {r} do not read: {e}"))
                })?
            };
            r_old = r_old.max(theirs.0);
            near.extend(theirs.1);
        }
        near.sort_by_key(|n| n.0);
        let x: Vec<V3> = near.iter().map(|n| n.1).collect();
        let radii: Vec<f64> = near.iter().map(|n| n.2).collect();
        let mut before = Vec::new();
        if self.last_overlaps.is_none() {
            self.sim.owned_pair_overlaps(&self.owned_mask, &mut before);
        }
        let n0 = self.sim.world.particles.len();
        let added = match self.sim.pours_among(&x, &radii, r_old) {
            Ok(k) => k,
            Err(e) => {
                // The same failure on every rank (they placed alike): stop at the next sync.
                self.pending = Some(e);
                return Ok(());
            }
        };
        if added == 0 {
            return Ok(());
        }
        let x = &self.sim.world.particles.position;
        self.owned_mask.extend((n0..n0 + added).map(|i| self.grid.owner(x[i].to_array()) == me));
        if self.last_overlaps.is_none() {
            self.last_overlaps = Some(before);
        }
        self.redecompose()
    }

    /// Number of particles over all ranks (an exchange; for checks).
    pub fn global_count(&mut self) -> Result<u64, DomainError> {
        let n = self.owned.len() as u64;
        Ok(self.words_from_all(&[n])?.iter().map(|w| w.first().copied().unwrap_or(0)).sum())
    }

    /// Send `bytes` to every rank; every rank's bytes are then in `self.inb`, by rank.
    fn send_to_all(&mut self, bytes: &[u8]) -> Result<(), DomainError> {
        for o in self.out.iter_mut() {
            o.clear();
            o.extend_from_slice(bytes);
        }
        Ok(self.comm.exchange(&self.out, &mut self.inb)?)
    }

    /// Send `words` to every rank and give every rank's words, by rank (little-endian on the wire).
    pub fn words_from_all(&mut self, words: &[u64]) -> Result<Vec<Vec<u64>>, DomainError> {
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        self.send_to_all(&bytes)?;
        Ok(self
            .inb
            .iter()
            .map(|b| b.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().unwrap_or_default())).collect())
            .collect())
    }

    /// Gather every rank's owned particles, pair overlaps and wall loads to rank 0 and show them in
    /// `mirror` (a simulation of the same scene, on rank 0; `None` elsewhere). The particles are
    /// sorted by id, as one process keeps them, and so are the wall slots' loads (each wall's load is
    /// then summed in one process's order).
    pub fn gather(&mut self, mirror: Option<&mut Simulation>) -> Result<(), DomainError> {
        let t = Instant::now();
        let result = self.gather_to(mirror);
        self.times.gather += t.elapsed().as_secs_f64();
        result
    }

    fn gather_to(&mut self, mirror: Option<&mut Simulation>) -> Result<(), DomainError> {
        let me = self.comm.rank();
        let all = self.sim.records();
        let mut g = Gathered {
            particles: all.into_iter().zip(&self.owned_mask).filter(|(_, &o)| o).map(|(r, _)| r).collect(),
            overlaps: Vec::new(),
            loads: Vec::new(),
            contacts: ContactFrame::default(),
        };
        if self.contacts {
            self.sim.owned_contacts(&self.owned_mask, &mut g.contacts);
        }
        match &self.last_overlaps {
            Some(v) => g.overlaps.clone_from(v),
            None => self.sim.owned_pair_overlaps(&self.owned_mask, &mut g.overlaps),
        }
        self.sim.owned_wall_loads(&self.owned_mask, &mut g.loads);
        for o in self.out.iter_mut() {
            o.clear();
        }
        if me != 0 {
            self.out[0] =
                postcard::to_stdvec(&g).map_err(|e| DomainError::Comm(format!("cannot encode output: {e}")))?;
        }
        self.comm.exchange(&self.out, &mut self.inb)?;
        let Some(mirror) = mirror else { return Ok(()) };
        if me != 0 {
            return Ok(());
        }
        for (r, b) in self.inb.iter().enumerate().skip(1) {
            let h: Gathered = postcard::from_bytes(b)
                .map_err(|e| DomainError::Comm(format!("the output of rank {r} does not read: {e}")))?;
            g.particles.extend(h.particles);
            g.overlaps.extend(h.overlaps);
            g.loads.extend(h.loads);
            g.contacts.extend(&h.contacts);
        }
        g.particles.sort_by_key(|r| r.id);
        // A stable sort: each particle's slots stay in their order.
        g.loads.sort_by_key(|l| l.0);
        mirror.set_gathered(self.sim.step, &g.particles, &g.overlaps, &g.loads, self.sim.list.builds);
        if self.contacts {
            g.contacts.sort_by_ids();
            mirror.gathered_contacts = Some(g.contacts);
        }
        Ok(())
    }
}

/// The box the grid cuts: the scene's domain, else the particles' bounding box (a little wider, so
/// that no particle sits on its edge).
fn box_of(scene: &Scene, sim: &Simulation) -> ([f64; 3], [f64; 3]) {
    if let Some((lo, hi)) = scene.domain {
        return (lo, hi);
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for x in &sim.world.particles.position {
        for k in 0..3 {
            lo[k] = lo[k].min(x[k]);
            hi[k] = hi[k].max(x[k]);
        }
    }
    if lo[0] > hi[0] {
        return ([0.0; 3], [1.0; 3]);
    }
    for k in 0..3 {
        let pad = 1e-9 * (hi[k] - lo[k]).abs().max(1e-9);
        lo[k] -= pad;
        hi[k] += pad;
    }
    (lo, hi)
}
