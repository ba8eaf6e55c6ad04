//! The time step: neighbours → contacts → integrate, in this order (one place lists the stages).

use crate::contact::{resolve, ContactInput, Models};
use crate::error::PhysicsError;
use crate::frame::Frame;
use crate::integrate::{drift, kick, kick_drift};
use crate::math::{add, cross, dot, neg, norm, scale, sub, V3};
use crate::neighbour::{parallel, NeighbourList};
use crate::scene::{Integrator, Scene};
use crate::world::{damping_factor, effective_mass, effective_radius, World};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Time-step limits of a scene (physics.md, "Time step").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStepLimits {
    /// The tutorial's recommended largest step π/10 √(m/k_n) for the lightest particle, s.
    pub recommended: f64,
    /// Stability limit of the explicit scheme for the stiffest contact, 2/ω₀ (√(1+ζ²) − ζ), s.
    pub stability: f64,
}

impl TimeStepLimits {
    /// Limits for a scene: lightest particle, stiffest material pair, most damped contact.
    pub fn of(scene: &Scene) -> TimeStepLimits {
        let p = &scene.particles;
        let mut m_min = f64::INFINITY;
        for i in 0..p.radius.len() {
            let rho = scene.materials[p.material[i]].density;
            m_min = m_min.min(crate::world::sphere_mass(p.radius[i], rho));
        }
        let k_max = scene.materials.iter().map(|m| m.normal_stiffness.max(m.tangential_stiffness)).fold(0.0, f64::max);
        let zeta = scene
            .materials
            .iter()
            .map(|m| crate::world::no_tension_damping_factor(m.restitution).max(damping_factor(m.restitution)))
            .fold(0.0, f64::max);
        // Two equal particles have m_eff = m/2; a particle on a wall has m_eff = m.
        let m_eff = if p.radius.len() > 1 { 0.5 * m_min } else { m_min };
        let omega0 = (k_max / m_eff).sqrt();
        TimeStepLimits {
            recommended: PI / 10.0 * (m_min / k_max).sqrt(),
            stability: 2.0 / omega0 * ((1.0 + zeta * zeta).sqrt() - zeta),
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
    models: Models,
    integrator: Integrator,
    max_overlap: f64,
    domain: Option<(V3, V3)>,
    forces_ready: bool,
    /// The last drift moved some particle beyond half the skin.
    moved_far: bool,
    pair_force: Vec<V3>,
    pair_torque_j: Vec<V3>,
    /// Per particle: force, torque and contact count summed over its own row of the list (the pair
    /// pass adds them up while it has the row at hand, so the gather reads only columns).
    row_force: Vec<V3>,
    row_torque: Vec<V3>,
    row_count: Vec<u32>,
    pair_overlap: Vec<f64>,
    /// Tangential springs of particle–wall contacts, `n × max(walls, 1)`, m.
    wall_spring: Vec<V3>,
    wall_touch: Vec<u32>,
    wall_overlap: Vec<f64>,
    /// Walls within r + skin of each particle at the last list build (CSR: `wall_start`, `wall_near`);
    /// particles move less than half the skin between builds, so no other wall can touch.
    wall_start: Vec<u32>,
    wall_near: Vec<u32>,
    /// Contact counts of the previous force evaluation (shares of the rolling-torque limit).
    contacts_before: Vec<u32>,
}

/// Fixed chunk for deterministic parallel sums: the same partial sums whatever the thread count.
const SUM_CHUNK: usize = 4096;

impl Simulation {
    /// A simulation at step 0 of a scene.
    pub fn new(scene: &Scene) -> Simulation {
        let world = World::from_scene(scene);
        let n = world.particles.len();
        let rmax = world.particles.radius.iter().cloned().fold(0.0, f64::max);
        let nw = scene.walls.len().max(1);
        Simulation {
            world,
            list: NeighbourList::new(scene.neighbour_skin * rmax),
            step: 0,
            dt: scene.time_step,
            models: Models { tangential: scene.tangential, rolling: scene.rolling },
            integrator: scene.integrator,
            max_overlap: scene.max_overlap,
            domain: scene.domain,
            forces_ready: false,
            moved_far: true,
            pair_force: Vec::new(),
            pair_torque_j: Vec::new(),
            row_force: vec![[0.0; 3]; n],
            row_torque: vec![[0.0; 3]; n],
            row_count: vec![0; n],
            pair_overlap: Vec::new(),
            wall_spring: vec![[0.0; 3]; n * nw],
            wall_touch: vec![0; n],
            wall_overlap: vec![0.0; n],
            contacts_before: vec![0; n],
            wall_start: Vec::new(),
            wall_near: Vec::new(),
        }
    }

    /// Simulation time, s (step × Δt, as the tutorial computes it).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// Advance one time step.
    pub fn step(&mut self) -> Result<(), PhysicsError> {
        let g = self.world.gravity;
        let dt = self.dt;
        match self.integrator {
            Integrator::SymplecticEuler => {
                self.drift(dt)?;
                self.compute_forces()?;
                let bad = kick(&mut self.world.particles, g, dt, 1.0);
                self.check_finite(bad, "velocity")?;
            }
            Integrator::VelocityVerlet => {
                if !self.forces_ready {
                    self.compute_forces()?;
                }
                let bad = kick(&mut self.world.particles, g, dt, 0.5);
                self.check_finite(bad, "velocity")?;
                self.drift(dt)?;
                self.compute_forces()?;
                let bad = kick(&mut self.world.particles, g, dt, 0.5);
                self.check_finite(bad, "velocity")?;
            }
        }
        self.check_domain()
    }

    /// Advance `k` steps. The same numbers as `k` calls of [`Simulation::step`]; with symplectic Euler
    /// the kick of each step and the drift of the next share one sweep over the particles, so use this
    /// when nothing is observed between the steps.
    pub fn advance(&mut self, k: u64) -> Result<(), PhysicsError> {
        if k <= 1 || self.integrator != Integrator::SymplecticEuler {
            for _ in 0..k {
                self.step()?;
            }
            return Ok(());
        }
        let g = self.world.gravity;
        let dt = self.dt;
        self.drift(dt)?;
        self.compute_forces()?;
        for _ in 1..k {
            self.check_domain()?;
            let limit2 = self.list.rebuild_limit2();
            let (bad_v, report) = kick_drift(&mut self.world.particles, g, dt, self.list.reference(), limit2);
            self.check_finite(bad_v, "velocity")?;
            self.step += 1;
            self.moved_far |= report.moved_far;
            self.check_finite(report.non_finite, "position")?;
            self.compute_forces()?;
        }
        let bad = kick(&mut self.world.particles, g, dt, 1.0);
        self.check_finite(bad, "velocity")?;
        self.check_domain()
    }

    fn drift(&mut self, dt: f64) -> Result<(), PhysicsError> {
        let limit2 = self.list.rebuild_limit2();
        let report = drift(&mut self.world.particles, dt, self.list.reference(), limit2);
        self.step += 1;
        self.moved_far |= report.moved_far;
        self.check_finite(report.non_finite, "position")
    }

    fn fail(&self, particle: usize, cause: String) -> PhysicsError {
        PhysicsError { step: self.step, time: self.time(), particle, cause }
    }

    fn check_finite(&self, bad: Option<usize>, what: &str) -> Result<(), PhysicsError> {
        match bad {
            None => Ok(()),
            Some(i) => Err(self.fail(i, format!("its {what} is not a finite number (NaN or infinite)"))),
        }
    }

    fn check_domain(&self) -> Result<(), PhysicsError> {
        let Some((lo, hi)) = self.domain else { return Ok(()) };
        let outside = |x: &V3| (0..3).any(|k| x[k] < lo[k] || x[k] > hi[k]);
        let pos = &self.world.particles.position;
        let bad =
            if parallel(pos.len()) { pos.par_iter().position_first(outside) } else { pos.iter().position(outside) };
        match bad {
            None => Ok(()),
            Some(i) => {
                Err(self.fail(i, format!("particle lost: it left the domain box {lo:?}..{hi:?} at {:?}", pos[i])))
            }
        }
    }

    /// Evaluate all contact forces and torques at the current state into `particles.force/torque`.
    pub fn compute_forces(&mut self) -> Result<(), PhysicsError> {
        let p = &self.world.particles;
        if self.moved_far || self.list.reference().len() != p.len() {
            self.moved_far = false;
            self.list.build(&p.position, &p.radius);
            self.wall_start.clear();
            self.wall_near.clear();
            self.wall_start.push(0);
            let skin = self.list.skin;
            for (x, &r) in p.position.iter().zip(&p.radius) {
                for (w, wall) in self.world.walls.iter().enumerate() {
                    if dot(sub(*x, wall.point), wall.normal) < r + skin {
                        self.wall_near.push(w as u32);
                    }
                }
                self.wall_start.push(self.wall_near.len() as u32);
            }
            let m = self.list.len();
            self.pair_force.resize(m, [0.0; 3]);
            self.pair_torque_j.resize(m, [0.0; 3]);
            self.pair_overlap.resize(m, 0.0);
        }
        let dt = self.dt;
        let models = self.models;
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
                    mass: &$p.mass,
                    inertia: &$p.inertia,
                    mat: &$p.material,
                    table,
                    dt,
                    models,
                    max_overlap,
                    parallel: parallel(n),
                }
            };
        }

        // Pair pass: every pair of the Verlet list, independently, by blocks of rows.
        {
            let state = force_state!(p);
            let ctx = PairCtx {
                s: &state,
                contacts: &p.n_contacts,
                start: &self.list.start,
                second: &self.list.second,
                failed: &failed_pair,
            };
            let out = PairOut {
                spring: &mut self.list.spring,
                force: &mut self.pair_force,
                torque_j: &mut self.pair_torque_j,
                overlap: &mut self.pair_overlap,
                row_force: &mut self.row_force,
                row_torque: &mut self.row_torque,
                row_count: &mut self.row_count,
            };
            pair_pass(&ctx, 0, n, out);
        }

        // Gather pass: per particle, sum its pairs in a fixed order, then its walls.
        let failed_wall = AtomicUsize::new(usize::MAX);
        // Last step's counts move aside (no copy); the gather writes every particle's new count.
        std::mem::swap(&mut self.contacts_before, &mut self.world.particles.n_contacts);
        {
            let p = &mut self.world.particles;
            let state = force_state!(p);
            let ctx = GatherCtx {
                s: &state,
                contacts_before: &self.contacts_before,
                list: &self.list,
                pair_force: &self.pair_force,
                pair_torque_j: &self.pair_torque_j,
                row_force: &self.row_force,
                row_torque: &self.row_torque,
                row_count: &self.row_count,
                pair_overlap: &self.pair_overlap,
                walls: &self.world.walls,
                wall_material: &self.world.wall_material,
                wall_start: &self.wall_start,
                wall_near: &self.wall_near,
                failed: &failed_wall,
            };
            let out = GatherOut {
                force: &mut p.force,
                torque: &mut p.torque,
                count: &mut p.n_contacts,
                wall_spring: &mut self.wall_spring,
                wall_touch: &mut self.wall_touch,
                wall_overlap: &mut self.wall_overlap,
            };
            gather_pass(&ctx, 0, n, out);
        }
        self.forces_ready = true;

        let k = failed_pair.into_inner();
        if k != usize::MAX {
            let (i, j) = (self.list.first[k] as usize, self.list.second[k] as usize);
            let r = self.world.particles.radius[i].min(self.world.particles.radius[j]);
            return Err(self.fail(
                i,
                format!(
                    "exploding overlap with particle {j}: {:.3e} m = {:.0} % of the smaller radius (limit {:.0} %); \
                     the time step is too large or the stiffness too low for these speeds",
                    self.pair_overlap[k],
                    100.0 * self.pair_overlap[k] / r,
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
                    "exploding overlap with wall `{}`: {:.3e} m = {:.0} % of its radius (limit {:.0} %); \
                     it is going through the wall: the time step is too large or the stiffness too low",
                    self.world.walls[w].name,
                    self.wall_overlap[i],
                    100.0 * self.wall_overlap[i] / r,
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
                let v = norm(p.velocity[i]);
                let w = norm(p.angular_velocity[i]);
                s.kinetic_translational += 0.5 * p.mass[i] * v * v;
                s.kinetic_rotational += 0.5 * p.inertia[i] * w * w;
                s.potential_gravity -= p.mass[i] * dot(g, p.position[i]);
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
            if ov > 0.0 {
                s.contacts += 1;
                s.max_overlap = s.max_overlap.max(ov);
            }
        }
        s
    }

    /// Copy the current state into `frame` (reusing its buffers).
    pub fn fill_frame(&self, frame: &mut Frame) {
        let p = &self.world.particles;
        let n = p.len();
        frame.step = self.step;
        frame.time = self.time();
        frame.id.clear();
        frame.id.extend(0..n as u64);
        frame.radius.clone_from(&p.radius);
        frame.position.clone_from(&p.position);
        frame.velocity.clone_from(&p.velocity);
        frame.angular_velocity.clone_from(&p.angular_velocity);
        frame.orientation.clone_from(&p.orientation);
        frame.force.clone_from(&p.force);
        frame.n_contacts.clone_from(&p.n_contacts);
        frame.material.clear();
        frame.material.extend_from_slice(&p.material);
    }
}

/// What both force passes read: particle state and the contact law.
struct ForceState<'a> {
    pos: &'a [V3],
    vel: &'a [V3],
    omg: &'a [V3],
    rad: &'a [f64],
    mass: &'a [f64],
    inertia: &'a [f64],
    mat: &'a [u32],
    table: &'a crate::world::PairTable,
    dt: f64,
    models: Models,
    max_overlap: f64,
    parallel: bool,
}

/// What the pair pass reads besides the state: last step's contact counts and the list.
struct PairCtx<'a> {
    s: &'a ForceState<'a>,
    contacts: &'a [u32],
    start: &'a [u32],
    second: &'a [u32],
    failed: &'a AtomicUsize,
}

/// What the pair pass writes, for the pairs of a block of rows.
struct PairOut<'a> {
    spring: &'a mut [V3],
    force: &'a mut [V3],
    torque_j: &'a mut [V3],
    overlap: &'a mut [f64],
    /// Per row (particle) of the block.
    row_force: &'a mut [V3],
    row_torque: &'a mut [V3],
    row_count: &'a mut [u32],
}

impl<'a> PairOut<'a> {
    /// Split at pair slot `k`, which is the first pair of row `i` (relative to the block).
    fn split_at(self, k: usize, i: usize) -> (PairOut<'a>, PairOut<'a>) {
        let (s0, s1) = self.spring.split_at_mut(k);
        let (f0, f1) = self.force.split_at_mut(k);
        let (b0, b1) = self.torque_j.split_at_mut(k);
        let (o0, o1) = self.overlap.split_at_mut(k);
        let (rf0, rf1) = self.row_force.split_at_mut(i);
        let (rt0, rt1) = self.row_torque.split_at_mut(i);
        let (rc0, rc1) = self.row_count.split_at_mut(i);
        (
            PairOut {
                spring: s0,
                force: f0,
                torque_j: b0,
                overlap: o0,
                row_force: rf0,
                row_torque: rt0,
                row_count: rc0,
            },
            PairOut {
                spring: s1,
                force: f1,
                torque_j: b1,
                overlap: o1,
                row_force: rf1,
                row_torque: rt1,
                row_count: rc1,
            },
        )
    }
}

/// Rows per block below which the pair pass runs serially.
const PAIR_BLOCK_ROWS: usize = 1024;

/// Pairs of rows `i0..i1`, whose slots are `out` (slot 0 = pair `start[i0]`); halves run in parallel.
fn pair_pass(c: &PairCtx, i0: usize, i1: usize, out: PairOut) {
    if c.s.parallel && i1 - i0 > PAIR_BLOCK_ROWS {
        let mid = (i0 + i1) / 2;
        let (left, right) = out.split_at((c.start[mid] - c.start[i0]) as usize, mid - i0);
        rayon::join(|| pair_pass(c, i0, mid, left), || pair_pass(c, mid, i1, right));
        return;
    }
    let base = c.start[i0] as usize;
    for i in i0..i1 {
        let (xi, ri) = (c.s.pos[i], c.s.rad[i]);
        let mut f_row = [0.0; 3];
        let mut t_row = [0.0; 3];
        let mut n_row = 0u32;
        for k in c.start[i] as usize..c.start[i + 1] as usize {
            let j = c.second[k] as usize;
            let s = k - base;
            let d = sub(c.s.pos[j], xi);
            let cut = ri + c.s.rad[j];
            let dist2 = dot(d, d);
            if dist2 >= cut * cut {
                // Separated: drop the contact's history (only the slots of a contact that just ended hold
                // anything, so most pairs write nothing).
                if out.overlap[s] != 0.0 {
                    out.spring[s] = [0.0; 3];
                    out.force[s] = [0.0; 3];
                    out.torque_j[s] = [0.0; 3];
                    out.overlap[s] = 0.0;
                }
                continue;
            }
            let ti = touching_pair(
                c,
                i,
                j,
                k,
                d,
                dist2,
                &mut out.spring[s],
                [&mut out.force[s], &mut out.torque_j[s]],
                &mut out.overlap[s],
            );
            f_row = add(f_row, out.force[s]);
            t_row = add(t_row, ti);
            n_row += 1;
        }
        let r = i - i0;
        out.row_force[r] = f_row;
        out.row_torque[r] = t_row;
        out.row_count[r] = n_row;
    }
}

/// One touching pair (i, j) at separation `d` = x_j − x_i (m), |d|² = `dist2`: contact law; stores the
/// force on i and the torque on j for the gather, returns the torque on i.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn touching_pair(
    c: &PairCtx,
    i: usize,
    j: usize,
    k: usize,
    d: V3,
    dist2: f64,
    spring: &mut V3,
    [f, tj]: [&mut V3; 2],
    ov: &mut f64,
) -> V3 {
    let (rad, omg) = (c.s.rad, c.s.omg);
    let cut = rad[i] + rad[j];
    let dist = dist2.sqrt();
    let n = if dist > 0.0 { scale(d, 1.0 / dist) } else { [1.0, 0.0, 0.0] };
    let overlap = cut - dist;
    if overlap > c.s.max_overlap * rad[i].min(rad[j]) {
        c.failed.fetch_min(k, Ordering::Relaxed);
    }
    // The rolling torque of each contact may stop at most its share of the relative rotation (shared by
    // the contacts of the last step), so several contacts together never reverse it.
    let share = |i: usize| c.s.inertia[i] / c.contacts[i].max(1) as f64;
    let spin = add(scale(omg[i], rad[i]), scale(omg[j], rad[j]));
    let v_r = add(sub(c.s.vel[i], c.s.vel[j]), cross(spin, n));
    let input = ContactInput {
        normal: n,
        overlap,
        relative_velocity: v_r,
        relative_angular_velocity: sub(omg[i], omg[j]),
        effective_mass: effective_mass(c.s.mass[i], c.s.mass[j]),
        effective_radius: effective_radius(rad[i], rad[j]),
        effective_inertia: effective_mass(share(i), share(j)),
        params: c.s.table.get(c.s.mat[i], c.s.mat[j]),
    };
    let out = resolve(&input, spring, c.s.dt, c.s.models);
    *f = out.force;
    // Arms: r_i n from i to the contact point, −r_j n from j; force on j is −F_t.
    *tj = sub(scale(cross(n, out.tangential), rad[j]), out.rolling_torque);
    *ov = overlap;
    // The torque on i, which the caller adds to i's row sum.
    add(scale(cross(n, out.tangential), rad[i]), out.rolling_torque)
}

/// What the gather pass reads besides the state: the pair results and the walls.
struct GatherCtx<'a> {
    s: &'a ForceState<'a>,
    contacts_before: &'a [u32],
    list: &'a NeighbourList,
    pair_force: &'a [V3],
    pair_torque_j: &'a [V3],
    row_force: &'a [V3],
    row_torque: &'a [V3],
    row_count: &'a [u32],
    pair_overlap: &'a [f64],
    walls: &'a [crate::scene::Wall],
    wall_material: &'a [u32],
    wall_start: &'a [u32],
    wall_near: &'a [u32],
    failed: &'a AtomicUsize,
}

/// What the gather pass writes, for a block of particles.
struct GatherOut<'a> {
    force: &'a mut [V3],
    torque: &'a mut [V3],
    count: &'a mut [u32],
    /// `walls.len().max(1)` springs per particle.
    wall_spring: &'a mut [V3],
    wall_touch: &'a mut [u32],
    wall_overlap: &'a mut [f64],
}

impl<'a> GatherOut<'a> {
    fn split_at(self, i: usize, nw: usize) -> (GatherOut<'a>, GatherOut<'a>) {
        let (f0, f1) = self.force.split_at_mut(i);
        let (t0, t1) = self.torque.split_at_mut(i);
        let (c0, c1) = self.count.split_at_mut(i);
        let (s0, s1) = self.wall_spring.split_at_mut(i * nw);
        let (w0, w1) = self.wall_touch.split_at_mut(i);
        let (o0, o1) = self.wall_overlap.split_at_mut(i);
        (
            GatherOut { force: f0, torque: t0, count: c0, wall_spring: s0, wall_touch: w0, wall_overlap: o0 },
            GatherOut { force: f1, torque: t1, count: c1, wall_spring: s1, wall_touch: w1, wall_overlap: o1 },
        )
    }
}

/// Particles `i0..i1` (slot 0 of `out` = particle i0): sum each one's pairs in a fixed order (its row,
/// then its column), then resolve its wall contacts; halves run in parallel.
fn gather_pass(c: &GatherCtx, i0: usize, i1: usize, out: GatherOut) {
    let nw = c.walls.len().max(1);
    if c.s.parallel && i1 - i0 > PAIR_BLOCK_ROWS {
        let mid = (i0 + i1) / 2;
        let (left, right) = out.split_at(mid - i0, nw);
        rayon::join(|| gather_pass(c, i0, mid, left), || gather_pass(c, mid, i1, right));
        return;
    }
    let l = c.list;
    let (pf, pov) = (c.pair_force, c.pair_overlap);
    for i in i0..i1 {
        let s = i - i0;
        // This particle's row was summed by the pair pass, in the same order a loop here would take.
        let mut f = c.row_force[i];
        let mut t = c.row_torque[i];
        let mut count = c.row_count[i];
        for &k in &l.col_pair[l.col_start[i] as usize..l.col_start[i + 1] as usize] {
            let k = k as usize;
            if pov[k] > 0.0 {
                f = sub(f, pf[k]);
                t = add(t, c.pair_torque_j[k]);
                count += 1;
            }
        }
        let mut touching = 0u32;
        let mut deepest = 0.0f64;
        for &w in &c.wall_near[c.wall_start[i] as usize..c.wall_start[i + 1] as usize] {
            let w = w as usize;
            let wall = &c.walls[w];
            let spring = &mut out.wall_spring[s * nw + w];
            let r = c.s.rad[i];
            let overlap = r - dot(sub(c.s.pos[i], wall.point), wall.normal);
            if overlap <= 0.0 {
                *spring = [0.0; 3];
                continue;
            }
            if overlap > c.s.max_overlap * r {
                c.failed.fetch_min(i * nw + w, Ordering::Relaxed);
            }
            // n from the sphere centre to the wall; the wall is a partner of infinite mass.
            let n = neg(wall.normal);
            let input = ContactInput {
                normal: n,
                overlap,
                relative_velocity: add(c.s.vel[i], cross(scale(c.s.omg[i], r), n)),
                relative_angular_velocity: c.s.omg[i],
                effective_mass: c.s.mass[i],
                effective_radius: r,
                effective_inertia: c.s.inertia[i] / c.contacts_before[i].max(1) as f64,
                params: c.s.table.get(c.s.mat[i], c.wall_material[w]),
            };
            let res = resolve(&input, spring, c.s.dt, c.s.models);
            f = add(f, res.force);
            t = add(t, add(scale(cross(n, res.tangential), r), res.rolling_torque));
            count += 1;
            touching += 1;
            deepest = deepest.max(overlap);
        }
        out.force[s] = f;
        out.torque[s] = t;
        out.count[s] = count;
        out.wall_touch[s] = touching;
        out.wall_overlap[s] = deepest;
    }
}
