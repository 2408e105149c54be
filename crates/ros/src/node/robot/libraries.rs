//! The setpoint stream's gait library: its status, where a new one goes, and
//! which load is the latest.

use crate::library::{LibraryState, LibraryStatus, LoadPolicy};
use crate::msgs::DiagnosticArray;
use crate::params::NodeParams;
use crate::setpoint::{resolver_for, speed_range_mps, Control, TickStats};
use gaitopt::spec::ProblemSpec;
use gaitopt_sweep::reference::library::Library;
use gaitopt_sweep::reference::resolve::ResolveOptions;
use gaitopt_sweep::reference::units::Robot;
use ros2_client::Publisher;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tracing::{error, info, warn};

/// The gait library of the stream: its status, where it goes, and which
/// load is the latest.
pub(super) struct Libraries {
    /// The node's parameters.
    pub(super) params: NodeParams,
    /// The robot; `None`: no stream, and every load is refused.
    pub(super) robot: Option<Robot>,
    /// The library's state, as `/diagnostics` shows it.
    pub(super) status: LibraryStatus,
    /// The `/diagnostics` publisher.
    pub(super) diagnostics: Publisher<DiagnosticArray>,
    /// The setpoint thread's commands (with a robot).
    pub(super) control: Option<std::sync::mpsc::Sender<Control>>,
    /// Bumped by every `load_library` call: a load or build that finishes
    /// after a later one started is discarded (the latest request wins).
    pub(super) generation: AtomicU64,
    /// Set at shutdown: a running build stops at its next iteration.
    pub(super) cancel: Arc<AtomicBool>,
    /// Counters of the setpoint thread (with a robot).
    pub(super) stats: Option<Arc<TickStats>>,
    /// (time, published, skipped) at the last diagnostics, for the rates.
    pub(super) last_stats: Mutex<Option<(Instant, u64, u64)>>,
    /// The node's default problem, validated at start-up: a library's gaits
    /// are checked against it as requests are.
    pub(super) base_spec: ProblemSpec,
    /// Where `~/load_library` may read (`None`: `library_dir` is not set,
    /// and every remote load is refused).
    pub(super) remote: Option<LoadPolicy>,
    /// The operator's own `library` parameter: anywhere, same size limit.
    pub(super) local: LoadPolicy,
    /// Set while a `~/load_library` call loads: one at a time, the others
    /// answer busy (a load holds up to `max_library_bytes` in memory).
    pub(super) loading: std::sync::atomic::AtomicBool,
    /// The speed range of the library handed to the stream, m/s.
    pub(super) range_mps: Mutex<Option<(f64, f64)>>,
    /// The stream's watchdog: set once it has judged the setpoint thread
    /// dead or stalled past recovery (the node then stops, exit code 1).
    pub(super) fatal: tokio::sync::watch::Sender<Option<String>>,
}

impl Libraries {
    /// Set the library's state and publish it.
    pub(super) fn set(&self, s: LibraryState) {
        self.status.set(s);
        self.publish_diagnostics();
    }

    /// Hand `lib` to the stream if `generation` is still the latest; the
    /// gait count and the speed range in m/s.
    pub(super) fn install(
        &self,
        lib: Library,
        source: &str,
        generation: u64,
    ) -> Result<(usize, f64, f64), String> {
        let (Some(robot), Some(control)) = (&self.robot, &self.control) else {
            return Err(no_robot_message());
        };
        if self.generation.load(Ordering::SeqCst) != generation {
            return Err(format!(
                "library `{source}` loaded, but a later load_library request superseded it; not used"
            ));
        }
        for n in &lib.notes {
            warn!("library `{source}`: {n}");
        }
        let (lo, hi) = speed_range_mps(&lib, robot);
        let n = lib.len();
        // A switch moves the speed at most max_accel_mps2 per stride, within
        // the running library until it meets the new range: a library whose
        // range does not meet the running one could never be reached.
        let mut range = self.range_mps.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((a, b)) = *range {
            if hi < a || lo > b {
                return Err(format!(
                    "its speed range {lo:.4}–{hi:.4} m/s does not meet the running library's {a:.4}–{b:.4} m/s: the stream could not reach it within max_accel_mps2; not used"
                ));
            }
        }
        let lib = Arc::new(lib);
        let options = self.params.solve_between_speeds.then(|| ResolveOptions {
            deadline: Duration::from_secs_f64(self.params.resolve_deadline_s),
            transition_strides: self.params.transition_strides as usize,
            ..ResolveOptions::default()
        });
        let resolver = resolver_for(&lib, options);
        if control.send(Control::Library(lib, resolver)).is_err() {
            return Err("the setpoint stream has stopped".into());
        }
        *range = Some((lo, hi));
        drop(range);
        info!("gait library `{source}`: {n} gaits over {lo:.4}–{hi:.4} m/s");
        self.set(LibraryState::Ready {
            gaits: n,
            min_mps: lo,
            max_mps: hi,
            source: source.to_string(),
        });
        Ok((n, lo, hi))
    }

    /// A load or build failed: `detail` logged, `public` shown on
    /// `/diagnostics` (which anyone on the domain reads: it must not quote
    /// a file), with whether the previous library still streams.
    pub(super) fn failed(&self, detail: &str, public: String) {
        error!("{detail}");
        let still_serving = self.status.serving();
        self.set(LibraryState::Failed {
            message: public,
            still_serving,
        });
    }
}

/// Why there is no setpoint stream without a robot.
pub(super) fn no_robot_message() -> String {
    "no robot: the setpoint stream needs leg_length_m and body_mass_kg (node parameters, set at start-up); \
     the optimize_gait service and action are unaffected"
        .to_string()
}
