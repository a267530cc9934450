//! Step 7 of a decision: choosing the next waypoint. Every planner sits behind [`Planner`] and
//! is driven identically by every command (explore, graph, bench).
//!
//! A planner sees a [`PlanView`] of the current world model (steered by guidance) and returns
//! the neighbouring node to move to next (and the goal it is heading for). Planners replan at
//! every decision. Frontier goals come from [`guidance::guideposts`](crate::guidance::guideposts),
//! so the baselines and the policy share one definition of "the best frontier".
//!
//! - [`nearest`]: go to the nearest frontier node (Yamauchi 1997);
//! - [`greedy`]: go to the node with the best utility per metre of path;
//! - [`explore_lite`]: explore_lite's frontier rule with its shipped parameters (the
//!   explorer most ROS users run): the cheapest frontier by distance and size, goals that
//!   make no progress blacklisted;
//! - [`guided`]: follow the reasoner's global path, fall back to `greedy`;
//! - [`tare`]: a TARE-like hierarchy (Cao et al. 2021): a set cover of the local frontier by
//!   viewpoints, toured by path length inside a horizon, and a global tour of coarse
//!   unexplored cells beyond it;
//! - [`dsvp`]: a DSVP-like dual stage (Zhu et al. 2021): a seeded rapidly-exploring random
//!   tree, kept between plans, in a local horizon picks the goal with the best gain per metre
//!   of driven path; when local gain is exhausted, the robot relocates to the frontier near
//!   the most recent place it stood that has some;
//! - [`rl`]: the attention policy (`rl` on local guidance only, `fare` steered by the
//!   reasoner's global path; the ablations `fare-nopath` and `fare-nostrategy`).
//!
//! The benchmark's known-map limit (`oracle`) is no explorer and not here: it is handed the
//! ground truth, so it lives in the lab (`fare-robot-agent`), out of the robot's reach.
//!
//! Helpers shared by planners: [`tour`] (open travelling-salesman tours, the one solver the
//! reasoner uses too: [`fare_reasoner::tour`]) and [`visibility`]
//! (which frontier points a position sees).

pub mod dsvp;
pub mod explore_lite;
pub mod greedy;
pub mod guided;
pub mod loop_guard;
pub mod nearest;
pub mod rl;
pub mod tare;
pub use fare_reasoner::tour;
pub mod visibility;

use crate::error::{Error, Result};
use crate::graph::NodeId;
use crate::guidance::Follow;
use crate::policy::Policy;
use crate::world_model::PlanView;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

/// A planner's answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Choice {
    /// The neighbour of the robot's node to move to now.
    pub waypoint: NodeId,
    /// Where the planner is heading.
    pub goal: NodeId,
}

/// A way of picking the next waypoint.
pub trait Planner: Send {
    /// The planner's name as used on the command line and in metrics.
    fn name(&self) -> &'static str;

    /// The next waypoint, or `None` when nothing worth visiting is reachable.
    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice>;

    /// Whether the planner uses the reasoner's path (then bench and training run it with a
    /// reasoner, and `explore` defaults to one).
    fn follows_reasoner(&self) -> bool {
        false
    }

    /// A boxed copy (planners may keep state between decisions).
    fn clone_box(&self) -> Box<dyn Planner>;
}

impl Clone for Box<dyn Planner> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

impl fmt::Debug for dyn Planner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Planner({})", self.name())
    }
}

/// The explorers: every planner a robot can run (`--planner`; the lab adds the oracle).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlannerKind {
    /// The nearest frontier by path length (Yamauchi 1997; `nearest::NearestFrontier`).
    Nearest,
    /// The best utility per metre of path (`greedy::GreedyUtility`).
    Greedy,
    /// explore_lite's frontier rule and defaults (`explore_lite::ExploreLite`).
    ExploreLite,
    /// The frontier choice weighted by the reasoner's strategy and target
    /// (`guided::GuidedPlanner`).
    Guided,
    /// TARE-like: set cover and tours, local and global (`tare::TareLike`).
    Tare,
    /// DSVP-like: a random tree locally, relocation globally (`dsvp::DsvpLike`).
    Dsvp,
    /// The attention policy on local frontier guidance (`rl::RlPlanner`).
    Rl,
    /// The attention policy steered by the reasoner's path and strategy (`rl::RlPlanner`).
    Fare,
    /// Ablation: `fare` on the strategy's guidepost weights without the path's target.
    FareNopath,
    /// Ablation: `fare` on the path of a reasoner not told the environment (default weights).
    FareNostrategy,
}

/// Parameters of the planners that have any (`[planner.*]` in the planner TOML).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerParams {
    /// `[planner.tare]`.
    pub tare: tare::TareParams,
    /// `[planner.dsvp]`.
    pub dsvp: dsvp::DsvpParams,
}

impl PlannerKind {
    /// All planners, in a fixed order (the order of tables and chart colours).
    pub const ALL: [PlannerKind; 10] = [
        PlannerKind::Nearest,
        PlannerKind::Greedy,
        PlannerKind::ExploreLite,
        PlannerKind::Guided,
        PlannerKind::Tare,
        PlannerKind::Dsvp,
        PlannerKind::Rl,
        PlannerKind::Fare,
        PlannerKind::FareNopath,
        PlannerKind::FareNostrategy,
    ];

    /// Name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Nearest => "nearest",
            PlannerKind::Greedy => "greedy",
            PlannerKind::ExploreLite => "explore-lite",
            PlannerKind::Guided => "guided",
            PlannerKind::Tare => "tare",
            PlannerKind::Dsvp => "dsvp",
            PlannerKind::Rl => "rl",
            PlannerKind::Fare => "fare",
            PlannerKind::FareNopath => "fare-nopath",
            PlannerKind::FareNostrategy => "fare-nostrategy",
        }
    }

    /// Whether the reasoner this planner follows is told the environment's description (and
    /// so runs the description's strategy); `false` only for the `fare-nostrategy` ablation.
    pub fn uses_strategy(self) -> bool {
        self != PlannerKind::FareNostrategy
    }

    /// Whether this planner runs the policy (and so reads `--model`).
    pub fn uses_model(self) -> bool {
        matches!(
            self,
            PlannerKind::Rl
                | PlannerKind::Fare
                | PlannerKind::FareNopath
                | PlannerKind::FareNostrategy
        )
    }

    /// A fresh planner of this kind with the built-in parameters ([`PlannerParams::default`],
    /// the values of the embedded planner TOMLs); learned planners get the shipped model.
    pub fn build(self) -> Result<Box<dyn Planner>> {
        self.build_with(&PlannerParams::default(), None)
    }

    /// A fresh planner of this kind with the given parameters (from the planner TOML);
    /// learned planners load `model` (or the shipped one).
    ///
    /// # Errors
    /// A model that cannot be loaded.
    pub fn build_with(
        self,
        params: &PlannerParams,
        model: Option<&Path>,
    ) -> Result<Box<dyn Planner>> {
        let policy = || match model {
            Some(p) => Policy::from_file(p),
            None => Policy::shipped(),
        };
        Ok(match self {
            PlannerKind::Nearest => Box::new(nearest::NearestFrontier),
            PlannerKind::Greedy => Box::new(greedy::GreedyUtility),
            PlannerKind::ExploreLite => Box::new(explore_lite::ExploreLite::default()),
            PlannerKind::Guided => Box::new(guided::GuidedPlanner::default()),
            PlannerKind::Tare => Box::new(tare::TareLike::new(params.tare)),
            PlannerKind::Dsvp => Box::new(dsvp::DsvpLike::new(params.dsvp)),
            PlannerKind::Rl => Box::new(rl::RlPlanner::new(policy()?, Follow::Local)),
            PlannerKind::Fare => Box::new(rl::RlPlanner::new(policy()?, Follow::Path)),
            PlannerKind::FareNopath => Box::new(rl::RlPlanner::new(policy()?, Follow::Weights)),
            PlannerKind::FareNostrategy => {
                Box::new(rl::RlPlanner::new(policy()?, Follow::Path).without_strategy())
            }
        })
    }
}

impl FromStr for PlannerKind {
    type Err = Error;

    /// A planner by its command-line name ([`PlannerKind::name`]).
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| Error::UnknownName {
            what: "planner",
            name: s.into(),
            known: Self::ALL.iter().map(|k| k.name()).collect::<Vec<_>>().join(", "),
        })
    }
}

impl fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The choice for heading to `goal` along the shortest path.
pub(crate) fn towards(view: &PlanView<'_>, goal: NodeId) -> Option<Choice> {
    view.first_hop(goal).map(|waypoint| Choice { waypoint, goal })
}

/// The choice for staying on course to `goal`, a goal chosen earlier, while it is still worth
/// it: not yet reached, utility left, reachable. Planners that commit to a goal until then
/// (TARE-like, DSVP-like) use it, so near-equal plans cannot alternate edge by edge.
pub(crate) fn keep_goal(view: &PlanView<'_>, goal: Option<NodeId>) -> Option<Choice> {
    let g = goal.filter(|&g| g != view.robot && view.utility.value(g) > 0)?;
    towards(view, g)
}
