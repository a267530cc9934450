//! Warehouse: a loading area with scattered pallets along one wall, and storage zones of dense
//! box stacks (racks) forming narrow aisles (2–2.4 m), cut by cross aisles, with a main aisle
//! around everything.

use super::{CELL_M, Frame, Obstacles, snap, snapped_range};
use crate::math::Point2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

const MAIN_AISLE: f64 = 3.2;

/// One storage zone in its own frame: racks run along u.
fn zone(o: &mut Obstacles, rng: &mut ChaCha8Rng, f: Frame, u0: f64, u1: f64, v0: f64, v1: f64) {
    let aisle = snapped_range(rng, 2.0, 2.4);
    let mut v = v0;
    loop {
        let depth = if rng.random_bool(0.75) { 2.4 } else { 1.2 };
        if v + depth > v1 {
            break;
        }
        // Rack segments between cross aisles.
        let mut u = u0;
        while u < u1 {
            let seg = snapped_range(rng, 10.0, 18.0).min(u1 - u);
            if seg < 2.4 {
                break;
            }
            // Box stacks, 1.2–2.4 m long, stacked without gaps; now and then a stack is missing,
            // leaving a 2.4 m passage.
            let mut b = u;
            while b < u + seg - 1e-9 {
                let len = snapped_range(rng, 1.2, 2.4).min(u + seg - b);
                if rng.random_bool(0.06) && b > u && b + 2.4 < u + seg {
                    b += 2.4;
                    continue;
                }
                f.rect(o, b, v, b + len, v + depth);
                b += len;
            }
            u += seg + snapped_range(rng, 2.8, 3.6);
        }
        v += depth + aisle;
    }
}

/// Lays out a `w` × `h` warehouse; returns the start position.
pub(super) fn build(o: &mut Obstacles, rng: &mut ChaCha8Rng, w: f64, h: f64) -> Point2 {
    let t = CELL_M;
    // Loading area along the south wall.
    let dock = snap((h * 0.12).clamp(6.0, 12.0));
    let (lx0, lx1, ly0, ly1) = (t + MAIN_AISLE, w - t - MAIN_AISLE, t + 1.2, t + dock);
    let mut x = lx0 + 2.4;
    while x + 1.2 < lx1 - 2.4 {
        let mut y = ly0 + 2.4;
        while y + 1.2 < ly1 - 1.2 {
            if rng.random_bool(0.25) {
                o.rect(x, y, x + 1.2, y + 1.2);
            }
            y += 3.6;
        }
        x += 3.6;
    }
    // Storage zones side by side, each with its own rack orientation.
    let (sy0, sy1) = (ly1 + MAIN_AISLE, h - t - MAIN_AISLE);
    let (sx0, sx1) = (t + MAIN_AISLE, w - t - MAIN_AISLE);
    let zones = ((sx1 - sx0) / 40.0).round().max(1.0) as usize;
    let zw = snap((sx1 - sx0 - (zones - 1) as f64 * MAIN_AISLE) / zones as f64);
    for k in 0..zones {
        let zx0 = sx0 + k as f64 * (zw + MAIN_AISLE);
        let zx1 = if k + 1 == zones { sx1 } else { zx0 + zw };
        if rng.random_bool(0.5) {
            zone(o, rng, Frame { transpose: false }, zx0, zx1, sy0, sy1);
        } else {
            zone(o, rng, Frame { transpose: true }, sy0, sy1, zx0, zx1);
        }
    }
    Point2::new(snap(w / 2.0) + CELL_M / 2.0, snap(t + MAIN_AISLE / 2.0) + CELL_M / 2.0)
}
