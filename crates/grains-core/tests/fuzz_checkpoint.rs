//! Fuzzing the checkpoint reader (`grains_core::checkpoint`): every input must be refused with a
//! message, or read back into a simulation of its scene that then steps without a panic. Two
//! targets: the bytes as mutated (the header and checksum catch nearly all), and the same with the
//! header's length and CRC-32 set to fit the mutated payload, so the payload decoder and the state
//! checks see damaged data behind a good checksum. `GRAINS_FUZZ_CASES=N` for a long run.

mod fuzz;

use fuzz::Verdict;
use grains_core::checkpoint::{decode, HEADER_LEN};
use grains_core::{Scene, Simulation};

/// The scene the seed checkpoints were written for: walls, a pour (random state) and contacts.
const SCENE: &str = "[simulation]\ntime_step = 2e-5\nsteps = 1000\ngravity = [0, 0, -9.81]\n\
[[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 500\nrestitution = 0.3\nsliding_friction = 0.5\nrolling_friction = 0.1\n\
[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\n\
[[wall]]\nshape = \"cylinder\"\ncenter = [0, 0, 0.01]\naxis = [0, 0, 1]\nradius = 0.006\nlength = 0.02\n\
[[wall.motion]]\ntype = \"rotate\"\naxis = [0, 0, 1]\nangular_velocity = 2.0\n\
[[pour]]\nregion = { shape = \"box\", min = [-0.004, -0.004, 0.004], max = [0.004, 0.004, 0.018] }\nrate = 1000\ncount = 12\nsize = 1e-3\nvelocity = [0, 0, -0.3]\nseed = 3\n";

fn check(bytes: &[u8]) -> Verdict {
    let c = match decode(bytes) {
        Err(e) if e.0.is_empty() => return Err("a refusal with no message".into()),
        Err(_) => return Ok(()),
        Ok(c) => c,
    };
    let scene = Scene::parse(SCENE, "ck.toml").map_err(|e| e.to_string())?;
    let mut sim = Simulation::new(&scene);
    match c.restore(&mut sim) {
        Err(e) if e.0.is_empty() => Err("a refusal with no message".into()),
        Err(_) => Ok(()),
        Ok(_) => {
            fuzz::step_a_few(&mut sim, true);
            Ok(())
        }
    }
}

/// The header made to fit whatever payload follows it.
fn with_good_header(bytes: &[u8]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    if b.len() < HEADER_LEN {
        return b;
    }
    let payload_len = (b.len() - HEADER_LEN) as u64;
    b[28..36].copy_from_slice(&payload_len.to_le_bytes());
    let crc = crc32fast::hash(&b[HEADER_LEN..]);
    b[36..40].copy_from_slice(&crc.to_le_bytes());
    b
}

#[test]
fn fuzz_checkpoint_mutated() {
    fuzz::campaign("checkpoint", 300, fuzz::mutated(fuzz::seeds("checkpoint", &[".ckpt"]), 6), check);
}

#[test]
fn fuzz_checkpoint_payload() {
    fuzz::campaign("checkpoint-payload", 300, fuzz::mutated(fuzz::seeds("checkpoint", &[".ckpt"]), 4), |b| {
        check(&with_good_header(b))
    });
}

#[test]
fn checkpoint_seeds_and_regressions_replay() {
    fuzz::replay("checkpoint", "checkpoint", &[".ckpt"], check);
}

/// Write the seed checkpoints (`cargo test --release -p grains-core --test fuzz_checkpoint -- --ignored`):
/// the scene's state at steps 0, 300 and 900.
#[test]
#[ignore]
fn write_checkpoint_seeds() {
    let scene = Scene::parse(SCENE, "ck.toml").unwrap();
    let dir = fuzz::repo_root().join("fuzz/seeds/checkpoint");
    std::fs::create_dir_all(&dir).unwrap();
    let mut sim = Simulation::new(&scene);
    sim.compute_forces().unwrap();
    for stop in [0u64, 300, 900] {
        while sim.step < stop {
            sim.step().unwrap();
            if sim.next_event(sim.step - 1) == sim.step {
                sim.handle_events().unwrap();
            }
        }
        let bytes = grains_core::checkpoint::encode(&sim, &Default::default(), 0).unwrap();
        std::fs::write(dir.join(format!("step{stop}.ckpt")), bytes).unwrap();
    }
}

/// checkpoint-payload: a state with no particles and no wall slots, behind a good checksum, was
/// restored and then indexed its empty slot starts (a panic); now it is refused.
#[test]
fn a_state_without_its_contact_lists_is_refused() {
    let b = std::fs::read(fuzz::repo_root().join("fuzz/regressions/checkpoint/no_particles_no_slots.ckpt")).unwrap();
    let c = decode(&b).unwrap();
    let mut sim = Simulation::new(&Scene::parse(SCENE, "ck.toml").unwrap());
    let e = c.restore(&mut sim).unwrap_err();
    assert!(e.0.contains("does not fit the scene") && e.0.contains("contact lists are missing"), "{e}");
}
