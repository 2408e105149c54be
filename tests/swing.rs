//! Additive leg-swing costs (§11, appendix B) and the stride they select.
//!
//! Without a swing cost the free stride of a massless biped goes to its
//! lower bound (`tests/free_stride.rs`). The bang-coast-bang swing of a
//! point-mass foot costs the same per stride at any D of the same duty
//! factor (its coast speed is D/t_sw ∝ V), so per distance it falls as 1/D
//! while the stance cost per distance rises: the free optimum is interior.
//! It satisfies d/dD [(C(D) + S)/D] = 0, i.e. φ(D*) = S with
//! φ(D) = C′(D) D − C(D), C the stance cost per stride of the fixed-D
//! optimum. If the stance barely changes with the swing cost (the paper's
//! separability), φ can be measured on the massless biped, and doubling
//! m_f, which doubles S, must double φ(D*) (`docs/src/guide/swing.md`).

use gaitopt::cost::swing::SwingKind;
use gaitopt::gait::structure::{PhaseKind, Structure};
use gaitopt::search::Search;
use gaitopt::solution::Gait;
use gaitopt::spec::{ProblemSpec, Stride, StructureChoice};

/// Walking (`s1 d s2 d`) at V = 0.39, 60 intervals, 3 starts, exact work.
fn walk(stride: Stride, foot_mass: Option<f64>) -> Gait {
    let mut s = ProblemSpec::new(0.39, 1.36);
    s.stride = stride;
    s.structure = StructureChoice::Fixed(Structure::walking());
    s.solver.intervals = 60;
    if let Some(m) = foot_mass {
        s.cost.swing.kind = SwingKind::BangCoastBang;
        s.cost.swing.foot_mass = m;
    }
    s.validate().unwrap();
    Search::new(&s).run().unwrap().gait
}

/// φ(D) = C′(D) D − C(D) of the massless walk, C′ by central differences
/// of ±2 % (C is smooth there: the optimum's active set does not change).
fn phi(d: f64) -> f64 {
    let c = |d: f64| walk(Stride::Fixed(d), None).metabolic_cost;
    let h = 0.02 * d;
    let (lo, mid, hi) = (c(d - h), c(d), c(d + h));
    (hi - lo) / (2.0 * h) * d - mid
}

#[test]
fn a_swing_cost_makes_the_free_stride_interior_and_moves_it_as_derived() {
    let free = Stride::free(None, None);
    let mut found = Vec::new();
    for m in [0.05, 0.1] {
        let g = walk(free, Some(m));
        let fs = g.free_stride.as_ref().unwrap();
        assert!(
            fs.active_bound.is_none(),
            "m_f = {m}: D* at {:?}",
            fs.active_bound
        );
        let sw = g.swing.as_ref().unwrap();
        // the cost reported is the stance's plus the swing's
        assert!((g.metabolic_cost - sw.stance_cost - sw.swing_cost).abs() < 1e-12);
        let (d, s) = (fs.stride_length, sw.swing_cost);
        let p = phi(d);
        // φ(D*) = S: the marginal stance cost per stride pays the swing;
        // 3 % covers the differences and the small change of the stance
        // the swing makes (its double support shrinks)
        assert!(
            (p - s).abs() < 0.03 * s,
            "m_f = {m}: D* = {d}, φ = {p}, S = {s}"
        );
        found.push((d, p, s));
    }
    let [(d1, p1, s1), (d2, p2, s2)] = [found[0], found[1]];
    assert!(
        d2 > d1 * 1.1,
        "doubling m_f lengthens the stride: {d1} → {d2}"
    );
    // S ∝ m_f at a given duty factor, so φ(D*) doubles
    assert!((s2 / s1 - 2.0).abs() < 0.02, "S: {s1} → {s2}");
    assert!((p2 / p1 - 2.0).abs() < 0.05 * 2.0, "φ(D*): {p1} → {p2}");
}

#[test]
fn a_bang_coast_bang_swing_at_a_fixed_stride_lengthens_the_swing() {
    // the swing cost penalises short swing times: with it the optimum's
    // swing lasts at least as long, and the swing cost is appendix B's
    // W⁺ = m_f (u² + V²)/2 per swing with u = D/t_sw − V, priced b1 + b2
    let fixed = Stride::Fixed(1.36);
    let (plain, heavy) = (walk(fixed, None), walk(fixed, Some(0.2)));
    let sw = heavy.swing.as_ref().unwrap();
    // leg 1 of s1 d s2 d swings in s2
    let t_plain: f64 = plain
        .phases
        .iter()
        .filter(|p| p.kind == PhaseKind::Stance2)
        .map(|p| p.duration)
        .sum();
    assert!(
        sw.swing_time[0] >= t_plain - 1e-6,
        "{} vs {t_plain}",
        sw.swing_time[0]
    );
    let (v, d) = (0.39, 1.36);
    let expect: f64 = sw
        .swing_time
        .iter()
        .map(|&t| {
            let u = d / t - v;
            2.0 * 0.5 * 0.2 * (u * u + v * v)
        })
        .sum();
    assert!(
        (sw.swing_cost - expect).abs() < 1e-9 * expect,
        "{} vs {expect}",
        sw.swing_cost
    );
    // a paid swing cannot make the stance cheaper than the massless optimum
    assert!(sw.stance_cost >= plain.metabolic_cost * (1.0 - 1e-4));
}

/// Appendix B's isolated task in gaitopt's NLP solver: a point mass m on a
/// frictionless line moved x_max in t_max from rest to rest, |F| ≤ F_max,
/// minimising ∫ ([F v]⁺ + [F v]⁻) dt through the exact slack pair
/// F v = p − n, p, n ≥ 0 (as the gait NLP's exact work cost). Trapezoidal
/// collocation on `n` intervals; per node [x, v, F, p, n].
struct IsolatedSwing {
    mass: f64,
    distance: f64,
    time: f64,
    max_force: f64,
    n: usize,
}

impl IsolatedSwing {
    const X: usize = 0;
    const V: usize = 1;
    const F: usize = 2;
    const P: usize = 3;
    const N: usize = 4;
    fn at(k: usize, j: usize) -> usize {
        5 * k + j
    }
    fn h(&self) -> f64 {
        self.time / self.n as f64
    }
    fn weight(&self, k: usize) -> f64 {
        if k == 0 || k == self.n {
            0.5 * self.h()
        } else {
            self.h()
        }
    }
}

impl gaitopt::nlp::Nlp for IsolatedSwing {
    fn num_variables(&self) -> usize {
        5 * (self.n + 1)
    }
    fn num_constraints(&self) -> usize {
        2 * self.n + self.n + 1
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        xl.fill(f64::NEG_INFINITY);
        xu.fill(f64::INFINITY);
        gl.fill(0.0);
        gu.fill(0.0);
        for k in 0..=self.n {
            xl[Self::at(k, Self::F)] = -self.max_force;
            xu[Self::at(k, Self::F)] = self.max_force;
            xl[Self::at(k, Self::P)] = 0.0;
            xl[Self::at(k, Self::N)] = 0.0;
        }
        // from rest at 0 to rest at x_max
        for (i, v) in [
            (Self::at(0, Self::X), 0.0),
            (Self::at(0, Self::V), 0.0),
            (Self::at(self.n, Self::X), self.distance),
            (Self::at(self.n, Self::V), 0.0),
        ] {
            xl[i] = v;
            xu[i] = v;
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        for k in 0..=self.n {
            let s = k as f64 / self.n as f64;
            x[Self::at(k, Self::X)] = s * self.distance;
            x[Self::at(k, Self::V)] = self.distance / self.time;
            x[Self::at(k, Self::F)] = 0.0;
            x[Self::at(k, Self::P)] = 0.01;
            x[Self::at(k, Self::N)] = 0.01;
        }
    }
    fn objective(&self, x: &[f64]) -> f64 {
        (0..=self.n)
            .map(|k| self.weight(k) * (x[Self::at(k, Self::P)] + x[Self::at(k, Self::N)]))
            .sum()
    }
    fn gradient(&self, _x: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        for k in 0..=self.n {
            g[Self::at(k, Self::P)] = self.weight(k);
            g[Self::at(k, Self::N)] = self.weight(k);
        }
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        let (h, m) = (self.h(), self.mass);
        for k in 0..self.n {
            let (a, b) = (|j| x[Self::at(k, j)], |j| x[Self::at(k + 1, j)]);
            g[2 * k] = b(Self::X) - a(Self::X) - 0.5 * h * (a(Self::V) + b(Self::V));
            g[2 * k + 1] = b(Self::V) - a(Self::V) - 0.5 * h / m * (a(Self::F) + b(Self::F));
        }
        for k in 0..=self.n {
            let v = |j| x[Self::at(k, j)];
            g[2 * self.n + k] = v(Self::F) * v(Self::V) - v(Self::P) + v(Self::N);
        }
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let mut s = Vec::new();
        for k in 0..self.n {
            let (a, b) = (|j| Self::at(k, j), |j| Self::at(k + 1, j));
            s.extend([
                (2 * k, a(Self::X)),
                (2 * k, b(Self::X)),
                (2 * k, a(Self::V)),
                (2 * k, b(Self::V)),
            ]);
            let r = 2 * k + 1;
            s.extend([
                (r, a(Self::V)),
                (r, b(Self::V)),
                (r, a(Self::F)),
                (r, b(Self::F)),
            ]);
        }
        for k in 0..=self.n {
            let r = 2 * self.n + k;
            let v = |j| Self::at(k, j);
            s.extend([
                (r, v(Self::F)),
                (r, v(Self::V)),
                (r, v(Self::P)),
                (r, v(Self::N)),
            ]);
        }
        s
    }
    fn jacobian_values(&self, x: &[f64], out: &mut [f64]) {
        let (h, m) = (self.h(), self.mass);
        let mut i = 0;
        let mut put = |vals: &[f64]| {
            out[i..i + vals.len()].copy_from_slice(vals);
            i += vals.len();
        };
        for _ in 0..self.n {
            put(&[-1.0, 1.0, -0.5 * h, -0.5 * h]);
            put(&[-1.0, 1.0, -0.5 * h / m, -0.5 * h / m]);
        }
        for k in 0..=self.n {
            put(&[x[Self::at(k, Self::V)], x[Self::at(k, Self::F)], -1.0, 1.0]);
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        // ∂²(F v)/∂F∂v, lower triangle (F after v)
        (0..=self.n)
            .map(|k| (Self::at(k, Self::F), Self::at(k, Self::V)))
            .collect()
    }
    fn hessian_values(&self, _x: &[f64], _s: f64, lambda: &[f64], out: &mut [f64]) {
        for k in 0..=self.n {
            out[k] = lambda[2 * self.n + k];
        }
    }
}

#[test]
fn appendix_b_isolated_swing_reaches_its_analytic_minimum() {
    // bang-coast-bang at the force bound: accelerate at a = F_max/m to
    // the coast speed w, coast, brake; w (t_max − w/a) = x_max, and
    // W⁺ = W⁻ = m w²/2, which tends to m v_avg²/2 as F_max → ∞
    let (m, x_max, t_max) = (0.05, 1.0, 1.0);
    let v_avg = x_max / t_max;
    let bound = 0.5 * m * v_avg * v_avg;
    for a in [20.0, 80.0] {
        let p = IsolatedSwing {
            mass: m,
            distance: x_max,
            time: t_max,
            max_force: a * m,
            n: 400,
        };
        let c = gaitopt::nlp::check_derivatives(
            &p,
            &{
                let mut x = vec![0.0; 5 * 401];
                gaitopt::nlp::Nlp::initial_point(&p, &mut x);
                x
            },
            1e-6,
        );
        assert!(c.passes(1e-6), "{c:?}");
        let r = gaitopt::nlp::solve(&p, &gaitopt::nlp::Options::default()).unwrap();
        assert!(r.status.is_success(), "{:?}", r.status);
        let w = 0.5 * (a * t_max - (a * a * t_max * t_max - 4.0 * a * x_max).sqrt());
        let analytic = 0.5 * m * w * w;
        let positive = r.objective / 2.0;
        // the discrete optimum (trapezoidal, 400 intervals) within 1 % of
        // the continuous one, and never below the impulsive bound
        assert!(
            (positive - analytic).abs() < 0.01 * analytic,
            "a = {a}: W⁺ {positive} vs analytic {analytic}"
        );
        assert!(
            positive >= bound * (1.0 - 1e-6),
            "{positive} below m v_avg²/2 = {bound}"
        );
        if a == 80.0 {
            // within 3 % of m v_avg²/2 once the bangs are short
            assert!(positive < 1.03 * bound, "{positive} vs {bound}");
        }
    }
}

#[test]
fn a_free_stride_sweep_point_is_won_by_its_least_cost_of_transport() {
    // The swing preset's V = 1.2 (docs/atlas/free_stride_swing): each
    // structure finds its own D*, so only cost per distance compares; by
    // cost per stride a skip of shorter stride won over a run of 2 % lower
    // cost of transport.
    let mut s = ProblemSpec::new(1.2, 1.0);
    s.stride = Stride::Free { min: 0.2, max: 4.0 };
    s.solver.intervals = 60;
    s.solver.starts = 2;
    s.cost.swing.kind = SwingKind::BangCoastBang;
    s.cost.swing.foot_mass = 0.05;
    s.validate().unwrap();
    let structures = s.structures();
    let r = gaitopt_sweep::point::solve_point(&s, &structures, &Default::default());
    let cot = |w: &gaitopt_sweep::point::Row| w.cost.unwrap() / w.optimal_stride_length.unwrap();
    let win = r.rows.iter().find(|w| w.winner).expect("a winner");
    for w in r
        .rows
        .iter()
        .filter(|w| w.cost.is_some() && w.resolved == Some(true))
    {
        assert!(cot(win) <= cot(w) * (1.0 + 1e-9), "winner {win:?} vs {w:?}");
    }
    assert_eq!(win.gait_class.as_deref(), Some("run"), "{win:?}");
}
