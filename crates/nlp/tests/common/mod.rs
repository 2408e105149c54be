//! Test problems (Hock & Schittkowski and others) built from closures.
#![allow(dead_code, clippy::type_complexity)]

use gaitopt_nlp::Nlp;

pub type F = Box<dyn Fn(&[f64]) -> f64>;
pub type V = Box<dyn Fn(&[f64], &mut [f64])>;
pub type H = Box<dyn Fn(&[f64], f64, &[f64], &mut [f64])>;

pub struct Prob {
    pub n: usize,
    pub m: usize,
    pub xl: Vec<f64>,
    pub xu: Vec<f64>,
    pub gl: Vec<f64>,
    pub gu: Vec<f64>,
    pub x0: Vec<f64>,
    pub f: F,
    pub grad: V,
    pub g: V,
    pub js: Vec<(usize, usize)>,
    pub jac: V,
    pub hs: Vec<(usize, usize)>,
    pub hess: H,
}

impl Nlp for Prob {
    fn num_variables(&self) -> usize {
        self.n
    }
    fn num_constraints(&self) -> usize {
        self.m
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        x_l.copy_from_slice(&self.xl);
        x_u.copy_from_slice(&self.xu);
        g_l.copy_from_slice(&self.gl);
        g_u.copy_from_slice(&self.gu);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn objective(&self, x: &[f64]) -> f64 {
        (self.f)(x)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        (self.grad)(x, g)
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        (self.g)(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.js.clone()
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        (self.jac)(x, v)
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hs.clone()
    }
    fn hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) {
        (self.hess)(x, s, l, v)
    }
}

pub const INF: f64 = f64::INFINITY;

pub fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
    let err = (got - want).abs() / want.abs().max(1.0);
    assert!(
        err <= tol,
        "{what}: got {got:.12e}, want {want:.12e}, rel err {err:.3e} > {tol:.1e}"
    );
}

/// HS071: min x1 x4 (x1+x2+x3) + x3, x1x2x3x4 >= 25, Σx² = 40, 1 <= x <= 5.
pub fn hs071() -> Prob {
    Prob {
        n: 4,
        m: 2,
        xl: vec![1.0; 4],
        xu: vec![5.0; 4],
        gl: vec![25.0, 40.0],
        gu: vec![INF, 40.0],
        x0: vec![1.0, 5.0, 5.0, 1.0],
        f: Box::new(|x| x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]),
        grad: Box::new(|x, g| {
            g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
            g[1] = x[0] * x[3];
            g[2] = x[0] * x[3] + 1.0;
            g[3] = x[0] * (x[0] + x[1] + x[2]);
        }),
        g: Box::new(|x, g| {
            g[0] = x[0] * x[1] * x[2] * x[3];
            g[1] = x.iter().map(|v| v * v).sum();
        }),
        js: (0..2).flat_map(|r| (0..4).map(move |c| (r, c))).collect(),
        jac: Box::new(|x, v| {
            v[0] = x[1] * x[2] * x[3];
            v[1] = x[0] * x[2] * x[3];
            v[2] = x[0] * x[1] * x[3];
            v[3] = x[0] * x[1] * x[2];
            for i in 0..4 {
                v[4 + i] = 2.0 * x[i];
            }
        }),
        hs: (0..4).flat_map(|r| (0..=r).map(move |c| (r, c))).collect(),
        hess: Box::new(|x, s, l, v| {
            // order: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3)
            v[0] = s * 2.0 * x[3] + 2.0 * l[1];
            v[1] = s * x[3] + l[0] * x[2] * x[3];
            v[2] = 2.0 * l[1];
            v[3] = s * x[3] + l[0] * x[1] * x[3];
            v[4] = l[0] * x[0] * x[3];
            v[5] = 2.0 * l[1];
            v[6] = s * (2.0 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
            v[7] = s * x[0] + l[0] * x[0] * x[2];
            v[8] = s * x[0] + l[0] * x[0] * x[1];
            v[9] = 2.0 * l[1];
        }),
    }
}

/// HS071 with every Jacobian and Hessian entry split into two duplicates
/// (and listed in scrambled order).
pub fn hs071_duplicated() -> Prob {
    let base = hs071();
    let mut js = base.js.clone();
    js.extend(base.js.iter().rev().copied());
    let mut hs = base.hs.clone();
    hs.extend(base.hs.iter().rev().copied());
    let (bj, bh) = (base.jac, base.hess);
    let nj = base.js.len();
    let nh = base.hs.len();
    Prob {
        js,
        hs,
        jac: Box::new(move |x, v| {
            let mut t = vec![0.0; nj];
            bj(x, &mut t);
            for k in 0..nj {
                v[k] = 0.25 * t[k];
                v[2 * nj - 1 - k] = 0.75 * t[k];
            }
        }),
        hess: Box::new(move |x, s, l, v| {
            let mut t = vec![0.0; nh];
            bh(x, s, l, &mut t);
            for k in 0..nh {
                v[k] = 1.5 * t[k];
                v[2 * nh - 1 - k] = -0.5 * t[k];
            }
        }),
        ..base
    }
}

/// HS035: f* = 1/9 at (4/3, 7/9, 4/9).
pub fn hs035() -> Prob {
    Prob {
        n: 3,
        m: 1,
        xl: vec![0.0; 3],
        xu: vec![INF; 3],
        gl: vec![-INF],
        gu: vec![3.0],
        x0: vec![0.5; 3],
        f: Box::new(|x| {
            9.0 - 8.0 * x[0] - 6.0 * x[1] - 4.0 * x[2]
                + 2.0 * x[0] * x[0]
                + 2.0 * x[1] * x[1]
                + x[2] * x[2]
                + 2.0 * x[0] * x[1]
                + 2.0 * x[0] * x[2]
        }),
        grad: Box::new(|x, g| {
            g[0] = -8.0 + 4.0 * x[0] + 2.0 * x[1] + 2.0 * x[2];
            g[1] = -6.0 + 4.0 * x[1] + 2.0 * x[0];
            g[2] = -4.0 + 2.0 * x[2] + 2.0 * x[0];
        }),
        g: Box::new(|x, g| g[0] = x[0] + x[1] + 2.0 * x[2]),
        js: vec![(0, 0), (0, 1), (0, 2)],
        jac: Box::new(|_, v| v.copy_from_slice(&[1.0, 1.0, 2.0])),
        hs: vec![(0, 0), (1, 0), (1, 1), (2, 0), (2, 2)],
        hess: Box::new(|_, s, _, v| {
            v.copy_from_slice(&[4.0 * s, 2.0 * s, 4.0 * s, 2.0 * s, 2.0 * s]);
        }),
    }
}

/// HS039: min −x1 s.t. x2 − x1³ − x3² = 0, x1² − x2 − x4² = 0; f* = −1.
pub fn hs039() -> Prob {
    Prob {
        n: 4,
        m: 2,
        xl: vec![-INF; 4],
        xu: vec![INF; 4],
        gl: vec![0.0; 2],
        gu: vec![0.0; 2],
        x0: vec![2.0; 4],
        f: Box::new(|x| -x[0]),
        grad: Box::new(|_, g| g.copy_from_slice(&[-1.0, 0.0, 0.0, 0.0])),
        g: Box::new(|x, g| {
            g[0] = x[1] - x[0].powi(3) - x[2] * x[2];
            g[1] = x[0] * x[0] - x[1] - x[3] * x[3];
        }),
        js: vec![(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 3)],
        jac: Box::new(|x, v| {
            v.copy_from_slice(&[
                -3.0 * x[0] * x[0],
                1.0,
                -2.0 * x[2],
                2.0 * x[0],
                -1.0,
                -2.0 * x[3],
            ]);
        }),
        hs: vec![(0, 0), (2, 2), (3, 3)],
        hess: Box::new(|x, _, l, v| {
            v[0] = -6.0 * x[0] * l[0] + 2.0 * l[1];
            v[1] = -2.0 * l[0];
            v[2] = -2.0 * l[1];
        }),
    }
}

/// HS002: Rosenbrock with x2 >= 1.5 (active); f* = 0.0504261879.
pub fn hs002() -> Prob {
    Prob {
        n: 2,
        m: 0,
        xl: vec![-INF, 1.5],
        xu: vec![INF, INF],
        gl: vec![],
        gu: vec![],
        x0: vec![-2.0, 1.0],
        f: Box::new(|x| 100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2)),
        grad: Box::new(|x, g| {
            g[0] = -400.0 * x[0] * (x[1] - x[0] * x[0]) - 2.0 * (1.0 - x[0]);
            g[1] = 200.0 * (x[1] - x[0] * x[0]);
        }),
        g: Box::new(|_, _| {}),
        js: vec![],
        jac: Box::new(|_, _| {}),
        hs: vec![(0, 0), (1, 0), (1, 1)],
        hess: Box::new(|x, s, _, v| {
            v[0] = s * (1200.0 * x[0] * x[0] - 400.0 * x[1] + 2.0);
            v[1] = s * (-400.0 * x[0]);
            v[2] = s * 200.0;
        }),
    }
}

/// HS076: f* = −4.681818181.
pub fn hs076() -> Prob {
    Prob {
        n: 4,
        m: 3,
        xl: vec![0.0; 4],
        xu: vec![INF; 4],
        gl: vec![-INF, -INF, 1.5],
        gu: vec![5.0, 4.0, INF],
        x0: vec![0.5; 4],
        f: Box::new(|x| {
            x[0] * x[0] + 0.5 * x[1] * x[1] + x[2] * x[2] + 0.5 * x[3] * x[3] - x[0] * x[2]
                + x[2] * x[3]
                - x[0]
                - 3.0 * x[1]
                + x[2]
                - x[3]
        }),
        grad: Box::new(|x, g| {
            g[0] = 2.0 * x[0] - x[2] - 1.0;
            g[1] = x[1] - 3.0;
            g[2] = 2.0 * x[2] - x[0] + x[3] + 1.0;
            g[3] = x[3] + x[2] - 1.0;
        }),
        g: Box::new(|x, g| {
            g[0] = x[0] + 2.0 * x[1] + x[2] + x[3];
            g[1] = 3.0 * x[0] + x[1] + 2.0 * x[2] - x[3];
            g[2] = x[1] + 4.0 * x[2];
        }),
        js: vec![
            (0, 0),
            (0, 1),
            (0, 2),
            (0, 3),
            (1, 0),
            (1, 1),
            (1, 2),
            (1, 3),
            (2, 1),
            (2, 2),
        ],
        jac: Box::new(|_, v| {
            v.copy_from_slice(&[1.0, 2.0, 1.0, 1.0, 3.0, 1.0, 2.0, -1.0, 1.0, 4.0]);
        }),
        hs: vec![(0, 0), (1, 1), (2, 0), (2, 2), (3, 2), (3, 3)],
        hess: Box::new(|_, s, _, v| {
            v.copy_from_slice(&[2.0 * s, s, -s, 2.0 * s, s, s]);
        }),
    }
}

/// Wächter & Biegler (2000) example with the extra bound x1 >= −0.45:
/// min x1 s.t. x1² − x2 − 1 = 0, x1 − x3 − 1/2 = 0, x2, x3 >= 0, from
/// (−0.3, 0.5, 2). Newton steps are blocked by the bounds on x2, x3 (the
/// classic stall of infeasible interior-point methods). Optimum x = (1, 0,
/// 1/2), f* = 1.
pub fn wachter_biegler_bounded() -> Prob {
    Prob {
        n: 3,
        m: 2,
        xl: vec![-0.45, 0.0, 0.0],
        xu: vec![INF; 3],
        gl: vec![1.0, 0.5],
        gu: vec![1.0, 0.5],
        x0: vec![-0.3, 0.5, 2.0],
        f: Box::new(|x| x[0]),
        grad: Box::new(|_, g| g.copy_from_slice(&[1.0, 0.0, 0.0])),
        g: Box::new(|x, g| {
            g[0] = x[0] * x[0] - x[1];
            g[1] = x[0] - x[2];
        }),
        js: vec![(0, 0), (0, 1), (1, 0), (1, 2)],
        jac: Box::new(|x, v| v.copy_from_slice(&[2.0 * x[0], -1.0, 1.0, -1.0])),
        hs: vec![(0, 0)],
        hess: Box::new(|_, _, l, v| v[0] = 2.0 * l[0]),
    }
}
