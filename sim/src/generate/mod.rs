//! Seeded procedural worlds: `indoor` (office), `forest`, `warehouse`.
//!
//! Obstacles are described as parry2d shapes ([`Obstacles`]) and rasterised onto a 0.4 m
//! ground-truth grid: a cell is occupied when its centre lies within half a cell of a shape.
//! All randomness comes from one ChaCha8 stream seeded with the world seed, and layouts use
//! only IEEE-exact arithmetic, so the same seed gives the same bytes on every machine.
//!
//! Openings (doors, aisles, gaps between trees) are at least 2 m wide so that a viewpoint
//! lattice of up to 1.6 m always threads them.

mod forest;
mod indoor;
mod warehouse;

use crate::error::{Error, Result};
use crate::grid::{CellIndex, GridSpec};
use crate::math::Point2;
use crate::world::{OccupancyGrid, World};
use parry2d::math::{Pose, Vector};
use parry2d::shape::SharedShape;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fmt;
use std::str::FromStr;

/// Cell size of generated worlds, metres (the paper's map resolution).
pub const CELL_M: f64 = 0.4;

/// The kinds of procedural world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WorldKind {
    /// Office building: long corridors 2–3 m wide, meeting rooms with doors, cubicle areas.
    Indoor,
    /// Trees of varied radius and density, scattered clutter, a boundary.
    Forest,
    /// Dense box stacks forming narrow aisles with cross aisles.
    Warehouse,
}

impl WorldKind {
    /// All kinds, in a fixed order.
    pub const ALL: [WorldKind; 3] = [WorldKind::Indoor, WorldKind::Forest, WorldKind::Warehouse];

    /// The lower-case name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            WorldKind::Indoor => "indoor",
            WorldKind::Forest => "forest",
            WorldKind::Warehouse => "warehouse",
        }
    }

    /// What the robot's operator would say about such a place: the environment description a
    /// reasoner characterises (as `robot-agent explore --env-description` would give it).
    pub fn description(self) -> &'static str {
        match self {
            WorldKind::Indoor => {
                "modern indoor office building with long corridors, meeting rooms, and cubicle areas"
            }
            WorldKind::Forest => {
                "outdoor forest environment with natural obstacles, trees, and uneven terrain"
            }
            WorldKind::Warehouse => {
                "indoor warehouse composed of densely arranged box stacks forming narrow aisles"
            }
        }
    }
}

impl fmt::Display for WorldKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for WorldKind {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        WorldKind::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| {
            Error::InvalidWorld(format!("unknown world kind {s:?} (indoor, forest, warehouse)"))
        })
    }
}

/// World size: named presets or explicit `WxH` metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WorldSize {
    /// 40 m × 30 m.
    Small,
    /// 80 m × 60 m (the default).
    Medium,
    /// 130 m × 100 m, the scale of the paper's benchmark worlds.
    Large,
    /// Explicit width and height, metres (each 20–400 m).
    Custom {
        /// Width, metres.
        width_m: f64,
        /// Height, metres.
        height_m: f64,
    },
}

impl WorldSize {
    /// (width, height), metres.
    pub fn dimensions_m(self) -> (f64, f64) {
        match self {
            WorldSize::Small => (40.0, 30.0),
            WorldSize::Medium => (80.0, 60.0),
            WorldSize::Large => (130.0, 100.0),
            WorldSize::Custom { width_m, height_m } => (width_m, height_m),
        }
    }
}

impl fmt::Display for WorldSize {
    /// The name [`FromStr`] reads: `small`, `medium`, `large`, or `WxH` in metres.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WorldSize::Small => f.write_str("small"),
            WorldSize::Medium => f.write_str("medium"),
            WorldSize::Large => f.write_str("large"),
            WorldSize::Custom { width_m, height_m } => write!(f, "{width_m}x{height_m}"),
        }
    }
}

impl FromStr for WorldSize {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "small" => return Ok(WorldSize::Small),
            "medium" => return Ok(WorldSize::Medium),
            "large" => return Ok(WorldSize::Large),
            _ => {}
        }
        let bad = || {
            Error::InvalidWorld(format!(
                "bad size {s:?}: use small, medium, large or WxH in metres (20–400 each), e.g. 100x70"
            ))
        };
        let (w, h) = s.split_once('x').ok_or_else(bad)?;
        let (w, h): (f64, f64) =
            (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
        if !(20.0..=400.0).contains(&w) || !(20.0..=400.0).contains(&h) {
            return Err(bad());
        }
        Ok(WorldSize::Custom { width_m: w, height_m: h })
    }
}

/// Generates a world of `kind` and `size` from `seed`.
pub fn generate(kind: WorldKind, size: WorldSize, seed: u64) -> Result<World> {
    let (w, h) = size.dimensions_m();
    let (w, h) = (snap(w), snap(h));
    // Mix the kind into the stream so that `indoor 1` and `forest 1` are unrelated.
    let mut rng =
        ChaCha8Rng::seed_from_u64(seed ^ (kind as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut obstacles = Obstacles::default();
    obstacles.boundary(w, h);
    let start = match kind {
        WorldKind::Indoor => indoor::build(&mut obstacles, &mut rng, w, h),
        WorldKind::Forest => forest::build(&mut obstacles, &mut rng, w, h),
        WorldKind::Warehouse => warehouse::build(&mut obstacles, &mut rng, w, h),
    };
    let spec = GridSpec {
        width: (w / CELL_M).round() as u32,
        height: (h / CELL_M).round() as u32,
        resolution_m: CELL_M,
        origin: Point2::default(),
    };
    World::generated(kind, obstacles.rasterise(spec), start)
}

/// Rounds to the nearest multiple of the cell size, so axis-aligned walls rasterise exactly.
pub(crate) fn snap(v: f64) -> f64 {
    (v / CELL_M).round() * CELL_M
}

/// Obstacles as parry2d shapes with their poses (metres, world frame).
#[derive(Default, Clone)]
pub struct Obstacles {
    shapes: Vec<(Pose, SharedShape)>,
}

impl Obstacles {
    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there are no shapes.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// An axis-aligned box from corner (x0, y0) to corner (x1, y1); empty boxes are skipped.
    pub fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        let (x0, x1) = (x0.min(x1), x0.max(x1));
        let (y0, y1) = (y0.min(y1), y0.max(y1));
        if x1 - x0 < 1e-6 || y1 - y0 < 1e-6 {
            return;
        }
        let pose = Pose::new(Vector::new(((x0 + x1) / 2.0) as f32, ((y0 + y1) / 2.0) as f32), 0.0);
        self.shapes
            .push((pose, SharedShape::cuboid(((x1 - x0) / 2.0) as f32, ((y1 - y0) / 2.0) as f32)));
    }

    /// A box of half extents (hx, hy) centred at `c`, its x axis turned to the unit vector
    /// `(cos, sin)` (given as a vector, not an angle, so that no platform `sin`/`cos` enters
    /// world generation).
    pub fn rotated_box(&mut self, c: Point2, hx: f64, hy: f64, (cos, sin): (f64, f64)) {
        let rot = parry2d::math::Rot2::from_cos_sin_unchecked(cos as f32, sin as f32);
        let pose = Pose::from_parts(Vector::new(c.x as f32, c.y as f32), rot);
        self.shapes.push((pose, SharedShape::cuboid(hx as f32, hy as f32)));
    }

    /// A disc (tree trunk, bush) of radius `r` centred at `c`.
    pub fn disc(&mut self, c: Point2, r: f64) {
        self.shapes.push((
            Pose::new(Vector::new(c.x as f32, c.y as f32), 0.0),
            SharedShape::ball(r as f32),
        ));
    }

    /// 0.4 m walls around the rectangle (0, 0)–(w, h).
    pub fn boundary(&mut self, w: f64, h: f64) {
        let t = CELL_M;
        self.rect(0.0, 0.0, w, t);
        self.rect(0.0, h - t, w, h);
        self.rect(0.0, 0.0, t, h);
        self.rect(w - t, 0.0, w, h);
    }

    /// Rasterises the shapes: a cell is occupied when its centre lies within half a cell of a
    /// shape (so thin shapes still leave a 4-connected trace).
    pub fn rasterise(&self, spec: GridSpec) -> OccupancyGrid {
        let mut grid = OccupancyGrid::new_free(spec);
        let half = (spec.resolution_m * 0.5 * 0.999) as f32;
        for (pose, shape) in &self.shapes {
            let aabb = shape.compute_aabb(pose);
            let lo =
                spec.cell_at(Point2::new((aabb.mins.x - half) as f64, (aabb.mins.y - half) as f64));
            let hi =
                spec.cell_at(Point2::new((aabb.maxs.x + half) as f64, (aabb.maxs.y + half) as f64));
            for y in lo.y.max(0)..=hi.y.min(spec.height as i64 - 1) {
                for x in lo.x.max(0)..=hi.x.min(spec.width as i64 - 1) {
                    let c = CellIndex::new(x, y);
                    let p = spec.center(c);
                    if shape.distance_to_point(pose, Vector::new(p.x as f32, p.y as f32), true)
                        < half
                    {
                        grid.set_occupied(c, true);
                    }
                }
            }
        }
        grid
    }
}

/// A rectangle in a frame that may be transposed, so that one layout routine serves both
/// orientations (rooms along x or along y, racks along x or along y).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    /// When set, (u, v) maps to (y, x) instead of (x, y).
    pub transpose: bool,
}

impl Frame {
    /// A box from (u0, v0) to (u1, v1) in frame coordinates.
    pub fn rect(self, o: &mut Obstacles, u0: f64, v0: f64, u1: f64, v1: f64) {
        if self.transpose { o.rect(v0, u0, v1, u1) } else { o.rect(u0, v0, u1, v1) }
    }

    /// A wall of thickness `CELL_M` along u from `u0` to `u1`, starting at `v`, with door
    /// openings `(start, width)` cut out.
    pub fn wall_u(self, o: &mut Obstacles, u0: f64, u1: f64, v: f64, doors: &[(f64, f64)]) {
        let mut doors: Vec<_> = doors.to_vec();
        doors.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut at = u0;
        for (d, w) in doors {
            self.rect(o, at, v, d.max(at), v + CELL_M);
            at = at.max(d + w);
        }
        self.rect(o, at, v, u1, v + CELL_M);
    }

    /// The same wall along v (x ↔ y swapped relative to [`Frame::wall_u`]).
    pub fn wall_v(self, o: &mut Obstacles, v0: f64, v1: f64, u: f64, doors: &[(f64, f64)]) {
        Frame { transpose: !self.transpose }.wall_u(o, v0, v1, u, doors);
    }
}

/// A uniformly random multiple of the cell size in `[lo, hi]`.
pub(crate) fn snapped_range(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    use rand::Rng;
    let (a, b) = ((lo / CELL_M).ceil() as i64, (hi / CELL_M).floor() as i64);
    if b <= a {
        return a as f64 * CELL_M;
    }
    rng.random_range(a..=b) as f64 * CELL_M
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_and_aligned_walls_rasterise_exactly() {
        let spec = GridSpec { width: 20, height: 20, resolution_m: 0.4, origin: Point2::default() };
        let mut o = Obstacles::default();
        o.rect(0.8, 0.8, 4.0, 1.2); // exactly one row of cells
        let g = o.rasterise(spec);
        let occ: Vec<_> = (0..spec.len())
            .filter(|&i| g.is_occupied_at(i))
            .map(|i| spec.cell_of_index(i))
            .collect();
        assert_eq!(occ.len(), 8);
        assert!(occ.iter().all(|c| c.y == 2 && (2..10).contains(&c.x)));
    }

    #[test]
    fn sizes_parse_and_reject_nonsense() {
        assert_eq!("large".parse::<WorldSize>().unwrap().dimensions_m(), (130.0, 100.0));
        assert_eq!("100x70".parse::<WorldSize>().unwrap().dimensions_m(), (100.0, 70.0));
        for s in ["small", "medium", "large", "100x70", "20.5x400"] {
            assert_eq!(s.parse::<WorldSize>().unwrap().to_string(), s, "Display reads back");
        }
        for bad in ["huge", "10x10", "axb", "100", "100x9999"] {
            let e = bad.parse::<WorldSize>().unwrap_err().to_string();
            assert!(e.contains("bad size"), "{e}");
        }
        assert!("jungle".parse::<WorldKind>().unwrap_err().to_string().contains("jungle"));
    }
}
