//! The time step: neighbours → contacts → integrate, in this order (one place lists the stages).

use crate::contact::{jkr_holds, resolve, Aux, CohesionModel, ContactInput, ContactLaw, NormalModel, RollingModel};
use crate::error::PhysicsError;
use crate::frame::{ContactFrame, Frame};
use crate::geometry::{Scratch, SurfaceContact};
use crate::integrate::{drift, kick, kick_drift, pin_fixed};
use crate::math::{quat_to_wxyz, V3};
use crate::neighbour::{parallel, NeighbourList};
use crate::profile::{tick, Profile};
use crate::scene::{Integrator, Scene};
use crate::wall_slots::{displacement_bound, WallNow, WallSlots};
use crate::world::{effective_from_inverse, effective_radius, World};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Time-step limits of a scene (physics.md, "Time step").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStepLimits {
    /// The largest step recommended, s: the tutorial's π/10 √(m/k_n) for the lightest particle (linear
    /// law), or 0.2 Δt_R, the Rayleigh time Δt_R = π r √(ρ/G)/(0.1631 ν + 0.8766) of the smallest
    /// particle (Hertz; LIGGGHTS's rule).
    pub recommended: f64,
    /// What the recommendation is, for messages.
    pub rule: &'static str,
    /// Stability limit of the explicit scheme for the stiffest contact, 2/ω₀ (√(1+ζ²) − ζ), s
    /// (Hertz: its stiffness S_n at an overlap of 5 % of the radius).
    pub stability: f64,
}

impl TimeStepLimits {
    /// Limits for a scene: lightest particle, stiffest material pair, most damped contact.
    pub fn of(scene: &Scene) -> TimeStepLimits {
        let p = &scene.particles;
        let law = scene.law;
        let table = crate::world::PairTable::new(&scene.materials, &scene.pairs, &law);
        let mut m_min = f64::INFINITY;
        let mut r_min = f64::INFINITY;
        let mut rayleigh = f64::INFINITY;
        // The particles at the start, and the smallest each pour will insert.
        let poured = scene.pours.iter().map(|q| (q.size.min_radius(), q.material));
        let mut count = p.radius.len();
        for (r, m) in p.radius.iter().cloned().zip(p.material.iter().cloned()).chain(poured) {
            let mat = &scene.materials[m];
            m_min = m_min.min(crate::world::sphere_mass(r, mat.density));
            r_min = r_min.min(r);
            if let (Some(e), Some(nu)) = (mat.youngs_modulus, mat.poisson_ratio) {
                let g = e / (2.0 * (1.0 + nu));
                rayleigh = rayleigh.min(PI * r * (mat.density / g).sqrt() / (0.1631 * nu + 0.8766));
            }
        }
        count += scene.pours.len() * 2;
        // Two equal particles have m_eff = m/2; a particle on a wall has m_eff = m.
        let m_eff = if count > 1 { 0.5 * m_min } else { m_min };
        // Only pairs that can touch: a particle's material with a particle's or a wall's (a rigid wall
        // material with itself has E* = ∞ but never meets itself).
        let n_mat = scene.materials.len();
        let mut used = vec![(false, false); n_mat];
        for m in p.material.iter().cloned().chain(scene.pours.iter().map(|q| q.material)) {
            used[m].0 = true;
        }
        for w in &scene.walls {
            used[w.material].1 = true;
        }
        let all: Vec<&crate::world::PairParams> = (0..n_mat)
            .flat_map(|a| (0..n_mat).map(move |b| (a, b)))
            .filter(|&(a, b)| used[a].0 && (used[b].0 || used[b].1))
            .map(|(a, b)| table.get(a as u32, b as u32))
            .collect();
        let zeta_of = |q: &crate::world::PairParams| match law.normal {
            NormalModel::Linear => q.normal_damping_factor,
            // The Hertz dashpot 2√(5/6) β̃ √(S_n m*) is a damping ratio √(5/6) β̃ of the stiffness S_n.
            NormalModel::Hertz => crate::contact::tangential::mindlin::SQRT_5_6 * q.normal_damping_factor,
        };
        let zeta = all.iter().map(|q| zeta_of(q).max(q.tangential_damping_factor)).fold(0.0, f64::max);
        let k_max = match law.normal {
            NormalModel::Linear => {
                all.iter().map(|q| q.normal_stiffness.max(q.tangential_stiffness)).fold(0.0, f64::max)
            }
            NormalModel::Hertz => {
                let r_star = if count > 1 { 0.5 * r_min } else { r_min };
                let e_max = all.iter().map(|q| q.e_star.max(q.g_star * 4.0)).fold(0.0, f64::max);
                2.0 * e_max * (r_star * 0.05 * r_min).sqrt()
            }
        };
        let omega0 = (k_max / m_eff).sqrt();
        let stability = 2.0 / omega0 * ((1.0 + zeta * zeta).sqrt() - zeta);
        match law.normal {
            NormalModel::Linear => TimeStepLimits {
                recommended: PI / 10.0 * (m_min / k_max).sqrt(),
                rule: "π/10·√(m/k_n) for the lightest particle",
                stability,
            },
            NormalModel::Hertz => TimeStepLimits {
                recommended: 0.2 * rayleigh,
                rule: "0.2 × the Rayleigh time π r √(ρ/G)/(0.1631 ν + 0.8766) of the smallest particle",
                stability,
            },
        }
    }
}

/// Statistics of the current state (one row of `stats.csv`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stats {
    /// Translational kinetic energy Σ ½ m v², J.
    pub kinetic_translational: f64,
    /// Rotational kinetic energy Σ ½ I ω², J.
    pub kinetic_rotational: f64,
    /// Gravitational potential energy −Σ m g·x (zero at the origin), J.
    pub potential_gravity: f64,
    /// Mean speed |v|, m/s.
    pub mean_speed: f64,
    /// Largest speed, m/s.
    pub max_speed: f64,
    /// Mean angular speed |ω|, rad/s.
    pub mean_angular_speed: f64,
    /// Largest angular speed, rad/s.
    pub max_angular_speed: f64,
    /// Particle–particle contacts.
    pub contacts: u64,
    /// Particle–wall contacts.
    pub wall_contacts: u64,
    /// Largest overlap, m.
    pub max_overlap: f64,
}

/// A running simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// Particles, walls, parameters.
    pub world: World,
    /// Verlet list with per-pair springs.
    pub list: NeighbourList,
    /// Steps done.
    pub step: u64,
    /// Time step, s.
    pub dt: f64,
    law: ContactLaw,
    integrator: Integrator,
    max_overlap: f64,
    domain: Option<(V3, V3)>,
    forces_ready: bool,
    /// The last drift moved some particle beyond half the skin.
    moved_far: bool,
    /// Force on the first particle of each pair slot at the last evaluation, N (the contact network's
    /// frames and the parallel passes read it; one thread keeps it only for the frames).
    pair_force: Vec<V3>,
    /// Keep [`Simulation::fill_contacts`]'s forces on one thread (the scene writes the contact network).
    keep_pair_forces: bool,
    /// Torques on the first and on the second particle of each pair slot, N·m: what the parallel pair
    /// pass hands its gather (the serial pass writes neither).
    pair_torque_i: Vec<V3>,
    pair_torque_j: Vec<V3>,
    /// Per particle: the force (N), torque (N·m) and contact count that the serial pass carries to it
    /// from the rows before it (see [`Carry`]); all zero between evaluations.
    carry_force: Vec<V3>,
    carry_torque: Vec<V3>,
    carry_count: Vec<u32>,
    /// Per particle, on several threads: its sums wait for the blocks before its own (see [`one_pass`]).
    deferred: Vec<bool>,
    /// The rows of [`one_pass`]'s blocks (see [`balance`]), and each block's time at the last evaluation, s.
    bounds: Vec<usize>,
    bounds_before: Vec<usize>,
    block_time: Vec<f64>,
    block_evaluations: u32,
    /// Overlap of each pair slot in contact at the last evaluation, m; exactly 0 when not in contact
    /// (a bonded JKR contact may have a negative overlap).
    pair_overlap: Vec<f64>,
    /// Particle–wall contact slots (see [`WallSlots`]).
    slots: WallSlots,
    /// The same for the build before the last (history moves across at a build).
    old_slots: WallSlots,
    wall_touch: Vec<u32>,
    wall_overlap: Vec<f64>,
    /// Each wall now: pose, velocity, whether present.
    wall_now: Vec<WallNow>,
    /// Each wall's pose at the last list build.
    wall_built: Vec<crate::wall::Pose>,
    /// Contact counts of the previous force evaluation (shares of the rolling-torque limit).
    contacts_before: Vec<u32>,
    /// Fixed particles (index, given velocity in m/s): put back after every kick.
    fixed: Vec<(u32, V3)>,
    /// Id of the next particle made.
    next_id: u64,
    /// The scene's pours, with what each has inserted.
    pub pours: Vec<crate::scene::create::PourState>,
    /// The scene's outlets.
    outlets: Vec<crate::scene::create::Outlet>,
    /// Per outlet: particles removed and their mass (kg).
    pub removed: Vec<(u64, f64)>,
    /// Wall time per stage, when profiling (`grains run --profile`); `None` reads no clock.
    pub profile: Option<Profile>,
    /// On the rank that writes a decomposed run's folder: the contact network gathered from every
    /// rank at this step, which [`Simulation::fill_contacts`] gives instead of its own list's.
    pub gathered_contacts: Option<ContactFrame>,
    /// List builds between reorderings of the particles along the cell grid (0: never).
    sort_every: u64,
    /// The particles by id when they were reordered: the k-th smallest id is at index `order[k]`
    /// (empty while they are in id order). Outputs write in this order.
    order: Vec<u32>,
}

/// The fields of a [`Simulation`] that change as it runs, besides its particles and pours: what a
/// checkpoint keeps (the rest is rebuilt from the scene). One list gives the borrowed form that is
/// written and the owned form that is read, so the two cannot drift apart. A field marked `scratch`
/// is working memory whose values the next evaluation writes before it reads them: it is written
/// empty (so that a checkpoint does not depend on which pass ran) and read back as zeros.
macro_rules! sim_state {
    ($($(#[$scratch:ident])? $field:ident: $ty:ty),* $(,)?) => {
        /// A simulation's changing state, borrowed for writing a checkpoint.
        #[derive(serde::Serialize)]
        pub struct SimStateRef<'a> {
            particles: &'a crate::world::Particles,
            pours: Vec<crate::scene::create::PourSaved>,
            $($field: &'a $ty,)*
        }

        /// A simulation's changing state, as read from a checkpoint.
        #[derive(serde::Deserialize)]
        pub struct SimState {
            particles: crate::world::Particles,
            pours: Vec<crate::scene::create::PourSaved>,
            $($field: $ty,)*
        }

        impl Simulation {
            /// The changing state, for a checkpoint.
            pub fn state(&self) -> SimStateRef<'_> {
                SimStateRef {
                    particles: &self.world.particles,
                    pours: self.pours.iter().map(|p| p.saved()).collect(),
                    $($field: sim_state!(@get self, $field $(, $scratch)?),)*
                }
            }

            /// Put back a checkpoint's state into a simulation made from the same scene; refuses a
            /// state whose arrays do not fit together (a damaged or foreign checkpoint).
            pub fn restore(&mut self, s: SimState) -> Result<(), String> {
                s.check(self.pours.len(), self.outlets.len(), self.world.walls.len())?;
                self.world.particles = s.particles;
                for (p, saved) in self.pours.iter_mut().zip(s.pours) {
                    p.restore(saved);
                }
                $(sim_state!(@set self, s, $field $(, $scratch)?);)*
                // A list of checkpoint format 1 written by an earlier grains carried the pairs' first
                // particles and the build scratch; this one keeps neither between builds.
                self.list.forget_scratch();
                let (n, m) = (self.world.particles.len(), self.list.len());
                zeros(&mut self.carry_force, n);
                zeros(&mut self.carry_torque, n);
                zeros(&mut self.carry_count, n);
                zeros(&mut self.pair_torque_j, m);
                zeros(&mut self.pair_force, m);
                self.order = id_order(&self.world.particles.id);
                Ok(())
            }
        }
    };
    (@get $self:ident, $field:ident) => { &$self.$field };
    (@get $self:ident, $field:ident, scratch) => { Empty::empty() };
    (@set $self:ident, $s:ident, $field:ident) => { $self.$field = $s.$field };
    (@set $self:ident, $s:ident, $field:ident, scratch) => { drop($s.$field) };
}

/// `v` as `len` zeros (its buffer kept).
fn zeros<T: Default + Clone>(v: &mut Vec<T>, len: usize) {
    v.clear();
    v.resize(len, T::default());
}

/// An empty value to write in place of a scratch field.
trait Empty {
    fn empty() -> &'static Self;
}

static EMPTY_V3: Vec<V3> = Vec::new();
static EMPTY_U32: Vec<u32> = Vec::new();

impl Empty for Vec<V3> {
    fn empty() -> &'static Self {
        &EMPTY_V3
    }
}

impl Empty for Vec<u32> {
    fn empty() -> &'static Self {
        &EMPTY_U32
    }
}

sim_state! {
    list: NeighbourList,
    step: u64,
    forces_ready: bool,
    moved_far: bool,
    #[scratch]
    pair_force: Vec<V3>,
    #[scratch]
    pair_torque_j: Vec<V3>,
    #[scratch]
    carry_force: Vec<V3>,
    #[scratch]
    carry_torque: Vec<V3>,
    #[scratch]
    carry_count: Vec<u32>,
    pair_overlap: Vec<f64>,
    slots: WallSlots,
    old_slots: WallSlots,
    wall_touch: Vec<u32>,
    wall_overlap: Vec<f64>,
    wall_now: Vec<WallNow>,
    wall_built: Vec<crate::wall::Pose>,
    contacts_before: Vec<u32>,
    fixed: Vec<(u32, V3)>,
    next_id: u64,
    removed: Vec<(u64, f64)>,
}

impl SimState {
    /// The checks that keep a restored state from indexing out of bounds.
    fn check(&self, pours: usize, outlets: usize, walls: usize) -> Result<(), String> {
        let p = &self.particles;
        let n = p.id.len();
        let lens = [
            p.radius.len(),
            p.mass.len(),
            p.inertia.len(),
            p.inv_mass.len(),
            p.inv_inertia.len(),
            p.material.len(),
            p.position.len(),
            p.velocity.len(),
            p.angular_velocity.len(),
            p.orientation.len(),
            p.rotation.len(),
            p.force.len(),
            p.torque.len(),
            p.n_contacts.len(),
            self.wall_touch.len(),
            self.wall_overlap.len(),
            self.contacts_before.len(),
        ];
        if lens.iter().any(|&l| l != n) {
            return Err(format!("the particle arrays differ in length (expected {n} particles)"));
        }
        if self.pours.len() != pours || self.removed.len() != outlets {
            return Err(format!(
                "it has {} pours and {} outlets, the scene {pours} and {outlets}",
                self.pours.len(),
                self.removed.len()
            ));
        }
        if !self.wall_now.is_empty() && self.wall_now.len() != walls {
            return Err(format!("it has {} walls, the scene {walls}", self.wall_now.len()));
        }
        if self.fixed.iter().any(|&(i, _)| i as usize >= n) {
            return Err("a fixed particle's index is out of range".into());
        }
        self.list.check(n).map_err(|e| format!("its neighbour list is damaged: {e}"))?;
        // A list renumbered since its build (particles removed) is rebuilt, with these, before use.
        let pairs = self.list.len();
        if !self.list.reference().is_empty() && self.pair_overlap.len() != pairs {
            return Err(format!("its pair results differ in length from its neighbour list ({pairs} pairs)"));
        }
        self.slots.check(n, walls).map_err(|e| format!("its wall contacts are damaged: {e}"))?;
        // A checkpoint is written after forces were computed: the list and the wall slots are built.
        if self.slots.start.len() != n + 1 || self.list.start.len() != n + 1 {
            return Err("its contact lists are missing".into());
        }
        self.old_slots.check(n, walls).map_err(|e| format!("its wall contacts are damaged: {e}"))?;
        Ok(())
    }
}

/// A percentage for a message: whole numbers below 10⁴, else three digits and an exponent (an
/// overlap of 1e300 radii once printed 300 digits; issue 9, B16).
fn percent(x: f64) -> String {
    if x.abs() < 1e4 {
        format!("{x:.0}")
    } else {
        format!("{x:.2e}")
    }
}

/// Fewest particles that [`Simulation`] reorders along the cell grid (below, the arrays sit in cache
/// anyway: 4096 particles × 256 B = 1 MiB).
pub const SORT_MIN: usize = 4096;

/// The indices of particles with ids `id` in increasing id order; empty when that is 0, 1, 2, ….
fn id_order(id: &[u64]) -> Vec<u32> {
    if id.windows(2).all(|w| w[0] < w[1]) {
        return Vec::new();
    }
    let mut order: Vec<u32> = (0..id.len() as u32).collect();
    order.sort_unstable_by_key(|&i| id[i as usize]);
    order
}

/// Steps between a pour's insertions (each inserts what is due since the last).
pub const POUR_EVERY: u64 = 50;

/// Fixed chunk for deterministic parallel sums: the same partial sums whatever the thread count.
const SUM_CHUNK: usize = 4096;

impl Simulation {
    /// A simulation at step 0 of a scene.
    pub fn new(scene: &Scene) -> Simulation {
        let world = World::from_scene(scene);
        let n = world.particles.len();
        let nw = scene.walls.len().max(1);
        let skin = scene.skin();
        let mut list = match (scene.domain, scene.periodic.iter().any(|&p| p)) {
            (Some((lo, hi)), true) => {
                let (lo, hi) = (V3::from_array(lo), V3::from_array(hi));
                NeighbourList::new_periodic(skin, lo, hi - lo, scene.periodic)
            }
            _ => NeighbourList::new(skin),
        };
        let p = &world.particles;
        let fixed = (0..n).filter(|&i| p.inv_mass[i] == 0.0).map(|i| (i as u32, p.velocity[i])).collect();
        list.keep_aux = scene.law.needs_aux();
        Simulation {
            world,
            list,
            step: 0,
            dt: scene.time_step,
            law: scene.law,
            integrator: scene.integrator,
            max_overlap: scene.max_overlap,
            domain: scene.domain.map(|(a, b)| (V3::from_array(a), V3::from_array(b))),
            forces_ready: false,
            moved_far: true,
            pair_force: Vec::new(),
            keep_pair_forces: scene.output.contacts,
            pair_torque_i: Vec::new(),
            pair_torque_j: Vec::new(),
            carry_force: vec![V3::ZERO; n],
            carry_torque: vec![V3::ZERO; n],
            carry_count: vec![0; n],
            deferred: Vec::new(),
            bounds: Vec::new(),
            bounds_before: Vec::new(),
            block_time: Vec::new(),
            block_evaluations: 0,
            pair_overlap: Vec::new(),
            slots: WallSlots::default(),
            old_slots: WallSlots::default(),
            wall_touch: vec![0; n],
            wall_overlap: vec![0.0; n],
            contacts_before: vec![0; n],
            wall_now: Vec::with_capacity(nw),
            wall_built: Vec::with_capacity(nw),
            fixed,
            next_id: n as u64,
            pours: scene.pours.iter().map(|p| p.start_state()).collect(),
            outlets: scene.outlets.clone(),
            removed: vec![(0, 0.0); scene.outlets.len()],
            profile: None,
            gathered_contacts: None,
            sort_every: scene.sort_every,
            order: Vec::new(),
        }
    }

    /// The contact law of this run.
    pub fn law(&self) -> ContactLaw {
        self.law
    }

    /// Simulation time, s (step × Δt, as the tutorial computes it).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// Advance one time step.
    pub fn step(&mut self) -> Result<(), PhysicsError> {
        let dt = self.dt;
        match self.integrator {
            Integrator::SymplecticEuler => {
                self.drift(dt)?;
                self.compute_forces()?;
                self.kick(1.0)?;
            }
            Integrator::VelocityVerlet => {
                if !self.forces_ready {
                    self.compute_forces()?;
                }
                self.kick(0.5)?;
                self.drift(dt)?;
                self.compute_forces()?;
                self.kick(0.5)?;
            }
        }
        self.check_domain()
    }

    /// Advance `k` steps. The same numbers as `k` calls of [`Simulation::step`]; the kicks that close
    /// each step and the drift of the next share one sweep over the particles, so use this when nothing
    /// is observed between the steps.
    pub fn advance(&mut self, k: u64) -> Result<(), PhysicsError> {
        let Some(before) = self.profile.as_ref().map(Profile::forces) else { return self.advance_steps(k) };
        let t = Instant::now();
        let result = self.advance_steps(k);
        let all = t.elapsed().as_secs_f64();
        if let Some(p) = self.profile.as_mut() {
            // What is not the force evaluation is the integration.
            p.integration += (all - (p.forces() - before)).max(0.0);
        }
        result
    }

    fn advance_steps(&mut self, k: u64) -> Result<(), PhysicsError> {
        if k <= 1 {
            for _ in 0..k {
                self.step()?;
            }
            return Ok(());
        }
        let g = self.world.gravity;
        let dt = self.dt;
        // The first step up to its forces; the kicks that close each step then share one sweep with the
        // drift of the next (symplectic Euler: its kick; velocity Verlet: its closing half kick and the
        // next step's opening one).
        let (kicks, h) = match self.integrator {
            Integrator::SymplecticEuler => (1, dt),
            Integrator::VelocityVerlet => {
                if !self.forces_ready {
                    self.compute_forces()?;
                }
                self.kick(0.5)?;
                (2, dt * 0.5)
            }
        };
        self.drift(dt)?;
        self.compute_forces()?;
        for _ in 1..k {
            self.check_domain()?;
            let limit2 = self.list.rebuild_limit2();
            let (bad_v, report) = kick_drift(&mut self.world.particles, g, dt, kicks, h, self.list.reference(), limit2);
            pin_fixed(&mut self.world.particles, &self.fixed, dt);
            self.check_finite(bad_v, "velocity")?;
            self.step += 1;
            self.moved_far |= report.moved_far;
            self.check_finite(report.non_finite, "position")?;
            self.compute_forces()?;
        }
        self.kick(if kicks == 2 { 0.5 } else { 1.0 })?;
        self.check_domain()
    }

    /// A kick of `fraction` × Δt from the current forces, the fixed particles put back on their
    /// velocities, and the check that every velocity is finite.
    fn kick(&mut self, fraction: f64) -> Result<(), PhysicsError> {
        let bad = kick(&mut self.world.particles, self.world.gravity, self.dt, fraction);
        pin_fixed(&mut self.world.particles, &self.fixed, 0.0);
        self.check_finite(bad, "velocity")
    }

    fn drift(&mut self, dt: f64) -> Result<(), PhysicsError> {
        let limit2 = self.list.rebuild_limit2();
        let report = drift(&mut self.world.particles, dt, self.list.reference(), limit2);
        self.step += 1;
        self.moved_far |= report.moved_far;
        self.check_finite(report.non_finite, "position")
    }

    /// The failure of particle index `particle` (reported by its id; an index past the end is the
    /// particle about to be made).
    fn fail(&self, particle: usize, cause: String) -> PhysicsError {
        let id = self.world.particles.id.get(particle).copied().unwrap_or(self.next_id);
        PhysicsError { step: self.step, time: self.time(), particle: id as usize, cause }
    }

    fn check_finite(&self, bad: Option<usize>, what: &str) -> Result<(), PhysicsError> {
        match bad {
            None => Ok(()),
            Some(i) => Err(self.fail(i, format!("its {what} is not a finite number (NaN or infinite)"))),
        }
    }

    fn check_domain(&self) -> Result<(), PhysicsError> {
        let Some((lo, hi)) = self.domain else { return Ok(()) };
        // Along a periodic axis a particle may stray out until the next list build brings it back.
        let open = match self.list.periodic {
            Some((_, _, axes)) => glam::BVec3::new(!axes[0], !axes[1], !axes[2]),
            None => glam::BVec3::TRUE,
        };
        let outside = |x: &V3| ((x.cmplt(lo) | x.cmpgt(hi)) & open).any();
        let pos = &self.world.particles.position;
        let bad =
            if parallel(pos.len()) { pos.par_iter().position_first(outside) } else { pos.iter().position(outside) };
        match bad {
            None => Ok(()),
            Some(i) => Err(self.fail(
                i,
                format!(
                    "particle lost: it left the domain box {:?}..{:?} at {:?}",
                    lo.to_array(),
                    hi.to_array(),
                    pos[i].to_array()
                ),
            )),
        }
    }

    /// The next step after `step` at which a pour inserts or an outlet removes (u64::MAX: none).
    pub fn next_event(&self, step: u64) -> u64 {
        let mut next = u64::MAX;
        if !self.pours.is_empty() {
            next = crate::run::next_multiple(step, POUR_EVERY);
        }
        for o in &self.outlets {
            next = next.min(crate::run::next_multiple(step, o.every));
        }
        next
    }

    /// Insert what the pours owe by now and remove what the outlets hold (call at [`Simulation::next_event`]
    /// steps and at the last step). A pour whose region is too full stops the run.
    pub fn handle_events(&mut self) -> Result<(), PhysicsError> {
        let t = self.time();
        let step = self.step;
        if self.outlets.iter().any(|o| step.is_multiple_of(o.every)) {
            let p = &self.world.particles;
            let mut remove = vec![false; p.len()];
            let mut any = false;
            for (k, o) in self.outlets.iter().enumerate() {
                if !step.is_multiple_of(o.every) {
                    continue;
                }
                for (i, gone) in remove.iter_mut().enumerate() {
                    if !*gone && p.inv_mass[i] > 0.0 && o.region.holds(p.position[i], 0.0) {
                        *gone = true;
                        any = true;
                        self.removed[k].0 += 1;
                        self.removed[k].1 += p.mass[i];
                    }
                }
            }
            if any {
                self.remove_particles(&remove);
            }
        }
        if !self.pours.is_empty() {
            let p = &self.world.particles;
            let r_old = p.radius.iter().cloned().fold(0.0, f64::max);
            let new = pour_due(&mut self.pours, t, &p.position, &p.radius, r_old, &self.world.walls)
                .map_err(|cause| self.fail(p.len(), cause))?;
            self.add_particles(&new);
        }
        Ok(())
    }

    /// Particles inserted by all pours so far.
    pub fn inserted(&self) -> u64 {
        self.pours.iter().map(|p| p.inserted).sum()
    }

    /// Remove the particles with `remove[i]` (their contacts are simply dropped); the others keep their
    /// order, ids and contact history.
    pub fn remove_particles(&mut self, remove: &[bool]) {
        let n = self.world.particles.len();
        if !remove.iter().any(|&r| r) {
            return;
        }
        let mut map = vec![u32::MAX; n];
        let mut k = 0u32;
        for i in 0..n {
            if !remove[i] {
                map[i] = k;
                k += 1;
            }
        }
        let keep: Vec<bool> = remove.iter().map(|&r| !r).collect();
        self.world.particles.retain(&keep);
        self.list.renumber(&map, 0);
        self.slots.renumber(&map, 0);
        self.old_slots = WallSlots::default();
        use crate::world::retain_where;
        retain_where(&mut self.contacts_before, &keep);
        // The last evaluation's wall contacts of those left, as `stats` reads them until the next.
        retain_where(&mut self.wall_touch, &keep);
        retain_where(&mut self.wall_overlap, &keep);
        // Removal keeps the order: the id order of those left is the old one without the removed.
        self.order.retain(|&i| map[i as usize] != u32::MAX);
        self.order.iter_mut().for_each(|i| *i = map[*i as usize]);
        self.fixed.retain(|&(i, _)| map[i as usize] != u32::MAX);
        for f in self.fixed.iter_mut() {
            f.0 = map[f.0 as usize];
        }
        self.resize_rows();
    }

    /// Add free particles (radius m, material, position m, velocity m/s) after the others; they get the
    /// next ids.
    pub fn add_particles(&mut self, new: &[(f64, u32, V3, V3)]) {
        if new.is_empty() {
            return;
        }
        let n = self.world.particles.len();
        let map: Vec<u32> = (0..n as u32).collect();
        for &(r, m, x, v) in new {
            let density = self.world.density[m as usize];
            self.world.particles.push(self.next_id, r, m, density, x, v);
            self.next_id += 1;
        }
        self.list.renumber(&map, new.len());
        self.slots.renumber(&map, new.len());
        self.old_slots = WallSlots::default();
        self.contacts_before.resize(n + new.len(), 0);
        // The new ids are the largest: they follow in the id order.
        if !self.order.is_empty() {
            self.order.extend(n as u32..(n + new.len()) as u32);
        }
        self.resize_rows();
    }

    /// Reorder the particles along the cell grid (cells of the list's size; [`crate::neighbour::reorder`])
    /// just before a list build, and return the permutation (new → old) through which that build
    /// finds the pairs' and walls' history; `None` when the order stays. Only round-off changes (the
    /// sums run in another order).
    fn reorder(&mut self) -> Option<Vec<u32>> {
        use crate::neighbour::reorder::{cell_permutation, inverse, permute};
        let p = &self.world.particles;
        let n = p.len();
        let rmax = p.radius.iter().cloned().fold(0.0, f64::max);
        let perm = cell_permutation(&p.position, 2.0 * rmax + self.list.skin, parallel(n));
        if perm.iter().enumerate().all(|(k, &o)| k == o as usize) {
            return None;
        }
        let mut done = vec![false; n];
        self.world.particles.permute(&perm, &mut done);
        permute(&mut self.contacts_before, &perm, &mut done);
        permute(&mut self.wall_touch, &perm, &mut done);
        permute(&mut self.wall_overlap, &perm, &mut done);
        drop(done);
        let inv = inverse(&perm);
        for f in self.fixed.iter_mut() {
            f.0 = inv[f.0 as usize];
        }
        // Index of the k-th id: inv of the old one (the identity while in id order).
        if self.order.is_empty() {
            self.order = inv;
        } else {
            self.order.iter_mut().for_each(|i| *i = inv[*i as usize]);
        }
        if self.order.iter().enumerate().all(|(k, &i)| k == i as usize) {
            self.order = Vec::new();
        }
        Some(perm)
    }

    /// The particles' indices in id order (empty while they are held in id order): what the
    /// outputs write in.
    pub fn id_order(&self) -> &[u32] {
        &self.order
    }

    /// Per-particle work arrays at the current count; the next evaluation rebuilds the lists.
    fn resize_rows(&mut self) {
        let n = self.world.particles.len();
        self.carry_force.resize(n, V3::ZERO);
        self.carry_torque.resize(n, V3::ZERO);
        self.carry_count.resize(n, 0);
        self.wall_touch.resize(n, 0);
        self.wall_overlap.resize(n, 0.0);
        self.moved_far = true;
    }

    /// Whether a finite wall has moved farther than half the skin since the last list build (then the
    /// walls near each particle must be found again). Moving planes are near every particle.
    fn walls_moved_far(&self) -> bool {
        if self.wall_built.len() != self.wall_now.len() {
            return false;
        }
        let half = 0.5 * self.list.skin;
        self.world.walls.iter().zip(&self.wall_now).zip(&self.wall_built).any(|((w, now), built)| {
            now.moves && now.plane.is_none() && displacement_bound(w, built, &now.pose.pose) > half
        })
    }

    /// Force (N) and torque (N·m, about each wall's `torque_point`) the particles put on each wall at the
    /// last force evaluation, in the order of the scene's walls.
    pub fn wall_loads(&self) -> Vec<[V3; 2]> {
        self.slots.wall_loads(self.world.walls.len())
    }

    /// Evaluate all contact forces and torques at the current state into `particles.force/torque`.
    pub fn compute_forces(&mut self) -> Result<(), PhysicsError> {
        let time = self.time();
        self.wall_now.clear();
        self.wall_now.extend(self.world.walls.iter().map(|w| WallNow::of(w, time)));
        let walls_moved_far = self.walls_moved_far();
        let on = self.profile.is_some();
        let t_build = tick(on);
        if self.moved_far || walls_moved_far || self.list.reference().len() != self.world.particles.len() {
            self.moved_far = false;
            if let Some((lo, len, axes)) = self.list.periodic {
                // Back into the box along the periodic axes (between builds a particle may stray out by
                // less than half the skin; the image codes of its pairs stay right until the next build).
                for x in self.world.particles.position.iter_mut() {
                    for k in 0..3 {
                        if axes[k] {
                            let u = (x[k] - lo[k]).rem_euclid(len[k]);
                            x[k] = lo[k] + if u < len[k] { u } else { 0.0 };
                        }
                    }
                }
            }
            let renamed = if self.sort_every > 0
                && self.world.particles.len() >= SORT_MIN
                && self.list.builds.is_multiple_of(self.sort_every)
            {
                self.reorder()
            } else {
                None
            };
            let renamed = renamed.as_deref().unwrap_or(&[]);
            let p = &self.world.particles;
            // The pair torques are written afresh by the next pair pass: their buffer takes the new
            // springs (and gets the old springs' buffer back), so no spare spring array is kept.
            self.list.build_renumbered(&p.position, &p.radius, &mut self.pair_torque_j, renamed);
            std::mem::swap(&mut self.slots, &mut self.old_slots);
            self.slots.build(
                &self.world.walls,
                &self.wall_now,
                &p.position,
                &p.radius,
                self.list.skin,
                self.law.needs_aux(),
            );
            self.slots.take_history(&self.old_slots, renamed);
            self.wall_built.clear();
            self.wall_built.extend(self.wall_now.iter().map(|w| w.pose.pose));
            let m = self.list.len();
            // Their values now belong to other pairs (the torques' buffer held the old springs): the pass
            // after a build writes every one that is read (those of the pairs in contact), so a buffer
            // that must grow is replaced, not copied. The pairs' forces and torques are sized below,
            // for the passes that keep them.
            self.pair_force.clear();
            self.pair_torque_j.clear();
            // Slots now hold other pairs: NaN reads as "was in contact", so the pair pass clears the
            // history of every slot that is apart at this first pass after the build.
            self.pair_overlap.clear();
            crate::neighbour::fit(&mut self.pair_overlap, m, f64::NAN);
        }
        let t_pairs = tick(on);
        let p = &self.world.particles;
        let dt = self.dt;
        let law = self.law;
        let table = &self.world.table;
        let max_overlap = self.max_overlap;
        let failed_pair = AtomicUsize::new(usize::MAX);
        let n = p.len();
        // Both passes read the same state; the particle arrays they write are other fields.
        macro_rules! force_state {
            ($p:expr) => {
                ForceState {
                    pos: &$p.position,
                    vel: &$p.velocity,
                    omg: &$p.angular_velocity,
                    rad: &$p.radius,
                    inv_mass: &$p.inv_mass,
                    inv_inertia: &$p.inv_inertia,
                    mat: &$p.material,
                    table,
                    dt,
                    law,
                    max_overlap,
                    parallel: parallel(n),
                }
            };
        }

        // Last step's counts move aside (no copy): they are the rolling limit's shares, and the passes
        // write every particle's new count.
        std::mem::swap(&mut self.contacts_before, &mut self.world.particles.n_contacts);
        let failed_wall = AtomicUsize::new(usize::MAX);
        // Runs take the one pass over the list (on several threads by blocks, which keep the pairs'
        // torques for their deferred particles); a profiled run takes the two passes, which can be timed
        // apart and give the same numbers.
        let serial = !parallel(n);
        let keep_torques = !serial || on;
        let m = self.list.len();
        if keep_torques {
            crate::neighbour::fit(&mut self.pair_torque_i, m, V3::ZERO);
            crate::neighbour::fit(&mut self.pair_torque_j, m, V3::ZERO);
        }
        // One thread keeps the pairs' forces only for the contact network's frames.
        let keep_force = keep_torques || self.keep_pair_forces;
        if keep_force {
            crate::neighbour::fit(&mut self.pair_force, m, V3::ZERO);
        } else {
            self.pair_force.clear();
        }
        let p = &mut self.world.particles;
        let state = force_state!(p);
        let ctx = PairCtx {
            s: &state,
            contacts: &self.contacts_before,
            start: &self.list.start,
            second: &self.list.second,
            shift: &self.list.shift,
            shifts: &self.list.shifts,
            failed: &failed_pair,
        };
        let pairs = PairOut {
            spring: &mut self.list.spring,
            aux: &mut self.list.aux,
            force: if keep_force { &mut self.pair_force } else { &mut [] },
            overlap: &mut self.pair_overlap,
            torque_i: if keep_torques { &mut self.pair_torque_i } else { &mut [] },
            torque_j: if keep_torques { &mut self.pair_torque_j } else { &mut [] },
        };
        // What the per-particle sums write (the one pass, then the deferred particles' pass).
        macro_rules! gather_out {
            () => {
                GatherOut {
                    force: &mut p.force,
                    torque: &mut p.torque,
                    count: &mut p.n_contacts,
                    slots: SlotsMut {
                        normal: &mut self.slots.normal,
                        spring: &mut self.slots.spring,
                        aux: &mut self.slots.aux,
                        load: &mut self.slots.load,
                    },
                    wall_touch: &mut self.wall_touch,
                    wall_overlap: &mut self.wall_overlap,
                }
            };
        }
        let out = gather_out!();
        macro_rules! gather_ctx {
            ($pf:expr, $ti:expr, $tj:expr, $ov:expr) => {
                GatherCtx {
                    s: &state,
                    contacts_before: &self.contacts_before,
                    start: &self.list.start,
                    col_start: &self.list.col_start,
                    col_pair: &self.list.col_pair,
                    pair_force: $pf,
                    pair_torque_i: $ti,
                    pair_torque_j: $tj,
                    pair_overlap: $ov,
                    walls: &self.world.walls,
                    wall_now: &self.wall_now,
                    wall_material: &self.world.wall_material,
                    wall_start: &self.slots.start,
                    wall_near: &self.slots.wall,
                    wall_slot: &self.slots.slot,
                    failed: &failed_wall,
                }
            };
        }
        let t_walls = if on {
            // Pair pass: every pair of the Verlet list, independently, by blocks of rows; then the gather
            // pass: per particle, its pairs summed in the one pass's order, then its walls.
            pair_pass(&ctx, 0, n, pairs);
            let t_walls = tick(on);
            let g = gather_ctx!(&self.pair_force, &self.pair_torque_i, &self.pair_torque_j, &self.pair_overlap);
            gather_pass(&g, 0, n, out);
            t_walls
        } else {
            // One pass: each particle's row, its reactions carried to its partners, then its walls; on
            // several threads by blocks, then the particles the blocks deferred.
            let carry =
                Carry { force: &mut self.carry_force, torque: &mut self.carry_torque, count: &mut self.carry_count };
            let threads = if serial { 1 } else { rayon::current_num_threads() };
            balance(
                &mut self.bounds,
                &mut self.bounds_before,
                &mut self.block_time,
                &mut self.block_evaluations,
                &self.list.start,
                n,
                threads,
            );
            let bounds = &self.bounds;
            let block_time = &mut self.block_time;
            // Every block writes its particles' flags before it reads them: only the length is set here.
            self.deferred.resize(if serial { 0 } else { n }, false);
            {
                let g = gather_ctx!(&[], &[], &[], &[]);
                one_pass(&ctx, &g, bounds, pairs, carry, out, &mut self.deferred, block_time);
            }
            if !serial {
                let out = gather_out!();
                let g = gather_ctx!(&self.pair_force, &self.pair_torque_i, &self.pair_torque_j, &self.pair_overlap);
                deferred_pass(&g, bounds, out, &self.deferred);
            }
            None
        };
        if self.step == 0 && !self.forces_ready {
            // The evaluation at step 0 (for the first frame, and velocity Verlet's first half kick) sets
            // up forces without advancing the history, as LIGGGHTS's setup does: otherwise a contact
            // present at the start would count its first Δt of sliding twice.
            self.list.spring.iter_mut().for_each(|s| *s = V3::ZERO);
            self.slots.spring.iter_mut().for_each(|s| *s = V3::ZERO);
            self.list.aux.iter_mut().chain(self.slots.aux.iter_mut()).for_each(|a| a.rolling = V3::ZERO);
        }
        self.forces_ready = true;
        if let (Some(prof), Some(t0), Some(t1), Some(t2)) = (self.profile.as_mut(), t_build, t_pairs, t_walls) {
            let t3 = Instant::now();
            prof.neighbour += (t1 - t0).as_secs_f64();
            prof.pairs += (t2 - t1).as_secs_f64();
            prof.walls += (t3 - t2).as_secs_f64();
            prof.evaluations += 1;
        }

        let k = failed_pair.into_inner();
        if k != usize::MAX {
            let (i, j) = (self.list.first_of(k), self.list.second[k] as usize);
            let r = self.world.particles.radius[i].min(self.world.particles.radius[j]);
            return Err(self.fail(
                i,
                format!(
                    "exploding overlap with particle {}: {:.3e} m = {} % of the smaller radius (limit {:.0} %); \
                     the time step is too large or the stiffness too low for these speeds",
                    self.world.particles.id[j],
                    self.pair_overlap[k],
                    percent(100.0 * self.pair_overlap[k] / r),
                    100.0 * self.max_overlap
                ),
            ));
        }
        let iw = failed_wall.into_inner();
        if iw != usize::MAX {
            let nw = self.world.walls.len().max(1);
            let (i, w) = (iw / nw, iw % nw);
            let r = self.world.particles.radius[i];
            return Err(self.fail(
                i,
                format!(
                    "exploding overlap with wall `{}`: {:.3e} m = {} % of its radius (limit {:.0} %); \
                     it is going through the wall: the time step is too large or the stiffness too low",
                    self.world.walls[w].name,
                    self.wall_overlap[i],
                    percent(100.0 * self.wall_overlap[i] / r),
                    100.0 * self.max_overlap
                ),
            ));
        }
        Ok(())
    }

    /// Statistics of the current state; sums over fixed chunks, so independent of the thread count.
    pub fn stats(&self) -> Stats {
        let p = &self.world.particles;
        let g = self.world.gravity;
        let n = p.len();
        let part = |c: usize| {
            let range = c * SUM_CHUNK..((c + 1) * SUM_CHUNK).min(n);
            let mut s = Stats::default();
            for i in range {
                let v = p.velocity[i].length();
                let w = p.angular_velocity[i].length();
                s.kinetic_translational += 0.5 * p.mass[i] * v * v;
                s.kinetic_rotational += 0.5 * p.inertia[i] * w * w;
                s.potential_gravity -= p.mass[i] * g.dot(p.position[i]);
                s.mean_speed += v;
                s.max_speed = s.max_speed.max(v);
                s.mean_angular_speed += w;
                s.max_angular_speed = s.max_angular_speed.max(w);
                s.wall_contacts += self.wall_touch[i] as u64;
                s.max_overlap = s.max_overlap.max(self.wall_overlap[i]);
            }
            s
        };
        let chunks = n.div_ceil(SUM_CHUNK);
        let parts: Vec<Stats> =
            if parallel(n) { (0..chunks).into_par_iter().map(part).collect() } else { (0..chunks).map(part).collect() };
        let mut s = Stats::default();
        for q in &parts {
            s.kinetic_translational += q.kinetic_translational;
            s.kinetic_rotational += q.kinetic_rotational;
            s.potential_gravity += q.potential_gravity;
            s.mean_speed += q.mean_speed;
            s.max_speed = s.max_speed.max(q.max_speed);
            s.mean_angular_speed += q.mean_angular_speed;
            s.max_angular_speed = s.max_angular_speed.max(q.max_angular_speed);
            s.wall_contacts += q.wall_contacts;
            s.max_overlap = s.max_overlap.max(q.max_overlap);
        }
        if n > 0 {
            s.mean_speed /= n as f64;
            s.mean_angular_speed /= n as f64;
        }
        for &ov in &self.pair_overlap {
            if ov != 0.0 {
                s.contacts += 1;
                s.max_overlap = s.max_overlap.max(ov);
            }
        }
        s
    }

    /// The particle state as a frame writer reads it, borrowed ([`crate::output::vtp::ParticlesView`]:
    /// the same file as the [`Frame`] of [`Simulation::fill_frame`], without the copy).
    pub fn particles_view(&self) -> crate::output::vtp::ParticlesView<'_> {
        let p = &self.world.particles;
        crate::output::vtp::ParticlesView {
            step: self.step,
            time: self.time(),
            id: &p.id,
            radius: &p.radius,
            position: &p.position,
            velocity: &p.velocity,
            angular_velocity: &p.angular_velocity,
            orientation: &p.orientation,
            force: &p.force,
            n_contacts: &p.n_contacts,
            material: &p.material,
            order: &self.order,
        }
    }

    /// Copy the current state into `frame` (reusing its buffers).
    pub fn fill_frame(&self, frame: &mut Frame) {
        let p = &self.world.particles;
        let n = p.len();
        // In id order: index at(k) holds the k-th particle of the frame.
        let order = &self.order;
        let at = |k: usize| crate::output::held_at(order, k);
        let copy = |dst: &mut Vec<[f64; 3]>, src: &[V3]| {
            dst.clear();
            dst.extend((0..n).map(|k| src[at(k)].to_array()));
        };
        frame.step = self.step;
        frame.time = self.time();
        frame.id.clear();
        frame.id.extend((0..n).map(|k| p.id[at(k)]));
        frame.radius.clear();
        frame.radius.extend((0..n).map(|k| p.radius[at(k)]));
        copy(&mut frame.position, &p.position);
        copy(&mut frame.velocity, &p.velocity);
        copy(&mut frame.angular_velocity, &p.angular_velocity);
        frame.orientation.clear();
        frame.orientation.extend((0..n).map(|k| quat_to_wxyz(p.orientation[at(k)])));
        copy(&mut frame.force, &p.force);
        frame.n_contacts.clear();
        frame.n_contacts.extend((0..n).map(|k| p.n_contacts[at(k)]));
        frame.material.clear();
        frame.material.extend((0..n).map(|k| p.material[at(k)]));
    }
}

impl Simulation {
    /// Copy the contact network of the last force evaluation into `out` (reusing its buffers):
    /// every touching particle pair in list order, with its normal and tangential force, overlap
    /// and whether it slides (tangential force within 10⁻⁶ of μ·|F_n|, physics.md "Coulomb
    /// limit"). Particle–wall contacts are not part of the network.
    pub fn fill_contacts(&self, out: &mut ContactFrame) {
        out.clear();
        out.step = self.step;
        out.time = self.time();
        if let Some(g) = &self.gathered_contacts {
            out.extend(g);
            return;
        }
        self.contacts_of(|_| true, out);
    }

    /// Append to `out` the touching pairs whose first particle `first(i)` takes, in list order.
    pub(crate) fn contacts_of(&self, first: impl Fn(usize) -> bool, out: &mut ContactFrame) {
        let p = &self.world.particles;
        let l = &self.list;
        let m = self.pair_overlap.len().min(l.len());
        for (k, (i, j)) in l.pairs().take(m).enumerate() {
            let ov = self.pair_overlap[k];
            if ov == 0.0 || !first(i) {
                continue;
            }
            let (xi, mut xj) = (p.position[i], p.position[j]);
            if let Some(&c) = l.shift.get(k) {
                xj += l.shifts[c as usize];
            }
            let f = self.pair_force.get(k).copied().unwrap_or(V3::ZERO);
            let n = (xi - xj).normalize_or_zero();
            let fn_ = f.dot(n);
            let ft = (f - fn_ * n).length();
            let mu = self.world.table.get(p.material[i], p.material[j]).sliding_friction;
            let limit = mu * fn_.abs();
            out.ids.push([p.id[i], p.id[j]]);
            out.ends.push([xi.to_array(), xj.to_array()]);
            out.normal_force.push(fn_);
            out.tangential_force.push(ft);
            out.force.push(f.to_array());
            out.overlap.push(ov);
            out.sliding.push(u32::from(ft > 0.0 && ft >= limit * (1.0 - 1e-6)));
        }
    }
}

/// What both force passes read: particle state and the contact law.
struct ForceState<'a> {
    pos: &'a [V3],
    vel: &'a [V3],
    omg: &'a [V3],
    rad: &'a [f64],
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    mat: &'a [u32],
    table: &'a crate::world::PairTable,
    dt: f64,
    law: ContactLaw,
    max_overlap: f64,
    parallel: bool,
}

impl ForceState<'_> {
    /// 1/(I + m r²) of particle i, 1/(kg·m²): its part of EPSD's rolling inertia (I = 2/5 m r²).
    #[inline(always)]
    fn inv_rolling_inertia(&self, i: usize) -> f64 {
        self.inv_mass[i] / (1.4 * self.rad[i] * self.rad[i])
    }
}

/// What the pair pass reads besides the state: last step's contact counts and the list.
struct PairCtx<'a> {
    s: &'a ForceState<'a>,
    contacts: &'a [u32],
    start: &'a [u32],
    second: &'a [u32],
    /// Per pair, the image of j that is near (empty unless periodic) and the 27 image offsets, m.
    shift: &'a [u8],
    shifts: &'a [V3; 27],
    failed: &'a AtomicUsize,
}

/// What the pair pass writes, for the pairs of a block of rows.
struct PairOut<'a> {
    spring: &'a mut [V3],
    /// Empty unless the law keeps extra history.
    aux: &'a mut [Aux],
    /// Empty when not kept (see [`Simulation::keep_pair_forces`]).
    force: &'a mut [V3],
    overlap: &'a mut [f64],
    /// Torques on i and on j of each touching pair, for the gather (empty in the serial pass, which
    /// adds them up as it goes).
    torque_i: &'a mut [V3],
    torque_j: &'a mut [V3],
}

/// The extra history of slot `k` when the law keeps it (a constant `None` for the plain linear law).
#[inline(always)]
fn aux_slot(law: ContactLaw, aux: &mut [Aux], k: usize) -> Option<&mut Aux> {
    if law.needs_aux() {
        aux.get_mut(k)
    } else {
        None
    }
}

/// Split an optional per-slot array (empty when not kept) at slot `k`.
fn split_opt<T>(a: &mut [T], k: usize) -> (&mut [T], &mut [T]) {
    if a.is_empty() {
        a.split_at_mut(0)
    } else {
        a.split_at_mut(k)
    }
}

impl<'a> PairOut<'a> {
    /// Split at pair slot `k` (relative to the block).
    fn split_at(self, k: usize) -> (PairOut<'a>, PairOut<'a>) {
        let (s0, s1) = self.spring.split_at_mut(k);
        let (a0, a1) = split_opt(self.aux, k);
        let (f0, f1) = split_opt(self.force, k);
        let (o0, o1) = self.overlap.split_at_mut(k);
        let (i0, i1) = split_opt(self.torque_i, k);
        let (j0, j1) = split_opt(self.torque_j, k);
        (
            PairOut { spring: s0, aux: a0, force: f0, overlap: o0, torque_i: i0, torque_j: j0 },
            PairOut { spring: s1, aux: a1, force: f1, overlap: o1, torque_i: i1, torque_j: j1 },
        )
    }
}

/// Rows per block below which the pair pass runs serially.
const PAIR_BLOCK_ROWS: usize = 1024;

/// Pairs of rows `i0..i1`, whose slots are `out` (slot 0 = pair `start[i0]`); halves run in parallel. The
/// two-pass path (taken when profiling), with [`gather_pass`]; runs take [`one_pass`].
fn pair_pass(c: &PairCtx, i0: usize, i1: usize, out: PairOut) {
    if c.s.parallel && i1 - i0 > PAIR_BLOCK_ROWS {
        let mid = (i0 + i1) / 2;
        let (left, right) = out.split_at((c.start[mid] - c.start[i0]) as usize);
        rayon::join(|| pair_pass(c, i0, mid, left), || pair_pass(c, mid, i1, right));
        return;
    }
    // The linear family of laws (the tutorial's, LIGGGHTS's hooke/stiffness) gets its own copy of the loop
    // with its models known at compile time, so that their choices fold away and it runs as fast as a
    // hand-written linear law.
    // The same for a periodic box, whose pairs also carry an image offset.
    match (c.s.law.is_linear_family(), c.shift.is_empty()) {
        (true, true) => pair_rows::<false>(c, c.s.law.linear_family(), i0, i1, out),
        (false, true) => pair_rows::<false>(c, c.s.law, i0, i1, out),
        (_, false) => pair_rows::<true>(c, c.s.law, i0, i1, out),
    }
}

/// The loop of [`pair_pass`] over rows `i0..i1` with contact law `law` (`PERIODIC`: add each pair's image
/// offset): each touching pair's torques go to the gather.
#[inline(always)]
fn pair_rows<const PERIODIC: bool>(c: &PairCtx, law: ContactLaw, i0: usize, i1: usize, mut out: PairOut) {
    let base = c.start[i0] as usize;
    for i in i0..i1 {
        row_pairs::<PERIODIC, _>(c, law, i, base, &mut out, &mut StoreTorques);
    }
}

/// What a pass does with each touching pair's results (a trait rather than a closure, which LLVM may
/// leave out of line).
trait Touched {
    /// Pair slot `s` (of the block's `out`) with partner j: force on i (N), torques on i and j (N·m).
    fn touched(&mut self, s: usize, j: usize, f: V3, ti: V3, tj: V3, out: &mut PairOut);
}

/// The two-pass path: store both torques for the gather.
struct StoreTorques;

impl Touched for StoreTorques {
    #[inline(always)]
    fn touched(&mut self, s: usize, _: usize, _: V3, ti: V3, tj: V3, out: &mut PairOut) {
        out.torque_i[s] = ti;
        out.torque_j[s] = tj;
    }
}

/// The one pass over rows `r0..r1` at particle i: its own sums, and the reactions carried to its
/// partners (`BLOCKS`: stored instead for a partner beyond the block or deferred, and the row's own
/// torques stored when i is deferred, `keep_row`).
struct CarryOn<'a, 'b, const BLOCKS: bool> {
    f: V3,
    t: V3,
    count: u32,
    carry: &'b mut Carry<'a>,
    r0: usize,
    r1: usize,
    deferred: &'b [bool],
    keep_row: bool,
}

impl<const BLOCKS: bool> Touched for CarryOn<'_, '_, BLOCKS> {
    #[inline(always)]
    fn touched(&mut self, s: usize, j: usize, fi: V3, ti: V3, tj: V3, out: &mut PairOut) {
        if BLOCKS && (j >= self.r1 || self.deferred[j - self.r0]) {
            out.torque_j[s] = tj;
        } else {
            let q = j - self.r0;
            self.carry.force[q] -= fi;
            self.carry.torque[q] += tj;
            self.carry.count[q] += 1;
        }
        if BLOCKS && self.keep_row {
            out.torque_i[s] = ti;
        } else {
            self.f += fi;
            self.t += ti;
            self.count += 1;
        }
    }
}

/// Row i of the list (slot 0 of `out` = pair `base`): every pair's history, and for each touching one
/// its force on i (stored) and `sink.touched(slot, j, force on i, torque on i, torque on j, out)`, in
/// order.
#[inline(always)]
fn row_pairs<const PERIODIC: bool, T: Touched>(
    c: &PairCtx,
    law: ContactLaw,
    i: usize,
    base: usize,
    out: &mut PairOut,
    sink: &mut T,
) {
    let jkr = law.cohesion == CohesionModel::Jkr;
    let (xi, ri) = (c.s.pos[i], c.s.rad[i]);
    for k in c.start[i] as usize..c.start[i + 1] as usize {
        let j = c.second[k] as usize;
        let s = k - base;
        let mut d = c.s.pos[j] - xi;
        if PERIODIC {
            d += c.shifts[c.shift[k] as usize];
        }
        let cut = ri + c.s.rad[j];
        let dist2 = d.length_squared();
        // Apart, unless a bonded JKR contact still holds (it was in contact at the last evaluation).
        let apart = dist2 >= cut * cut
            && !(jkr && out.aux[s].bonded && {
                let r_eff = effective_radius(ri, c.s.rad[j]);
                jkr_holds(cut - dist2.sqrt(), r_eff, c.s.table.get(c.s.mat[i], c.s.mat[j]))
            });
        if apart {
            // Drop the contact's history (only the slots of a contact that just ended hold
            // anything, so most pairs write nothing; the force of a slot apart is never read).
            if out.overlap[s] != 0.0 {
                out.spring[s] = V3::ZERO;
                if let Some(a) = aux_slot(law, out.aux, s) {
                    *a = Aux::default();
                }
                out.overlap[s] = 0.0;
            }
            continue;
        }
        let (f, ti, tj) = touching_pair(
            c,
            law,
            i,
            j,
            k,
            d,
            dist2,
            (&mut out.spring[s], aux_slot(law, out.aux, s)),
            &mut out.overlap[s],
        );
        // Empty when one thread writes no contact network.
        if let Some(x) = out.force.get_mut(s) {
            *x = f;
        }
        sink.touched(s, j, f, ti, tj, out);
    }
}

/// One touching pair (i, j) at separation `d` = x_j − x_i (m), |d|² = `dist2`: contact law, history and
/// overlap; returns the force on i (N) and the torques on i and on j (N·m).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn touching_pair(
    c: &PairCtx,
    law: ContactLaw,
    i: usize,
    j: usize,
    k: usize,
    d: V3,
    dist2: f64,
    (spring, aux): (&mut V3, Option<&mut Aux>),
    ov: &mut f64,
) -> (V3, V3, V3) {
    let s = c.s;
    let (rad, omg) = (s.rad, s.omg);
    let cut = rad[i] + rad[j];
    let dist = dist2.sqrt();
    let n = if dist > 0.0 { d * (1.0 / dist) } else { V3::X };
    let overlap = cut - dist;
    if overlap > s.max_overlap * rad[i].min(rad[j]) {
        c.failed.fetch_min(k, Ordering::Relaxed);
    }
    // Arms to the middle of the overlap, a_i + a_j = |x_j − x_i| (physics.md, "Contact geometry").
    let (a_i, a_j) = (rad[i] - 0.5 * overlap, rad[j] - 0.5 * overlap);
    // The rolling torque of each contact may stop at most its share of the relative rotation (shared by
    // the contacts of the last step), so several contacts together never reverse it.
    let share = |i: usize| s.inv_inertia[i] * c.contacts[i].max(1) as f64;
    let m_eff = effective_from_inverse(s.inv_mass[i], s.inv_mass[j]);
    let v_r = s.vel[i] - s.vel[j] + (omg[i] * a_i + omg[j] * a_j).cross(n);
    let input = ContactInput {
        normal: n,
        overlap,
        relative_velocity: v_r,
        relative_angular_velocity: omg[i] - omg[j],
        effective_mass: m_eff,
        sqrt_effective_mass: m_eff.sqrt(),
        effective_radius: effective_radius(rad[i], rad[j]),
        // Only grains's CDT limit reads it (not LIGGGHTS's CDT, nor EPSD).
        inverse_inertia_share: if law.rolling == RollingModel::Cdt && !law.cdt_liggghts {
            share(i) + share(j)
        } else {
            0.0
        },
        rolling_inertia: if law.rolling == RollingModel::Epsd {
            effective_from_inverse(s.inv_rolling_inertia(i), s.inv_rolling_inertia(j))
        } else {
            0.0
        },
        radius_i: rad[i],
        radius_j: rad[j],
        params: s.table.get(s.mat[i], s.mat[j]),
    };
    let out = match aux {
        Some(a) => {
            a.bonded = true;
            resolve(&input, spring, Some(a), s.dt, law)
        }
        None => resolve(&input, spring, None, s.dt, law),
    };
    *ov = if overlap != 0.0 { overlap } else { f64::MIN_POSITIVE };
    // Torques a_i n × F_t on i and a_j n × F_t on j (j feels −F_t at the arm −a_j n).
    let n_ft = n.cross(out.tangential);
    (out.force, n_ft * a_i + out.rolling_torque, n_ft * a_j - out.rolling_torque)
}

/// What the gather pass reads besides the state: the pair results and the walls.
struct GatherCtx<'a> {
    s: &'a ForceState<'a>,
    contacts_before: &'a [u32],
    /// The list's row starts and its columns (see [`NeighbourList`]).
    start: &'a [u32],
    col_start: &'a [u32],
    col_pair: &'a [u32],
    pair_force: &'a [V3],
    pair_torque_i: &'a [V3],
    pair_torque_j: &'a [V3],
    pair_overlap: &'a [f64],
    walls: &'a [crate::scene::Wall],
    wall_now: &'a [WallNow],
    wall_material: &'a [u32],
    wall_start: &'a [u32],
    wall_near: &'a [u32],
    wall_slot: &'a [u32],
    failed: &'a AtomicUsize,
}

/// The wall slots a block of particles writes (see [`WallSlots`]).
struct SlotsMut<'a> {
    normal: &'a mut [V3],
    spring: &'a mut [V3],
    aux: &'a mut [Aux],
    load: &'a mut [[V3; 2]],
}

impl<'a> SlotsMut<'a> {
    fn split_at(self, k: usize) -> (SlotsMut<'a>, SlotsMut<'a>) {
        let (n0, n1) = self.normal.split_at_mut(k);
        let (s0, s1) = self.spring.split_at_mut(k);
        let (a0, a1) = split_opt(self.aux, k);
        let (l0, l1) = self.load.split_at_mut(k);
        (SlotsMut { normal: n0, spring: s0, aux: a0, load: l0 }, SlotsMut { normal: n1, spring: s1, aux: a1, load: l1 })
    }
}

/// What the gather pass writes, for a block of particles.
struct GatherOut<'a> {
    force: &'a mut [V3],
    torque: &'a mut [V3],
    count: &'a mut [u32],
    /// The wall slots of these particles (slot 0 = the block's first).
    slots: SlotsMut<'a>,
    wall_touch: &'a mut [u32],
    wall_overlap: &'a mut [f64],
}

impl<'a> GatherOut<'a> {
    /// Split at particle `i` of the block, whose first wall slot is `k` of the block's.
    fn split_at(self, i: usize, k: usize) -> (GatherOut<'a>, GatherOut<'a>) {
        let (f0, f1) = self.force.split_at_mut(i);
        let (t0, t1) = self.torque.split_at_mut(i);
        let (c0, c1) = self.count.split_at_mut(i);
        let (s0, s1) = self.slots.split_at(k);
        let (w0, w1) = self.wall_touch.split_at_mut(i);
        let (o0, o1) = self.wall_overlap.split_at_mut(i);
        (
            GatherOut { force: f0, torque: t0, count: c0, slots: s0, wall_touch: w0, wall_overlap: o0 },
            GatherOut { force: f1, torque: t1, count: c1, slots: s1, wall_touch: w1, wall_overlap: o1 },
        )
    }
}

/// First wall slot of particle `i`.
#[inline(always)]
fn first_slot(c: &GatherCtx, i: usize) -> usize {
    c.wall_slot[c.wall_start[i] as usize] as usize
}

/// Particles `i0..i1` (slot 0 of `out` = particle i0): sum each one's pairs in a fixed order (its column,
/// then its row: the order in which [`one_pass`] meets them), then resolve its wall contacts; halves run
/// in parallel.
fn gather_pass(c: &GatherCtx, i0: usize, i1: usize, out: GatherOut) {
    if c.s.parallel && i1 - i0 > PAIR_BLOCK_ROWS {
        let mid = (i0 + i1) / 2;
        let (left, right) = out.split_at(mid - i0, first_slot(c, mid) - first_slot(c, i0));
        rayon::join(|| gather_pass(c, i0, mid, left), || gather_pass(c, mid, i1, right));
        return;
    }
    if c.s.law.is_linear_family() {
        gather_rows(c, c.s.law.linear_family(), i0, i1, out);
    } else {
        gather_rows(c, c.s.law, i0, i1, out);
    }
}

thread_local! {
    /// Working memory of the finite walls' contact search, one per thread (no allocation per step).
    static WALL_SCRATCH: std::cell::RefCell<(Scratch, Vec<SurfaceContact>)> = Default::default();
}

/// The loop of [`gather_pass`] over particles `i0..i1` with contact law `law` (see [`pair_pass`]).
#[inline(always)]
fn gather_rows(c: &GatherCtx, law: ContactLaw, i0: usize, i1: usize, mut out: GatherOut) {
    let base = first_slot(c, i0);
    for i in i0..i1 {
        gather_one(c, law, i, i - i0, base, &mut out);
    }
}

/// Particle i of a gather (slot `slot` of `out`, whose wall slots start at `base`): its column, then its
/// row, from the stored pair results, then its walls.
#[inline(always)]
fn gather_one(c: &GatherCtx, law: ContactLaw, i: usize, slot: usize, base: usize, out: &mut GatherOut) {
    let (pf, pov) = (c.pair_force, c.pair_overlap);
    let mut f = V3::ZERO;
    let mut t = V3::ZERO;
    let mut count = 0u32;
    for &k in &c.col_pair[c.col_start[i] as usize..c.col_start[i + 1] as usize] {
        let k = k as usize;
        if pov[k] != 0.0 {
            f -= pf[k];
            t += c.pair_torque_j[k];
            count += 1;
        }
    }
    for k in c.start[i] as usize..c.start[i + 1] as usize {
        if pov[k] != 0.0 {
            f += pf[k];
            t += c.pair_torque_i[k];
            count += 1;
        }
    }
    finish_particle(c, law, i, slot, base, WallAcc { force: f, torque: t, count, touching: 0, deepest: 0.0 }, out);
}

/// Particle i (slot `slot` of `out`, whose wall slots start at `base`), its pairs summed in `acc`: its wall
/// contacts, then its force, torque and counts stored.
#[inline(always)]
fn finish_particle(
    c: &GatherCtx,
    law: ContactLaw,
    i: usize,
    slot: usize,
    base: usize,
    mut acc: WallAcc,
    out: &mut GatherOut,
) {
    for e in c.wall_start[i] as usize..c.wall_start[i + 1] as usize {
        let w = c.wall_near[e] as usize;
        let (s0, s1) = (c.wall_slot[e] as usize - base, c.wall_slot[e + 1] as usize - base);
        wall_entry(c, law, i, w, s0..s1, &mut out.slots, &mut acc);
    }
    out.force[slot] = acc.force;
    out.torque[slot] = acc.torque;
    out.count[slot] = acc.count;
    out.wall_touch[slot] = acc.touching;
    out.wall_overlap[slot] = acc.deepest;
}

/// The sums the serial pass carries to particles not yet reached: per particle j, the force, torque and
/// contact count of the pairs in which it is second, added as the rows before it are done. All zero
/// between passes: each particle's are read and cleared when the pass reaches it.
struct Carry<'a> {
    force: &'a mut [V3],
    torque: &'a mut [V3],
    count: &'a mut [u32],
}

impl<'a> Carry<'a> {
    /// Split at particle `i` of the block.
    fn split_at(self, i: usize) -> (Carry<'a>, Carry<'a>) {
        let (f0, f1) = self.force.split_at_mut(i);
        let (t0, t1) = self.torque.split_at_mut(i);
        let (c0, c1) = self.count.split_at_mut(i);
        (Carry { force: f0, torque: t0, count: c0 }, Carry { force: f1, torque: t1, count: c1 })
    }
}

/// The one-pass path: every particle in order, its row's pairs (each one's reaction carried to its
/// partner) then its walls; the same sums, in the same order, as [`pair_pass`] then [`gather_pass`],
/// without storing the pairs' torques or reading the list's columns.
///
/// On several threads the rows are cut into one block per thread at `bounds` (row indices, first 0,
/// last n), and each thread makes this pass over its block. A particle that is second in a pair of an
/// earlier block cannot be summed in order there: it is deferred (`deferred`, per particle), the pairs it
/// is part of store their results, and [`deferred_pass`] sums it afterwards, column then row, as the
/// serial pass would have. So the numbers do not depend on the number of threads.
#[allow(clippy::too_many_arguments)]
fn one_pass(
    c: &PairCtx,
    g: &GatherCtx,
    bounds: &[usize],
    pairs: PairOut,
    carry: Carry,
    out: GatherOut,
    deferred: &mut [bool],
    time: &mut [f64],
) {
    if bounds.len() > 2 {
        let mid = bounds.len() / 2;
        let (r0, rm) = (bounds[0], bounds[mid]);
        let (p0, p1) = pairs.split_at((c.start[rm] - c.start[r0]) as usize);
        let (c0, c1) = carry.split_at(rm - r0);
        let (o0, o1) = out.split_at(rm - r0, first_slot(g, rm) - first_slot(g, r0));
        let (d0, d1) = deferred.split_at_mut(rm - r0);
        let (t0, t1) = time.split_at_mut(mid);
        rayon::join(
            || one_pass(c, g, &bounds[..=mid], p0, c0, o0, d0, t0),
            || one_pass(c, g, &bounds[mid..], p1, c1, o1, d1, t1),
        );
        return;
    }
    // Each block's time steers the next cut (see [`balance`]); one thread needs no clock.
    let clock = (!deferred.is_empty()).then(Instant::now);
    let _timed = Timed(clock, time);
    let law = c.s.law;
    let blocks = !deferred.is_empty();
    macro_rules! go {
        ($periodic:literal, $blocks:literal, $law:expr) => {
            block_rows::<$periodic, $blocks>(c, g, $law, bounds[0], bounds[1], pairs, carry, out, deferred)
        };
    }
    match (law.is_linear_family(), c.shift.is_empty(), blocks) {
        (true, true, false) => go!(false, false, law.linear_family()),
        (true, true, true) => go!(false, true, law.linear_family()),
        (false, true, false) => go!(false, false, law),
        (false, true, true) => go!(false, true, law),
        (_, false, false) => go!(true, false, law),
        (_, false, true) => go!(true, true, law),
    }
}

/// Adds the time since its clock started to its slot when dropped (s).
struct Timed<'a>(Option<Instant>, &'a mut [f64]);

impl Drop for Timed<'_> {
    fn drop(&mut self) {
        if let (Some(t), Some(slot)) = (self.0, self.1.first_mut()) {
            *slot += t.elapsed().as_secs_f64();
        }
    }
}

/// Where [`one_pass`] cuts the rows of `n` particles (row starts `start`) into `threads` blocks: `bounds`
/// (first 0, last n). At first, and whenever the particles or threads change, by equal numbers of pairs;
/// then every [`BALANCE_EVERY`] evaluations it moves the cuts halfway towards equal times, the cost per
/// row of each block taken from its time over them (`time`, s, summed by [`one_pass`]). The cuts change no number (see [`one_pass`]), only the balance.
#[allow(clippy::too_many_arguments)]
fn balance(
    bounds: &mut Vec<usize>,
    old: &mut Vec<usize>,
    time: &mut Vec<f64>,
    evaluations: &mut u32,
    start: &[u32],
    n: usize,
    threads: usize,
) {
    let fresh = bounds.len() != threads + 1 || bounds.last() != Some(&n) || time.len() != threads;
    // The times of several evaluations, summed, so that a thread's pause does not move the cuts.
    *evaluations += 1;
    let due = *evaluations >= BALANCE_EVERY;
    if fresh || due {
        *evaluations = 0;
    }
    if fresh {
        time.clear();
        time.resize(threads, 0.0);
        let m = start[n] as u64;
        bounds.clear();
        bounds.extend((0..=threads).map(|b| {
            if b == threads {
                n
            } else {
                start.partition_point(|&s| (s as u64) * (threads as u64) < b as u64 * m).min(n)
            }
        }));
        return;
    }
    let total: f64 = time.iter().sum();
    if !due || total.is_nan() || total <= 0.0 {
        return;
    }
    // The cost up to row r, linear within each block; new cut b where it reaches b/threads of the total.
    old.clone_from(bounds);
    let (mut blk, mut before) = (0usize, 0.0f64);
    for b in 1..threads {
        let goal = total * b as f64 / threads as f64;
        while blk + 1 < threads && before + time[blk] < goal {
            before += time[blk];
            blk += 1;
        }
        let rows = (old[blk + 1] - old[blk]) as f64;
        let share = if time[blk] > 0.0 { ((goal - before) / time[blk]).clamp(0.0, 1.0) } else { 0.5 };
        let target = old[blk] as f64 + share * rows;
        let cut = (0.5 * (old[b] as f64 + target)).round() as usize;
        bounds[b] = cut.clamp(bounds[b - 1], n);
    }
    time.iter_mut().for_each(|t| *t = 0.0);
}

/// Evaluations whose block times [`balance`] sums before it moves the cuts.
const BALANCE_EVERY: u32 = 8;

/// The loop of [`one_pass`] over rows `r0..r1` with contact law `law` (`BLOCKS`: one block of several,
/// with `deferred` its particles' flags).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block_rows<const PERIODIC: bool, const BLOCKS: bool>(
    c: &PairCtx,
    g: &GatherCtx,
    law: ContactLaw,
    r0: usize,
    r1: usize,
    mut pairs: PairOut,
    carry: Carry,
    mut out: GatherOut,
    deferred: &mut [bool],
) {
    let base = first_slot(g, r0);
    let first_pair = c.start[r0];
    if BLOCKS {
        // Deferred: second in a pair of an earlier block (its column's first pair is before this block's).
        for (i, d) in (r0..r1).zip(deferred.iter_mut()) {
            let col = &g.col_pair[g.col_start[i] as usize..g.col_start[i + 1] as usize];
            *d = col.first().is_some_and(|&k| k < first_pair);
        }
    }
    let mut carry = carry;
    for i in r0..r1 {
        let r = i - r0;
        // What the rows before this one carried here (its column, in pair order), then its row.
        let mut sink = CarryOn::<BLOCKS> {
            f: std::mem::replace(&mut carry.force[r], V3::ZERO),
            t: std::mem::replace(&mut carry.torque[r], V3::ZERO),
            count: std::mem::replace(&mut carry.count[r], 0),
            carry: &mut carry,
            r0,
            r1,
            deferred,
            keep_row: BLOCKS && deferred[r],
        };
        row_pairs::<PERIODIC, _>(c, law, i, first_pair as usize, &mut pairs, &mut sink);
        if !sink.keep_row {
            let acc = WallAcc { force: sink.f, torque: sink.t, count: sink.count, touching: 0, deepest: 0.0 };
            finish_particle(g, law, i, r, base, acc, &mut out);
        }
    }
}

/// The deferred particles of [`one_pass`]'s blocks at `bounds`, each summed from the stored pair results
/// (see [`gather_one`]) and its walls resolved; blocks in parallel.
fn deferred_pass(g: &GatherCtx, bounds: &[usize], mut out: GatherOut, deferred: &[bool]) {
    if bounds.len() > 2 {
        let mid = bounds.len() / 2;
        let (r0, rm) = (bounds[0], bounds[mid]);
        let (o0, o1) = out.split_at(rm - r0, first_slot(g, rm) - first_slot(g, r0));
        let (d0, d1) = deferred.split_at(rm - r0);
        rayon::join(|| deferred_pass(g, &bounds[..=mid], o0, d0), || deferred_pass(g, &bounds[mid..], o1, d1));
        return;
    }
    let law = g.s.law;
    let (r0, r1) = (bounds[0], bounds[1]);
    let base = first_slot(g, r0);
    let mut run = |law: ContactLaw| {
        for (i, _) in (r0..r1).zip(deferred).filter(|(_, &d)| d) {
            gather_one(g, law, i, i - r0, base, &mut out);
        }
    };
    if law.is_linear_family() {
        run(law.linear_family());
    } else {
        run(law);
    }
}

/// Sums of one particle over its contacts.
struct WallAcc {
    force: V3,
    torque: V3,
    count: u32,
    touching: u32,
    deepest: f64,
}

impl WallAcc {
    const ZERO: WallAcc = WallAcc { force: V3::ZERO, torque: V3::ZERO, count: 0, touching: 0, deepest: 0.0 };
}

/// Clear a slot: the contact it held has ended.
#[inline(always)]
fn free_slot(slots: &mut SlotsMut, s: usize) {
    slots.normal[s] = V3::ZERO;
    slots.spring[s] = V3::ZERO;
    if let Some(a) = slots.aux.get_mut(s) {
        *a = Aux::default();
    }
    slots.load[s] = [V3::ZERO; 2];
}

/// Particle i's contacts with wall w, in slots `range` (of the block).
#[inline(always)]
fn wall_entry(
    c: &GatherCtx,
    law: ContactLaw,
    i: usize,
    w: usize,
    range: std::ops::Range<usize>,
    slots: &mut SlotsMut,
    acc: &mut WallAcc,
) {
    let s = c.s;
    let now = &c.wall_now[w];
    let x = s.pos[i];
    let r = s.rad[i];
    let jkr = law.cohesion == CohesionModel::Jkr;
    let params = s.table.get(s.mat[i], c.wall_material[w]);
    if !now.present {
        for k in range {
            free_slot(slots, k);
        }
        return;
    }
    if let Some((p, n_w)) = now.plane {
        // A plane: one slot, signed distance.
        let k = range.start;
        let overlap = r - (x - p).dot(n_w);
        let bonded = jkr && slots.aux.get(k).is_some_and(|a| a.bonded);
        if overlap > 0.0 || (bonded && jkr_holds(overlap, r, params)) {
            wall_contact(c, law, i, w, params, k, n_w, overlap, slots, acc);
        } else if slots.normal[k] != V3::ZERO {
            free_slot(slots, k);
        }
        return;
    }
    *acc = finite_wall_entry(c, law, i, w, params, range, slots, std::mem::replace(acc, WallAcc::ZERO));
}

/// [`wall_entry`] for a finite wall, out of line: its working memory is per thread, and keeping it out of
/// the plane path lets the sums of the common case stay in registers.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn finite_wall_entry(
    c: &GatherCtx,
    law: ContactLaw,
    i: usize,
    w: usize,
    params: &crate::world::PairParams,
    range: std::ops::Range<usize>,
    slots: &mut SlotsMut,
    mut acc: WallAcc,
) -> WallAcc {
    let s = c.s;
    let now = &c.wall_now[w];
    let (x, r) = (s.pos[i], s.rad[i]);
    let jkr = law.cohesion == CohesionModel::Jkr;
    let acc_ref = &mut acc;
    WALL_SCRATCH.with(|cell| {
        let acc = acc_ref;
        let mut guard = cell.borrow_mut();
        let (scratch, found) = &mut *guard;
        // A bonded JKR contact may hold a little beyond touching; look that far for every contact.
        let reach = if jkr { r + 0.5 * r } else { r };
        c.walls[w].contacts_at(&now.pose.pose, x, reach, scratch, found);
        let mut used = [false; crate::geometry::MAX_CONTACTS];
        let n_slots = range.len();
        for sc in found.iter() {
            let overlap = r - sc.distance;
            // Match the contact to the slot whose last normal is closest (within 60°), else a free one.
            let mut best: Option<(usize, f64)> = None;
            for (q, &u) in used.iter().enumerate().take(n_slots) {
                let nq = slots.normal[range.start + q];
                if !u && nq != V3::ZERO {
                    let d = nq.dot(sc.normal);
                    if d > 0.5 && best.is_none_or(|(_, b)| d > b) {
                        best = Some((q, d));
                    }
                }
            }
            let q = match best {
                Some((q, _)) => q,
                None => {
                    let Some(q) = (0..n_slots).find(|&q| !used[q] && slots.normal[range.start + q] == V3::ZERO) else {
                        continue;
                    };
                    q
                }
            };
            let k = range.start + q;
            let bonded = jkr && slots.aux.get(k).is_some_and(|a| a.bonded) && best.is_some();
            if overlap > 0.0 || (bonded && jkr_holds(overlap, r, params)) {
                used[q] = true;
                wall_contact(c, law, i, w, params, k, sc.normal, overlap, slots, acc);
            }
        }
        for (q, &u) in used.iter().enumerate().take(n_slots) {
            if !u && slots.normal[range.start + q] != V3::ZERO {
                free_slot(slots, range.start + q);
            }
        }
    });
    acc
}

/// One contact of particle i with wall w in slot k: unit normal `n_w` from the wall to the centre,
/// overlap δ (m). The wall is a partner of infinite mass and radius whose surface moves.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn wall_contact(
    c: &GatherCtx,
    law: ContactLaw,
    i: usize,
    w: usize,
    params: &crate::world::PairParams,
    k: usize,
    n_w: V3,
    overlap: f64,
    slots: &mut SlotsMut,
    acc: &mut WallAcc,
) {
    let s = c.s;
    let now = &c.wall_now[w];
    let r = s.rad[i];
    if overlap > s.max_overlap * r {
        let nw = c.walls.len().max(1);
        c.failed.fetch_min(i * nw + w, Ordering::Relaxed);
    }
    // n from the sphere centre to the wall; the arm reaches the middle of the overlap, a = r − δ/2.
    let n = -n_w;
    let m_eff = effective_from_inverse(s.inv_mass[i], 0.0);
    let arm = r - 0.5 * overlap;
    let x_c = s.pos[i] + n * arm;
    let input = ContactInput {
        normal: n,
        overlap,
        relative_velocity: s.vel[i] + (s.omg[i] * arm).cross(n) - now.pose.velocity_at(x_c),
        relative_angular_velocity: s.omg[i] - now.pose.angular_velocity,
        effective_mass: m_eff,
        sqrt_effective_mass: m_eff.sqrt(),
        effective_radius: r,
        inverse_inertia_share: if law.rolling == RollingModel::Cdt && !law.cdt_liggghts {
            s.inv_inertia[i] * c.contacts_before[i].max(1) as f64
        } else {
            0.0
        },
        rolling_inertia: if law.rolling == RollingModel::Epsd {
            effective_from_inverse(s.inv_rolling_inertia(i), 0.0)
        } else {
            0.0
        },
        radius_i: r,
        radius_j: f64::INFINITY,
        params,
    };
    let aux = aux_slot(law, slots.aux, k);
    let res = match aux {
        Some(a) => {
            a.bonded = true;
            resolve(&input, &mut slots.spring[k], Some(a), s.dt, law)
        }
        None => resolve(&input, &mut slots.spring[k], None, s.dt, law),
    };
    slots.normal[k] = n_w;
    // The wall feels −F at the contact point and −τ_rolling.
    slots.load[k] = [-res.force, (x_c - now.torque_point).cross(-res.force) - res.rolling_torque];
    acc.force += res.force;
    acc.torque += n.cross(res.tangential) * arm + res.rolling_torque;
    acc.count += 1;
    acc.touching += 1;
    acc.deepest = acc.deepest.max(overlap);
}

/// The particles (radius m, material, position m, velocity m/s) that the pours due at time `t` (s)
/// place among `positions`/`radii` (m), `r_old` (m) being the run's largest radius (see
/// [`crate::scene::create::PourState::place_among`]); the cause when a pour cannot place them.
fn pour_due(
    pours: &mut [crate::scene::create::PourState],
    t: f64,
    positions: &[V3],
    radii: &[f64],
    r_old: f64,
    walls: &[crate::scene::Wall],
) -> Result<Vec<(f64, u32, V3, V3)>, String> {
    let mut new = Vec::new();
    for pour in pours.iter_mut() {
        let due = pour.due(t);
        if due == 0 {
            continue;
        }
        let placed = pour.place_among(due, t, positions, radii, r_old, walls)?;
        let spec = pour.pour();
        let (v, m) = (V3::from_array(spec.velocity), spec.material as u32);
        new.extend(placed.into_iter().map(|(x, r)| (r, m, x, v)));
    }
    Ok(new)
}

/// Hooks for runs on several processes (the grains-domain crate).
pub mod ranks;
