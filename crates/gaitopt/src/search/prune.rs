//! Stopping starts early that cannot beat the best one found.

use crate::gait::structure::Structure;
use crate::nlp;
use crate::spec::ProblemSpec;

/// Margin of [`dominated`]: a start is pruned only when even its lower
/// estimate is this much (relative) above the best objective found.
pub const PRUNE_MARGIN: f64 = 0.05;

/// Whether a running start is clearly dominated by the incumbent objective
/// `best`: its iterate is feasible (violation ≤ 1e-6) and nearly stationary
/// (dual infeasibility ≤ 1e-3), and its objective minus the complementarity
/// gap Σ sᵢzᵢ — the weak-duality lower bound on where its barrier path
/// ends, exact for a convex problem — still exceeds `best` by
/// [`PRUNE_MARGIN`]. Near a local optimum the interior-point method only
/// removes that gap, so such a start cannot end below the incumbent.
pub fn dominated(it: &nlp::IterateInfo, best: f64) -> bool {
    best.is_finite()
        && it.iteration >= 3
        && it.primal_infeasibility <= 1e-6
        && it.dual_infeasibility <= 1e-3
        && it.objective - it.complementarity_gap > best + PRUNE_MARGIN * best.abs() + 1e-6
}

/// A lower bound on the objective of every gait of `structure` for `spec`,
/// known before solving: the ε-floor of a smoothed work cost (supplement
/// §2.1). With P = F_m v_m the smoothed rate is
/// (b₁ − b₂)/2 · P + (b₁ + b₂)/2 · √(P² + ε²) ≥ (b₁ − b₂)/2 · P + (b₁ + b₂)/2 · ε
/// for every leg on the ground. Over a periodic level stride the muscles'
/// net work ∫ P dt is zero (the body's energy and, for a springy leg, the
/// spring's, which is zero at touchdown and lift-off, return to their
/// start), so the cost is at least (b₁ + b₂)/2 · ε times the legs' total
/// ground time. A structure without flight has a leg on the ground at
/// every instant, so that time is at least T: the floor is
/// Σ w (b₁ + b₂)/2 · ε · T, per distance (÷ D = ÷ V T) with a free stride.
/// `None` for a structure with a flight (its ground time has no bound
/// above zero) and for a cost with a term that may be negative (only work
/// and force-power terms, both ≥ 0, are counted). The collocation's
/// quadrature integrates a constant exactly, so the floor holds for the
/// NLP's objective up to the discrete net work (≈ 1e-13 at the springy
/// k = 16 optimum), far inside [`PRUNE_MARGIN`].
pub fn objective_floor(spec: &ProblemSpec, structure: &Structure) -> Option<f64> {
    use crate::cost::CostTerm;
    if structure
        .phases()
        .contains(&crate::gait::structure::PhaseKind::Flight)
    {
        return None;
    }
    let mut rate = 0.0;
    for (w, term) in &spec.cost_model().terms {
        match term {
            CostTerm::Work { b1, b2, smoothing } => rate += w * 0.5 * (b1 + b2) * smoothing,
            CostTerm::ForcePower { .. } => {}
            _ => return None,
        }
        if *w < 0.0 {
            return None;
        }
    }
    let per_stride = rate * spec.period();
    Some(if spec.stride.is_free() {
        rate / spec.speed
    } else {
        per_stride
    })
    .filter(|f| *f > 0.0)
}

/// Whether a structure whose [`objective_floor`] is `floor` cannot reach
/// the incumbent `best`: the floor exceeds it by [`PRUNE_MARGIN`] (the
/// margin of [`dominated`]). Its starts stop at their first iteration as
/// `pruned`.
pub fn floor_dominated(floor: Option<f64>, best: f64) -> bool {
    floor.is_some_and(|f| best.is_finite() && f > best + PRUNE_MARGIN * best.abs() + 1e-6)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn it(objective: f64, gap: f64, inf_pr: f64, inf_du: f64) -> nlp::IterateInfo {
        nlp::IterateInfo {
            iteration: 10,
            objective,
            primal_infeasibility: inf_pr,
            dual_infeasibility: inf_du,
            complementarity_gap: gap,
            mu: 1e-4,
        }
    }

    #[test]
    fn only_feasible_stationary_starts_whose_lower_estimate_clears_the_margin_are_pruned() {
        let best = 1.0;
        assert!(dominated(&it(1.2, 0.1, 1e-8, 1e-5), best));
        // the gap could still close below best·(1 + margin)
        assert!(!dominated(&it(1.2, 0.2, 1e-8, 1e-5), best));
        // infeasible or far from stationary: the objective says nothing yet
        assert!(!dominated(&it(2.0, 0.0, 1e-3, 1e-5), best));
        assert!(!dominated(&it(2.0, 0.0, 1e-8, 1.0), best));
        // no incumbent yet
        assert!(!dominated(&it(2.0, 0.0, 1e-8, 1e-5), f64::INFINITY));
    }
}
