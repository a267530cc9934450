//! Quality of service: the three ROS policies that change what happens on Zenoh, and their
//! compact form in liveliness tokens.
//!
//! rmw_zenoh maps RELIABLE to reliable Zenoh delivery, TRANSIENT_LOCAL to zenoh-ext's
//! AdvancedPublisher cache (`depth` samples) and AdvancedSubscriber history, and KEEP_LAST
//! `depth` to the queue length. Deadline, lifespan and liveliness are left at their defaults,
//! as rmw_zenoh does.
//!
//! Token form (rmw_zenoh `qos_to_keyexpr`): `REL:DUR:HIST,DEPTH:DL_S,DL_NS:LS_S,LS_NS:LIV,LEASE_S,LEASE_NS`
//! with the rmw enum values (RELIABLE 1, BEST_EFFORT 2; TRANSIENT_LOCAL 1, VOLATILE 2;
//! KEEP_LAST 1, KEEP_ALL 2). rmw_zenoh leaves a field empty when it equals *its* default
//! (reliable, volatile, keep-last 42); its parser reads an empty field as the reader's default
//! and also accepts explicit numbers. We write the first four fields explicitly, so the token
//! means the same to a reader whose defaults differ: `1:1:1,1:,:,:,,` is reliable,
//! transient-local, keep-last 1 (rmw_zenoh itself would write `:1:,1:,:,:,,`).

/// Delivery guarantee.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reliability {
    /// Every sample is delivered while the link holds (rmw value 1).
    Reliable,
    /// Samples may be dropped (rmw value 2).
    BestEffort,
}

/// Whether late joiners get samples published before they arrived.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Durability {
    /// The publisher keeps its last `depth` samples for late subscribers (rmw value 1).
    TransientLocal,
    /// Only samples published after the subscription exists (rmw value 2).
    Volatile,
}

/// How many samples are kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum History {
    /// The last `n` samples (rmw value 1); depth 0 means rmw_zenoh's default, 42.
    KeepLast(u32),
    /// All samples (rmw value 2), bounded by resources.
    KeepAll,
}

/// rmw_zenoh's default depth (used for depth 0 and for KEEP_ALL queues here).
pub const DEFAULT_DEPTH: u32 = 42;

/// The QoS of one publisher or subscription.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Qos {
    /// Delivery guarantee.
    pub reliability: Reliability,
    /// Late-joiner behaviour.
    pub durability: Durability,
    /// Queue.
    pub history: History,
}

impl Qos {
    /// Reliable, volatile, keep-last `depth`: ordinary topics (`/goal_pose` with depth 10, `/tf`
    /// with depth 100).
    pub const fn reliable(depth: u32) -> Self {
        Self {
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            history: History::KeepLast(depth),
        }
    }

    /// Reliable, transient-local, keep-last `depth`: latched topics (`/map` and `/tf_static`
    /// with depth 1 as map_server and slam_toolbox offer them; tf2 listens to `/tf_static`
    /// with depth 100).
    pub const fn latched(depth: u32) -> Self {
        Self {
            reliability: Reliability::Reliable,
            durability: Durability::TransientLocal,
            history: History::KeepLast(depth),
        }
    }

    /// The queue depth: KEEP_LAST's `n` (0 → 42), or 42 for KEEP_ALL.
    pub fn depth(&self) -> usize {
        match self.history {
            History::KeepLast(0) | History::KeepAll => DEFAULT_DEPTH as usize,
            History::KeepLast(n) => n as usize,
        }
    }

    /// The token form, with reliability, durability, history and depth written out.
    pub fn to_token(&self) -> String {
        let rel = match self.reliability {
            Reliability::Reliable => 1,
            Reliability::BestEffort => 2,
        };
        let dur = match self.durability {
            Durability::TransientLocal => 1,
            Durability::Volatile => 2,
        };
        let (hist, depth) = match self.history {
            History::KeepLast(n) => (1, n),
            History::KeepAll => (2, 0),
        };
        format!("{rel}:{dur}:{hist},{depth}:,:,:,,")
    }

    /// Parses a token QoS field as rmw_zenoh's `keyexpr_to_qos` does (empty = rmw_zenoh's
    /// default; system-default values 0 read as the defaults too). `None` when malformed.
    pub fn parse_token(s: &str) -> Option<Self> {
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 6 {
            return None;
        }
        let hist: Vec<&str> = parts[2].split(',').collect();
        let two = |p: &str| p.split(',').count() == 2;
        if hist.len() != 2 || !two(parts[3]) || !two(parts[4]) || parts[5].split(',').count() != 3 {
            return None;
        }
        let num = |p: &str, default: u32| -> Option<u32> {
            if p.is_empty() { Some(default) } else { p.parse().ok() }
        };
        let reliability = match num(parts[0], 1)? {
            0 | 1 => Reliability::Reliable,
            2 => Reliability::BestEffort,
            _ => return None,
        };
        let durability = match num(parts[1], 2)? {
            1 => Durability::TransientLocal,
            0 | 2 => Durability::Volatile,
            _ => return None,
        };
        let depth = num(hist[1], DEFAULT_DEPTH)?;
        let history = match num(hist[0], 1)? {
            0 | 1 => History::KeepLast(depth),
            2 => History::KeepAll,
            _ => return None,
        };
        Some(Self { reliability, durability, history })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_round_trip_and_read_rmw_zenoh_defaults() {
        for q in [Qos::reliable(10), Qos::latched(1), Qos::reliable(100)] {
            assert_eq!(Qos::parse_token(&q.to_token()), Some(q));
        }
        assert_eq!(Qos::latched(1).to_token(), "1:1:1,1:,:,:,,");
        // what rmw_zenoh writes for map_server's /map and for a depth-10 default topic
        assert_eq!(Qos::parse_token(":1:,1:,:,:,,"), Some(Qos::latched(1)));
        assert_eq!(Qos::parse_token("::,10:,:,:,,"), Some(Qos::reliable(10)));
        assert_eq!(Qos::parse_token("::,:,:,:,,"), Some(Qos::reliable(42)));
        assert_eq!(Qos::parse_token("1:2:1,10"), None);
        assert_eq!(Qos::parse_token("9::,10:,:,:,,"), None);
        assert_eq!(Qos::parse_token("::,x:,:,:,,"), None);
    }
}
