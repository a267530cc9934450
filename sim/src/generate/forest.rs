//! Forest: tree trunks of varied radius whose density varies across the map in patches, plus
//! scattered clutter (rocks, fallen logs), inside a boundary. Every obstacle keeps a clear gap
//! of at least 2.4 m to every other, so the free space stays one connected region.

use super::{CELL_M, Obstacles};
use crate::math::Point2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Minimum clear distance between obstacle surfaces, metres.
const GAP: f64 = 2.4;
/// Bucket size of the spatial hash used for the clearance test, metres.
const BUCKET: f64 = 6.0;

/// A uniformly random unit vector, by rejection (no trigonometry).
fn random_direction(rng: &mut ChaCha8Rng) -> (f64, f64) {
    loop {
        let (x, y): (f64, f64) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let n = (x * x + y * y).sqrt();
        if n > 0.1 && n <= 1.0 {
            return (x / n, y / n);
        }
    }
}

struct Placed {
    c: Point2,
    r: f64,
}

/// Places trees and clutter in a `w` × `h` world; returns the start position.
pub(super) fn build(o: &mut Obstacles, rng: &mut ChaCha8Rng, w: f64, h: f64) -> Point2 {
    let start = Point2::new(
        (w * rng.random_range(0.35..0.65) / CELL_M).floor() * CELL_M + CELL_M / 2.0,
        (h * rng.random_range(0.35..0.65) / CELL_M).floor() * CELL_M + CELL_M / 2.0,
    );
    // Density patches: a base density plus a few smooth bumps (trees per m²). The bump is a
    // polynomial, not a Gaussian, so that only IEEE-exact arithmetic decides the layout.
    let patches: Vec<(Point2, f64, f64)> = (0..rng.random_range(3..7))
        .map(|_| {
            let c = Point2::new(rng.random_range(0.0..w), rng.random_range(0.0..h));
            (c, rng.random_range(6.0..18.0), rng.random_range(0.04..0.1))
        })
        .collect();
    let base = rng.random_range(0.02..0.04);
    let density = |p: Point2| {
        base + patches
            .iter()
            .map(|(c, s, a)| {
                let d = p.distance(*c) / (2.0 * s);
                let q = 1.0 - d * d;
                if q > 0.0 { a * q * q } else { 0.0 }
            })
            .sum::<f64>()
    };
    let max_density = base + patches.iter().map(|p| p.2).sum::<f64>();

    let (nx, ny) = ((w / BUCKET).ceil() as usize + 1, (h / BUCKET).ceil() as usize + 1);
    let mut buckets: Vec<Vec<Placed>> = (0..nx * ny).map(|_| Vec::new()).collect();
    let bucket_of = |p: Point2| {
        ((p.x / BUCKET) as usize).min(nx - 1) + ((p.y / BUCKET) as usize).min(ny - 1) * nx
    };
    let attempts = (w * h * 0.6) as usize;
    for _ in 0..attempts {
        let c = Point2::new(rng.random_range(0.0..w), rng.random_range(0.0..h));
        if rng.random::<f64>() * max_density > density(c) {
            continue;
        }
        let clutter = rng.random_bool(0.2);
        let (r, shape) = if clutter {
            let (hx, hy): (f64, f64) = (rng.random_range(0.3..1.1), rng.random_range(0.15..0.4));
            ((hx * hx + hy * hy).sqrt(), Some((hx, hy, random_direction(rng))))
        } else {
            let u: f64 = rng.random();
            let r =
                if rng.random_bool(0.08) { rng.random_range(0.8..1.3) } else { 0.2 + 0.5 * u * u };
            (r, None)
        };
        let wall_clear = CELL_M + r + GAP;
        if c.x < wall_clear || c.y < wall_clear || c.x > w - wall_clear || c.y > h - wall_clear {
            continue;
        }
        if c.distance(start) < r + 3.0 {
            continue;
        }
        let (bx, by) = ((c.x / BUCKET) as i64, (c.y / BUCKET) as i64);
        let mut clear = true;
        'near: for yy in (by - 1).max(0)..=(by + 1).min(ny as i64 - 1) {
            for xx in (bx - 1).max(0)..=(bx + 1).min(nx as i64 - 1) {
                for p in &buckets[xx as usize + yy as usize * nx] {
                    if p.c.distance(c) < p.r + r + GAP {
                        clear = false;
                        break 'near;
                    }
                }
            }
        }
        if !clear {
            continue;
        }
        match shape {
            Some((hx, hy, a)) => o.rotated_box(c, hx, hy, a),
            None => o.disc(c, r),
        }
        buckets[bucket_of(c)].push(Placed { c, r });
    }
    start
}
