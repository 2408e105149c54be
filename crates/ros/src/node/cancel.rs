//! Cancel bookkeeping: the cancel flag of one request ([`Cancel`]) and the
//! set of requests in flight ([`InFlight`]) that shutdown cancels and waits
//! for.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::Notify;

/// The cancel reason of a solve whose client (service or action) is gone.
pub(super) const CLIENT_GONE: &str = "the client is gone";

/// The cancel flag of one request: the search polls the flag; the request's
/// task awaits [`Cancel::cancelled`] to reply as soon as it is set.
#[derive(Clone, Default)]
pub struct Cancel {
    inner: Arc<CancelInner>,
}

#[derive(Default)]
struct CancelInner {
    flag: Arc<AtomicBool>,
    notify: Notify,
    reason: Mutex<Option<String>>,
}

impl Cancel {
    /// Set the flag (the first reason given is kept) and wake the waiters.
    pub fn cancel(&self, reason: &str) {
        if let Ok(mut r) = self.inner.reason.lock() {
            if r.is_none() {
                *r = Some(reason.to_string());
            }
        }
        self.inner.flag.store(true, Ordering::SeqCst);
        self.inner.notify.notify_waiters();
    }

    /// Whether the flag is set.
    pub fn is_cancelled(&self) -> bool {
        self.inner.flag.load(Ordering::SeqCst)
    }

    /// Why it was cancelled.
    pub fn reason(&self) -> String {
        self.inner
            .reason
            .lock()
            .ok()
            .and_then(|r| r.clone())
            .unwrap_or_else(|| "cancelled".into())
    }

    /// The flag the search polls.
    pub fn flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.inner.flag)
    }

    /// Resolves once the flag is set.
    pub async fn cancelled(&self) {
        loop {
            let notified = self.inner.notify.notified();
            tokio::pin!(notified);
            // registered before the check, so a cancel between the check and
            // the await still wakes us
            notified.as_mut().enable();
            if self.is_cancelled() {
                return;
            }
            notified.await;
        }
    }

    /// Whether it was cancelled because its client is gone (its reply could
    /// not be delivered).
    pub(super) fn client_gone(&self) -> bool {
        self.is_cancelled() && self.reason() == CLIENT_GONE
    }
}

/// Requests in flight (service calls and action goals), so that shutdown can
/// cancel them and wait for their replies.
#[derive(Default)]
pub(super) struct InFlight {
    next: AtomicU64,
    map: Mutex<HashMap<u64, Cancel>>,
    changed: Notify,
    /// Set at shutdown: new requests are answered `cancelled` at once.
    closing: AtomicBool,
}

/// Removes its request from [`InFlight`] when dropped (reply sent or task ended).
pub(super) struct InFlightGuard {
    inflight: Arc<InFlight>,
    id: u64,
}

impl Drop for InFlightGuard {
    fn drop(&mut self) {
        if let Ok(mut m) = self.inflight.map.lock() {
            m.remove(&self.id);
        }
        self.inflight.changed.notify_waiters();
    }
}

impl InFlight {
    /// Count `cancel`'s request in until the guard drops; during shutdown it
    /// is cancelled at once.
    pub(super) fn register(self: &Arc<Self>, cancel: &Cancel) -> InFlightGuard {
        let id = self.next.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut m) = self.map.lock() {
            m.insert(id, cancel.clone());
        }
        if self.closing.load(Ordering::SeqCst) {
            cancel.cancel("the node is shutting down");
        }
        InFlightGuard {
            inflight: Arc::clone(self),
            id,
        }
    }

    /// Cancel every request in flight, and every later one as it registers.
    pub(super) fn cancel_all(&self, reason: &str) {
        self.closing.store(true, Ordering::SeqCst);
        let all: Vec<Cancel> = self
            .map
            .lock()
            .map(|m| m.values().cloned().collect())
            .unwrap_or_default();
        for c in all {
            c.cancel(reason);
        }
    }

    /// How many requests are in flight.
    pub(super) fn len(&self) -> usize {
        self.map.lock().map(|m| m.len()).unwrap_or(0)
    }

    /// Wait until no request is in flight, at most `limit`.
    pub(super) async fn drained(&self, limit: Duration) -> bool {
        let until = tokio::time::Instant::now() + limit;
        loop {
            let changed = self.changed.notified();
            tokio::pin!(changed);
            changed.as_mut().enable();
            if self.len() == 0 {
                return true;
            }
            if tokio::time::timeout_at(until, changed).await.is_err() {
                return self.len() == 0;
            }
        }
    }
}
