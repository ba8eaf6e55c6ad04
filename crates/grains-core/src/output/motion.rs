//! `motion_data.txt`: the tutorial's per-step motion file (formats.md, "motion_data.txt").

use super::pyfloat;
use crate::world::Particles;

/// Header of the motion file; with more than one particle an `id` column comes first, and with
/// `velocities` the columns vx, vy, vz (m/s) and wx, wy, wz (rad/s) come last.
pub fn header(n_particles: usize, velocities: bool) -> String {
    let id = if n_particles > 1 { "id," } else { "" };
    let vel = if velocities { ",vx,vy,vz,wx,wy,wz" } else { "" };
    format!("{id}step,time,radius,x,y,z,rx,ry,rz{vel}\n")
}

/// Append the rows of one step (one per particle) to `out`, with velocities when `velocities`, with
/// each particle's stable id first when `with_id` (as the header says). Row k is particle `order[k]`
/// of `p` (empty `order`: k), so a reordered simulation's rows keep the id order.
pub fn push_rows(
    out: &mut Vec<u8>,
    step: u64,
    time: f64,
    p: &Particles,
    order: &[u32],
    velocities: bool,
    with_id: bool,
) {
    for k in 0..p.len() {
        let i = super::held_at(order, k);
        if with_id {
            pyfloat::push_int(out, p.id[i]);
            out.push(b',');
        }
        pyfloat::push_int(out, step);
        out.push(b',');
        pyfloat::push(out, time);
        out.push(b',');
        pyfloat::push(out, p.radius[i]);
        let cols = [p.position[i], p.rotation[i], p.velocity[i], p.angular_velocity[i]];
        for v in &cols[..if velocities { 4 } else { 2 }] {
            for c in v.to_array() {
                out.push(b',');
                pyfloat::push(out, c);
            }
        }
        out.push(b'\n');
    }
}
