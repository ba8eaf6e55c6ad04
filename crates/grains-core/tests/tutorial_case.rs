//! The tutorial's one-particle case against physics.md's analytic results and the tutorial
//! program's own trajectory (tests/data/tutorial_motion_data_every10.csv, copied from
//! shared/reference/: every tenth row the tutorial's Python program wrote).

mod common;
use grains_core::{Scene, Simulation};

const R: f64 = 0.01;

struct Trace {
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    vx: Vec<f64>,
    wz: Vec<f64>,
}

fn trace(scene: &Scene) -> Trace {
    let mut sim = Simulation::new(scene);
    let mut tr = Trace { t: vec![0.0], x: vec![0.0], y: vec![R], vx: vec![0.5], wz: vec![0.0] };
    common::run(&mut sim, scene.steps, |s| {
        let p = &s.world.particles;
        tr.t.push(s.time());
        tr.x.push(p.position[0][0]);
        tr.y.push(p.position[0][1]);
        tr.vx.push(p.velocity[0][0]);
        tr.wz.push(p.angular_velocity[0][2]);
    });
    tr
}

/// Onset of pure rolling (slip vx + ωz r crosses zero, interpolated) and the first time |vx| < 1e-3 m/s
/// after it, as shared/peers/analyse_single.py defines them.
fn onset_and_stop(tr: &Trace) -> (f64, f64, f64) {
    let mut onset = None;
    let mut stop = None;
    for k in 1..tr.t.len() {
        let s0 = tr.vx[k - 1] + tr.wz[k - 1] * R;
        let s1 = tr.vx[k] + tr.wz[k] * R;
        if onset.is_none() && tr.t[k] > 0.005 && s1 <= 0.0 {
            let w = s0 / (s0 - s1);
            onset = Some(tr.t[k - 1] + w * (tr.t[k] - tr.t[k - 1]));
        }
        if onset.is_some() && stop.is_none() && tr.vx[k].abs() < 1e-3 {
            stop = Some((tr.t[k], tr.x[k]));
        }
    }
    let (ts, xs) = stop.expect("the sphere stops");
    (onset.expect("pure rolling starts"), ts, xs)
}

#[test]
fn rest_overlap_is_mg_over_kn() {
    // physics.md: at rest the overlap is m g / k_n = 4.11e-6 m.
    let tr = trace(&Scene::tutorial());
    let m = 4.0 / 3.0 * std::f64::consts::PI * R.powi(3) * 1000.0;
    let expected = m * 9.81 / 1e4;
    let overlap = R - tr.y.last().unwrap();
    assert!((overlap - expected).abs() / expected < 0.005, "overlap {overlap:e} vs m g/k_n {expected:e}");
}

#[test]
fn rolling_onset_stop_time_and_distance_match_the_analytic_solution() {
    let tr = trace(&Scene::tutorial());
    let (onset, stop, _) = onset_and_stop(&tr);
    // t1 = v0/(g(μ + 5/2(μ − μ_r))) = 0.0927 s; t2 = t1 + v1/(5/7 μ_r g) = 0.2548 s (physics.md).
    let (v0, g, mu, mur): (f64, f64, f64, f64) = (0.5, 9.81, 0.3, 0.2);
    let t1 = v0 / (g * (mu + 2.5 * (mu - mur)));
    let v1 = v0 - mu * g * t1;
    let t2 = t1 + v1 / (5.0 / 7.0 * mur * g);
    let d = v0 * t1 - 0.5 * mu * g * t1 * t1 + v1 * v1 / (2.0 * 5.0 / 7.0 * mur * g);
    assert!((t1 - 0.0927).abs() < 1e-4 && (t2 - 0.2548).abs() < 1e-4 && (d - 0.05213).abs() < 1e-5);
    assert!((onset - t1).abs() / t1 < 0.05, "onset {onset} s vs {t1} s");
    assert!((stop - t2).abs() / t2 < 0.01, "stop {stop} s vs {t2} s");
    let x_end = *tr.x.last().unwrap();
    assert!((x_end - d).abs() / d < 0.002, "distance {x_end} m vs {d} m");
}

#[test]
fn trajectory_follows_the_tutorial_program_within_0_1_mm() {
    let tr = trace(&Scene::tutorial());
    let text = include_str!("data/tutorial_motion_data_every10.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (cs, cx, cy) = (col("step"), col("x"), col("y"));
    let mut rows = 0;
    let mut worst = 0.0f64;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let step: usize = f[cs].parse().unwrap();
        let (x, y): (f64, f64) = (f[cx].parse().unwrap(), f[cy].parse().unwrap());
        let d = ((tr.x[step] - x).powi(2) + (tr.y[step] - y).powi(2)).sqrt();
        worst = worst.max(d);
        rows += 1;
    }
    assert_eq!(rows, 3001);
    assert!(worst < 1e-4, "largest distance from the tutorial program's trajectory: {worst:e} m");
}

#[test]
fn sliding_without_rolling_friction_ends_rolling_at_five_sevenths_v0() {
    // μ_r = 0: pure rolling at v = 5/7 v0, kept thereafter (no rolling resistance).
    let text = Scene::tutorial().source_text.replace("rolling_friction = 0.2", "rolling_friction = 0.0");
    let mut s = common::scene(&text);
    s.steps = 20000;
    let tr = trace(&s);
    let v = *tr.vx.last().unwrap();
    let expected = 5.0 / 7.0 * 0.5;
    assert!((v - expected).abs() / expected < 0.005, "v = {v} vs 5/7 v0 = {expected}");
    let slip = v + tr.wz.last().unwrap() * R;
    assert!(slip.abs() < 1e-3 * v, "still slipping: {slip}");
}

#[test]
fn the_tutorials_own_sliding_rule_also_reproduces_the_analytic_result() {
    // tangential = "reset" (the tutorial program's rule) must give the same stop within 1 %.
    let text = Scene::tutorial().source_text.replace("[simulation]", "[simulation]\ntangential = \"reset\"");
    let tr = trace(&common::scene(&text));
    let (_, stop, _) = onset_and_stop(&tr);
    assert!((stop - 0.2548).abs() / 0.2548 < 0.01, "stop {stop}");
}

#[test]
fn velocity_verlet_gives_the_same_rolling_and_stop() {
    let text = Scene::tutorial().source_text.replace("[simulation]", "[simulation]\nintegrator = \"velocity_verlet\"");
    let tr = trace(&common::scene(&text));
    let (onset, stop, _) = onset_and_stop(&tr);
    assert!((onset - 0.0927).abs() / 0.0927 < 0.05, "onset {onset}");
    assert!((stop - 0.2548).abs() / 0.2548 < 0.01, "stop {stop}");
    let x_end = *tr.x.last().unwrap();
    assert!((x_end - 0.05213).abs() / 0.05213 < 0.002, "distance {x_end}");
}
