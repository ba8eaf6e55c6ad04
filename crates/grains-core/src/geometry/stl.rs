//! STL files (ASCII and binary) read with the `stl_io` crate.
use crate::math::V3;
use std::io::Cursor;

/// Bytes of the binary header (80) and triangle count (4), and of one binary triangle record.
const HEADER: usize = 84;
const RECORD: usize = 50;

/// Read the triangles (corners in the file's units, taken as m) of an ASCII or binary STL file.
///
/// A file that starts with `solid` is read as ASCII unless its size is exactly that of a binary
/// file with the triangle count in its header (some binary exporters write `solid` in the header).
/// Errors name the file and say what is wrong: missing or unreadable, empty, not STL (or
/// truncated), no triangles, or a corner that is not finite.
pub fn read_stl(path: &std::path::Path) -> Result<Vec<[V3; 3]>, String> {
    let name = path.display();
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => format!("STL file {name}: no such file"),
        _ => format!("STL file {name}: cannot read it ({e})"),
    })?;
    if bytes.is_empty() {
        return Err(format!("STL file {name}: the file is empty"));
    }
    // Size of a binary file with the triangle count in the header of `b` (at least HEADER bytes).
    let binary_size = |b: &[u8]| (u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as usize) * RECORD + HEADER;
    let starts_solid = bytes.starts_with(b"solid") && bytes.get(5).is_none_or(|c| c.is_ascii_whitespace());
    let exact_binary = bytes.len() >= HEADER && binary_size(&bytes) == bytes.len();
    let data: Vec<u8> = if starts_solid && exact_binary {
        // Binary despite its header: blank the header so that stl_io does not take it for ASCII.
        let mut b = bytes;
        b[..80].fill(0);
        b
    } else if starts_solid && bytes.get(5) != Some(&b' ') {
        // "solid" followed by a newline or tab: stl_io's ASCII probe wants "solid ".
        let mut b = b"solid ".to_vec();
        b.extend_from_slice(&bytes[5..]);
        b
    } else {
        if !starts_solid {
            if bytes.len() < HEADER {
                return Err(format!(
                    "STL file {name}: not an STL file (it does not start with \"solid\" and is too short for \
                     binary STL: {} bytes)",
                    bytes.len()
                ));
            }
            let want = binary_size(&bytes);
            if want > bytes.len() {
                return Err(format!(
                    "STL file {name}: not an STL file or truncated (it does not start with \"solid\"; as binary STL \
                     its header announces {} triangles, {} bytes, but the file has {} bytes)",
                    (want - HEADER) / RECORD,
                    want,
                    bytes.len()
                ));
            }
        }
        bytes
    };
    let ascii = starts_solid && !exact_binary;
    let mut cursor = Cursor::new(data);
    let reader =
        stl_io::create_stl_reader(&mut cursor).map_err(|e| format!("STL file {name}: not an STL file ({e})"))?;
    let mut tris = Vec::new();
    for (i, t) in reader.enumerate() {
        let t = t.map_err(|e| {
            if ascii {
                format!("STL file {name}: not a valid ASCII STL file, error after {i} facets ({e})")
            } else {
                format!("STL file {name}: not a valid binary STL file, error at triangle {} ({e})", i + 1)
            }
        })?;
        let c = t.vertices.map(|v| V3::new(v.0[0] as f64, v.0[1] as f64, v.0[2] as f64));
        if let Some(k) = c.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "STL file {name}: triangle {} has a corner that is not a finite number ({}, {}, {})",
                i + 1,
                c[k].x,
                c[k].y,
                c[k].z
            ));
        }
        tris.push(c);
    }
    if tris.is_empty() {
        return Err(format!("STL file {name}: the file has no triangles"));
    }
    Ok(tris)
}
