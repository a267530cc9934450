//! The planners the lab runs: every explorer of the robot's crate
//! ([`PlannerKind`]) and the known-map limit ([`Oracle`]), which only the simulator can
//! give the ground truth it plans on. `--planner` and `--planners` parse into
//! [`LabPlanner`]; clap lists the names in `--help` and refuses any other.

use crate::error::Result;
use crate::oracle::cost_to_go::Lookahead;
use crate::oracle::{Hold, Oracle};
use clap::ValueEnum;
use clap::builder::PossibleValue;
use fare_agent::config::AgentConfig;
use fare_agent::episode::Episode;
use fare_agent::planner::PlannerKind;
use fare_sim::World;
use std::fmt;
use std::path::Path;

/// A planner of a lab run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LabPlanner {
    /// One of the robot's explorers.
    Explorer(PlannerKind),
    /// No explorer: the known-map limit. Given the whole ground-truth map in advance, it
    /// drives a set cover of the observable area toured by path length; the simulator only
    /// (explore, bench).
    Oracle,
    /// No explorer either: at every decision the frontier viewpoint with the least path +
    /// the oracle's cost-to-go from there, read on the ground truth
    /// ([`crate::oracle::cost_to_go`]) — the ceiling of a goal choice learned from it. Slow
    /// (tens of ms a decision), so `bench` runs it only when named.
    OracleLookahead,
}

impl LabPlanner {
    /// All planners, in a fixed order (the order of tables and chart colours): the explorers,
    /// then the oracle.
    pub const ALL: [LabPlanner; 12] = [
        LabPlanner::Explorer(PlannerKind::Nearest),
        LabPlanner::Explorer(PlannerKind::Greedy),
        LabPlanner::Explorer(PlannerKind::ExploreLite),
        LabPlanner::Explorer(PlannerKind::Guided),
        LabPlanner::Explorer(PlannerKind::Tare),
        LabPlanner::Explorer(PlannerKind::Dsvp),
        LabPlanner::Explorer(PlannerKind::Rl),
        LabPlanner::Explorer(PlannerKind::Fare),
        LabPlanner::Explorer(PlannerKind::FareNopath),
        LabPlanner::Explorer(PlannerKind::FareNostrategy),
        LabPlanner::OracleLookahead,
        LabPlanner::Oracle,
    ];

    /// What `bench` runs when no planner is named: all but the slow
    /// [`LabPlanner::OracleLookahead`].
    pub fn default_set() -> Vec<LabPlanner> {
        Self::ALL.into_iter().filter(|&p| p != LabPlanner::OracleLookahead).collect()
    }

    /// Name on the command line and in metrics.
    pub fn name(self) -> &'static str {
        match self {
            LabPlanner::Explorer(k) => k.name(),
            LabPlanner::Oracle => "oracle",
            LabPlanner::OracleLookahead => "oracle-lookahead",
        }
    }

    /// The explorer, `None` for the oracle.
    pub fn explorer(self) -> Option<PlannerKind> {
        match self {
            LabPlanner::Explorer(k) => Some(k),
            LabPlanner::Oracle | LabPlanner::OracleLookahead => None,
        }
    }

    /// Whether this planner runs the policy (and so reads `--model`).
    pub fn uses_model(self) -> bool {
        self.explorer().is_some_and(PlannerKind::uses_model)
    }

    /// Whether its reasoner is told the environment's description
    /// ([`PlannerKind::uses_strategy`]; the oracle follows none).
    pub fn uses_strategy(self) -> bool {
        self.explorer().is_none_or(PlannerKind::uses_strategy)
    }

    /// A fresh episode of this planner on `world` under `cfg` (its planner parameters, sensor
    /// and episode rules); learned planners load `model` (or the shipped one). Only the
    /// oracle reads `world` beyond the simulator: the ground truth reaches no explorer.
    ///
    /// # Errors
    /// A model that cannot be loaded.
    pub fn episode(self, world: World, cfg: &AgentConfig, model: Option<&Path>) -> Result<Episode> {
        Ok(match self {
            LabPlanner::Explorer(k) => Episode::new(world, cfg, k.build_with(&cfg.planner, model)?),
            LabPlanner::Oracle => {
                let route = Oracle::plan(&world, cfg);
                Episode::new(world, cfg, Box::new(Hold)).driven_by(Box::new(route))
            }
            LabPlanner::OracleLookahead => {
                let planner = Lookahead::new(&world, cfg);
                Episode::new(world, cfg, Box::new(planner))
            }
        })
    }
}

impl From<PlannerKind> for LabPlanner {
    fn from(k: PlannerKind) -> Self {
        LabPlanner::Explorer(k)
    }
}

impl fmt::Display for LabPlanner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl ValueEnum for LabPlanner {
    fn value_variants<'a>() -> &'a [Self] {
        &Self::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_back_and_the_oracle_comes_last() {
        for p in LabPlanner::ALL {
            assert_eq!(LabPlanner::from_str(p.name(), false), Ok(p));
        }
        assert_eq!(LabPlanner::ALL.last(), Some(&LabPlanner::Oracle));
        assert!(LabPlanner::from_str("oracel", false).is_err());
        assert!(!LabPlanner::Explorer(PlannerKind::FareNostrategy).uses_strategy());
        assert!(LabPlanner::Oracle.uses_strategy() && !LabPlanner::Oracle.uses_model());
    }
}
