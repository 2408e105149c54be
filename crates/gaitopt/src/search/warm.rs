//! Solver settings of warm, polish and special cold starts.

use crate::nlp;
use crate::transcription::warm::Multipliers;
use crate::transcription::{GuessKind, StartSpec};

/// Initial barrier parameter μ₀ of a primal-only warm start (the
/// neighbour's multipliers do not fit the target's layout). A converged
/// neighbour sits near the central path's end, so starting at the cold μ₀ =
/// 0.1 would first pull it back into the interior; the bound multipliers
/// restart at 1, so μ₀ is not taken lower (a choice, not tuned).
pub const WARM_MU_INIT: f64 = 1e-3;

/// Initial barrier parameter μ₀ of a cross-structure polish start. Its
/// source is a converged optimum (complementarity about 1e-9), and many of
/// its bounds are nearly active (the leg straight on 87 % of fig. 11's
/// stance nodes). At [`WARM_MU_INIT`] the barrier term, about μ per nearly
/// active bound, outweighed the kneed walk's cost of 0.0087 forty-fold: the
/// polish start climbed to 0.67 in ten iterations and ended at the 4× worse
/// long-double-support walk, or reached the good one, as rounding fell. At
/// 1e-4 it stays in the source's basin: fig. 11 keeps its walk and fig. 13a
/// reaches a walk with double support 3.1 % below the zero-flight one.
pub const POLISH_MU_INIT: f64 = 1e-4;

/// Bound push κ₁ = κ₂ of a primal-only warm start (cold: 1e-2): the
/// neighbour's active bounds (F = F_max, ε_t stances) stay nearly active.
pub const WARM_BOUND_PUSH: f64 = 1e-3;

/// μ₀ of a warm start with the neighbour's multipliers (Ipopt's
/// `warm_start_init_point`): this many times the neighbour's final mean
/// complementarity, within [`WARM_DUAL_MU_RANGE`]. The neighbour's point is
/// not the new optimum, so its final μ (about 1e-9) would leave no room to
/// move: the barrier is raised a little above it.
pub const WARM_DUAL_MU_FACTOR: f64 = 1e3;

/// Bounds of the μ₀ of a dual warm start. On the bench-sweep map the
/// neighbour's mean complementarity is ~1e-9, so μ₀ is the lower bound;
/// 1e-8 and 1e-5 gave the same iteration counts (21 on average, against 30
/// for a primal-only warm start), under load, one run each.
pub const WARM_DUAL_MU_RANGE: (f64, f64) = (1e-6, 1e-4);

/// Bound pushes (primal κ₁ = κ₂ and the multiplier floor) of a dual warm
/// start: small, so the neighbour's active set starts nearly active and its
/// inactive bounds with nearly zero multipliers, as in its own optimum.
pub const WARM_DUAL_BOUND_PUSH: f64 = 1e-6;

/// The solver options of a warm start: primal-only (μ₀ =
/// [`WARM_MU_INIT`]) or, with the neighbour's multipliers, Ipopt's
/// `warm_start_init_point` with μ₀ from the neighbour's complementarity.
pub(crate) fn warm_options(o: &mut nlp::Options, duals: Option<&Multipliers>) {
    match duals {
        None => {
            o.mu_init = WARM_MU_INIT;
            o.bound_push = WARM_BOUND_PUSH;
            o.bound_frac = WARM_BOUND_PUSH;
        }
        Some(d) => {
            let (lo, hi) = WARM_DUAL_MU_RANGE;
            o.warm_start_init_point = true;
            o.mu_init = (d.mean_complementarity * WARM_DUAL_MU_FACTOR).clamp(lo, hi);
            o.warm_start_bound_push = WARM_DUAL_BOUND_PUSH;
            o.warm_start_bound_frac = WARM_DUAL_BOUND_PUSH;
            o.warm_start_mult_bound_push = WARM_DUAL_BOUND_PUSH;
        }
    }
}

/// The solver options of cold start `start`: the defaults, except that the
/// spring-mass start ([`GuessKind::SpringMass`]) is primal-only warm
/// ([`WARM_MU_INIT`], [`WARM_BOUND_PUSH`]). It is a work-free gait whose
/// smoothed cost is within ~10 % of the springy optimum; the cold μ₀ = 0.1
/// pulled it to 50 × that cost in three iterations (springy k = 16,
/// `s1 f s2 f`: 246 iterations cold, as many as the other families; 25
/// warm).
pub fn cold_start_options(o: &mut nlp::Options, start: StartSpec) {
    if start.kind == GuessKind::SpringMass {
        warm_options(o, None);
    }
}

/// Mean complementarity Σ sᵢzᵢ / (number of finite variable bounds) of a
/// solve's end point: about the barrier parameter it ended at.
pub(super) fn mean_complementarity(
    problem: &crate::transcription::GaitNlp,
    r: &nlp::Report,
) -> f64 {
    use nlp::Nlp;
    let (n, m) = (problem.num_variables(), problem.num_constraints());
    let (mut xl, mut xu) = (vec![0.0; n], vec![0.0; n]);
    let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
    problem.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
    let (mut sum, mut count) = (0.0, 0usize);
    for i in 0..n {
        if xl[i] == xu[i] {
            continue;
        }
        if xl[i].is_finite() {
            sum += (r.x[i] - xl[i]).abs() * r.z_l[i].abs();
            count += 1;
        }
        if xu[i].is_finite() {
            sum += (xu[i] - r.x[i]).abs() * r.z_u[i].abs();
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        sum / count as f64
    }
}
