//! Reply delivery: a reply is written only once the client can receive it,
//! and a client that is gone is noticed, by reading rustdds's discovery
//! database. This is a workaround, kept here so that it can be removed in
//! one place.
//!
//! # The DDS behaviour it works around
//!
//! A ROS 2 service is two DDS topics, `rq/<service>Request` and
//! `rr/<service>Reply`. A client's request writer and its reply reader are
//! announced separately (SEDP), so the node can receive a request before it
//! has discovered the same client's reply reader. The reply writer is
//! reliable and volatile (rclpy's service QoS), and a volatile writer sends a
//! sample only to the readers it has matched when the sample is written: a
//! reply written before the match reaches the client on a later heartbeat at
//! best, or never: without the wait, an action client sometimes never learnt
//! that its goal was accepted (2 of ~28 runs of
//! `test_action_feedback_and_result` waited 10 s for the acceptance).
//! rmw_fastrtps_cpp has the same race and also waits, in `rmw_send_response`,
//! for the client's reply reader before it writes.
//!
//! The second half: a client that was killed never cancels and never asks
//! for its result. Its solve would hold a concurrency slot until it ended by
//! itself (minutes for the largest allowed request). Its reply reader
//! disappears from discovery when its participant's lease runs out, which
//! tells the node that no reply can be delivered any more.
//!
//! # How
//!
//! ros2-client's `Server` does not expose its reply writer, so neither its
//! matched readers nor its publication-matched events are available. Instead,
//! [`Delivery`] polls [`DomainParticipant::discovered_readers`] for a reader
//! on the reply topic whose GUID prefix (the participant) is the one of the
//! request's writer (`RmwRequestId::writer_gid`): a client's request writer
//! and reply reader live in the same participant. This relies on the ROS
//! wire names of the reply topics ([`ReplyTopics`]). Two clients of one
//! service in one participant are not told apart: the second is taken as
//! matched once the first is.
//!
//! # What would let it be removed
//!
//! A ros2-client `Server` (and action server) that either waits for the
//! requesting client's reply reader before writing its reply, as rmw_fastrtps
//! does, or exposes its reply writer's matched subscriptions and
//! publication-matched status (rustdds's `DataWriter` has both). With the
//! latter, "gone" is the loss of the matched reader, without polling.

use ros2_client::RmwRequestId;
use rustdds::{DomainParticipant, GUID};
use std::collections::HashSet;
use std::sync::Mutex;
use std::time::{Duration, Instant};
use tracing::warn;

/// How often a running service request or action goal checks that its
/// client can still receive the reply.
const CLIENT_CHECK_PERIOD: Duration = Duration::from_millis(200);

/// How many known clients trigger a prune of those no longer discovered.
const KNOWN_CLIENTS_PRUNE: usize = 256;

/// How often a wait for a reply reader looks at discovery again.
const POLL: Duration = Duration::from_millis(2);

/// The DDS reply topics of the node's services, whose readers are the
/// clients.
#[derive(Debug, Clone)]
pub(super) struct ReplyTopics {
    /// `rr/<service>Reply` of `optimize_gait`.
    pub service: String,
    /// `rr/<action>/_action/send_goalReply`: an action client's presence.
    pub goal: String,
    /// `rr/<action>/_action/get_resultReply`.
    pub result: String,
    /// `rr/<load_library>Reply`.
    pub load_library: String,
}

impl ReplyTopics {
    /// The reply topics of the service `service`, the action `action` and
    /// the library service `load_library` (full ROS names).
    pub(super) fn new(service: &str, action: &str, load_library: &str) -> Self {
        ReplyTopics {
            service: format!("rr{service}Reply"),
            goal: format!("rr{action}/_action/send_goalReply"),
            result: format!("rr{action}/_action/get_resultReply"),
            load_library: format!("rr{load_library}Reply"),
        }
    }
}

/// The reply readers this node has seen, on its participant's discovery.
pub(super) struct Delivery {
    participant: DomainParticipant,
    /// Longest wait for a reply reader (`reply_match_timeout_s`).
    limit: Duration,
    /// (reply topic, client participant) whose reply reader has been seen:
    /// their later replies need no wait.
    known_clients: Mutex<HashSet<(String, [u8; 12])>>,
}

/// The GUID prefix of the participant that sent `req`.
fn client_key(req: &RmwRequestId) -> [u8; 12] {
    let mut key = [0u8; 12];
    key.copy_from_slice(&req.writer_gid.as_bytes()[..12]);
    key
}

impl Delivery {
    /// Delivery on `participant`'s discovery, waiting at most `limit`.
    pub(super) fn new(participant: DomainParticipant, limit: Duration) -> Self {
        Delivery {
            participant,
            limit,
            known_clients: Mutex::new(HashSet::new()),
        }
    }

    /// Wait (at most `reply_match_timeout_s`) until our participant has
    /// discovered the reader on `reply_topic` of the client that sent `req`,
    /// so that the reply is not written before the reply writer matched it.
    /// Returns how long it waited; after the limit it gives up with a
    /// warning and the reply is written anyway.
    pub(super) async fn wait_for_reply_reader(
        &self,
        req: &RmwRequestId,
        reply_topic: &str,
    ) -> Duration {
        let t0 = Instant::now();
        let prefix = GUID::from(req.writer_gid).prefix;
        let known = (reply_topic.to_string(), client_key(req));
        if self.known_clients.lock().is_ok_and(|k| k.contains(&known)) {
            return Duration::ZERO;
        }
        loop {
            let readers = self.participant.discovered_readers();
            let found = readers.iter().any(|r| {
                r.reader_proxy.remote_reader_guid.prefix == prefix
                    && r.subscription_topic_data.topic_name == reply_topic
            });
            if found {
                if let Ok(mut k) = self.known_clients.lock() {
                    if k.len() >= KNOWN_CLIENTS_PRUNE {
                        // clients that left between requests: else one entry
                        // stayed per client ever seen (`ros2 service call`
                        // is a new participant per call)
                        k.retain(|(topic, key)| {
                            readers.iter().any(|r| {
                                r.reader_proxy.remote_reader_guid.prefix.as_ref() == &key[..]
                                    && &r.subscription_topic_data.topic_name == topic
                            })
                        });
                    }
                    k.insert(known);
                }
                // discovery hands the reader to the writer through a channel
                tokio::time::sleep(POLL).await;
                return t0.elapsed();
            }
            if t0.elapsed() >= self.limit {
                warn!(
                    "reply reader of client {prefix:?} not discovered within {:?}; replying anyway",
                    self.limit
                );
                return t0.elapsed();
            }
            tokio::time::sleep(POLL).await;
        }
    }

    /// Whether the reader on `reply_topic` of the client that sent `req` is
    /// discovered now.
    fn reply_reader_present(&self, req: &RmwRequestId, reply_topic: &str) -> bool {
        let prefix = GUID::from(req.writer_gid).prefix;
        self.participant.discovered_readers().iter().any(|r| {
            r.reader_proxy.remote_reader_guid.prefix == prefix
                && r.subscription_topic_data.topic_name == reply_topic
        })
    }

    /// Resolves when the client of `req`, whose reader on `reply_topic` had
    /// been discovered, has lost it (the client was destroyed or killed and
    /// its participant's lease ran out): its reply can no longer be delivered.
    /// `reply_topic` is the service's reply topic, or for an action goal the
    /// action's `send_goal` reply topic.
    pub(super) async fn client_gone(&self, req: &RmwRequestId, reply_topic: &str) {
        let mut seen = false;
        loop {
            let present = self.reply_reader_present(req, reply_topic);
            if present {
                seen = true;
            } else if seen {
                if let Ok(mut k) = self.known_clients.lock() {
                    k.remove(&(reply_topic.to_string(), client_key(req)));
                }
                return;
            }
            tokio::time::sleep(CLIENT_CHECK_PERIOD).await;
        }
    }
}
