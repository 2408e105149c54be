//! The continuous setpoint generator: stride after
//! stride of library references in the robot's SI units, REP 103 axes
//! (x forward, y left, z up; the model is planar, so every y is 0), driven
//! by the elapsed time the caller measures.
//!
//! - The phase advances by dt / T of the running stride; at phase 1 the
//!   stride index goes up by one and the next stride starts.
//! - A speed command is a target. It is applied stride by stride: the next
//!   stride's speed is the target moved at most `max_accel_mps2` × T (T the
//!   stride just finished) from the last stride's speed, and its gait (and
//!   gait class) is looked up then, so the class changes only at a stride
//!   boundary.
//! - Commands outside the library's range are clamped to it
//!   ([`CommandOutcome::Clamped`]; the caller throttles the warning). A
//!   negative command is clamped to the slowest library speed the same way
//!   (the library has only forward gaits; stopping is not a gait). NaN and
//!   ±∞ are ignored ([`CommandOutcome::IgnoredNotFinite`]).
//! - The gait of a stride is the library's where it holds that speed,
//!   else, with a [`Resolver`], the gait solved at that speed once the
//!   background solve is done, and a blend of the two neighbouring library
//!   gaits until then; [`Setpoint::source`] says which.
//! - x accumulates stride lengths. Where a new stride starts at another
//!   height or velocity than the last one ended (a new gait, or a blend at
//!   a new speed), the difference is carried by an offset that starts at
//!   the mismatch and decays to zero with zero slope over the first quarter
//!   of the new stride (a cubic Hermite in time), so position and velocity
//!   stay continuous; its second derivative is added to the acceleration,
//!   so the three stay consistent. Outside those windows the acceleration
//!   is the dynamics' Σ F_i / m − g (eq. 2.1).

use super::grid::StrideSample;
use super::library::{Library, Reference};
use super::resolve::Resolver;
use super::resolve::TransitionState;
use super::units::Robot;
use gaitopt::gait::GaitClass;
use std::collections::VecDeque;
use std::sync::Arc;

/// Share of the new stride's period over which a boundary mismatch decays.
pub const TRANSITION_SHARE: f64 = 0.25;

/// Why a stream could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StreamError {
    /// `max_accel_mps2` is not a finite number > 0.
    #[error("invalid max_accel_mps2 = {0}: must be a finite number > 0 (m/s²)")]
    MaxAccel(f64),
    /// The initial speed is NaN or infinite.
    #[error("invalid initial speed {0} m/s: must be finite")]
    InitialSpeed(f64),
    /// The library has no gait.
    #[error("the library is empty")]
    EmptyLibrary,
    /// The robot's scaling is invalid.
    #[error(transparent)]
    Units(#[from] super::units::UnitsError),
}

/// What became of a speed command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CommandOutcome {
    /// Taken as the new target speed.
    Accepted,
    /// Outside the library's range (or negative): the target is `to`.
    Clamped {
        /// The command, m/s.
        from: f64,
        /// The target used, m/s (the nearer end of the library's range).
        to: f64,
    },
    /// NaN or ±∞: ignored, the target is unchanged.
    IgnoredNotFinite,
}

/// What the running stride is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// A library gait, solved at this speed.
    Library,
    /// A gait solved at this speed between library speeds ([`Resolver`]):
    /// its forces produce its motion.
    Solved,
    /// A blend of the two neighbouring library gaits: played while a solve
    /// runs, or with no resolver; not a solution of the dynamics.
    Blend,
    /// A stride of an optimal transition from one gait to the next
    /// ([`gaitopt::transition`]): its forces produce its motion.
    Transition,
}

impl Source {
    /// `library`, `solved`, `blend` or `transition`.
    pub fn name(self) -> &'static str {
        match self {
            Source::Library => "library",
            Source::Solved => "solved",
            Source::Blend => "blend",
            Source::Transition => "transition",
        }
    }
}

/// One leg's setpoint, SI, REP 103.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegSetpoint {
    /// Force the leg exerts on the body at the foot, along the leg from the
    /// foot to the centre of mass, N (0 in swing).
    pub force_n: [f64; 3],
    /// Leg length, foot to centre of mass, m.
    pub leg_length_m: f64,
    /// Foot position in the world frame, m (z = 0: level ground; in swing a
    /// straight line from lift-off to the next touchdown point).
    pub foot_position_m: [f64; 3],
    /// On the ground.
    pub contact: bool,
    /// Knee angle α = 2 acos(l / l_max), rad (kneed models, stance; else 0).
    pub knee_angle_rad: f64,
    /// Knee angular velocity, rad/s (kneed models, stance; else 0).
    pub knee_velocity_radps: f64,
    /// Knee moment, N·m (kneed models, stance; else 0).
    pub knee_moment_nm: f64,
}

/// Everything the `GaitSetpoint` message carries, SI, x forward, z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// Strides completed since the stream started.
    pub stride_index: u64,
    /// Phase in the running stride, [0, 1).
    pub phase: f64,
    /// Gait class of the running stride.
    pub gait_class: GaitClass,
    /// What the running stride is: a library gait, a solved one, a blend.
    pub source: Source,
    /// The target speed (after clamping), m/s.
    pub commanded_speed_mps: f64,
    /// The running stride's mean speed D / T, m/s.
    pub actual_speed_mps: f64,
    /// Running stride's length, m.
    pub stride_length_m: f64,
    /// Running stride's period, s.
    pub stride_period_s: f64,
    /// Centre-of-mass position, m (x accumulates stride lengths).
    pub com_position_m: [f64; 3],
    /// Centre-of-mass velocity, m/s.
    pub com_velocity_mps: [f64; 3],
    /// Centre-of-mass acceleration, m/s²: Σ F_i / m − g (plus the transition
    /// offset's, see the module doc).
    pub com_acceleration_mps2: [f64; 3],
    /// Leg 1, leg 2.
    pub legs: [LegSetpoint; 2],
}

/// A decaying boundary offset o(τ) with o(0) = p, o'(0) = v and o = o' = 0
/// from τ = span on (cubic Hermite).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Offset {
    p: f64,
    v: f64,
    span: f64,
}

impl Offset {
    /// (o, o', o'') at time τ since the boundary.
    fn at(&self, tau: f64) -> (f64, f64, f64) {
        if self.span <= 0.0 || tau >= self.span {
            return (0.0, 0.0, 0.0);
        }
        let h = self.span;
        let s = (tau / h).max(0.0);
        let (s2, s3) = (s * s, s * s * s);
        let o = self.p * (2.0 * s3 - 3.0 * s2 + 1.0) + self.v * h * (s3 - 2.0 * s2 + s);
        let d = (self.p * (6.0 * s2 - 6.0 * s) + self.v * h * (3.0 * s2 - 4.0 * s + 1.0)) / h;
        let dd = (self.p * (12.0 * s - 6.0) + self.v * h * (6.0 * s - 4.0)) / (h * h);
        (o, d, dd)
    }
}

/// The setpoint generator. Not thread-safe by itself; one owner calls
/// [`Stream::command`] and [`Stream::advance`].
#[derive(Debug, Clone)]
pub struct Stream {
    library: Arc<Library>,
    /// A library to switch to, and the resolver built on it.
    pending: Option<(Arc<Library>, Option<Arc<Resolver>>)>,
    robot: Robot,
    max_accel_mps2: f64,
    target_mps: f64,
    current: Reference,
    source: Source,
    resolver: Option<Arc<Resolver>>,
    stride_index: u64,
    phase: f64,
    /// World x of the running stride's start, m.
    origin_x_m: f64,
    /// Boundary offsets of x and z (m, m/s).
    offset: [Offset; 2],
    /// See [`Stream::resyncs`].
    resyncs: u64,
    /// See [`Stream::lookup_failures`].
    lookup_failures: u64,
    last_lookup_error: Option<String>,
    /// Strides planned next: a transition's, then the gait it joins.
    queue: VecDeque<(Reference, Source)>,
    /// Strides held on the running gait while its transition is solved.
    held: u32,
    /// See [`Stream::transitions`].
    transitions: TransitionCounts,
}

/// What became of the stream's transitions ([`Stream::transitions`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TransitionCounts {
    /// Transitions played.
    pub played: u64,
    /// Speed changes that fell back to the rate-limited periodic change
    /// (no transition in time, or none to be had).
    pub fallbacks: u64,
    /// Why the last one fell back.
    pub last_fallback: Option<String>,
}

/// Strides the running gait is held while a transition from it is solved,
/// before the change falls back to the rate-limited periodic one.
pub const MAX_HELD_STRIDES: u32 = 3;

impl Stream {
    /// A stream at rest in phase 0 of the gait at `initial_speed_mps`
    /// (clamped to the library's range), stride 0, x = 0.
    pub fn new(
        library: Arc<Library>,
        robot: Robot,
        max_accel_mps2: f64,
        initial_speed_mps: f64,
    ) -> Result<Stream, StreamError> {
        robot.validate()?;
        if !(max_accel_mps2.is_finite() && max_accel_mps2 > 0.0) {
            return Err(StreamError::MaxAccel(max_accel_mps2));
        }
        if !initial_speed_mps.is_finite() {
            return Err(StreamError::InitialSpeed(initial_speed_mps));
        }
        if library.is_empty() {
            return Err(StreamError::EmptyLibrary);
        }
        let target = clamp_to(&library, &robot, initial_speed_mps);
        let (a, b) = library.speed_range();
        let nd = robot.speed_to_nondim(target).clamp(a, b);
        let current = library.lookup(nd).map_err(|_| StreamError::EmptyLibrary)?;
        let source = if library.holds(nd) {
            Source::Library
        } else {
            Source::Blend
        };
        Ok(Stream {
            library,
            pending: None,
            robot,
            max_accel_mps2,
            target_mps: target,
            current,
            source,
            resolver: None,
            stride_index: 0,
            phase: 0.0,
            origin_x_m: 0.0,
            offset: [Offset::default(); 2],
            resyncs: 0,
            lookup_failures: 0,
            last_lookup_error: None,
            queue: VecDeque::new(),
            held: 0,
            transitions: TransitionCounts::default(),
        })
    }

    /// The library's speed range in m/s.
    pub fn speed_range_mps(&self) -> (f64, f64) {
        let (a, b) = self.library.speed_range();
        let s = self.robot.velocity_mps();
        (a * s, b * s)
    }

    /// Set the target speed (m/s). It takes effect stride by stride.
    pub fn command(&mut self, speed_mps: f64) -> CommandOutcome {
        if !speed_mps.is_finite() {
            return CommandOutcome::IgnoredNotFinite;
        }
        let to = clamp_to(&self.library, &self.robot, speed_mps);
        self.target_mps = to;
        self.ask_resolver();
        if to == speed_mps {
            CommandOutcome::Accepted
        } else {
            CommandOutcome::Clamped {
                from: speed_mps,
                to,
            }
        }
    }

    /// Solve strides between library speeds with `resolver` (built on this
    /// stream's library and problem), or blend them (None). The target
    /// speed is asked at once; from then on each stride boundary plays the
    /// solved gait when it is ready, and a blend until then.
    pub fn set_resolver(&mut self, resolver: Option<Arc<Resolver>>) {
        self.resolver = resolver;
        self.ask_resolver();
    }

    /// The resolver, if any.
    pub fn resolver(&self) -> Option<&Resolver> {
        self.resolver.as_deref()
    }

    /// Ask the resolver for the target speed's gait, unless the library
    /// holds it.
    fn ask_resolver(&self) {
        let Some(r) = &self.resolver else { return };
        let (a, b) = self.library.speed_range();
        let nd = self.robot.speed_to_nondim(self.target_mps).clamp(a, b);
        if !self.library.holds(nd) {
            r.request(nd);
        }
    }

    /// The gait at non-dimensional `nd` and what it is: the library's, a
    /// solved one from the resolver, or a blend. Only the target speed is
    /// asked of the resolver ([`Stream::command`]): the strides of a
    /// rate-limited ramp each have a speed of their own, played once.
    fn reference_at(&self, nd: f64) -> Result<(Reference, Source), super::library::LibraryError> {
        if self.library.holds(nd) {
            return Ok((self.library.lookup(nd)?, Source::Library));
        }
        if let Some(g) = self.resolver.as_ref().and_then(|r| r.get(nd)) {
            return Ok((g, Source::Solved));
        }
        Ok((self.library.lookup(nd)?, Source::Blend))
    }

    /// Replace the library at a stride boundary: the first one at which the
    /// speed, moved at most `max_accel_mps2` × T towards the target clamped
    /// to the new library's range, lies in that range (until then the
    /// running library carries the speed towards it). The target is then
    /// clamped to the new library's range. The resolver, built on the old
    /// library, is dropped then ([`Stream::set_library_and_resolver`] gives
    /// the new library's).
    pub fn set_library(&mut self, library: Arc<Library>) {
        self.set_library_and_resolver(library, None);
    }

    /// [`Stream::set_library`], with the resolver of the new library: both
    /// take over at the same stride boundary.
    pub fn set_library_and_resolver(
        &mut self,
        library: Arc<Library>,
        resolver: Option<Arc<Resolver>>,
    ) {
        if !library.is_empty() {
            self.pending = Some((library, resolver));
        }
    }

    /// The running stride's reference (non-dimensional).
    pub fn reference(&self) -> &Reference {
        &self.current
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Advance by `dt_s` seconds of elapsed (monotonic) time and return the
    /// setpoint there. A negative or non-finite `dt_s` advances nothing.
    ///
    /// At most one stride boundary is crossed per call: the work of a call
    /// is bounded whatever `dt_s` and the period are (a stall of the caller,
    /// or a very short stride, must not turn one tick into millions of
    /// strides). A call that would cross more resynchronises instead: the
    /// phase keeps only its fractional part, and
    /// [`Stream::resyncs`] counts it.
    pub fn advance(&mut self, dt_s: f64) -> Setpoint {
        let dt = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s
        } else {
            0.0
        };
        let ts = self.robot.time_s();
        self.phase += dt / (self.current.period * ts);
        if self.phase >= 1.0 {
            let left_s = (self.phase - 1.0) * self.current.period * ts;
            self.next_stride();
            self.phase = left_s / (self.current.period * ts);
            // NaN included: a phase that is not below 1 resynchronises
            if self.phase.partial_cmp(&1.0) != Some(std::cmp::Ordering::Less) {
                self.resyncs += 1;
                self.phase = if self.phase.is_finite() {
                    self.phase.fract()
                } else {
                    0.0
                };
            }
        }
        self.setpoint()
    }

    /// How many [`Stream::advance`] calls had to drop whole strides to stay
    /// bounded (a tick longer than the next stride).
    pub fn resyncs(&self) -> u64 {
        self.resyncs
    }

    /// Lookups of the next stride's gait that failed (the running gait was
    /// kept for one more stride), and the last error: a failure is reported
    /// here rather than dropped.
    pub fn lookup_failures(&self) -> (u64, Option<&str>) {
        (self.lookup_failures, self.last_lookup_error.as_deref())
    }

    /// The transitions played and the speed changes that fell back.
    pub fn transitions(&self) -> &TransitionCounts {
        &self.transitions
    }

    /// Whether a new library waits for the speed to come within its range
    /// at `max_accel_mps2` (see [`Stream::set_library`]).
    pub fn switch_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// The setpoint at the current phase, without advancing.
    pub fn setpoint(&self) -> Setpoint {
        let r = &self.robot;
        let (l, vs, fs) = (r.length_m(), r.velocity_mps(), r.force_n());
        let s: StrideSample = self.current.sample(self.phase);
        let tau = self.phase * self.current.period * r.time_s();
        let (ox, dox, ddox) = self.offset[0].at(tau);
        let (oz, doz, ddoz) = self.offset[1].at(tau);
        let g = r.gravity_mps2;
        let mut legs = [LegSetpoint::default(); 2];
        for (out, leg) in legs.iter_mut().zip(s.legs.iter()) {
            out.force_n = [leg.force[0] * fs, 0.0, leg.force[1] * fs];
            out.leg_length_m = leg.leg_length * l;
            out.foot_position_m = [self.origin_x_m + leg.foot_x * l, 0.0, 0.0];
            out.contact = leg.contact;
            out.knee_angle_rad = leg.knee_angle;
            out.knee_velocity_radps = leg.knee_velocity * r.angular_velocity_radps();
            out.knee_moment_nm = leg.knee_moment * r.moment_nm();
        }
        Setpoint {
            stride_index: self.stride_index,
            phase: self.phase,
            gait_class: self.current.gait_class,
            source: self.source,
            commanded_speed_mps: self.target_mps,
            actual_speed_mps: self.current.speed * vs,
            stride_length_m: self.current.stride_length * l,
            stride_period_s: self.current.period * r.time_s(),
            com_position_m: [
                self.origin_x_m + s.position[0] * l + ox,
                0.0,
                s.position[1] * l + oz,
            ],
            com_velocity_mps: [s.velocity[0] * vs + dox, 0.0, s.velocity[1] * vs + doz],
            com_acceleration_mps2: [
                s.acceleration[0] * g + ddox,
                0.0,
                s.acceleration[1] * g + ddoz,
            ],
            legs,
        }
    }

    /// Start the next stride: speed rate-limited from the last stride's,
    /// the gait looked up, the boundary mismatch carried by the offsets.
    fn next_stride(&mut self) {
        let r = self.robot;
        let (l, vs, ts) = (r.length_m(), r.velocity_mps(), r.time_s());
        // the end of the running stride, world frame, offsets included
        let end_tau = self.current.period * ts;
        let end = self.current.sample(1.0);
        let (ox, dox, _) = self.offset[0].at(end_tau);
        let (oz, doz, _) = self.offset[1].at(end_tau);
        let end_x = self.origin_x_m + end.position[0] * l + ox;
        let end_z = end.position[1] * l + oz;
        let end_v = [end.velocity[0] * vs + dox, end.velocity[1] * vs + doz];
        let last = self.current.speed * vs;
        let step = self.max_accel_mps2 * end_tau;
        // The rate limit comes last, after any clamp to a new library's
        // range, so no switch can step the speed by more than
        // max_accel_mps2 × T. A new library whose range the limited speed
        // does not reach yet stays pending, and the running library carries
        // the speed towards it, stride by stride.
        let mut target = self.target_mps;
        // a transition under way plays to its end on the library it came
        // from before a new library is considered
        let switch = if self.queue.is_empty() {
            self.pending.take()
        } else {
            None
        };
        if let Some((lib, resolver)) = switch {
            let wanted = clamp_to(&lib, &self.robot, target);
            let next = wanted.clamp(last - step, last + step);
            if in_range(&lib, &self.robot, next) {
                self.library = lib;
                self.resolver = resolver;
                self.target_mps = wanted;
                target = wanted;
                self.ask_resolver();
            } else {
                target = wanted;
                self.pending = Some((lib, resolver));
            }
        }
        let next_mps = clamp_to(
            &self.library,
            &self.robot,
            target.clamp(last - step, last + step),
        );
        // the m/s → non-dimensional round trip may land an ulp outside the
        // range; that is the range's end, not a failed lookup
        let (a, b) = self.library.speed_range();
        let nd = r.speed_to_nondim(next_mps).clamp(a, b);
        if let Some(next) = self.queue.pop_front() {
            (self.current, self.source) = next;
        } else if !self.plan_transition(target, end_tau) {
            match self.reference_at(nd) {
                Ok((next, source)) => {
                    self.current = next;
                    self.source = source;
                }
                Err(e) => {
                    self.lookup_failures += 1;
                    self.last_lookup_error = Some(format!(
                        "no gait at {next_mps} m/s: {e}; the running gait is kept"
                    ));
                }
            }
        }
        self.stride_index += 1;
        self.origin_x_m = end_x;
        let start = self.current.sample(0.0);
        let span = TRANSITION_SHARE * self.current.period * ts;
        self.offset = [
            Offset {
                p: 0.0 - start.position[0] * l,
                v: end_v[0] - start.velocity[0] * vs,
                span,
            },
            Offset {
                p: end_z - start.position[1] * l,
                v: end_v[1] - start.velocity[1] * vs,
                span,
            },
        ];
    }
}

impl Stream {
    /// At a stride boundary with the speed to change: play the transition
    /// to the farthest gait towards `target_mps` that its strides reach
    /// within the rate limit, if it is solved; hold the running gait while
    /// it is solved (at most [`MAX_HELD_STRIDES`]); else (no resolver, a
    /// blend running, a library switch pending, a failed or slow solve)
    /// return false: the caller makes the rate-limited periodic change.
    /// Returns true when the next stride is chosen (held, or the
    /// transition's first).
    fn plan_transition(&mut self, target_mps: f64, period_s: f64) -> bool {
        let Some(resolver) = self.resolver.clone() else {
            return false;
        };
        let r = self.robot;
        let vs = r.velocity_mps();
        let last = self.current.speed * vs;
        if (target_mps - last).abs() <= 1e-9 * vs
            || self.pending.is_some()
            || !matches!(self.source, Source::Library | Source::Solved)
        {
            self.held = 0;
            return false;
        }
        // N strides and the arrival step the speed evenly: each step within
        // max_accel × the shorter of the two periods
        let n = resolver.transition_strides();
        let (a, b) = self.library.speed_range();
        // (a thousandth short: the solved strides meet their plan to the
        // solver's tolerance, not exactly)
        let reach = |to_mps: f64| {
            0.999 * (n + 1) as f64 * self.max_accel_mps2 * period_s.min(self.period_at(to_mps))
        };
        let mut hop_mps = target_mps.clamp(last - reach(target_mps), last + reach(target_mps));
        // the arrival gait's own period bounds the steps too
        hop_mps = hop_mps.clamp(last - reach(hop_mps), last + reach(hop_mps));
        let to = r.speed_to_nondim(hop_mps).clamp(a, b);
        let from = self.current.speed;
        let fallback = |s: &mut Stream, why: String| {
            s.held = 0;
            s.transitions.fallbacks += 1;
            s.transitions.last_fallback = Some(why);
            false
        };
        match resolver.transition(from, to) {
            TransitionState::Off => false,
            TransitionState::Ready(strides) => match self.reference_at(to) {
                Ok((dest, source)) if matches!(source, Source::Library | Source::Solved) => {
                    if let Some(why) = self.beyond_rate_limit(&strides, &dest) {
                        return fallback(self, why);
                    }
                    self.held = 0;
                    self.transitions.played += 1;
                    self.queue = strides
                        .iter()
                        .map(|s| (s.clone(), Source::Transition))
                        .chain(std::iter::once((dest, source)))
                        .collect();
                    if let Some(first) = self.queue.pop_front() {
                        (self.current, self.source) = first;
                    }
                    true
                }
                _ => fallback(self, format!("the gait at {hop_mps:.4} m/s is not solved")),
            },
            TransitionState::Pending if self.held < MAX_HELD_STRIDES => {
                // the running gait once more: it ends where it starts
                self.held += 1;
                true
            }
            TransitionState::Pending => fallback(
                self,
                format!(
                    "the transition to {hop_mps:.4} m/s was not solved within {MAX_HELD_STRIDES} strides"
                ),
            ),
            TransitionState::Failed(why) => fallback(self, why),
        }
    }

    /// Why the speeds of the running stride, `strides` and `dest` step past
    /// `max_accel_mps2` × T at some boundary (T the stride that ends
    /// there), if they do: the plan's periods are the stride law's, the
    /// solved ones their own.
    fn beyond_rate_limit(&self, strides: &[Reference], dest: &Reference) -> Option<String> {
        let (vs, ts) = (self.robot.velocity_mps(), self.robot.time_s());
        let seq: Vec<&Reference> = std::iter::once(&self.current)
            .chain(strides.iter())
            .chain(std::iter::once(dest))
            .collect();
        seq.windows(2).find_map(|w| {
            let step = (w[1].speed - w[0].speed).abs() * vs;
            let limit = self.max_accel_mps2 * w[0].period * ts;
            (step > limit + 1e-9).then(|| {
                format!(
                    "the transition steps the speed by {step:.4} m/s after a stride of {:.4} s, past max_accel_mps2",
                    w[0].period * ts
                )
            })
        })
    }

    /// The period, s, of the library's stride law at `speed_mps` (the
    /// running stride's, without a law): the arrival gait's, for the rate
    /// limit of a transition to it.
    fn period_at(&self, speed_mps: f64) -> f64 {
        let r = self.robot;
        let v = r.speed_to_nondim(speed_mps);
        match self.library.stride_law {
            Some(law) if v > 0.0 => law.stride_length(v) / v * r.time_s(),
            _ => self.current.period * r.time_s(),
        }
    }
}

/// Whether `speed_mps` lies in `library`'s range in m/s.
fn in_range(library: &Library, robot: &Robot, speed_mps: f64) -> bool {
    let (a, b) = library.speed_range();
    let s = robot.velocity_mps();
    (a * s..=b * s).contains(&speed_mps)
}

/// `speed_mps` clamped to `library`'s range in m/s (negative → slowest).
fn clamp_to(library: &Library, robot: &Robot, speed_mps: f64) -> f64 {
    let (a, b) = library.speed_range();
    let s = robot.velocity_mps();
    speed_mps.clamp(a * s, b * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_offset_starts_at_the_mismatch_and_ends_flat() {
        let o = Offset {
            p: 0.02,
            v: -0.3,
            span: 0.1,
        };
        let (a, da, _) = o.at(0.0);
        assert!((a - 0.02).abs() < 1e-15 && (da + 0.3).abs() < 1e-12);
        let (b, db, ddb) = o.at(0.1);
        assert_eq!((b, db, ddb), (0.0, 0.0, 0.0));
        // o'' is the derivative of o' (central difference)
        let h = 1e-6;
        let (_, d1, _) = o.at(0.05 - h);
        let (_, d2, dd) = o.at(0.05);
        let (_, d3, _) = o.at(0.05 + h);
        assert!(((d3 - d1) / (2.0 * h) - dd).abs() < 1e-4 * dd.abs().max(1.0));
        let _ = d2;
    }
}
