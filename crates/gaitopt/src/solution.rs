//! A solved NLP decoded into a gait: phases, foot positions, sampled
//! trajectories and the summary metrics a locomotion researcher reads.

use crate::cost::CostFormulation;
use crate::gait::classify::{classify, stance_shape, StanceShape};
use crate::gait::structure::PhaseKind;
use crate::gait::GaitClass;
use crate::model::leg_length_and_rate;
use crate::transcription::GaitNlp;
use serde::{Deserialize, Serialize};

/// One phase of the optimal stride.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Phase {
    /// `s1`, `s2`, `d` or `f`.
    pub kind: PhaseKind,
    /// Start time within the stride.
    pub start: f64,
    /// Duration.
    pub duration: f64,
}

/// Trajectories sampled at the collocation nodes (and along flight arcs).
///
/// `t` is non-decreasing. A boundary between two stance phases appears twice,
/// once as the left and once as the right limit, because leg forces may jump
/// at touchdown and lift-off.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Samples {
    /// Time since stride start.
    pub t: Vec<f64>,
    /// Body (centre of mass) horizontal position.
    pub x: Vec<f64>,
    /// Body height.
    pub y: Vec<f64>,
    /// Horizontal velocity.
    pub vx: Vec<f64>,
    /// Vertical velocity.
    pub vy: Vec<f64>,
    /// Compressive force of leg 1 (0 when off the ground).
    pub leg_force_1: Vec<f64>,
    /// Compressive force of leg 2 (0 when off the ground).
    pub leg_force_2: Vec<f64>,
    /// Length of leg 1 while on the ground, else NaN-free 0.
    pub leg_length_1: Vec<f64>,
    /// Length of leg 2 while on the ground, else 0.
    pub leg_length_2: Vec<f64>,
    /// Knee angle α of leg 1 (kneed models only; l = cos(α/2)), else empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub knee_angle_1: Vec<f64>,
    /// Knee angle α of leg 2 (kneed models only), else empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub knee_angle_2: Vec<f64>,
    /// Knee moment M = −(F/2) sin(α/2) of leg 1 (kneed models only), else empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub knee_moment_1: Vec<f64>,
    /// Knee moment of leg 2 (kneed models only), else empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub knee_moment_2: Vec<f64>,
}

impl Samples {
    /// Every sample array with its name, in a fixed order: the JSON keys, the
    /// CSV columns and the shared-memory layout all follow it. Knee arrays are
    /// empty unless the legs have knees.
    pub fn columns(&self) -> [(&'static str, &Vec<f64>); 13] {
        [
            ("t", &self.t),
            ("x", &self.x),
            ("y", &self.y),
            ("vx", &self.vx),
            ("vy", &self.vy),
            ("leg_force_1", &self.leg_force_1),
            ("leg_force_2", &self.leg_force_2),
            ("leg_length_1", &self.leg_length_1),
            ("leg_length_2", &self.leg_length_2),
            ("knee_angle_1", &self.knee_angle_1),
            ("knee_angle_2", &self.knee_angle_2),
            ("knee_moment_1", &self.knee_moment_1),
            ("knee_moment_2", &self.knee_moment_2),
        ]
    }
}

/// The decoded optimal gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gait {
    /// Winning primary structure, e.g. `s1 d s2 d` (the template solved).
    pub structure: String,
    /// What the gait is by its actual phases (phases shorter than 1 % of T
    /// dropped): `walk`, `pendular_run`, `run`, `grounded_run`, `skip`,
    /// `gallop`, `hop` or `other` ([`GaitClass`]).
    pub gait_class: GaitClass,
    /// How the cost was solved: `exact`, or `smoothed` with
    /// [`Gait::cost_smoothing`] ([`CostFormulation`]).
    pub cost_formulation: CostFormulation,
    /// The smoothing width of a smoothed cost: ε of [P]± (units of power,
    /// m g √(g L)), or the half-width in v′ of Minetti–Alexander's φ
    /// blend; 0 when exact.
    pub cost_smoothing: f64,
    /// Cost per stride as minimised, without the control smoothing. Exact:
    /// equal to [`Gait::metabolic_cost`]. Smoothed: the ε-smoothed cost
    /// ([P]± ≈ (±P + √(P² + ε²))/2), which is not the metabolic cost.
    pub cost: f64,
    /// The exact cost per stride of the chosen cost model at this gait,
    /// unsmoothed (b1 W⁺ + b2 W⁻ for the work cost, eq. 5.1).
    pub metabolic_cost: f64,
    /// The objective: `cost` + `regularization` (per stride; per unit
    /// distance, `cost` / D + `regularization`, with a free stride). Exact,
    /// the solver's own objective is above it by the interior point's
    /// complementarity gap on the work slacks, ≈ 1e-6 relative.
    pub objective: f64,
    /// The control-smoothing penalty in the objective (objective = cost + this).
    pub regularization: f64,
    /// Unsmoothed positive muscle work per stride, W⁺.
    pub positive_work: f64,
    /// Unsmoothed negative muscle work per stride, W⁻ (reported positive).
    pub negative_work: f64,
    /// Positive work of the legs on the body, ∫ [F l̇]⁺ (equals W⁺ without
    /// springs; with springs it includes what the springs return).
    pub leg_positive_work: f64,
    /// Whether the muscles are (nearly) isometric while the legs do work: muscle
    /// W⁺ + W⁻ below 1 % of the legs' (a spring-mass, "work-free" gait, §9).
    pub work_free: bool,
    /// Cost of transport: the exact metabolic cost per unit weight and
    /// distance, `metabolic_cost` / D.
    pub cost_of_transport: f64,
    /// Phases in stride order.
    pub phases: Vec<Phase>,
    /// Horizontal foot positions x_c1, x_c2 (x(0) = 0).
    pub foot_positions: [f64; 2],
    /// Largest leg force over the stride.
    pub peak_leg_force: f64,
    /// Fraction of the period with both feet down.
    pub double_support_fraction: f64,
    /// Fraction of the period with no foot down.
    pub flight_fraction: f64,
    /// Left–right asymmetry measure (0 = perfectly symmetric); see [`Gait::symmetric`].
    pub symmetry_error: f64,
    /// Whether stance 2 equals stance 1 shifted by half a stride, within 2 %.
    pub symmetric: bool,
    /// Fore–aft (time-reversal) asymmetry of the stance forces: the largest
    /// |F(s) − F(1 − s)| over normalised stance time s, over the peak force (0
    /// for a stance that looks the same run backwards, §12 obs. 9).
    pub time_reversal_asymmetry: f64,
    /// Share of stance nodes at which each constraint is active (within 0.5 %).
    /// With a free stride also `stride_length_min` and `stride_length_max`
    /// (1 when D sits at that bound within 0.5 %, else 0).
    pub active_constraints: Vec<ActiveConstraint>,
    /// The additive leg-swing cost, if the problem has one: its form, its
    /// value and each leg's swing time. It is included in `cost`,
    /// `metabolic_cost` and `cost_of_transport`; the work fields above are
    /// the stance's only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swing: Option<SwingResult>,
    /// With a free stride length: the optimal D and T, the bounds, and
    /// which bound binds. Absent when D was fixed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_stride: Option<FreeStrideResult>,
    /// Sampled trajectories.
    pub samples: Samples,
}

/// The answer of a free-stride solve: the stride of least cost of
/// transport at the given speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FreeStrideResult {
    /// Always true: D was a decision variable (`stride_length = "free"`).
    pub free: bool,
    /// The optimal stride length D (leg lengths).
    pub stride_length: f64,
    /// Its period T = D/V (time units, √(l/g)).
    pub period: f64,
    /// The lower bound D_min (leg lengths).
    pub stride_length_min: f64,
    /// The upper bound D_max (leg lengths).
    pub stride_length_max: f64,
    /// `stride_length_min` or `stride_length_max` when D sits at that bound
    /// (within 0.5 %): then the optimum is the bound's, not the model's.
    pub active_bound: Option<String>,
    /// What was minimised: the cost per distance, `cost` / D, in the
    /// gait's [`Gait::cost_formulation`] (ε-smoothed, or exact).
    #[serde(alias = "smoothed_cost_of_transport")]
    pub minimised_cost_of_transport: f64,
}

/// The swing cost of a gait, apart from its stance cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SwingResult {
    /// The form and its parameters, e.g. `bang-coast-bang (m_f = 0.05)`.
    pub model: String,
    /// The swing cost per stride, both legs (m g l).
    pub swing_cost: f64,
    /// The stance cost per stride, `metabolic_cost` − `swing_cost` (m g l).
    pub stance_cost: f64,
    /// Each leg's swing time t_sw, the time it is off the ground (√(l/g)).
    pub swing_time: [f64; 2],
    /// Bang-coast-bang: each leg's positive work per swing, W⁺ = m_f (u² +
    /// V²)/2 with u = D/t_sw − V (m g l; the negative work is the same).
    /// Absent for the power law.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub positive_work: Option<[f64; 2]>,
}

/// One constraint and how much of the stance it binds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActiveConstraint {
    /// e.g. `max_leg_force`, `force_velocity_linear`, `force_rate_max`.
    pub name: String,
    /// Share of stance nodes (all legs) at which it is active.
    pub active_fraction: f64,
}

/// Relative tolerance for calling a constraint active.
pub const ACTIVE_TOLERANCE: f64 = 5e-3;

impl Gait {
    /// The cost formulation as a reader should see it: `exact`, or
    /// `smoothed (ε = 0.01)`.
    pub fn formulation_label(&self) -> String {
        match self.cost_formulation {
            CostFormulation::Exact => "exact".to_string(),
            CostFormulation::Smoothed => format!("smoothed (ε = {})", self.cost_smoothing),
        }
    }
}

/// Tolerance on [`Gait::symmetry_error`] for calling a gait symmetric.
pub const SYMMETRY_TOLERANCE: f64 = 0.02;

/// Decode the solution vector `x` of `nlp` with objective value `objective`.
pub fn decode(nlp: &GaitNlp, x: &[f64], objective: f64) -> Gait {
    let regularization = nlp.regularization(x);
    let lay = &nlp.layout;
    let d_opt = lay.stride_length_at(x);
    // with a free stride the objective holds the cost per distance
    let metabolic_cost = nlp.metabolic_cost(x);
    let (cost_formulation, cost_smoothing) = nlp.cost.formulation();
    let per_distance = lay.free_stride.map_or(1.0, |_| d_opt);
    // exact: the slacks' sum exceeds the cost by the complementarity gap,
    // so the cost is evaluated, and the objective rebuilt from it
    let (cost, objective) = if lay.work_slacks.is_some() {
        (
            metabolic_cost,
            metabolic_cost / per_distance + regularization,
        )
    } else {
        ((objective - regularization) * per_distance, objective)
    };
    let t_total = lay.period_at(x);
    let swing = swing_result(nlp, x, d_opt, metabolic_cost);
    let phases = phases_of(nlp, x);
    let foot = [x[lay.foot[0]], x[lay.foot[1]]];
    let free_stride = lay.free_stride.map(|f| {
        let active_bound = if d_opt <= f.min * (1.0 + ACTIVE_TOLERANCE) {
            Some("stride_length_min".to_string())
        } else if d_opt >= f.max * (1.0 - ACTIVE_TOLERANCE) {
            Some("stride_length_max".to_string())
        } else {
            None
        };
        FreeStrideResult {
            free: true,
            stride_length: d_opt,
            period: t_total,
            stride_length_min: f.min,
            stride_length_max: f.max,
            active_bound,
            minimised_cost_of_transport: cost / d_opt,
        }
    });
    let (s, peak) = samples(nlp, x, &phases);
    let (wp, wn) = nlp.work(x);
    let (lp, ln) = nlp.leg_work(x);
    let spans: Vec<(PhaseKind, f64, f64)> = phases
        .iter()
        .map(|p| (p.kind, p.start, p.duration))
        .collect();
    let gait_class = classify_samples(&spans, &s, t_total);
    let active_constraints = active_constraints(nlp, x, &phases, free_stride.as_ref());
    let frac = |k: PhaseKind| {
        phases
            .iter()
            .filter(|p| p.kind == k)
            .map(|p| p.duration)
            .sum::<f64>()
            .max(0.0)
            / t_total
    };
    let symmetry_error = symmetry_error(nlp, x);
    let time_reversal_asymmetry = (0..2)
        .map(|leg| {
            let (t, p) = stance_profile(nlp, x, leg);
            time_reversal(&p, t)
        })
        .fold(0.0, f64::max);
    Gait {
        structure: lay.structure.to_string(),
        gait_class,
        cost_formulation,
        cost_smoothing,
        cost,
        regularization,
        positive_work: wp,
        negative_work: wn,
        leg_positive_work: lp,
        work_free: lp + ln > 0.0 && wp + wn < 0.01 * (lp + ln),
        metabolic_cost,
        objective,
        cost_of_transport: metabolic_cost / d_opt,
        double_support_fraction: frac(PhaseKind::Double),
        flight_fraction: frac(PhaseKind::Flight),
        phases,
        foot_positions: foot,
        peak_leg_force: peak,
        symmetry_error,
        symmetric: symmetry_error < SYMMETRY_TOLERANCE,
        time_reversal_asymmetry,
        active_constraints,
        swing,
        free_stride,
        samples: s,
    }
}

/// The swing cost's part of the gait at `x` of stride length `d`, if it has
/// one.
fn swing_result(nlp: &GaitNlp, x: &[f64], d: f64, metabolic_cost: f64) -> Option<SwingResult> {
    use crate::cost::swing::SwingCost;
    use crate::transcription::families::swing_cost::swing_times;
    let sc = nlp.options.swing_cost?;
    let swing_cost = nlp.swing_cost(x);
    let t = swing_times(nlp, x);
    let v = nlp.options.speed;
    Some(SwingResult {
        model: sc.label(),
        swing_cost,
        stance_cost: metabolic_cost - swing_cost,
        swing_time: t,
        positive_work: match sc {
            SwingCost::BangCoastBang { foot_mass, .. } => {
                Some(t.map(|s| SwingCost::bang_coast_bang_work(foot_mass, v, d, s)))
            }
            SwingCost::PowerLaw { .. } => None,
        },
    })
}

/// The phases of the solved stride, with their start times.
pub(crate) fn phases_of(nlp: &GaitNlp, x: &[f64]) -> Vec<Phase> {
    let mut phases = Vec::new();
    let mut t0 = 0.0;
    for ph in &nlp.layout.phases {
        let d = x[ph.duration];
        phases.push(Phase {
            kind: ph.kind,
            start: t0,
            duration: d,
        });
        t0 += d;
    }
    phases
}

/// The gait class of a stride of `period` with phases `spans` (kind,
/// start, duration) and samples `s` (t from the stride's start): by its
/// actual phases, each stance told vaulting or bouncing by the body's
/// height ([`classify`]).
pub fn classify_samples(spans: &[(PhaseKind, f64, f64)], s: &Samples, period: f64) -> GaitClass {
    classify(spans, period, |kind, start, dur| {
        let y = |t: f64| interpolate(&s.t, &s.y, t);
        let leg = if kind == PhaseKind::Stance1 {
            &s.leg_length_1
        } else {
            &s.leg_length_2
        };
        StanceShape {
            vaults: y(start + 0.5 * dur) > 0.5 * (y(start) + y(start + dur)),
            straight_leg: stance_shape(&s.t, &s.y, leg, period, start, dur).straight_leg,
        }
    })
}

/// Samples of each ballistic arc, its ends included.
pub const FLIGHT_SAMPLES: usize = 17;

/// The sampled trajectories (every collocation node, [`FLIGHT_SAMPLES`]
/// points of each ballistic arc) and the peak leg force.
pub(crate) fn samples(nlp: &GaitNlp, x: &[f64], phases: &[Phase]) -> (Samples, f64) {
    let lay = &nlp.layout;
    let mut s = Samples::default();
    let mut peak: f64 = 0.0;
    let kneed = nlp.model.is_kneed();
    let mut knee: [(Vec<f64>, Vec<f64>); 2] = Default::default();
    let push = |s: &mut Samples, t: f64, st: [f64; 4], f: [f64; 2], l: [f64; 2]| {
        s.t.push(t);
        s.x.push(st[0]);
        s.y.push(st[1]);
        s.vx.push(st[2]);
        s.vy.push(st[3]);
        s.leg_force_1.push(f[0]);
        s.leg_force_2.push(f[1]);
        s.leg_length_1.push(l[0]);
        s.leg_length_2.push(l[1]);
    };
    for (p, ph) in lay.phases.iter().enumerate() {
        let tp = phases[p].start;
        let dur = phases[p].duration;
        if ph.is_collocated() {
            let h = dur / ph.intervals as f64;
            for k in 0..ph.nodes() {
                let b = ph.node(k);
                let st = [x[b], x[b + 1], x[b + 2], x[b + 3]];
                let mut f = [0.0; 2];
                let mut l = [0.0; 2];
                for (c, ct) in ph.contacts.iter().enumerate() {
                    f[ct.leg] = x[ph.force(k, c)];
                    let dx = st[0] - ct.position(x);
                    l[ct.leg] = (dx * dx + st[1] * st[1]).sqrt();
                    peak = peak.max(f[ct.leg]);
                }
                // the last node at the phase end exactly, so that t never
                // decreases into the next phase by a rounding
                let t = if k == ph.intervals {
                    tp + dur
                } else {
                    tp + k as f64 * h
                };
                push(&mut s, t, st, f, l);
                if kneed {
                    for leg in 0..2 {
                        let (alpha, moment) = if l[leg] > 0.0 {
                            nlp.model.knee(f[leg], l[leg]).unwrap_or((0.0, 0.0))
                        } else {
                            (0.0, 0.0)
                        };
                        knee[leg].0.push(alpha);
                        knee[leg].1.push(moment);
                    }
                }
            }
        } else {
            // sample the ballistic arc, endpoints included
            let b = ph.node(0);
            let m = FLIGHT_SAMPLES - 1;
            for i in 0..=m {
                let t = dur * i as f64 / m as f64;
                let st = [
                    x[b] + x[b + 2] * t,
                    x[b + 1] + x[b + 3] * t - 0.5 * t * t,
                    x[b + 2],
                    x[b + 3] - t,
                ];
                push(&mut s, tp + t, st, [0.0; 2], [0.0; 2]);
                if kneed {
                    for k in knee.iter_mut() {
                        k.0.push(0.0);
                        k.1.push(0.0);
                    }
                }
            }
        }
    }
    if kneed {
        let [(a1, m1), (a2, m2)] = knee;
        s.knee_angle_1 = a1;
        s.knee_moment_1 = m1;
        s.knee_angle_2 = a2;
        s.knee_moment_2 = m2;
    }
    (s, peak)
}

/// The share of stance nodes at each bound, with ε_t (a single stance as
/// short as allowed) and, with a free stride, its bounds (0 or 1).
fn active_constraints(
    nlp: &GaitNlp,
    x: &[f64],
    phases: &[Phase],
    free_stride: Option<&FreeStrideResult>,
) -> Vec<ActiveConstraint> {
    let eps_t = nlp.options.min_stance_time;
    let singles: Vec<f64> = phases
        .iter()
        .filter(|p| p.kind.is_single_stance())
        .map(|p| p.duration)
        .collect();
    let at_eps = singles
        .iter()
        .filter(|&&d| d <= eps_t * (1.0 + ACTIVE_TOLERANCE))
        .count();
    let mut active: Vec<(String, f64)> = nlp.active_constraints(x, ACTIVE_TOLERANCE);
    active.push((
        "min_stance_time".to_string(),
        at_eps as f64 / singles.len().max(1) as f64,
    ));
    if let Some(fs) = free_stride {
        for bound in ["stride_length_min", "stride_length_max"] {
            let on = fs.active_bound.as_deref() == Some(bound);
            active.push((bound.to_string(), on as u8 as f64));
        }
    }
    active
        .into_iter()
        .map(|(name, active_fraction)| ActiveConstraint {
            name,
            active_fraction,
        })
        .collect()
}

/// One leg's stance as (time since touchdown, force, leg length) samples.
fn stance_profile(nlp: &GaitNlp, x: &[f64], leg: usize) -> (f64, Vec<(f64, f64, f64)>) {
    let lay = &nlp.layout;
    let (block, _) = lay.structure.contact_block(leg);
    let mut t = 0.0;
    let mut out = Vec::new();
    for &p in &block {
        let ph = &lay.phases[p];
        if !ph.is_collocated() {
            continue;
        }
        let c = ph.contact_index(leg).expect("leg in contact");
        let h = x[ph.duration] / ph.intervals as f64;
        for k in 0..ph.nodes() {
            let b = ph.node(k);
            let dx = x[b] - ph.contacts[c].position(x);
            let (l, _) = leg_length_and_rate(dx, x[b + 1], x[b + 2], x[b + 3]);
            out.push((t + k as f64 * h, x[ph.force(k, c)], l));
        }
        t += x[ph.duration];
    }
    (t, out)
}

/// Force of a stance profile at time `t` since touchdown (linear interpolation).
fn interp(p: &[(f64, f64, f64)], t: f64) -> f64 {
    match p.iter().position(|q| q.0 >= t) {
        Some(0) => p[0].1,
        Some(i) => {
            let (a, b) = (p[i - 1], p[i]);
            if b.0 > a.0 {
                a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
            } else {
                b.1
            }
        }
        None => p.last().map_or(0.0, |q| q.1),
    }
}

/// max over s of |F(s) − F(1 − s)| / peak for one stance of duration `t`.
fn time_reversal(p: &[(f64, f64, f64)], t: f64) -> f64 {
    if p.is_empty() || t <= 0.0 {
        return 0.0;
    }
    let peak = p.iter().map(|q| q.1).fold(0.0, f64::max).max(1e-9);
    let m = 200;
    (0..=m)
        .map(|i| {
            let s = i as f64 / m as f64;
            (interp(p, s * t) - interp(p, (1.0 - s) * t)).abs() / peak
        })
        .fold(0.0, f64::max)
}

/// Left–right asymmetry: the largest of (a) the stance-duration difference
/// over T, (b) the step-length imbalance |(x_c2 − x_c1) − D/2| / D and (c) the
/// largest force difference between the two stances on normalised stance
/// time, over the peak force.
pub fn symmetry_error(nlp: &GaitNlp, x: &[f64]) -> f64 {
    let lay = &nlp.layout;
    let (t1, p1) = stance_profile(nlp, x, 0);
    let (t2, p2) = stance_profile(nlp, x, 1);
    if p1.is_empty() || p2.is_empty() || t1 <= 0.0 || t2 <= 0.0 {
        return 1.0;
    }
    let d = lay.stride_length_at(x);
    let step = (x[lay.foot[1]] - x[lay.foot[0]]).rem_euclid(d);
    let step_err = (step - 0.5 * d).abs() / d;
    let dur_err = (t1 - t2).abs() / lay.period_at(x);
    let peak = p1
        .iter()
        .chain(p2.iter())
        .map(|q| q.1)
        .fold(0.0, f64::max)
        .max(1e-9);
    let m = 200;
    let mut f_err: f64 = 0.0;
    for i in 0..=m {
        let s = i as f64 / m as f64;
        f_err = f_err.max((interp(&p1, s * t1) - interp(&p2, s * t2)).abs() / peak);
    }
    // Forces near a jump are sensitive to the sampling; a 5 % force mismatch
    // weighs like a 1 % timing mismatch.
    dur_err.max(step_err).max(0.2 * f_err)
}

/// Linear interpolation of samples (ts non-decreasing) at t, clamped.
fn interpolate(ts: &[f64], vs: &[f64], t: f64) -> f64 {
    match ts.iter().position(|&ti| ti >= t) {
        None => vs.last().copied().unwrap_or(0.0),
        Some(0) => vs.first().copied().unwrap_or(0.0),
        Some(i) => {
            let (t0, t1) = (ts[i - 1], ts[i]);
            if t1 <= t0 {
                vs[i]
            } else {
                vs[i - 1] + (vs[i] - vs[i - 1]) * (t - t0) / (t1 - t0)
            }
        }
    }
}
