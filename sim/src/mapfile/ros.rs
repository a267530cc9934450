//! ROS map_server maps: a YAML file (`image`, `resolution`, `origin`, `negate`,
//! `occupied_thresh`, `free_thresh`, optional `mode`) naming a PGM/PNG image.
//!
//! Reading follows Nav2's map_server: a pixel's shade is the mean of its colour channels,
//! p = (255 − v) / 255 (v / 255 when `negate`). `trinary` (the default): occupied when
//! p > `occupied_thresh`, free when p < `free_thresh`, unknown otherwise. `scale`: the same,
//! and a pixel that is not fully opaque is unknown. `raw`: v is the occupancy in percent
//! (0–100, judged by the same thresholds), anything above 100 is unknown. Image row 0 is the
//! *top* of the map. The origin's yaw rotates the map about the origin ([`pool::rotate`]).
//! Unknown pixels are unknown ground truth ([`crate::world::Truth::Unknown`]). The map is
//! then pooled to the planning cell ([`pool::pool`]). FARE adds an optional `start: [x, y]`
//! key (metres, map frame); map_server ignores it.
//!
//! Writing produces what map_saver writes (free 254, occupied 0, unknown 205, thresholds
//! 0.65/0.196 — with 0.25, unknown 205 would read back as free — keys in its order), plus
//! `start`.

use super::MapOptions;
use super::pool::{self, Raster};
use super::read::{MAX_SOURCE_PIXELS, read_image, read_yaml};
use super::start::world_with_start;
use crate::error::{Error, MapFileError, Result};
use crate::grid::{CellIndex, GridSpec};
use crate::math::Point2;
use crate::world::{Truth, World};
use serde::Deserialize;
use std::path::Path;

/// Coarsest map resolution accepted, metres per pixel.
pub const MAX_RESOLUTION_M: f64 = 5.0;

/// How map_server reads a pixel: the YAML's `mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Occupied above `occupied_thresh`, free below `free_thresh`, unknown between (the
    /// default when the key is absent).
    Trinary,
    /// As [`Mode::Trinary`], and a pixel that is not fully opaque is unknown.
    Scale,
    /// The pixel's value is the occupancy in percent (0–100, judged by the same thresholds,
    /// `negate` does not apply); above 100 is unknown.
    Raw,
}

impl Mode {
    /// The mode a YAML `mode` value names (`trinary`, `scale` or `raw`, as map_server spells
    /// them); `None` for any other value.
    fn parse(name: &str) -> Option<Self> {
        match name {
            "trinary" => Some(Mode::Trinary),
            "scale" => Some(Mode::Scale),
            "raw" => Some(Mode::Raw),
            _ => None,
        }
    }
}

/// How one pixel becomes ground truth: the YAML's mode, thresholds and `negate`, checked.
#[derive(Debug, Clone, Copy)]
struct PixelRule {
    /// How the pixel's value is read.
    mode: Mode,
    /// Occupancy below this is free (0–1).
    free_thresh: f64,
    /// Occupancy above this is occupied (0–1, at least `free_thresh`).
    occupied_thresh: f64,
    /// Whether dark pixels are free (`negate: 1`).
    negate: bool,
}

impl PixelRule {
    /// The ground truth of an RGBA pixel; its shade is the mean of the colour channels.
    fn truth(&self, [r, g, b, a]: [u8; 4]) -> Truth {
        let v = (r as f64 + g as f64 + b as f64) / 3.0;
        match self.mode {
            Mode::Raw => {
                let percent = v.round();
                if percent <= 100.0 { self.judge(percent / 100.0) } else { Truth::Unknown }
            }
            Mode::Scale if a < 255 => Truth::Unknown,
            Mode::Trinary | Mode::Scale => {
                self.judge(if self.negate { v / 255.0 } else { (255.0 - v) / 255.0 })
            }
        }
    }

    /// Occupancy `occ` (0–1) against the thresholds.
    fn judge(&self, occ: f64) -> Truth {
        if occ > self.occupied_thresh {
            Truth::Occupied
        } else if occ < self.free_thresh {
            Truth::Free
        } else {
            Truth::Unknown
        }
    }
}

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

/// Reads a map_server YAML and its image, pooled to `opts.cell_m`.
pub fn load(path: &Path, opts: &MapOptions) -> Result<World> {
    let text = read_yaml(path)?;
    let y: MapYaml = serde_yaml_ng::from_str(&text)
        .map_err(|e| Error::map_file(path, MapFileError::Yaml(e.to_string())))?;
    let bad = |m: String| Error::map_file(path, MapFileError::Value(m));
    if !(y.resolution.is_finite() && y.resolution > 0.0 && y.resolution <= MAX_RESOLUTION_M) {
        return Err(bad(format!(
            "resolution must be a number of metres per pixel in (0, {MAX_RESOLUTION_M}], got {}",
            y.resolution
        )));
    }
    if y.origin.len() != 3 || y.origin.iter().any(|v| !v.is_finite() || v.abs() > 1e7) {
        return Err(bad(format!(
            "origin must be [x, y, yaw] (finite, |v| <= 1e7), got {:?}",
            y.origin
        )));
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
    let mode = match y.mode.as_deref() {
        None => Mode::Trinary,
        Some(name) => Mode::parse(name)
            .ok_or_else(|| bad(format!("mode must be trinary, scale or raw, got {name:?}")))?,
    };
    let rule = PixelRule {
        mode,
        free_thresh: y.free_thresh,
        occupied_thresh: y.occupied_thresh,
        negate: y.negate == 1,
    };
    let start_key = match y.start {
        Some(s) if s.len() == 2 && s.iter().all(|v| v.is_finite()) => Some(Point2::new(s[0], s[1])),
        Some(s) => return Err(bad(format!("start must be [x, y] in metres, got {s:?}"))),
        None => None,
    };
    let image_path = path.parent().unwrap_or(Path::new(".")).join(&y.image);
    let img = read_image(&image_path)?.into_rgba8();
    let (w, h) = img.dimensions();
    let res = y.resolution;
    // Limits first: the rotated raster and the pooled grid must both fit.
    let yaw = y.origin[2];
    let diag = (w as f64).hypot(h as f64);
    let (rw, rh) = if yaw.abs() < 1e-12 { (w as f64, h as f64) } else { (diag, diag) };
    if rw * rh > MAX_SOURCE_PIXELS as f64 {
        return Err(Error::map_file(
            &image_path,
            MapFileError::TooLarge(format!(
                "{w} × {h} pixels rotated by the yaw {yaw} is more than the limit of {} pixels; crop the image",
                MAX_SOURCE_PIXELS
            )),
        ));
    }
    let cell_m = opts.cell_m;
    let cells_of = |px: f64| (px * res / cell_m.max(res)).ceil() as u64;
    pool::check_planning_cells(path, cells_of(rw), cells_of(rh), cell_m.max(res))?;
    let spec = GridSpec {
        width: w,
        height: h,
        resolution_m: res,
        origin: Point2::new(y.origin[0], y.origin[1]),
    };
    let mut cells = vec![Truth::Unknown; spec.len()];
    for (px, py, p) in img.enumerate_pixels() {
        cells[(h - 1 - py) as usize * w as usize + px as usize] = rule.truth(p.0);
    }
    drop(img);
    let raster = pool::rotate(Raster { spec, cells }, yaw);
    let grid = pool::pool(&raster, cell_m);
    if grid.free_count() == 0 {
        return Err(Error::map_file(
            path,
            MapFileError::NoStart("the map has no free cell".into()),
        ));
    }
    let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("map").to_string();
    let requested = match (opts.start, start_key) {
        (Some(p), _) => Some((p, "--start")),
        (None, Some(p)) => Some((p, "start:")),
        (None, None) => None,
    };
    world_with_start(path, name, grid, requested, opts.robot_radius_m)
}

/// Writes `world` as `yaml_path` plus a PGM beside it with the same stem.
pub fn save(world: &World, yaml_path: &Path) -> Result<()> {
    let spec = world.grid.spec;
    let pgm_path = yaml_path.with_extension("pgm");
    let mut img = image::GrayImage::new(spec.width, spec.height);
    for (px, py, p) in img.enumerate_pixels_mut() {
        let c = CellIndex::new(px as i64, (spec.height - 1 - py) as i64);
        p.0 = [match world.grid.state(c) {
            Truth::Free => 254,
            Truth::Occupied => 0,
            Truth::Unknown => 205,
        }];
    }
    img.save_with_format(&pgm_path, image::ImageFormat::Pnm)
        .map_err(|e| Error::map_file(&pgm_path, MapFileError::Image(e.to_string())))?;
    let image_name = pgm_path.file_name().and_then(|n| n.to_str()).unwrap_or("map.pgm");
    let yaml = format!(
        "image: {image_name}\nmode: trinary\nresolution: {}\norigin: [{}, {}, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nstart: [{}, {}]\n",
        spec.resolution_m, spec.origin.x, spec.origin.y, world.start.x, world.start.y
    );
    std::fs::write(yaml_path, yaml).map_err(|e| Error::map_file(yaml_path, e.into()))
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
        let back = load(&p, &MapOptions::default()).unwrap();
        assert_eq!(back.grid, world.grid);
        assert_eq!(back.start, world.start);
        assert_eq!(back.name, "office");
    }

    /// Why loading `p` fails, as the binaries print it: the error and its causes.
    fn load_error(p: &Path) -> String {
        format!("{:#}", anyhow::Error::new(load(p, &MapOptions::default()).unwrap_err()))
    }

    #[test]
    fn malformed_yaml_names_the_problem() {
        let dir = tempfile::tempdir().unwrap();
        let world = generate(WorldKind::Forest, WorldSize::Small, 1).unwrap();
        let p = dir.path().join("m.yaml");
        save(&world, &p).unwrap();
        let good = std::fs::read_to_string(&p).unwrap();
        let cases = [
            (
                good.replace("resolution: 0.4", "resolution: -1"),
                "resolution must be a number of metres",
            ),
            (good.replace("resolution: 0.4\n", ""), "missing field `resolution`"),
            (good.replace("origin: [0, 0, 0]", "origin: [0, 0]"), "origin must be [x, y, yaw]"),
            (
                good.replace("free_thresh: 0.196", "free_thresh: 0.9"),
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
            let e = load_error(&p);
            assert!(e.contains(want), "expected {want:?} in {e:?}");
            assert!(e.contains("m.yaml") || e.contains("missing.pgm"), "{e}");
        }
    }

    #[test]
    fn mode_names_are_map_servers_and_only_scale_reads_alpha() {
        assert_eq!(Mode::parse("trinary"), Some(Mode::Trinary));
        assert_eq!(Mode::parse("scale"), Some(Mode::Scale));
        assert_eq!(Mode::parse("raw"), Some(Mode::Raw));
        for bad in ["Raw", "TRINARY", " scale", "", "fancy"] {
            assert_eq!(Mode::parse(bad), None, "{bad:?}");
        }
        let rule =
            |mode| PixelRule { mode, free_thresh: 0.196, occupied_thresh: 0.65, negate: false };
        let half_clear = [0, 0, 0, 128];
        assert_eq!(rule(Mode::Trinary).truth(half_clear), Truth::Occupied);
        assert_eq!(rule(Mode::Scale).truth(half_clear), Truth::Unknown);
        assert_eq!(rule(Mode::Raw).truth(half_clear), Truth::Free);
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
        let e = load_error(&p);
        assert!(e.contains("bad image") && e.contains("w.pgm"), "{e}");
        std::fs::write(&pgm, b"P5\n10 10\n255\n").unwrap();
        assert!(load(&p, &MapOptions::default()).is_err());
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
        let w = load(&p, &MapOptions::default()).unwrap();
        assert!(w.grid.is_free(w.grid.spec.cell_at(w.start)));
    }
}
