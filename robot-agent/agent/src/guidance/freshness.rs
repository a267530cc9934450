//! How old a reasoner path may be before it is no longer followed.

use std::time::Duration;

/// Staleness bounds of a reasoner path, measured on the robot's clock from its arrival
/// (`[guidance]` in the planner TOML).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuidanceConfig {
    /// Oldest usable path, milliseconds.
    pub stale_ms: u64,
    /// Oldest usable path, decisions.
    pub stale_decisions: u64,
}

impl Default for GuidanceConfig {
    fn default() -> Self {
        Self { stale_ms: 10_000, stale_decisions: 60 }
    }
}

/// Why a path is stale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Staleness {
    /// Older than `stale_ms`.
    #[error("path is {0} ms old")]
    Time(u64),
    /// Older than `stale_decisions`.
    #[error("path is {0} decisions old")]
    Decisions(u64),
}

impl GuidanceConfig {
    /// `Ok` when a path of this age may still be followed.
    pub fn check(&self, age: Duration, decisions: u64) -> Result<(), Staleness> {
        let ms = age.as_millis() as u64;
        if ms > self.stale_ms {
            return Err(Staleness::Time(ms));
        }
        if decisions > self.stale_decisions {
            return Err(Staleness::Decisions(decisions));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_go_stale_by_time_or_by_decisions() {
        let c = GuidanceConfig { stale_ms: 100, stale_decisions: 5 };
        assert!(c.check(Duration::from_millis(50), 5).is_ok());
        assert_eq!(c.check(Duration::from_millis(101), 0), Err(Staleness::Time(101)));
        assert_eq!(c.check(Duration::from_millis(1), 6), Err(Staleness::Decisions(6)));
    }
}
