//! `motion_data.txt`: the tutorial's per-step motion file (formats.md, "motion_data.txt").

use super::pyfloat;
use crate::world::Particles;

/// Header of the motion file; with more than one particle an `id` column comes first.
pub fn header(n_particles: usize) -> &'static str {
    if n_particles > 1 {
        "id,step,time,radius,x,y,z,rx,ry,rz\n"
    } else {
        "step,time,radius,x,y,z,rx,ry,rz\n"
    }
}

/// Append the rows of one step (one per particle) to `out`.
pub fn push_rows(out: &mut Vec<u8>, step: u64, time: f64, p: &Particles) {
    use std::io::Write;
    let with_id = p.len() > 1;
    for i in 0..p.len() {
        if with_id {
            let _ = write!(out, "{i},");
        }
        let _ = write!(out, "{step},");
        pyfloat::push(out, time);
        out.push(b',');
        pyfloat::push(out, p.radius[i]);
        for v in [p.position[i], p.rotation[i]] {
            for c in v {
                out.push(b',');
                pyfloat::push(out, c);
            }
        }
        out.push(b'\n');
    }
}
