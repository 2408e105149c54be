//! Real-time priority for a setpoint thread (the node's parameter
//! `setpoint_priority`, `gaitopt bench jitter --fifo`): SCHED_FIFO where
//! the process may use it, else a clear reason and normal scheduling.

/// Highest SCHED_FIFO priority Linux accepts.
pub const MAX_FIFO_PRIORITY: u32 = 99;

/// Why the calling thread could not get SCHED_FIFO.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RealtimeError {
    /// The priority is outside 1–99.
    #[error("SCHED_FIFO priority {0} is outside 1–{MAX_FIFO_PRIORITY}")]
    Priority(u32),
    /// The kernel refused (EPERM: no CAP_SYS_NICE, an RLIMIT_RTPRIO below
    /// the priority, or a container without real-time CPU time).
    #[error("SCHED_FIFO at priority {priority} was refused ({reason}); the setpoint thread runs at normal priority (grant CAP_SYS_NICE or raise RLIMIT_RTPRIO, e.g. `ulimit -r {priority}`)")]
    Refused {
        /// The priority asked for.
        priority: u32,
        /// The OS error.
        reason: String,
    },
}

/// Put the calling thread under SCHED_FIFO at `priority` (1–99).
pub fn set_fifo(priority: u32) -> Result<(), RealtimeError> {
    if !(1..=MAX_FIFO_PRIORITY).contains(&priority) {
        return Err(RealtimeError::Priority(priority));
    }
    let param = libc::sched_param {
        sched_priority: priority as libc::c_int,
    };
    // SAFETY: pthread_self() is the calling thread, and param outlives the call.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(RealtimeError::Refused {
            priority,
            reason: std::io::Error::from_raw_os_error(rc).to_string(),
        })
    }
}

/// The calling thread's scheduling policy and priority, as
/// `SCHED_FIFO 80` or `SCHED_OTHER`.
pub fn current_policy() -> String {
    let mut policy: libc::c_int = 0;
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: both out-pointers are valid for the call.
    let rc = unsafe { libc::pthread_getschedparam(libc::pthread_self(), &mut policy, &mut param) };
    match (rc, policy) {
        (0, libc::SCHED_FIFO) => format!("SCHED_FIFO {}", param.sched_priority),
        (0, libc::SCHED_RR) => format!("SCHED_RR {}", param.sched_priority),
        (0, _) => "SCHED_OTHER".into(),
        _ => "unknown".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fifo_is_granted_or_refused_with_a_reason_never_half_set() {
        assert_eq!(set_fifo(0), Err(RealtimeError::Priority(0)));
        assert_eq!(set_fifo(100), Err(RealtimeError::Priority(100)));
        // on a thread of its own, so the test runner's threads keep theirs
        std::thread::spawn(|| match set_fifo(10) {
            Ok(()) => assert_eq!(current_policy(), "SCHED_FIFO 10"),
            Err(e) => {
                assert!(e.to_string().contains("refused"), "{e}");
                assert_eq!(current_policy(), "SCHED_OTHER");
            }
        })
        .join()
        .unwrap();
    }
}
