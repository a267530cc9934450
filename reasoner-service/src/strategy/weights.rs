//! What a strategy changes in the heuristic reasoner: its [`HeuristicWeights`].
//!
//! | strategy field | weight |
//! |---|---|
//! | `depth_strategy` depth first / balanced / breadth first | `distance` 8 / 4 / 2 m, `utility` ×1 / ×1 / ×0.6 |
//! | `coverage_strategy` information greedy | `utility` +0.2 |
//! | `information_priority` large areas | `utility` +0.3 |
//! | `coverage_strategy` boundary first, `direction_bias` perimeter following | `periphery` +0.6, +0.3 |
//! | `revisit_policy` avoid, `quality_vs_speed` quality | `switch_margin` 2.0 (commit harder) |
//! | `backtrack_tolerance` high, `quality_vs_speed` speed | `switch_margin` −0.25, 1.2 |
//! | `dead_end_handling` avoid / explore carefully / explore fully | `dead_end` −0.5 / +0.3 / +1.0 |
//!
//! and the robot's side of it, the [`GuidepostWeights`] sent with every path:
//!
//! | strategy field | guidepost weight |
//! |---|---|
//! | `information_priority` large areas | `utility_exponent` 2 (chase large unknown areas; the small shadows behind obstacles are seen on the way) |
//! | `information_priority` structure, `quality_vs_speed` balanced or speed | `min_utility` 5 (map rooms and corridors first, their last specks when nothing bigger is left) |
//! | every rule-table strategy | `target_bonus` 0.25 |
//!
//! The guidepost weights were chosen on seeds 201–220 of the generated worlds (20 episodes
//! each, `robot-agent bench`), never on the seeds 1–10 the benchmark reports: against the
//! frontier rule (1, 0, 0), exponent 2 shortened forest runs by a third, a minimum of 5 indoor
//! runs by a tenth (but lengthened warehouse runs, whose quality-first strategy keeps 0). The
//! pull to the reasoner's target, with the target the first stop of the heuristic's tour: `guided` against the same strategy without the path (`fare-nopath`, 538.2 / 908.6 /
//! 727.2 m in forest / indoor / warehouse) travelled 528.9 / 893.9 / 712.1 m at 0.25,
//! 520.4 / 897.9 / 741.8 at 0.5, 545.9 / 963.1 / 723.4 at 1 and 610.0 / 978.8 / 802.4 at 2
//! (a larger pull walks past rich frontier again), so every strategy sets 0.25 (measured
//! without the narrow-passage rules of the viewpoint graph). On the held-out seeds 1–10 that
//! pull makes `fare` 3.2 / 0.3 / 2.2 % longer than `fare-nopath` (indoor / forest /
//! warehouse), and re-measured on seeds 201–220 with the narrow-passage rules 4.5 / 0.8 /
//! 2.1 % longer (docs/benchmarks.md, *Ablation*): it does not pay.

use super::types::*;
use crate::heuristic::HeuristicWeights;
use fare_protocol::GuidepostWeights;

/// The heuristic weights that carry out `s`.
pub fn weights_for(s: &Strategy) -> HeuristicWeights {
    let (distance, mut utility) = match s.spatial.depth_strategy {
        DepthStrategy::DepthFirst => (8.0, 1.0),
        DepthStrategy::BalancedDepthBreadth => (4.0, 1.0),
        DepthStrategy::BreadthFirst => (2.0, 0.6),
    };
    if s.spatial.coverage_strategy == CoverageStrategy::InformationGreedy {
        utility += 0.2;
    }
    if s.task.information_priority == InformationPriority::LargeAreas {
        utility += 0.3;
    }
    let mut periphery = 0.0;
    if s.spatial.coverage_strategy == CoverageStrategy::BoundaryFirst {
        periphery += 0.6;
    }
    if s.spatial.direction_bias == DirectionBias::PerimeterFollowing {
        periphery += 0.3;
    }
    let mut switch_margin: f64 = match s.task.quality_vs_speed {
        QualityVsSpeed::Speed => 1.2,
        QualityVsSpeed::Balanced => 1.5,
        QualityVsSpeed::Quality => 2.0,
    };
    if s.efficiency.revisit_policy == RevisitPolicy::Avoid {
        switch_margin = switch_margin.max(2.0);
    }
    if s.efficiency.backtrack_tolerance == Level3::High {
        switch_margin -= 0.25;
    }
    let dead_end = match s.safety.dead_end_handling {
        DeadEndHandling::Avoid => -0.5,
        DeadEndHandling::ExploreCarefully => 0.3,
        DeadEndHandling::ExploreFully => 1.0,
    };
    let guideposts = GuidepostWeights {
        utility_exponent: match s.task.information_priority {
            InformationPriority::LargeAreas => 2.0,
            _ => 1.0,
        },
        // A quality-first strategy looks at every speck as it passes; otherwise structure
        // comes first and the specks wait.
        min_utility: match (s.task.information_priority, s.task.quality_vs_speed) {
            (InformationPriority::Structure, QualityVsSpeed::Speed | QualityVsSpeed::Balanced) => 5,
            _ => 0,
        },
        // A small pull to the tour's first stop (see the table above).
        target_bonus: 0.25,
    };
    HeuristicWeights {
        utility,
        distance,
        periphery,
        switch_margin: switch_margin.max(1.0),
        dead_end,
        guideposts,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heuristic::{Memory, plan, plan_tour};
    use crate::strategy::{keywords::characterise, rules::strategy_for};
    use fare_protocol::{GlobalGraphMsg, GraphEdge, GraphNode, Header};

    fn weights(description: &str) -> HeuristicWeights {
        weights_for(&strategy_for(&characterise(description)))
    }

    /// The robot at 0 between 1, a near dead end (a leaf), and 2, an equally near node on
    /// the way to 3 (far, rich, on a loop through the explored 4).
    fn star() -> GlobalGraphMsg {
        let node = |id: u32, x: f64, y: f64, utility: u32| GraphNode {
            id,
            x,
            y,
            utility,
            explored: utility == 0,
            members: 4,
        };
        GlobalGraphMsg {
            header: Header::new("r", 1, 0),
            robot_node: 0,
            nodes: vec![
                node(0, 0.0, 0.0, 0),
                node(1, -6.0, 0.0, 6),
                node(2, 6.0, 0.0, 6),
                node(3, 30.0, 0.0, 20),
                node(4, 12.0, 8.0, 0),
            ],
            edges: vec![
                GraphEdge { a: 0, b: 1, cost_m: 6.0 },
                GraphEdge { a: 0, b: 2, cost_m: 6.0 },
                GraphEdge { a: 2, b: 3, cost_m: 24.0 },
                GraphEdge { a: 2, b: 4, cost_m: 10.0 },
                GraphEdge { a: 3, b: 4, cost_m: 20.0 },
            ],
        }
    }

    #[test]
    fn the_environments_get_different_weights() {
        let office = weights("modern indoor office building with long corridors, meeting rooms");
        let forest =
            weights("outdoor forest environment with natural obstacles, trees, and uneven terrain");
        let field = weights("an open field with sparse obstacles");
        assert_eq!(office.distance, 8.0, "low connectivity: depth first");
        assert!(office.dead_end > 0.5, "clear dead ends before leaving them");
        assert!(forest.periphery > 0.5, "boundary first");
        assert!(field.distance < 4.0 && field.periphery == 0.0, "breadth first in the open");
        assert_ne!(office, forest);
        assert_ne!(forest, field);
    }

    #[test]
    fn the_environments_get_their_guideposts() {
        let office = weights("modern indoor office building with long corridors, meeting rooms");
        let forest =
            weights("outdoor forest environment with natural obstacles, trees, and uneven terrain");
        let warehouse = weights(
            "indoor warehouse composed of densely arranged box stacks forming narrow aisles",
        );
        assert_eq!(office.guideposts.min_utility, 5, "rooms and corridors before their specks");
        assert_eq!(office.guideposts.utility_exponent, 1.0);
        assert_eq!(forest.guideposts.utility_exponent, 2.0, "large unknown areas first");
        assert_eq!(forest.guideposts.min_utility, 0);
        assert_eq!(
            warehouse.guideposts,
            GuidepostWeights { target_bonus: 0.25, ..GuidepostWeights::FRONTIER }
        );
        for w in [office, forest, warehouse] {
            assert!(w.guideposts.check().is_ok());
        }
    }

    #[test]
    fn the_strategy_changes_where_the_heuristic_goes() {
        let g = star();
        let m = Memory::default();
        // Dead ends cleared while near (office rules) → the leaf 1 first.
        let office = weights("modern indoor office building with long corridors, meeting rooms");
        assert_eq!(plan(&g, &m, &office).unwrap(), vec![0, 1]);
        // Dead ends avoided → the leaf 1 is left for the end of the tour.
        let mut s = strategy_for(&characterise("open field"));
        s.safety.dead_end_handling = DeadEndHandling::Avoid;
        s.spatial.depth_strategy = DepthStrategy::DepthFirst;
        let tour = plan_tour(&g, &m, &weights_for(&s)).unwrap().tour;
        assert_eq!((tour.len(), tour.last()), (3, Some(&1)), "{tour:?}");
        // Breadth first: one of the two near nodes first, never the far rich one.
        s.spatial.depth_strategy = DepthStrategy::BreadthFirst;
        s.spatial.coverage_strategy = CoverageStrategy::Systematic;
        s.task.information_priority = InformationPriority::Coverage;
        assert_eq!(plan(&g, &m, &weights_for(&s)).unwrap().len(), 2);
    }
}
