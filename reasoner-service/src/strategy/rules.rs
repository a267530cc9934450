//! The deterministic rule table: characteristics → strategy, used when no LLM answers.
//!
//! It starts from a balanced strategy and applies the paper's rules in order, later rules
//! winning where they touch the same field:
//!
//! 1. low connectivity (or high backtracking necessity) → high backtrack tolerance, always
//!    maintain escape routes, clear dead ends while nearby, depth first;
//! 2. dense or irregular obstacles → conservative energy policy and obstacle clearance,
//!    cautious approach to unknown areas;
//! 3. high navigation difficulty → quality (reliability) over speed, avoid revisits;
//! 4. open space with high connectivity → information-greedy, breadth first, low backtrack
//!    tolerance; confined space with narrow corridors → corridor following, traverse fully;
//! 5. irregular (natural) layouts → boundary first with perimeter following, natural paths.

use super::types::*;

/// The balanced strategy every rule starts from.
pub fn balanced() -> Strategy {
    Strategy {
        spatial: SpatialStrategy {
            coverage_strategy: CoverageStrategy::Systematic,
            direction_bias: DirectionBias::None,
            depth_strategy: DepthStrategy::BalancedDepthBreadth,
            corridor_handling: CorridorHandling::NaturalPath,
        },
        efficiency: EfficiencyStrategy {
            energy_policy: EnergyPolicy::Balanced,
            time_constraint: TimeConstraint::Moderate,
            backtrack_tolerance: Level3::Moderate,
            revisit_policy: RevisitPolicy::AllowIfNeeded,
        },
        safety: SafetyStrategy {
            obstacle_clearance: ObstacleClearance::Standard,
            unknown_area_approach: UnknownAreaApproach::Standard,
            dead_end_handling: DeadEndHandling::ExploreCarefully,
            escape_route_awareness: EscapeRouteAwareness::Standard,
        },
        task: TaskStrategy {
            completion_criteria: CompletionCriteria::FullCoverage,
            information_priority: InformationPriority::Coverage,
            quality_vs_speed: QualityVsSpeed::Balanced,
        },
    }
}

/// The strategy the rule table draws from `c`.
pub fn strategy_for(c: &Characterisation) -> Strategy {
    let mut s = balanced();
    let (sp, ob, ch) = (&c.spatial, &c.obstacles, &c.challenges);
    if sp.connectivity == Level3::Low || ch.backtracking_necessity == Level3::High {
        s.efficiency.backtrack_tolerance = Level3::High;
        s.safety.escape_route_awareness = EscapeRouteAwareness::AlwaysMaintain;
        s.safety.dead_end_handling = DeadEndHandling::ExploreFully;
        s.spatial.depth_strategy = DepthStrategy::DepthFirst;
        s.task.information_priority = InformationPriority::Structure;
    }
    if ob.density == Density::Dense || ob.predictability == Predictability::Irregular {
        s.efficiency.energy_policy = EnergyPolicy::Conservative;
        s.safety.obstacle_clearance = ObstacleClearance::Conservative;
        s.safety.unknown_area_approach = UnknownAreaApproach::Cautious;
    }
    if ch.navigation_difficulty == Level3::High {
        s.task.quality_vs_speed = QualityVsSpeed::Quality;
        s.efficiency.revisit_policy = RevisitPolicy::Avoid;
        s.efficiency.time_constraint = TimeConstraint::Relaxed;
    }
    if sp.openness == Openness::Open && sp.connectivity == Level3::High {
        s.spatial.coverage_strategy = CoverageStrategy::InformationGreedy;
        s.spatial.depth_strategy = DepthStrategy::BreadthFirst;
        s.efficiency.backtrack_tolerance = Level3::Low;
        s.task.information_priority = InformationPriority::LargeAreas;
    }
    if sp.openness == Openness::Confined && sp.corridor_width == CorridorWidth::Narrow {
        s.spatial.direction_bias = DirectionBias::CorridorFollowing;
        s.spatial.corridor_handling = CorridorHandling::TraverseFully;
        s.safety.dead_end_handling = DeadEndHandling::ExploreFully;
    }
    if ob.predictability == Predictability::Irregular {
        s.spatial.coverage_strategy = CoverageStrategy::BoundaryFirst;
        s.spatial.direction_bias = DirectionBias::PerimeterFollowing;
        s.spatial.corridor_handling = CorridorHandling::NaturalPath;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::strategy::keywords::characterise;

    #[test]
    fn low_connectivity_raises_backtrack_tolerance_and_escape_routes() {
        let mut c = characterise("");
        assert_eq!(strategy_for(&c).efficiency.backtrack_tolerance, Level3::Moderate);
        c.spatial.connectivity = Level3::Low;
        let s = strategy_for(&c);
        assert_eq!(s.efficiency.backtrack_tolerance, Level3::High);
        assert_eq!(s.safety.escape_route_awareness, EscapeRouteAwareness::AlwaysMaintain);
    }

    #[test]
    fn dense_or_irregular_obstacles_make_motion_conservative() {
        for (density, predictability) in [
            (Density::Dense, Predictability::Regular),
            (Density::Sparse, Predictability::Irregular),
        ] {
            let mut c = characterise("");
            c.obstacles.density = density;
            c.obstacles.predictability = predictability;
            let s = strategy_for(&c);
            assert_eq!(s.safety.obstacle_clearance, ObstacleClearance::Conservative);
            assert_eq!(s.efficiency.energy_policy, EnergyPolicy::Conservative);
            assert_eq!(s.safety.unknown_area_approach, UnknownAreaApproach::Cautious);
        }
    }

    #[test]
    fn high_difficulty_prefers_reliability_over_speed() {
        let mut c = characterise("");
        c.challenges.navigation_difficulty = Level3::High;
        assert_eq!(strategy_for(&c).task.quality_vs_speed, QualityVsSpeed::Quality);
    }

    #[test]
    fn the_forest_gets_the_papers_boundary_first_perimeter_following() {
        let s = strategy_for(&characterise(
            "outdoor forest environment with natural obstacles, trees, and uneven terrain",
        ));
        assert_eq!(s.spatial.coverage_strategy, CoverageStrategy::BoundaryFirst);
        assert_eq!(s.spatial.direction_bias, DirectionBias::PerimeterFollowing);
        assert_eq!(s.safety.obstacle_clearance, ObstacleClearance::Conservative);
    }
}
