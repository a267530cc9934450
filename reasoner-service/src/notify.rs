//! systemd's service notifications (`Type=notify`, `WatchdogSec=`): `READY=1` once the serve
//! loop runs, `WATCHDOG=1` at half the watchdog interval while [`Health::check`] passes (a
//! stalled loop or a closed session stops them, and systemd restarts the service), `STATUS=`
//! lines for `systemctl status`, and `STOPPING=1` on the way out.
//!
//! Nothing is sent when `$NOTIFY_SOCKET` is unset (not started by systemd), and the watchdog
//! only runs when `$WATCHDOG_USEC` is set for this process (`$WATCHDOG_PID`, if set, must be
//! its pid), as `sd_notify(3)` and `sd_watchdog_enabled(3)` describe.

use crate::health::Health;
use sd_notify::NotifyState;
use std::sync::Arc;
use std::time::Duration;

fn send(states: &[NotifyState<'_>]) {
    if let Err(e) = sd_notify::notify(states) {
        tracing::warn!("could not notify systemd: {e}");
    }
}

/// `STOPPING=1`: the service is on its way out (nothing when not started by systemd).
pub fn stopping() {
    send(&[NotifyState::Stopping]);
}

/// Sends systemd the service's readiness, then watchdog keep-alives and status changes, until
/// dropped or aborted (the caller then sends [`stopping`]); returns at once when not started
/// by systemd.
pub async fn notify_systemd(health: Arc<Health>) {
    if std::env::var_os("NOTIFY_SOCKET").is_none() {
        return;
    }
    let watchdog = sd_notify::watchdog_enabled();
    // Readiness: poll until the serve loop runs (it takes the Zenoh session's open time).
    let mut poll = tokio::time::interval(Duration::from_millis(50));
    let summary = loop {
        poll.tick().await;
        if let Ok(summary) = health.check() {
            break summary;
        }
    };
    send(&[NotifyState::Ready, NotifyState::Status(&summary)]);
    match watchdog {
        Some(w) => tracing::info!(
            interval_ms = w.as_millis() as u64,
            "systemd notified: ready, watchdog on"
        ),
        None => tracing::info!("systemd notified: ready"),
    }
    let period =
        watchdog.map_or(Duration::from_secs(5), |w| (w / 2).max(Duration::from_millis(10)));
    let mut tick = tokio::time::interval(period);
    let mut last_status = summary;
    loop {
        tick.tick().await;
        match health.check() {
            Ok(summary) => {
                let status = (summary != last_status).then_some(summary.as_str());
                match (watchdog.is_some(), status) {
                    (true, Some(s)) => send(&[NotifyState::Watchdog, NotifyState::Status(s)]),
                    (true, None) => send(&[NotifyState::Watchdog]),
                    (false, Some(s)) => send(&[NotifyState::Status(s)]),
                    (false, None) => {}
                }
                last_status = summary;
            }
            Err(reason) => {
                // No keep-alive: past WatchdogSec systemd restarts the service.
                tracing::warn!("unhealthy, no watchdog keep-alive sent: {reason}");
                if reason != last_status {
                    send(&[NotifyState::Status(&reason)]);
                    last_status = reason;
                }
            }
        }
    }
}
