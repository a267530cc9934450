//! `learning_curve.png`: return, episode distance and mean d_t against episode, from
//! `train.csv` (a moving average over 10 episodes on top of the raw values).

use crate::error::{Error, Result};
use crate::report::chart::nice_step;
use crate::report::text::draw_text;
use plotters::prelude::*;
use std::path::Path;

const W: u32 = 900;
const PANEL_H: u32 = 220;
const LEFT: i32 = 90;
const RIGHT: i32 = 30;
const TOP: i32 = 64;

/// Reads `csv` (written by the training loop) and draws the three panels to `png`.
pub fn draw(csv: &Path, png: &Path) -> Result<()> {
    let err = |m: String| Error::write(png, m);
    let text =
        std::fs::read_to_string(csv).map_err(|source| Error::Read { path: csv.into(), source })?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let cols = [
        ("return", "episode return"),
        ("distance_m", "episode distance (m)"),
        ("mean_deviation", "mean d_t"),
    ];
    let idx: Vec<usize> = cols
        .iter()
        .map(|(c, _)| col(c).ok_or_else(|| err(format!("train.csv has no column {c}"))))
        .collect::<Result<_>>()?;
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            idx.iter().map(|&i| f.get(i).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN)).collect()
        })
        .collect();
    let h = PANEL_H * cols.len() as u32 + TOP as u32;
    let mut buf = vec![255u8; (W * h * 3) as usize];
    let n = rows.len().max(2);
    let pw = W as i32 - LEFT - RIGHT;
    let ph = PANEL_H as i32 - 50;
    let mut labels: Vec<(i32, i32, String, i32)> = Vec::new();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, h)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| err(e.to_string());
        for (p, (_, title)) in cols.iter().enumerate() {
            let top = TOP + p as i32 * PANEL_H as i32;
            let vals: Vec<f64> = rows.iter().map(|r| r[p]).collect();
            let finite = vals.iter().copied().filter(|v| v.is_finite());
            let (lo, hi) =
                finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            let (lo, hi) = if lo.is_finite() && hi > lo {
                (lo, hi)
            } else {
                (lo.clamp(-1.0, 0.0), lo.max(0.0) + 1.0)
            };
            let px = |i: usize, v: f64| {
                (
                    LEFT + (i as f64 / (n - 1) as f64 * pw as f64) as i32,
                    top + ph - ((v - lo) / (hi - lo) * ph as f64) as i32,
                )
            };
            let raw: Vec<(i32, i32)> = vals
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(|(i, &v)| px(i, v))
                .collect();
            root.draw(&PathElement::new(raw, RGBColor(170, 190, 230))).map_err(e)?;
            let avg: Vec<(i32, i32)> = (0..vals.len())
                .filter_map(|i| {
                    let w: Vec<f64> = vals[i.saturating_sub(9)..=i]
                        .iter()
                        .copied()
                        .filter(|v| v.is_finite())
                        .collect();
                    (!w.is_empty()).then(|| px(i, w.iter().sum::<f64>() / w.len() as f64))
                })
                .collect();
            root.draw(&PathElement::new(avg, RGBColor(20, 60, 170).stroke_width(2))).map_err(e)?;
            root.draw(&PathElement::new(
                vec![(LEFT, top), (LEFT, top + ph), (LEFT + pw, top + ph)],
                BLACK,
            ))
            .map_err(e)?;
            labels.push((LEFT, top - 22, title.to_string(), 2));
            labels.push((8, top - 4, format!("{hi:.3}"), 1));
            labels.push((8, top + ph - 4, format!("{lo:.3}"), 1));
            let step = nice_step(n as f64).max(1.0);
            let mut x = 0.0;
            while x < n as f64 {
                let (tx, ty) = px(x as usize, lo);
                root.draw(&PathElement::new(vec![(tx, ty), (tx, ty + 5)], BLACK)).map_err(e)?;
                labels.push((tx - 8, ty + 9, format!("{x:.0}"), 1));
                x += step;
            }
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    for (x, y, s, scale) in labels {
        draw_text(&mut buf, (W, h), (x, y), &s, scale, [20, 20, 20]);
    }
    draw_text(
        &mut buf,
        (W, h),
        (LEFT, 8),
        "training episodes (raw, and mean of the last 10)",
        2,
        [20, 20, 20],
    );
    image::RgbImage::from_raw(W, h, buf)
        .ok_or_else(|| err("buffer size mismatch".into()))?
        .save(png)
        .map_err(|e| err(e.to_string()))
}
