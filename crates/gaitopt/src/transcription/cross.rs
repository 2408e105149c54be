//! Cross-structure starts: the starting vector of one structure
//! built from a converged solution of *another* structure of the same spec,
//! for the search's polish step.
//!
//! The source gait is read as a continuous trajectory over one stride: the
//! body state (collocation nodes interpolated linearly, flights on their
//! exact ballistic arc) and, per leg, whether it is on the ground and with
//! which force. Its contact schedule, with phases shorter than
//! [`DROPPED_PHASE_SHARE`] of T dropped, is aligned with the target's phase
//! sequence: every rotation (which source event the target's time origin
//! sits on) and both leg labellings are tried, and within each an edit
//! alignment matches phases of equal contact, inserts the target's extra
//! phases at a phase boundary and lets a neighbour absorb a source phase
//! the target lacks. The cheapest alignment (time whose contact is wrong,
//! plus a fixed charge per inserted phase) gives each target phase a span
//! of source time; a target node takes the source
//! state at the same time, shifted so that x(0) = 0. An inserted phase
//! gets [`INSERTED_PHASE_SHARE`] of T, centred on its source event and
//! taken from its neighbours, so the start follows the source trajectory
//! in time exactly. A target contact takes the force of its source leg
//! where that leg is on the ground and zero where it swings.

use super::layout::Layout;
use super::warm::{source_layout, Seed, WarmError};
use crate::gait::structure::PhaseKind;

/// Duration given to a target phase the source gait lacks, as a share of T.
/// 2 %: small enough that the start stays the source gait (the other phases
/// shrink by 2 % each), large enough that the new phase's collocation step
/// is not degenerate (a 2 % phase of 240 intervals per stride still has
/// steps ≈ 1e-4 T) and the solver can grow it or drive it to zero.
pub const INSERTED_PHASE_SHARE: f64 = 0.02;

/// Source phases shorter than this share of T count as absent (as in the
/// search's clustering of distinct gaits): a converged `f s1 d s2` with
/// 0.0001 T of flight is a walk.
pub const DROPPED_PHASE_SHARE: f64 = 0.01;

/// The source gait as a function of time over one stride, extended
/// periodically (x advances by D per stride).
struct Trajectory<'a> {
    layout: Layout,
    x: &'a [f64],
    /// Start time of each phase; `ends[p]` its end (the last is T).
    starts: Vec<f64>,
    ends: Vec<f64>,
}

/// Which phase owns a time that falls on a phase boundary.
#[derive(Clone, Copy, PartialEq)]
enum Side {
    /// The phase ending there (a target phase's last node).
    Left,
    /// The phase starting there (a target phase's first node).
    Right,
}

impl<'a> Trajectory<'a> {
    fn new(layout: Layout, x: &'a [f64]) -> Self {
        let mut starts = Vec::with_capacity(layout.phases.len());
        let mut t = 0.0;
        for ph in &layout.phases {
            starts.push(t);
            t += x[ph.duration].max(0.0);
        }
        let total = t;
        let mut ends: Vec<f64> = starts.iter().skip(1).copied().collect();
        ends.push(total);
        Trajectory {
            layout,
            x,
            starts,
            ends,
        }
    }

    fn period(&self) -> f64 {
        *self.ends.last().expect("a structure has phases")
    }

    /// (stride index k, phase, time within the phase) of time `t`.
    fn locate(&self, t: f64, side: Side) -> (f64, usize, f64) {
        let period = self.period();
        let mut k = (t / period).floor();
        let mut u = t - k * period;
        if side == Side::Left && u <= 0.0 {
            k -= 1.0;
            u += period;
        }
        let last = self.ends.len() - 1;
        let p = match side {
            Side::Left => self.ends.iter().position(|&e| u <= e),
            Side::Right => self.ends.iter().position(|&e| u < e),
        }
        .unwrap_or(last);
        (k, p, u - self.starts[p])
    }

    /// Node interpolation within collocated phase `p` at local time `u`:
    /// (node k0, node k1, weight of k1).
    fn nodes(&self, p: usize, u: f64) -> (usize, usize, f64) {
        let ph = &self.layout.phases[p];
        let tau = self.x[ph.duration];
        let s = if tau > 0.0 {
            (u / tau).clamp(0.0, 1.0) * ph.intervals as f64
        } else {
            0.0
        };
        let k0 = (s.floor() as usize).min(ph.intervals);
        let k1 = (k0 + 1).min(ph.intervals);
        (k0, k1, s - k0 as f64)
    }

    /// Body state [x, y, vx, vy] at time `t`.
    fn state(&self, t: f64, side: Side) -> [f64; 4] {
        let (k, p, u) = self.locate(t, side);
        let ph = &self.layout.phases[p];
        let x = self.x;
        let mut s = if ph.is_collocated() {
            let (k0, k1, w) = self.nodes(p, u);
            let (a, b) = (ph.node(k0), ph.node(k1));
            std::array::from_fn(|j| (1.0 - w) * x[a + j] + w * x[b + j])
        } else {
            // the exact ballistic arc (gravity 1 in the paper's units)
            let b = ph.node(0);
            [
                x[b] + x[b + 2] * u,
                x[b + 1] + x[b + 3] * u - 0.5 * u * u,
                x[b + 2],
                x[b + 3] - u,
            ]
        };
        s[0] += k * self.layout.stride_length;
        s
    }

    /// Leg `leg`'s (force, force rate) at time `t`, or `None` in swing.
    fn leg(&self, t: f64, leg: usize, side: Side) -> Option<(f64, f64)> {
        let (_, p, u) = self.locate(t, side);
        let ph = &self.layout.phases[p];
        let c = ph.contact_index(leg)?;
        let (k0, k1, w) = self.nodes(p, u);
        let at = |i: usize, j: usize| (1.0 - w) * self.x[i] + w * self.x[j];
        let force = at(ph.force(k0, c), ph.force(k1, c));
        let rate = match (ph.force_rate(k0, c), ph.force_rate(k1, c)) {
            (Some(a), Some(b)) => at(a, b),
            _ => 0.0,
        };
        Some((force, rate))
    }
}

/// One step of the alignment of target phases with source phases.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    /// The target phase takes the source phase's time (same contacts, or
    /// not: a substitution charged its duration).
    Take,
    /// A target phase the source lacks: zero source time.
    Insert,
    /// A source phase the target lacks: the previous target phase absorbs it.
    Absorb,
}

/// The swapped-leg name of a phase.
fn swapped(k: PhaseKind) -> PhaseKind {
    match k {
        PhaseKind::Stance1 => PhaseKind::Stance2,
        PhaseKind::Stance2 => PhaseKind::Stance1,
        other => other,
    }
}

/// Cheapest edit alignment of `target` with `source` (kind, duration):
/// its cost and its operations in order.
fn align(target: &[PhaseKind], source: &[(PhaseKind, f64)], insert_cost: f64) -> (f64, Vec<Op>) {
    let (m, n) = (target.len(), source.len());
    let mut cost = vec![vec![f64::INFINITY; n + 1]; m + 1];
    cost[0][0] = 0.0;
    for i in 0..=m {
        for j in 0..=n {
            let c = cost[i][j];
            if !c.is_finite() {
                continue;
            }
            if i < m && j < n {
                let sub = if target[i] == source[j].0 {
                    0.0
                } else {
                    source[j].1
                };
                cost[i + 1][j + 1] = cost[i + 1][j + 1].min(c + sub);
            }
            if i < m {
                cost[i + 1][j] = cost[i + 1][j].min(c + insert_cost);
            }
            if j < n {
                cost[i][j + 1] = cost[i][j + 1].min(c + source[j].1);
            }
        }
    }
    // trace back, preferring Take, then Insert, then Absorb on ties
    let mut ops = Vec::new();
    let (mut i, mut j) = (m, n);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs());
    while i > 0 || j > 0 {
        if i > 0 && j > 0 {
            let sub = if target[i - 1] == source[j - 1].0 {
                0.0
            } else {
                source[j - 1].1
            };
            if close(cost[i][j], cost[i - 1][j - 1] + sub) {
                ops.push(Op::Take);
                i -= 1;
                j -= 1;
                continue;
            }
        }
        if i > 0 && close(cost[i][j], cost[i - 1][j] + insert_cost) {
            ops.push(Op::Insert);
            i -= 1;
            continue;
        }
        ops.push(Op::Absorb);
        j -= 1;
    }
    ops.reverse();
    (cost[m][n], ops)
}

/// How the target's phases sit on the source's time line.
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// Target leg `l` is source leg `legs[l]` (swapped legs: `[1, 0]`).
    pub legs: [usize; 2],
    /// Target phase boundaries in source time: phase p spans
    /// `[bounds[p], bounds[p + 1]]`; `bounds[0]` is the time origin and the
    /// last is one period later.
    pub bounds: Vec<f64>,
    /// Whether each target phase is inserted (absent from the source).
    pub inserted: Vec<bool>,
}

/// The alignment of `target`'s phases with the gait `seed`.
pub fn alignment(seed: &Seed, target: &Layout) -> Result<Alignment, WarmError> {
    let src = source_layout(seed, target)?;
    let traj = Trajectory::new(src, &seed.x);
    Ok(align_trajectory(&traj, target))
}

fn align_trajectory(traj: &Trajectory, target: &Layout) -> Alignment {
    let period = traj.period();
    // the source's contact schedule, short phases dropped (their time goes
    // to the kept phase before them) and equal neighbours merged
    let mut kept: Vec<(PhaseKind, f64)> = Vec::new();
    for (p, ph) in traj.layout.phases.iter().enumerate() {
        let d = traj.ends[p] - traj.starts[p];
        if d >= DROPPED_PHASE_SHARE * period && kept.last().is_none_or(|k| k.0 != ph.kind) {
            kept.push((ph.kind, traj.starts[p]));
        }
    }
    if kept.len() > 1 && kept[0].0 == kept[kept.len() - 1].0 {
        // the first phase continues the last one across the stride end
        let (kind, t) = kept.pop().expect("len > 1");
        kept[0] = (kind, t - period);
    }
    if kept.is_empty() {
        // no phase reaches 1 % of T (cannot happen for a converged gait):
        // keep them all
        kept = traj
            .layout
            .phases
            .iter()
            .zip(&traj.starts)
            .map(|(ph, &t)| (ph.kind, t))
            .collect();
    }
    let n = kept.len();
    let start_of = |j: usize, r: usize| {
        let i = (r + j) % n;
        kept[i].1 + if r + j >= n { period } else { 0.0 }
    };
    let target_kinds: Vec<PhaseKind> = target.phases.iter().map(|p| p.kind).collect();
    let insert_cost = INSERTED_PHASE_SHARE * period;
    let mut best: Option<(f64, [usize; 2], usize, Vec<Op>)> = None;
    for legs in [[0, 1], [1, 0]] {
        for r in 0..n {
            let source: Vec<(PhaseKind, f64)> = (0..n)
                .map(|j| {
                    let k = kept[(r + j) % n].0;
                    let k = if legs[0] == 1 { swapped(k) } else { k };
                    (k, start_of(j + 1, r) - start_of(j, r))
                })
                .collect();
            let (cost, ops) = align(&target_kinds, &source, insert_cost);
            if best.as_ref().is_none_or(|b| cost < b.0 - 1e-12 * period) {
                best = Some((cost, legs, r, ops));
            }
        }
    }
    let (_, legs, r, ops) = best.expect("two labellings, n ≥ 1 rotations");
    let t0 = start_of(0, r);
    let mut bounds = vec![t0];
    let mut inserted = Vec::with_capacity(target_kinds.len());
    let mut j = 0;
    for op in ops {
        match op {
            Op::Take => {
                j += 1;
                bounds.push(start_of(j, r));
                inserted.push(false);
            }
            Op::Insert => {
                bounds.push(*bounds.last().expect("origin"));
                inserted.push(true);
            }
            Op::Absorb => {
                j += 1;
                // the previous target phase grows over it; before the first
                // target phase the first one starts earlier (at the origin)
                if bounds.len() > 1 {
                    *bounds.last_mut().expect("len > 1") = start_of(j, r);
                }
            }
        }
    }
    *bounds.last_mut().expect("origin") = t0 + period;
    Alignment {
        legs,
        bounds,
        inserted,
    }
}

/// The target's phase boundaries in source time. Each inserted phase (a
/// run of them at one source event) is centred on its event with its
/// floor, [`INSERTED_PHASE_SHARE`] of T (at least 1.5 ε_t for a single
/// stance), taking the time from its two neighbours; every other boundary
/// stays on its source event. Target time is then source time: the start
/// follows the source trajectory exactly, and only the contacts of the
/// inserted phases differ from it. If the neighbours are too short to give
/// that time, every phase is scaled instead (inserted ones at their floor,
/// the others shrunk in proportion to keep T).
fn boundaries(al: &Alignment, target: &Layout, min_stance_time: f64) -> Vec<f64> {
    let c = &al.bounds;
    let m = target.phases.len();
    let period = c[m] - c[0];
    let floor: Vec<f64> = target
        .phases
        .iter()
        .map(|p| {
            let f = INSERTED_PHASE_SHARE * period;
            if p.kind.is_single_stance() {
                f.max(1.5 * min_stance_time)
            } else {
                f
            }
        })
        .collect();
    // work from a phase that is not inserted (one always is: the source
    // has a phase), so that no run of inserted phases wraps the origin
    let r = (0..m).find(|&p| !al.inserted[p]).unwrap_or(0);
    let idx = |j: usize| (r + j) % m;
    let wrap = |j: usize| if r + j >= m { period } else { 0.0 };
    let mut e: Vec<f64> = (0..=m).map(|j| c[idx(j)] + wrap(j)).collect();
    e[m] = e[0] + period;
    let mut j = 0;
    while j < m {
        if !al.inserted[idx(j)] {
            j += 1;
            continue;
        }
        let run_end = (j..m).find(|&k| !al.inserted[idx(k)]).unwrap_or(m);
        let total: f64 = (j..run_end).map(|k| floor[idx(k)]).sum();
        let mut t = e[j] - 0.5 * total;
        for k in j..run_end {
            e[k] = t;
            t += floor[idx(k)];
        }
        e[run_end] = t;
        j = run_end;
    }
    // a run before the stride end moves the start of phase r with it
    e[0] = e[m] - period;
    let mut b = vec![0.0; m + 1];
    for j in 0..m {
        b[idx(j)] = e[j] - wrap(j);
    }
    b[m] = b[0] + period;
    if b.windows(2).all(|w| w[1] > w[0]) {
        return b;
    }
    let span: Vec<f64> = c.windows(2).map(|w| w[1] - w[0]).collect();
    let fixed: f64 = (0..m).filter(|&p| al.inserted[p]).map(|p| floor[p]).sum();
    let free: f64 = (0..m).filter(|&p| !al.inserted[p]).map(|p| span[p]).sum();
    let shrink = if free > 0.0 {
        ((period - fixed) / free).max(0.0)
    } else {
        0.0
    };
    let mut b = vec![c[0]];
    for p in 0..m {
        let d = if al.inserted[p] {
            floor[p]
        } else {
            span[p] * shrink
        };
        b.push(b[p] + d);
    }
    b
}

/// The starting vector for `target` (any structure) mapped from the
/// converged gait `seed` (same leg model); `max_leg_force` is the target's
/// F_max (forces are clipped below it), `min_stance_time` its ε_t.
pub fn cross_point(
    seed: &Seed,
    target: &Layout,
    max_leg_force: f64,
    min_stance_time: f64,
) -> Result<Vec<f64>, WarmError> {
    let src = source_layout(seed, target)?;
    let traj = Trajectory::new(src, &seed.x);
    let al = align_trajectory(&traj, target);
    let bounds = boundaries(&al, target, min_stance_time);
    // the target's period may differ from the source's (a free stride's
    // clamped D): durations scale with it
    let t_ratio = target.period / traj.period();
    let origin = traj.state(bounds[0], Side::Right)[0];
    // positions scale with D (a free stride's clamped D), like a warm start
    let d_ratio = target.stride_length / traj.layout.stride_length;
    let mut x = vec![0.0; target.n];
    for (p, ph) in target.phases.iter().enumerate() {
        let (a, b) = (bounds[p], bounds[p + 1]);
        x[ph.duration] = (b - a) * t_ratio;
        for k in 0..ph.nodes() {
            let s = if ph.intervals == 0 {
                0.0
            } else {
                k as f64 / ph.intervals as f64
            };
            let side = if k > 0 && k == ph.intervals {
                Side::Left
            } else {
                Side::Right
            };
            let t = a + s * (b - a);
            let st = traj.state(t, side);
            let node = ph.node(k);
            x[node] = (st[0] - origin) * d_ratio;
            x[node + 1] = st[1];
            x[node + 2] = st[2];
            x[node + 3] = st[3];
            for (c, contact) in ph.contacts.iter().enumerate() {
                let (f, rate) = traj
                    .leg(t, al.legs[contact.leg], side)
                    .unwrap_or((0.0, 0.0));
                x[ph.force(k, c)] = f.clamp(0.0, max_leg_force);
                if let Some(j) = ph.force_rate(k, c) {
                    x[j] = rate;
                }
            }
        }
    }
    // feet: the source leg's footfall nearest the body at mid-stance of the
    // target leg, in the target's coordinates (a wrapped stance stands on
    // x_c + D during its phases before the stride end)
    let d_src = traj.layout.stride_length;
    for leg in 0..2 {
        let (block, _) = target.structure.contact_block(leg);
        let first = block[0];
        let last = *block.last().expect("non-empty");
        let t_td = bounds[first];
        let mut t_lo = bounds[last + 1];
        if last < first {
            t_lo += traj.period();
        }
        let mid = 0.5 * (t_td + t_lo);
        let body = traj.state(mid, Side::Right)[0];
        let foot = traj.x[traj.layout.foot[al.legs[leg]]];
        let k = ((body - foot) / d_src).round();
        let footfall = foot + k * d_src;
        let shift = target.phases[first].contacts[target.phases[first]
            .contact_index(leg)
            .expect("leg in contact at its touchdown")]
        .foot_shift;
        x[target.foot[leg]] = (footfall - origin) * d_ratio - shift;
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::structure::Structure;

    /// A gait-like point: nodes advance in x at V = 1 along each phase's
    /// span, forces positive and varying, feet under the body.
    fn point(l: &Layout) -> Vec<f64> {
        let mut x = vec![0.0; l.n];
        let per_phase = l.period / l.phases.len() as f64;
        let mut t = 0.0;
        for ph in &l.phases {
            x[ph.duration] = per_phase;
            for k in 0..ph.nodes() {
                let tk = t + per_phase * k as f64 / ph.intervals.max(1) as f64;
                let b = ph.node(k);
                x[b] = tk * l.stride_length / l.period;
                x[b + 1] = 0.9 + 0.05 * tk.sin();
                x[b + 2] = l.stride_length / l.period;
                x[b + 3] = 0.05 * tk.cos();
                for c in 0..ph.contacts.len() {
                    x[ph.force(k, c)] = 0.5 + 0.1 * (tk + c as f64).sin();
                    if let Some(j) = ph.force_rate(k, c) {
                        x[j] = 0.1 * (tk + c as f64).cos();
                    }
                }
            }
            t += per_phase;
        }
        x[l.foot[0]] = 0.25 * l.stride_length;
        x[l.foot[1]] = 0.75 * l.stride_length;
        x
    }

    /// `x` with phase durations `dur` and the body moving at V = D/T along them.
    fn retimed(l: &Layout, mut x: Vec<f64>, dur: &[f64]) -> Vec<f64> {
        let mut t = 0.0;
        for (ph, d) in l.phases.iter().zip(dur) {
            x[ph.duration] = *d;
            for k in 0..ph.nodes() {
                let tk = t + d * k as f64 / ph.intervals.max(1) as f64;
                x[ph.node(k)] = tk * l.stride_length / l.period;
            }
            t += d;
        }
        x
    }

    fn layout(s: &str, pc: usize) -> Layout {
        Layout::new(&s.parse::<Structure>().unwrap(), 8, 4, 1.2, 3.0, pc)
    }

    #[test]
    fn onto_its_own_structure_is_the_identity() {
        for s in Structure::all_primary() {
            for pc in [1, 2] {
                let l = Layout::new(&s, 8, 4, 1.2, 3.0, pc);
                let x = point(&l);
                let seed = Seed::new(&l, x.clone());
                let y = cross_point(&seed, &l, 10.0, 0.01).unwrap();
                for (i, (a, b)) in x.iter().zip(&y).enumerate() {
                    assert!((a - b).abs() < 1e-12, "{s} pc {pc} var {i}: {a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn a_rotated_structure_starts_at_the_matching_event_and_maps_back_exactly() {
        // `d s1 d s2` is `s1 d s2 d` with its origin moved back to the
        // preceding double stance: no phase is inserted, the time origin
        // moves by one phase and the round trip is exact
        let a = layout("s1 d s2 d", 1);
        let b = layout("d s1 d s2", 1);
        let x = point(&a);
        let y = cross_point(&Seed::new(&a, x.clone()), &b, 10.0, 0.01).unwrap();
        let al = alignment(&Seed::new(&a, x.clone()), &b).unwrap();
        assert_eq!(al.legs, [0, 1]);
        assert!(al.inserted.iter().all(|i| !i));
        assert!((al.bounds[0] - 2.25).abs() < 1e-12, "{:?}", al.bounds);
        assert_eq!(y[b.phases[0].node(0)], 0.0, "x(0) = 0");
        let back = cross_point(&Seed::new(&b, y), &a, 10.0, 0.01).unwrap();
        for (i, (p, q)) in x.iter().zip(&back).enumerate() {
            assert!((p - q).abs() < 1e-12, "var {i}: {p} vs {q}");
        }
    }

    #[test]
    fn a_missing_phase_is_inserted_short_and_its_swing_leg_has_no_force() {
        // a walk without double support mapped onto `s1 d s2 d`: each d is
        // inserted with 2 % of T, the stances shrink to keep T
        let a = layout("s1 f s2 f", 1);
        // the flights vanish: single stances take the whole stride
        let x = retimed(&a, point(&a), &[1.5, 0.0, 1.5, 0.0]);
        let b = layout("s1 d s2 d", 1);
        let seed = Seed::new(&a, x);
        let al = alignment(&seed, &b).unwrap();
        assert_eq!(al.inserted, vec![false, true, false, true]);
        let y = cross_point(&seed, &b, 10.0, 0.01).unwrap();
        let dur: Vec<f64> = b.phases.iter().map(|p| y[p.duration]).collect();
        let t: f64 = dur.iter().sum();
        assert!((t - 3.0).abs() < 1e-12, "Σ τ = T: {dur:?}");
        assert!((dur[1] - 0.06).abs() < 1e-12 && (dur[3] - 0.06).abs() < 1e-12);
        // the inserted double stance is centred on the source's hand-over:
        // in its first half leg 1 still stands with its source force and
        // leg 2 (still swinging in the source) has none; in its second half
        // the reverse
        let d = &b.phases[1];
        let (c1, c2) = (d.contact_index(0).unwrap(), d.contact_index(1).unwrap());
        assert!(y[d.force(0, c1)] > 0.3 && y[d.force(0, c2)] == 0.0);
        let e = d.intervals;
        assert!(y[d.force(e, c2)] > 0.3 && y[d.force(e, c1)] == 0.0);
        // and the body follows the source trajectory in time: across the
        // inserted phase x advances at the source's V = 0.4
        let dx = y[d.node(e)] - y[d.node(0)];
        assert!((dx - 0.4 * 0.06).abs() < 1e-12, "{dx}");
        // with real flights, `d` takes the flights' time: there both source
        // legs swing, so both target forces are zero
        let x = retimed(&a, point(&a), &[1.2, 0.3, 1.2, 0.3]);
        let seed = Seed::new(&a, x);
        let al = alignment(&seed, &b).unwrap();
        assert_eq!(al.inserted, vec![false; 4]);
        let y = cross_point(&seed, &b, 10.0, 0.01).unwrap();
        let k = d.intervals / 2;
        for c in 0..2 {
            assert_eq!(y[d.force(k, c)], 0.0);
        }
        // the mismatched leg model is an error
        assert!(matches!(
            cross_point(&seed, &layout("s1 d s2 d", 2), 10.0, 0.01),
            Err(WarmError::Model { .. })
        ));
    }
}
