//! Pictures of a run: `trajectory.png` (ground truth, explored area, path, start, end) and
//! `communities.png` (viewpoints coloured by community, the global graph on top).
//!
//! Cells are filled straight into an RGB buffer ([`Canvas`]); plotters draws lines and
//! markers on top; the image crate encodes the PNG.

use crate::belief::CellState;
use crate::communities::GlobalGraph;
use crate::decision::Agent;
use crate::episode::Episode;
use crate::error::{Error, Result};
use crate::report::text::{draw_text, text_width};
use fare_sim::{GridSpec, Point2};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const OCCUPIED: [u8; 3] = [45, 45, 52];
const UNEXPLORED: [u8; 3] = [190, 190, 190];
const EXPLORED: [u8; 3] = [250, 250, 246];
const OBSERVED_WALL: [u8; 3] = [20, 20, 90];

/// World metres → image pixels: `scale` pixels per cell, image y down.
#[derive(Clone, Copy)]
struct PixelMap {
    spec: GridSpec,
    scale: u32,
    h: u32,
}

impl PixelMap {
    fn px(&self, p: Point2) -> (i32, i32) {
        let s = self.scale as f64;
        let x = (p.x - self.spec.origin.x) / self.spec.resolution_m * s;
        let y = self.h as f64 - (p.y - self.spec.origin.y) / self.spec.resolution_m * s;
        (x.round() as i32, y.round() as i32)
    }
}

/// A picture of a grid, about 1000 px on its long side.
struct Canvas {
    map: PixelMap,
    w: u32,
    buf: Vec<u8>,
}

impl Canvas {
    /// A canvas with each cell filled by `color(row-major index)`; about 1000 px on its long side.
    fn new(spec: GridSpec, color: impl Fn(usize) -> [u8; 3]) -> Self {
        let scale = (1000 / spec.width.max(spec.height)).clamp(1, 6);
        let (w, h) = (spec.width * scale, spec.height * scale);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        for py in 0..h {
            for px in 0..w {
                let i = ((spec.height - 1 - py / scale) * spec.width + px / scale) as usize;
                let o = ((py * w + px) * 3) as usize;
                buf[o..o + 3].copy_from_slice(&color(i));
            }
        }
        Self { map: PixelMap { spec, scale, h }, w, buf }
    }

    /// Writes `lines` in the top-left corner on a white panel, so the picture says what it
    /// shows.
    fn caption(&mut self, lines: &[String]) {
        let (w, h) = (self.w, self.map.h);
        let widest = |scale| lines.iter().map(|l| text_width(l, scale)).max().unwrap_or(0);
        // Large type where it fits, small where the picture is narrow.
        let scale = if widest(2) + 12 <= w as i32 { 2 } else { 1 };
        let (pad, step) = (3 * scale, 10 * scale);
        let width = widest(scale) + 2 * pad;
        let height = lines.len() as i32 * step + pad;
        for y in 0..height.min(h as i32) {
            for x in 0..width.min(w as i32) {
                let o = ((y as u32 * w + x as u32) * 3) as usize;
                self.buf[o..o + 3].copy_from_slice(&[255, 255, 255]);
            }
        }
        for (i, l) in lines.iter().enumerate() {
            draw_text(&mut self.buf, (w, h), (pad, pad + i as i32 * step), l, scale, [20, 20, 20]);
        }
    }

    /// Draws with plotters, then writes the PNG.
    fn finish(
        mut self,
        path: &Path,
        draw: impl FnOnce(
            &DrawingArea<BitMapBackend<'_>, Shift>,
            &dyn Fn(Point2) -> (i32, i32),
            i32,
        ) -> Result<(), String>,
    ) -> Result<()> {
        let err = |m: String| Error::write(path, m);
        let (map, w, h) = (self.map, self.w, self.map.h);
        let px = move |p: Point2| map.px(p);
        {
            let root = BitMapBackend::with_buffer(&mut self.buf, (w, h)).into_drawing_area();
            draw(&root, &px, map.scale as i32).map_err(err)?;
            root.present().map_err(|e| err(e.to_string()))?;
        }
        image::RgbImage::from_raw(w, h, self.buf)
            .ok_or_else(|| err("buffer size mismatch".into()))?
            .save(path)
            .map_err(|e| err(e.to_string()))
    }
}

/// Draws the episode to `path`, captioned with the world, planner, distance, decisions and
/// explored fraction.
pub fn draw_trajectory(ep: &Episode, path: &Path) -> Result<()> {
    let world = ep.sim.world();
    let observed = ep.sim.observed();
    let m = ep.sim.metrics();
    let mut canvas = Canvas::new(world.grid.spec, |i| {
        match (!world.grid.is_free(world.grid.spec.cell_of_index(i)), observed[i]) {
            (true, true) => OBSERVED_WALL,
            (true, false) => OCCUPIED,
            (false, true) => EXPLORED,
            (false, false) => UNEXPLORED,
        }
    });
    canvas.caption(&[
        format!(
            "{} - {}: {:.0} m, {} decisions, {:.1}% explored",
            world.name,
            ep.agent.planner_name(),
            m.distance_m,
            m.steps,
            ep.sim.coverage() * 100.0
        ),
        "path red, start green, end blue".to_string(),
    ]);
    canvas.finish(path, |root, px, scale| {
        let pts: Vec<(i32, i32)> = ep.trajectory.iter().map(|&p| px(p)).collect();
        // A thick path as shifted one-pixel polylines (a square brush): plotters' wide
        // strokes break up on near-axis-parallel segments.
        let half = (scale / 4).max(0);
        for dy in -half..=half {
            for dx in -half..=half {
                let shifted: Vec<(i32, i32)> = pts.iter().map(|&(x, y)| (x + dx, y + dy)).collect();
                root.draw(&PathElement::new(shifted, RGBColor(220, 30, 30)))
                    .map_err(|e| e.to_string())?;
            }
        }
        let r = (scale * 3).max(5);
        if let (Some(&s), Some(&e)) = (pts.first(), pts.last()) {
            root.draw(&Circle::new(e, r, RGBColor(30, 90, 230).filled()))
                .map_err(|e| e.to_string())?;
            root.draw(&Circle::new(s, r, RGBColor(20, 170, 60).filled()))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

/// A colour per community index, well spread around the hue circle.
fn community_color(k: usize) -> RGBColor {
    let (r, g, b) = crate::communities::community_hue(k);
    let c = |v: f64| (40.0 + v * 180.0) as u8;
    RGBColor(c(r), c(g), c(b))
}

/// Draws the belief, G_t's viewpoints coloured by Louvain community, and the global graph
/// (kept communities' nodes as ringed discs, global edges as black lines, the robot's node
/// ringed in red).
pub fn draw_communities(agent: &Agent, global: &GlobalGraph, path: &Path) -> Result<()> {
    let cells = agent.model.belief.cells();
    let canvas = Canvas::new(*agent.model.belief.spec(), |i| match cells[i] {
        CellState::Free => EXPLORED,
        CellState::Occupied => OCCUPIED,
        CellState::Unknown => UNEXPLORED,
    });
    let a = &global.analysis;
    canvas.finish(path, |root, px, scale| {
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        for (i, &n) in a.nodes.iter().enumerate() {
            let c = community_color(a.partition.community[i] as usize);
            root.draw(&Circle::new(px(agent.model.graph.node(n).pos), scale.max(2), c.filled()))
                .map_err(e)?;
        }
        for edge in &global.edges {
            if let (Some(na), Some(nb)) = (global.node(edge.a), global.node(edge.b)) {
                root.draw(&PathElement::new(vec![px(na.pos), px(nb.pos)], BLACK.stroke_width(2)))
                    .map_err(e)?;
            }
        }
        for n in &global.nodes {
            let c = community_color(n.communities.first().copied().unwrap_or(0));
            let r = (scale * 4).max(7);
            root.draw(&Circle::new(px(n.pos), r, c.filled())).map_err(e)?;
            let ring = if n.id == global.robot { RGBColor(230, 0, 0) } else { BLACK };
            root.draw(&Circle::new(px(n.pos), r, ring.stroke_width(2))).map_err(e)?;
        }
        Ok(())
    })
}
