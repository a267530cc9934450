//! `learning_curve.png`, from `train.csv`: episode return, episode distance and mean d_t
//! against episode (raw, and a moving average over 10 episodes), and the held-out evaluation
//! (`eval` rows): the policy's mean distance in both modes, with its teachers' (`greedy`,
//! `guided`) drawn as lines.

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

/// One line of a panel: points (episode, value), colour, width, and a label for the legend.
struct Series {
    points: Vec<(f64, f64)>,
    colour: RGBColor,
    width: u32,
    label: Option<String>,
}

/// A panel: title and lines.
struct Panel {
    title: String,
    series: Vec<Series>,
}

/// The columns of `csv` named in `names`, for rows whose `phase` is (`eval`) or is not
/// (training) `eval`; unparsable fields are NaN.
fn columns(text: &str, names: &[&str], eval: bool) -> std::result::Result<Vec<Vec<f64>>, String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or(format!("train.csv has no column {name}"))
    };
    let phase = col("phase")?;
    let idx: Vec<usize> = names.iter().map(|n| col(n)).collect::<std::result::Result<_, _>>()?;
    let mut out = vec![Vec::new(); names.len()];
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        if (f.get(phase) == Some(&"eval")) != eval {
            continue;
        }
        for (o, &i) in out.iter_mut().zip(&idx) {
            o.push(f.get(i).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN));
        }
    }
    Ok(out)
}

/// The training panels: raw values and their moving average, in episode order.
fn training_panels(text: &str) -> std::result::Result<Vec<Panel>, String> {
    let cols = [
        ("return", "episode return"),
        ("distance_m", "episode distance (m)"),
        ("mean_deviation", "mean d_t"),
    ];
    let names: Vec<&str> = std::iter::once("episode").chain(cols.iter().map(|c| c.0)).collect();
    let v = columns(text, &names, false)?;
    let mut order: Vec<usize> = (0..v[0].len()).collect();
    order.sort_by(|&a, &b| v[0][a].total_cmp(&v[0][b]));
    Ok(cols
        .iter()
        .enumerate()
        .map(|(p, (_, title))| {
            let raw: Vec<(f64, f64)> = order.iter().map(|&i| (v[0][i], v[p + 1][i])).collect();
            let avg = (0..raw.len())
                .filter_map(|i| {
                    let w: Vec<f64> = raw[i.saturating_sub(9)..=i]
                        .iter()
                        .map(|q| q.1)
                        .filter(|x| x.is_finite())
                        .collect();
                    (!w.is_empty()).then(|| (raw[i].0, w.iter().sum::<f64>() / w.len() as f64))
                })
                .collect();
            Panel {
                title: title.to_string(),
                series: vec![
                    Series { points: raw, colour: RGBColor(170, 190, 230), width: 1, label: None },
                    Series { points: avg, colour: RGBColor(20, 60, 170), width: 2, label: None },
                ],
            }
        })
        .collect())
}

/// The evaluation panel, when `train.csv` has `eval` rows.
fn eval_panel(text: &str) -> std::result::Result<Option<Panel>, String> {
    let names = ["episode", "eval_rl_m", "eval_fare_m", "eval_greedy_m", "eval_guided_m"];
    let v = columns(text, &names, true)?;
    if v[0].is_empty() {
        return Ok(None);
    }
    let line = |k: usize, colour, width, label: &str| Series {
        points: v[0].iter().copied().zip(v[k].iter().copied()).collect(),
        colour,
        width,
        label: Some(label.into()),
    };
    Ok(Some(Panel {
        title: "held-out eval (m)".into(),
        series: vec![
            line(3, RGBColor(120, 120, 120), 1, "greedy"),
            line(4, RGBColor(200, 140, 40), 1, "guided"),
            line(1, RGBColor(20, 60, 170), 2, "rl"),
            line(2, RGBColor(190, 40, 40), 2, "fare"),
        ],
    }))
}

/// Reads `csv` (written by the training loop) and draws its panels to `png`.
pub fn draw(csv: &Path, png: &Path) -> Result<()> {
    let err = |m: String| Error::write(png, m);
    let text =
        std::fs::read_to_string(csv).map_err(|source| Error::Read { path: csv.into(), source })?;
    let mut panels = training_panels(&text).map_err(err)?;
    panels.extend(eval_panel(&text).map_err(err)?);
    let h = PANEL_H * panels.len() as u32 + TOP as u32;
    let mut buf = vec![255u8; (W * h * 3) as usize];
    let all_x =
        panels.iter().flat_map(|p| p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)));
    let x_hi = all_x.filter(|x| x.is_finite()).fold(1.0f64, f64::max);
    let pw = W as i32 - LEFT - RIGHT;
    let ph = PANEL_H as i32 - 50;
    let mut labels: Vec<(i32, i32, String, i32, [u8; 3])> = Vec::new();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, h)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| err(e.to_string());
        for (p, panel) in panels.iter().enumerate() {
            let top = TOP + p as i32 * PANEL_H as i32;
            let finite = panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|q| q.1))
                .filter(|v| v.is_finite());
            let (lo, hi) =
                finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            let (lo, hi) = if lo.is_finite() && hi > lo {
                (lo, hi)
            } else {
                (lo.clamp(-1.0, 0.0), lo.max(0.0) + 1.0)
            };
            let px = |x: f64, v: f64| {
                (
                    LEFT + (x / x_hi * pw as f64) as i32,
                    top + ph - ((v - lo) / (hi - lo) * ph as f64) as i32,
                )
            };
            for (k, s) in panel.series.iter().enumerate() {
                let pts: Vec<(i32, i32)> =
                    s.points.iter().filter(|q| q.1.is_finite()).map(|&(x, v)| px(x, v)).collect();
                root.draw(&PathElement::new(pts, s.colour.stroke_width(s.width))).map_err(e)?;
                if let Some(l) = &s.label {
                    let c = s.colour;
                    labels.push((
                        LEFT + 320 + 120 * k as i32,
                        top - 22,
                        l.clone(),
                        2,
                        [c.0, c.1, c.2],
                    ));
                }
            }
            root.draw(&PathElement::new(
                vec![(LEFT, top), (LEFT, top + ph), (LEFT + pw, top + ph)],
                BLACK,
            ))
            .map_err(e)?;
            labels.push((LEFT, top - 22, panel.title.clone(), 2, [20, 20, 20]));
            labels.push((8, top - 4, format!("{hi:.3}"), 1, [20, 20, 20]));
            labels.push((8, top + ph - 4, format!("{lo:.3}"), 1, [20, 20, 20]));
            let step = nice_step(x_hi).max(1.0);
            let mut x = 0.0;
            while x <= x_hi {
                let (tx, ty) = px(x, lo);
                root.draw(&PathElement::new(vec![(tx, ty), (tx, ty + 5)], BLACK)).map_err(e)?;
                labels.push((tx - 8, ty + 9, format!("{x:.0}"), 1, [20, 20, 20]));
                x += step;
            }
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    for (x, y, s, scale, colour) in labels {
        draw_text(&mut buf, (W, h), (x, y), &s, scale, colour);
    }
    draw_text(
        &mut buf,
        (W, h),
        (LEFT, 8),
        "x: episode; raw, and mean of the last 10",
        2,
        [20, 20, 20],
    );
    image::RgbImage::from_raw(W, h, buf)
        .ok_or_else(|| err("buffer size mismatch".into()))?
        .save(png)
        .map_err(|e| err(e.to_string()))
}
