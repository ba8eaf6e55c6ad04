//! `[[read]]`: particles from a file — CSV, a grains `.vtp` frame, or a LIGGGHTS `read_data` file.

use super::keys::Tbl;
use crate::scene::locate::range_message;
use crate::scene::particles::{MAX_COORD, MAX_RADIUS, MAX_SPEED, MAX_SPIN, MIN_RADIUS};
use crate::scene::{Material, ParticleInit, SceneError};

/// The particles read from one file.
#[derive(Debug, Default)]
struct Read {
    radius: Vec<f64>,
    position: Vec<[f64; 3]>,
    velocity: Vec<[f64; 3]>,
    angular_velocity: Vec<[f64; 3]>,
    /// Material index per particle (already checked against the scene's list).
    material: Vec<usize>,
    /// Extra report lines (LIGGGHTS box).
    notes: Vec<String>,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Format {
    Csv,
    Vtp,
    Liggghts,
}

/// Check one `[[read]]` table and add its particles; returns its report block.
pub(crate) fn read(
    t: &Tbl,
    label: &str,
    materials: &[Material],
    parts: &mut ParticleInit,
) -> Result<String, SceneError> {
    t.allow(&["file", "format", "material", "materials", "velocity"], "[[read]]")?;
    let file = t.string("file")?.ok_or_else(|| t.err("", "[[read]] needs `file`"))?;
    let path = t.ctx.path_of(file);
    let format = match t.string("format")? {
        Some("csv") => Format::Csv,
        Some("vtp") => Format::Vtp,
        Some("liggghts") => Format::Liggghts,
        Some(other) => {
            return Err(t.err("format", format!("unknown format `{other}`; allowed: csv, vtp, liggghts")));
        }
        None => {
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
            let stem = path.file_name().and_then(|e| e.to_str()).unwrap_or("");
            match ext.as_str() {
                "csv" => Format::Csv,
                "vtp" => Format::Vtp,
                "data" | "lmp" | "liggghts" => Format::Liggghts,
                _ if stem.starts_with("data.") => Format::Liggghts,
                _ => {
                    return Err(t.err(
                        "file",
                        format!(
                            "cannot tell the format of `{file}` from its name: give format = \"csv\", \"vtp\" or \
                             \"liggghts\" (defaults: .csv, .vtp; .data, .lmp and data.* are LIGGGHTS)"
                        ),
                    ));
                }
            }
        }
    };
    let mat_name = t.string("material")?.map(str::to_string);
    let material = t.ctx.material_index(&t.at("material"), &mat_name, materials)?;
    let type_names = t.strings("materials")?;
    if type_names.is_some() && format != Format::Liggghts {
        return Err(t.err("materials", "`materials` (one per atom type) is for LIGGGHTS files only"));
    }
    if type_names.is_some() && mat_name.is_some() {
        return Err(t.err("materials", "give `material` (every type) or `materials` (one per type), not both"));
    }
    let type_mats = match &type_names {
        None => None,
        Some(names) => Some(
            names
                .iter()
                .map(|n| t.ctx.material_index(&t.at("materials"), &Some(n.clone()), materials))
                .collect::<Result<Vec<usize>, _>>()?,
        ),
    };
    let velocity = t.vec3_within("velocity", MAX_SPEED, "m/s")?;
    let shown = path.display().to_string();
    let fail = |msg: String| t.err("file", msg);
    let mut r = match format {
        Format::Csv => {
            let text = std::fs::read_to_string(&path).map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
            read_csv(&text, &shown, materials, mat_name.as_ref().map(|_| material)).map_err(fail)?
        }
        Format::Vtp => {
            let bytes = std::fs::read(&path).map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
            read_vtp(&bytes, &shown, materials, mat_name.as_ref().map(|_| material)).map_err(fail)?
        }
        Format::Liggghts => {
            let text = std::fs::read_to_string(&path).map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
            read_liggghts(&text, &shown, materials, material, type_mats.as_deref()).map_err(fail)?
        }
    };
    if r.radius.is_empty() {
        return Err(fail(format!("{shown}: no particles in the file")));
    }
    if let Some(v) = velocity {
        r.velocity.iter_mut().for_each(|x| *x = v);
    }
    // Every value taken from the file must be one a run can use (issue 9, B13).
    for k in 0..r.radius.len() {
        let row = |what: String| fail(format!("{shown}: particle {k} of the file: {what}"));
        let rad = r.radius[k];
        if !(MIN_RADIUS..=MAX_RADIUS).contains(&rad) {
            return Err(row(range_message("radius", rad, MIN_RADIUS, MAX_RADIUS, "m")));
        }
        for (name, v, max, unit) in [
            ("position", r.position[k], MAX_COORD, "m"),
            ("velocity", r.velocity[k], MAX_SPEED, "m/s"),
            ("angular velocity", r.angular_velocity[k], MAX_SPIN, "rad/s"),
        ] {
            if let Some(x) = v.iter().find(|x| x.is_nan() || x.abs() > max) {
                return Err(row(format!("{name} {v:?}: {}", range_message(name, *x, -max, max, unit))));
            }
        }
    }
    let n = r.radius.len();
    parts.radius.extend_from_slice(&r.radius);
    parts.position.extend_from_slice(&r.position);
    parts.velocity.extend_from_slice(&r.velocity);
    parts.angular_velocity.extend_from_slice(&r.angular_velocity);
    parts.material.extend_from_slice(&r.material);
    parts.fixed.extend(std::iter::repeat_n(false, n));
    let fmt = match format {
        Format::Csv => "csv",
        Format::Vtp => "vtp",
        Format::Liggghts => "liggghts",
    };
    let mut text = format!("{label}: read {shown} ({fmt})\n  inserted: {}\n", super::sizes::sample_stats(&r.radius));
    for note in &r.notes {
        text.push_str(&format!("  {note}\n"));
    }
    Ok(text)
}

fn material_by_name(name: &str, materials: &[Material]) -> Result<usize, String> {
    materials.iter().position(|m| m.name == name).ok_or_else(|| {
        let names: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
        format!("no material named `{name}`; defined: {}", names.join(", "))
    })
}

/// A CSV file: a header row naming the columns, then one particle per row. Columns: x, y, z and radius
/// (or diameter), optional vx, vy, vz, wx, wy, wz and material (a name). `#` lines and blank lines are
/// skipped. `material`: the table's material overriding the file's column.
fn read_csv(text: &str, file: &str, materials: &[Material], material: Option<usize>) -> Result<Read, String> {
    const KNOWN: [&str; 12] = ["x", "y", "z", "radius", "diameter", "vx", "vy", "vz", "wx", "wy", "wz", "material"];
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (hline, header) = lines.next().ok_or_else(|| format!("{file}: empty file (a header row is needed)"))?;
    let cols: Vec<String> = header.split(',').map(|c| c.trim().trim_matches('"').to_ascii_lowercase()).collect();
    let mut at = std::collections::HashMap::new();
    for (j, c) in cols.iter().enumerate() {
        if !KNOWN.contains(&c.as_str()) {
            return Err(format!("{file}:{}: column {} `{c}` is not one of {}", hline + 1, j + 1, KNOWN.join(", ")));
        }
        if at.insert(c.clone(), j).is_some() {
            return Err(format!("{file}:{}: column `{c}` appears twice", hline + 1));
        }
    }
    for need in ["x", "y", "z"] {
        if !at.contains_key(need) {
            return Err(format!("{file}:{}: the header has no `{need}` column", hline + 1));
        }
    }
    let (size_col, scale) = match (at.get("radius"), at.get("diameter")) {
        (Some(&j), None) => (j, 1.0),
        (None, Some(&j)) => (j, 0.5),
        (Some(_), Some(_)) => {
            return Err(format!("{file}:{}: give a radius or a diameter column, not both", hline + 1))
        }
        (None, None) => return Err(format!("{file}:{}: the header needs a `radius` or `diameter` column", hline + 1)),
    };
    let mut r = Read::default();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(|c| c.trim()).collect();
        if cells.len() != cols.len() {
            return Err(format!("{file}:{}: {} values, but the header has {} columns", i + 1, cells.len(), cols.len()));
        }
        let num = |c: &str| -> Result<f64, String> {
            match at.get(c) {
                None => Ok(0.0),
                Some(&j) => match cells[j].parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => {
                        Err(format!("{file}:{}: column {} `{c}`: `{}` is not a finite number", i + 1, j + 1, cells[j]))
                    }
                },
            }
        };
        let rad = num(&cols[size_col])? * scale;
        if rad <= 0.0 {
            return Err(format!(
                "{file}:{}: column {} `{}`: must be > 0, got {}",
                i + 1,
                size_col + 1,
                cols[size_col],
                cells[size_col]
            ));
        }
        r.radius.push(rad);
        r.position.push([num("x")?, num("y")?, num("z")?]);
        r.velocity.push([num("vx")?, num("vy")?, num("vz")?]);
        r.angular_velocity.push([num("wx")?, num("wy")?, num("wz")?]);
        let m = match (material, at.get("material")) {
            (Some(m), _) => m,
            (None, Some(&j)) => material_by_name(cells[j].trim_matches('"'), materials)
                .map_err(|e| format!("{file}:{}: column {} `material`: {e}", i + 1, j + 1))?,
            (None, None) => 0,
        };
        r.material.push(m);
    }
    Ok(r)
}

/// One frame of a grains run (`particles/particles_NNNN.vtp`). Materials: the frame's indices, unless
/// `material` is given.
fn read_vtp(bytes: &[u8], file: &str, materials: &[Material], material: Option<usize>) -> Result<Read, String> {
    let f = crate::output::vtp::decode_particles_vtp(bytes).map_err(|e| format!("{file}: {e}"))?;
    let n = f.len();
    if f.radius.len() != n {
        return Err(format!("{file}: {} radii for {n} points", f.radius.len()));
    }
    let mut r = Read {
        radius: f.radius.clone(),
        position: f.position.clone(),
        velocity: f.velocity.clone(),
        angular_velocity: f.angular_velocity.clone(),
        ..Read::default()
    };
    if let Some((i, rad)) = r.radius.iter().enumerate().find(|(_, x)| !(x.is_finite() && **x > 0.0)) {
        return Err(format!("{file}: particle {i} has radius {rad}; radii must be > 0"));
    }
    for (what, v) in [("position", &r.position), ("velocity", &r.velocity), ("angular velocity", &r.angular_velocity)] {
        if let Some(i) = v.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
            return Err(format!("{file}: particle {i} has a {what} that is not finite: {:?}", v[i]));
        }
    }
    r.material = match material {
        Some(m) => vec![m; n],
        None => {
            let mut v = Vec::with_capacity(n);
            for (i, &m) in f.material.iter().enumerate() {
                if m as usize >= materials.len() {
                    return Err(format!(
                        "{file}: particle {i} has material index {m}, but the scene defines {} materials: give \
                         `material` or define them in the same order as the run that wrote the file",
                        materials.len()
                    ));
                }
                v.push(m as usize);
            }
            v.resize(n, 0);
            v
        }
    };
    r.notes.push(format!("frame at step {} time {:.6e} s", f.step, f.time));
    Ok(r)
}

/// A LIGGGHTS/LAMMPS `read_data` file, atom style granular (as `gen_lattice.py` writes it): header lines
/// (`N atoms`, `M atom types`, `xlo xhi`, …), an `Atoms` section of `id type diameter density x y z`
/// (image flags after them are ignored) and an optional `Velocities` section of `id vx vy vz wx wy wz`.
/// Type t is material `types[t − 1]`, or `material` for all when `types` is None. Each density must
/// equal its material's to 1e-9 relative.
fn read_liggghts(
    text: &str,
    file: &str,
    materials: &[Material],
    material: usize,
    types: Option<&[usize]>,
) -> Result<Read, String> {
    #[derive(PartialEq)]
    enum Sec {
        Header,
        Atoms,
        Velocities,
        Other,
    }
    let mut sec = Sec::Header;
    let mut r = Read::default();
    let mut n_atoms: Option<usize> = None;
    let mut n_types: Option<usize> = None;
    let mut ids: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    let mut vel_seen = Vec::new();
    let mut box_lines = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        if i == 0 {
            continue; // the title line
        }
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let tok: Vec<&str> = line.split_whitespace().collect();
        let first_is_num = tok[0].parse::<f64>().is_ok();
        if !first_is_num {
            sec = match tok[0] {
                "Atoms" => Sec::Atoms,
                "Velocities" => Sec::Velocities,
                _ => Sec::Other,
            };
            continue;
        }
        let bad = |what: &str| format!("{file}:{ln}: {what}: `{line}`");
        match sec {
            Sec::Header => {
                let rest = tok[1..].join(" ");
                if rest == "atoms" {
                    n_atoms = Some(tok[0].parse().map_err(|_| bad("the atom count must be an integer"))?);
                } else if rest == "atom types" {
                    n_types = Some(tok[0].parse().map_err(|_| bad("the type count must be an integer"))?);
                } else if tok.len() == 4 && ["xlo xhi", "ylo yhi", "zlo zhi"].contains(&tok[2..].join(" ").as_str()) {
                    box_lines.push(format!("{} {} [{}, {}]", &tok[2][..1], "box", tok[0], tok[1]));
                }
                // Other header lines (xy xz yz, bond counts, …) are not needed.
            }
            Sec::Atoms => {
                if tok.len() != 7 && tok.len() != 10 {
                    return Err(bad(&format!(
                        "an atom line of style granular has 7 values (id type diameter density x y z), got {}",
                        tok.len()
                    )));
                }
                let id: u64 = tok[0].parse().map_err(|_| bad("the atom id must be an integer"))?;
                let ty: usize = tok[1].parse().map_err(|_| bad("the atom type must be an integer"))?;
                let mut v = [0.0; 5];
                let names = ["diameter", "density", "x", "y", "z"];
                for k in 0..5 {
                    v[k] = tok[2 + k]
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| bad(&format!("{} `{}` is not a finite number", names[k], tok[2 + k])))?;
                }
                // The radius, half the diameter, must be > 0 too: 5e-324 halves to 0.
                if v[0] <= 0.0 || 0.5 * v[0] <= 0.0 {
                    return Err(bad(&format!("diameter must be > 0 (and its half, the radius, too), got {}", tok[2])));
                }
                if ty == 0 || n_types.is_some_and(|n| ty > n) {
                    return Err(bad(&format!("atom type {ty} is outside 1..={}", n_types.unwrap_or(0))));
                }
                let m = match types {
                    None => material,
                    Some(list) => *list.get(ty - 1).ok_or_else(|| {
                        bad(&format!("atom type {ty}, but `materials` names only {} types", list.len()))
                    })?,
                };
                let rho = materials[m].density;
                if (v[1] - rho).abs() > 1e-9 * rho {
                    return Err(bad(&format!(
                        "density {} differs from material `{}`'s density {rho} (type {ty})",
                        tok[3], materials[m].name
                    )));
                }
                if ids.insert(id, r.radius.len()).is_some() {
                    return Err(bad(&format!("atom id {id} appears twice")));
                }
                r.radius.push(0.5 * v[0]);
                r.position.push([v[2], v[3], v[4]]);
                r.velocity.push([0.0; 3]);
                r.angular_velocity.push([0.0; 3]);
                r.material.push(m);
            }
            Sec::Velocities => {
                if tok.len() != 7 {
                    return Err(bad(&format!(
                        "a velocity line of style granular has 7 values (id vx vy vz wx wy wz), got {}",
                        tok.len()
                    )));
                }
                let id: u64 = tok[0].parse().map_err(|_| bad("the atom id must be an integer"))?;
                let &k = ids.get(&id).ok_or_else(|| bad(&format!("atom id {id} has no line in Atoms before")))?;
                let mut v = [0.0; 6];
                for j in 0..6 {
                    v[j] = tok[1 + j]
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| bad(&format!("`{}` is not a finite number", tok[1 + j])))?;
                }
                r.velocity[k] = [v[0], v[1], v[2]];
                r.angular_velocity[k] = [v[3], v[4], v[5]];
                vel_seen.push(id);
            }
            Sec::Other => {}
        }
    }
    if let Some(n) = n_atoms {
        if n != r.radius.len() {
            return Err(format!("{file}: the header says {n} atoms, the Atoms section has {}", r.radius.len()));
        }
    }
    if !box_lines.is_empty() {
        r.notes.push(format!("{} (from the header; not used)", box_lines.join(", ")));
    }
    if !vel_seen.is_empty() && vel_seen.len() != r.radius.len() {
        r.notes.push(format!(
            "Velocities gave {} of {} atoms; the others start at rest",
            vel_seen.len(),
            r.radius.len()
        ));
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::super::fill::tests::HEAD;
    use crate::scene::Scene;

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("grains-read-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn csv_reads_back() {
        let dir = tmp("csv");
        std::fs::write(
            dir.join("p.csv"),
            "# two spheres\nx, y, z, diameter, vx, vy, vz, material\n0,0,1e-2,2e-3,0.5,0,-1,steel\n3e-3,0,1e-2,1e-3,0,0,0,glass\n",
        )
        .unwrap();
        let text = format!(
            "{HEAD}\n[[material]]\nname = \"steel\"\ndensity = 7800.0\nnormal_stiffness = 1e5\nrestitution = 0.5\n\
             sliding_friction = 0.3\n[[read]]\nfile = \"p.csv\"\n"
        );
        let s = Scene::parse_in(&text, "test.toml", &dir).unwrap();
        let p = &s.particles;
        // Exactly the numbers written (decimal → f64 parse, no arithmetic but the exact halving).
        assert_eq!(p.radius, vec![1e-3, 5e-4]);
        assert_eq!(p.position, vec![[0.0, 0.0, 1e-2], [3e-3, 0.0, 1e-2]]);
        assert_eq!(p.velocity, vec![[0.5, 0.0, -1.0], [0.0; 3]]);
        assert_eq!(p.material, vec![1, 0]);
        assert!(s.size_report.contains("read[0]: read"), "{}", s.size_report);
    }

    #[test]
    fn csv_bad_line_named() {
        let dir = tmp("csvbad");
        std::fs::write(dir.join("p.csv"), "x,y,z,radius\n0,0,0,1e-3\n1e-2,0,abc,1e-3\n").unwrap();
        let text = format!("{HEAD}\n[[read]]\nfile = \"p.csv\"\n");
        let e = Scene::parse_in(&text, "test.toml", &dir).unwrap_err();
        assert_eq!(e.key, "read[0].file");
        assert!(e.message.contains("p.csv:3: column 3 `z`: `abc` is not a finite number"), "{e}");
    }

    /// Write atoms exactly as `shared/peers/gen_lattice.py` does (its f-strings, %.10g as Rust's `{}`
    /// of the same values, which are short enough to print exactly).
    fn gen_lattice_like(pts: &[[f64; 6]], rho: f64) -> String {
        let (lx, ly, lz) = (0.0042, 0.0021, 0.0041);
        let mut s = format!(
            "LIGGGHTS data file: {} spheres, sc lattice a=2.1mm, seed 12345\n\n{} atoms\n2 atom types\n\n",
            pts.len(),
            pts.len()
        );
        s += &format!("0.0 {lx} xlo xhi\n0.0 {ly} ylo yhi\n0.0 {lz} zlo zhi\n\nAtoms\n\n");
        for (n, p) in pts.iter().enumerate() {
            s += &format!("{} 1 0.002 {rho} {} {} {}\n", n + 1, p[0], p[1], p[2]);
        }
        s += "\nVelocities\n\n";
        for (n, p) in pts.iter().enumerate() {
            s += &format!("{} {} {} {} 0 0 0\n", n + 1, p[3], p[4], p[5]);
        }
        s
    }

    #[test]
    fn liggghts_reads_back() {
        let dir = tmp("lig");
        let pts = [[0.00105, 0.00105, 0.00105, 0.0123, -0.0456, 0.0789], [0.00315, 0.00105, 0.00105, -0.1, 0.05, 0.0]];
        std::fs::write(dir.join("bench.data"), gen_lattice_like(&pts, 2500.0)).unwrap();
        let text = format!("{HEAD}\n[[read]]\nfile = \"bench.data\"\n");
        let s = Scene::parse_in(&text, "test.toml", &dir).unwrap();
        let p = &s.particles;
        assert_eq!(p.radius, vec![0.001, 0.001]);
        for (k, q) in pts.iter().enumerate() {
            assert_eq!(p.position[k], [q[0], q[1], q[2]]);
            assert_eq!(p.velocity[k], [q[3], q[4], q[5]]);
            assert_eq!(p.angular_velocity[k], [0.0; 3]);
        }
        assert!(s.size_report.contains("x box [0.0, 0.0042]"), "{}", s.size_report);
        // A density that is not the material's: the line and both values.
        std::fs::write(dir.join("bad.data"), gen_lattice_like(&pts, 2600.0)).unwrap();
        let text = format!("{HEAD}\n[[read]]\nfile = \"bad.data\"\n");
        let e = Scene::parse_in(&text, "test.toml", &dir).unwrap_err();
        assert!(e.message.contains("bad.data:12:") && e.message.contains("2600") && e.message.contains("2500"), "{e}");
    }

    #[test]
    fn liggghts_types_map_to_materials() {
        let dir = tmp("ligtypes");
        let data = "title\n\n2 atoms\n2 atom types\n\nAtoms\n\n1 1 0.002 2500 0 0 0\n2 2 0.004 7800 0.01 0 0\n";
        std::fs::write(dir.join("t.data"), data).unwrap();
        let text = format!(
            "{HEAD}\n[[material]]\nname = \"steel\"\ndensity = 7800.0\nnormal_stiffness = 1e5\nrestitution = 0.5\n\
             sliding_friction = 0.3\n[[read]]\nfile = \"t.data\"\nmaterials = [\"glass\", \"steel\"]\n"
        );
        let s = Scene::parse_in(&text, "test.toml", &dir).unwrap();
        assert_eq!(s.particles.material, vec![0, 1]);
        assert_eq!(s.particles.radius, vec![0.001, 0.002]);
        // Without `materials` type 2 is glass, whose density 2500 ≠ 7800.
        let text = format!(
            "{HEAD}\n[[material]]\nname = \"steel\"\ndensity = 7800.0\nnormal_stiffness = 1e5\nrestitution = 0.5\n\
             sliding_friction = 0.3\n[[read]]\nfile = \"t.data\"\n"
        );
        let e = Scene::parse_in(&text, "test.toml", &dir).unwrap_err();
        assert!(e.message.contains("t.data:9:"), "{e}");
    }

    #[test]
    fn vtp_frame_reads_back() {
        let dir = tmp("vtp");
        let f = crate::frame::Frame {
            step: 40,
            time: 4e-5,
            id: vec![0, 1],
            radius: vec![1e-3, 1.5e-3],
            position: vec![[0.0, 0.0, 0.01], [0.004, 0.001, 0.01]],
            velocity: vec![[0.1, -0.2, 0.3], [0.0, 0.0, -1.0]],
            angular_velocity: vec![[1.0, 2.0, 3.0], [0.0; 3]],
            orientation: vec![[1.0, 0.0, 0.0, 0.0]; 2],
            force: vec![[0.0; 3]; 2],
            n_contacts: vec![0, 0],
            material: vec![1, 0],
        };
        crate::output::vtp::write_particles_vtp(&dir.join("particles_0040.vtp"), &f, true).unwrap();
        let text = format!(
            "{HEAD}\n[[material]]\nname = \"steel\"\ndensity = 7800.0\nnormal_stiffness = 1e5\nrestitution = 0.5\n\
             sliding_friction = 0.3\n[[read]]\nfile = \"particles_0040.vtp\"\n"
        );
        let s = Scene::parse_in(&text, "test.toml", &dir).unwrap();
        let p = &s.particles;
        // The writer stores f64 (or f32: then to 1e-7 relative); compare to 1e-7 relative.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-7 * b.abs().max(1e-12);
        for k in 0..2 {
            assert!(close(p.radius[k], f.radius[k]));
            for j in 0..3 {
                assert!(close(p.position[k][j], f.position[k][j]));
                assert!(close(p.velocity[k][j], f.velocity[k][j]));
                assert!(close(p.angular_velocity[k][j], f.angular_velocity[k][j]));
            }
        }
        assert_eq!(p.material, vec![1, 0]);
        assert!(s.size_report.contains("frame at step 40"), "{}", s.size_report);
        // `material` overrides the frame's indices.
        let text = format!("{HEAD}\n[[read]]\nfile = \"particles_0040.vtp\"\nmaterial = \"glass\"\n");
        assert_eq!(Scene::parse_in(&text, "test.toml", &dir).unwrap().particles.material, vec![0, 0]);
        // Without it, index 1 needs a second material.
        let text = format!("{HEAD}\n[[read]]\nfile = \"particles_0040.vtp\"\n");
        let e = Scene::parse_in(&text, "test.toml", &dir).unwrap_err();
        assert!(e.message.contains("material index 1"), "{e}");
    }
}
