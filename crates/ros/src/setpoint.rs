//! The setpoint stream of the node: a dedicated thread that, at
//! `rate_hz`, advances the [`Stream`] by the elapsed monotonic time and
//! publishes a [`GaitSetpoint`] on `~/setpoint` (and a [`SetpointMessage`]
//! on shared memory with `publish_setpoint_shm`).
//!
//! # Timing
//!
//! The thread sleeps until absolute deadlines `start + k·period` (never
//! `sleep(period)`, which would add the loop's own run time to every tick and
//! drift). A tick that is late past the next deadline skips the missed ones
//! (counted in [`TickStats::skipped`]) rather than bursting. The stream is
//! advanced by the measured `Instant` difference since the previous tick, not
//! the nominal period, so the phase follows real time however late a tick is,
//! and over minutes neither the rate nor the phase drifts.
//!
//! Commands (`cmd_vel`) and new libraries reach the thread over a channel, so
//! the [`Stream`] is owned by one thread and never locked.
//!
//! # Watchdog
//!
//! The thread stamps [`TickStats`] on every tick; [`TickStats::health`]
//! judges from the stamps whether it is waiting for a library, starting,
//! running, stalled or dead (a panic), and the node's diagnostics report
//! that and stop the node when the stream cannot recover. Stopping the
//! thread waits for it at most [`JOIN_TIMEOUT`].

use super::msgs::{GaitSetpoint, Header, LegSetpoint as LegMsg, Time, Vector3};
use gaitopt_shm::setpoint::{SetpointMessage, SetpointPublisher, Stamp};
use gaitopt_sweep::reference::library::Library;
use gaitopt_sweep::reference::resolve::{ResolveOptions, Resolver};
use gaitopt_sweep::reference::stream::{CommandOutcome, Setpoint, Stream};
use gaitopt_sweep::reference::units::Robot;
use ros2_client::Publisher;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use tracing::{debug, error, info, warn};

/// Longest wait for the setpoint thread to end when it is stopped; a thread
/// that does not end by then is left behind (the process is exiting).
pub const JOIN_TIMEOUT: Duration = Duration::from_secs(1);

/// A running stream without a tick for this long is stalled (ERROR).
pub const STALL_AFTER: Duration = Duration::from_secs(1);

/// A stall this long, or a dead thread, stops the node (exit code 1): a
/// robot must not take a frozen setpoint for a valid one.
pub const FATAL_AFTER: Duration = Duration::from_secs(10);

/// What the setpoint thread is told.
pub enum Control {
    /// A `cmd_vel` speed, m/s (any value: the stream decides).
    Command(f64),
    /// A new library, and the resolver of the strides between its speeds
    /// (built by the sender: the setpoint thread starts no thread); the
    /// stream switches at its next stride boundary.
    Library(Arc<Library>, Option<Arc<Resolver>>),
    /// End the thread.
    Stop,
}

/// Settings of the setpoint thread.
#[derive(Debug, Clone)]
pub struct StreamSettings {
    /// The robot.
    pub robot: Robot,
    /// Publication rate, Hz.
    pub rate_hz: f64,
    /// Speed-change limit, m/s².
    pub max_accel_mps2: f64,
    /// Start speed before any command, m/s; 0 = the library's slowest.
    pub initial_speed_mps: f64,
    /// `header.frame_id`.
    pub frame_id: String,
    /// SCHED_FIFO priority of the thread; 0 = normal scheduling.
    pub priority: u32,
}

/// The resolver of `lib` when strides between its speeds are solved
/// (`options`; None: blended) and it holds its problem; else None, logged.
pub fn resolver_for(lib: &Arc<Library>, options: Option<ResolveOptions>) -> Option<Arc<Resolver>> {
    match Resolver::for_library(Arc::clone(lib), options?) {
        Ok(r) => Some(Arc::new(r)),
        Err(e) => {
            info!("strides between library speeds are blended: {e}");
            None
        }
    }
}

/// Counters of the setpoint thread, readable from anywhere.
#[derive(Debug)]
pub struct TickStats {
    /// Setpoints published.
    pub published: AtomicU64,
    /// Deadlines missed (the thread was late past the next one).
    pub skipped: AtomicU64,
    /// Ticks that dropped whole strides to stay bounded
    /// ([`Stream::resyncs`]).
    pub resyncs: AtomicU64,
    /// Failed lookups of a next stride's gait ([`Stream::lookup_failures`]).
    pub lookup_failures: AtomicU64,
    /// The last lookup failure, for the diagnostics.
    pub last_lookup_error: Mutex<Option<String>>,
    /// Transitions played ([`Stream::transitions`]).
    pub transitions: AtomicU64,
    /// Speed changes that fell back to the rate-limited periodic change.
    pub transition_fallbacks: AtomicU64,
    /// Why the last one fell back.
    pub last_transition_fallback: Mutex<Option<String>>,
    /// Whether a new library waits for the speed to reach its range.
    pub switch_pending: AtomicBool,
    /// Whether the stream runs (it has had a library).
    pub running: AtomicBool,
    /// Set when the thread has ended; with `panic`, by a panic.
    pub finished: AtomicBool,
    /// The panic message of a thread that died.
    pub panic: Mutex<Option<String>>,
    /// The thread's scheduling (`SCHED_FIFO 80`, `SCHED_OTHER`), and why a
    /// real-time priority asked for was refused, if it was.
    pub scheduling: Mutex<(String, Option<String>)>,
    /// The last tick, in ns since `epoch`.
    last_tick_ns: AtomicU64,
    /// The tick period, ns: a wait of up to a period is no stall.
    pub period_ns: AtomicU64,
    epoch: Instant,
}

impl Default for TickStats {
    fn default() -> Self {
        TickStats {
            published: AtomicU64::new(0),
            skipped: AtomicU64::new(0),
            resyncs: AtomicU64::new(0),
            lookup_failures: AtomicU64::new(0),
            last_lookup_error: Mutex::new(None),
            transitions: AtomicU64::new(0),
            transition_fallbacks: AtomicU64::new(0),
            last_transition_fallback: Mutex::new(None),
            switch_pending: AtomicBool::new(false),
            running: AtomicBool::new(false),
            finished: AtomicBool::new(false),
            panic: Mutex::new(None),
            scheduling: Mutex::new((String::new(), None)),
            last_tick_ns: AtomicU64::new(0),
            period_ns: AtomicU64::new(0),
            epoch: Instant::now(),
        }
    }
}

/// What the watchdog makes of the setpoint thread.
#[derive(Debug, Clone, PartialEq)]
pub enum Health {
    /// No library yet: nothing to stream.
    Waiting,
    /// Ticking.
    Running,
    /// Running, but no tick for this long; past recovery when the stall
    /// has lasted [`FATAL_AFTER`] (beyond two periods).
    Stalled {
        /// Time since the last tick.
        quiet: Duration,
        /// Whether the node must stop.
        fatal: bool,
    },
    /// The thread has ended by itself (a panic): the reason.
    Dead(String),
}

impl Health {
    /// Whether the node must stop: the stream cannot recover.
    pub fn fatal(&self) -> bool {
        match self {
            Health::Dead(_) => true,
            Health::Stalled { fatal, .. } => *fatal,
            _ => false,
        }
    }
}

impl TickStats {
    /// Stamp a tick at `now`.
    pub fn tick(&self, now: Instant) {
        let ns = now.saturating_duration_since(self.epoch).as_nanos();
        self.last_tick_ns
            .store(u64::try_from(ns).unwrap_or(u64::MAX), Ordering::Relaxed);
    }

    /// The thread's health at `now`.
    pub fn health(&self, now: Instant) -> Health {
        if self.finished.load(Ordering::SeqCst) {
            let why = self
                .panic
                .lock()
                .ok()
                .and_then(|p| p.clone())
                .unwrap_or_else(|| "it ended".into());
            return Health::Dead(why);
        }
        if !self.running.load(Ordering::SeqCst) {
            return Health::Waiting;
        }
        let last = self.epoch + Duration::from_nanos(self.last_tick_ns.load(Ordering::Relaxed));
        let quiet = now.saturating_duration_since(last);
        let allowance = 2 * Duration::from_nanos(self.period_ns.load(Ordering::Relaxed));
        if quiet >= STALL_AFTER + allowance {
            Health::Stalled {
                quiet,
                fatal: quiet >= FATAL_AFTER + allowance,
            }
        } else {
            Health::Running
        }
    }
}

/// At most one message per `period` (per key): clamped-command warnings
/// would otherwise flood the log at the rate of the commands.
#[derive(Debug)]
pub struct Throttle {
    period: Duration,
    last: Option<Instant>,
    suppressed: u64,
}

impl Throttle {
    /// A throttle that lets one message through per `period`.
    pub fn new(period: Duration) -> Self {
        Throttle {
            period,
            last: None,
            suppressed: 0,
        }
    }

    /// `Some(n)` when a message may go out now (`n` were suppressed since
    /// the last one), `None` when it must be dropped.
    pub fn pass(&mut self, now: Instant) -> Option<u64> {
        match self.last {
            Some(t) if now.saturating_duration_since(t) < self.period => {
                self.suppressed += 1;
                None
            }
            _ => {
                self.last = Some(now);
                Some(std::mem::take(&mut self.suppressed))
            }
        }
    }
}

/// The running setpoint thread.
pub struct SetpointThread {
    tx: Sender<Control>,
    handle: Option<JoinHandle<()>>,
    /// Told when the thread ends, so that a stop can wait with a timeout.
    done: Receiver<()>,
    /// Its counters.
    pub stats: Arc<TickStats>,
}

impl SetpointThread {
    /// Start the thread. It publishes nothing until it gets a library.
    pub fn start(
        settings: StreamSettings,
        ros: Publisher<GaitSetpoint>,
        shm: Option<SetpointPublisher>,
    ) -> std::io::Result<Self> {
        let (tx, rx) = std::sync::mpsc::channel();
        let (done_tx, done) = std::sync::mpsc::channel();
        let stats = Arc::new(TickStats::default());
        let st = Arc::clone(&stats);
        let handle = std::thread::Builder::new()
            .name("gaitopt-setpoint".into())
            .spawn(move || {
                let s2 = Arc::clone(&st);
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run(settings, ros, shm, rx, s2)
                }));
                if let Err(p) = r {
                    let why = p
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| p.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "a panic".into());
                    error!("the setpoint thread died: {why}");
                    if let Ok(mut g) = st.panic.lock() {
                        *g = Some(format!("panicked: {why}"));
                    }
                }
                st.finished.store(true, Ordering::SeqCst);
                let _ = done_tx.send(());
            })?;
        Ok(SetpointThread {
            tx,
            handle: Some(handle),
            done,
            stats,
        })
    }

    /// A sender of [`Control`]s to the thread.
    pub fn sender(&self) -> Sender<Control> {
        self.tx.clone()
    }
}

impl Drop for SetpointThread {
    /// Stop the thread and join it, waiting at most [`JOIN_TIMEOUT`]: a
    /// thread stuck in a tick must not hold the node's shutdown.
    fn drop(&mut self) {
        let _ = self.tx.send(Control::Stop);
        let ended = !matches!(
            self.done.recv_timeout(JOIN_TIMEOUT),
            Err(RecvTimeoutError::Timeout)
        );
        if let Some(h) = self.handle.take() {
            if ended {
                let _ = h.join();
            } else {
                warn!("the setpoint thread did not stop within {JOIN_TIMEOUT:?}; leaving it");
            }
        }
    }
}

/// The deadline after `now`: the first `start + k·period` later than `now`
/// (so a late tick skips the deadlines it missed), and how many it skipped
/// past `next`.
pub fn next_deadline(
    start: Instant,
    period: Duration,
    next: Instant,
    now: Instant,
) -> (Instant, u64) {
    if now < next {
        return (next, 0);
    }
    let p = period.as_nanos().max(1);
    let k_next = next.saturating_duration_since(start).as_nanos() / p;
    let k_now = now.saturating_duration_since(start).as_nanos() / p;
    let k = k_now + 1;
    let skipped = (k - k_next).saturating_sub(1) as u64;
    let at = start + Duration::from_nanos(u64::try_from(k * p).unwrap_or(u64::MAX));
    (at, skipped)
}

fn wall_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

fn time_of(ns: u64) -> Time {
    Time {
        sec: i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX),
        nanosec: (ns % 1_000_000_000) as u32,
    }
}

/// The ROS message of `sp`.
pub fn setpoint_message(sp: &Setpoint, stamp_ns: u64, frame_id: &str, kneed: bool) -> GaitSetpoint {
    let leg = |i: usize| {
        let l = &sp.legs[i];
        LegMsg {
            force: l.force_n.into(),
            leg_length: l.leg_length_m,
            foot_position: l.foot_position_m.into(),
            contact: l.contact,
            knee_angle: l.knee_angle_rad,
            knee_velocity: l.knee_velocity_radps,
            knee_moment: l.knee_moment_nm,
        }
    };
    GaitSetpoint {
        header: Header {
            stamp: time_of(stamp_ns),
            frame_id: frame_id.to_string(),
        },
        stride_index: sp.stride_index,
        phase: sp.phase,
        gait_class: sp.gait_class.name().to_string(),
        source: sp.source.name().to_string(),
        kneed,
        commanded_speed: sp.commanded_speed_mps,
        actual_speed: sp.actual_speed_mps,
        stride_length: sp.stride_length_m,
        stride_period: sp.stride_period_s,
        com_position: Vector3::from(sp.com_position_m),
        com_velocity: Vector3::from(sp.com_velocity_mps),
        com_acceleration: Vector3::from(sp.com_acceleration_mps2),
        legs: [leg(0), leg(1)],
    }
}

/// The speed range of `lib` in m/s.
pub fn speed_range_mps(lib: &Library, robot: &Robot) -> (f64, f64) {
    let (a, b) = lib.speed_range();
    (a * robot.velocity_mps(), b * robot.velocity_mps())
}

struct State {
    settings: StreamSettings,
    stream: Option<Stream>,
    /// The last command before there was a stream.
    pending: Option<f64>,
    clamp_warn: Throttle,
    nan_warn: Throttle,
}

impl State {
    fn handle(&mut self, c: Control) -> bool {
        match c {
            Control::Stop => return false,
            Control::Command(v) => self.command(v),
            Control::Library(lib, resolver) => self.library(lib, resolver),
        }
        true
    }

    fn command(&mut self, v: f64) {
        let now = Instant::now();
        let Some(stream) = self.stream.as_mut() else {
            if v.is_finite() {
                info!("cmd_vel {v} m/s before any gait library is loaded: the stream starts at it (clamped to the library's range)");
                self.pending = Some(v);
            } else if let Some(n) = self.nan_warn.pass(now) {
                warn!("cmd_vel linear.x = {v} is not a finite speed: ignored ({n} more not shown)");
            }
            return;
        };
        match stream.command(v) {
            CommandOutcome::Accepted => debug!("cmd_vel {v} m/s accepted"),
            CommandOutcome::Clamped { from, to } => {
                if let Some(n) = self.clamp_warn.pass(now) {
                    warn!(
                        "cmd_vel linear.x = {from} m/s is outside the gait library's speed range: clamped to {to} m/s (at most one such warning per second; {n} not shown)"
                    );
                }
            }
            CommandOutcome::IgnoredNotFinite => {
                if let Some(n) = self.nan_warn.pass(now) {
                    warn!("cmd_vel linear.x = {v} is not a finite speed: ignored, the stream keeps its command (at most one such warning per second; {n} not shown)");
                }
            }
        }
    }

    fn library(&mut self, lib: Arc<Library>, resolver: Option<Arc<Resolver>>) {
        if let Some(s) = self.stream.as_mut() {
            info!(
                "new gait library ({} gaits): the stream switches at the next stride boundary",
                lib.len()
            );
            s.set_library_and_resolver(lib, resolver);
            return;
        }
        let (lo, hi) = speed_range_mps(&lib, &self.settings.robot);
        let v0 = self
            .pending
            .or((self.settings.initial_speed_mps > 0.0).then_some(self.settings.initial_speed_mps))
            .unwrap_or(lo)
            .clamp(lo, hi);
        match Stream::new(
            Arc::clone(&lib),
            self.settings.robot,
            self.settings.max_accel_mps2,
            v0,
        ) {
            Ok(mut s) => {
                s.set_resolver(resolver);
                info!(
                    "setpoint stream started at {v0:.4} m/s ({} gaits over {lo:.4}–{hi:.4} m/s), {} Hz",
                    lib.len(),
                    self.settings.rate_hz
                );
                self.stream = Some(s);
            }
            Err(e) => warn!("cannot start the setpoint stream: {e}"),
        }
    }
}

/// Give the calling (setpoint) thread SCHED_FIFO at `priority` (0: leave
/// it), and record what it runs under in `stats`.
fn schedule(priority: u32, stats: &TickStats) {
    let refused = match priority {
        0 => None,
        p => match gaitopt_sweep::reference::realtime::set_fifo(p) {
            Ok(()) => {
                info!("the setpoint thread runs under SCHED_FIFO at priority {p}");
                None
            }
            Err(e) => {
                warn!("setpoint_priority: {e}");
                Some(e.to_string())
            }
        },
    };
    if let Ok(mut g) = stats.scheduling.lock() {
        *g = (
            gaitopt_sweep::reference::realtime::current_policy(),
            refused,
        );
    }
}

fn run(
    settings: StreamSettings,
    ros: Publisher<GaitSetpoint>,
    shm: Option<SetpointPublisher>,
    rx: Receiver<Control>,
    stats: Arc<TickStats>,
) {
    // checked at start-up ([1, 1000] Hz); never a panic here
    let period = Duration::try_from_secs_f64(1.0 / settings.rate_hz)
        .unwrap_or(Duration::from_secs(1))
        .max(Duration::from_micros(100));
    stats.period_ns.store(
        u64::try_from(period.as_nanos()).unwrap_or(u64::MAX),
        Ordering::Relaxed,
    );
    schedule(settings.priority, &stats);
    let frame_id = settings.frame_id.clone();
    let mut state = State {
        settings,
        stream: None,
        pending: None,
        clamp_warn: Throttle::new(Duration::from_secs(1)),
        nan_warn: Throttle::new(Duration::from_secs(1)),
    };
    // until the first library: block on the channel
    while state.stream.is_none() {
        match rx.recv() {
            Ok(c) => {
                if !state.handle(c) {
                    return;
                }
            }
            Err(_) => return,
        }
    }
    let start = Instant::now();
    stats.tick(start);
    stats.running.store(true, Ordering::SeqCst);
    // Stamps are the monotonic tick instant on the wall clock's epoch,
    // anchored once: a stamp and the state it carries are of the same
    // instant (a preemption between reading the clock and stamping cannot
    // split them), and stamps never step with the wall clock.
    let start_wall_ns = wall_ns();
    let mut last = start;
    let mut next = start;
    let mut sequence = 0u64;
    let mut shm_warn = Throttle::new(Duration::from_secs(1));
    let mut ros_warn = Throttle::new(Duration::from_secs(1));
    let mut last_update = start;
    let mut late_warn = Throttle::new(Duration::from_secs(1));
    let mut lookup_warn = Throttle::new(Duration::from_secs(1));
    loop {
        // wait for the absolute deadline, serving the channel meanwhile
        loop {
            let now = Instant::now();
            if now >= next {
                break;
            }
            match rx.recv_timeout(next - now) {
                Ok(c) => {
                    if !state.handle(c) {
                        return;
                    }
                }
                Err(RecvTimeoutError::Timeout) => break,
                Err(RecvTimeoutError::Disconnected) => return,
            }
        }
        let now = Instant::now();
        stats.tick(now);
        let dt = now.saturating_duration_since(last).as_secs_f64();
        last = now;
        let (n, skipped) = next_deadline(start, period, next + period, now);
        if skipped > 0 {
            stats.skipped.fetch_add(skipped, Ordering::Relaxed);
            if let Some(k) = late_warn.pass(now) {
                debug!("setpoint thread late: {skipped} deadline(s) skipped ({k} late ticks not shown)");
            }
        }
        next = n;
        let Some(stream) = state.stream.as_mut() else {
            continue;
        };
        let sp = stream.advance(dt);
        stats.tick(Instant::now());
        report_stream(stream, &stats, &mut lookup_warn, now);
        let kneed = stream.reference().kneed;
        let stamp_ns = start_wall_ns.saturating_add(
            u64::try_from(now.duration_since(start).as_nanos()).unwrap_or(u64::MAX),
        );
        sequence += 1;
        if let Err(e) = ros.publish(setpoint_message(&sp, stamp_ns, &frame_id, kneed)) {
            if let Some(k) = ros_warn.pass(now) {
                warn!("publishing ~/setpoint failed: {e:?} ({k} more not shown)");
            }
        }
        if let Some(p) = &shm {
            let msg = SetpointMessage::new(
                &sp,
                Stamp {
                    sequence,
                    stamp_ns,
                    monotonic_ns: now.saturating_duration_since(start).as_nanos() as u64,
                },
                kneed,
            );
            if let Err(e) = p.publish(&msg) {
                if let Some(k) = shm_warn.pass(now) {
                    warn!("publish_setpoint_shm: setpoint not published: {e} ({k} more not shown)");
                }
            }
            if now.saturating_duration_since(last_update) >= Duration::from_millis(50) {
                last_update = now;
                let _ = p.update_connections();
            }
        }
        stats.published.fetch_add(1, Ordering::Relaxed);
    }
}

/// Copy the stream's own reports into `stats`, and log a new lookup
/// failure (throttled): a failed lookup is never silent.
fn report_stream(stream: &Stream, stats: &TickStats, warn_throttle: &mut Throttle, now: Instant) {
    stats.resyncs.store(stream.resyncs(), Ordering::Relaxed);
    stats
        .switch_pending
        .store(stream.switch_pending(), Ordering::Relaxed);
    let t = stream.transitions();
    stats.transitions.store(t.played, Ordering::Relaxed);
    if t.fallbacks
        != stats
            .transition_fallbacks
            .swap(t.fallbacks, Ordering::Relaxed)
    {
        if let Ok(mut g) = stats.last_transition_fallback.lock() {
            g.clone_from(&t.last_fallback);
        }
        info!(
            "setpoint stream: a speed change fell back to the rate-limited periodic change: {}",
            t.last_fallback.as_deref().unwrap_or("no transition")
        );
    }
    let (n, last) = stream.lookup_failures();
    if n != stats.lookup_failures.swap(n, Ordering::Relaxed) {
        if let Ok(mut g) = stats.last_lookup_error.lock() {
            *g = last.map(str::to_string);
        }
        if let Some(k) = warn_throttle.pass(now) {
            warn!(
                "setpoint stream: {} ({n} lookup failure(s) so far; {k} warnings not shown)",
                last.unwrap_or("lookup failed")
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deadlines_are_absolute_and_skip_missed_ones() {
        let start = Instant::now();
        let p = Duration::from_millis(2);
        // on time: the next deadline stays
        let (n, s) = next_deadline(start, p, start + p, start + Duration::from_micros(500));
        assert_eq!((n, s), (start + p, 0));
        // 5.5 periods late for the deadline at 1 period: 4 skipped, next at 6
        let (n, s) = next_deadline(start, p, start + p, start + Duration::from_micros(11_000));
        assert_eq!(n, start + 6 * p);
        assert_eq!(s, 4);
        // exactly on a deadline: the following one
        let (n, _) = next_deadline(start, p, start + p, start + p);
        assert_eq!(n, start + 2 * p);
    }

    #[test]
    fn the_watchdog_tells_waiting_running_stalled_and_dead_apart() {
        let s = TickStats::default();
        let t0 = Instant::now();
        assert_eq!(s.health(t0), Health::Waiting);
        s.running.store(true, Ordering::SeqCst);
        s.tick(t0);
        assert_eq!(s.health(t0 + Duration::from_millis(100)), Health::Running);
        let h = s.health(t0 + Duration::from_secs(2));
        assert!(matches!(h, Health::Stalled { .. }) && !h.fatal(), "{h:?}");
        assert!(s.health(t0 + FATAL_AFTER + Duration::from_secs(1)).fatal());
        s.tick(t0 + FATAL_AFTER);
        assert!(!s.health(t0 + FATAL_AFTER).fatal());
        *s.panic.lock().unwrap() = Some("panicked: boom".into());
        s.finished.store(true, Ordering::SeqCst);
        let h = s.health(t0);
        assert_eq!(h, Health::Dead("panicked: boom".into()));
        assert!(h.fatal());
    }

    #[test]
    fn throttle_passes_one_per_period_and_counts_the_rest() {
        let t0 = Instant::now();
        let mut t = Throttle::new(Duration::from_secs(1));
        assert_eq!(t.pass(t0), Some(0));
        assert_eq!(t.pass(t0 + Duration::from_millis(10)), None);
        assert_eq!(t.pass(t0 + Duration::from_millis(999)), None);
        assert_eq!(t.pass(t0 + Duration::from_millis(1000)), Some(2));
        assert_eq!(t.pass(t0 + Duration::from_millis(1500)), None);
    }
}
