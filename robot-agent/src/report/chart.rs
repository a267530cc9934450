//! Line charts with labels: explored fraction against distance, one curve per planner (mean
//! over runs) with a band from the lowest to the highest run.
//!
//! Lines come from plotters; text from an 8 × 8 bitmap font, so nothing depends on system
//! font libraries. Bands are translucent and drawn before every mean curve, so each
//! planner's curve stays visible where bands overlap.

use super::text::draw_text;
use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

/// The runs of one planner: each run a curve of (distance m, explored fraction) samples.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Line colour.
    pub color: [u8; 3],
    /// One curve per run, samples in increasing distance.
    pub runs: Vec<Vec<(f64, f64)>>,
}

const W: u32 = 960;
const H: u32 = 600;
const LEFT: i32 = 80;
const RIGHT: i32 = 270;
const TOP: i32 = 60;
const BOTTOM: i32 = 60;

/// Value of a run's curve at distance `x`: the last sample at or before it (a finished run
/// keeps its final value).
fn value_at(run: &[(f64, f64)], x: f64) -> f64 {
    run.iter().take_while(|s| s.0 <= x).last().or(run.first()).map_or(0.0, |s| s.1)
}

/// Draws `s` on the chart's buffer (see [`draw_text`]).
fn text(buf: &mut [u8], x: i32, y: i32, s: &str, scale: i32, color: [u8; 3]) {
    draw_text(buf, (W, H), (x, y), s, scale, color);
}

/// A tick step giving about five ticks over `span`.
pub(crate) fn nice_step(span: f64) -> f64 {
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(raw)
}

/// Draws the chart to `path`.
pub fn coverage_chart(title: &str, series: &[Series], path: &Path) -> Result<()> {
    let err = |m: String| Error::write(path, m);
    let x_max = series
        .iter()
        .flat_map(|s| s.runs.iter().flat_map(|r| r.last().map(|p| p.0)))
        .fold(1.0, f64::max);
    let step = nice_step(x_max);
    let x_max = (x_max / step).ceil() * step;
    let (pw, ph) = (W as i32 - LEFT - RIGHT, H as i32 - TOP - BOTTOM);
    let px =
        |x: f64, y: f64| (LEFT + (x / x_max * pw as f64) as i32, TOP + ph - (y * ph as f64) as i32);
    let mut buf = vec![255u8; (W * H * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| err(e.to_string());
        // Grid first, so the bands and curves lie on top of it.
        for k in 0..=5 {
            let (_, ty) = px(0.0, k as f64 / 5.0);
            root.draw(&PathElement::new(
                vec![(LEFT, ty), (LEFT + pw, ty)],
                RGBColor(225, 225, 225),
            ))
            .map_err(e)?;
        }
        // Every band first (translucent, so overlapping bands stay visible), then every
        // mean curve on top, so no planner's curve hides under another's band.
        let n = pw.max(1);
        let mut means = Vec::new();
        for s in series {
            let [r, g, b] = s.color;
            let mut mean = Vec::new();
            for i in 0..=n {
                let x = x_max * i as f64 / n as f64;
                let vals: Vec<f64> = s.runs.iter().map(|run| value_at(run, x)).collect();
                if vals.is_empty() {
                    continue;
                }
                let (lo, hi) = vals
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
                // One pixel column per sample, so the band has no gaps.
                let col = LEFT + i;
                root.draw(&PathElement::new(
                    vec![(col, px(x, lo).1), (col, px(x, hi).1)],
                    RGBColor(r, g, b).mix(0.12),
                ))
                .map_err(e)?;
                mean.push((col, px(x, vals.iter().sum::<f64>() / vals.len() as f64).1));
            }
            means.push((RGBColor(r, g, b), mean));
        }
        for (color, mean) in means {
            root.draw(&PathElement::new(mean, color.stroke_width(3))).map_err(e)?;
        }
        let axis = BLACK.stroke_width(1);
        root.draw(&PathElement::new(vec![px(0.0, 1.0), px(0.0, 0.0), px(x_max, 0.0)], axis))
            .map_err(e)?;
        let mut x = 0.0;
        while x <= x_max + 1e-9 {
            let (tx, ty) = px(x, 0.0);
            root.draw(&PathElement::new(vec![(tx, ty), (tx, ty + 6)], axis)).map_err(e)?;
            x += step;
        }
        for k in 0..=5 {
            let (tx, ty) = px(0.0, k as f64 / 5.0);
            root.draw(&PathElement::new(vec![(tx - 6, ty), (tx, ty)], axis)).map_err(e)?;
        }
        for (i, s) in series.iter().enumerate() {
            let y = TOP + 30 + i as i32 * 28;
            let [r, g, b] = s.color;
            root.draw(&Rectangle::new(
                [(W as i32 - RIGHT + 20, y), (W as i32 - RIGHT + 40, y + 14)],
                RGBColor(r, g, b).filled(),
            ))
            .map_err(e)?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    let ink = [20, 20, 20];
    text(&mut buf, LEFT, 15, title, 2, ink);
    let mut x = 0.0;
    while x <= x_max + 1e-9 {
        let (tx, ty) = px(x, 0.0);
        let label = format!("{x:.0}");
        text(&mut buf, tx - label.len() as i32 * 4, ty + 10, &label, 1, ink);
        x += step;
    }
    for k in 0..=5 {
        let (tx, ty) = px(0.0, k as f64 / 5.0);
        text(&mut buf, tx - 40, ty - 4, &format!("{:.1}", k as f64 / 5.0), 1, ink);
    }
    text(&mut buf, LEFT + pw / 2 - 120, H as i32 - 28, "distance travelled (m)", 2, ink);
    text(&mut buf, 8, TOP - 18, "explored fraction", 1, ink);
    for (i, s) in series.iter().enumerate() {
        let y = TOP + 30 + i as i32 * 28;
        text(
            &mut buf,
            W as i32 - RIGHT + 48,
            y - 1,
            &format!("{} x{}", s.name, s.runs.len()),
            2,
            ink,
        );
    }
    image::RgbImage::from_raw(W, H, buf)
        .ok_or_else(|| err("buffer size mismatch".into()))?
        .save(path)
        .map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_hold_their_last_value_and_ticks_are_round() {
        let run = [(0.0, 0.1), (10.0, 0.5), (20.0, 0.9)];
        assert_eq!(value_at(&run, 15.0), 0.5);
        assert_eq!(value_at(&run, 99.0), 0.9);
        assert_eq!(nice_step(1300.0), 500.0);
        assert_eq!(nice_step(90.0), 20.0);
    }
}
