//! [`Metrics`]: the service's counters, gauges and histograms for a Prometheus scrape, kept in
//! one [`prometheus_client`] registry and encoded as the Prometheus text format (0.0.4) or
//! as OpenMetrics text.
//!
//! The serve loop updates them as it goes (each is an atomic: a scrape never waits on the
//! loop); [`ServiceStats`](crate::service::ServiceStats) keeps the same totals for the summary
//! printed when the service stops. Names follow Prometheus conventions: `fare_reasoner_`
//! prefix, counters end in `_total`, durations are `_seconds` histograms, every label value
//! is one of a fixed set (no robot ids in labels: a fleet of robots that come and go would
//! grow the series without bound).
//!
//! | name | type | labels |
//! |---|---|---|
//! | `fare_reasoner_build_info` | gauge (1) | `version`, `protocol` |
//! | `fare_reasoner_robots` | gauge | — robots tracked now |
//! | `fare_reasoner_robots_served_total` | counter | — arrivals (a robot that left and came back counts again) |
//! | `fare_reasoner_robots_resumed_total` | counter | — robots back within the grace period, memory kept |
//! | `fare_reasoner_robots_refused_total` | counter | — messages of new robots refused (`max_robots`) |
//! | `fare_reasoner_robots_dropped_total` | counter | `reason`: `token_gone`, `idle`, `evicted`, `error` |
//! | `fare_reasoner_robot_errors_total` | counter | `action`: `declare_token`, `publish_path`, `publish_status` |
//! | `fare_reasoner_graphs_received_total` | counter | — graphs decoded |
//! | `fare_reasoner_payloads_rejected_total` | counter | `topic`, `reason` |
//! | `fare_reasoner_paths_published_total` | counter | `source`: `heuristic`, `llm`, `rule_fallback` |
//! | `fare_reasoner_heuristic_answer_duration_seconds` | histogram | — graph arrival to its path's publication |
//! | `fare_reasoner_descriptions_total` | counter | `cached`: `true`, `false` |
//! | `fare_reasoner_llm_requests_total` | counter | `kind`: `path`, `strategy` (retries included) |
//! | `fare_reasoner_llm_retries_total` | counter | — path exchanges that needed their retry |
//! | `fare_reasoner_llm_timeouts_total` | counter | — requests that ran out of time |
//! | `fare_reasoner_llm_tokens_total` | counter | `kind`: `prompt`, `completion` |
//! | `fare_reasoner_llm_answers_valid_total` | counter | — path answers accepted |
//! | `fare_reasoner_llm_answers_rejected_total` | counter | `reason`: [`LlmError::reason`] |
//! | `fare_reasoner_llm_answers_stale_total` | counter | — valid answers whose target was explored meanwhile |
//! | `fare_reasoner_llm_answers_dropped_total` | counter | — answers for a robot that had left |
//! | `fare_reasoner_llm_request_duration_seconds` | histogram | — one HTTP request, sending to the last byte |
//! | `fare_reasoner_llm_answer_duration_seconds` | histogram | — one path exchange (queueing and retry included) |
//! | `process_resident_memory_bytes` | gauge | — the process's VmRSS, read at each scrape (Linux) |

use crate::error::LlmError;
use crate::llm::PathAnswer;
use fare_protocol::PathSource;
use fare_protocol::error::ProtocolError;
use prometheus_client::collector::Collector;
use prometheus_client::encoding::{DescriptorEncoder, EncodeMetric, text};
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::{ConstGauge, Gauge};
use prometheus_client::metrics::histogram::{Histogram, exponential_buckets};
use prometheus_client::metrics::info::Info;
use prometheus_client::registry::Registry;
use std::time::Duration;

/// The `Content-Type` of [`Metrics::encode_prometheus`]: the Prometheus text format 0.0.4.
pub const PROMETHEUS_CONTENT_TYPE: &str =
    prometheus_client::encoding::prometheus_text::CONTENT_TYPE;

/// The `Content-Type` of [`Metrics::encode_openmetrics`].
pub const OPENMETRICS_CONTENT_TYPE: &str =
    "application/openmetrics-text; version=1.0.0; charset=utf-8";

/// A counter family with one label of a fixed set of values.
type ByLabel = Family<[(&'static str, &'static str); 1], Counter>;

/// Why a robot's state was dropped (the `reason` label of `fare_reasoner_robots_dropped_total`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DropReason {
    /// Its liveliness token went and it did not come back within the grace period.
    TokenGone,
    /// It never declared a token and sent nothing for `robot_idle`.
    Idle,
    /// Evicted to make room for a robot with a token.
    Evicted,
    /// Serving it failed (a Zenoh operation for it).
    Error,
}

impl DropReason {
    /// The label value.
    pub fn label(self) -> &'static str {
        match self {
            Self::TokenGone => "token_gone",
            Self::Idle => "idle",
            Self::Evicted => "evicted",
            Self::Error => "error",
        }
    }
}

/// Every metric of the service, registered once; shared (`Arc`) between the serve loop that
/// updates it and the HTTP listener that encodes it.
pub struct Metrics {
    registry: Registry,
    robots: Gauge,
    robots_served: Counter,
    robots_resumed: Counter,
    robots_refused: Counter,
    robots_dropped: ByLabel,
    robot_errors: ByLabel,
    graphs: Counter,
    payloads_rejected: Family<[(&'static str, &'static str); 2], Counter>,
    paths: ByLabel,
    heuristic_latency: Histogram,
    descriptions: ByLabel,
    llm_requests: ByLabel,
    llm_retries: Counter,
    llm_timeouts: Counter,
    llm_tokens: ByLabel,
    llm_valid: Counter,
    llm_rejected: ByLabel,
    llm_stale: Counter,
    llm_dropped: Counter,
    llm_request_latency: Histogram,
    llm_answer_latency: Histogram,
}

impl std::fmt::Debug for Metrics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Metrics").field("robots", &self.robots.get()).finish_non_exhaustive()
    }
}

impl Default for Metrics {
    fn default() -> Self {
        Self::new()
    }
}

/// Reasons of `fare_reasoner_llm_answers_rejected_total` shown at 0 from the start (so that a
/// rate over them exists before the first refusal); others appear when first counted.
const LLM_REASONS: [&str; 14] = [
    "timeout",
    "transport",
    "http_error",
    "bad_response",
    "truncated",
    "empty",
    "no_json",
    "schema",
    "unknown_id",
    "wrong_start",
    "not_adjacent",
    "unreachable",
    "explored_target",
    "too_long",
];

fn path_source(s: PathSource) -> &'static str {
    match s {
        PathSource::Heuristic => "heuristic",
        PathSource::Llm => "llm",
        PathSource::RuleFallback => "rule_fallback",
    }
}

/// The `reason` label of a payload that did not decode.
fn protocol_reason(e: &ProtocolError) -> &'static str {
    match e {
        ProtocolError::TooLarge { .. } => "too_large",
        ProtocolError::Malformed { .. } | ProtocolError::TrailingBytes { .. } => "malformed",
        ProtocolError::WrongVersion { .. } => "wrong_version",
        ProtocolError::BadRobotId { .. } => "bad_robot_id",
        ProtocolError::Invalid { .. } => "invalid",
        _ => "other",
    }
}

/// `process_resident_memory_bytes`, the conventional name (Prometheus client libraries'
/// process collectors use it): VmRSS from `/proc/self/status` at each scrape; absent where
/// that file is not.
#[derive(Debug)]
struct ResidentMemory;

/// The VmRSS line of `/proc/self/status`, bytes.
fn resident_bytes() -> Option<i64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kib = status.lines().find_map(|l| l.strip_prefix("VmRSS:"))?;
    kib.trim().trim_end_matches("kB").trim().parse::<i64>().ok().map(|k| k * 1024)
}

impl Collector for ResidentMemory {
    fn encode(&self, mut encoder: DescriptorEncoder) -> Result<(), std::fmt::Error> {
        let Some(bytes) = resident_bytes() else { return Ok(()) };
        let gauge = ConstGauge::new(bytes);
        let help = "Resident memory size of the process (VmRSS)";
        let metric = encoder.encode_descriptor(
            "process_resident_memory_bytes",
            help,
            None,
            gauge.metric_type(),
        )?;
        gauge.encode(metric)
    }
}

/// Why a payload was rejected before any robot's state saw it.
#[derive(Debug, Clone, Copy)]
pub enum Rejection<'a> {
    /// Its key names no valid robot id.
    NoRobotId,
    /// It did not decode.
    Undecodable(&'a ProtocolError),
    /// Its header's robot id is not its key's.
    IdMismatch,
}

impl Metrics {
    /// A registry with every metric at zero, `build_info` set to this build.
    pub fn new() -> Self {
        let mut r = Registry::default();
        let m = Metrics {
            robots: Gauge::default(),
            robots_served: Counter::default(),
            robots_resumed: Counter::default(),
            robots_refused: Counter::default(),
            robots_dropped: ByLabel::default(),
            robot_errors: ByLabel::default(),
            graphs: Counter::default(),
            payloads_rejected: Family::default(),
            paths: ByLabel::default(),
            // 50 µs to ~3.3 s
            heuristic_latency: Histogram::new(exponential_buckets(5e-5, 2.0, 17)),
            descriptions: ByLabel::default(),
            llm_requests: ByLabel::default(),
            llm_retries: Counter::default(),
            llm_timeouts: Counter::default(),
            llm_tokens: ByLabel::default(),
            llm_valid: Counter::default(),
            llm_rejected: ByLabel::default(),
            llm_stale: Counter::default(),
            llm_dropped: Counter::default(),
            // 50 ms to ~205 s: a Jetson answers a path in 15-20 s
            llm_request_latency: Histogram::new(exponential_buckets(0.05, 2.0, 13)),
            llm_answer_latency: Histogram::new(exponential_buckets(0.05, 2.0, 13)),
            registry: Registry::default(),
        };
        let info = Info::new([
            ("version", env!("CARGO_PKG_VERSION").to_string()),
            ("protocol", fare_protocol::PROTOCOL_VERSION.to_string()),
        ]);
        r.register("fare_reasoner_build", "Version of the service and of its protocol", info);
        r.register("fare_reasoner_robots", "Robots tracked now", m.robots.clone());
        r.register(
            "fare_reasoner_robots_served",
            "Robots served (a robot that left and came back counts again)",
            m.robots_served.clone(),
        );
        r.register(
            "fare_reasoner_robots_resumed",
            "Robots back within the grace period after their liveliness token went, episode memory kept",
            m.robots_resumed.clone(),
        );
        r.register(
            "fare_reasoner_robots_refused",
            "Messages of new robots refused because max_robots were served",
            m.robots_refused.clone(),
        );
        r.register(
            "fare_reasoner_robots_dropped",
            "Robots whose state was dropped, by reason",
            m.robots_dropped.clone(),
        );
        r.register(
            "fare_reasoner_robot_errors",
            "Zenoh operations that failed while serving one robot, by operation",
            m.robot_errors.clone(),
        );
        r.register("fare_reasoner_graphs_received", "Graphs decoded", m.graphs.clone());
        r.register(
            "fare_reasoner_payloads_rejected",
            "Payloads rejected before reaching a robot's state, by topic and reason",
            m.payloads_rejected.clone(),
        );
        r.register(
            "fare_reasoner_paths_published",
            "Paths published, by who chose them",
            m.paths.clone(),
        );
        r.register(
            "fare_reasoner_heuristic_answer_duration_seconds",
            "From a graph's arrival to the publication of the heuristic's path",
            m.heuristic_latency.clone(),
        );
        r.register(
            "fare_reasoner_descriptions",
            "New environment descriptions characterised (cached=false: the cache was full)",
            m.descriptions.clone(),
        );
        r.register(
            "fare_reasoner_llm_requests",
            "Requests to the LLM, retries included",
            m.llm_requests.clone(),
        );
        r.register(
            "fare_reasoner_llm_retries",
            "Path exchanges that needed their one retry",
            m.llm_retries.clone(),
        );
        r.register(
            "fare_reasoner_llm_timeouts",
            "LLM requests that ran out of time",
            m.llm_timeouts.clone(),
        );
        r.register(
            "fare_reasoner_llm_tokens",
            "Tokens the LLM server reported",
            m.llm_tokens.clone(),
        );
        r.register(
            "fare_reasoner_llm_answers_valid",
            "LLM path answers accepted",
            m.llm_valid.clone(),
        );
        r.register(
            "fare_reasoner_llm_answers_rejected",
            "LLM answers refused or lost, by reason (retries included)",
            m.llm_rejected.clone(),
        );
        r.register(
            "fare_reasoner_llm_answers_stale",
            "Valid LLM paths dropped because their target was explored meanwhile",
            m.llm_stale.clone(),
        );
        r.register(
            "fare_reasoner_llm_answers_dropped",
            "LLM answers that came back for a robot that had left",
            m.llm_dropped.clone(),
        );
        r.register(
            "fare_reasoner_llm_request_duration_seconds",
            "One LLM request, from sending it to the last byte of the answer",
            m.llm_request_latency.clone(),
        );
        r.register(
            "fare_reasoner_llm_answer_duration_seconds",
            "One LLM path exchange, from asking to the checked answer (queueing and retry included)",
            m.llm_answer_latency.clone(),
        );
        r.register_collector(Box::new(ResidentMemory));
        // Known label values start at 0.
        let zero = |f: &ByLabel, key: &'static str, values: &[&'static str]| {
            for &v in values {
                drop(f.get_or_create(&[(key, v)]));
            }
        };
        zero(&m.paths, "source", &["heuristic", "llm", "rule_fallback"]);
        let drops =
            [DropReason::TokenGone, DropReason::Idle, DropReason::Evicted, DropReason::Error];
        zero(&m.robots_dropped, "reason", &drops.map(DropReason::label));
        zero(&m.robot_errors, "action", &["declare_token", "publish_path", "publish_status"]);
        zero(&m.llm_requests, "kind", &["path", "strategy"]);
        zero(&m.llm_tokens, "kind", &["prompt", "completion"]);
        zero(&m.descriptions, "cached", &["true", "false"]);
        zero(&m.llm_rejected, "reason", &LLM_REASONS);
        Metrics { registry: r, ..m }
    }

    /// The registry in the Prometheus text format 0.0.4 ([`PROMETHEUS_CONTENT_TYPE`]).
    pub fn encode_prometheus(&self) -> String {
        let mut out = String::new();
        // Writing into a String does not fail.
        let _ = prometheus_client::encoding::prometheus_text::encode(&mut out, &self.registry);
        out
    }

    /// The registry as OpenMetrics text, `# EOF` included ([`OPENMETRICS_CONTENT_TYPE`]).
    pub fn encode_openmetrics(&self) -> String {
        let mut out = String::new();
        let _ = text::encode(&mut out, &self.registry);
        out
    }

    /// Robots tracked now.
    pub(crate) fn set_robots(&self, n: usize) {
        self.robots.set(i64::try_from(n).unwrap_or(i64::MAX));
    }

    /// A new robot is served.
    pub(crate) fn robot_served(&self) {
        self.robots_served.inc();
    }

    /// A robot came back within its grace period.
    pub(crate) fn robot_resumed(&self) {
        self.robots_resumed.inc();
    }

    /// A new robot's message was refused.
    pub(crate) fn robot_refused(&self) {
        self.robots_refused.inc();
    }

    /// A robot's state was dropped.
    pub(crate) fn robot_dropped(&self, why: DropReason) {
        self.robots_dropped.get_or_create(&[("reason", why.label())]).inc();
    }

    /// A Zenoh operation for one robot failed (`action`: `declare_token`, `publish_path`,
    /// `publish_status`).
    pub(crate) fn robot_error(&self, action: &'static str) {
        self.robot_errors.get_or_create(&[("action", action)]).inc();
    }

    /// A graph was decoded.
    pub(crate) fn graph_received(&self) {
        self.graphs.inc();
    }

    /// A payload on `topic` (`graph`, `env`) was rejected.
    pub(crate) fn payload_rejected(&self, topic: &'static str, why: Rejection<'_>) {
        let reason = match why {
            Rejection::NoRobotId => "no_robot_id",
            Rejection::Undecodable(e) => protocol_reason(e),
            Rejection::IdMismatch => "robot_id_mismatch",
        };
        self.payloads_rejected.get_or_create(&[("topic", topic), ("reason", reason)]).inc();
    }

    /// A path from `source` was published.
    pub(crate) fn path_published(&self, source: PathSource) {
        self.paths.get_or_create(&[("source", path_source(source))]).inc();
    }

    /// The heuristic's path was published `d` after its graph arrived.
    pub(crate) fn heuristic_answered(&self, d: Duration) {
        self.heuristic_latency.observe(d.as_secs_f64());
    }

    /// A new description was characterised (`cached`: kept for the robots that send it).
    pub(crate) fn description(&self, cached: bool) {
        self.descriptions.get_or_create(&[("cached", if cached { "true" } else { "false" })]).inc();
    }

    /// One path exchange with the LLM, `took` from asking to its checked answer.
    pub(crate) fn path_answer(&self, a: &PathAnswer, took: Duration) {
        for (c, error) in &a.calls {
            self.llm_requests.get_or_create(&[("kind", "path")]).inc();
            self.llm_request_latency.observe(c.latency.as_secs_f64());
            if let Ok(raw) = &c.answer {
                self.tokens(raw.prompt_tokens, raw.completion_tokens);
            }
            if let Some(e) = error {
                self.llm_rejected(e);
            }
        }
        if a.retried() {
            self.llm_retries.inc();
        }
        if a.result.is_ok() {
            self.llm_valid.inc();
        }
        self.llm_answer_latency.observe(took.as_secs_f64());
    }

    /// `calls` strategy requests, `errors` refused or lost among them.
    pub(crate) fn strategy_answer(&self, calls: u64, errors: &[LlmError]) {
        self.llm_requests.get_or_create(&[("kind", "strategy")]).inc_by(calls);
        for e in errors {
            self.llm_rejected(e);
        }
    }

    fn tokens(&self, prompt: Option<u64>, completion: Option<u64>) {
        self.llm_tokens.get_or_create(&[("kind", "prompt")]).inc_by(prompt.unwrap_or(0));
        self.llm_tokens.get_or_create(&[("kind", "completion")]).inc_by(completion.unwrap_or(0));
    }

    fn llm_rejected(&self, e: &LlmError) {
        self.llm_rejected.get_or_create(&[("reason", e.reason())]).inc();
        if matches!(e, LlmError::Timeout { .. }) {
            self.llm_timeouts.inc();
        }
    }

    /// A valid LLM path was dropped: its target was explored meanwhile.
    pub(crate) fn llm_stale(&self) {
        self.llm_stale.inc();
    }

    /// An LLM answer came back for a robot that had left.
    pub(crate) fn llm_dropped(&self) {
        self.llm_dropped.inc();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_prometheus_conventions_and_known_labels_start_at_zero() {
        let m = Metrics::new();
        m.path_published(PathSource::Llm);
        m.heuristic_answered(Duration::from_millis(2));
        let text = m.encode_prometheus();
        for line in text.lines().filter(|l| l.starts_with("# TYPE ")) {
            let mut f = line.split(' ').skip(2);
            let (name, kind) = (f.next().unwrap(), f.next().unwrap());
            if name == "process_resident_memory_bytes" {
                continue;
            }
            assert!(name.starts_with("fare_reasoner_"), "{line}");
            match kind {
                "counter" => assert!(name.ends_with("_total"), "{line}"),
                "histogram" => assert!(name.ends_with("_seconds"), "{line}"),
                _ => assert!(!name.ends_with("_total"), "{line}"),
            }
        }
        assert!(text.contains("fare_reasoner_paths_published_total{source=\"llm\"} 1\n"), "{text}");
        assert!(text.contains("fare_reasoner_paths_published_total{source=\"heuristic\"} 0\n"));
        assert!(text.contains("fare_reasoner_llm_answers_rejected_total{reason=\"too_long\"} 0\n"));
        assert!(text.contains("fare_reasoner_heuristic_answer_duration_seconds_count 1\n"));
        assert!(text.contains(&format!("version=\"{}\"", env!("CARGO_PKG_VERSION"))), "{text}");
        let rss = text.lines().find_map(|l| l.strip_prefix("process_resident_memory_bytes "));
        assert!(rss.unwrap().parse::<f64>().unwrap() > 1e6, "{text}");
        let om = m.encode_openmetrics();
        assert!(
            om.ends_with("# EOF\n") && om.contains("# TYPE fare_reasoner_paths_published counter")
        );
    }
}
