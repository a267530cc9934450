//! The reasoner service loop: graphs in on `fare/*/graph`, environment descriptions in on
//! `fare/*/env`, paths out on `fare/<robot>/path`, telemetry out on
//! `fare/<robot>/status/reasoner`.
//!
//! One service serves many robots: it keeps a [`Memory`], a strategy and [`Telemetry`] per
//! robot id (taken from the key) and declares the liveliness token
//! `fare/<robot>/alive/reasoner` for every robot it serves. A payload that does not decode,
//! or whose robot id disagrees with its key, is logged, counted and dropped.
//!
//! The robots served are a bounded [`Fleet`]: at most [`ServiceConfig::max_robots`] at once
//! (one more is refused, logged and counted). A robot's liveliness token
//! `fare/<robot>/alive/agent` is watched (with history, so robots alive before the service
//! started are known). When it goes — the robot left, or a router restart hid every token for
//! a few seconds — the robot's state is kept for a grace period of
//! [`ServiceConfig::robot_idle`]: a robot heard from again within it (its token back, a graph,
//! a description) keeps its episode memory, the visited nodes and last paths the LLM prompt
//! carries. A robot without a token (gone past its grace, or one that never declared one) is
//! forgotten after `robot_idle` without a message; a robot whose graph numbering starts again
//! (a restarted agent) starts a new episode. Forgetting a robot undeclares its reasoner token,
//! cancels its LLM request (an answer that still arrives is dropped) and folds its telemetry
//! into the service's; a robot that comes back later starts afresh (its agent re-sends its
//! description every 10 decisions). All robots share one [`LlmClient`], so `max_concurrent`
//! bounds LLM requests over all of them.
//!
//! One robot cannot stop the service for the others: a Zenoh operation that fails for one
//! robot (declaring its token, publishing its path) is logged, counted
//! ([`ServiceStats::robot_errors`], `fare_reasoner_robot_errors_total`) and drops that
//! robot's state; its next graph starts it afresh. Only what concerns every robot — declaring
//! the subscribers at the start — ends [`serve`] with an error.
//!
//! While it runs, the loop reports to a [`Monitor`]: its [`Metrics`] (for `/metrics`) and its
//! [`Health`] (for `/healthz` and systemd's watchdog), marked at every turn of the loop.
//!
//! Every graph is answered at once by the heuristic reasoner (weighted by the robot's
//! strategy). With an LLM configured, a graph also starts an LLM request for that robot in a
//! spawned task when none is pending, so the Zenoh loop never waits on the LLM: the robot
//! keeps getting heuristic paths meanwhile. Each graph is asked about at most once, and
//! server-side failures (timeouts, HTTP errors) back off from 1 s up to 30 s. A valid LLM answer is checked again against the
//! robot's newest graph before it is published (source [`PathSource::Llm`]); a failed one
//! (after its retry) is replaced by the heuristic's answer on the newest graph (source
//! [`PathSource::RuleFallback`]). No path is published before
//! [`check_path_against_graph`](fare_protocol::check_path_against_graph) accepts it.
//!
//! A description is characterised once and cached for every robot that sends it: at once by
//! the rule table, then — with an LLM — by the LLM's answer when it comes.

use crate::error::{Error, Result};
use crate::fleet::{Fleet, Room};
use crate::health::Health;
use crate::heuristic::{DEFAULT_STRATEGY, HeuristicWeights, Memory, plan, shortest_paths};
use crate::llm::answer::check_path;
use crate::llm::{LlmClient, LlmConfig, PathAnswer, ask_path, generate};
use crate::metrics::{DropReason, Metrics, Rejection};
use crate::reply::{Signature, path_msg};
use crate::strategy::weights::weights_for;
use crate::strategy::{GeneratedStrategy, Origin, StrategyCache};
use crate::telemetry::{AnswerLatency, Telemetry};
use fare_protocol::codec::{Message, decode, encode};
use fare_protocol::error::error_line;
use fare_protocol::{
    EnvironmentMsg, GlobalGraphMsg, GlobalPathMsg, Header, PathSource, keys, now_ms,
};
use std::collections::{HashMap, HashSet};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, watch};
use zenoh::liveliness::LivelinessToken;
use zenoh::sample::SampleKind;

/// How the service answers.
#[derive(Debug, Clone, PartialEq)]
pub struct ServiceConfig {
    /// Name of the strategy, echoed in every path while no description has been received.
    pub strategy: String,
    /// Weights of the heuristic reasoner while no description has been received (a
    /// description's strategy sets its own, see [`crate::strategy::weights`]).
    pub weights: HeuristicWeights,
    /// The LLM endpoint; `None` = heuristic only.
    pub llm: Option<LlmConfig>,
    /// How often each robot's [`ReasonerStatusMsg`](fare_protocol::ReasonerStatusMsg) is
    /// published (and logged) while it changes.
    pub status_period: Duration,
    /// Most robots served at once; a new robot beyond them is refused (logged, counted in
    /// [`ServiceStats::robots_refused`]) unless it has a live token and a token-less robot
    /// can make room.
    pub max_robots: usize,
    /// A robot without a liveliness token is forgotten after this long without a graph or
    /// description; a robot whose token went is kept this long (the grace period) in case it
    /// comes back.
    pub robot_idle: Duration,
    /// Fault injection, for tests only: publishing a path to this robot fails as a Zenoh error
    /// would (`None` in any real deployment; the binary's hidden `--inject-publish-fault`).
    pub fault_robot: Option<String>,
}

impl Default for ServiceConfig {
    fn default() -> Self {
        Self {
            strategy: DEFAULT_STRATEGY.into(),
            weights: HeuristicWeights::default(),
            llm: None,
            status_period: Duration::from_secs(2),
            max_robots: 64,
            robot_idle: Duration::from_secs(30),
            fault_robot: None,
        }
    }
}

/// Counters of a service run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ServiceStats {
    /// Graphs decoded and answered or found without an unexplored node.
    pub graphs: u64,
    /// Paths published.
    pub paths: u64,
    /// Payloads rejected (malformed, oversized, wrong version, key/id mismatch).
    pub rejected: u64,
    /// Robots served (a robot that left and came back counts again).
    pub robots: u64,
    /// Robots forgotten: gone past their grace period, idle without a token, evicted for a
    /// token holder, or after an error serving them.
    pub robots_dropped: u64,
    /// Robots heard from again within the grace period after their token went (their state
    /// kept).
    pub robots_resumed: u64,
    /// Zenoh operations that failed for one robot (each dropped that robot's state).
    pub robot_errors: u64,
    /// New robots refused because [`ServiceConfig::max_robots`] were served (one count per
    /// refused graph or description).
    pub robots_refused: u64,
    /// Most robots served at once.
    pub robots_peak: u64,
    /// LLM answers that came back for a robot forgotten meanwhile, dropped.
    pub answers_dropped: u64,
    /// Time from a graph's arrival to the heuristic path's publication.
    pub heuristic_latency: AnswerLatency,
    /// Environment descriptions received and characterised (repeats not counted).
    pub descriptions: u64,
    /// New descriptions answered by the rule table without caching, the cache being full.
    pub descriptions_uncached: u64,
    /// LLM telemetry summed over robots.
    pub llm: Telemetry,
}

/// A valid LLM path from an older graph, carried over to `latest`: the same nodes if they
/// are still a valid path from the robot's node, else the shortest path to the same target;
/// `None` when the target is gone or explored.
pub fn carry_over(
    nodes: &[u32],
    answered: &GlobalGraphMsg,
    latest: &GlobalGraphMsg,
) -> Option<Vec<u32>> {
    if answered.header.seq == latest.header.seq {
        return Some(nodes.to_vec());
    }
    let ids: Vec<i64> = nodes.iter().map(|&n| i64::from(n)).collect();
    if let Ok(p) = check_path(&ids, latest, false) {
        return Some(p.nodes);
    }
    let target = *nodes.last()?;
    latest.nodes.iter().find(|n| n.id == target && !n.explored)?;
    let tree = shortest_paths(latest, latest.robot_node);
    tree.get(&target)?;
    let mut path = vec![target];
    let mut cur = target;
    while cur != latest.robot_node {
        cur = tree[&cur].1;
        path.push(cur);
    }
    path.reverse();
    Some(path)
}

struct RobotState {
    /// Which arrival of this robot the state belongs to (answers of an older one are dropped).
    epoch: u64,
    memory: Memory,
    seq: u64,
    token: LivelinessToken,
    latest: Option<GlobalGraphMsg>,
    pending: bool,
    /// The pending LLM request, aborted when the robot is forgotten.
    ask: Option<tokio::task::AbortHandle>,
    last_ask: Option<Instant>,
    /// `header.seq` of the graph last sent to the LLM: each graph is asked about once.
    asked_seq: Option<u64>,
    /// No LLM request before this (after server-side failures: timeouts, HTTP, transport).
    backoff_until: Option<Instant>,
    /// Server-side failures in a row.
    failures: u32,
    description: Option<String>,
    strategy: Option<Arc<GeneratedStrategy>>,
    weights: HeuristicWeights,
    strategy_name: String,
    telemetry: Telemetry,
    status_seq: u64,
    status_dirty: bool,
    /// When its liveliness token went, while it has not been heard from since.
    away_since: Option<Instant>,
}

impl RobotState {
    fn apply(&mut self, g: Arc<GeneratedStrategy>) {
        self.weights = weights_for(&g.strategy);
        self.strategy_name = g.name();
        tracing::info!(robot = %self.latest.as_ref().map_or("?", |l| l.header.robot_id.as_str()),
            strategy = %self.strategy_name, weights = ?self.weights, "strategy in force");
        self.strategy = Some(g);
        self.status_dirty = true;
    }
}

/// What spawned LLM tasks send back to the loop.
enum Event {
    Path { robot: String, epoch: u64, graph: GlobalGraphMsg, answer: PathAnswer, took: Duration },
    Strategy { generated: GeneratedStrategy, calls: u64, errors: Vec<crate::error::LlmError> },
}

struct Service {
    session: zenoh::Session,
    cfg: ServiceConfig,
    client: Option<LlmClient>,
    robots: Fleet<RobotState>,
    cache: StrategyCache,
    generating: HashSet<String>,
    /// Descriptions of robots not served yet (no graph so far), robot → (description, when);
    /// at most `max_robots`, forgotten after `robot_idle`.
    early: HashMap<String, (String, Instant)>,
    stats: ServiceStats,
    events: mpsc::UnboundedSender<Event>,
    next_epoch: u64,
    metrics: Arc<Metrics>,
}

/// Where a running service reports: its metrics and its health (shared with the HTTP
/// listener and the systemd notifier).
#[derive(Debug, Clone, Default)]
pub struct Monitor {
    /// Counters, gauges and histograms for `/metrics`.
    pub metrics: Arc<Metrics>,
    /// Whether the loop serves, for `/healthz` and the watchdog.
    pub health: Arc<Health>,
}

/// Serves until `shutdown` turns true (or its sender is dropped), reporting to a monitor of
/// its own; see [`serve_with`].
///
/// # Errors
/// As [`serve_with`].
pub async fn serve(
    session: zenoh::Session,
    cfg: ServiceConfig,
    shutdown: watch::Receiver<bool>,
) -> Result<ServiceStats> {
    serve_with(session, cfg, shutdown, Monitor::default()).await
}

/// Serves until `shutdown` turns true (or its sender is dropped) or the Zenoh session closes,
/// updating `monitor` as it goes; its health is stopped when this returns.
///
/// # Errors
/// [`Error::Zenoh`] declaring the subscribers; an LLM configuration that does not make a
/// client ([`LlmClient::new`]). Failures serving one robot are not errors (see the module
/// docs).
pub async fn serve_with(
    session: zenoh::Session,
    cfg: ServiceConfig,
    shutdown: watch::Receiver<bool>,
    monitor: Monitor,
) -> Result<ServiceStats> {
    let health = monitor.health.clone();
    let out = serve_loop(session, cfg, shutdown, monitor).await;
    if let Err(e) = &out {
        health.stopped(format!("failed: {e}"));
    }
    out
}

async fn serve_loop(
    session: zenoh::Session,
    cfg: ServiceConfig,
    mut shutdown: watch::Receiver<bool>,
    monitor: Monitor,
) -> Result<ServiceStats> {
    let client = cfg.llm.clone().map(LlmClient::new).transpose()?;
    let zenoh = |action| move |source| Error::Zenoh { action, source };
    let graphs = session
        .declare_subscriber(keys::ALL_GRAPHS)
        .await
        .map_err(zenoh("subscribing to graphs"))?;
    let envs = session
        .declare_subscriber(keys::ALL_ENVS)
        .await
        .map_err(zenoh("subscribing to descriptions"))?;
    let agents = session
        .liveliness()
        .declare_subscriber(keys::ALL_AGENTS_ALIVE)
        .history(true)
        .await
        .map_err(zenoh("watching robots' liveliness"))?;
    if *shutdown.borrow() {
        monitor.health.stopped("shut down");
        return Ok(ServiceStats::default());
    }
    monitor.health.serving(session.clone());
    let (tx, mut rx) = mpsc::unbounded_channel();
    let mut svc = Service {
        session,
        robots: Fleet::new(cfg.max_robots, cfg.robot_idle),
        cfg,
        client,
        cache: StrategyCache::default(),
        generating: HashSet::new(),
        early: HashMap::new(),
        stats: ServiceStats::default(),
        events: tx,
        next_epoch: 0,
        metrics: monitor.metrics.clone(),
    };
    let mut status_tick =
        tokio::time::interval(svc.cfg.status_period.max(Duration::from_millis(50)));
    let mut sweep_tick = tokio::time::interval(
        (svc.cfg.robot_idle / 4).clamp(Duration::from_millis(50), Duration::from_secs(5)),
    );
    match &svc.client {
        Some(c) => {
            tracing::info!(key = keys::ALL_GRAPHS, llm = %c.endpoint(), model = %c.config().model, dialect = ?c.config().dialect, "reasoner serving")
        }
        None => tracing::info!(key = keys::ALL_GRAPHS, "reasoner serving"),
    }
    // The loop turns at least this often with no robot, so a stalled one shows in its health.
    let mut heartbeat = tokio::time::interval(Duration::from_secs(1));
    let closed = "the Zenoh session closed";
    let why = loop {
        tokio::select! {
            s = graphs.recv_async() => match s {
                Ok(s) => svc.on_graph(&s).await,
                Err(_) => break closed,
            },
            s = envs.recv_async() => match s {
                Ok(s) => svc.on_env(&s),
                Err(_) => break closed,
            },
            s = agents.recv_async() => match s {
                Ok(s) => svc.on_agent_liveliness(&s).await,
                Err(_) => break closed,
            },
            Some(e) = rx.recv() => svc.on_event(e).await,
            _ = status_tick.tick() => svc.publish_statuses().await,
            _ = sweep_tick.tick() => svc.sweep().await,
            _ = heartbeat.tick() => {}
            _ = shutdown.changed() => break "shut down",
        }
        if *shutdown.borrow() {
            break "shut down";
        }
        monitor.health.turned(svc.robots.len());
    };
    monitor.health.stopped(why);
    if why == closed {
        tracing::warn!("the Zenoh session closed: the reasoner stops serving");
    }
    svc.publish_statuses().await;
    for r in svc.robots.values() {
        svc.stats.llm.merge(&r.telemetry);
        if let Some(a) = &r.ask {
            a.abort();
        }
    }
    tracing::info!(stats = ?svc.stats, "reasoner stopped");
    Ok(svc.stats)
}

impl Service {
    /// The robot of a sample's key and its decoded message; `None` (counted, logged) when the
    /// key has no robot id, the payload does not decode, or its robot id is not the key's.
    fn decode_sample<M: Message>(&mut self, sample: &zenoh::sample::Sample) -> Option<(String, M)> {
        let key = sample.key_expr().as_str();
        let Some(robot) = keys::robot_of(key).map(str::to_string) else {
            self.stats.rejected += 1;
            self.metrics.payload_rejected(M::KIND, Rejection::NoRobotId);
            tracing::warn!(%key, "{} on a key without a robot id, dropped", M::KIND);
            return None;
        };
        let bytes = sample.payload().to_bytes();
        let msg: M = match decode(&bytes) {
            Ok(m) => m,
            Err(e) => {
                self.stats.rejected += 1;
                self.metrics.payload_rejected(M::KIND, Rejection::Undecodable(&e));
                tracing::warn!(%robot, bytes = bytes.len(), "rejected {}: {}", M::KIND, error_line(&e));
                return None;
            }
        };
        if msg.header().robot_id != robot {
            self.stats.rejected += 1;
            self.metrics.payload_rejected(M::KIND, Rejection::IdMismatch);
            tracing::warn!(%robot, claimed = %msg.header().robot_id, "{}'s robot id does not match its key, dropped", M::KIND);
            return None;
        }
        Some((robot, msg))
    }

    async fn on_graph(&mut self, sample: &zenoh::sample::Sample) {
        let arrived = Instant::now();
        let Some((robot, graph)) = self.decode_sample::<GlobalGraphMsg>(sample) else { return };
        self.stats.graphs += 1;
        self.metrics.graph_received();
        if let Err(e) = self.answer_graph(&robot, graph, arrived).await {
            self.robot_failed(&robot, e).await;
        }
    }

    /// Serves `robot`'s new `graph` (a new robot first gets its state and reasoner token).
    async fn answer_graph(
        &mut self,
        robot: &str,
        graph: GlobalGraphMsg,
        arrived: Instant,
    ) -> Result<()> {
        if !self.robots.contains(robot) {
            if !self.make_room(robot).await {
                return Ok(());
            }
            let token = self
                .session
                .liveliness()
                .declare_token(keys::reasoner_alive(robot))
                .await
                .map_err(|source| Error::Zenoh { action: "declaring liveliness", source })?;
            self.next_epoch += 1;
            self.robots.insert(
                robot.to_string(),
                RobotState {
                    epoch: self.next_epoch,
                    memory: Memory::default(),
                    seq: 0,
                    token,
                    latest: None,
                    pending: false,
                    ask: None,
                    last_ask: None,
                    asked_seq: None,
                    backoff_until: None,
                    failures: 0,
                    description: None,
                    strategy: None,
                    weights: self.cfg.weights,
                    strategy_name: self.cfg.strategy.clone(),
                    telemetry: Telemetry::default(),
                    status_seq: 0,
                    status_dirty: true,
                    away_since: None,
                },
                arrived,
            );
            self.stats.robots += 1;
            self.stats.robots_peak = self.stats.robots_peak.max(self.robots.len() as u64);
            self.metrics.robot_served();
            self.metrics.set_robots(self.robots.len());
            tracing::info!(%robot, tracked = self.robots.len(), token = self.robots.has_token(robot), "serving a new robot");
        }
        self.robots.touch(robot, arrived);
        self.came_back(robot);
        let early = self.early.remove(robot).and_then(|(d, _)| Some((self.cache.get(&d)?, d)));
        let Some(state) = self.robots.get_mut(robot) else { return Ok(()) };
        if let Some(last) = &state.latest
            && graph.header.seq < last.header.seq
        {
            // Graphs are numbered from 1 by each agent process: this one was restarted.
            tracing::info!(%robot, seq = graph.header.seq, last_seq = last.header.seq,
                "graph numbering started again (a restarted agent): a new episode, memory reset");
            state.memory = Memory::default();
            state.asked_seq = None;
        }
        state.latest = Some(graph);
        if let Some((g, d)) = early {
            state.description = Some(d);
            state.apply(g);
        }
        if self.publish_heuristic(robot, PathSource::Heuristic).await? {
            let took = arrived.elapsed();
            self.stats.heuristic_latency.record(took);
            self.metrics.heuristic_answered(took);
        }
        self.maybe_ask(robot);
        Ok(())
    }

    /// Serving `robot` failed with `e`: logged (the first ten, then every hundredth),
    /// counted, and its state dropped; the other robots are served on.
    async fn robot_failed(&mut self, robot: &str, e: Error) {
        let action = match &e {
            Error::Zenoh { action: "declaring liveliness", .. } => "declare_token",
            Error::Zenoh { action: "publishing a path", .. } => "publish_path",
            _ => "other",
        };
        self.stats.robot_errors += 1;
        self.metrics.robot_error(action);
        let n = self.stats.robot_errors;
        if n <= 10 || n.is_multiple_of(100) {
            tracing::warn!(%robot, errors = n, "serving one robot failed, its state is dropped (the others are served on): {}", error_line(&e));
        }
        self.forget(robot, DropReason::Error, "serving it failed").await;
    }

    /// `robot` was heard from: if its token had gone, it is back within its grace period and
    /// keeps its state (logged with its visited nodes, counted).
    fn came_back(&mut self, robot: &str) {
        let Some(state) = self.robots.get_mut(robot) else { return };
        let Some(since) = state.away_since.take() else { return };
        self.stats.robots_resumed += 1;
        self.metrics.robot_resumed();
        tracing::info!(%robot, away_s = format!("{:.1}", since.elapsed().as_secs_f64()),
            visited = ?state.memory.visited, paths = state.memory.recent_paths.len(),
            "robot back within its grace period: episode memory kept");
    }

    /// Whether a new `robot` may be served: room, or room made by forgetting a token-less
    /// robot for a token holder; else it is refused (counted, logged for the first refusal
    /// and every 100th).
    async fn make_room(&mut self, robot: &str) -> bool {
        match self.robots.room_for(robot) {
            Room::Free => true,
            Room::Evict(old) => {
                self.forget(
                    &old,
                    DropReason::Evicted,
                    "evicted for a robot with a liveliness token",
                )
                .await;
                true
            }
            Room::Full => {
                self.stats.robots_refused += 1;
                self.metrics.robot_refused();
                if self.stats.robots_refused % 100 == 1 {
                    tracing::warn!(%robot, max_robots = self.cfg.max_robots, refused = self.stats.robots_refused,
                        "serving the most robots allowed (max_robots): a new robot's messages are dropped");
                }
                false
            }
        }
    }

    /// Forgets `robot`: undeclares its reasoner token, cancels its LLM request, keeps its
    /// telemetry in the service's.
    async fn forget(&mut self, robot: &str, reason: DropReason, why: &str) {
        self.early.remove(robot);
        let Some(state) = self.robots.remove(robot) else { return };
        if let Some(a) = &state.ask {
            a.abort();
        }
        self.stats.llm.merge(&state.telemetry);
        self.stats.robots_dropped += 1;
        self.metrics.robot_dropped(reason);
        self.metrics.set_robots(self.robots.len());
        if let Err(e) = state.token.undeclare().await {
            tracing::warn!(%robot, "could not undeclare the reasoner's liveliness token: {e}");
        }
        tracing::info!(%robot, tracked = self.robots.len(), "robot state dropped: {why}");
    }

    /// A robot's agent token `fare/<robot>/alive/agent` came or went.
    async fn on_agent_liveliness(&mut self, sample: &zenoh::sample::Sample) {
        let key = sample.key_expr().as_str();
        let Some(robot) = keys::robot_of(key).map(str::to_string) else {
            tracing::warn!(%key, "liveliness token without a robot id, ignored");
            return;
        };
        match sample.kind() {
            SampleKind::Put => {
                if !self.robots.token_declared(&robot) {
                    tracing::warn!(%robot, "too many liveliness tokens remembered: this one is ignored");
                }
                self.came_back(&robot);
            }
            SampleKind::Delete => {
                let now = Instant::now();
                if !self.robots.token_undeclared(&robot, now) {
                    return;
                }
                let grace_s = self.cfg.robot_idle.as_secs_f64();
                if let Some(state) = self.robots.get_mut(&robot) {
                    state.away_since = Some(now);
                    tracing::info!(%robot, grace_s, visited = ?state.memory.visited,
                        "liveliness token went: state kept for the grace period in case it comes back");
                }
            }
        }
    }

    /// Forgets robots without a token (gone past their grace period, or never declared one)
    /// and early descriptions idle longer than `robot_idle`.
    async fn sweep(&mut self) {
        let now = Instant::now();
        for robot in self.robots.idle(now) {
            let away = self.robots.get_mut(&robot).is_some_and(|s| s.away_since.is_some());
            if away {
                self.forget(
                    &robot,
                    DropReason::TokenGone,
                    "its liveliness token went and it did not come back within the grace period",
                )
                .await;
            } else {
                self.forget(&robot, DropReason::Idle, "idle without a liveliness token").await;
            }
        }
        let idle = self.cfg.robot_idle;
        self.early.retain(|_, (_, t)| now.duration_since(*t) <= idle);
    }

    /// Starts an LLM request for `robot` on its newest graph unless one is pending, that
    /// graph was asked about already, the minimum interval has not passed, or the endpoint is
    /// backing off after failures.
    fn maybe_ask(&mut self, robot: &str) {
        let Some(client) = self.client.clone() else { return };
        let Some(state) = self.robots.get_mut(robot) else { return };
        let Some(graph) = state.latest.clone() else { return };
        let now = Instant::now();
        let due = state.last_ask.is_none_or(|t| t.elapsed() >= client.config().min_interval)
            && state.backoff_until.is_none_or(|t| now >= t)
            && state.asked_seq != Some(graph.header.seq);
        if state.pending || !due || !graph.nodes.iter().any(|n| !n.explored) {
            return;
        }
        state.pending = true;
        state.last_ask = Some(now);
        state.asked_seq = Some(graph.header.seq);
        let memory = state.memory.clone();
        let strategy = state.strategy.as_ref().map(|g| g.strategy);
        let tx = self.events.clone();
        let (robot, epoch) = (robot.to_string(), state.epoch);
        let task = tokio::spawn(async move {
            let t0 = Instant::now();
            let answer = ask_path(&client, &graph, &memory, strategy.as_ref()).await;
            let took = t0.elapsed();
            let _ = tx.send(Event::Path { robot, epoch, graph, answer, took });
        });
        state.ask = Some(task.abort_handle());
    }

    /// Publishes the heuristic's answer on `robot`'s newest graph, labelled `source`; whether
    /// there was one.
    async fn publish_heuristic(&mut self, robot: &str, source: PathSource) -> Result<bool> {
        let Some(state) = self.robots.get_mut(robot) else { return Ok(false) };
        let Some(graph) = &state.latest else { return Ok(false) };
        let Some(nodes) = plan(graph, &state.memory, &state.weights) else {
            tracing::debug!(%robot, "no unexplored global node reachable");
            return Ok(false);
        };
        state.seq += 1;
        let sig = Signature {
            strategy: &state.strategy_name,
            guideposts: state.weights.guideposts,
            source,
        };
        let Some(path) = path_msg(graph, nodes, sig, state.seq, now_ms()) else {
            return Ok(false);
        };
        self.publish(robot, path).await?;
        Ok(true)
    }

    async fn publish(&mut self, robot: &str, path: GlobalPathMsg) -> Result<()> {
        let Some(state) = self.robots.get_mut(robot) else { return Ok(()) };
        match encode(&path) {
            Ok(payload) => {
                let action = "publishing a path";
                if self.cfg.fault_robot.as_deref() == Some(robot) {
                    return Err(Error::Zenoh { action, source: "injected fault".into() });
                }
                self.session
                    .put(keys::path(robot), payload)
                    .await
                    .map_err(|source| Error::Zenoh { action, source })?;
                if let Some(g) = &state.latest {
                    state.memory.record(g.robot_node, &path.nodes);
                }
                state.telemetry.published(path.source);
                state.status_dirty = true;
                self.stats.paths += 1;
                self.metrics.path_published(path.source);
                tracing::debug!(%robot, graph_seq = path.graph_seq, nodes = ?path.nodes, source = ?path.source, "path published");
            }
            Err(e) => tracing::error!(%robot, "could not encode path: {}", error_line(&e)),
        }
        Ok(())
    }

    async fn on_event(&mut self, e: Event) {
        match e {
            Event::Path { robot, epoch, graph, answer, took } => {
                if self.robots.get_mut(&robot).is_none_or(|s| s.epoch != epoch) {
                    self.stats.answers_dropped += 1;
                    self.metrics.llm_dropped();
                    tracing::info!(%robot, "LLM answer for a robot that left, dropped");
                    return;
                }
                self.metrics.path_answer(&answer, took);
                if let Err(e) = self.on_path_answer(&robot, &graph, answer).await {
                    self.robot_failed(&robot, e).await;
                }
            }
            Event::Strategy { generated, calls, errors } => {
                self.on_strategy(generated, calls, errors);
            }
        }
    }

    async fn on_path_answer(
        &mut self,
        robot: &str,
        answered: &GlobalGraphMsg,
        answer: PathAnswer,
    ) -> Result<()> {
        let Some(state) = self.robots.get_mut(robot) else { return Ok(()) };
        state.pending = false;
        state.ask = None;
        state.telemetry.record_answer(&answer);
        // Server-side failures back off (1 s, doubling, at most 30 s); an answer resets it.
        match &answer.result {
            Err(e) if !e.worth_a_retry() => {
                state.failures += 1;
                let wait = Duration::from_millis(500 << state.failures.min(6))
                    .min(Duration::from_secs(30));
                state.backoff_until = Some(Instant::now() + wait);
            }
            _ => {
                state.failures = 0;
                state.backoff_until = None;
            }
        }
        state.status_dirty = true;
        for (c, err) in &answer.calls {
            if let Some(err) = err {
                tracing::info!(%robot, latency_ms = c.latency.as_millis() as u64, reason = err.reason(), "LLM answer refused: {err}");
            }
        }
        let latest = state.latest.clone().unwrap_or_else(|| answered.clone());
        let source = match &answer.result {
            Ok(p) => match carry_over(&p.nodes, answered, &latest) {
                Some(nodes) => {
                    state.seq += 1;
                    let name = format!("llm ({})", state.strategy_name);
                    let sig = Signature {
                        strategy: &name,
                        guideposts: state.weights.guideposts,
                        source: PathSource::Llm,
                    };
                    if let Some(msg) = path_msg(&latest, nodes, sig, state.seq, now_ms()) {
                        tracing::info!(%robot, nodes = ?msg.nodes, "LLM path published");
                        self.publish(robot, msg).await?;
                        None
                    } else {
                        Some(PathSource::RuleFallback)
                    }
                }
                None => {
                    state.telemetry.llm_stale += 1;
                    self.metrics.llm_stale();
                    tracing::info!(%robot, "LLM path's target no longer unexplored, dropped");
                    None
                }
            },
            Err(_) => Some(PathSource::RuleFallback),
        };
        if let Some(source) = source {
            self.publish_heuristic(robot, source).await?;
        }
        self.maybe_ask(robot);
        Ok(())
    }

    fn on_env(&mut self, sample: &zenoh::sample::Sample) {
        let Some((robot, msg)) = self.decode_sample::<EnvironmentMsg>(sample) else { return };
        let now = Instant::now();
        self.robots.touch(&robot, now);
        self.came_back(&robot);
        if !self.robots.contains(&robot)
            && !self.early.contains_key(&robot)
            && self.early.len() >= self.cfg.max_robots
        {
            self.stats.robots_refused += 1;
            self.metrics.robot_refused();
            if self.stats.robots_refused % 100 == 1 {
                tracing::warn!(%robot, "too many descriptions of robots not served yet: dropped");
            }
            return;
        }
        // A description may come before the robot's first graph: it is kept for then.
        let d = msg.description;
        let cached = match self.cache.get(&d) {
            Some(g) => g,
            // A bounded cache: past 4 × max_robots descriptions, new ones get the rule table's
            // strategy uncached and no LLM request (a robot sending a new description every
            // time cannot grow memory or queue LLM requests).
            None if self.cache.len() >= 4 * self.cfg.max_robots => {
                self.stats.descriptions_uncached += 1;
                self.metrics.description(false);
                if self.stats.descriptions_uncached % 100 == 1 {
                    tracing::warn!(%robot, cached = self.cache.len(), "description cache full: rule table used, not cached");
                }
                Arc::new(GeneratedStrategy::from_rules(&d))
            }
            None => {
                self.stats.descriptions += 1;
                self.metrics.description(true);
                tracing::info!(%robot, description = %d, "characterising a new description");
                let g = self.cache.put(GeneratedStrategy::from_rules(&d));
                if let Some(client) = self.client.clone()
                    && self.generating.insert(d.clone())
                {
                    let tx = self.events.clone();
                    let d = d.clone();
                    tokio::spawn(async move {
                        let (generated, errors) = generate(Some(&client), &d).await;
                        let _ = tx.send(Event::Strategy { generated, calls: 2, errors });
                    });
                }
                g
            }
        };
        match self.robots.get_mut(&robot) {
            Some(state) if state.description.as_deref() != Some(d.as_str()) => {
                state.description = Some(d);
                state.apply(cached);
            }
            Some(_) => {}
            None => {
                self.early.insert(robot, (d, now));
            }
        }
    }

    fn on_strategy(
        &mut self,
        g: GeneratedStrategy,
        calls: u64,
        errors: Vec<crate::error::LlmError>,
    ) {
        self.generating.remove(&g.description);
        self.metrics.strategy_answer(calls, &errors);
        for e in &errors {
            tracing::warn!(description = %g.description, reason = e.reason(), "LLM strategy answer refused, rule table kept: {e}");
        }
        tracing::info!(description = %g.description, characterisation = ?g.characterisation_source, strategy = ?g.strategy_source, "strategy generated");
        let g = self.cache.put(g);
        let mut counted = false;
        for (_, state) in self.robots.iter_mut() {
            if state.description.as_deref() == Some(g.description.as_str()) {
                // The calls are counted once, with the first robot that asked.
                if !counted {
                    for _ in 0..calls {
                        state.telemetry.strategy_call();
                    }
                    for e in &errors {
                        state.telemetry.reject(e);
                    }
                    counted = true;
                }
                if g.strategy_source == Origin::Llm {
                    state.apply(g.clone());
                }
            }
        }
        if !counted {
            // No robot with this description is served yet: count the calls service-wide.
            for _ in 0..calls {
                self.stats.llm.strategy_call();
            }
            for e in &errors {
                self.stats.llm.reject(e);
            }
        }
    }

    async fn publish_statuses(&mut self) {
        for (robot, state) in self.robots.iter_mut() {
            if !state.status_dirty {
                continue;
            }
            state.status_dirty = false;
            state.status_seq += 1;
            let header = Header::now(robot.clone(), state.status_seq);
            let msg = state.telemetry.to_msg(header, &state.strategy_name);
            tracing::info!(%robot, telemetry = %serde_json::to_string(&state.telemetry).unwrap_or_default(), "reasoner status");
            match encode(&msg) {
                Ok(payload) => {
                    if let Err(e) = self.session.put(keys::reasoner_status(robot), payload).await {
                        // Best effort: counted, not a reason to drop the robot.
                        self.stats.robot_errors += 1;
                        self.metrics.robot_error("publish_status");
                        tracing::warn!(%robot, "could not publish reasoner status: {e}");
                    }
                }
                Err(e) => {
                    tracing::warn!(%robot, "could not encode reasoner status: {}", error_line(&e))
                }
            }
        }
    }
}
