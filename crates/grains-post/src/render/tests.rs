//! Whole-renderer tests: each compares the picture with what a pinhole camera predicts, worked out
//! by hand here (not with the renderer's own projection code).

use super::camera::PinholeCamera;
use super::scene::{Bounds, Paint, Setup};
use super::texture::{ImageTexture, Texture};
use super::{parse_frames, render_frame};
use grains_core::{Frame, WallShape};
use std::sync::Arc;

/// A frame of spheres at rest.
fn frame(pos: &[[f64; 3]], radius: &[f64], orientation: &[[f64; 4]]) -> Frame {
    let n = pos.len();
    Frame {
        id: (0..n as u64).collect(),
        radius: radius.to_vec(),
        position: pos.to_vec(),
        velocity: vec![[0.0; 3]; n],
        angular_velocity: vec![[0.0; 3]; n],
        orientation: orientation.to_vec(),
        force: vec![[0.0; 3]; n],
        n_contacts: vec![0; n],
        material: vec![0; n],
        ..Frame::default()
    }
}

fn setup_for(frames: &[&Frame], walls: &[WallShape], paint: Paint, cam: &PinholeCamera) -> Setup {
    let mut b = Bounds::empty();
    for f in frames {
        b.add_frame(f, [0.0, 1.0, 0.0]);
    }
    Setup::new(&b, walls, [0.0, -9.81, 0.0], paint, cam.position)
}

/// Coverage-weighted centroid of the sphere pixels (pixel centres at i + 0.5) and total coverage.
fn centroid(cov: &[f32], w: usize) -> (f64, f64, f64) {
    let (mut sx, mut sy, mut s) = (0.0, 0.0, 0.0);
    for (k, &c) in cov.iter().enumerate() {
        let (i, j) = (k % w, k / w);
        sx += c as f64 * (i as f64 + 0.5);
        sy += c as f64 * (j as f64 + 0.5);
        s += c as f64;
    }
    (sx / s, sy / s, s)
}

fn beach() -> Paint {
    Paint::Texture(Arc::new(Texture::BeachBall))
}

#[test]
fn sphere_appears_where_the_pinhole_camera_puts_it() {
    // Camera at the origin looking down −z, 40° vertical fov, 320×240.
    // By hand: focal length f = (240/2) / tan(20°) px; a point (x, y, z) with z < 0 lands at
    // (160 + f·x/(−z), 120 − f·y/(−z)). For a sphere of angular radius 2° the centre of its
    // (elliptical) image is within 0.05 px of that.
    let (w, h) = (320u32, 240u32);
    let cam = PinholeCamera::look_at([0.0; 3], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], 40.0, w, h).unwrap();
    let f = 120.0 / 20f64.to_radians().tan();
    for &(x, y, z) in &[(0.3, -0.2, -2.0), (-0.55, 0.31, -2.5), (0.0, 0.0, -1.5), (0.07, 0.4, -3.0)] {
        let fr = frame(&[[x, y, z]], &[0.08], &[[1.0, 0.0, 0.0, 0.0]]);
        let setup = setup_for(&[&fr], &[], beach(), &cam);
        let (img, _) = render_frame(&fr, &setup, &cam, 4, false);
        let (cx, cy, area) = centroid(&img.coverage, w as usize);
        let (ex, ey) = (160.0 + f * x / -z, 120.0 - f * y / -z);
        eprintln!("(a) sphere at ({x}, {y}, {z}) m: centroid ({cx:.3}, {cy:.3}) px, by hand ({ex:.3}, {ey:.3}) px");
        assert!(
            (cx - ex).abs() < 1.0 && (cy - ey).abs() < 1.0,
            "sphere at ({x},{y},{z}): centroid ({cx:.2},{cy:.2}), expected ({ex:.2},{ey:.2})"
        );
        // Its area: solid angle π (r/d)² (d the distance to the centre) times f² / cos³θ, the
        // image-plane area per steradian at angle θ off the axis. Within 5 %.
        let d = (x * x + y * y + z * z).sqrt();
        let cos = -z / d;
        let expect_area = std::f64::consts::PI * (0.08 / d).powi(2) * f * f / cos.powi(3);
        assert!((area / expect_area - 1.0).abs() < 0.05, "area {area:.1} px², expected ≈ {expect_area:.1}");
    }
}

#[test]
fn rotating_a_sphere_about_the_view_axis_rotates_its_texture() {
    // A blue texture with one red mark centred on u = 1/4 (the body +x direction) at
    // 45°–72° from the +z pole. The camera looks down −z at the sphere, so with orientation φ
    // about +z the mark's centroid must sit at angle φ (anticlockwise from image right),
    // exactly, by symmetry of the mark about its meridian.
    let (tw, th) = (128usize, 64usize);
    let mut rgb = vec![0u8; tw * th * 3];
    for j in 0..th {
        for i in 0..tw {
            let u = (i as f64 + 0.5) / tw as f64;
            let v = 1.0 - (j as f64 + 0.5) / th as f64;
            let mark = (0.2..0.3).contains(&u) && (0.6..0.75).contains(&v);
            let p = &mut rgb[(j * tw + i) * 3..][..3];
            p.copy_from_slice(if mark { &[255, 0, 0] } else { &[0, 0, 255] });
        }
    }
    let tex = Paint::Texture(Arc::new(Texture::Image(ImageTexture::from_rgb8(tw, th, &rgb))));
    let (w, h) = (200u32, 200u32);
    let cam = PinholeCamera::look_at([0.0, 0.0, 3.0], [0.0; 3], [0.0, 1.0, 0.0], 30.0, w, h).unwrap();
    for &phi_deg in &[0.0f64, 30.0, 100.0, -60.0, 200.0] {
        let half = phi_deg.to_radians() / 2.0;
        let fr = frame(&[[0.0; 3]], &[0.5], &[[half.cos(), 0.0, 0.0, half.sin()]]);
        let setup = setup_for(&[&fr], &[], tex.clone(), &cam);
        let (img, _) = render_frame(&fr, &setup, &cam, 4, false);
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        for k in 0..(w * h) as usize {
            let p = &img.rgb[3 * k..3 * k + 3];
            if img.coverage[k] > 0.99 && p[0] > p[2] {
                sx += (k % w as usize) as f64 + 0.5;
                sy += (k / w as usize) as f64 + 0.5;
                n += 1.0;
            }
        }
        assert!(n > 50.0, "mark not visible at φ = {phi_deg}° ({n} px)");
        // Image centre (100, 100) is the sphere's centre; y grows downwards.
        let angle = (-(sy / n - 100.0)).atan2(sx / n - 100.0).to_degrees();
        let diff = (angle - phi_deg + 540.0).rem_euclid(360.0) - 180.0;
        eprintln!("(b) φ = {phi_deg}°: texture mark at {angle:.3}° ({n} px), error {diff:.3}°");
        assert!(diff.abs() < 2.0, "φ = {phi_deg}°: mark at {angle:.2}°");
    }
}

#[test]
fn a_rolling_sphere_moves_by_the_distance_it_rolled() {
    // A sphere r = 1 cm rolls d = 3 cm along +x on the floor (turning d/r about −z). Fixed camera
    // 0.3 m in front (depth 0.3 m along −z), 20° fov, 640×360: by hand one metre at that depth is
    // f / 0.3 pixels, f = 180 / tan 10°, so the image must shift by d·f/0.3 ≈ 102 px to the right
    // and not at all vertically.
    let (w, h) = (640u32, 360u32);
    let (r, x0, d) = (0.01, 0.015, 0.03);
    let cam = PinholeCamera::look_at([0.03, 0.01, 0.3], [0.03, 0.01, 0.0], [0.0, 1.0, 0.0], 20.0, w, h).unwrap();
    let turn = -(d / r) / 2.0; // half-angle of the rotation about +z (negative: rolling towards +x)
    let a = frame(&[[x0, r, 0.0]], &[r], &[[1.0, 0.0, 0.0, 0.0]]);
    let b = frame(&[[x0 + d, r, 0.0]], &[r], &[[turn.cos(), 0.0, 0.0, turn.sin()]]);
    let floor = [WallShape::Plane { point: [0.0; 3], normal: [0.0, 1.0, 0.0] }];
    let setup = setup_for(&[&a, &b], &floor, beach(), &cam);
    let (ia, _) = render_frame(&a, &setup, &cam, 4, true);
    let (ib, _) = render_frame(&b, &setup, &cam, 4, true);
    let (ax, ay, _) = centroid(&ia.coverage, w as usize);
    let (bx, by, _) = centroid(&ib.coverage, w as usize);
    let f = 180.0 / 10f64.to_radians().tan();
    let expect = d * f / 0.3;
    eprintln!("(c) shift {:.3} px (expected {expect:.3}), vertical {:.3} px", bx - ax, by - ay);
    assert!(((bx - ax) - expect).abs() < 1.0, "shift {:.2} px, expected {expect:.2}", bx - ax);
    assert!((by - ay).abs() < 1.0, "vertical shift {:.2} px", by - ay);
}

#[test]
fn colour_by_velocity_paints_slow_blue_and_fast_red() {
    // Cool to Warm: the low end is blue (59, 76, 192), the high end red (180, 4, 38).
    let (w, h) = (320u32, 180u32);
    let mut fr = frame(&[[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]], &[0.3, 0.3], &[[1.0, 0.0, 0.0, 0.0]; 2]);
    fr.velocity = vec![[0.0, 0.0, 0.0], [0.0, -2.0, 0.0]];
    let cam = PinholeCamera::look_at([0.0, 0.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 30.0, w, h).unwrap();
    let setup = setup_for(&[&fr], &[], Paint::Field { field: crate::field::ColorField::Speed, lo: 0.0, hi: 2.0 }, &cam);
    let (img, _) = render_frame(&fr, &setup, &cam, 1, false);
    // By hand: f = 90 / tan 15°; the centres project to x = 160 ∓ f·0.5/4, y = 90.
    let f = 90.0 / 15f64.to_radians().tan();
    let px = |x: f64| {
        let i = (160.0 + f * x / 4.0) as usize;
        let k = 90 * w as usize + i;
        [img.rgb[3 * k], img.rgb[3 * k + 1], img.rgb[3 * k + 2]]
    };
    let slow = px(-0.5);
    let fast = px(0.5);
    assert!(slow[2] > slow[0] + 60, "slow sphere {slow:?} should be blue");
    assert!(fast[0] > fast[2] + 60, "fast sphere {fast:?} should be red");
}

#[test]
fn frame_ranges_include_their_end() {
    assert_eq!(parse_frames(None, 4).unwrap(), vec![0, 1, 2, 3]);
    assert_eq!(parse_frames(Some("1:3"), 10).unwrap(), vec![1, 2, 3]);
    assert_eq!(parse_frames(Some("0:9:4"), 10).unwrap(), vec![0, 4, 8]);
    assert_eq!(parse_frames(Some("5"), 10).unwrap(), vec![5]);
    assert_eq!(parse_frames(Some("7:"), 10).unwrap(), vec![7, 8, 9]);
    assert_eq!(parse_frames(Some("::5"), 11).unwrap(), vec![0, 5, 10]);
    assert_eq!(parse_frames(Some("8:500"), 10).unwrap(), vec![8, 9]);
    assert!(parse_frames(Some("10:12"), 10).is_err());
    assert!(parse_frames(Some("3:1"), 10).is_err());
    assert!(parse_frames(Some("0:5:0"), 10).is_err());
    assert!(parse_frames(Some("a:b"), 10).is_err());
}

#[test]
fn run_writes_one_png_per_selected_frame_and_a_gif_of_them() {
    use crate::frames::testdata::{temp_dir, write_run};
    use clap::Parser;
    use image::AnimationDecoder;
    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: super::RenderArgs,
    }
    let d = temp_dir("render-run");
    write_run(&d, 5, true);
    let gif = d.join("m.gif");
    let cli = Cli::parse_from([
        "render".as_ref(),
        d.as_os_str(),
        "--size".as_ref(),
        "64x36".as_ref(),
        "--frames".as_ref(),
        "1:3".as_ref(),
        "--samples".as_ref(),
        "1".as_ref(),
        "--video".as_ref(),
        gif.as_os_str(),
    ]);
    assert_eq!(cli.args.fps, 50.0, "default frame rate");
    super::run(&cli.args).unwrap();
    let out = d.join("render");
    for k in 0..5 {
        let p = out.join(format!("frame_{k:04}.png"));
        assert_eq!(p.exists(), (1..=3).contains(&k), "{}", p.display());
        if p.exists() {
            let img = image::open(&p).unwrap();
            assert_eq!((img.width(), img.height()), (64, 36));
        }
    }
    // The GIF: 3 frames of 64×36, each shown 1/50 s = 20 ms.
    let dec = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(std::fs::File::open(&gif).unwrap())).unwrap();
    let frames = dec.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 3);
    for f in &frames {
        assert_eq!(f.buffer().dimensions(), (64, 36));
        let (num, den) = f.delay().numer_denom_ms();
        assert_eq!(num as f64 / den as f64, 20.0);
    }
    // Nothing half-written is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .chain(std::fs::read_dir(&d).unwrap())
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A square of two triangles in the plane `axis` = `at` (axis 1: y, axis 2: z), |other coords|
/// ≤ `half` around (`cx`, `cy`) on the two other axes, in that axis order.
fn square(axis: usize, at: f64, (cx, cy): (f64, f64), half: f64) -> WallShape {
    let others: Vec<usize> = (0..3).filter(|&k| k != axis).collect();
    let corner = |a: f64, b: f64| {
        let mut p = [0.0; 3];
        p[axis] = at;
        p[others[0]] = cx + a * half;
        p[others[1]] = cy + b * half;
        p
    };
    WallShape::Mesh {
        vertices: vec![corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)],
        // Deliberately one triangle wound each way: the renderer orients them itself.
        triangles: vec![[0, 1, 2], [0, 3, 2]],
    }
}

#[test]
fn a_mesh_floor_is_drawn_where_it_is_and_leaves_the_particle_unchanged() {
    // Camera 2 m above the origin looking straight down (image right = +x, image down = +z),
    // 40° fov, 160×160, one sample at each pixel centre. By hand: f = 80 / tan 20° px, and the
    // ray of pixel (i, j) meets the floor y = 0 at x = 2 (i + 0.5 − 80) / f, z = 2 (j + 0.5 − 80) / f.
    // A mesh floor [−0.4, 0.4]² at y = 0 (two triangles) must show exactly what the plane floor
    // y = 0 shows where both are drawn (same checker, same shadow; the plane is drawn as its face
    // over the particle's region grown by a quarter), and the background beyond it; the sphere
    // (r = 0.1 m resting on it at (0.25, 0.1, 0)) must be the same pixels in every case.
    let (w, h) = (160u32, 160u32);
    let cam = PinholeCamera::look_at([0.0, 2.0, 0.0], [0.0; 3], [0.0, 0.0, -1.0], 40.0, w, h).unwrap();
    let fr = frame(&[[0.25, 0.1, 0.0]], &[0.1], &[[1.0, 0.0, 0.0, 0.0]]);
    let mesh = [square(1, 0.0, (0.0, 0.0), 0.4)];
    let plane = [WallShape::Plane { point: [0.0; 3], normal: [0.0, 1.0, 0.0] }];
    let away = [square(1, 0.0, (100.0, 0.0), 0.4)]; // out of view: background only
    let render = |walls: &[WallShape]| render_frame(&fr, &setup_for(&[&fr], walls, beach(), &cam), &cam, 1, false).0;
    let (a, b, c) = (render(&mesh), render(&plane), render(&away));
    // The plane's face: the sphere's bounds x 0.15..0.35, y 0..0.2, z −0.1..0.1 (largest side
    // 0.2 m) grown by 0.25 · 0.2 = 0.05 m, then by 2 % of the grown box's 0.3 m side: 0.056 m.
    let face = |x: f64, z: f64| (0.094..0.406).contains(&x) && (-0.156..0.156).contains(&z);
    let plane_face = setup_for(&[&fr], &plane, beach(), &cam).meshes;
    let WallShape::Mesh { vertices, .. } = &plane_face[0] else { panic!("the plane is not drawn as a face") };
    let xs = vertices.iter().map(|v| v[0]).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    assert!((xs.0 - 0.094).abs() < 1e-9 && (xs.1 - 0.406).abs() < 1e-9, "plane face x {xs:?}");
    assert_eq!(a.coverage, b.coverage, "sphere pixels differ between mesh and plane floors");
    assert_eq!(a.coverage, c.coverage, "sphere pixels differ with and without the mesh floor");
    let f = 80.0 / 20f64.to_radians().tan();
    // Sphere area by hand (as in the first test): π (r/d)² f² / cos³θ, within 10 % at one sample.
    let (dx, dy) = (0.25f64, 1.9f64);
    let d = (dx * dx + dy * dy).sqrt();
    let area: f32 = a.coverage.iter().sum();
    let expect = std::f64::consts::PI * (0.1 / d).powi(2) * f * f / (dy / d).powi(3);
    assert!((area as f64 / expect - 1.0).abs() < 0.1, "sphere area {area} px², by hand {expect:.1}");
    let margin = 2.0 * 2.0 / f; // two pixels on the floor, m
    let (mut inside, mut same, mut in_face, mut floor_not_bg, mut outside) = (0, 0, 0, 0, 0);
    for j in 0..h as usize {
        for i in 0..w as usize {
            let k = j * w as usize + i;
            if a.coverage[k] > 0.0 {
                assert_eq!(a.rgb[3 * k..3 * k + 3], c.rgb[3 * k..3 * k + 3], "sphere pixel ({i}, {j})");
                continue;
            }
            let x = 2.0 * (i as f64 + 0.5 - 80.0) / f;
            let z = 2.0 * (j as f64 + 0.5 - 80.0) / f;
            let (pa, pb, pc) = (&a.rgb[3 * k..3 * k + 3], &b.rgb[3 * k..3 * k + 3], &c.rgb[3 * k..3 * k + 3]);
            if x.abs() < 0.4 - margin && z.abs() < 0.4 - margin {
                inside += 1;
                if face(x - margin, z - margin) && face(x + margin, z + margin) {
                    in_face += 1;
                    same += pa.iter().zip(pb).all(|(p, q)| p.abs_diff(*q) <= 2) as usize;
                }
                floor_not_bg += (pa != pc) as usize;
            } else if x.abs() > 0.4 + margin || z.abs() > 0.4 + margin {
                outside += 1;
                assert_eq!(pa, pc, "pixel ({i}, {j}) at ({x:.3}, {z:.3}) m, off the mesh, is not background");
            }
        }
    }
    eprintln!(
        "mesh floor: {inside} px inside, {same} of {in_face} as the plane floor, {floor_not_bg} unlike the background"
    );
    // By hand about (2 · (0.4 − margin) · f / 2)² ≈ 7400 px inside, less the sphere's.
    assert!(inside > 6000 && outside > 5000, "inside {inside}, outside {outside}");
    // By hand (0.312 · f / 2)² ≈ 1180 px less the sphere's ≈ 380 and the margins.
    assert!(in_face > 300, "only {in_face} pixels in the plane's face");
    assert!(same as f64 >= 0.99 * in_face as f64, "only {same} of {in_face} floor pixels match the plane floor");
    assert!(
        floor_not_bg as f64 >= 0.99 * inside as f64,
        "{floor_not_bg} of {inside} floor pixels differ from the background"
    );
}

#[test]
fn a_mesh_wall_between_the_camera_and_the_particle_is_culled() {
    // Camera at z = 3 m looking down −z at a sphere r = 0.3 m at the origin; a square wall of two
    // triangles, 1 m a side, at z = 0.8 (between them) must not hide the sphere: the picture is
    // the one without the wall. The same square behind the sphere (z = −0.8) is drawn: its face
    // towards the particles faces the camera. By hand the sphere covers π (0.3/3)² f² / (1 − (0.3/3)²)
    // px (the cone of tangent rays, f = 60 / tan 15°).
    let (w, h) = (120u32, 120u32);
    let cam = PinholeCamera::look_at([0.0, 0.0, 3.0], [0.0; 3], [0.0, 1.0, 0.0], 30.0, w, h).unwrap();
    let fr = frame(&[[0.0; 3]], &[0.3], &[[1.0, 0.0, 0.0, 0.0]]);
    let render = |walls: &[WallShape]| render_frame(&fr, &setup_for(&[&fr], walls, beach(), &cam), &cam, 4, false).0;
    let front = render(&[square(2, 0.8, (0.0, 0.0), 0.5)]);
    let back = render(&[square(2, -0.8, (0.0, 0.0), 0.5)]);
    let none = render(&[square(2, 0.8, (100.0, 0.0), 0.5)]); // out of view
    assert_eq!(front.coverage, none.coverage, "the front wall hides sphere pixels");
    assert_eq!(front.rgb, none.rgb, "the front wall is drawn");
    let f = 60.0 / 15f64.to_radians().tan();
    let s = 0.3f64 / 3.0;
    let expect = std::f64::consts::PI * s * s / (1.0 - s * s) * f * f;
    let area: f32 = front.coverage.iter().sum();
    assert!((area as f64 / expect - 1.0).abs() < 0.05, "sphere area {area} px², by hand {expect:.1}");
    // The back wall spans ±0.5 m at depth 3.8 m: ±0.5 f / 3.8 ≈ ±29.5 px around the centre.
    // Pixels within 25 px of the centre but off the sphere's image (radius ≈ f·s ≈ 22.4 px,
    // 23.5 with margin) must show it.
    let (mut shown, mut total) = (0, 0);
    for j in 0..h as usize {
        for i in 0..w as usize {
            let (x, y) = (i as f64 + 0.5 - 60.0, j as f64 + 0.5 - 60.0);
            let r = x.abs().max(y.abs());
            if r < 25.0 && (x * x + y * y).sqrt() > 23.5 {
                let k = j * w as usize + i;
                total += 1;
                shown += (back.rgb[3 * k..3 * k + 3] != none.rgb[3 * k..3 * k + 3]) as usize;
            }
        }
    }
    assert!(total > 100 && shown == total, "back wall shows in {shown} of {total} pixels around the sphere");
}

#[test]
fn the_colour_range_is_the_whole_runs_so_a_frame_looks_the_same_in_every_call() {
    // Issue 8: the same frame was red in one call and pale blue in another, because the range
    // came from the frames being rendered. testdata's 5 frames have speeds 0.2 … 0.6 m/s; frame
    // 0 (0.2 m/s) rendered alone and with all the others must give the same pixels, and its
    // sphere must be the colour map's bottom (blue: more blue than red).
    use crate::frames::testdata::{temp_dir, write_run};
    use clap::Parser;
    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: super::RenderArgs,
    }
    let d = temp_dir("render-range");
    write_run(&d, 5, true);
    let render = |frames: &str, out: &str| {
        let o = d.join(out);
        let cli = Cli::parse_from([
            "render".as_ref(),
            d.as_os_str(),
            "--size".as_ref(),
            "64x36".as_ref(),
            "--frames".as_ref(),
            frames.as_ref(),
            "--samples".as_ref(),
            "1".as_ref(),
            "--color-by".as_ref(),
            "speed".as_ref(),
            "--no-video".as_ref(),
            "--out".as_ref(),
            o.as_os_str(),
        ]);
        super::run(&cli.args).unwrap();
        image::open(o.join("frame_0000.png")).unwrap().to_rgb8()
    };
    let (alone, all) = (render("0", "a"), render("0:4", "b"));
    assert_eq!(alone, all, "frame 0 differs between a render of it alone and of all frames");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_box_of_six_planes_is_drawn_as_its_faces_with_the_front_walls_left_out() {
    // Issue 8: the box's infinite planes ran up to the camera (a corridor) and its front walls
    // hid the particles. A box [0, 1]³ of six planes, one sphere r = 0.2 m at its centre, seen
    // from outside (camera at (3, 2.5, 4) m). By hand: the sphere is not hidden (its pixels are
    // those of the same render with the walls far out of view), and the image's corners lie
    // outside the box's outline, so they show background, not wall.
    let (w, h) = (160u32, 120u32);
    let cam = PinholeCamera::look_at([3.0, 2.5, 4.0], [0.5; 3], [0.0, 1.0, 0.0], 40.0, w, h).unwrap();
    let fr = frame(&[[0.5, 0.5, 0.5]], &[0.2], &[[1.0, 0.0, 0.0, 0.0]]);
    let plane = |p: [f64; 3], n: [f64; 3]| WallShape::Plane { point: p, normal: n };
    let walls = [
        plane([0.0; 3], [0.0, 1.0, 0.0]),
        plane([0.0, 1.0, 0.0], [0.0, -1.0, 0.0]),
        plane([0.0; 3], [1.0, 0.0, 0.0]),
        plane([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        plane([0.0; 3], [0.0, 0.0, 1.0]),
        plane([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
    ];
    let away = [square(1, 0.0, (100.0, 0.0), 0.4)];
    let render = |walls: &[WallShape]| render_frame(&fr, &setup_for(&[&fr], walls, beach(), &cam), &cam, 1, false).0;
    let (boxed, bare) = (render(&walls), render(&away));
    let area: f32 = boxed.coverage.iter().sum();
    assert!(area > 100.0, "sphere covers only {area} px");
    assert_eq!(boxed.coverage, bare.coverage, "the walls hide part of the sphere");
    for (i, j) in [(0usize, 0usize), (w as usize - 1, 0), (0, h as usize - 1), (w as usize - 1, h as usize - 1)] {
        let k = 3 * (j * w as usize + i);
        assert_eq!(boxed.rgb[k..k + 3], bare.rgb[k..k + 3], "corner pixel ({i}, {j}) shows a wall");
    }
    // The back faces are drawn: some pixels around the sphere differ from the background.
    let differ = (0..(w * h) as usize).filter(|&p| boxed.rgb[3 * p..3 * p + 3] != bare.rgb[3 * p..3 * p + 3]).count();
    // By hand the three back faces fill the box's outline, about 1/6 of the image.
    assert!(differ > 1000, "only {differ} pixels show the box");
}

#[test]
fn the_drum_and_hopper_examples_walls_are_drawn_without_hiding_the_particles() {
    // Issue 8: walls and meshes drawn in the renderer for the drum (a capped cylinder) and the
    // hopper (four planes, an STL plate with an orifice, a plug disc, a catch floor). Seen from
    // each scene's own camera, a few spheres inside keep every pixel they have without walls (the
    // near side and front walls are left out), and the walls fill a good part of the picture.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for (name, centre, min_wall_px) in [("drum", [0.0, 0.0, -0.02], 3000), ("hopper", [0.0, 0.0, 0.01], 1500)] {
        let scene = grains_core::Scene::load(&root.join(format!("{name}.toml"))).unwrap_or_else(|e| panic!("{e}"));
        let c = scene.camera.clone().expect("the example has a camera");
        let (w, h) = (160u32, 90u32);
        let cam = PinholeCamera::look_at(c.position, c.look_at, c.up, c.fov_deg, w, h).unwrap();
        let pos: Vec<[f64; 3]> = (0..5).map(|k| [centre[0] + 0.004 * (k as f64 - 2.0), centre[1], centre[2]]).collect();
        let fr = frame(&pos, &[0.002; 5], &[[1.0, 0.0, 0.0, 0.0]; 5]);
        let mut b = Bounds::empty();
        b.add_frame(&fr, [0.0, 0.0, 1.0]);
        let render = |walls: &[WallShape]| {
            let setup = Setup::new(&b, walls, scene.gravity, beach(), cam.position);
            render_frame(&fr, &setup, &cam, 1, false).0
        };
        let walled = render(&scene.wall_shapes());
        let bare = render(&[square(2, -100.0, (100.0, 0.0), 0.4)]);
        let area: f32 = bare.coverage.iter().sum();
        assert!(area > 20.0, "{name}: spheres cover only {area} px");
        assert_eq!(walled.coverage, bare.coverage, "{name}: the walls hide part of the particles");
        let differ =
            (0..(w * h) as usize).filter(|&p| walled.rgb[3 * p..3 * p + 3] != bare.rgb[3 * p..3 * p + 3]).count();
        assert!(differ > min_wall_px, "{name}: only {differ} pixels show walls");
    }
}
