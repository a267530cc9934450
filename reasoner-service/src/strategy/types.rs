//! The characterisation and strategy schemas: the paper's groups and axes, every field an
//! enumerated value.
//!
//! Each enum serialises as its snake_case name (`"boundary_first"`), and each struct knows
//! its JSON schema ([`Characterisation::schema`], [`Strategy::schema`]) with the values as an
//! `enum`, so a constrained LLM can only produce names that exist. Deserialising refuses
//! unknown fields and values: an LLM answer either is a complete, valid value or an error.

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

/// An enumerated value of the schema.
pub trait Choice: Sized + Copy {
    /// Every value's snake_case name, in order.
    const VALUES: &'static [&'static str];
    /// This value's snake_case name.
    fn label(&self) -> &'static str;
}

/// The snake_case name of `c`.
pub fn label<C: Choice>(c: &C) -> &'static str {
    c.label()
}

macro_rules! choice {
    ($(#[$doc:meta])* $name:ident { $($(#[$vdoc:meta])* $variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum $name {
            $($(#[$vdoc])* #[serde(rename = $text)] $variant),+
        }
        impl Choice for $name {
            const VALUES: &'static [&'static str] = &[$($text),+];
            fn label(&self) -> &'static str {
                match self { $(Self::$variant => $text),+ }
            }
        }
    };
}

macro_rules! group {
    ($(#[$doc:meta])* $name:ident { $($(#[$fdoc:meta])* $field:ident: $ty:ty),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($(#[$fdoc])* pub $field: $ty),+
        }
        impl $name {
            /// JSON schema of the group: every field required, each an `enum` of its values.
            pub fn schema() -> Value {
                let mut props = serde_json::Map::new();
                $(props.insert(
                    stringify!($field).into(),
                    json!({"type": "string", "enum": <$ty as Choice>::VALUES}),
                );)+
                json!({
                    "type": "object",
                    "properties": props,
                    "required": [$(stringify!($field)),+],
                    "additionalProperties": false
                })
            }
        }
    };
}

choice!(/// How open the space is.
Openness { /** Walls or obstacles close on every side. */ Confined = "confined",
           /** Mixed open and enclosed parts. */ SemiOpen = "semi_open",
           /** Large free areas. */ Open = "open" });
choice!(/// How intricate the layout is.
Level3 { /** Little. */ Low = "low", /** Some. */ Moderate = "moderate", /** Much. */ High = "high" });
choice!(/// Structural complexity of the layout.
Complexity { /** Few, regular parts. */ Simple = "simple", /** Some structure. */ Moderate = "moderate",
             /** Many interleaved parts. */ Complex = "complex" });
choice!(/// Width of corridors or aisles.
CorridorWidth { /** About a robot's width or two. */ Narrow = "narrow", /** Comfortable. */ Moderate = "moderate",
                /** Wide or no corridors at all. */ Wide = "wide" });
choice!(/// How many obstacles there are.
Density { /** Few. */ Sparse = "sparse", /** Some. */ Moderate = "moderate", /** Many. */ Dense = "dense" });
choice!(/// How regular the obstacles' arrangement is.
Predictability { /** Grid-like, repeated. */ Regular = "regular", /** Partly regular. */ Mixed = "mixed",
                 /** No pattern. */ Irregular = "irregular" });
choice!(/// Vertical variation of obstacles and ground.
HeightVariation { /** Flat. */ Flat = "flat", /** Some variation. */ Moderate = "moderate",
                  /** Uneven terrain, varied heights. */ Varied = "varied" });

group!(/// Spatial characteristics: layout and navigability.
Spatial {
    /// Openness of the space.
    openness: Openness,
    /// Structural complexity.
    complexity: Complexity,
    /// Topological connectivity (how many ways lead between areas).
    connectivity: Level3,
    /// Corridor or aisle width.
    corridor_width: CorridorWidth,
});
group!(/// Obstacle characteristics.
Obstacles {
    /// Obstacle density.
    density: Density,
    /// Regularity of the obstacles' arrangement.
    predictability: Predictability,
    /// Vertical variation.
    height_variation: HeightVariation,
});
group!(/// Exploration challenges the environment poses.
Challenges {
    /// How hard moving around is.
    navigation_difficulty: Level3,
    /// How likely branches end in dead ends.
    dead_end_probability: Level3,
    /// How much backtracking a full coverage needs.
    backtracking_necessity: Level3,
});

/// The environment's characteristics (the paper's three groups).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Characterisation {
    /// Layout and navigability.
    pub spatial: Spatial,
    /// Obstacle distribution and structure.
    pub obstacles: Obstacles,
    /// Task-level difficulties.
    pub challenges: Challenges,
}

impl Characterisation {
    /// JSON schema of a characterisation.
    pub fn schema() -> Value {
        json!({
            "type": "object",
            "properties": {
                "spatial": Spatial::schema(),
                "obstacles": Obstacles::schema(),
                "challenges": Challenges::schema(),
            },
            "required": ["spatial", "obstacles", "challenges"],
            "additionalProperties": false
        })
    }
}

choice!(/// Order in which areas are covered.
CoverageStrategy { /** Sweep area by area in order. */ Systematic = "systematic",
                   /** Finish the boundary (corners, edges) first. */ BoundaryFirst = "boundary_first",
                   /** The most information per metre next. */ InformationGreedy = "information_greedy" });
choice!(/// Preferred direction of travel.
DirectionBias { /** None. */ None = "none", /** Follow the perimeter. */ PerimeterFollowing = "perimeter_following",
                /** Follow corridors and aisles. */ CorridorFollowing = "corridor_following" });
choice!(/// Depth versus breadth of exploration.
DepthStrategy { /** Finish a branch before the next. */ DepthFirst = "depth_first",
                /** Balance. */ BalancedDepthBreadth = "balanced_depth_breadth",
                /** Nearest unexplored first. */ BreadthFirst = "breadth_first" });
choice!(/// How corridors are treated.
CorridorHandling { /** Traverse each corridor to its end. */ TraverseFully = "traverse_fully",
                   /** Follow the natural path. */ NaturalPath = "natural_path",
                   /** Skip short side corridors for later. */ SkipShort = "skip_short" });
choice!(/// Energy policy.
EnergyPolicy { /** Save energy: short detours. */ Conservative = "conservative", /** Balanced. */ Balanced = "balanced",
               /** Spend energy for information. */ Aggressive = "aggressive" });
choice!(/// Time constraint on the task.
TimeConstraint { /** No pressure. */ Relaxed = "relaxed", /** Some. */ Moderate = "moderate", /** Strict. */ Strict = "strict" });
choice!(/// Policy on revisiting explored areas.
RevisitPolicy { /** Avoid revisits. */ Avoid = "avoid", /** Allow when needed. */ AllowIfNeeded = "allow_if_needed",
                /** Allow freely. */ Allow = "allow" });
choice!(/// Clearance kept from obstacles.
ObstacleClearance { /** Minimal. */ Minimal = "minimal", /** Standard. */ Standard = "standard",
                    /** Large. */ Conservative = "conservative" });
choice!(/// How unknown areas are entered.
UnknownAreaApproach { /** Cautiously. */ Cautious = "cautious", /** Normally. */ Standard = "standard",
                      /** Boldly. */ Aggressive = "aggressive" });
choice!(/// What to do with dead-end branches.
DeadEndHandling { /** Leave them for last. */ Avoid = "avoid",
                  /** Clear them while nearby, carefully. */ ExploreCarefully = "explore_carefully",
                  /** Clear them as soon as seen. */ ExploreFully = "explore_fully" });
choice!(/// Awareness of escape routes.
EscapeRouteAwareness { /** Relaxed. */ Relaxed = "relaxed", /** Standard. */ Standard = "standard",
                       /** Always keep one. */ AlwaysMaintain = "always_maintain" });
choice!(/// When the task is complete.
CompletionCriteria { /** Everything reachable mapped. */ FullCoverage = "full_coverage",
                     /** A coverage threshold. */ CoverageThreshold = "coverage_threshold",
                     /** A time limit. */ TimeLimited = "time_limited" });
choice!(/// Which information matters most.
InformationPriority { /** Area coverage. */ Coverage = "coverage", /** Large open areas. */ LargeAreas = "large_areas",
                      /** Structure (walls, corridors). */ Structure = "structure" });
choice!(/// Trade-off of quality and speed.
QualityVsSpeed { /** Speed. */ Speed = "speed", /** Balanced. */ Balanced = "balanced", /** Quality and reliability. */ Quality = "quality" });

group!(/// Spatial strategy: coverage pattern and traversal order.
SpatialStrategy {
    /// Order of coverage.
    coverage_strategy: CoverageStrategy,
    /// Direction bias.
    direction_bias: DirectionBias,
    /// Depth versus breadth.
    depth_strategy: DepthStrategy,
    /// Corridor handling.
    corridor_handling: CorridorHandling,
});
group!(/// Efficiency strategy: energy and time trade-offs.
EfficiencyStrategy {
    /// Energy policy.
    energy_policy: EnergyPolicy,
    /// Time constraint.
    time_constraint: TimeConstraint,
    /// Tolerance for backtracking.
    backtrack_tolerance: Level3,
    /// Revisit policy.
    revisit_policy: RevisitPolicy,
});
group!(/// Safety strategy: risk and obstacle handling.
SafetyStrategy {
    /// Obstacle clearance.
    obstacle_clearance: ObstacleClearance,
    /// Approach to unknown areas.
    unknown_area_approach: UnknownAreaApproach,
    /// Dead-end handling.
    dead_end_handling: DeadEndHandling,
    /// Escape-route awareness.
    escape_route_awareness: EscapeRouteAwareness,
});
group!(/// Task strategy: completion and information priorities.
TaskStrategy {
    /// Completion criteria.
    completion_criteria: CompletionCriteria,
    /// Information priority.
    information_priority: InformationPriority,
    /// Quality versus speed.
    quality_vs_speed: QualityVsSpeed,
});

/// An exploration strategy on the paper's four axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Strategy {
    /// Coverage pattern and traversal order.
    pub spatial: SpatialStrategy,
    /// Energy and time trade-offs.
    pub efficiency: EfficiencyStrategy,
    /// Risk and obstacle handling.
    pub safety: SafetyStrategy,
    /// Completion and information priorities.
    pub task: TaskStrategy,
}

impl Strategy {
    /// JSON schema of a strategy.
    pub fn schema() -> Value {
        json!({
            "type": "object",
            "properties": {
                "spatial": SpatialStrategy::schema(),
                "efficiency": EfficiencyStrategy::schema(),
                "safety": SafetyStrategy::schema(),
                "task": TaskStrategy::schema(),
            },
            "required": ["spatial", "efficiency", "safety", "task"],
            "additionalProperties": false
        })
    }

    /// The strategy as compact prompt lines, `axis: field=value, …` (stable, small).
    pub fn prompt_lines(&self) -> String {
        let v = serde_json::to_value(self).unwrap_or(Value::Null);
        let mut out = String::new();
        for axis in ["spatial", "efficiency", "safety", "task"] {
            if let Some(fields) = v.get(axis).and_then(Value::as_object) {
                let parts: Vec<String> = fields
                    .iter()
                    .map(|(k, x)| format!("{k}={}", x.as_str().unwrap_or("?")))
                    .collect();
                out.push_str(&format!("{axis}: {}\n", parts.join(", ")));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_list_every_paper_field_with_its_values() {
        let c = Characterisation::schema();
        let spatial = &c["properties"]["spatial"]["properties"];
        for f in ["openness", "complexity", "connectivity", "corridor_width"] {
            assert!(spatial[f]["enum"].as_array().unwrap().len() >= 3, "{f}");
        }
        assert_eq!(c["properties"]["obstacles"]["required"].as_array().unwrap().len(), 3);
        assert_eq!(c["properties"]["challenges"]["required"].as_array().unwrap().len(), 3);
        let s = Strategy::schema();
        for (axis, n) in [("spatial", 4), ("efficiency", 4), ("safety", 4), ("task", 3)] {
            assert_eq!(s["properties"][axis]["required"].as_array().unwrap().len(), n, "{axis}");
        }
        assert_eq!(
            s["properties"]["safety"]["properties"]["escape_route_awareness"]["enum"][2],
            "always_maintain"
        );
    }

    #[test]
    fn unknown_values_and_fields_are_refused() {
        let ok = r#"{"openness":"confined","complexity":"moderate","connectivity":"low","corridor_width":"narrow"}"#;
        assert!(serde_json::from_str::<Spatial>(ok).is_ok());
        let bad_value = ok.replace("confined", "cramped");
        assert!(serde_json::from_str::<Spatial>(&bad_value).is_err());
        let extra = ok.replace('}', r#","colour":"red"}"#);
        assert!(serde_json::from_str::<Spatial>(&extra).is_err());
        let missing = r#"{"openness":"confined"}"#;
        assert!(serde_json::from_str::<Spatial>(missing).is_err());
    }
}
