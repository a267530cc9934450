//! A seconds-long smoke run of every fuzz target (no AFL++ needed): each seed of its corpus,
//! then a few thousand deterministic mutations of the seeds (bit flips, byte overwrites,
//! truncations, insertions, splices), must go through without a panic. The long,
//! coverage-guided runs are `scripts/fuzz.sh`.

use fare_fuzz::{TARGETS, Target};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

fn corpus(t: &Target) -> Vec<Vec<u8>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("corpus").join(t.name);
    let mut seeds: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect();
    seeds.sort();
    assert!(!seeds.is_empty(), "{} has no seeds", dir.display());
    seeds.into_iter().map(|(_, b)| b).collect()
}

fn mutate(rng: &mut ChaCha8Rng, seeds: &[Vec<u8>]) -> Vec<u8> {
    let mut b = seeds[rng.random_range(0..seeds.len())].clone();
    for _ in 0..rng.random_range(1..=4) {
        let n = b.len();
        match rng.random_range(0..6) {
            0 if n > 0 => {
                let i = rng.random_range(0..n);
                b[i] ^= 1 << rng.random_range(0..8);
            }
            1 if n > 0 => {
                let i = rng.random_range(0..n);
                b[i] = [0, 1, 0x7f, 0x80, 0xff, 0xfb, 0xfc, 0xfd][rng.random_range(0..8)];
            }
            2 => b.truncate(rng.random_range(0..=n)),
            3 => {
                let i = rng.random_range(0..=n);
                b.insert(i, rng.random());
            }
            4 => {
                let other = &seeds[rng.random_range(0..seeds.len())];
                let (i, j) = (rng.random_range(0..=n), rng.random_range(0..=other.len()));
                b.truncate(i);
                b.extend_from_slice(&other[j..]);
            }
            _ if n > 1 => {
                let (i, j) = (rng.random_range(0..n), rng.random_range(0..n));
                b.swap(i, j);
            }
            _ => {}
        }
    }
    b
}

fn smoke(t: &Target, mutations: usize) {
    let seeds = corpus(t);
    for s in &seeds {
        (t.run)(s);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    for _ in 0..mutations {
        (t.run)(&mutate(&mut rng, &seeds));
    }
}

#[test]
fn every_target_has_a_corpus_and_survives_mutations_of_it() {
    for t in TARGETS {
        // The map targets write files and decode images: fewer rounds keep this in seconds.
        let n = if t.name.starts_with("map-") { 300 } else { 3000 };
        smoke(t, n);
    }
}

#[test]
fn every_corpus_folder_is_a_target() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("corpus");
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(fare_fuzz::target(&name).is_some(), "corpus/{name} names no target");
    }
}

/// The seeds are valid inputs, so fuzzing starts from the decoders' success paths (rerun
/// `cargo run -p fare-fuzz --example seeds` when a layout changes and this fails).
#[test]
fn seeds_are_accepted_by_their_decoders() {
    use fare_protocol::*;
    fn ok<M: Message>(t: &str) {
        let t = fare_fuzz::target(t).unwrap();
        for s in corpus(t) {
            decode::<M>(&s).unwrap_or_else(|e| panic!("{}: {e}", t.name));
        }
    }
    ok::<GlobalGraphMsg>("protocol-graph");
    ok::<GlobalPathMsg>("protocol-path");
    ok::<EnvironmentMsg>("protocol-env");
    ok::<StatusMsg>("protocol-status");
    ok::<ReasonerStatusMsg>("protocol-reasoner-status");
    ok::<MapUpdateMsg>("protocol-map");
    ok::<PoseMsg>("protocol-pose");
    ok::<WaypointMsg>("protocol-waypoint");
    for s in corpus(fare_fuzz::target("llm-answer").unwrap()) {
        let text = String::from_utf8(s).unwrap();
        fare_reasoner::llm::answer::extract_json(&text).unwrap_or_else(|e| panic!("{text}: {e}"));
    }
    let dir = tempfile::tempdir().unwrap();
    for s in corpus(fare_fuzz::target("map-ros").unwrap()) {
        let nul = s.iter().position(|&b| b == 0).unwrap();
        std::fs::write(dir.path().join("map.yaml"), &s[..nul]).unwrap();
        std::fs::write(dir.path().join("map.pgm"), &s[nul + 1..]).unwrap();
        std::fs::write(dir.path().join("map.png"), &s[nul + 1..]).unwrap();
        fare_sim::mapfile::load(&dir.path().join("map.yaml"), &fare_sim::MapOptions::default())
            .unwrap();
    }
    for s in corpus(fare_fuzz::target("map-dungeon").unwrap()) {
        std::fs::write(dir.path().join("d.png"), &s).unwrap();
        fare_sim::mapfile::load(&dir.path().join("d.png"), &fare_sim::MapOptions::default())
            .unwrap();
    }
    ros2_seeds_are_accepted();
}

/// The ROS 2 seeds decode, the grid passes its checks, the TF seeds resolve the robot's pose
/// (on top of the harness's `map → odom`), and the attachment reads back.
fn ros2_seeds_are_accepted() {
    use fare_ros2::msg::{Odometry, PoseStamped, PoseWithCovarianceStamped, TFMessage};
    use fare_ros2::{Attachment, TfBuffer, TfFrames, cdr, geometry, validate_grid};
    for s in corpus(fare_fuzz::target("ros2-grid").unwrap()) {
        validate_grid(&cdr::decode(&s).unwrap()).unwrap();
    }
    for s in corpus(fare_fuzz::target("ros2-tf").unwrap()) {
        let msg: TFMessage = cdr::decode(&s[1..]).unwrap();
        let mut tf = TfBuffer::new();
        tf.set_transform(&fare_fuzz::map_to_odom(), true).unwrap();
        let update = tf.apply(&msg, s[0] & 1 == 1);
        assert!(update.rejected.is_empty(), "{update:?}");
        tf.robot_pose(&TfFrames::default()).unwrap();
    }
    for s in corpus(fare_fuzz::target("ros2-pose").unwrap()) {
        let pose = match s[0] % 4 {
            0 => cdr::decode::<Odometry>(&s[1..]).unwrap().pose.pose,
            1 => cdr::decode::<PoseWithCovarianceStamped>(&s[1..]).unwrap().pose.pose,
            2 => cdr::decode::<PoseStamped>(&s[1..]).unwrap().pose,
            _ => {
                Attachment::from_bytes(&s[1..]).unwrap();
                continue;
            }
        };
        geometry::pose_to_isometry(&pose).unwrap();
    }
}
