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

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn temp(name: &str, bytes: &[u8]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("grains-stl-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    fn tri(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> stl_io::Triangle {
        stl_io::Triangle {
            normal: stl_io::Normal::new([0.0, 0.0, 1.0]),
            vertices: [stl_io::Vertex::new(a), stl_io::Vertex::new(b), stl_io::Vertex::new(c)],
        }
    }

    fn binary(tris: &[stl_io::Triangle]) -> Vec<u8> {
        let mut b = Vec::new();
        stl_io::write_stl(&mut b, tris.iter()).unwrap();
        b
    }

    #[test]
    fn binary_read_back() {
        let tris = [
            tri([0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [0.0, 2.25, 0.0]),
            tri([1.0, 1.0, 1.0], [-1.0, 0.5, 0.0], [0.0, 0.0, -0.125]),
        ];
        let p = temp("binary.stl", &binary(&tris));
        let got = read_stl(&p).unwrap();
        assert_eq!(got.len(), 2);
        assert_eq!(got[0], [V3::ZERO, V3::new(1.5, 0.0, 0.0), V3::new(0.0, 2.25, 0.0)]);
        assert_eq!(got[1][2], V3::new(0.0, 0.0, -0.125));
        // A binary file whose header begins with "solid " is still binary.
        let mut b = binary(&tris);
        b[..12].copy_from_slice(b"solid binary");
        let got = read_stl(&temp("binary-solid.stl", &b)).unwrap();
        assert_eq!(got[1][0], V3::splat(1.0));
    }

    #[test]
    fn ascii_read_back() {
        let text = "solid test\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n      \
                    vertex 0 1 0\n    endloop\n  endfacet\n  facet normal 0 0 1\n    outer loop\n      vertex 1 0 0\n      \
                    vertex 1 1 0\n      vertex 0 1 2.5e-1\n    endloop\n  endfacet\nendsolid test\n";
        let got = read_stl(&temp("ascii.stl", text.as_bytes())).unwrap();
        assert_eq!(got.len(), 2);
        assert_eq!(got[1], [V3::X, V3::new(1.0, 1.0, 0.0), V3::new(0.0, 1.0, 0.25)]);
        // "solid" with no name.
        let bare = text.replacen("solid test", "solid", 1);
        assert_eq!(read_stl(&temp("ascii-bare.stl", bare.as_bytes())).unwrap(), got);
    }

    #[test]
    fn errors_name_the_file_and_the_problem() {
        let err = |name: &str, bytes: &[u8]| {
            let p = temp(name, bytes);
            let e = read_stl(&p).unwrap_err();
            assert!(e.contains(&p.display().to_string()), "{e}");
            e
        };
        let missing = std::env::temp_dir().join("grains-no-such-dir/none.stl");
        let e = read_stl(&missing).unwrap_err();
        assert!(e.contains("none.stl") && e.contains("no such file"), "{e}");
        assert!(err("empty.stl", b"").contains("empty"));
        assert!(err("text.stl", b"hello world").contains("not an STL file"));
        let e = err("bad-ascii.stl", b"solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 zero\n");
        assert!(e.contains("not a valid ASCII STL"), "{e}");
        assert!(err("no-facets.stl", b"solid x\nendsolid x\n").contains("no triangles"));
        let mut b = binary(&[tri([0.0; 3], [1.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0])]);
        assert!(err("nan.stl", &b).contains("not a finite number"));
        // Header announcing 5 triangles, one present.
        b[80] = 5;
        let e = err("truncated.stl", &b);
        assert!(e.contains("truncated") && e.contains("5 triangles"), "{e}");
        let zero = binary(&[]);
        assert!(err("zero.stl", &zero).contains("no triangles"));
    }
}
