//! Pictures of a run: `trajectory.png` (ground truth, explored area, path, start, end; a
//! caption above the map, a legend and a scale bar in metres below it) and
//! `communities.png` (viewpoints coloured by community, the global graph on top).
//!
//! Cells are filled straight into an RGB buffer (a private `Canvas`); plotters draws lines and
//! markers on top; the image crate encodes the PNG.

use crate::error::{Error, Result};
use crate::report::text::{draw_text, text_width};
use fare_agent::belief::CellState;
use fare_agent::communities::GlobalGraph;
use fare_agent::decision::Agent;
use fare_agent::episode::Episode;
use fare_sim::{GridSpec, Point2};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const OCCUPIED: [u8; 3] = [45, 45, 52];
const UNEXPLORED: [u8; 3] = [190, 190, 190];
const EXPLORED: [u8; 3] = [250, 250, 246];
const OBSERVED_WALL: [u8; 3] = [20, 20, 90];
const PATH: [u8; 3] = [220, 30, 30];
const START: [u8; 3] = [20, 170, 60];
const END: [u8; 3] = [30, 90, 230];

/// World metres → image pixels: `scale` pixels per cell, image y down, the map's top edge
/// `top` pixels below the image's.
#[derive(Clone, Copy)]
struct PixelMap {
    spec: GridSpec,
    scale: u32,
    /// Height of the map area, pixels.
    h: u32,
    /// Rows above the map area (the caption).
    top: u32,
}

impl PixelMap {
    fn px(&self, p: Point2) -> (i32, i32) {
        let s = self.scale as f64;
        let x = (p.x - self.spec.origin.x) / self.spec.resolution_m * s;
        let y =
            (self.top + self.h) as f64 - (p.y - self.spec.origin.y) / self.spec.resolution_m * s;
        (x.round() as i32, y.round() as i32)
    }
}

/// One entry of a picture's legend: a swatch and what it stands for.
struct Key {
    color: [u8; 3],
    label: &'static str,
}

const TEXT: [u8; 3] = [20, 20, 20];
/// Least picture width, pixels, so that a caption and legend fit beside a narrow map.
const MIN_WIDTH: u32 = 640;

/// A picture of a grid, about 1000 px on its long side, with an optional caption above the
/// map and a legend and scale bar below it, both outside the map area.
struct Canvas {
    map: PixelMap,
    w: u32,
    /// Height of the whole picture, pixels.
    total_h: u32,
    buf: Vec<u8>,
    caption: Vec<String>,
    legend: Vec<Key>,
    text_scale: i32,
}

impl Canvas {
    /// A canvas with each cell filled by `color(row-major index)`; about 1000 px on its long
    /// side (the map area), `caption` lines above it and `legend` entries and a scale bar
    /// below it (none when both are empty).
    fn new(
        spec: GridSpec,
        caption: Vec<String>,
        legend: Vec<Key>,
        color: impl Fn(usize) -> [u8; 3],
    ) -> Self {
        let scale = (1000 / spec.width.max(spec.height)).clamp(1, 6);
        let (map_w, h) = (spec.width * scale, spec.height * scale);
        let framed = !caption.is_empty() || !legend.is_empty();
        let w = if framed { map_w.max(MIN_WIDTH) } else { map_w };
        let widest = |ts| caption.iter().map(|l| text_width(l, ts)).max().unwrap_or(0);
        // Large type where it fits, small where the picture is narrow.
        let text_scale = if widest(2) + 12 <= w as i32 { 2 } else { 1 };
        let line = 10 * text_scale as u32;
        let top = if caption.is_empty() { 0 } else { caption.len() as u32 * line + line / 2 };
        let bottom = if framed { legend_rows(&legend, w, text_scale) * line + 3 * line } else { 0 };
        let total_h = top + h + bottom;
        let mut buf = vec![255u8; (w * total_h * 3) as usize];
        for py in 0..h {
            for px in 0..map_w {
                let i = ((spec.height - 1 - py / scale) * spec.width + px / scale) as usize;
                let o = (((top + py) * w + px) * 3) as usize;
                buf[o..o + 3].copy_from_slice(&color(i));
            }
        }
        Self { map: PixelMap { spec, scale, h, top }, w, total_h, buf, caption, legend, text_scale }
    }

    fn fill(&mut self, x0: i32, y0: i32, x1: i32, y1: i32, color: [u8; 3]) {
        for y in y0.max(0)..y1.min(self.total_h as i32) {
            for x in x0.max(0)..x1.min(self.w as i32) {
                let o = ((y as u32 * self.w + x as u32) * 3) as usize;
                self.buf[o..o + 3].copy_from_slice(&color);
            }
        }
    }

    fn text(&mut self, at: (i32, i32), s: &str) {
        draw_text(&mut self.buf, (self.w, self.total_h), at, s, self.text_scale, TEXT);
    }

    /// Writes the caption above the map, then the legend (swatches in a row, wrapping) and a
    /// scale bar in metres below it.
    fn frame(&mut self) {
        let ts = self.text_scale;
        let (pad, line) = (3 * ts, 10 * ts);
        for (i, l) in std::mem::take(&mut self.caption).iter().enumerate() {
            self.text((pad, pad + i as i32 * line), l);
        }
        let mut y = (self.map.top + self.map.h) as i32 + line / 2;
        let mut x = pad;
        let legend = std::mem::take(&mut self.legend);
        for k in &legend {
            let width = legend_entry_width(k, ts);
            if x > pad && x + width > self.w as i32 {
                x = pad;
                y += line;
            }
            let box_ = 7 * ts;
            self.fill(x, y, x + box_, y + box_, TEXT);
            self.fill(x + 1, y + 1, x + box_ - 1, y + box_ - 1, k.color);
            self.text((x + box_ + 2 * ts, y), k.label);
            x += width;
        }
        if !legend.is_empty() {
            y += line;
        }
        self.scale_bar(pad, y + line / 2);
    }

    /// A bar of a round number of metres (1, 2 or 5 × 10ⁿ, about a fifth of the map's width)
    /// with its length written beside it, top-left corner at `(x, y)`.
    fn scale_bar(&mut self, x: i32, y: i32) {
        let spec = self.map.spec;
        let px_per_m = self.map.scale as f64 / spec.resolution_m;
        let metres = nice_length(spec.width as f64 * spec.resolution_m / 5.0);
        let len = (metres * px_per_m).round() as i32;
        let ts = self.text_scale;
        self.fill(x, y + 3 * ts, x + len, y + 5 * ts, TEXT);
        self.fill(x, y, x + ts, y + 8 * ts, TEXT);
        self.fill(x + len - ts, y, x + len, y + 8 * ts, TEXT);
        let label = if metres >= 1.0 { format!("{metres:.0} m") } else { format!("{metres} m") };
        self.text((x + len + 4 * ts, y), &label);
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
        let (map, w, h) = (self.map, self.w, self.total_h);
        let px = move |p: Point2| map.px(p);
        {
            let root = BitMapBackend::with_buffer(&mut self.buf, (w, h)).into_drawing_area();
            // Only the map area: a path never spills onto the caption or legend.
            let area = root.margin(map.top, h - map.top - map.h, 0, w - map.spec.width * map.scale);
            let (dx, dy) = area.get_base_pixel();
            let shifted = move |p: Point2| {
                let (x, y) = px(p);
                (x - dx, y - dy)
            };
            draw(&area, &shifted, map.scale as i32).map_err(err)?;
            root.present().map_err(|e| err(e.to_string()))?;
        }
        self.frame();
        image::RgbImage::from_raw(w, h, self.buf)
            .ok_or_else(|| err("buffer size mismatch".into()))?
            .save(path)
            .map_err(|e| err(e.to_string()))
    }
}

/// Width of one legend entry: swatch, gap, label, gap.
fn legend_entry_width(k: &Key, ts: i32) -> i32 {
    7 * ts + 2 * ts + text_width(k.label, ts) + 6 * ts
}

/// Rows the legend wraps to in a picture `w` pixels wide.
fn legend_rows(legend: &[Key], w: u32, ts: i32) -> u32 {
    if legend.is_empty() {
        return 0;
    }
    let (mut rows, mut x) = (1, 3 * ts);
    for k in legend {
        let width = legend_entry_width(k, ts);
        if x > 3 * ts && x + width > w as i32 {
            rows += 1;
            x = 3 * ts;
        }
        x += width;
    }
    rows
}

/// The largest 1, 2 or 5 × 10ⁿ metres not above `m` (at least 0.1 m).
fn nice_length(m: f64) -> f64 {
    let m = m.max(0.1);
    let p = 10f64.powf(m.log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|k| k * p).find(|&v| v <= m + 1e-9).unwrap_or(p)
}

/// Draws the episode to `path`: the map with what was explored and the path, a caption
/// above it (world, planner, distance, decisions, explored fraction) and a legend and scale
/// bar below it.
pub fn draw_trajectory(ep: &Episode, path: &Path) -> Result<()> {
    let world = ep.sim.world();
    let observed = ep.sim.observed();
    let m = ep.sim.metrics();
    let caption = vec![format!(
        "{} - {}: {:.0} m, {} decisions, {:.1}% explored",
        world.name,
        ep.agent.planner_name(),
        m.distance_m,
        m.steps,
        ep.sim.coverage() * 100.0
    )];
    let legend = vec![
        Key { color: PATH, label: "path" },
        Key { color: START, label: "start" },
        Key { color: END, label: "end" },
        Key { color: EXPLORED, label: "explored" },
        Key { color: UNEXPLORED, label: "unexplored" },
        Key { color: OBSERVED_WALL, label: "wall seen" },
        Key { color: OCCUPIED, label: "wall unseen" },
    ];
    let canvas = Canvas::new(world.grid.spec, caption, legend, |i| {
        match (!world.grid.is_free(world.grid.spec.cell_of_index(i)), observed[i]) {
            (true, true) => OBSERVED_WALL,
            (true, false) => OCCUPIED,
            (false, true) => EXPLORED,
            (false, false) => UNEXPLORED,
        }
    });
    let rgb = |c: [u8; 3]| RGBColor(c[0], c[1], c[2]);
    canvas.finish(path, |root, px, scale| {
        let pts: Vec<(i32, i32)> = ep.trajectory.iter().map(|&p| px(p)).collect();
        // A thick path as shifted one-pixel polylines (a square brush): plotters' wide
        // strokes break up on near-axis-parallel segments.
        let half = (scale / 4).max(0);
        for dy in -half..=half {
            for dx in -half..=half {
                let shifted: Vec<(i32, i32)> = pts.iter().map(|&(x, y)| (x + dx, y + dy)).collect();
                root.draw(&PathElement::new(shifted, rgb(PATH))).map_err(|e| e.to_string())?;
            }
        }
        let r = (scale * 3).max(5);
        if let (Some(&s), Some(&e)) = (pts.first(), pts.last()) {
            root.draw(&Circle::new(e, r, rgb(END).filled())).map_err(|e| e.to_string())?;
            root.draw(&Circle::new(s, r, rgb(START).filled())).map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

/// A colour per community index, well spread around the hue circle.
fn community_color(k: usize) -> RGBColor {
    let (r, g, b) = fare_agent::communities::community_hue(k);
    let c = |v: f64| (40.0 + v * 180.0) as u8;
    RGBColor(c(r), c(g), c(b))
}

/// Draws the belief, G_t's viewpoints coloured by Louvain community, and the global graph
/// (kept communities' nodes as ringed discs, global edges as black lines, the robot's node
/// ringed in red).
pub fn draw_communities(agent: &Agent, global: &GlobalGraph, path: &Path) -> Result<()> {
    let cells = agent.model.belief.cells();
    let canvas = Canvas::new(*agent.model.belief.spec(), vec![], vec![], |i| match cells[i] {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caption_legend_and_scale_bar_sit_outside_the_map() {
        // 100 × 50 cells of 0.4 m: 6 px per cell, a 600 × 300 px map area.
        let spec =
            GridSpec { width: 100, height: 50, resolution_m: 0.4, origin: Point2::default() };
        let map_color = [1, 2, 3];
        let legend = vec![Key { color: PATH, label: "path" }, Key { color: START, label: "start" }];
        let canvas = Canvas::new(spec, vec!["a caption".into()], legend, |_| map_color);
        let (top, h, scale) = (canvas.map.top, canvas.map.h, canvas.map.scale);
        assert_eq!((scale, h), (6, 300));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.png");
        canvas.finish(&path, |_, _, _| Ok(())).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.width(), MIN_WIDTH);
        assert!(top > 0 && img.height() > top + h);
        // Nothing was written over the map area...
        for y in top..top + h {
            for x in 0..600 {
                assert_eq!(img.get_pixel(x, y).0, map_color, "({x}, {y})");
            }
        }
        // ...the caption is above it, the legend and the scale bar below it.
        let ink = |rows: std::ops::Range<u32>| {
            rows.flat_map(|y| (0..img.width()).map(move |x| (x, y)))
                .filter(|&(x, y)| img.get_pixel(x, y).0 == TEXT)
                .count()
        };
        assert!(ink(0..top) > 0 && ink(top + h..img.height()) > 0);
        assert!(img.pixels().any(|p| p.0 == PATH) && img.pixels().any(|p| p.0 == START));
        // The bar: 100 cells × 0.4 m / 5 = 8 m → a 5 m bar, 5 / 0.4 × 6 = 75 px of ink in a row.
        let longest_run = (top + h..img.height())
            .map(|y| {
                let mut best = 0;
                let mut run = 0;
                for x in 0..img.width() {
                    run = if img.get_pixel(x, y).0 == TEXT { run + 1 } else { 0 };
                    best = best.max(run);
                }
                best
            })
            .max()
            .unwrap();
        assert_eq!(longest_run, 75);
    }

    #[test]
    fn scale_bars_are_round_lengths() {
        for (m, want) in
            [(8.0, 5.0), (19.9, 10.0), (20.0, 20.0), (0.3, 0.2), (1.0, 1.0), (0.0, 0.1)]
        {
            assert!((nice_length(m) - want).abs() < 1e-9, "{m}: {}", nice_length(m));
        }
    }
}
