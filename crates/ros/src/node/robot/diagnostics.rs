//! `/diagnostics`: the gait library's status and the setpoint stream's rate
//! and missed deadlines, published on every change and once a second (so a
//! late subscriber sees the state). The once-a-second pass is also the
//! stream's watchdog: a stalled setpoint thread is ERROR, one that is
//! starting STALE, and a dead one (or a stall past
//! [`crate::setpoint::FATAL_AFTER`]) stops the node with exit code 1.

use super::libraries::{no_robot_message, Libraries};
use crate::msgs::{DiagnosticArray, DiagnosticStatus, Header, KeyValue, Time};
use crate::setpoint::Health;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tracing::{debug, error};

/// Publish the diagnostics once a second, until the task is aborted.
pub(super) async fn every_second(libs: Arc<Libraries>) {
    let mut tick = tokio::time::interval(Duration::from_secs(1));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    loop {
        tick.tick().await;
        libs.publish_diagnostics();
        if let Some(stats) = &libs.stats {
            let h = stats.health(Instant::now());
            if h.fatal() && libs.fatal.borrow().is_none() {
                let why = match h {
                    Health::Dead(why) => format!("the setpoint thread has stopped: {why}"),
                    Health::Stalled { quiet, .. } => {
                        format!("the setpoint thread has published nothing for {quiet:.1?}")
                    }
                    _ => unreachable!("only a dead or stalled stream is fatal"),
                };
                error!("{why}; stopping the node");
                let _ = libs.fatal.send(Some(why));
            }
        }
    }
}

impl Libraries {
    /// Publish the library's and the stream's status.
    pub(super) fn publish_diagnostics(&self) {
        let msg = DiagnosticArray {
            header: Header {
                stamp: Time::now(),
                frame_id: String::new(),
            },
            status: vec![self.status.diagnostic(), self.stream_diagnostic()],
        };
        if let Err(e) = self.diagnostics.publish(msg) {
            debug!("publishing /diagnostics failed: {e:?}");
        }
    }

    /// The setpoint thread's rate and missed deadlines since the last call.
    fn stream_diagnostic(&self) -> DiagnosticStatus {
        let kv = |k: &str, v: String| KeyValue {
            key: k.into(),
            value: v,
        };
        let mut d = DiagnosticStatus {
            level: DiagnosticStatus::OK,
            name: "gaitopt: setpoint stream".into(),
            message: String::new(),
            hardware_id: self.status.diagnostic().hardware_id,
            values: Vec::new(),
        };
        let Some(stats) = &self.stats else {
            d.level = DiagnosticStatus::WARN;
            d.message = no_robot_message();
            return d;
        };
        let now = Instant::now();
        let published = stats.published.load(Ordering::Relaxed);
        let skipped = stats.skipped.load(Ordering::Relaxed);
        let last = self
            .last_stats
            .lock()
            .ok()
            .and_then(|mut g| g.replace((now, published, skipped)));
        let (rate, missed) = match last {
            Some((t, p, s)) if now > t => {
                let dt = now.duration_since(t).as_secs_f64();
                ((published - p) as f64 / dt, skipped - s)
            }
            _ => (0.0, 0),
        };
        let handed = self.range_mps.lock().map(|r| r.is_some()).unwrap_or(false);
        match stats.health(now) {
            Health::Dead(why) => {
                d.level = DiagnosticStatus::ERROR;
                d.message = format!("the setpoint thread has stopped ({why}): no setpoints");
            }
            Health::Stalled { quiet, .. } => {
                d.level = DiagnosticStatus::ERROR;
                d.message = format!(
                    "stalled: no setpoint for {quiet:.1?} (rate_hz {})",
                    self.params.rate_hz
                );
            }
            Health::Waiting if handed => {
                d.level = DiagnosticStatus::STALE;
                d.message = "starting: the stream has a library but has not ticked yet".into();
            }
            Health::Waiting => d.message = "waiting for a gait library".into(),
            Health::Running if published == 0 => {
                d.level = DiagnosticStatus::STALE;
                d.message = "starting: no setpoint published yet".into();
            }
            Health::Running => {
                d.message = format!(
                    "{rate:.1} Hz (rate_hz {}), {missed} deadline(s) missed since the last report",
                    self.params.rate_hz
                );
                if missed > 0 {
                    d.level = DiagnosticStatus::WARN;
                }
                let failures = stats.lookup_failures.load(Ordering::Relaxed);
                if failures > 0 {
                    d.level = DiagnosticStatus::WARN;
                    let last = stats.last_lookup_error.lock().ok().and_then(|g| g.clone());
                    d.message = format!(
                        "{}; {failures} gait lookup(s) failed, the last: {}",
                        d.message,
                        last.unwrap_or_default()
                    );
                }
            }
        }
        let fallbacks = stats.transition_fallbacks.load(Ordering::Relaxed);
        if fallbacks > 0
            && d.level == DiagnosticStatus::OK
            && matches!(stats.health(now), Health::Running)
        {
            d.message = format!(
                "{}; {fallbacks} speed change(s) fell back to the rate-limited periodic change (no transition in time)",
                d.message
            );
        }
        let (scheduling, refused) = stats
            .scheduling
            .lock()
            .map(|g| g.clone())
            .unwrap_or_default();
        if let (Some(why), DiagnosticStatus::OK | DiagnosticStatus::WARN) = (&refused, d.level) {
            d.level = DiagnosticStatus::WARN;
            d.message = format!("{}; setpoint_priority: {why}", d.message);
        }
        d.values = vec![
            kv("rate_hz", format!("{rate:.3}")),
            kv("scheduling", scheduling),
            kv("published", published.to_string()),
            kv("missed_deadlines", skipped.to_string()),
            kv("resyncs", stats.resyncs.load(Ordering::Relaxed).to_string()),
            kv(
                "lookup_failures",
                stats.lookup_failures.load(Ordering::Relaxed).to_string(),
            ),
            kv(
                "library_switch_pending",
                stats.switch_pending.load(Ordering::Relaxed).to_string(),
            ),
            kv(
                "transitions",
                stats.transitions.load(Ordering::Relaxed).to_string(),
            ),
            kv("transition_fallbacks", fallbacks.to_string()),
            kv(
                "last_transition_fallback",
                stats
                    .last_transition_fallback
                    .lock()
                    .ok()
                    .and_then(|g| g.clone())
                    .unwrap_or_default(),
            ),
        ];
        d
    }
}
