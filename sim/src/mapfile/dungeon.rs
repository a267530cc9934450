//! DungeonMaps PNGs (the ARiADNE benchmark maps): grey > 150 is free, and a 16 × 16 yellow
//! marker gives the start.
//!
//! Grey = ⌊0.2125 R + 0.7154 G + 0.0721 B⌋. The start is the 128th pixel in row-major order
//! whose grey value is 208 (the marker's top-left corner + (15, 7)). The images carry no scale:
//! [`DungeonOptions`] reads 1 px as 0.1 m and pools 4 × 4 pixels into one 0.4 m cell (a cell is
//! occupied when any of its pixels is, [`super::pool`]). State the scale with every reported
//! figure.

use super::MapOptions;
use super::pool::{self, Raster};
use super::read::read_image;
use super::start::{nearest_traversable, world_with_start};
use crate::error::{Error, MapFileError, Result};
use crate::footprint::Footprint;
use crate::grid::{CellIndex, GridSpec};
use crate::math::Point2;
use crate::world::{Truth, World};
use std::path::Path;

/// How to turn pixels into metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DungeonOptions {
    /// Metres per pixel (0.1 by default).
    pub pixel_m: f64,
    /// Cell size of the resulting grid, metres; must be a whole number of pixels (0.4 by default).
    pub cell_m: f64,
}

impl Default for DungeonOptions {
    fn default() -> Self {
        Self { pixel_m: 0.1, cell_m: 0.4 }
    }
}

/// Grey value as ARiADNE computes it (skimage `rgb2gray`, ×255, truncated).
pub fn grey(r: u8, g: u8, b: u8) -> u8 {
    (0.2125 * r as f64 + 0.7154 * g as f64 + 0.0721 * b as f64) as u8
}

/// Pixels along one cell edge; the cell must be a whole number of pixels.
fn pixels_per_cell(cell_m: f64, pixel_m: f64, path: &Path) -> Result<u32> {
    let ratio = cell_m / pixel_m;
    let k = ratio.round();
    if !(pixel_m > 0.0 && k >= 1.0 && (ratio - k).abs() < 1e-6) {
        return Err(Error::map_file(
            path,
            MapFileError::Value(format!(
                "cell size {cell_m} m must be a whole multiple of the pixel size {pixel_m} m"
            )),
        ));
    }
    Ok(k as u32)
}

/// Reads a DungeonMaps PNG, pooled to `opts.cell_m` by [`super::pool`]'s rule (a cell is an
/// obstacle when any of its pixels is); `map` gives the robot's radius and an optional start.
/// The start cell is the marker's, or the nearest one within 2 cells the robot fits on; a
/// marker with nowhere to go (inside a wall) is an error (the start checks of [`super`]).
pub fn load(path: &Path, opts: &DungeonOptions, map: &MapOptions) -> Result<World> {
    let cell_m = opts.cell_m;
    pixels_per_cell(cell_m, opts.pixel_m, path)?;
    let img = read_image(path)?.into_rgb8();
    let (w, h) = img.dimensions();
    let cells = |px: u32| (px as f64 * opts.pixel_m / cell_m).ceil() as u64;
    pool::check_planning_cells(path, cells(w), cells(h), cell_m)?;
    let mut marker_seen = 0usize;
    let mut start_px = None;
    let spec =
        GridSpec { width: w, height: h, resolution_m: opts.pixel_m, origin: Point2::default() };
    let mut px = vec![Truth::Occupied; spec.len()];
    for (x, y, p) in img.enumerate_pixels() {
        let g = grey(p.0[0], p.0[1], p.0[2]);
        if g > 150 {
            px[(h - 1 - y) as usize * w as usize + x as usize] = Truth::Free;
        }
        if g == 208 {
            marker_seen += 1;
            if marker_seen == 128 {
                start_px = Some((x, y));
            }
        }
    }
    let (sx, sy) = start_px.ok_or_else(|| {
        Error::map_file(path, MapFileError::NoStart(format!(
            "found {marker_seen} start-marker pixels (grey 208), need the 16 × 16 marker (≥ 128)"
        )))
    })?;
    drop(img);
    // Image row 0 is the top of the map; grid row 0 the bottom. Cells are aligned to the
    // image's lower-left corner, so a partial block (if any) lies at the top of the map.
    let grid = pool::pool(&Raster { spec, cells: px }, cell_m);
    let marker =
        Point2::new((sx as f64 + 0.5) * opts.pixel_m, ((h - 1 - sy) as f64 + 0.5) * opts.pixel_m);
    let footprint = Footprint::new(map.robot_radius_m, grid.spec.resolution_m);
    let requested = match map.start {
        Some(p) => (p, "--start"),
        None => {
            let c = grid.spec.cell_at(marker);
            let cell = nearest_traversable(&grid, &footprint, c, 2).unwrap_or(c);
            (grid.spec.center(cell), "start marker")
        }
    };
    let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("dungeon").to_string();
    world_with_start(path, name, grid, Some(requested), map.robot_radius_m)
}

/// Writes `world` as a DungeonMaps PNG: each cell becomes `cell_m / pixel_m` pixels square,
/// free (195,195,194) or obstacle (127,127,127), with the 16 × 16 yellow start marker placed so
/// that [`load`] finds the start again. The marker must lie on free pixels.
pub fn save(world: &World, path: &Path, opts: &DungeonOptions) -> Result<()> {
    let spec = world.grid.spec;
    let k = pixels_per_cell(spec.resolution_m, opts.pixel_m, path)?;
    let (w, h) = (spec.width * k, spec.height * k);
    let mut img = image::RgbaImage::new(w, h);
    for (px, py, p) in img.enumerate_pixels_mut() {
        let c = CellIndex::new((px / k) as i64, (spec.height - 1 - py / k) as i64);
        p.0 = if world.grid.is_free(c) { [195, 195, 194, 255] } else { [127, 127, 127, 255] };
    }
    // The start is the marker's top-left + (15, 7): put that pixel somewhere in the start
    // cell such that the whole marker lies on free pixels.
    let cell = spec.cell_at(world.start);
    let (cx, cy) = (cell.x as u32 * k, (spec.height - 1 - cell.y as u32) * k);
    let fits = |x0: u32, y0: u32| {
        (y0..y0 + 16)
            .all(|y| (x0..x0 + 16).all(|x| x < w && y < h && img.get_pixel(x, y).0[0] == 195))
    };
    let placement = (0..k)
        .flat_map(|dy| (0..k).map(move |dx| (cx + dx, cy + dy)))
        .filter_map(|(sx, sy)| Some((sx.checked_sub(15)?, sy.checked_sub(7)?)))
        .find(|&(x0, y0)| fits(x0, y0));
    let Some((x0, y0)) = placement else {
        return Err(Error::map_file(path, MapFileError::NoStart(
            "the 16 × 16 px start marker would cover an obstacle; the start needs more clearance".into(),
        )));
    };
    for y in y0..y0 + 16 {
        for x in x0..x0 + 16 {
            img.put_pixel(x, y, image::Rgba([255, 216, 0, 255]));
        }
    }
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| Error::map_file(path, MapFileError::Image(e.to_string())))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 64 × 48 px map: a free room with a corridor, the marker at (8, 8).
    fn write_map(path: &Path, with_marker: bool) {
        let mut img = image::RgbaImage::from_pixel(64, 48, image::Rgba([127, 127, 127, 255]));
        for y in 4..44 {
            for x in 4..30 {
                img.put_pixel(x, y, image::Rgba([195, 195, 194, 255]));
            }
        }
        for y in 20..28 {
            for x in 30..60 {
                img.put_pixel(x, y, image::Rgba([195, 195, 194, 255]));
            }
        }
        if with_marker {
            for y in 8..24 {
                for x in 8..24 {
                    img.put_pixel(x, y, image::Rgba([255, 216, 0, 255]));
                }
            }
        }
        img.save(path).unwrap();
    }

    #[test]
    fn save_then_load_round_trips_a_generated_world() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("office.png");
        let world = crate::generate::generate(
            crate::generate::WorldKind::Indoor,
            crate::generate::WorldSize::Small,
            4,
        )
        .unwrap();
        save(&world, &p, &DungeonOptions::default()).unwrap();
        let back = load(&p, &DungeonOptions::default(), &MapOptions::default()).unwrap();
        assert_eq!(back.grid.cells, world.grid.cells);
        assert_eq!(back.grid.spec.cell_at(back.start), world.grid.spec.cell_at(world.start));
    }

    #[test]
    fn grey_values_match_the_reference_palette() {
        assert_eq!(grey(127, 127, 127), 127);
        assert_eq!(grey(195, 195, 194), 194);
        assert_eq!(grey(255, 216, 0), 208);
    }

    #[test]
    fn reads_free_space_and_start_marker() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("img_1.png");
        write_map(&p, true);
        let w = load(&p, &DungeonOptions::default(), &MapOptions::default()).unwrap();
        assert_eq!((w.grid.spec.width, w.grid.spec.height), (16, 12));
        // Room 4..30 × 4..44 px → cells 1..7 (4 px cells fully inside: x 4..28) × rows 1..11.
        assert_eq!(w.grid.free_count(), 6 * 10 + 8 * 2);
        // Start pixel (23, 15) → cell (5, 12 - 1 - 3 = 8).
        assert_eq!(w.grid.spec.cell_at(w.start), CellIndex::new(5, 8));
        assert_eq!(w.name, "img_1");
    }

    /// Why loading `p` with `opts` fails, as the binaries print it: the error and its causes.
    fn load_error(p: &Path, opts: &DungeonOptions) -> String {
        format!("{:#}", anyhow::Error::new(load(p, opts, &MapOptions::default()).unwrap_err()))
    }

    #[test]
    fn missing_marker_and_bad_scale_are_clear_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("nomarker.png");
        write_map(&p, false);
        let e = load_error(&p, &DungeonOptions::default());
        assert!(e.contains("nomarker.png") && e.contains("start-marker"), "{e}");
        write_map(&p, true);
        let e = load_error(&p, &DungeonOptions { pixel_m: 0.1, cell_m: 0.25 });
        assert!(e.contains("whole multiple"), "{e}");
        std::fs::write(&p, b"\x89PNG\r\n\x1a\nnot really").unwrap();
        let e = load_error(&p, &DungeonOptions::default());
        assert!(e.contains("bad image"), "{e}");
    }

    #[test]
    fn a_start_marker_inside_a_wall_is_an_error_not_a_finished_map() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("walled.png");
        write_map(&p, false);
        // The marker painted over solid wall, away from the room and the corridor.
        let mut img = image::open(&p).unwrap().into_rgba8();
        for y in 30..46 {
            for x in 40..56 {
                img.put_pixel(x, y, image::Rgba([255, 216, 0, 255]));
            }
        }
        img.save(&p).unwrap();
        let e = load_error(&p, &DungeonOptions::default());
        assert!(e.contains("walled.png") && e.contains("can reach only"), "{e}");
        assert!(e.contains("minimum of 4"), "{e}");
    }
}
