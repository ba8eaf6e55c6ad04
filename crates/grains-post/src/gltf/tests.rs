use super::*;

/// A GLB read back by the layout of the glTF 2.0 specification, section 4.4 (independent of the
/// writer): the JSON and the BIN chunk.
struct Parsed {
    json: Value,
    bin: Vec<u8>,
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

fn parse_glb(b: &[u8]) -> Parsed {
    assert_eq!(&b[0..4], b"glTF", "magic");
    assert_eq!(u32_at(b, 4), 2, "version");
    assert_eq!(u32_at(b, 8) as usize, b.len(), "header length = file length");
    let jlen = u32_at(b, 12) as usize;
    assert_eq!(&b[16..20], b"JSON");
    assert_eq!(jlen % 4, 0, "JSON chunk padded to 4 bytes");
    let json: Value = serde_json::from_slice(&b[20..20 + jlen]).expect("JSON chunk is valid JSON");
    let at = 20 + jlen;
    let blen = u32_at(b, at) as usize;
    assert_eq!(&b[at + 4..at + 8], b"BIN\0");
    assert_eq!(blen % 4, 0, "BIN chunk padded to 4 bytes");
    assert_eq!(at + 8 + blen, b.len(), "BIN chunk ends the file");
    let bin = b[at + 8..at + 8 + blen].to_vec();
    let buf_len = json["buffers"][0]["byteLength"].as_u64().unwrap() as usize;
    assert!(buf_len <= blen && blen - buf_len <= 3, "buffer byteLength {buf_len} vs chunk {blen}");
    Parsed { json, bin }
}

impl Parsed {
    fn ncomp(t: &str) -> usize {
        match t {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            _ => panic!("type {t}"),
        }
    }

    /// The float values of accessor `a`, checking that it lies inside its buffer view.
    fn floats(&self, a: usize) -> Vec<f32> {
        let acc = &self.json["accessors"][a];
        assert_eq!(acc["componentType"], 5126);
        let view = &self.json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
        let off = view["byteOffset"].as_u64().unwrap_or(0) as usize + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
        let n = acc["count"].as_u64().unwrap() as usize * Self::ncomp(acc["type"].as_str().unwrap());
        assert!(n * 4 <= view["byteLength"].as_u64().unwrap() as usize, "accessor {a} overruns its view");
        assert_eq!(off % 4, 0, "accessor {a} aligned");
        (0..n).map(|k| f32::from_le_bytes(self.bin[off + 4 * k..off + 4 * k + 4].try_into().unwrap())).collect()
    }
}

/// A small synthetic run: particle i at (0.1 i + 0.5 t, 0.01 + 0.001 i, −0.02 i), rotating about z
/// at angle 10 t (rad), radius 0.01 (1 + i) m; frames at t = 0, 0.01, …
fn synthetic_frames(n: usize, nf: usize) -> Vec<Frame> {
    (0..nf)
        .map(|k| {
            let t = k as f64 * 0.01;
            let half = 0.5 * 10.0 * t;
            // Alternate the sign of the stored quaternion: the exporter must undo that.
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            Frame {
                step: k as u64 * 100,
                time: t,
                id: (0..n as u64).collect(),
                radius: (0..n).map(|i| 0.01 * (1 + i) as f64).collect(),
                position: (0..n)
                    .map(|i| [0.1 * i as f64 + 0.5 * t, 0.01 + 0.001 * i as f64, -0.02 * i as f64])
                    .collect(),
                velocity: vec![[0.5, 0.0, 0.0]; n],
                angular_velocity: vec![[0.0, 0.0, 10.0]; n],
                orientation: vec![[s * half.cos(), 0.0, 0.0, s * half.sin()]; n],
                force: vec![[0.0; 3]; n],
                n_contacts: vec![1; n],
                material: (0..n as u32).map(|i| i % 2).collect(),
            }
        })
        .collect()
}

fn track_of(frames: &[Frame]) -> Track {
    let mut t = Track::new(&frames[0], frames.len()).unwrap();
    for f in &frames[1..] {
        t.push(f).unwrap();
    }
    t
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grains-gltf-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn glb_reads_back_as_the_spec_lays_it_out() {
    let frames = synthetic_frames(3, 21);
    let track = track_of(&frames);
    let floor = WallShape::Plane { point: [0.0; 3], normal: [0.0, 1.0, 0.0] };
    let opts = SceneOptions { speed: 0.5, walls: vec![floor], ..SceneOptions::default() };
    let dir = temp("readback");
    let path = dir.join("scene.glb");
    let summary = write_scene(&track, &opts, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(summary.bytes as usize, bytes.len());
    let g = parse_glb(&bytes);
    let j = &g.json;
    assert_eq!(j["asset"]["version"], "2.0");
    assert!(j["extensionsUsed"].as_array().unwrap().contains(&json!("KHR_lights_punctual")));

    // Every buffer view inside the buffer.
    let buf_len = j["buffers"][0]["byteLength"].as_u64().unwrap();
    for v in j["bufferViews"].as_array().unwrap() {
        assert!(v["byteOffset"].as_u64().unwrap() + v["byteLength"].as_u64().unwrap() <= buf_len);
        assert!(v.get("byteStride").is_none());
    }
    // Every POSITION accessor has min and max (spec 3.7.2.1), and they bound its data.
    for m in j["meshes"].as_array().unwrap() {
        let a = m["primitives"][0]["attributes"]["POSITION"].as_u64().unwrap() as usize;
        let acc = &j["accessors"][a];
        let (lo, hi) = (acc["min"].as_array().expect("POSITION min"), acc["max"].as_array().expect("POSITION max"));
        let data = g.floats(a);
        for (k, v) in data.iter().enumerate() {
            assert!(*v as f64 >= lo[k % 3].as_f64().unwrap() && *v as f64 <= hi[k % 3].as_f64().unwrap());
        }
    }
    // The particles share one sphere mesh per material (materials 0 and 1 here): 2 sphere meshes.
    let nodes = j["nodes"].as_array().unwrap();
    let pmesh: Vec<u64> = nodes[..3].iter().map(|n| n["mesh"].as_u64().unwrap()).collect();
    assert_eq!(pmesh[0], pmesh[2]);
    assert_ne!(pmesh[0], pmesh[1]);
    // Unit sphere: POSITION min/max are −1 and 1 on every axis (the mesh has points on each axis).
    let sphere_pos =
        &j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["POSITION"].as_u64().unwrap() as usize];
    assert_eq!(sphere_pos["min"], json!([-1.0, -1.0, -1.0]));
    assert_eq!(sphere_pos["max"], json!([1.0, 1.0, 1.0]));

    // Animation: 2 channels a particle, LINEAR, keys at every frame, times = t / speed.
    let anim = &j["animations"][0];
    let channels = anim["channels"].as_array().unwrap();
    assert_eq!(channels.len(), 6);
    for (ci, ch) in channels.iter().enumerate() {
        let s = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
        assert_eq!(s["interpolation"], "LINEAR");
        let input = &j["accessors"][s["input"].as_u64().unwrap() as usize];
        assert_eq!(input["count"], 21, "channel {ci} input count = frames");
        assert_eq!(j["accessors"][s["output"].as_u64().unwrap() as usize]["count"], 21, "output count = frames");
        // Input accessors need min and max (spec 3.11): the first and last key times, 0 and 0.2 s / 0.5.
        assert_eq!(input["min"][0].as_f64().unwrap(), 0.0);
        assert_eq!(input["max"][0].as_f64().unwrap(), (0.2f64 / 0.5) as f32 as f64);
    }
    let times = g.floats(anim["samplers"][0]["input"].as_u64().unwrap() as usize);
    for (k, t) in times.iter().enumerate() {
        assert_eq!(*t, (k as f64 * 0.01 / 0.5) as f32);
    }

    for (i, node) in nodes[..3].iter().enumerate() {
        assert_eq!(node["name"], format!("particle_{i}"));
        let r = 0.01 * (1 + i) as f64;
        assert_eq!(node["scale"], json!([r, r, r]));
        let ch_t = channels.iter().find(|c| c["target"]["node"] == i && c["target"]["path"] == "translation").unwrap();
        let ch_r = channels.iter().find(|c| c["target"]["node"] == i && c["target"]["path"] == "rotation").unwrap();
        let out =
            |c: &Value| anim["samplers"][c["sampler"].as_u64().unwrap() as usize]["output"].as_u64().unwrap() as usize;
        let tr = g.floats(out(ch_t));
        let last = frames[20].position[i];
        // The last key is the last frame's position, exactly in single precision.
        assert_eq!(&tr[60..63], &last.map(|c| c as f32)[..]);
        // The first key is also the node's rest translation.
        assert_eq!(node["translation"], json!(frames[0].position[i].map(|c| c as f32)));
        // Rotation about z by 10 t rad: glTF [x, y, z, w] = [0, 0, sin 5t, cos 5t], signs continuous
        // although the frames alternate q and −q.
        let ro = g.floats(out(ch_r));
        for k in 0..21 {
            let h = 5.0 * k as f64 * 0.01;
            let q = &ro[4 * k..4 * k + 4];
            assert!(q[0].abs() < 1e-7 && q[1].abs() < 1e-7, "key {k}: {q:?}");
            assert!((q[2] as f64 - h.sin()).abs() < 1e-6 && (q[3] as f64 - h.cos()).abs() < 1e-6, "key {k}: {q:?}");
        }
    }

    // Camera and sun nodes, and the light they name.
    let cam = nodes.iter().find(|n| n.get("camera").is_some()).expect("camera node");
    assert_eq!(cam["rotation"], json!([0.0, 0.0, 0.0, 1.0]), "camera looks along −z");
    let sun = nodes.iter().find(|n| n.get("extensions").is_some()).expect("sun node");
    assert_eq!(sun["extensions"]["KHR_lights_punctual"]["light"], 0);
    assert_eq!(j["extensions"]["KHR_lights_punctual"]["lights"][0]["type"], "directional");
    // The scene lists every node once.
    assert_eq!(j["scenes"][0]["nodes"].as_array().unwrap().len(), nodes.len());

    // The embedded texture is the PNG checker.
    let img = &j["images"][0];
    assert_eq!(img["mimeType"], "image/png");
    let v = &j["bufferViews"][img["bufferView"].as_u64().unwrap() as usize];
    let off = v["byteOffset"].as_u64().unwrap() as usize;
    let png = &g.bin[off..off + v["byteLength"].as_u64().unwrap() as usize];
    let tex = image::load_from_memory(png).unwrap().to_rgb8();
    assert_eq!(tex.dimensions(), TEXTURE_SIZE);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sphere_is_closed_unit_and_faces_outwards() {
    let (s, r) = (12u32, 6u32);
    let (pos, uv, idx) = uv_sphere(s, r);
    assert_eq!(pos.len(), ((s + 1) * (r + 1)) as usize);
    assert_eq!(uv.len(), pos.len());
    // Two triangles a quad, less one in each of the two rings at the poles.
    assert_eq!(idx.len(), 3 * (2 * s * r - 2 * s) as usize);
    for p in &pos {
        let n = (p[0] as f64).hypot(p[1] as f64).hypot(p[2] as f64);
        assert!((n - 1.0).abs() < 1e-6, "{p:?}");
    }
    let f = |p: [f32; 3]| p.map(|c| c as f64);
    let mut area = 0.0;
    for t in idx.chunks(3) {
        let (a, b, c) = (f(pos[t[0] as usize]), f(pos[t[1] as usize]), f(pos[t[2] as usize]));
        let nrm = cross([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
        let centroid = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0];
        // Counter-clockwise seen from outside (glTF front faces, spec 3.7.2.1): normal points out.
        assert!(dot(nrm, centroid) > 0.0, "triangle {t:?} faces inwards or is degenerate");
        area += 0.5 * dot(nrm, nrm).sqrt();
    }
    // A 12 × 6 polyhedron inscribed in the unit sphere: area below 4π and within 10 % of it.
    let sphere = 4.0 * std::f64::consts::PI;
    assert!(area < sphere && area > 0.9 * sphere, "area {area}");
    // Texture coordinates: u runs 0..1 around (doubled seam), v 0 at +y to 1 at −y.
    assert_eq!(uv[0], [0.0, 0.0]);
    assert_eq!(uv[s as usize], [1.0, 0.0]);
    assert_eq!(*uv.last().unwrap(), [1.0, 1.0]);
    assert_eq!(pos[0], [0.0, 1.0, 0.0]);
}

/// Rotate `v` by the unit quaternion `q = [x, y, z, w]` (v' = q v q*).
fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let u = [q[0], q[1], q[2]];
    let w = q[3];
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [v[0] + w * t[0] + ut[0], v[1] + w * t[1] + ut[1], v[2] + w * t[2] + ut[2]]
}

#[test]
fn look_rotation_points_minus_z_along_forward() {
    for (fwd, up) in [
        ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.35, -1.0, -0.6], [0.0, 1.0, 0.0]),
        ([0.0, -1.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
    ] {
        let q = look_rotation(fwd, up);
        let got = rotate(q, [0.0, 0.0, -1.0]);
        let want = norm3(fwd);
        for a in 0..3 {
            assert!((got[a] - want[a]).abs() < 1e-12, "{fwd:?}: {got:?}");
        }
        // Local +y stays in the plane of forward and up, on up's side (unless they are parallel).
        let y = rotate(q, [0.0, 1.0, 0.0]);
        assert!(dot(y, want).abs() < 1e-12);
        if dot(cross(want, up), cross(want, up)) > 1e-12 {
            assert!(dot(y, up) > 0.0);
        }
    }
    // The tutorial's scene camera (eye (0.026, 0.01, 0.12), looking at (0.026, 0.01, 0)) needs no rotation.
    let cam = Camera { position: [0.026, 0.01, 0.12], look_at: [0.026, 0.01, 0.0], up: [0.0, 1.0, 0.0], fov_deg: 40.0 };
    let pose = scene_camera(&cam, [0.0; 3], [0.05, 0.02, 0.01]);
    for (a, b) in pose.rotation.iter().zip([0.0, 0.0, 0.0, 1.0]) {
        assert!((a - b).abs() < 1e-12);
    }
    assert!((pose.yfov - 40f64.to_radians()).abs() < 1e-15);
}

#[test]
fn framing_camera_fits_the_tutorial_run() {
    // The tutorial's sphere (r = 0.01 m) rolls from x = 0 to 0.0521 m on y = 0.01 m:
    // box x −0.01..0.0621, y 0..0.02, z −0.01..0.01. At 16:9 the width decides:
    // half height = 1.15 × 0.03605 / (16/9) = 0.0233195 m; distance = that / tan 20° = 0.0640697 m.
    let pose = framing_camera([-0.01, 0.0, -0.01], [0.0621, 0.02, 0.01], 16.0 / 9.0);
    assert!((pose.position[0] - 0.02605).abs() < 1e-12 && (pose.position[1] - 0.01).abs() < 1e-12);
    let want_z = 0.01 + 1.15 * 0.03605 / (16.0 / 9.0) / (20f64.to_radians()).tan();
    assert!((pose.position[2] - want_z).abs() < 1e-9, "{} vs {want_z}", pose.position[2]);
    // The box's right edge on its front face is inside the horizontal half-angle.
    let half_w = (pose.yfov / 2.0).tan() * 16.0 / 9.0;
    let edge = (0.0621 - pose.position[0]) / (pose.position[2] - 0.01);
    assert!(edge < half_w && edge > 0.8 * half_w, "{edge} vs {half_w}");
    assert!(pose.znear < pose.position[2] - 0.01 && pose.zfar > pose.position[2] + 0.01);
}

#[test]
fn missing_particles_hold_their_last_pose() {
    let mut frames = synthetic_frames(3, 4);
    // Frame 2 lacks particle 1 and lists the others in another order.
    let f = &mut frames[2];
    f.id = vec![2, 0];
    f.position = vec![[9.0, 9.0, 9.0], [7.0, 7.0, 7.0]];
    f.orientation = vec![[1.0, 0.0, 0.0, 0.0]; 2];
    f.radius.truncate(2);
    let t = track_of(&frames);
    assert_eq!(t.missing, 1);
    let nf = 4;
    let at = |i: usize, k: usize| &t.translation[(i * nf + k) * 3..(i * nf + k) * 3 + 3];
    assert_eq!(at(0, 2), &[7.0f32, 7.0, 7.0]);
    assert_eq!(at(2, 2), &[9.0f32, 9.0, 9.0]);
    assert_eq!(at(1, 2), at(1, 1));
    assert_eq!(at(1, 3), &frames[3].position[1].map(|c| c as f32)[..]);
}

#[test]
fn frames_kept_with_every() {
    assert_eq!(kept_frames(301, 100), vec![0, 100, 200, 300]);
    assert_eq!(kept_frames(10, 4), vec![0, 4, 8, 9]);
    assert_eq!(kept_frames(1, 3), vec![0]);
    assert_eq!(kept_frames(0, 3), Vec::<usize>::new());
}

#[test]
fn bad_times_and_speed_are_errors() {
    let mut frames = synthetic_frames(1, 3);
    frames[2].time = frames[1].time;
    let t = track_of(&frames);
    let dir = temp("badtimes");
    let e = write_scene(&t, &SceneOptions::default(), &dir.join("s.glb")).unwrap_err().to_string();
    assert!(e.contains("frames 1 and 2"), "{e}");
    assert!(!dir.join("s.glb").exists(), "no file on error");
    let t = track_of(&synthetic_frames(1, 3));
    let e = write_scene(&t, &SceneOptions { speed: 0.0, ..SceneOptions::default() }, &dir.join("s.glb")).unwrap_err();
    assert!(e.to_string().contains("--speed"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn checker_texture_squares() {
    let tex = image::load_from_memory(&checker_png().unwrap()).unwrap().to_rgb8();
    // 512 / 8 = 64 px squares across, 256 / 4 = 64 px down.
    assert_eq!(tex.get_pixel(0, 0).0, CHECKER_COLOURS[0]);
    assert_eq!(tex.get_pixel(63, 63).0, CHECKER_COLOURS[0]);
    assert_eq!(tex.get_pixel(64, 0).0, CHECKER_COLOURS[1]);
    assert_eq!(tex.get_pixel(0, 64).0, CHECKER_COLOURS[1]);
    assert_eq!(tex.get_pixel(64, 64).0, CHECKER_COLOURS[0]);
}

#[test]
fn open_py_is_filled_in_and_parses() {
    assert_eq!(blender_engine("workbench"), Some("BLENDER_WORKBENCH"));
    assert_eq!(blender_engine("BLENDER_EEVEE"), Some("BLENDER_EEVEE"));
    assert_eq!(blender_engine("cycles"), Some("CYCLES"));
    assert_eq!(blender_engine("povray"), None);
    let info = json!({"size": 0.07, "radius": 0.01, "colors": null, "mp4": "it's.mp4"});
    let py = open_py(50, 320, 180, "BLENDER_WORKBENCH", 0.25, Path::new("/tmp/run"), &info);
    assert!(!py.contains('@'), "placeholder left in open.py");
    assert!(
        py.contains("FPS = 50\n")
            && py.contains("WIDTH, HEIGHT = 320, 180\n")
            && py.contains("ENGINE = \"BLENDER_WORKBENCH\"")
    );
    assert!(py.contains("numpy.bool = bool"));
    assert!(py.contains(r#"INFO = json.loads('{"colors":null,"mp4":"it\'s.mp4","radius":0.01,"size":0.07}')"#), "{py}");
    // Python's own parser, where there is one: the script must at least be valid Python.
    let dir = temp("openpy");
    let f = dir.join("open.py");
    std::fs::write(&f, &py).unwrap();
    if let Ok(out) = std::process::Command::new("python3")
        .arg("-c")
        .arg("import ast,sys; ast.parse(open(sys.argv[1]).read())")
        .arg(&f)
        .output()
    {
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Index values of accessor `a` (UNSIGNED_SHORT or UNSIGNED_INT), read by the spec's layout.
fn indices(g: &Parsed, a: usize) -> Vec<u32> {
    let acc = &g.json["accessors"][a];
    let view = &g.json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    let off = view["byteOffset"].as_u64().unwrap_or(0) as usize + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
    let n = acc["count"].as_u64().unwrap() as usize;
    match acc["componentType"].as_u64().unwrap() {
        5123 => {
            (0..n).map(|k| u16::from_le_bytes(g.bin[off + 2 * k..off + 2 * k + 2].try_into().unwrap()) as u32).collect()
        }
        5125 => (0..n).map(|k| u32_at(&g.bin, off + 4 * k)).collect(),
        t => panic!("index component type {t}"),
    }
}

#[test]
fn mesh_walls_become_one_mesh_each_with_their_vertices_and_triangles() {
    // Walls: a floor plane, a closed box 0.2 × 0.1 × 0.3 m (8 vertices, 12 triangles) and a square
    // of two triangles (4 vertices). By the spec's layout the GLB must hold one mesh per wall,
    // named after its index: the plane a 4-corner quad, the box 8 positions and 36 indices, the
    // square 4 positions and 6 indices, positions equal to the input in single precision.
    let frames = synthetic_frames(2, 3);
    let track = track_of(&frames);
    let bx: Vec<[f64; 3]> =
        (0..8).map(|c| [0.2 * (c & 1) as f64, 0.1 * ((c >> 1) & 1) as f64, 0.3 * (c >> 2) as f64]).collect();
    let box_tris: Vec<[u32; 3]> = vec![
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];
    let sq = vec![[0.0, 0.5, 0.0], [1.0, 0.5, 0.0], [1.0, 0.5, 1.0], [0.0, 0.5, 1.0]];
    let walls = vec![
        WallShape::Plane { point: [0.0; 3], normal: [0.0, 1.0, 0.0] },
        WallShape::Mesh { vertices: bx.clone(), triangles: box_tris.clone() },
        WallShape::Mesh { vertices: sq.clone(), triangles: vec![[0, 1, 2], [0, 2, 3]] },
    ];
    let dir = temp("mesh-walls");
    let path = dir.join("scene.glb");
    let opts = SceneOptions { walls: walls.clone(), walls_move: true, ..SceneOptions::default() };
    let summary = write_scene(&track, &opts, &path).unwrap();
    assert_eq!(summary.n_walls, 3);
    assert!(summary.walls_note.as_deref().unwrap().contains("start position"));
    let g = parse_glb(&std::fs::read(&path).unwrap());
    let j = &g.json;
    let node = |name: &str| j["nodes"].as_array().unwrap().iter().find(|n| n["name"] == name).cloned();
    let prim = |k: usize| {
        let n = node(&format!("wall_{k}")).unwrap_or_else(|| panic!("no node wall_{k}"));
        j["meshes"][n["mesh"].as_u64().unwrap() as usize]["primitives"][0].clone()
    };
    let pos = |p: &Value| g.floats(p["attributes"]["POSITION"].as_u64().unwrap() as usize);
    // The plane's face: the floor cut to the region (a convex polygon, here a quad).
    assert_eq!(pos(&prim(0)).len(), 4 * 3, "plane: a quad");
    for (k, verts, tris) in [(1, &bx, &box_tris), (2, &sq, &vec![[0, 1, 2], [0, 2, 3]])] {
        let p = prim(k);
        assert_eq!(p["mode"], 4, "triangles");
        let expect: Vec<f32> = verts.iter().flatten().map(|&x| x as f32).collect();
        assert_eq!(pos(&p), expect, "wall {k} vertices");
        let idx = indices(&g, p["indices"].as_u64().unwrap() as usize);
        // The same triangles, each wound to face the particles (their first frame's centre).
        let want = face_towards(verts, tris, particles_centre(&track).unwrap());
        assert_eq!(idx, want.iter().flatten().copied().collect::<Vec<u32>>(), "wall {k} triangles");
        assert_ne!(j["materials"][p["material"].as_u64().unwrap() as usize]["doubleSided"], true);
    }
    // Static walls: no animation channel targets a wall node.
    let wall_nodes: Vec<usize> = (0..j["nodes"].as_array().unwrap().len())
        .filter(|&i| j["nodes"][i]["name"].as_str().unwrap().starts_with("wall_"))
        .collect();
    assert_eq!(wall_nodes.len(), 3);
    for ch in j["animations"][0]["channels"].as_array().unwrap() {
        assert!(!wall_nodes.contains(&(ch["target"]["node"].as_u64().unwrap() as usize)));
    }
    // Walls that do not move: no note.
    let still = write_scene(&track, &SceneOptions { walls, ..SceneOptions::default() }, &path).unwrap();
    assert_eq!(still.walls_note, None);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_moving_wall_is_keyed_at_every_frame_with_its_rigid_motion() {
    // Expectation: a wall translated by (0, 0.01 k, 0) m and turned by 0.1 k rad about z at frame k
    // gets translation and rotation channels on its node holding exactly those keys (f32), and no note.
    let frames = synthetic_frames(2, 3);
    let track = track_of(&frames);
    let nf = track.times.len();
    let sq = vec![[0.0, 0.5, 0.0], [1.0, 0.5, 0.0], [1.0, 0.5, 1.0], [0.0, 0.5, 1.0]];
    let poses: Vec<([f64; 3], [f64; 4])> = (0..nf)
        .map(|k| {
            let a = 0.1 * k as f64;
            ([0.0, 0.01 * k as f64, 0.0], [0.0, 0.0, (0.5 * a).sin(), (0.5 * a).cos()])
        })
        .collect();
    let opts = SceneOptions {
        walls: vec![WallShape::Mesh { vertices: sq, triangles: vec![[0, 1, 2], [0, 2, 3]] }],
        walls_move: true,
        wall_poses: vec![Some(poses.clone())],
        ..SceneOptions::default()
    };
    let dir = temp("moving-wall");
    let path = dir.join("scene.glb");
    let summary = write_scene(&track, &opts, &path).unwrap();
    assert!(summary.walls_note.is_none(), "{:?}", summary.walls_note);
    let g = parse_glb(&std::fs::read(&path).unwrap());
    let j = &g.json;
    let wall = j["nodes"].as_array().unwrap().iter().position(|n| n["name"] == "wall_0").unwrap();
    let anim = &j["animations"][0];
    let keyed: Vec<&Value> =
        anim["channels"].as_array().unwrap().iter().filter(|c| c["target"]["node"] == wall as u64).collect();
    assert_eq!(keyed.len(), 2);
    for c in keyed {
        let s = &anim["samplers"][c["sampler"].as_u64().unwrap() as usize];
        let out = g.floats(s["output"].as_u64().unwrap() as usize);
        let want: Vec<f32> = match c["target"]["path"].as_str().unwrap() {
            "translation" => poses.iter().flat_map(|(t, _)| t.map(|x| x as f32)).collect(),
            _ => poses.iter().flat_map(|(_, q)| q.map(|x| x as f32)).collect(),
        };
        assert_eq!(out, want);
    }
}

#[test]
fn wall_poses_move_the_start_drawing_onto_the_drawing_at_each_time() {
    // Expectation: the engine's own drawing of the wall at time t (Scene::wall_shapes_at) is the
    // start drawing moved rigidly by the key, R x(0) + t, to rounding (1e-12 m).
    let text = "[simulation]\ntime_step = 1e-4\nsteps = 10\n[[material]]\nname = \"m\"\ndensity = 1000\n\
        normal_stiffness = 1e3\ntangential_stiffness = 1e3\nrestitution = 0.5\nsliding_friction = 0.5\n\
        [[wall]]\nshape = \"cylinder\"\ncenter = [0.1, 0, 0]\nradius = 0.05\nlength = 0.1\ncaps = \"both\"\n\
        [[wall.motion]]\ntype = \"rotate\"\naxis = [1, 0, 1]\npivot = [0, 0.2, 0]\nangular_velocity = 3\n\
        [[wall.motion]]\ntype = \"oscillate\"\namplitude = 0.01\nfrequency = 2\ndirection = [0, 1, 0]\nstart = 0.05\n\
        [[particle]]\nradius = 0.005\nposition = [0.1, 0, 0]\n";
    let scene = grains_core::Scene::parse(text, "t.toml").unwrap();
    let times = [0.0, 0.07, 0.3];
    let poses = wall_poses(&scene, &times);
    let keys = poses[0].as_ref().expect("the wall moves");
    let WallShape::Mesh { vertices: v0, .. } = &scene.wall_shapes_at(0.0)[0] else { panic!("a mesh") };
    for (k, &t) in times.iter().enumerate() {
        let WallShape::Mesh { vertices: vt, .. } = &scene.wall_shapes_at(t)[0] else { panic!("a mesh") };
        let (tr, q) = keys[k];
        let r = glam::DQuat::from_xyzw(q[0], q[1], q[2], q[3]);
        for (a, b) in v0.iter().zip(vt) {
            let moved = r * glam::DVec3::from(*a) + glam::DVec3::from(tr);
            assert!((moved - glam::DVec3::from(*b)).length() < 1e-12, "t = {t}: {moved} vs {b:?}");
        }
    }
}

/// Arguments of `grains export blender DIR` with its defaults (as clap fills them in).
fn default_args(dir: &Path) -> GltfArgs {
    use clap::Parser;
    #[derive(clap::Parser)]
    struct Cli {
        #[command(flatten)]
        a: GltfArgs,
    }
    Cli::parse_from(["export-blender", dir.to_str().unwrap()]).a
}

/// The key times of the first animation sampler of a GLB file.
fn key_times(path: &Path) -> Vec<f32> {
    let g = parse_glb(&std::fs::read(path).unwrap());
    let s = &g.json["animations"][0]["samplers"][0];
    g.floats(s["input"].as_u64().unwrap() as usize)
}

#[test]
fn default_speed_puts_one_output_frame_on_each_blender_frame() {
    // Expectation: `--speed auto` (the default) keys output frame k at glTF time k / fps, so
    // Blender (frame = time × fps) gets frames 0, 1, …, n − 1: the tutorial's 300 output frames
    // are 300 Blender frames at 50 fps, not a 0.3 s clip of 16 frames (today's --speed 1).
    // The synthetic run has 5 frames 1 ms apart.
    let d = crate::frames::testdata::temp_dir("gltf-speed");
    crate::frames::testdata::write_run(&d, 5, true);
    let args = default_args(&d);
    assert_eq!(args.speed, "auto");
    assert_eq!(args.fps, 50);
    run(&args).unwrap();
    let t = key_times(&d.join("blender/scene.glb"));
    assert_eq!(t.len(), 5);
    for (k, t) in t.iter().enumerate() {
        assert!((*t as f64 * 50.0 - k as f64).abs() < 1e-4, "key {k} at Blender frame {}", t * 50.0);
    }
    // The tutorial's own numbers: 301 frames over 0.3 s at 50 fps: speed 0.05, frame 300 last.
    let times: Vec<f64> = (0..301).map(|k| k as f64 * 0.001).collect();
    assert!((auto_speed(&times, 50) - 0.05).abs() < 1e-15);
    assert_eq!(auto_speed(&[0.5], 50), 1.0);
    // A number still works as before; junk is an error.
    let mut a = args.clone();
    a.speed = "0.5".into();
    run(&a).unwrap();
    let t = key_times(&d.join("blender/scene.glb"));
    assert!((t[4] as f64 - 0.004 / 0.5).abs() < 1e-9);
    assert!(parse_speed("fast").is_err() && parse_speed("-1").is_err() && parse_speed("AUTO").unwrap().is_none());
    let _ = std::fs::remove_dir_all(&d);
}

/// sRGB bytes as linear light (IEC 61966-2-1), written out here, not taken from the renderer.
fn srgb8_linear(c: [u8; 3]) -> [f64; 3] {
    c.map(|v| {
        let x = v as f64 / 255.0;
        if x <= 0.04045 {
            x / 12.92
        } else {
            ((x + 0.055) / 1.055).powf(2.4)
        }
    })
}

/// Moreland's Cool-to-Warm map at `s` in [0, 1]: his five sRGB control points, interpolated
/// linearly in linear light (written out here, not taken from the renderer).
fn moreland(s: f64) -> [f64; 3] {
    const P: [(f64, [u8; 3]); 5] = [
        (0.0, [59, 76, 192]),
        (0.25, [141, 176, 254]),
        (0.5, [221, 221, 221]),
        (0.75, [244, 154, 123]),
        (1.0, [180, 4, 38]),
    ];
    let s = s.clamp(0.0, 1.0);
    let k = (0..4).find(|&k| s <= P[k + 1].0).unwrap_or(3);
    let t = (s - P[k].0) / (P[k + 1].0 - P[k].0);
    let (a, b) = (srgb8_linear(P[k].1), srgb8_linear(P[k + 1].1));
    [0, 1, 2].map(|c| a[c] + t * (b[c] - a[c]))
}

#[test]
fn colour_keys_are_the_colour_map_of_each_frames_value_over_the_whole_run() {
    // Expectation: with --color-by speed the keyed colour of the particle at frame k is
    // Moreland's Cool-to-Warm at v_k / v_max, with v_max over the whole run (speed is a
    // magnitude: its map starts at 0). The synthetic run's speeds are 0.2, 0.5, 0.6, 0.5,
    // 0.2 m/s: places 1/3, 5/6, 1, 5/6, 1/3. Kept frames (--every 2: frames 0, 2, 4) do not
    // change the range.
    let d = crate::frames::testdata::temp_dir("gltf-colours");
    crate::frames::testdata::write_run(&d, 5, true);
    let mut args = default_args(&d);
    args.color_by = Some(ColorField::Speed);
    args.every = 2;
    run(&args).unwrap();
    let out = d.join("blender");
    let meta: Value = serde_json::from_slice(&std::fs::read(out.join(COLORS_JSON)).unwrap()).unwrap();
    assert_eq!(meta["field"], "speed");
    assert_eq!(meta["nodes"], json!(["particle_0"]));
    let r = meta["range"].as_array().unwrap();
    assert!(r[0].as_f64().unwrap() == 0.0 && (r[1].as_f64().unwrap() - 0.6).abs() < 1e-12, "range {r:?}");
    let read = || -> Vec<f32> {
        let raw = std::fs::read(out.join(COLORS_BIN)).unwrap();
        raw.chunks(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect()
    };
    let f = read();
    assert_eq!(f.len(), 3 + 3 * 3, "3 values, 3 colours");
    let want_v = [0.2, 0.6, 0.2];
    for k in 0..3 {
        assert!((f[k] as f64 - want_v[k]).abs() < 1e-6, "value {k}: {}", f[k]);
        let w = moreland(want_v[k] / 0.6);
        for c in 0..3 {
            assert!((f[3 + 3 * k + c] as f64 - w[c]).abs() < 2e-3, "frame {k} colour {:?} want {w:?}", &f[3 + 3 * k..]);
        }
    }
    // The ends of the map are Moreland's end points: 0.6 m/s is (180, 4, 38).
    let w = srgb8_linear([180, 4, 38]);
    assert!((0..3).all(|c| (f[6 + c] as f64 - w[c]).abs() < 2e-3), "{:?} want {w:?}", &f[6..9]);
    // Key times: the GLB's, one Blender frame apart.
    let times: Vec<f64> = meta["times"].as_array().unwrap().iter().map(|t| t.as_f64().unwrap()).collect();
    assert_eq!(times.len(), 3);
    assert!((times[1] * 50.0 - 1.0).abs() < 1e-9);
    // Every frame: 0.5 m/s at k = 1 sits at 5/6.
    args.every = 1;
    run(&args).unwrap();
    let f = read();
    let w = moreland(0.5 / 0.6);
    for c in 0..3 {
        assert!((f[5 + 3 + c] as f64 - w[c]).abs() < 2e-3, "{:?} want {w:?}", &f[8..11]);
    }
    // The particle material is plain white (open.py feeds the object colour in) and there is no
    // texture; the colour bar is an RGBA PNG of the render size.
    let g = parse_glb(&std::fs::read(out.join("scene.glb")).unwrap());
    assert!(g.json.get("images").is_none());
    assert_eq!(g.json["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"], json!([1.0, 1.0, 1.0, 1.0]));
    let bar = image::open(out.join(COLORBAR_PNG)).unwrap().to_rgba8();
    assert_eq!(bar.dimensions(), (args.width, args.height));
    // One tutorial-sized particle: the default keeps the texture and writes no colour keys.
    run(&default_args(&d)).unwrap();
    assert!(!out.join(COLORS_JSON).exists());
    let g = parse_glb(&std::fs::read(out.join("scene.glb")).unwrap());
    assert_eq!(g.json["images"][0]["name"], "checker");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn colour_bar_png_shows_the_colour_map_bottom_to_top_and_is_clear_elsewhere() {
    // Expectation: the strip's bottom row is the map's low end (59, 76, 192), its top row the
    // high end (180, 4, 38), both opaque; the image's corners are fully transparent.
    let (w, h) = (320u32, 180u32);
    let png = colour_bar_png(w, h, [0.0, 2.0], "speed (m/s)").unwrap();
    let img = image::load_from_memory(&png).unwrap().to_rgba8();
    assert_eq!(img.get_pixel(0, 0).0[3], 0);
    assert_eq!(img.get_pixel(w - 1, h - 1).0[3], 0);
    // Find the strip: opaque pixels whose colour is on the map; take the column with most.
    let close = |p: [u8; 4], c: [u8; 3]| p[3] == 255 && (0..3).all(|k| (p[k] as i32 - c[k] as i32).abs() <= 2);
    let (mut lo_hit, mut hi_hit) = (0, 0);
    for y in 0..h {
        for x in w / 2..w {
            let p = img.get_pixel(x, y).0;
            lo_hit += close(p, [59, 76, 192]) as usize * (y > h / 2) as usize;
            hi_hit += close(p, [180, 4, 38]) as usize * (y < h / 2) as usize;
        }
    }
    assert!(lo_hit >= 3 && hi_hit >= 3, "low end {lo_hit} px in the lower half, high end {hi_hit} px in the upper");
}

#[test]
fn texture_file_is_copied_beside_the_scene_and_used_by_the_material() {
    // Expectation: --texture FILE.png copies the file byte for byte into DIR/blender/ and the GLB's
    // image refers to that copy by its name (a relative URI, glTF 2.0 spec 3.8.4), textured
    // material on the sphere.
    let d = crate::frames::testdata::temp_dir("gltf-texture");
    crate::frames::testdata::write_run(&d, 3, true);
    let tex = d.join("ptcl_pattern.png");
    let png = checker_png().unwrap();
    std::fs::write(&tex, &png).unwrap();
    let mut args = default_args(&d);
    args.texture = Some(tex);
    run(&args).unwrap();
    let out = d.join("blender");
    assert_eq!(std::fs::read(out.join("texture.png")).unwrap(), png);
    let g = parse_glb(&std::fs::read(out.join("scene.glb")).unwrap());
    assert_eq!(g.json["images"], json!([{"uri": "texture.png", "mimeType": "image/png", "name": "texture"}]));
    assert_eq!(g.json["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"], 0);
    // --texture with --color-by is refused; a missing file too.
    args.color_by = Some(ColorField::Speed);
    assert!(run(&args).is_err());
    args.color_by = None;
    args.texture = Some(d.join("nope.png"));
    assert!(run(&args).is_err());
    let _ = std::fs::remove_dir_all(&d);
}

/// The box of the real-tool checks: x, z ∈ [−0.001, 0.121], y ∈ [0, 0.2] (a lid), as planes.
fn box_planes() -> Vec<WallShape> {
    let p = |point: [f64; 3], normal: [f64; 3]| WallShape::Plane { point, normal };
    vec![
        p([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        p([0.0, 0.2, 0.0], [0.0, -1.0, 0.0]),
        p([-0.001, 0.0, 0.0], [1.0, 0.0, 0.0]),
        p([0.121, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        p([0.0, 0.0, -0.001], [0.0, 0.0, 1.0]),
        p([0.0, 0.0, 0.121], [0.0, 0.0, -1.0]),
    ]
}

#[test]
fn many_particle_view_is_three_quarter_and_the_front_walls_turn_their_backs_to_it() {
    // Expectation: the three-quarter camera stands along three_quarter_direction(up) from the
    // region's centre and sees all 8 corners of the region inside the frame, the tightest within
    // its 10 % margin; every wall face's front looks at the particles, so the walls between the
    // camera and the particles (lid, x = 0.121 and z = 0.121 for y up) show the camera their back
    // (culled: single-sided material) and the floor and the two far sides their front.
    let frames: Vec<Frame> = synthetic_frames(12, 3)
        .into_iter()
        .map(|mut f| {
            for (i, p) in f.position.iter_mut().enumerate() {
                *p = [0.01 + 0.009 * i as f64, 0.01, 0.01 + 0.008 * i as f64];
            }
            f.radius = vec![0.005; 12];
            f
        })
        .collect();
    let track = track_of(&frames);
    let (lo, hi) = ([0.0, 0.0, 0.0], [0.12, 0.1, 0.12]);
    let opts =
        SceneOptions { walls: box_planes(), three_quarter: true, region: Some((lo, hi)), ..SceneOptions::default() };
    let dir = temp("three-quarter");
    let path = dir.join("scene.glb");
    let s = write_scene(&track, &opts, &path).unwrap();
    let cam = &s.camera;
    let centre = [0.06, 0.05, 0.06];
    let d = crate::field::three_quarter_direction([0.0, 1.0, 0.0]);
    let to_cam = norm3([0, 1, 2].map(|a| cam.position[a] - centre[a]));
    for a in 0..3 {
        assert!((to_cam[a] - d[a]).abs() < 1e-12, "{to_cam:?} vs {d:?}");
    }
    let fwd = rotate(cam.rotation, [0.0, 0.0, -1.0]);
    let right = rotate(cam.rotation, [1.0, 0.0, 0.0]);
    let up = rotate(cam.rotation, [0.0, 1.0, 0.0]);
    assert!(dot(fwd, to_cam) < -1.0 + 1e-12 && up[1] > 0.0);
    let ty = (cam.yfov / 2.0).tan();
    let tx = ty * 16.0 / 9.0;
    let mut tightest: f64 = 0.0;
    for c in 0..8 {
        let p = [0, 1, 2].map(|a| if c >> a & 1 == 0 { lo[a] } else { hi[a] });
        let r = [0, 1, 2].map(|a| p[a] - cam.position[a]);
        let z = dot(r, fwd);
        let (x, y) = (dot(r, right) / z / tx, dot(r, up) / z / ty);
        assert!(x.abs() <= 1.0 / 1.1 + 1e-9 && y.abs() <= 1.0 / 1.1 + 1e-9, "corner {p:?} at {x}, {y}");
        tightest = tightest.max(x.abs()).max(y.abs());
    }
    assert!((tightest - 1.0 / 1.1).abs() < 1e-9, "framing not tight: {tightest}");
    // Walls: read back each wall's triangles and look at them from the camera.
    let g = parse_glb(&std::fs::read(&path).unwrap());
    let j = &g.json;
    let mut facing = Vec::new();
    for k in 0..6 {
        let node = j["nodes"].as_array().unwrap().iter().find(|n| n["name"] == format!("wall_{k}")).unwrap();
        let prim = &j["meshes"][node["mesh"].as_u64().unwrap() as usize]["primitives"][0];
        assert_ne!(j["materials"][prim["material"].as_u64().unwrap() as usize]["doubleSided"], true);
        let p = g.floats(prim["attributes"]["POSITION"].as_u64().unwrap() as usize);
        let v = |i: u32| [0, 1, 2].map(|a| p[3 * i as usize + a] as f64);
        let idx = indices(&g, prim["indices"].as_u64().unwrap() as usize);
        let mut seen = None;
        for t in idx.chunks(3) {
            let (a, b, c) = (v(t[0]), v(t[1]), v(t[2]));
            let n = cross([0, 1, 2].map(|i| b[i] - a[i]), [0, 1, 2].map(|i| c[i] - a[i]));
            let to_centre = [0, 1, 2].map(|i| centre[i] - a[i]);
            assert!(dot(n, to_centre) > 0.0, "wall {k}: a triangle turns its back on the particles");
            let front = dot(n, [0, 1, 2].map(|i| cam.position[i] - a[i])) > 0.0;
            assert!(seen.is_none() || seen == Some(front));
            seen = Some(front);
        }
        facing.push(seen.unwrap());
    }
    // floor, x0, x1, z0, z1: the camera is at +x, +z of the box and above the floor; the lid
    // faces it when the camera is below y = 0.2 m.
    assert_eq!([facing[0], facing[2], facing[3], facing[4], facing[5]], [true, true, false, true, false]);
    assert_eq!(facing[1], cam.position[1] < 0.2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_sun_shines_down_and_away_from_the_camera_whatever_is_up() {
    // Expectation: for the tutorial's side view (forward −z, up +y) the sun shines along
    // (0.6, −1, −0.3)/|…|: down, to the camera's right and a little away from it; for a z-up scene
    // seen from −y (forward +y) along (0.6, 0.3, −1)/|…|.
    let n = (0.36f64 + 1.0 + 0.09).sqrt();
    let s = sun_direction([0.0, 0.0, -1.0], [0.0, 1.0, 0.0]);
    for (a, b) in s.iter().zip([0.6 / n, -1.0 / n, -0.3 / n]) {
        assert!((a - b).abs() < 1e-12, "{s:?}");
    }
    let s = sun_direction([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    for (a, b) in s.iter().zip([0.6 / n, 0.3 / n, -1.0 / n]) {
        assert!((a - b).abs() < 1e-12, "{s:?}");
    }
    // Looking straight down still gives a unit vector pointing down.
    let s = sun_direction([0.0, -1.0, 0.0], [0.0, 1.0, 0.0]);
    assert!((dot(s, s) - 1.0).abs() < 1e-12 && s[1] < -0.7);
}

#[test]
fn a_removed_wall_shrinks_to_nothing_at_its_removal_time() {
    // Expectation: a wall removed at t = 0.015 s (frames every 0.01 s, speed 1) gets a STEP scale
    // channel: (1, 1, 1) from the first key, (0, 0, 0) from t = 0.015 s.
    let track = track_of(&synthetic_frames(1, 4));
    let sq = vec![[0.0, 0.5, 0.0], [1.0, 0.5, 0.0], [1.0, 0.5, 1.0], [0.0, 0.5, 1.0]];
    let opts = SceneOptions {
        walls: vec![WallShape::Mesh { vertices: sq, triangles: vec![[0, 1, 2], [0, 2, 3]] }],
        wall_removed: vec![Some(0.015)],
        ..SceneOptions::default()
    };
    let dir = temp("removed-wall");
    let path = dir.join("scene.glb");
    write_scene(&track, &opts, &path).unwrap();
    let g = parse_glb(&std::fs::read(&path).unwrap());
    let j = &g.json;
    let wall = j["nodes"].as_array().unwrap().iter().position(|n| n["name"] == "wall_0").unwrap();
    let anim = &j["animations"][0];
    let ch: Vec<&Value> =
        anim["channels"].as_array().unwrap().iter().filter(|c| c["target"]["node"] == wall as u64).collect();
    assert_eq!(ch.len(), 1);
    assert_eq!(ch[0]["target"]["path"], "scale");
    let s = &anim["samplers"][ch[0]["sampler"].as_u64().unwrap() as usize];
    assert_eq!(s["interpolation"], "STEP");
    assert_eq!(g.floats(s["input"].as_u64().unwrap() as usize), vec![0.0, 0.015]);
    assert_eq!(g.floats(s["output"].as_u64().unwrap() as usize), vec![1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    let _ = std::fs::remove_dir_all(&dir);
}
