//! A thin ROS 2 node over a Zenoh session, speaking rmw_zenoh's conventions: it declares the
//! node's graph token, and for each publisher or subscription the data key, the zenoh-ext
//! advanced entity that gives TRANSIENT_LOCAL its meaning, and the endpoint token that lets
//! ROS nodes count it.
//!
//! - [`RosPublisher::publish`] encodes CDR, attaches `(seq, timestamp, gid)` with `seq`
//!   counting 1, 2, 3, … and puts the sample. A latched (transient-local) publisher keeps its
//!   last `depth` samples for late joiners, with rmw_zenoh's options: cache, publisher
//!   detection, and (when reliable) a sporadic heartbeat every 500 ms.
//! - [`RosSubscription`] is an AdvancedSubscriber; a latched one asks late-joining publishers
//!   for their cache (history with late-publisher detection), so a `/map` published before
//!   the agent started still arrives. Samples queue in a ring of `depth` (KEEP_LAST: the
//!   oldest is dropped when full). A sample without attachment, with a malformed one, or
//!   whose payload does not decode is logged, counted in [`SubscriptionStats`] and skipped —
//!   never a panic.
//!
//! Everything is synchronous (`zenoh::Wait`), like the agent's other links.

use crate::attachment::Attachment;
use crate::cdr;
use crate::error::{AttachmentError, CdrError, Error, NameError, Result};
use crate::keys::{EndpointKind, NodeIdentity, topic_key};
use crate::msg::{Distro, RosMessage};
use crate::names;
use crate::qos::{Durability, History, Qos, Reliability};
use std::marker::PhantomData;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::handlers::{RingChannel, RingChannelHandler};
use zenoh::liveliness::LivelinessToken;
use zenoh::qos::{CongestionControl, Reliability as ZReliability};
use zenoh::sample::{Sample, SampleKind};
use zenoh_ext::{
    AdvancedPublisher, AdvancedPublisherBuilderExt, AdvancedSubscriber,
    AdvancedSubscriberBuilderExt, CacheConfig, HistoryConfig, MissDetectionConfig, RecoveryConfig,
};

/// Entity ids are unique per process (rmw_zenoh counts per context), so several nodes on one
/// session never share one.
static NEXT_ENTITY_ID: AtomicU32 = AtomicU32::new(0);

/// rmw_zenoh's heartbeat period of reliable latched publishers.
const HEARTBEAT: Duration = Duration::from_millis(500);
/// How long a latched subscription waits for a late publisher's cache to answer.
const HISTORY_QUERY_TIMEOUT: Duration = Duration::from_secs(30);

fn zerr(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> Error {
    let what = what.into();
    move |e| Error::Zenoh { what, reason: e.to_string() }
}

/// Where the node lives in the ROS graph.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeConfig {
    /// `ROS_DOMAIN_ID`, 0–232.
    pub domain_id: u32,
    /// Namespace, `/` or e.g. `/robot1`; relative topics resolve under it.
    pub namespace: String,
    /// Node name.
    pub name: String,
    /// Security enclave, `/` when none.
    pub enclave: String,
    /// Which distro's key format to speak.
    pub distro: Distro,
}

impl Default for NodeConfig {
    fn default() -> Self {
        Self {
            domain_id: 0,
            namespace: "/".into(),
            name: "fare_agent".into(),
            enclave: "/".into(),
            distro: Distro::Jazzy,
        }
    }
}

/// `ROS_DOMAIN_ID` from the environment: `None` when unset or empty, an error when it is not
/// a number in 0–232.
pub fn domain_id_from_env() -> Result<Option<u32>, NameError> {
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if !v.trim().is_empty() => {
            let id = v.trim().parse::<u32>().map_err(|_| NameError {
                what: "domain id",
                name: v.clone(),
                reason: "ROS_DOMAIN_ID is not a number",
            })?;
            names::check_domain_id(id)?;
            Ok(Some(id))
        }
        _ => Ok(None),
    }
}

/// A ROS 2 node on a Zenoh session.
pub struct RosNode {
    session: zenoh::Session,
    config: NodeConfig,
    identity: NodeIdentity,
    _token: LivelinessToken,
}

impl std::fmt::Debug for RosNode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RosNode").field("identity", &self.identity).finish()
    }
}

impl RosNode {
    /// Checks the names and declares the node's `NN` token.
    pub fn declare(session: &zenoh::Session, config: NodeConfig) -> Result<Self> {
        names::check_domain_id(config.domain_id)?;
        names::check_namespace(&config.namespace)?;
        names::check_node_name(&config.name)?;
        if config.enclave != "/" {
            names::check_namespace(&config.enclave)
                .map_err(|e| NameError { what: "enclave", ..e })?;
        }
        let identity = NodeIdentity {
            domain_id: config.domain_id,
            zid: session.zid().to_string(),
            node_id: NEXT_ENTITY_ID.fetch_add(1, Ordering::Relaxed),
            enclave: config.enclave.clone(),
            namespace: config.namespace.clone(),
            name: config.name.clone(),
        };
        let token = session
            .liveliness()
            .declare_token(identity.node_token())
            .wait()
            .map_err(zerr("declaring the node token"))?;
        Ok(Self { session: session.clone(), config, identity, _token: token })
    }

    /// The node's graph identity.
    pub fn identity(&self) -> &NodeIdentity {
        &self.identity
    }

    /// The node's configuration.
    pub fn config(&self) -> &NodeConfig {
        &self.config
    }

    /// The Zenoh session.
    pub fn session(&self) -> &zenoh::Session {
        &self.session
    }

    fn endpoint<M: RosMessage>(
        &self,
        kind: EndpointKind,
        topic: &str,
        qos: &Qos,
    ) -> Result<Endpoint> {
        let fqn = names::resolve_topic(&self.config.namespace, &self.config.name, topic)?;
        let key = topic_key(self.config.domain_id, &fqn, M::TYPE, self.config.distro);
        let entity_id = NEXT_ENTITY_ID.fetch_add(1, Ordering::Relaxed);
        let token_key =
            self.identity.endpoint_token(entity_id, kind, &fqn, M::TYPE, self.config.distro, qos);
        Ok(Endpoint { fqn, key, entity_id, token_key })
    }

    fn token(&self, key: &str) -> Result<LivelinessToken> {
        self.session
            .liveliness()
            .declare_token(key.to_string())
            .wait()
            .map_err(zerr(format!("declaring token {key}")))
    }

    /// A publisher of `M` on `topic` (resolved against the node's namespace).
    pub fn publisher<M: RosMessage>(&self, topic: &str, qos: Qos) -> Result<RosPublisher<M>> {
        let ep = self.endpoint::<M>(EndpointKind::Publisher, topic, &qos)?;
        let reliability = match qos.reliability {
            Reliability::Reliable => ZReliability::Reliable,
            Reliability::BestEffort => ZReliability::BestEffort,
        };
        // rmw_zenoh: block only for reliable keep-all, else drop under congestion.
        let congestion = match (qos.reliability, qos.history) {
            (Reliability::Reliable, History::KeepAll) => CongestionControl::Block,
            _ => CongestionControl::Drop,
        };
        let builder = self
            .session
            .declare_publisher(ep.key.clone())
            .reliability(reliability)
            .congestion_control(congestion);
        let builder = match qos.durability {
            Durability::TransientLocal => {
                let b = builder
                    .cache(CacheConfig::default().max_samples(qos.depth()))
                    .publisher_detection();
                if qos.reliability == Reliability::Reliable {
                    b.sample_miss_detection(
                        MissDetectionConfig::default().sporadic_heartbeat(HEARTBEAT),
                    )
                } else {
                    b
                }
            }
            Durability::Volatile => builder.advanced(),
        };
        let publisher = builder.wait().map_err(zerr(format!("declaring publisher {}", ep.key)))?;
        let token = self.token(&ep.token_key)?;
        Ok(RosPublisher {
            gid: gid(&self.session.zid().to_le_bytes(), ep.entity_id),
            publisher,
            _token: token,
            endpoint: ep,
            next_seq: 1,
            _msg: PhantomData,
        })
    }

    /// A subscription to `M` on `topic` (resolved against the node's namespace).
    pub fn subscription<M: RosMessage>(&self, topic: &str, qos: Qos) -> Result<RosSubscription<M>> {
        let ep = self.endpoint::<M>(EndpointKind::Subscription, topic, &qos)?;
        let builder =
            self.session.declare_subscriber(ep.key.clone()).with(RingChannel::new(qos.depth()));
        let builder = match qos.durability {
            Durability::TransientLocal => {
                let b = builder
                    .history(
                        HistoryConfig::default().detect_late_publishers().max_samples(qos.depth()),
                    )
                    .subscriber_detection()
                    .query_timeout(HISTORY_QUERY_TIMEOUT);
                if qos.reliability == Reliability::Reliable {
                    b.recovery(RecoveryConfig::<false>::default().heartbeat())
                } else {
                    b
                }
            }
            Durability::Volatile => builder.advanced(),
        };
        let subscriber =
            builder.wait().map_err(zerr(format!("declaring subscription {}", ep.key)))?;
        let token = self.token(&ep.token_key)?;
        Ok(RosSubscription {
            subscriber,
            _token: token,
            endpoint: ep,
            stats: SubscriptionStats::default(),
            _msg: PhantomData,
        })
    }

    /// The ROS graph tokens alive in this node's domain (`@ros2_lv/<domain>/**`), as key
    /// strings, gathered for at most `timeout`.
    pub fn graph(&self, timeout: Duration) -> Result<Vec<String>> {
        let replies = self
            .session
            .liveliness()
            .get(format!("{}/{}/**", crate::keys::ADMIN_SPACE, self.config.domain_id))
            .timeout(timeout)
            .wait()
            .map_err(zerr("querying the ROS graph"))?;
        let mut out = Vec::new();
        while let Ok(reply) = replies.recv() {
            if let Ok(sample) = reply.result() {
                out.push(sample.key_expr().as_str().to_string());
            }
        }
        Ok(out)
    }
}

/// A 16-byte GID: the session id with the entity id folded into its last four bytes.
fn gid(zid: &[u8; 16], entity_id: u32) -> [u8; 16] {
    let mut g = *zid;
    for (b, e) in g[12..].iter_mut().zip(entity_id.to_le_bytes()) {
        *b ^= e;
    }
    g
}

/// Where a publisher or subscription lives.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    /// The fully qualified topic, e.g. `/robot1/map`.
    pub fqn: String,
    /// The data key expression.
    pub key: String,
    /// The entity id in its tokens.
    pub entity_id: u32,
    /// The endpoint's graph token.
    pub token_key: String,
}

/// Publishes `M` samples with rmw_zenoh attachments.
pub struct RosPublisher<M> {
    publisher: AdvancedPublisher<'static>,
    _token: LivelinessToken,
    endpoint: Endpoint,
    gid: [u8; 16],
    next_seq: i64,
    _msg: PhantomData<fn(&M)>,
}

impl<M> std::fmt::Debug for RosPublisher<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RosPublisher")
            .field("key", &self.endpoint.key)
            .field("next_seq", &self.next_seq)
            .finish()
    }
}

fn now_ns() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as i64)
}

impl<M: RosMessage> RosPublisher<M> {
    /// Publishes `msg`, stamped now; returns the attachment sent.
    pub fn publish(&mut self, msg: &M) -> Result<Attachment> {
        self.publish_at(msg, now_ns())
    }

    /// Publishes `msg` with source timestamp `source_timestamp_ns` (ns since the epoch).
    pub fn publish_at(&mut self, msg: &M, source_timestamp_ns: i64) -> Result<Attachment> {
        let payload = cdr::encode(msg)?;
        let attachment = Attachment {
            sequence_number: self.next_seq,
            source_timestamp_ns,
            source_gid: self.gid,
        };
        self.publisher
            .put(payload)
            .attachment(attachment.to_zbytes())
            .wait()
            .map_err(zerr(format!("publishing on {}", self.endpoint.key)))?;
        self.next_seq += 1;
        Ok(attachment)
    }

    /// Whether a Zenoh subscriber currently matches this publisher's key (what a ROS node's
    /// graph shows comes from tokens instead, see [`RosNode::graph`]).
    pub fn has_subscribers(&self) -> Result<bool> {
        self.publisher
            .matching_status()
            .wait()
            .map(|s| s.matching())
            .map_err(zerr(format!("matching status of {}", self.endpoint.key)))
    }

    /// Topic, key expression and graph token.
    pub fn endpoint(&self) -> &Endpoint {
        &self.endpoint
    }

    /// The GID carried in every attachment.
    pub fn gid(&self) -> [u8; 16] {
        self.gid
    }
}

/// Counts of what a subscription received.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SubscriptionStats {
    /// Samples decoded and handed out.
    pub accepted: u64,
    /// Samples without attachment.
    pub no_attachment: u64,
    /// Samples whose attachment is not the 33-byte form.
    pub bad_attachment: u64,
    /// Samples whose payload did not decode (encapsulation, truncation, malformed, too large).
    pub bad_payload: u64,
}

impl SubscriptionStats {
    /// Samples refused, all reasons.
    pub fn rejected(&self) -> u64 {
        self.no_attachment + self.bad_attachment + self.bad_payload
    }
}

/// A decoded sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Received<M> {
    /// The message.
    pub message: M,
    /// Its attachment.
    pub attachment: Attachment,
}

/// Why a sample was refused by [`check_sample`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Rejected {
    /// Missing or malformed attachment.
    #[error(transparent)]
    Attachment(#[from] AttachmentError),
    /// The payload did not decode.
    #[error(transparent)]
    Payload(#[from] CdrError),
}

/// The checks a subscription runs on every sample: an attachment of rmw_zenoh's form, then a
/// payload that decodes as `M`.
pub fn check_sample<M: RosMessage>(
    payload: &[u8],
    attachment: Option<&[u8]>,
) -> Result<Received<M>, Rejected> {
    let attachment = Attachment::from_bytes(attachment.ok_or(AttachmentError::Missing)?)?;
    let message = cdr::decode::<M>(payload)?;
    Ok(Received { message, attachment })
}

/// Receives `M` samples, refusing malformed ones.
pub struct RosSubscription<M> {
    subscriber: AdvancedSubscriber<RingChannelHandler<Sample>>,
    _token: LivelinessToken,
    endpoint: Endpoint,
    stats: SubscriptionStats,
    _msg: PhantomData<fn() -> M>,
}

impl<M> std::fmt::Debug for RosSubscription<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RosSubscription")
            .field("key", &self.endpoint.key)
            .field("stats", &self.stats)
            .finish()
    }
}

impl<M: RosMessage> RosSubscription<M> {
    fn accept(&mut self, sample: Sample) -> Option<Received<M>> {
        if sample.kind() == SampleKind::Delete {
            return None;
        }
        let attachment = sample.attachment().map(|a| a.to_bytes());
        match check_sample::<M>(&sample.payload().to_bytes(), attachment.as_deref()) {
            Ok(r) => {
                self.stats.accepted += 1;
                Some(r)
            }
            Err(e) => {
                match &e {
                    Rejected::Attachment(AttachmentError::Missing) => self.stats.no_attachment += 1,
                    Rejected::Attachment(_) => self.stats.bad_attachment += 1,
                    Rejected::Payload(_) => self.stats.bad_payload += 1,
                }
                tracing::warn!(topic = %self.endpoint.fqn, "rejected sample: {e}");
                None
            }
        }
    }

    /// The next good sample already queued, refusing bad ones on the way.
    pub fn try_recv(&mut self) -> Option<Received<M>> {
        while let Ok(Some(sample)) = self.subscriber.try_recv() {
            if let Some(r) = self.accept(sample) {
                return Some(r);
            }
        }
        None
    }

    /// The next good sample, waiting up to `timeout`.
    pub fn recv_timeout(&mut self, timeout: Duration) -> Option<Received<M>> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.subscriber.recv_timeout(left) {
                Ok(Some(sample)) => {
                    if let Some(r) = self.accept(sample) {
                        return Some(r);
                    }
                }
                _ => return None,
            }
            if Instant::now() >= deadline {
                return None;
            }
        }
    }

    /// The newest good sample queued (older ones are consumed).
    pub fn latest(&mut self) -> Option<Received<M>> {
        let mut last = None;
        while let Some(r) = self.try_recv() {
            last = Some(r);
        }
        last
    }

    /// What was received so far.
    pub fn stats(&self) -> SubscriptionStats {
        self.stats
    }

    /// Topic, key expression and graph token.
    pub fn endpoint(&self) -> &Endpoint {
        &self.endpoint
    }
}
