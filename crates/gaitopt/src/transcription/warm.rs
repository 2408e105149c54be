//! Warm starts for continuation: the starting vector of a structure
//! at a new (V, D, spec) built from a converged solution of the *same*
//! structure at a neighbouring point.
//!
//! The stride is mapped in normalised phase, phase by phase: a phase keeps
//! its share of the period (durations scale with T = D/V), a node at
//! fraction s of its phase takes the linear interpolation of the neighbour's
//! nodes at the same s (so the interval count may change), and every
//! variable is scaled by the units it carries: positions by D, horizontal
//! velocity by V, vertical velocity by 1/T (the body height keeps its shape
//! in phase), force rates by 1/T; forces are kept (their stride average
//! carries body weight whatever T), clipped to the new F_max. Foot
//! positions scale with D. At the neighbour's own (V, D) and intervals the
//! map is the identity.

use super::layout::Layout;
use crate::gait::structure::Structure;
use serde::{Deserialize, Serialize};

/// A converged NLP point of one structure and what is needed to rebuild its
/// layout: the neighbour a warm start is resampled from. Not part of the
/// public solution JSON; sweeps keep one per structure (and may store it to
/// resume a sweep exactly).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Seed {
    /// The structure solved.
    pub structure: Structure,
    /// Intervals per single-stance phase.
    pub single_intervals: usize,
    /// Intervals per double-stance phase.
    pub double_intervals: usize,
    /// Stride length D of the solution.
    pub stride_length: f64,
    /// Period T of the solution.
    pub period: f64,
    /// Variables per contact per node (1, or 2 with force rates).
    pub per_contact: usize,
    /// The converged NLP vector (layout of the fields above).
    pub x: Vec<f64>,
    /// Whether `x` ends with the slacks of an exact work cost
    /// ([`super::layout::WorkSlacks`]). They are kept so the multipliers
    /// still fit the layout; a warm start recomputes them from the
    /// resampled point.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub work_slacks: bool,
    /// The converged multipliers, for a warm start of the duals
    /// ([`Seed::multipliers_for`]); `None` for a free-stride solution (its
    /// NLP has more variables and rows than the fixed-stride seed layout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multipliers: Option<Multipliers>,
}

/// Multipliers of a converged NLP in the sign convention of
/// [`crate::nlp::Report`] (`∇f + Jᵀλ − z_l + z_u = 0`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Multipliers {
    /// Constraint multipliers λ, one per NLP row.
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers, one per variable.
    pub z_l: Vec<f64>,
    /// Upper-bound multipliers, one per variable.
    pub z_u: Vec<f64>,
    /// Average complementarity Σ sᵢzᵢ / (number of bounds) at the end of the
    /// solve: about the barrier parameter μ the solve ended at.
    pub mean_complementarity: f64,
}

/// Why a seed cannot warm-start a layout.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WarmError {
    /// The seed solves another structure.
    #[error("warm start: seed of structure `{seed}` cannot start `{target}`")]
    Structure {
        /// The seed's structure.
        seed: String,
        /// The target's structure.
        target: String,
    },
    /// The seed has force rates and the target not, or the reverse (the leg
    /// model changed between the points).
    #[error("warm start: seed has {seed} variables per contact, the target {target}")]
    Model {
        /// Seed's variables per contact.
        seed: usize,
        /// Target's variables per contact.
        target: usize,
    },
    /// The seed's vector does not fit its own layout (a corrupt seed).
    #[error("warm start: seed vector has {got} entries, its layout {expected}")]
    Length {
        /// Entries of the seed's layout.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// Non-positive or non-finite D or T of seed or target.
    #[error("warm start: stride length and period must be positive and finite")]
    Scale,
}

impl Seed {
    /// The seed of a solved `layout` at `x`. A free-stride solution becomes
    /// the fixed-stride seed at its optimal D: the free variables (D and the
    /// next footfalls, appended after the fixed layout) are dropped, since
    /// the fixed layout places the shifted feet at x_c + D itself.
    pub fn new(layout: &Layout, mut x: Vec<f64>) -> Seed {
        let (stride_length, period, work_slacks) = match layout.free_stride {
            Some(f) => {
                let d = x[f.index];
                // the slacks come after the free variables: dropped too
                x.truncate(f.index);
                (d, d / f.speed, false)
            }
            None => (
                layout.stride_length,
                layout.period,
                layout.work_slacks.is_some(),
            ),
        };
        let intervals = |want: fn(&super::layout::PhaseLayout) -> bool| {
            layout
                .phases
                .iter()
                .find(|p| want(p))
                .map_or(0, |p| p.intervals)
        };
        Seed {
            structure: layout.structure.clone(),
            single_intervals: intervals(|p| p.kind.is_single_stance()),
            double_intervals: intervals(|p| p.kind == crate::gait::structure::PhaseKind::Double),
            stride_length,
            period,
            per_contact: layout.per_contact,
            x,
            work_slacks,
            multipliers: None,
        }
    }

    /// This seed with the multipliers of its solve; they are kept only when
    /// they live on the seed's layout (not for a free stride, whose extra
    /// variables [`Seed::new`] dropped).
    pub fn with_multipliers(mut self, m: Multipliers) -> Seed {
        let n = self.x.len();
        if m.z_l.len() == n && m.z_u.len() == n {
            self.multipliers = Some(m);
        }
        self
    }

    /// The multipliers to warm-start `target` with: only when the target's
    /// NLP is laid out exactly as the seed's (same structure, leg model,
    /// interval counts and no free stride), so that every multiplier
    /// belongs to the same variable or row. Multipliers are not rescaled:
    /// unlike the primal variables they carry the cost's units, which
    /// between neighbours change by a factor near one (Ipopt's warm start
    /// does not rescale them either).
    pub fn multipliers_for(&self, target: &Layout) -> Option<&Multipliers> {
        let src = self.layout();
        let same = target.free_stride.is_none()
            && target.structure == self.structure
            && target.per_contact == self.per_contact
            && target.n == src.n
            && target
                .phases
                .iter()
                .zip(&src.phases)
                .all(|(a, b)| a.intervals == b.intervals);
        self.multipliers
            .as_ref()
            .filter(|m| same && m.z_l.len() == target.n)
    }

    /// The seed's own layout.
    pub fn layout(&self) -> Layout {
        let layout = Layout::new(
            &self.structure,
            self.single_intervals.max(1),
            self.double_intervals.max(1),
            self.stride_length,
            self.period,
            self.per_contact,
        );
        if self.work_slacks {
            layout.with_work_slacks()
        } else {
            layout
        }
    }
}

/// The seed's layout, checked against `target` (of any structure): the same
/// leg model, a point of the seed's own length, and finite positive
/// stride lengths and periods on both sides (they scale the resampling).
pub(super) fn source_layout(seed: &Seed, target: &Layout) -> Result<Layout, WarmError> {
    if seed.per_contact != target.per_contact {
        return Err(WarmError::Model {
            seed: seed.per_contact,
            target: target.per_contact,
        });
    }
    let src = seed.layout();
    if seed.x.len() != src.n {
        return Err(WarmError::Length {
            expected: src.n,
            got: seed.x.len(),
        });
    }
    let ok = |v: f64| v.is_finite() && v > 0.0;
    if !(ok(src.stride_length) && ok(src.period) && ok(target.stride_length) && ok(target.period)) {
        return Err(WarmError::Scale);
    }
    Ok(src)
}

/// The starting vector for `target` (same structure) resampled from `seed`;
/// `max_leg_force` is the target's F_max (forces are clipped below it).
pub fn warm_point(seed: &Seed, target: &Layout, max_leg_force: f64) -> Result<Vec<f64>, WarmError> {
    if seed.structure != target.structure {
        return Err(WarmError::Structure {
            seed: seed.structure.to_string(),
            target: target.structure.to_string(),
        });
    }
    let src = source_layout(seed, target)?;
    let xs = &seed.x;
    let d_ratio = target.stride_length / src.stride_length;
    let t_ratio = target.period / src.period;
    let v_ratio = d_ratio / t_ratio;
    let mut x = vec![0.0; target.n];
    for (p, (old, new)) in src.phases.iter().zip(&target.phases).enumerate() {
        debug_assert_eq!(old.kind, new.kind, "phase {p}");
        x[new.duration] = xs[old.duration] * t_ratio;
        let stride = old.node_stride();
        for k in 0..new.nodes() {
            // position of node k in the old phase's node index
            let s = if new.intervals == 0 {
                0.0
            } else {
                k as f64 * old.intervals as f64 / new.intervals as f64
            };
            let k0 = (s.floor() as usize).min(old.intervals);
            let k1 = (k0 + 1).min(old.intervals);
            let w = s - k0 as f64;
            let at = |j: usize| (1.0 - w) * xs[old.node(k0) + j] + w * xs[old.node(k1) + j];
            let b = new.node(k);
            x[b] = at(0) * d_ratio;
            x[b + 1] = at(1);
            x[b + 2] = at(2) * v_ratio;
            x[b + 3] = at(3) / t_ratio;
            for c in 0..new.contacts.len() {
                let off = old.force(0, c) - old.node(0);
                debug_assert!(off < stride);
                x[new.force(k, c)] = at(off).clamp(0.0, max_leg_force);
                if let (Some(jo), Some(jn)) = (old.force_rate(0, c), new.force_rate(k, c)) {
                    x[jn] = at(jo - old.node(0)) / t_ratio;
                }
            }
        }
    }
    for leg in 0..2 {
        x[target.foot[leg]] = xs[src.foot[leg]] * d_ratio;
    }
    target.unset_work_slacks(&mut x);
    copy_work_slacks(&src, target, xs, d_ratio, &mut x);
    Ok(x)
}

/// The seed's work slacks, where seed and target have them on the same
/// quadrature points (every phase with the same intervals). A slack is an
/// energy τ·[P]⁺ and scales as force × displacement, so by D. Elsewhere
/// they stay unset (NaN) and [`super::nlp::GaitNlp::with_work_slacks`]
/// lays them out from the resampled point.
fn copy_work_slacks(src: &Layout, target: &Layout, xs: &[f64], d_ratio: f64, x: &mut [f64]) {
    let (Some(a), Some(b)) = (&src.work_slacks, &target.work_slacks) else {
        return;
    };
    let same = src
        .phases
        .iter()
        .zip(&target.phases)
        .all(|(p, q)| p.intervals == q.intervals && p.contacts.len() == q.contacts.len());
    if !same {
        return;
    }
    for (p, ph) in target.phases.iter().enumerate() {
        if let (Some(i), Some(j)) = (a.first[p], b.first[p]) {
            let len = ph.contacts.len() * super::layout::WorkSlacks::points(ph.intervals);
            for k in 0..len {
                x[j + k] = xs[i + k] * d_ratio;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(s: &Structure, n: usize, d: f64, t: f64, pc: usize) -> Layout {
        Layout::new(s, n, (n / 4).max(4), d, t, pc)
    }

    fn filled(l: &Layout) -> Vec<f64> {
        (0..l.n)
            .map(|i| 0.1 + (i as f64 * 0.37).sin().abs())
            .collect()
    }

    #[test]
    fn same_point_and_intervals_is_the_identity() {
        for s in Structure::all_primary() {
            for pc in [1, 2] {
                let l = layout(&s, 12, 1.4, 3.5, pc);
                let x = filled(&l);
                let seed = Seed::new(&l, x.clone());
                assert_eq!(seed.layout().n, l.n);
                assert_eq!(warm_point(&seed, &l, 10.0).unwrap(), x, "{s}");
            }
        }
    }

    #[test]
    fn scaling_follows_units_and_resampling_is_linear_in_phase() {
        let s = Structure::walking();
        let a = layout(&s, 8, 1.0, 2.0, 2);
        // a linear-in-node profile per phase resamples exactly
        let mut x = vec![0.0; a.n];
        for ph in &a.phases {
            x[ph.duration] = 0.5;
            for k in 0..ph.nodes() {
                let b = ph.node(k);
                for j in 0..ph.node_stride() {
                    x[b + j] = 1.0 + j as f64 + k as f64 / ph.intervals.max(1) as f64;
                }
            }
        }
        x[a.foot[0]] = 0.3;
        x[a.foot[1]] = 0.8;
        let seed = Seed::new(&a, x.clone());
        // D × 1.5, T × 2 (so V × 0.75), twice the intervals
        let b = layout(&s, 16, 1.5, 4.0, 2);
        let y = warm_point(&seed, &b, 100.0).unwrap();
        assert_eq!(y[b.foot[0]], 0.3 * 1.5);
        assert_eq!(y[b.foot[1]], 0.8 * 1.5);
        for (po, pn) in a.phases.iter().zip(&b.phases) {
            assert_eq!(y[pn.duration], 0.5 * 2.0);
            for k in 0..pn.nodes() {
                let s = k as f64 / pn.intervals.max(1) as f64;
                let n = pn.node(k);
                let close = |got: f64, want: f64| (got - want).abs() < 1e-12;
                assert!(close(y[n], (1.0 + s) * 1.5));
                assert!(close(y[n + 1], 2.0 + s));
                assert!(close(y[n + 2], (3.0 + s) * 0.75));
                assert!(close(y[n + 3], (4.0 + s) / 2.0));
                for c in 0..pn.contacts.len() {
                    let off = po.force(0, c) - po.node(0);
                    assert!(close(y[pn.force(k, c)], 1.0 + off as f64 + s));
                    assert!(close(
                        y[pn.force_rate(k, c).unwrap()],
                        (2.0 + off as f64 + s) / 2.0
                    ));
                }
            }
        }
    }

    #[test]
    fn mismatches_are_errors() {
        let a = layout(&Structure::walking(), 8, 1.0, 2.0, 1);
        let seed = Seed::new(&a, filled(&a));
        let run = layout(&Structure::running(), 8, 1.0, 2.0, 1);
        assert!(matches!(
            warm_point(&seed, &run, 3.0),
            Err(WarmError::Structure { .. })
        ));
        let springy = layout(&Structure::walking(), 8, 1.0, 2.0, 2);
        assert!(matches!(
            warm_point(&seed, &springy, 3.0),
            Err(WarmError::Model { .. })
        ));
        let mut short = seed.clone();
        short.x.pop();
        assert!(matches!(
            warm_point(&short, &a, 3.0),
            Err(WarmError::Length { .. })
        ));
    }
}
