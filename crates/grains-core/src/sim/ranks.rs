//! Hooks for one scene run on several processes (the `grains-domain` crate decomposes the box; this
//! module is the part of it that touches a [`Simulation`]'s insides).
//!
//! A rank's simulation holds the particles it owns and, as ghosts, copies of other ranks' particles
//! within a halo of its subdomain. All of them are kept in the order of their ids, owned and ghosts
//! together: each owned particle then meets its partners in the order one process meets them (its
//! column, then its row, both by increasing id), so its force is summed in the same order, and the
//! half list stores every pair with the same first particle (the lower id) on every rank, so a pair's
//! history needs no turning round when it moves. Ghosts are integrated like the others but their new
//! state is thrown away: the owner's is copied over them before every force evaluation. Their forces,
//! wall contacts and counts are never read (statistics, wall loads and output take owned particles).
//!
//! Contact history moves as records keyed by ids ([`PairRecord`], [`WallEntryRecord`]): at each
//! re-decomposition the domain layer takes them from the old owners and hands them to
//! [`Simulation::install_local`], which lays out the new local set's pre-build list from them.

use super::*;
use crate::contact::Aux;
use crate::world::Particles;
use glam::DQuat;
use std::collections::HashMap;

/// One particle's whole state, to move it to another rank or to gather it (units as in
/// [`Particles`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParticleRecord {
    /// Stable id.
    pub id: u64,
    /// Radius, m.
    pub radius: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia, kg·m².
    pub inertia: f64,
    /// 1 / mass, 1/kg (0: fixed).
    pub inv_mass: f64,
    /// 1 / moment of inertia, 1/(kg·m²) (0: fixed).
    pub inv_inertia: f64,
    /// Material index.
    pub material: u32,
    /// Centre position, m.
    pub position: V3,
    /// Velocity, m/s.
    pub velocity: V3,
    /// Angular velocity, rad/s.
    pub angular_velocity: V3,
    /// Orientation (body → world).
    pub orientation: DQuat,
    /// Accumulated rotation vector, rad.
    pub rotation: V3,
    /// Contact force of the last evaluation, N.
    pub force: V3,
    /// Contact torque of the last evaluation, N·m.
    pub torque: V3,
    /// Contacts at the last evaluation.
    pub n_contacts: u32,
    /// Wall contacts at the last evaluation.
    pub wall_touch: u32,
    /// Deepest wall overlap at the last evaluation, m.
    pub wall_overlap: f64,
    /// For a fixed particle: the velocity it is held at, m/s.
    pub fixed: Option<V3>,
}

/// The history of one particle pair, keyed by ids (`first` < `second`): the tangential spring (m, or
/// N for Mindlin) and the extra history, both as the half list keeps them for the pair with the
/// lower id first.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairRecord {
    /// Lower id.
    pub first: u64,
    /// Higher id.
    pub second: u64,
    /// Tangential spring, m (N for Mindlin).
    pub spring: V3,
    /// Extra history.
    pub aux: Aux,
}

/// One wall slot's history (see [`WallSlots`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallSlotRecord {
    /// Normal of the contact at the last evaluation (zero: free).
    pub normal: V3,
    /// Tangential spring, m (N for Mindlin).
    pub spring: V3,
    /// Extra history.
    pub aux: Aux,
    /// Force (N) and torque (N·m) on the wall.
    pub load: [V3; 2],
}

/// A particle's wall entry (one wall and its slots), keyed by the particle's id.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallEntryRecord {
    /// The particle's id.
    pub id: u64,
    /// Wall index (scene order).
    pub wall: u32,
    /// Its slots, in order.
    pub slots: Vec<WallSlotRecord>,
}

impl Simulation {
    /// Every local particle as a record, in local order.
    pub fn records(&self) -> Vec<ParticleRecord> {
        let p = &self.world.particles;
        let mut fixed = vec![None; p.len()];
        for &(i, v) in &self.fixed {
            fixed[i as usize] = Some(v);
        }
        (0..p.len())
            .map(|i| ParticleRecord {
                id: p.id[i],
                radius: p.radius[i],
                mass: p.mass[i],
                inertia: p.inertia[i],
                inv_mass: p.inv_mass[i],
                inv_inertia: p.inv_inertia[i],
                material: p.material[i],
                position: p.position[i],
                velocity: p.velocity[i],
                angular_velocity: p.angular_velocity[i],
                orientation: p.orientation[i],
                rotation: p.rotation[i],
                force: p.force[i],
                torque: p.torque[i],
                n_contacts: p.n_contacts[i],
                wall_touch: self.wall_touch.get(i).copied().unwrap_or(0),
                wall_overlap: self.wall_overlap.get(i).copied().unwrap_or(0.0),
                fixed: fixed[i],
            })
            .collect()
    }

    /// Call `f(i, j, record)` for every local pair (local indices i < j) that holds history: a
    /// non-zero spring or extra history (a pair apart holds none).
    pub fn pair_records(&self, mut f: impl FnMut(usize, usize, PairRecord)) {
        let l = &self.list;
        let id = &self.world.particles.id;
        if l.start.len() != id.len() + 1 {
            return;
        }
        for i in 0..id.len() {
            for k in l.start[i] as usize..l.start[i + 1] as usize {
                let aux = l.aux.get(k).copied().unwrap_or_default();
                if l.spring[k] == V3::ZERO && aux == Aux::default() {
                    continue;
                }
                let j = l.second[k] as usize;
                f(i, j, PairRecord { first: id[i], second: id[j], spring: l.spring[k], aux });
            }
        }
    }

    /// Call `f(i, record)` for every wall entry of local particle i with a slot in use.
    pub fn wall_records(&self, mut f: impl FnMut(usize, WallEntryRecord)) {
        let s = &self.slots;
        let id = &self.world.particles.id;
        if s.start.len() != id.len() + 1 {
            return;
        }
        for (i, &pid) in id.iter().enumerate() {
            for e in s.start[i] as usize..s.start[i + 1] as usize {
                let range = s.slot[e] as usize..s.slot[e + 1] as usize;
                if range.clone().all(|k| s.normal[k] == V3::ZERO && s.spring[k] == V3::ZERO) {
                    continue;
                }
                let slots = range
                    .map(|k| WallSlotRecord {
                        normal: s.normal[k],
                        spring: s.spring[k],
                        aux: s.aux.get(k).copied().unwrap_or_default(),
                        load: s.load[k],
                    })
                    .collect();
                f(i, WallEntryRecord { id: pid, wall: s.wall[e], slots });
            }
        }
    }

    /// Keep the particles in the order they are in (a rank's local set, in id order): the sums then
    /// run in one process's order and the domain's index lists stay valid, so a rank never reorders
    /// its particles along the cell grid. [`Simulation::install_local`] calls it; call it on a rank's
    /// simulation restored from its checkpoint.
    pub fn keep_id_order(&mut self) {
        self.sort_every = 0;
        self.order.clear();
    }

    /// Replace the local particles by `particles` (sorted by id, no id twice), with the pair and wall
    /// histories of `pairs` and `walls` (records of particles not among them are skipped; a pair given
    /// twice keeps its first record). The next force evaluation builds the lists, carrying this history
    /// into the pairs and wall entries it finds, as after an insertion.
    pub fn install_local(&mut self, particles: &[ParticleRecord], pairs: &[PairRecord], walls: &[WallEntryRecord]) {
        let n = particles.len();
        let mut p = Particles::default();
        let mut index = HashMap::with_capacity(n);
        self.fixed.clear();
        self.wall_touch.clear();
        self.wall_overlap.clear();
        for (i, r) in particles.iter().enumerate() {
            index.insert(r.id, i as u32);
            p.id.push(r.id);
            p.radius.push(r.radius);
            p.mass.push(r.mass);
            p.inertia.push(r.inertia);
            p.inv_mass.push(r.inv_mass);
            p.inv_inertia.push(r.inv_inertia);
            p.material.push(r.material);
            p.position.push(r.position);
            p.velocity.push(r.velocity);
            p.angular_velocity.push(r.angular_velocity);
            p.orientation.push(r.orientation);
            p.rotation.push(r.rotation);
            p.force.push(r.force);
            p.torque.push(r.torque);
            p.n_contacts.push(r.n_contacts);
            self.wall_touch.push(r.wall_touch);
            self.wall_overlap.push(r.wall_overlap);
            if let Some(v) = r.fixed {
                self.fixed.push((i as u32, v));
            }
        }
        self.world.particles = p;
        self.keep_id_order();

        // The pre-build list: an empty list renumbered to n particles (which also marks it for a
        // rebuild), then the rows of the pairs with history.
        let keep_aux = self.list.keep_aux;
        let l = &mut self.list;
        l.start = vec![0];
        l.second.clear();
        l.spring.clear();
        l.aux.clear();
        l.shift.clear();
        l.renumber(&[], n);
        let mut rows: Vec<(u32, u32, V3, Aux)> = pairs
            .iter()
            .filter_map(|r| Some((*index.get(&r.first)?, *index.get(&r.second)?, r.spring, r.aux)))
            .filter(|r| r.0 < r.1)
            .collect();
        // A stable sort keeps the first record of a pair first.
        rows.sort_by_key(|r| (r.0, r.1));
        rows.dedup_by_key(|r| (r.0, r.1));
        let mut start = vec![0u32; n + 1];
        for r in &rows {
            start[r.0 as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        l.start = start;
        l.second = rows.iter().map(|r| r.1).collect();
        l.spring = rows.iter().map(|r| r.2).collect();
        l.aux = if keep_aux { rows.iter().map(|r| r.3).collect() } else { Vec::new() };

        // The wall slots before the build: each particle's entries with history, walls in order.
        let mut entries: Vec<(u32, &WallEntryRecord)> =
            walls.iter().filter_map(|w| Some((*index.get(&w.id)?, w))).collect();
        entries.sort_by_key(|e| (e.0, e.1.wall));
        entries.dedup_by_key(|e| (e.0, e.1.wall));
        let mut s = WallSlots { start: vec![0u32; n + 1], slot: vec![0], ..Default::default() };
        for &(i, e) in &entries {
            s.start[i as usize + 1] += 1;
            s.wall.push(e.wall);
            for r in &e.slots {
                s.normal.push(r.normal);
                s.spring.push(r.spring);
                if self.law.needs_aux() {
                    s.aux.push(r.aux);
                }
                s.load.push(r.load);
            }
            s.slot.push(s.normal.len() as u32);
        }
        for i in 0..n {
            s.start[i + 1] += s.start[i];
        }
        self.slots = s;
        self.old_slots = WallSlots::default();
        zeros(&mut self.contacts_before, n);
        self.pair_overlap.clear();
        self.resize_rows();
    }

    /// The first half of a step on one rank: velocity Verlet's opening half kick, then the drift (the
    /// step counter advances). Returns whether one of the `owned` particles (local indices) has moved
    /// beyond half the skin since the last list build, the test [`Simulation::step`] makes (ghosts are
    /// left out: their owners test them).
    pub fn begin_step(&mut self, owned: &[u32]) -> Result<bool, PhysicsError> {
        if self.integrator == Integrator::VelocityVerlet {
            if !self.forces_ready {
                self.compute_forces()?;
            }
            self.kick(0.5)?;
        }
        let limit2 = self.list.rebuild_limit2();
        let report = drift(&mut self.world.particles, self.dt, &[], limit2);
        self.step += 1;
        self.check_finite(report.non_finite.filter(|&i| self.is_owned(owned, i)), "position")?;
        let r = self.list.reference();
        let x = &self.world.particles.position;
        Ok(r.len() != x.len() || owned.iter().any(|&i| (x[i as usize] - r[i as usize]).length_squared() > limit2))
    }

    fn is_owned(&self, owned: &[u32], i: usize) -> bool {
        owned.binary_search(&(i as u32)).is_ok()
    }

    /// The second half of a step on one rank, once the ghosts hold their owners' state: the force
    /// evaluation (a list build when `rebuild`, or when the local set was installed), the closing kick
    /// and the domain check.
    pub fn finish_step(&mut self, rebuild: bool) -> Result<(), PhysicsError> {
        self.moved_far |= rebuild;
        self.compute_forces()?;
        self.kick(if self.integrator == Integrator::VelocityVerlet { 0.5 } else { 1.0 })?;
        self.check_domain()
    }

    /// Overlaps (m) of the pairs in contact whose first particle is owned (`owned[i]`): each pair of
    /// the run is counted on one rank, that of its lower id.
    pub fn owned_pair_overlaps(&self, owned: &[bool], out: &mut Vec<f64>) {
        let l = &self.list;
        if l.start.len() != owned.len() + 1 || self.pair_overlap.len() != l.len() {
            return;
        }
        for (i, _) in owned.iter().enumerate().filter(|(_, &o)| o) {
            for k in l.start[i] as usize..l.start[i + 1] as usize {
                let ov = self.pair_overlap[k];
                if ov != 0.0 && !ov.is_nan() {
                    out.push(ov);
                }
            }
        }
    }

    /// The loads on the walls of the owned particles' (`owned[i]`) wall slots in contact, in slot
    /// order, as (particle id, wall, [force N, torque N·m]): summed per wall in id order, they give
    /// the bits of one process's wall loads.
    pub fn owned_wall_loads(&self, owned: &[bool], out: &mut Vec<(u64, u32, [V3; 2])>) {
        let s = &self.slots;
        if s.start.len() != owned.len() + 1 {
            return;
        }
        let id = &self.world.particles.id;
        for (i, _) in owned.iter().enumerate().filter(|(_, &o)| o) {
            for e in s.start[i] as usize..s.start[i + 1] as usize {
                for k in s.slot[e] as usize..s.slot[e + 1] as usize {
                    if s.load[k] != [V3::ZERO; 2] {
                        out.push((id[i], s.wall[e], s.load[k]));
                    }
                }
            }
        }
    }

    /// The contact network of the pairs whose first particle (the lower id) is owned (`owned[i]`):
    /// each pair of the run on one rank.
    pub fn owned_contacts(&self, owned: &[bool], out: &mut crate::frame::ContactFrame) {
        out.clear();
        out.step = self.step;
        out.time = self.time();
        self.contacts_of(|i| owned.get(i).copied().unwrap_or(false), out);
    }

    /// Make this simulation show the whole run gathered on one rank, for the output writers: the
    /// particles of every rank (sorted by id), the overlaps of all pairs in contact (m), the wall
    /// slots' loads of [`Simulation::owned_wall_loads`] (sorted by id), at step `step` after `builds`
    /// list builds. Its own contact lists are left
    /// behind: it is for writing, not for stepping.
    pub fn set_gathered(
        &mut self,
        step: u64,
        particles: &[ParticleRecord],
        overlaps: &[f64],
        loads: &[(u64, u32, [V3; 2])],
        builds: u64,
    ) {
        self.install_local(particles, &[], &[]);
        self.pair_overlap.clear();
        self.pair_overlap.extend_from_slice(overlaps);
        // One entry of one slot per load: [`WallSlots::wall_loads`] sums them in this order.
        let m = loads.len();
        self.slots = WallSlots {
            start: Vec::new(),
            wall: loads.iter().map(|l| l.1).collect(),
            slot: (0..=m as u32).collect(),
            normal: vec![V3::ZERO; m],
            spring: vec![V3::ZERO; m],
            aux: Vec::new(),
            load: loads.iter().map(|l| l.2).collect(),
        };
        self.step = step;
        self.list.builds = builds;
    }

    /// The outlets due at this step, on the owned particles (`owned[i]`) only: remove every free one
    /// whose centre is in an outlet's region, as [`Simulation::handle_events`] does, and append
    /// (outlet, id, mass kg) for each to `removed` in the order one process counts them (outlet by
    /// outlet, particles in id order). The counts in [`Simulation::removed`] are left alone: the
    /// caller adds up every rank's in that order. Ghosts stay; the caller re-decomposes.
    pub fn outlets_on_owned(&mut self, owned: &[bool], removed: &mut Vec<(u32, u64, f64)>) {
        let step = self.step;
        if !self.outlets.iter().any(|o| step.is_multiple_of(o.every)) {
            return;
        }
        let p = &self.world.particles;
        let mut remove = vec![false; p.len()];
        for (k, o) in self.outlets.iter().enumerate() {
            if !step.is_multiple_of(o.every) {
                continue;
            }
            for (i, gone) in remove.iter_mut().enumerate() {
                if owned[i] && !*gone && p.inv_mass[i] > 0.0 && o.region.holds(p.position[i], 0.0) {
                    *gone = true;
                    removed.push((k as u32, p.id[i], p.mass[i]));
                }
            }
        }
        self.remove_particles(&remove);
    }

    /// Largest radius a particle of this run can have, m: of the particles now and of every pour's
    /// size distribution (the halo of a decomposed run is twice it plus the skin).
    pub fn largest_radius(&self) -> f64 {
        let now = self.world.particles.radius.iter().cloned().fold(0.0, f64::max);
        self.pours.iter().map(|p| p.pour().size.max_radius()).fold(now, f64::max)
    }

    /// The bounding boxes (m) of the regions of the pours due at time `t` (s), without changing
    /// them: where a decomposed run gathers the particles the pours must clear.
    pub fn pour_boxes_due(&self, t: f64) -> Vec<(V3, V3)> {
        // On copies: finding what is due draws the pending radii, which the pours draw again, the
        // same, when they place them.
        self.pours.iter().filter(|p| (*p).clone().due(t) > 0).map(|p| p.pour().region.bounds()).collect()
    }

    /// The pours due at this step, as [`Simulation::handle_events`] places them, among `near`
    /// (positions m, radii m: every rank's particles in reach of the pours' regions, in id order),
    /// `r_old` (m) being the run's largest radius. Every rank calls this with the same particles, so
    /// each places the same new particles with the same ids (its pours' random streams and the next
    /// id stay in step); they are added here as local particles, the last ones. Returns how many.
    pub fn pours_among(&mut self, positions: &[V3], radii: &[f64], r_old: f64) -> Result<usize, PhysicsError> {
        let t = self.time();
        let new = pour_due(&mut self.pours, t, positions, radii, r_old, &self.world.walls)
            .map_err(|cause| self.fail(usize::MAX, cause))?;
        self.add_particles(&new);
        Ok(new.len())
    }
}
