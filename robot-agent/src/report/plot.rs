//! `trajectory.png`: ground truth, what was explored, the path, start and end.
//!
//! Cells are filled straight into an RGB buffer; plotters draws the path and markers on top;
//! the image crate encodes the PNG.

use crate::episode::Episode;
use crate::error::{Error, Result};
use fare_sim::Point2;
use plotters::prelude::*;
use std::path::Path;

const OCCUPIED: [u8; 3] = [45, 45, 52];
const UNEXPLORED: [u8; 3] = [190, 190, 190];
const EXPLORED: [u8; 3] = [250, 250, 246];
const OBSERVED_WALL: [u8; 3] = [20, 20, 90];

/// Draws the episode to `path`.
pub fn draw_trajectory(ep: &Episode, path: &Path) -> Result<()> {
    let err = |m: String| Error::Output { path: path.into(), message: m };
    let world = ep.sim.world();
    let spec = world.grid.spec;
    let scale = (1000 / spec.width.max(spec.height)).clamp(1, 6);
    let (w, h) = (spec.width * scale, spec.height * scale);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    let observed = ep.sim.observed();
    for py in 0..h {
        for px in 0..w {
            let i = ((spec.height - 1 - py / scale) * spec.width + px / scale) as usize;
            let c = match (world.grid.occupied[i], observed[i]) {
                (true, true) => OBSERVED_WALL,
                (true, false) => OCCUPIED,
                (false, true) => EXPLORED,
                (false, false) => UNEXPLORED,
            };
            let o = ((py * w + px) * 3) as usize;
            buf[o..o + 3].copy_from_slice(&c);
        }
    }
    let to_px = |p: Point2| {
        let x = (p.x - spec.origin.x) / spec.resolution_m * scale as f64;
        let y = h as f64 - (p.y - spec.origin.y) / spec.resolution_m * scale as f64;
        (x.round() as i32, y.round() as i32)
    };
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let pts: Vec<(i32, i32)> = ep.trajectory.iter().map(|&p| to_px(p)).collect();
        let stroke = (scale as u32 / 2).max(1);
        root.draw(&PathElement::new(pts.clone(), RGBColor(220, 30, 30).stroke_width(stroke)))
            .map_err(|e| err(e.to_string()))?;
        let r = (scale as i32 * 3).max(5);
        if let (Some(&s), Some(&e)) = (pts.first(), pts.last()) {
            root.draw(&Circle::new(e, r, RGBColor(30, 90, 230).filled()))
                .map_err(|e| err(e.to_string()))?;
            root.draw(&Circle::new(s, r, RGBColor(20, 170, 60).filled()))
                .map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| err("buffer size mismatch".into()))?
        .save(path)
        .map_err(|e| err(e.to_string()))
}
