//! ROS map_server maps: a YAML file (`image`, `resolution`, `origin`, `negate`,
//! `occupied_thresh`, `free_thresh`, optional `mode`) naming a PGM/PNG image.
//!
//! Reading follows map_server: p = (255 − v) / 255 (v / 255 when `negate`), occupied when
//! p > `occupied_thresh`, free when p < `free_thresh`, unknown otherwise; image row 0 is the
//! *top* of the map. Unknown cells become occupied ground truth. The origin's yaw is ignored,
//! as by most of ROS. FARE adds an optional `start: [x, y]` key (metres); map_server ignores it.
//!
//! Writing produces what Nav2's map_saver writes (free 254, occupied 0, thresholds 0.65/0.25,
//! keys in its order), plus `start`.

use super::{auto_start, err};
use crate::error::{MapFileError, Result};
use crate::grid::{CellIndex, GridSpec};
use crate::math::Point2;
use crate::world::{OccupancyGrid, World};
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapYaml {
    image: String,
    resolution: f64,
    origin: Vec<f64>,
    #[serde(default)]
    negate: i64,
    occupied_thresh: f64,
    free_thresh: f64,
    #[serde(default)]
    mode: Option<String>,
    #[serde(default)]
    start: Option<Vec<f64>>,
}

/// Reads a map_server YAML and its image.
pub fn load(path: &Path) -> Result<World> {
    let text = std::fs::read_to_string(path).map_err(|e| err(path, e.into()))?;
    let y: MapYaml =
        serde_yaml_ng::from_str(&text).map_err(|e| err(path, MapFileError::Yaml(e.to_string())))?;
    let bad = |m: String| err(path, MapFileError::Value(m));
    if !(y.resolution.is_finite() && y.resolution > 0.0) {
        return Err(bad(format!(
            "resolution must be a positive number of metres per pixel, got {}",
            y.resolution
        )));
    }
    if y.origin.len() != 3 || y.origin.iter().any(|v| !v.is_finite()) {
        return Err(bad(format!("origin must be [x, y, yaw], got {:?}", y.origin)));
    }
    if !(0.0..=1.0).contains(&y.free_thresh)
        || !(0.0..=1.0).contains(&y.occupied_thresh)
        || y.free_thresh > y.occupied_thresh
    {
        return Err(bad(format!(
            "need 0 <= free_thresh <= occupied_thresh <= 1, got free_thresh {} and occupied_thresh {}",
            y.free_thresh, y.occupied_thresh
        )));
    }
    if !matches!(y.negate, 0 | 1) {
        return Err(bad(format!("negate must be 0 or 1, got {}", y.negate)));
    }
    let mode = y.mode.as_deref().unwrap_or("trinary");
    if !matches!(mode, "trinary" | "scale" | "raw") {
        return Err(bad(format!("mode must be trinary, scale or raw, got {mode:?}")));
    }
    let image_path = path.parent().unwrap_or(Path::new(".")).join(&y.image);
    let img = image::open(&image_path)
        .map_err(|e| err(&image_path, MapFileError::Image(e.to_string())))?
        .into_rgba8();
    let (w, h) = img.dimensions();
    if w == 0 || h == 0 {
        return Err(err(&image_path, MapFileError::Image("image has no pixels".into())));
    }
    let spec = GridSpec {
        width: w,
        height: h,
        resolution_m: y.resolution,
        origin: Point2::new(y.origin[0], y.origin[1]),
    };
    let mut grid = OccupancyGrid::new_free(spec);
    for (px, py, p) in img.enumerate_pixels() {
        let [r, g, b, a] = p.0;
        let v = (r as u32 + g as u32 + b as u32) / 3;
        let free = if mode == "raw" {
            v == 0
        } else {
            let occ = if y.negate == 1 { v as f64 / 255.0 } else { (255 - v) as f64 / 255.0 };
            a > 0 && occ < y.free_thresh
        };
        grid.set_occupied(CellIndex::new(px as i64, (h - 1 - py) as i64), !free);
    }
    let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("map").to_string();
    let start = match y.start {
        Some(s) if s.len() == 2 && s.iter().all(|v| v.is_finite()) => Point2::new(s[0], s[1]),
        Some(s) => return Err(bad(format!("start must be [x, y] in metres, got {s:?}"))),
        None => auto_start(&grid)
            .ok_or_else(|| err(path, MapFileError::NoStart("the map has no free cell".into())))?,
    };
    World::new(name, grid, start).map_err(|e| err(path, MapFileError::NoStart(e.to_string())))
}

/// Writes `world` as `yaml_path` plus a PGM beside it with the same stem.
pub fn save(world: &World, yaml_path: &Path) -> Result<()> {
    let spec = world.grid.spec;
    let pgm_path = yaml_path.with_extension("pgm");
    let mut img = image::GrayImage::new(spec.width, spec.height);
    for (px, py, p) in img.enumerate_pixels_mut() {
        let c = CellIndex::new(px as i64, (spec.height - 1 - py) as i64);
        p.0 = [if world.grid.is_free(c) { 254 } else { 0 }];
    }
    img.save_with_format(&pgm_path, image::ImageFormat::Pnm)
        .map_err(|e| err(&pgm_path, MapFileError::Image(e.to_string())))?;
    let image_name = pgm_path.file_name().and_then(|n| n.to_str()).unwrap_or("map.pgm");
    let yaml = format!(
        "image: {image_name}\nmode: trinary\nresolution: {}\norigin: [{}, {}, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\nstart: [{}, {}]\n",
        spec.resolution_m, spec.origin.x, spec.origin.y, world.start.x, world.start.y
    );
    std::fs::write(yaml_path, yaml).map_err(|e| err(yaml_path, e.into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{WorldKind, WorldSize, generate};

    #[test]
    fn round_trip_preserves_every_cell_and_the_start() {
        let dir = tempfile::tempdir().unwrap();
        let world = generate(WorldKind::Indoor, WorldSize::Small, 3).unwrap();
        let p = dir.path().join("office.yaml");
        save(&world, &p).unwrap();
        let back = load(&p).unwrap();
        assert_eq!(back.grid, world.grid);
        assert_eq!(back.start, world.start);
        assert_eq!(back.name, "office");
    }

    #[test]
    fn malformed_yaml_names_the_problem() {
        let dir = tempfile::tempdir().unwrap();
        let world = generate(WorldKind::Forest, WorldSize::Small, 1).unwrap();
        let p = dir.path().join("m.yaml");
        save(&world, &p).unwrap();
        let good = std::fs::read_to_string(&p).unwrap();
        let cases = [
            (good.replace("resolution: 0.4", "resolution: -1"), "resolution must be a positive"),
            (good.replace("resolution: 0.4\n", ""), "missing field `resolution`"),
            (good.replace("origin: [0, 0, 0]", "origin: [0, 0]"), "origin must be [x, y, yaw]"),
            (
                good.replace("free_thresh: 0.25", "free_thresh: 0.9"),
                "free_thresh <= occupied_thresh",
            ),
            (good.replace("mode: trinary", "mode: fancy"), "mode must be trinary"),
            (good.replace("image: m.pgm", "image: missing.pgm"), "missing.pgm"),
            (good.clone() + "colour: blue\n", "unknown field `colour`"),
            ("image: [unclosed".to_string(), "bad YAML"),
            (good.replace("start: [", "start: [1, "), "start must be [x, y]"),
        ];
        for (text, want) in cases {
            std::fs::write(&p, &text).unwrap();
            let e = format!("{}", load(&p).unwrap_err());
            assert!(e.contains(want), "expected {want:?} in {e:?}");
            assert!(e.contains("m.yaml") || e.contains("missing.pgm"), "{e}");
        }
    }

    #[test]
    fn truncated_image_is_an_error_not_a_panic() {
        let dir = tempfile::tempdir().unwrap();
        let world = generate(WorldKind::Warehouse, WorldSize::Small, 1).unwrap();
        let p = dir.path().join("w.yaml");
        save(&world, &p).unwrap();
        let pgm = dir.path().join("w.pgm");
        let bytes = std::fs::read(&pgm).unwrap();
        std::fs::write(&pgm, &bytes[..bytes.len() / 2]).unwrap();
        let e = load(&p).unwrap_err().to_string();
        assert!(e.contains("bad image") && e.contains("w.pgm"), "{e}");
        std::fs::write(&pgm, b"P5\n10 10\n255\n").unwrap();
        assert!(load(&p).is_err());
    }

    #[test]
    fn map_without_start_gets_one_in_its_largest_free_region() {
        let dir = tempfile::tempdir().unwrap();
        let world = generate(WorldKind::Indoor, WorldSize::Small, 2).unwrap();
        let p = dir.path().join("s.yaml");
        save(&world, &p).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let cut: String =
            text.lines().filter(|l| !l.starts_with("start")).map(|l| format!("{l}\n")).collect();
        std::fs::write(&p, cut).unwrap();
        let w = load(&p).unwrap();
        assert!(w.grid.is_free(w.grid.spec.cell_at(w.start)));
    }
}
