//! Warm start of the duals (Ipopt's `warm_start_init_point`): the starting
//! iterate of a problem close to one already solved, from the caller's
//! primal point *and* multipliers ([`crate::Nlp::initial_multipliers`]),
//! with small bound pushes so that the previous active set stays nearly
//! active.

use crate::options::Options;
use crate::reformulation::Problem;

/// Ipopt's `warm_start_mult_init_max`: warm bound multipliers are clipped
/// here (a huge multiplier of a nearly degenerate bound would otherwise
/// dominate the first steps).
const MULT_INIT_MAX: f64 = 1e6;

/// Fill the internal starting iterate `v` (primal and slacks, pushed into the
/// bounds by the warm pushes), `c` (scratch), `y`, `zl`, `zu` from the
/// user's point and multipliers. Returns `false`, touching nothing, when the
/// problem provides no multipliers or they are not finite.
pub(crate) fn initial_iterate(
    prob: &Problem,
    opts: &Options,
    v: &mut [f64],
    c: &mut [f64],
    y: &mut [f64],
    zl: &mut [f64],
    zu: &mut [f64],
) -> bool {
    let (n, m, nx) = (prob.n_user, prob.m, prob.nx);
    let mut lambda = vec![0.0; m];
    let mut z_l = vec![0.0; n];
    let mut z_u = vec![0.0; n];
    if !prob
        .nlp
        .initial_multipliers(&mut lambda, &mut z_l, &mut z_u)
    {
        return false;
    }
    let finite = |s: &[f64]| s.iter().all(|v| v.is_finite());
    if !(finite(&lambda) && finite(&z_l) && finite(&z_u)) {
        return false;
    }
    let (kb, kf) = (opts.warm_start_bound_push, opts.warm_start_bound_frac);
    let floor = opts.warm_start_mult_bound_push;
    let clip = |z: f64| z.clamp(floor, MULT_INIT_MAX);
    // the internal problem scales f by df and row i by row_scale[i]: its
    // multipliers are the user's times df (bounds) and df / row_scale (rows),
    // the inverse of the conversion of the solver's output
    let df = prob.obj_scale;
    for (k, &i) in prob.free.iter().enumerate() {
        v[k] = super::ipm::push_into_bounds(prob.x0_user[i], prob.lo[k], prob.hi[k], kb, kf);
        zl[k] = clip(z_l[i] * df);
        zu[k] = clip(z_u[i] * df);
    }
    for r in 0..m {
        y[r] = lambda[r] * df / prob.row_scale[r];
    }
    // slack s of an inequality row (c = row_scale·g − s): stationarity in s
    // is −y − z_l + z_u = 0, so its bound multipliers are y's two signs
    prob.eval_c(v, c);
    for k in 0..prob.ns {
        let (r, j) = (prob.slack_row[k], nx + k);
        v[j] = super::ipm::push_into_bounds(c[r], prob.lo[j], prob.hi[j], kb, kf);
        zl[j] = clip(-y[r]);
        zu[j] = clip(y[r]);
    }
    true
}

#[cfg(test)]
mod tests {
    use crate::{solve, Nlp, Options, Status, WarmStarted};

    /// Hock–Schittkowski 71 with the equality Σx² = `radius2` (40 in HS71):
    /// an active variable bound (x₁ = 1), an active inequality (a slack at
    /// its bound) and an equality, so every kind of multiplier is warm.
    struct Hs071 {
        radius2: f64,
        x0: [f64; 4],
    }

    impl Nlp for Hs071 {
        fn num_variables(&self) -> usize {
            4
        }
        fn num_constraints(&self) -> usize {
            2
        }
        fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
            xl.fill(1.0);
            xu.fill(5.0);
            gl.copy_from_slice(&[25.0, self.radius2]);
            gu.copy_from_slice(&[f64::INFINITY, self.radius2]);
        }
        fn initial_point(&self, x: &mut [f64]) {
            x.copy_from_slice(&self.x0);
        }
        fn objective(&self, x: &[f64]) -> f64 {
            x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) {
            g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
            g[1] = x[0] * x[3];
            g[2] = x[0] * x[3] + 1.0;
            g[3] = x[0] * (x[0] + x[1] + x[2]);
        }
        fn constraints(&self, x: &[f64], g: &mut [f64]) {
            g[0] = x[0] * x[1] * x[2] * x[3];
            g[1] = x.iter().map(|v| v * v).sum();
        }
        fn jacobian_structure(&self) -> Vec<(usize, usize)> {
            (0..2).flat_map(|r| (0..4).map(move |c| (r, c))).collect()
        }
        fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
            v[0] = x[1] * x[2] * x[3];
            v[1] = x[0] * x[2] * x[3];
            v[2] = x[0] * x[1] * x[3];
            v[3] = x[0] * x[1] * x[2];
            for c in 0..4 {
                v[4 + c] = 2.0 * x[c];
            }
        }
        fn hessian_structure(&self) -> Vec<(usize, usize)> {
            (0..4).flat_map(|r| (0..=r).map(move |c| (r, c))).collect()
        }
        fn hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) {
            // lower triangle row by row: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0)…
            let mut h = [[0.0; 4]; 4];
            h[0][0] = s * 2.0 * x[3];
            h[1][0] = s * x[3];
            h[2][0] = s * x[3];
            h[3][0] = s * (2.0 * x[0] + x[1] + x[2]);
            h[3][1] = s * x[0];
            h[3][2] = s * x[0];
            h[1][0] += l[0] * x[2] * x[3];
            h[2][0] += l[0] * x[1] * x[3];
            h[2][1] += l[0] * x[0] * x[3];
            h[3][0] += l[0] * x[1] * x[2];
            h[3][1] += l[0] * x[0] * x[2];
            h[3][2] += l[0] * x[0] * x[1];
            for (i, row) in h.iter_mut().enumerate() {
                row[i] += l[1] * 2.0;
            }
            let mut k = 0;
            for (r, row) in h.iter().enumerate() {
                for &e in &row[..=r] {
                    v[k] = e;
                    k += 1;
                }
            }
        }
    }

    /// Warm options: the pushes and multiplier floor at their defaults, μ₀
    /// at the tolerance (the previous solve's complementarity is ≤ tol).
    fn warm_opts() -> Options {
        Options {
            warm_start_init_point: true,
            mu_init: 1e-8,
            ..Options::default()
        }
    }

    #[test]
    fn warm_start_from_the_optimum_converges_at_once_to_the_same_optimum() {
        let cold_problem = Hs071 {
            radius2: 40.0,
            x0: [1.0, 5.0, 5.0, 1.0],
        };
        let cold = solve(&cold_problem, &Options::default()).unwrap();
        assert_eq!(cold.status, Status::Converged);
        // HS71's published optimum f* = 17.0140173 (Hock & Schittkowski 1981)
        assert!((cold.objective - 17.014_017_3).abs() < 1e-6);
        let again = Hs071 {
            radius2: 40.0,
            x0: cold.x.clone().try_into().unwrap(),
        };
        let warm = solve(
            &WarmStarted {
                inner: &again,
                lambda: &cold.lambda,
                z_l: &cold.z_l,
                z_u: &cold.z_u,
            },
            &warm_opts(),
        )
        .unwrap();
        assert_eq!(warm.status, Status::Converged);
        // at the optimum with its duals the KKT error is already ≈ tol: the
        // solver only tightens μ (cold took cold.stats.iterations, about 8)
        assert!(
            warm.stats.iterations <= 3,
            "{} iterations (cold {})",
            warm.stats.iterations,
            cold.stats.iterations
        );
        assert!((warm.objective - cold.objective).abs() < 1e-8 * cold.objective);
        for (a, b) in warm.x.iter().zip(&cold.x) {
            assert!((a - b).abs() < 1e-6, "{:?} vs {:?}", warm.x, cold.x);
        }
        for (a, b) in warm.lambda.iter().zip(&cold.lambda) {
            assert!((a - b).abs() < 1e-5 * b.abs().max(1.0));
        }
    }

    #[test]
    fn warm_start_of_a_neighbouring_problem_is_shorter_and_reaches_its_optimum() {
        let base = solve(
            &Hs071 {
                radius2: 40.0,
                x0: [1.0, 5.0, 5.0, 1.0],
            },
            &Options::default(),
        )
        .unwrap();
        // the neighbour: the sphere's radius² 5 % larger
        let cold = solve(
            &Hs071 {
                radius2: 42.0,
                x0: [1.0, 5.0, 5.0, 1.0],
            },
            &Options::default(),
        )
        .unwrap();
        let near = Hs071 {
            radius2: 42.0,
            x0: base.x.clone().try_into().unwrap(),
        };
        let primal_only = solve(&near, &Options::default()).unwrap();
        let warm = solve(
            &WarmStarted {
                inner: &near,
                lambda: &base.lambda,
                z_l: &base.z_l,
                z_u: &base.z_u,
            },
            &Options {
                mu_init: 1e-6,
                ..warm_opts()
            },
        )
        .unwrap();
        for r in [&cold, &primal_only, &warm] {
            assert_eq!(r.status, Status::Converged);
        }
        // the same (unique on this branch) optimum, to the solver's tolerance
        assert!((warm.objective - cold.objective).abs() < 1e-7 * cold.objective);
        assert!(
            warm.stats.iterations < primal_only.stats.iterations
                && warm.stats.iterations < cold.stats.iterations,
            "warm {} primal-only {} cold {}",
            warm.stats.iterations,
            primal_only.stats.iterations,
            cold.stats.iterations
        );
    }

    #[test]
    fn without_the_option_or_without_multipliers_the_start_is_cold() {
        let p = Hs071 {
            radius2: 40.0,
            x0: [1.0, 5.0, 5.0, 1.0],
        };
        let cold = solve(&p, &Options::default()).unwrap();
        // the option on, but the problem provides no multipliers
        let plain = solve(&p, &warm_opts()).unwrap();
        // multipliers given, the option off: ignored
        let zeros = [0.0; 4];
        let ignored = solve(
            &WarmStarted {
                inner: &p,
                lambda: &[1e3, -1e3],
                z_l: &zeros,
                z_u: &zeros,
            },
            &Options::default(),
        )
        .unwrap();
        assert_eq!(ignored.stats.iterations, cold.stats.iterations);
        assert_eq!(ignored.x, cold.x);
        assert_eq!(plain.status, Status::Converged);
        assert!((plain.objective - cold.objective).abs() < 1e-6);
        // a multiplier vector of the wrong length is not used
        let short = WarmStarted {
            inner: &p,
            lambda: &[0.0],
            z_l: &zeros,
            z_u: &zeros,
        };
        let mut l = [0.0; 2];
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        assert!(!short.initial_multipliers(&mut l, &mut a, &mut b));
    }
}
