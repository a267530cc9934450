//! Renders a generated world (or a map file) to a PNG, one pixel per cell.
//!
//! `cargo run -p fare-sim --example render_world -- warehouse medium 1 out.png`
//! (or `-- path/to/map.yaml out.png`).

use fare_sim::generate::{WorldKind, WorldSize, generate};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (world, out) = match args.as_slice() {
        [kind, size, seed, out] => {
            (generate(kind.parse::<WorldKind>()?, size.parse::<WorldSize>()?, seed.parse()?)?, out)
        }
        [path, out] => {
            (fare_sim::World::from_path(Path::new(path), &fare_sim::MapOptions::default())?, out)
        }
        _ => {
            return Err(
                "usage: render_world KIND SIZE SEED OUT.png | render_world MAP OUT.png".into()
            );
        }
    };
    let spec = world.grid.spec;
    let reachable = world.reachable(&fare_sim::Footprint::new(0.3, spec.resolution_m));
    let mut img = image::RgbImage::new(spec.width, spec.height);
    for (x, y, p) in img.enumerate_pixels_mut() {
        let i = ((spec.height - 1 - y) * spec.width + x) as usize;
        p.0 = if world.grid.cells[i] != fare_sim::Truth::Free {
            [40, 40, 40]
        } else if reachable[i] {
            [235, 235, 235]
        } else {
            [200, 120, 120]
        };
    }
    let s = spec.cell_at(world.start);
    img.put_pixel(s.x as u32, spec.height - 1 - s.y as u32, image::Rgb([0, 160, 0]));
    img.save(out)?;
    let free = reachable.iter().filter(|r| **r).count();
    println!(
        "{}: {} × {} cells of {} m, {} reachable free cells ({:.0} m²), start ({:.1}, {:.1})",
        world.name,
        spec.width,
        spec.height,
        spec.resolution_m,
        free,
        free as f64 * spec.cell_area_m2(),
        world.start.x,
        world.start.y
    );
    // A generated world must be one connected free region apart from enclosed pockets.
    assert!(free > 0);
    Ok(())
}
