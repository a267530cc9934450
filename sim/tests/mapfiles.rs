//! Map files as a user brings them: bad input is one clear error, random bytes never panic,
//! unknown pixels stay unknown territory, and where the map's origin lies changes nothing.

use crate::util::load_error;
use fare_sim::generate::{WorldKind, WorldSize, generate};
use fare_sim::mapfile::ros;
use fare_sim::{MapOptions, Point2, SimConfig, Simulator, World};
use proptest::prelude::*;
use std::path::Path;

/// A map_server YAML beside `image`, with `extra` lines appended.
fn write_yaml(
    dir: &Path,
    image: &str,
    res: f64,
    origin: (f64, f64),
    extra: &str,
) -> std::path::PathBuf {
    let p = dir.join("map.yaml");
    std::fs::write(
        &p,
        format!(
            "image: {image}\nresolution: {res}\norigin: [{}, {}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}",
            origin.0, origin.1
        ),
    )
    .unwrap();
    p
}

/// A 0.05 m map: a 12 m × 8 m room (walls 2 px), a 0.9 m door into a 6 m × 8 m room, and an
/// unknown margin of 20 px around both. Returned as PGM bytes (row 0 = top).
fn two_rooms_pgm() -> Vec<u8> {
    let (w, h) = (440u32, 240u32);
    let mut px = vec![205u8; (w * h) as usize];
    for y in 20..220 {
        for x in 20..420 {
            let wall =
                !(22..218).contains(&y) || !(22..418).contains(&x) || (260..262).contains(&x);
            let door = (260..262).contains(&x) && (100..118).contains(&y);
            px[(y * w + x) as usize] = if wall && !door { 0 } else { 254 };
        }
    }
    let mut out = format!("P5\n{w} {h}\n255\n").into_bytes();
    out.extend(px);
    out
}

#[test]
fn random_bytes_as_a_pgm_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = write_yaml(dir.path(), "m.pgm", 0.05, (0.0, 0.0), "");
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig::with_cases(256));
    let header =
        prop_oneof![Just(b"P5\n".to_vec()), Just(b"P5\n4 4\n255\n".to_vec()), Just(Vec::new())];
    runner
        .run(&(header, proptest::collection::vec(any::<u8>(), 0..400)), |(h, body)| {
            let mut bytes = h;
            bytes.extend(body);
            std::fs::write(dir.path().join("m.pgm"), &bytes).unwrap();
            // Ok or a map error; never a panic.
            if let Err(e) = World::from_path(&yaml, &MapOptions::default()) {
                prop_assert!(e.to_string().contains("m.pgm") || e.to_string().contains("map.yaml"));
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn bad_map_values_are_one_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.pgm"), two_rooms_pgm()).unwrap();
    let cases = [
        ("resolution: 0.0", "resolution must be"),
        ("resolution: -0.05", "resolution must be"),
        ("resolution: .nan", "resolution must be"),
        ("resolution: 1e300", "resolution must be"),
        ("resolution: 6.0", "resolution must be"),
        ("resolution: 1e-6", "no free cell"),
        ("resolution: 1e-300", "no free cell"),
    ];
    for (line, want) in cases {
        let p = dir.path().join("map.yaml");
        std::fs::write(
            &p,
            format!("image: m.pgm\n{line}\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"),
        )
        .unwrap();
        let e = load_error(&p, &MapOptions::default());
        assert!(e.contains(want) && e.contains("map.yaml"), "{line}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
    // A map with no free cell, and starts outside the map or in a wall.
    let p = write_yaml(dir.path(), "m.pgm", 0.05, (0.0, 0.0), "");
    let world = World::from_path(&p, &MapOptions::default()).unwrap();
    assert!(world.grid.is_free(world.grid.spec.cell_at(world.start)));
    for (start, want) in [((-3.0, 1.0), "lies outside the map"), ((1.05, 1.05), "is in collision")]
    {
        let opts = MapOptions { start: Some(Point2::new(start.0, start.1)), ..Default::default() };
        let e = load_error(&p, &opts);
        assert!(e.contains(want) && e.contains("--start") && e.contains("map.yaml"), "{e}");
    }
    let p = write_yaml(dir.path(), "m.pgm", 0.05, (0.0, 0.0), "start: [1.05, 1.05]\n");
    let e = load_error(&p, &MapOptions::default());
    assert!(e.contains("start: (1.05, 1.05) is in collision") && e.contains("clearance"), "{e}");
    let mut black = b"P5\n40 40\n255\n".to_vec();
    black.extend([0u8; 1600]);
    std::fs::write(dir.path().join("black.pgm"), black).unwrap();
    let p = write_yaml(dir.path(), "black.pgm", 0.05, (0.0, 0.0), "");
    let e = load_error(&p, &MapOptions::default());
    assert!(e.contains("no free cell"), "{e}");
}

#[test]
fn images_over_the_pixel_limit_are_refused_before_decoding() {
    let dir = tempfile::tempdir().unwrap();
    // A PGM header claiming 10000 × 10000 pixels (only the header is read).
    let mut big = b"P5\n10000 10000\n255\n".to_vec();
    big.extend([254u8; 64]);
    std::fs::write(dir.path().join("big.pgm"), big).unwrap();
    let p = write_yaml(dir.path(), "big.pgm", 0.05, (0.0, 0.0), "");
    let e = load_error(&p, &MapOptions::default());
    assert!(e.contains("10000 × 10000") && e.contains("limit") && e.contains("crop"), "{e}");
    // Within the pixel limit but over the planning-cell limit: 2100² cells of 0.4 m.
    let mut wide = b"P5\n2100 2100\n255\n".to_vec();
    wide.extend(vec![254u8; 2100 * 2100]);
    std::fs::write(dir.path().join("wide.pgm"), wide).unwrap();
    let p = write_yaml(dir.path(), "wide.pgm", 0.4, (0.0, 0.0), "");
    let e = load_error(&p, &MapOptions::default());
    assert!(e.contains("planning cells") && e.contains("map_cell_m"), "{e}");
    #[cfg(unix)]
    {
        let p = write_yaml(dir.path(), "/dev/zero", 0.05, (0.0, 0.0), "");
        let e = load_error(&p, &MapOptions::default());
        assert!(e.contains("not a regular file"), "{e}");
    }
}

#[test]
fn unknown_pixels_are_unknown_territory_and_doors_stay_open() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.pgm"), two_rooms_pgm()).unwrap();
    let p = write_yaml(dir.path(), "m.pgm", 0.05, (0.0, 0.0), "");
    let world = World::from_path(&p, &MapOptions::default()).unwrap();
    let spec = world.grid.spec;
    assert_eq!((spec.width, spec.height, spec.resolution_m), (55, 30, 0.4));
    // The unknown margin is unknown, not wall.
    assert_eq!(world.grid.state(fare_sim::CellIndex::new(0, 0)), fare_sim::Truth::Unknown);
    let sim = Simulator::new(world, SimConfig::default());
    // Both rooms (11.9 m and 7.8 m by 9.8 m) are reachable through the 0.9 m door: 48 × 24
    // pooled cells of floor plus the door's one cell.
    let m = sim.metrics();
    assert!((m.reachable_m2 - 1153.0 * 0.16).abs() < 1e-6, "{m:?}");
    assert!(m.observable_m2 >= m.reachable_m2);
}

/// Runs a scripted walk (the same cell moves) on `world` and returns what can differ.
fn scripted_walk(world: World) -> (Vec<u64>, f64, Vec<(i64, i64)>) {
    let mut sim = Simulator::new(world, SimConfig::default());
    sim.scan();
    let spec = sim.world().grid.spec;
    let s = spec.cell_at(sim.pose());
    let mut cells = vec![];
    for (dx, dy) in [(3, 0), (3, 1), (6, 1), (10, 2), (14, 4), (20, 4)] {
        let c = fare_sim::CellIndex::new(s.x + dx, s.y + dy);
        if sim.move_along(&[spec.center(c)]).is_ok() {
            cells.push((dx, dy));
        }
    }
    let obs =
        sim.observed().chunks(64).map(|c| c.iter().fold(0u64, |h, &b| h * 2 + b as u64)).collect();
    (obs, sim.metrics().distance_m, cells)
}

#[test]
fn the_same_map_at_two_origins_gives_identical_scans_and_moves() {
    let world = generate(WorldKind::Indoor, WorldSize::Small, 3).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut runs = vec![];
    for (k, origin) in [(0, (0.0, 0.0)), (1, (-123.2, 56.8)), (2, (400.0, -77.6))] {
        let mut w = world.clone();
        let shift = Point2::new(origin.0, origin.1);
        w.grid.spec.origin = shift;
        w.start = Point2::new(world.start.x + shift.x, world.start.y + shift.y);
        let p = dir.path().join(format!("o{k}.yaml"));
        ros::save(&w, &p).unwrap();
        runs.push(scripted_walk(World::from_path(&p, &MapOptions::default()).unwrap()));
    }
    for r in &runs[1..] {
        assert_eq!(r.0, runs[0].0, "observed cells differ");
        assert_eq!(r.2, runs[0].2, "moves differ");
        assert!((r.1 - runs[0].1).abs() < 1e-9, "{} vs {}", r.1, runs[0].1);
    }
}

/// A 0.4 m map (kept as it is, no pooling) whose left 8 × 8 cells are the floor and whose
/// column x = 9 holds one probe pixel per row, `probes[row]` (row 0 = top of the image);
/// returns the probes' cells as the loader read them, top row first.
fn read_probes(
    dir: &Path,
    mode: &str,
    negate: u8,
    floor: [u8; 4],
    probes: &[[u8; 4]],
) -> Vec<fare_sim::Truth> {
    let (w, h) = (10u32, probes.len().max(8) as u32);
    let mut img = image::RgbaImage::from_pixel(w, h, [0, 0, 0, 255].into());
    for y in 0..8.min(h) {
        for x in 0..8 {
            img.put_pixel(x, y, floor.into());
        }
    }
    for (y, p) in probes.iter().enumerate() {
        img.put_pixel(9, y as u32, (*p).into());
    }
    img.save(dir.join("m.png")).unwrap();
    let p = dir.join("map.yaml");
    std::fs::write(
        &p,
        format!(
            "image: m.png\nmode: {mode}\nresolution: 0.4\norigin: [0.0, 0.0, 0.0]\nnegate: {negate}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        ),
    )
    .unwrap();
    let world = World::from_path(&p, &MapOptions::default()).unwrap();
    assert_eq!(world.grid.spec.resolution_m, 0.4);
    (0..probes.len())
        .map(|row| world.grid.state(fare_sim::CellIndex::new(9, (h as usize - 1 - row) as i64)))
        .collect()
}

#[test]
fn scale_and_raw_modes_read_the_pixels_as_map_server_does() {
    use fare_sim::Truth::{Free, Occupied, Unknown};
    let dir = tempfile::tempdir().unwrap();
    let grey = |v: u8, a: u8| [v, v, v, a];
    // scale: occupancy (255 − v)/255 against the thresholds; any transparency is unknown.
    let scale = read_probes(
        dir.path(),
        "scale",
        0,
        grey(254, 255),
        &[grey(0, 255), grey(254, 255), grey(128, 255), grey(254, 100), grey(0, 0)],
    );
    assert_eq!(scale, [Occupied, Free, Unknown, Unknown, Unknown]);
    // trinary ignores alpha (only scale reads it); negate flips the occupancy.
    let trinary = read_probes(dir.path(), "trinary", 1, grey(0, 255), &[grey(254, 100)]);
    assert_eq!(trinary, [Occupied]);
    // raw: the value is the occupancy in percent, negate does not apply, > 100 is unknown.
    let raw = read_probes(
        dir.path(),
        "raw",
        1,
        grey(0, 255),
        &[
            grey(100, 255),
            grey(0, 255),
            grey(50, 255),
            grey(66, 255),
            grey(19, 255),
            grey(255, 255),
        ],
    );
    assert_eq!(raw, [Occupied, Free, Unknown, Occupied, Free, Unknown]);
}
