//! Office building: a grid of long corridors (2–2.8 m) between blocks; each block is a row of
//! offices / meeting rooms with doors, an open-plan cubicle area, or a hall with tables.

use super::{CELL_M, Frame, Obstacles, snap, snapped_range};
use crate::math::Point2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

const T: f64 = CELL_M; // wall thickness
const DOOR: f64 = 2.0;

/// Intervals along one axis, metres.
type Spans = Vec<(f64, f64)>;

/// Splits `[lo, hi]` into blocks separated by corridors. Returns (blocks, corridors).
fn split_axis(rng: &mut ChaCha8Rng, lo: f64, hi: f64, target: f64) -> (Spans, Spans) {
    let n = (((hi - lo) / target).round() as usize).max(2);
    let widths: Vec<f64> = (0..n - 1).map(|_| snapped_range(rng, 2.0, 2.8)).collect();
    let base = (hi - lo - widths.iter().sum::<f64>()) / n as f64;
    let (mut blocks, mut corridors) = (Vec::new(), Vec::new());
    let mut at = lo;
    for (k, cw) in widths.iter().enumerate() {
        let remaining_blocks = (n - k) as f64;
        let left = hi - at - widths[k..].iter().sum::<f64>();
        let size =
            snap((base * rng.random_range(0.85..1.15)).min(left - (remaining_blocks - 1.0) * 8.0));
        blocks.push((at, at + size));
        corridors.push((at + size, at + size + cw));
        at += size + cw;
    }
    blocks.push((at, hi));
    (blocks, corridors)
}

/// A block in its own frame: u runs along its longer side.
struct Block {
    f: Frame,
    u0: f64,
    u1: f64,
    v0: f64,
    v1: f64,
    /// Which sides face a corridor (the others are the outer wall).
    v_low: bool,
    v_high: bool,
    u_low: bool,
    u_high: bool,
}

impl Block {
    fn inner(&self) -> (f64, f64, f64, f64) {
        (
            self.u0 + if self.u_low { T } else { 0.0 },
            self.u1 - if self.u_high { T } else { 0.0 },
            self.v0 + if self.v_low { T } else { 0.0 },
            self.v1 - if self.v_high { T } else { 0.0 },
        )
    }

    /// The block's own walls on corridor sides, with the given doors.
    fn walls(&self, o: &mut Obstacles, doors: &[Vec<(f64, f64)>; 4]) {
        let f = self.f;
        if self.v_low {
            f.wall_u(o, self.u0, self.u1, self.v0, &doors[0]);
        }
        if self.v_high {
            f.wall_u(o, self.u0, self.u1, self.v1 - T, &doors[1]);
        }
        if self.u_low {
            f.wall_v(o, self.v0, self.v1, self.u0, &doors[2]);
        }
        if self.u_high {
            f.wall_v(o, self.v0, self.v1, self.u1 - T, &doors[3]);
        }
    }
}

/// A door of width `w` somewhere in `[a, b]` (centred when there is no room to move).
fn door_in(rng: &mut ChaCha8Rng, a: f64, b: f64, w: f64) -> (f64, f64) {
    (snapped_range(rng, a + 0.4, (b - 0.4 - w).max(a + 0.4)), w)
}

fn offices(o: &mut Obstacles, rng: &mut ChaCha8Rng, b: &Block) {
    let (ui0, ui1, vi0, vi1) = b.inner();
    let mut doors: [Vec<(f64, f64)>; 4] = Default::default();
    // Rows of rooms: two back to back when both long sides face corridors and there is depth.
    let mut rows = Vec::new(); // (v0, v1, door side: 0 = low, 1 = high)
    if b.v_low && b.v_high && vi1 - vi0 >= 11.0 {
        let mid = snap((vi0 + vi1) / 2.0);
        b.f.wall_u(o, ui0, ui1, mid, &[]);
        rows.push((vi0, mid, 0usize));
        rows.push((mid + T, vi1, 1usize));
    } else {
        let side = if b.v_low && b.v_high {
            rng.random_range(0..2usize)
        } else if b.v_low {
            0
        } else {
            1
        };
        rows.push((vi0, vi1, side));
    }
    for &(rv0, rv1, side) in &rows {
        let mut at = ui0;
        let mut first = true;
        loop {
            let rw = snapped_range(rng, 4.0, 7.2);
            let last = ui1 - (at + rw) < 3.6;
            let end = if last { ui1 } else { at + rw };
            doors[side].push(door_in(rng, at, end, DOOR));
            if b.v_low && b.v_high && rows.len() == 1 && rng.random_bool(0.3) {
                doors[1 - side].push(door_in(rng, at, end, DOOR));
            }
            // End rooms may also open onto the corridor at the block's end.
            if rv1 - rv0 >= 3.2 {
                if first && b.u_low && rng.random_bool(0.5) {
                    doors[2].push(door_in(rng, rv0, rv1, DOOR));
                }
                if last && b.u_high && rng.random_bool(0.5) {
                    doors[3].push(door_in(rng, rv0, rv1, DOOR));
                }
            }
            if last {
                break;
            }
            b.f.wall_v(o, rv0, rv1, end, &[]);
            at = end + T;
            first = false;
        }
    }
    b.walls(o, &doors);
}

fn cubicles(o: &mut Obstacles, rng: &mut ChaCha8Rng, b: &Block) {
    let (ui0, ui1, vi0, vi1) = b.inner();
    let mut doors: [Vec<(f64, f64)>; 4] = Default::default();
    let (ul, vl) = (ui1 - ui0, vi1 - vi0);
    for (side, on) in [(0, b.v_low), (1, b.v_high)] {
        if on {
            doors[side].push((snap(ui0 + ul * 0.25), 2.4));
            doors[side].push((snap(ui0 + ul * 0.7), 2.4));
        }
    }
    for (side, on) in [(2, b.u_low), (3, b.u_high)] {
        if on && rng.random_bool(0.7) {
            doors[side].push((snap(vi0 + vl * 0.5 - 1.2), 2.4));
        }
    }
    b.walls(o, &doors);
    // Back-to-back cubicle pairs (2.8 m wide, 2.4 m deep, 1.6 m side partitions) in segments of
    // up to four, with 2 m aisles between pairs and 2.4 m cross aisles between segments.
    let (cu0, cu1, cv1) = (ui0 + 2.0, ui1 - 2.0, vi1 - 2.0);
    let mut v = vi0 + 2.0 + 2.4;
    while v + T + 2.4 <= cv1 {
        let mut u = cu0;
        while u + 2.8 + T <= cu1 {
            let n = (((cu1 - u - T) / 2.8).floor() as usize).min(4);
            let len = n as f64 * 2.8 + T;
            b.f.rect(o, u, v, u + len, v + T);
            for k in 0..=n {
                let uk = u + k as f64 * 2.8;
                b.f.rect(o, uk, v - 1.6, uk + T, v);
                b.f.rect(o, uk, v + T, uk + T, v + T + 1.6);
            }
            u += len + 2.4;
        }
        v += 2.4 + T + 2.4 + 2.0;
    }
}

fn hall(o: &mut Obstacles, rng: &mut ChaCha8Rng, b: &Block) {
    let (ui0, ui1, vi0, vi1) = b.inner();
    let mut doors: [Vec<(f64, f64)>; 4] = Default::default();
    for (side, on) in [(0, b.v_low), (1, b.v_high)] {
        if on {
            let mid = snap((ui0 + ui1) / 2.0);
            doors[side].push(door_in(rng, ui0, mid, DOOR));
            doors[side].push(door_in(rng, mid, ui1, DOOR));
        }
    }
    for (side, on) in [(2, b.u_low), (3, b.u_high)] {
        if on {
            doors[side].push(door_in(rng, vi0, vi1, DOOR));
        }
    }
    b.walls(o, &doors);
    // Meeting tables on a 4.8 m grid, 2.4 m clear of the walls and of each other.
    let mut u = snap(ui0 + 3.6);
    while u + 2.4 <= ui1 - 2.4 {
        let mut v = snap(vi0 + 3.2);
        while v + 1.2 <= vi1 - 2.4 {
            if rng.random_bool(0.45) {
                let long = if rng.random_bool(0.5) { 2.4 } else { 1.2 };
                b.f.rect(o, u, v, u + long, v + 1.2);
            }
            v += 4.8;
        }
        u += 4.8;
    }
}

/// Lays out the office inside the boundary of a `w` × `h` world; returns the start position.
pub(super) fn build(o: &mut Obstacles, rng: &mut ChaCha8Rng, w: f64, h: f64) -> Point2 {
    let (xb, xc) = split_axis(rng, T, w - T, 22.0);
    let (yb, yc) = split_axis(rng, T, h - T, 15.0);
    for (i, &(x0, x1)) in xb.iter().enumerate() {
        for (j, &(y0, y1)) in yb.iter().enumerate() {
            let (left, right, bottom, top) = (i > 0, i + 1 < xb.len(), j > 0, j + 1 < yb.len());
            let block = if x1 - x0 >= y1 - y0 {
                Block {
                    f: Frame { transpose: false },
                    u0: x0,
                    u1: x1,
                    v0: y0,
                    v1: y1,
                    v_low: bottom,
                    v_high: top,
                    u_low: left,
                    u_high: right,
                }
            } else {
                Block {
                    f: Frame { transpose: true },
                    u0: y0,
                    u1: y1,
                    v0: x0,
                    v1: x1,
                    v_low: left,
                    v_high: right,
                    u_low: bottom,
                    u_high: top,
                }
            };
            match rng.random_range(0..100) {
                0..55 => offices(o, rng, &block),
                55..85 => cubicles(o, rng, &block),
                _ => hall(o, rng, &block),
            }
        }
    }
    // Start in the middle of a corridor crossing.
    let (cx0, cx1) = xc[rng.random_range(0..xc.len())];
    let (cy0, cy1) = yc[rng.random_range(0..yc.len())];
    Point2::new(snap((cx0 + cx1) / 2.0) + CELL_M / 2.0, snap((cy0 + cy1) / 2.0) + CELL_M / 2.0)
}
