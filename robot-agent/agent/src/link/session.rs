//! The robot's Zenoh endpoints, polled from the (synchronous) decision loop.

use super::GuidanceSource;
use super::graph_msg::GraphSchedule;
use crate::communities::GlobalGraph;
use crate::decision::Agent;
use crate::error::{Error, Result};
use crate::guidance::{Guidance, Mode};
use fare_protocol::codec::{decode, encode};
use fare_protocol::error::error_line;
use fare_protocol::{
    EnvironmentMsg, GlobalPathMsg, GuidanceMode, Header, Point, StatusMsg, keys, now_ms,
};
use std::time::Duration;
use zenoh::Wait;
use zenoh::handlers::FifoChannelHandler;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Subscriber;
use zenoh::sample::{Sample, SampleKind};

/// Counters of the link.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Graphs published.
    pub graphs_sent: u64,
    /// Payloads on the path key that failed to decode (logged and dropped).
    pub bad_messages: u64,
}

/// One robot's link to the reasoner.
pub struct Link {
    session: zenoh::Session,
    robot: String,
    paths: Subscriber<FifoChannelHandler<Sample>>,
    alive: Subscriber<FifoChannelHandler<Sample>>,
    _token: LivelinessToken,
    schedule: GraphSchedule,
    description: Option<String>,
    env_seq: u64,
    /// Counters.
    pub stats: LinkStats,
}

impl std::fmt::Debug for Link {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Link").field("robot", &self.robot).field("stats", &self.stats).finish()
    }
}

fn link_err(action: &'static str) -> impl Fn(zenoh::Error) -> Error {
    move |source| Error::Zenoh { action, source }
}

impl Link {
    /// Declares the robot's subscribers and its liveliness token on `session`.
    pub fn open(session: zenoh::Session, robot: &str) -> Result<Self> {
        keys::check_robot_id(robot).map_err(Error::RobotId)?;
        let paths = session
            .declare_subscriber(keys::path(robot))
            .wait()
            .map_err(link_err("subscribing to paths"))?;
        let alive = session
            .liveliness()
            .declare_subscriber(keys::reasoner_alive(robot))
            .history(true)
            .wait()
            .map_err(link_err("watching the reasoner's liveliness"))?;
        let token = session
            .liveliness()
            .declare_token(keys::agent_alive(robot))
            .wait()
            .map_err(link_err("declaring liveliness"))?;
        Ok(Self {
            session,
            robot: robot.into(),
            paths,
            alive,
            _token: token,
            schedule: GraphSchedule::new(robot),
            description: None,
            env_seq: 0,
            stats: LinkStats::default(),
        })
    }

    /// Sets the environment description sent to the reasoner on `fare/<robot>/env`: now, and
    /// again every 10 decisions (a reasoner that starts or restarts later still gets it; it
    /// characterises each description once).
    ///
    /// # Errors
    /// [`Error::DescriptionTooLong`] when the description is too long for the message.
    pub fn set_description(&mut self, description: &str) -> Result<()> {
        let max = fare_protocol::validate::MAX_DESCRIPTION_BYTES;
        if description.len() > max {
            return Err(Error::DescriptionTooLong { bytes: description.len(), max });
        }
        self.description = Some(description.to_string());
        self.publish_description()
    }

    fn publish_description(&mut self) -> Result<()> {
        let Some(d) = &self.description else { return Ok(()) };
        self.env_seq += 1;
        let msg = EnvironmentMsg {
            header: Header::now(self.robot.clone(), self.env_seq),
            description: d.clone(),
        };
        let payload =
            encode(&msg).map_err(|source| Error::Encode { what: "description", source })?;
        self.session
            .put(keys::env(&self.robot), payload)
            .wait()
            .map_err(link_err("publishing the description"))
    }

    /// Hands what arrived since the last call to `guidance`: liveliness changes, then paths,
    /// which arrive at `now` on the robot's clock.
    pub fn poll(&mut self, guidance: &mut Guidance, now: Duration) {
        while let Ok(Some(s)) = self.alive.try_recv() {
            guidance.set_reasoner_alive(s.kind() == SampleKind::Put);
        }
        while let Ok(Some(s)) = self.paths.try_recv() {
            let bytes = s.payload().to_bytes();
            match decode::<GlobalPathMsg>(&bytes) {
                Ok(p) if p.header.robot_id == self.robot => guidance.offer_path(p, now),
                Ok(p) => {
                    self.stats.bad_messages += 1;
                    tracing::warn!(claimed = %p.header.robot_id, "path for another robot on our key, dropped");
                }
                Err(e) => {
                    self.stats.bad_messages += 1;
                    tracing::warn!(bytes = bytes.len(), "rejected path: {}", error_line(&e));
                }
            }
        }
    }

    /// Publishes the global graph when it was rebuilt, changed meaningfully, or every
    /// [`GraphSchedule::RESEND_EVERY`] decisions.
    pub fn publish_graph(
        &mut self,
        g: &GlobalGraph,
        refreshes: u32,
        decision: u64,
        guidance: &mut Guidance,
    ) -> Result<()> {
        let Some(msg) = self.schedule.due(g, refreshes, decision, now_ms()) else {
            return Ok(());
        };
        let payload = encode(&msg).map_err(|source| Error::Encode { what: "graph", source })?;
        self.session
            .put(keys::graph(&self.robot), payload)
            .wait()
            .map_err(link_err("publishing the graph"))?;
        self.stats.graphs_sent += 1;
        guidance.record_published(msg);
        Ok(())
    }
}

impl GuidanceSource for Link {
    /// Hands what arrived since the last call to the agent's guidance.
    fn before_decision(&mut self, agent: &mut Agent, now: Duration) {
        self.poll(&mut agent.guidance, now);
    }

    /// What the link does after a decision: publish the global graph when it changed and,
    /// every 10 decisions, the status. Failures are logged and survived: the robot keeps
    /// exploring on local guidance.
    fn after_decision(
        &mut self,
        agent: &mut Agent,
        coverage: Option<f64>,
        pose: fare_sim::Point2,
        _now: Duration,
    ) {
        let decision = agent.guidance.decision();
        let global = &agent.model.global;
        if let Some(g) = global.current()
            && let Err(e) = self.publish_graph(g, global.refreshes(), decision, &mut agent.guidance)
        {
            tracing::warn!(decision, "{}", error_line(&e));
        }
        if decision.is_multiple_of(10)
            && let Err(e) = self.publish_status(&agent.guidance, coverage, pose)
        {
            tracing::warn!(decision, "{}", error_line(&e));
        }
        if decision.is_multiple_of(10)
            && let Err(e) = self.publish_description()
        {
            tracing::warn!(decision, "{}", error_line(&e));
        }
    }
}

impl Link {
    /// Publishes telemetry on `fare/<robot>/status`.
    pub fn publish_status(
        &mut self,
        guidance: &Guidance,
        coverage: Option<f64>,
        pose: fare_sim::Point2,
    ) -> Result<()> {
        let c = guidance.counters;
        let msg = StatusMsg {
            header: Header::now(self.robot.clone(), guidance.decision()),
            mode: if guidance.mode() == Mode::Guided {
                GuidanceMode::Guided
            } else {
                GuidanceMode::Fallback
            },
            decisions: guidance.decision(),
            guided_steps: c.guided_steps,
            fallback_steps: c.fallback_steps,
            mode_switches: c.mode_switches,
            paths_received: c.paths_received,
            coverage,
            pose: Point { x: pose.x, y: pose.y },
        };
        let payload = encode(&msg).map_err(|source| Error::Encode { what: "status", source })?;
        self.session
            .put(keys::status(&self.robot), payload)
            .wait()
            .map_err(link_err("publishing status"))
    }
}
