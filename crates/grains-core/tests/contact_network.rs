//! The contact network (`[output] contacts = true`): a settled column of three spheres on a floor
//! carries the weight above each contact (statics: 2mg below the middle sphere, mg above it), the
//! overlap is F/k_n (linear law), nothing slides, and the file lists each pair between the two
//! centres.

use grains_core::output::vtp::decode_vtk_xml;
use grains_core::run::{run_scene, RunOptions};
use grains_core::world::sphere_mass;
use grains_core::Scene;
use std::path::PathBuf;

fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grains-contacts-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const R: f64 = 0.005;
const K: f64 = 1e4;

fn column(contacts: bool) -> String {
    let mut t = format!(
        "[simulation]\ntime_step = 1e-5\nsteps = 20000\ngravity = [0, -9.81, 0]\n\
         [[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = {K}\nrestitution = 0.3\nsliding_friction = 0.5\n\
         [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\
         [output]\noutput_frequency = 5000\ncontacts = {contacts}\n"
    );
    for k in 0..3 {
        t += &format!("[[particle]]\nradius = {R}\nposition = [0, {}, 0]\n", R * (1.0 + 2.0 * k as f64));
    }
    t
}

#[test]
fn a_settled_column_carries_the_weight_above_each_contact() {
    let dir = tempdir("column");
    let scene = Scene::parse_in(&column(true), "<test>", &dir).unwrap_or_else(|e| panic!("{e}"));
    let mut warn = |_: &str| {};
    let opts = RunOptions::new(&mut warn);
    run_scene(&scene, &dir.join("run"), opts).unwrap_or_else(|e| panic!("{e}"));

    // 20000 / 5000 = 4 frames at multiples below `steps`, plus the end state: 5 entries.
    let pvd = std::fs::read_to_string(dir.join("run/contacts.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 5, "{pvd}");
    let last = std::fs::read(dir.join("run/contacts/contacts_0004.vtp")).unwrap();
    let x = decode_vtk_xml(&last).unwrap();
    let f = |name: &str| x.array("CellData", name).unwrap_or_else(|| panic!("no {name}")).values.to_f64();
    let (fn_, ft, ov, sl) = (f("normal_force"), f("tangential_force"), f("overlap"), f("sliding"));
    let (ii, jj) = (f("id_i"), f("id_j"));
    assert_eq!(fn_.len(), 2, "two sphere–sphere contacts (the floor is not part of the network)");

    let mg = sphere_mass(R, 2500.0) * 9.81;
    for c in 0..2 {
        let lower = ii[c].min(jj[c]) as usize;
        // Contact 0–1 carries spheres 1 and 2; contact 1–2 carries sphere 2 (after 0.2 s of
        // settling with e = 0.3 the oscillation is gone: within 0.1 %).
        let want = mg * (2 - lower) as f64;
        assert!((fn_[c] - want).abs() < 1e-3 * want, "contact {c}: F_n {} want {want}", fn_[c]);
        assert!((ov[c] - want / K).abs() < 1e-3 * want / K, "contact {c}: overlap {} want {}", ov[c], want / K);
        assert!(ft[c] < 1e-6 * want, "contact {c}: F_t {}", ft[c]);
        assert_eq!(sl[c], 0.0);
    }
    // Each line joins the two centres: points 2c and 2c + 1 are one diameter apart less the overlap.
    let pts = x.array("Points", "Points").unwrap().values.to_f64();
    assert_eq!(pts.len(), 12);
    for c in 0..2 {
        let d = ((0..3).map(|k| (pts[6 * c + k] - pts[6 * c + 3 + k]).powi(2)).sum::<f64>()).sqrt();
        assert!((d - (2.0 * R - ov[c])).abs() < 1e-12, "contact {c}: length {d}");
    }
    assert_eq!(x.n_points, 4);
    let offsets = x.array("Lines", "offsets").unwrap().values.to_f64();
    assert_eq!(offsets, vec![2.0, 4.0]);
}

#[test]
fn without_the_key_no_network_is_written_and_it_needs_vtp() {
    let dir = tempdir("off");
    let scene = Scene::parse_in(&column(false), "<test>", &dir).unwrap();
    let mut warn = |_: &str| {};
    let opts = RunOptions::new(&mut warn);
    run_scene(&scene, &dir.join("run"), opts).unwrap();
    assert!(!dir.join("run/contacts.pvd").exists() && !dir.join("run/contacts").exists());
    let bad = column(true).replace("contacts = true", "contacts = true\nvtp = false");
    let e = Scene::parse_in(&bad, "<test>", &dir).unwrap_err().to_string();
    assert!(e.contains("contacts") && e.contains("vtp"), "{e}");
}

#[test]
fn a_contact_sliding_at_the_coulomb_limit_is_flagged() {
    // Two spheres meet head-on at 0.1 m/s each while one moves 1 m/s across the other: the
    // tangential spring would reach k·v·t ≈ 2 N in 0.2 ms, far above μ·F_n ≈ 0.1 N, so the
    // contact slides with F_t = μ·F_n (physics.md, Coulomb limit), μ = 0.5.
    let dir = tempdir("slide");
    let text = format!(
        "[simulation]\ntime_step = 1e-5\nsteps = 40\ngravity = [0, 0, 0]\n\
         [[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = {K}\nrestitution = 0.5\nsliding_friction = 0.5\n\
         [output]\noutput_frequency = 20\ncontacts = true\n\
         [[particle]]\nradius = {R}\nposition = [0, 0, 0]\nvelocity = [0.1, 1.0, 0]\n\
         [[particle]]\nradius = {R}\nposition = [{}, 0, 0]\nvelocity = [-0.1, 0, 0]\n",
        2.0 * R + 1e-7
    );
    let scene = Scene::parse_in(&text, "<test>", &dir).unwrap_or_else(|e| panic!("{e}"));
    let mut warn = |_: &str| {};
    let opts = RunOptions::new(&mut warn);
    run_scene(&scene, &dir.join("run"), opts).unwrap_or_else(|e| panic!("{e}"));
    let x = decode_vtk_xml(&std::fs::read(dir.join("run/contacts/contacts_0001.vtp")).unwrap()).unwrap();
    let f = |name: &str| x.array("CellData", name).unwrap().values.to_f64();
    let (fn_, ft, sl) = (f("normal_force"), f("tangential_force"), f("sliding"));
    assert_eq!(fn_.len(), 1);
    assert!(fn_[0] > 0.0);
    assert!((ft[0] - 0.5 * fn_[0]).abs() < 1e-9 * fn_[0], "F_t {} μF_n {}", ft[0], 0.5 * fn_[0]);
    assert_eq!(sl[0], 1.0);
}
