//! Legacy ASCII VTK frames `output/ptcl_NNNN.vtk` and the `ptcl.vtk.series` file that gives ParaView
//! their times (formats.md, "output/ptcl_NNNN.vtk").

use super::pyfloat;
use crate::world::Particles;
use std::io::Write;

/// Encode one frame into `out` (cleared first): POINTS, one vertex cell per point, then
/// `trans_velocity`, `rot_velocity` and `radius`, in the tutorial's layout.
pub fn encode(out: &mut Vec<u8>, frame_index: usize, step: u64, time: f64, p: &Particles) {
    out.clear();
    let n = p.len();
    let _ = write!(
        out,
        "# vtk DataFile Version 3.0\ngrains frame {frame_index}, step {step}, time {time} s\nASCII\nDATASET POLYDATA\nPOINTS {n} double\n"
    );
    let vec3 = |out: &mut Vec<u8>, v: &[crate::math::V3]| {
        for x in v {
            pyfloat::push(out, x[0]);
            out.push(b' ');
            pyfloat::push(out, x[1]);
            out.push(b' ');
            pyfloat::push(out, x[2]);
            out.push(b'\n');
        }
    };
    vec3(out, &p.position);
    let _ = writeln!(out, "VERTICES {n} {}", 2 * n);
    for i in 0..n {
        let _ = writeln!(out, "1 {i}");
    }
    let _ = write!(out, "POINT_DATA {n}\nVECTORS trans_velocity double\n");
    vec3(out, &p.velocity);
    out.extend_from_slice(b"VECTORS rot_velocity double\n");
    vec3(out, &p.angular_velocity);
    out.extend_from_slice(b"SCALARS radius double 1\nLOOKUP_TABLE default\n");
    for &r in &p.radius {
        pyfloat::push(out, r);
        out.push(b'\n');
    }
}

/// File name of frame `k`: `ptcl_0000.vtk` (four digits, more when needed).
pub fn file_name(k: usize) -> String {
    format!("ptcl_{k:04}.vtk")
}

/// The JSON `.vtk.series` listing (name, time) entries.
pub fn series_json(entries: &[(f64, String)]) -> String {
    let files: Vec<serde_json::Value> =
        entries.iter().map(|(t, name)| serde_json::json!({"name": name, "time": t})).collect();
    serde_json::to_string_pretty(&serde_json::json!({"file-series-version": "1.0", "files": files})).unwrap_or_default()
}
