//! Following a SLAM grid: one map update of a 2000 × 2000 grid of 0.05 m (100 m × 100 m) in
//! which a 10 m × 10 m box changed, integrated into the belief (diff against the last grid,
//! pooling of the changed planning cells) and its frontiers — the mapping stage of a decision
//! on a robot (`run`). The cost follows what changed, not the grid's size.
//!
//! `cargo bench -p fare-agent --bench map_update`
//!
//! The world model is cloned outside the timed section, so each sample is exactly one update.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use fare_agent::belief::ChangeSet;
use fare_agent::config::{AgentConfig, ConfigBase};
use fare_agent::decision::{Agent, Sensing};
use fare_agent::planner::PlannerKind;
use fare_protocol::{Header, MapUpdateMsg, Point};
use fare_sim::Point2;
use std::hint::black_box;
use std::time::Duration;

const SIDE: u32 = 2000;

/// A building of 5 m rooms with 1 m doors, all seen; `changed` re-renders a 10 m box (as a
/// loop closure would): its walls move by 2 pixels.
fn grid(changed: bool) -> MapUpdateMsg {
    let cells = (0..SIDE as i64)
        .flat_map(|y| (0..SIDE as i64).map(move |x| (x, y)))
        .map(|(x, y)| {
            let in_box = changed && (900..1100).contains(&x) && (900..1100).contains(&y);
            let (x, y) = if in_box { (x + 2, y + 2) } else { (x, y) };
            let wall = (x % 100 == 0 && y % 100 > 20) || (y % 100 == 0 && x % 100 > 20);
            if wall { 100 } else { 0 }
        })
        .collect();
    MapUpdateMsg {
        header: Header::new("bench", 1, 0),
        resolution_m: 0.05,
        origin: Point::new(-50.0, -50.0),
        width: SIDE,
        height: SIDE,
        cells,
    }
}

fn map_update(c: &mut Criterion) {
    let cfg = AgentConfig::embedded(ConfigBase::Map).expect("embedded config");
    let (a, b) = (grid(false), grid(true));
    let mut agent =
        Agent::for_map(&a, Point2::new(2.5, 2.5), &cfg, PlannerKind::Greedy.build().unwrap());
    agent.decide_on(Sensing::Map(&a), Duration::ZERO);
    let mut probe = agent.model.clone();
    let mut ch = ChangeSet::default();
    probe.follow_map(&b, &mut ch).expect("same resolution");
    eprintln!(
        "map_update: {} × {} px of 0.05 m, belief {} × {} cells of {} m, {} planning cells changed",
        SIDE,
        SIDE,
        agent.model.belief.spec().width,
        agent.model.belief.spec().height,
        agent.model.belief.spec().resolution_m,
        ch.cells.len()
    );
    let mut group = c.benchmark_group("map_update");
    for (name, next) in [("2000x2000_0.05m_10m_box_changed", &b), ("2000x2000_0.05m_unchanged", &a)]
    {
        group.bench_function(name, |bench| {
            bench.iter_batched(
                || agent.model.clone(),
                |mut m| {
                    let mut ch = ChangeSet::default();
                    m.follow_map(black_box(next), &mut ch).expect("same resolution");
                    m.frontiers.update(&m.belief, &ch);
                    black_box(ch.cells.len())
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, map_update);
criterion_main!(benches);
