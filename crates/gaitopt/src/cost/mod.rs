//! Metabolic cost models (§5.1) as a cost *rate* in terms of the muscle force
//! F_m and signed shortening velocity v_m, so every cost works with every leg
//! model. Generic over the scalar for forward-mode AD.
//!
//! A cost is a weighted sum of terms, written like `"0.9*work + 0.1*force-power"`.

mod formulation;
pub mod minetti_alexander;
pub mod swing;

use num_dual::DualNum;
use serde::{Deserialize, Serialize};
use std::fmt;

pub use formulation::CostFormulation;
pub use minetti_alexander::MinettiAlexander;

/// One cost term's kind, as named on the command line and in TOML.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TermKind {
    /// C_w = ∫ (b1 [P]⁺ + b2 [P]⁻) dt, eq. (5.1).
    Work,
    /// C_g = ∫ F_m g(v_m) dt, eq. (5.2), with `g` and `g_constant`.
    Generalized,
    /// C_AM: Alexander–Minetti quasi-steady cost, C_g with g = v_max γ/φ.
    MinettiAlexander,
    /// C_Fβ = ∫ |F_m|^β dt, eq. (5.3); ∫ M² for a kneed leg with β = 2.
    ForcePower,
}

impl TermKind {
    /// CLI/TOML name.
    pub fn name(self) -> &'static str {
        match self {
            TermKind::Work => "work",
            TermKind::Generalized => "generalized",
            TermKind::MinettiAlexander => "minetti-alexander",
            TermKind::ForcePower => "force-power",
        }
    }
    const ALL: [TermKind; 4] = [
        TermKind::Work,
        TermKind::Generalized,
        TermKind::MinettiAlexander,
        TermKind::ForcePower,
    ];
}

/// A weighted sum of cost terms, e.g. `0.9*work + 0.1*force-power`.
#[derive(Debug, Clone, PartialEq)]
pub struct CostExpr {
    /// (weight, kind) pairs.
    pub terms: Vec<(f64, TermKind)>,
}

impl Default for CostExpr {
    fn default() -> Self {
        CostExpr {
            terms: vec![(1.0, TermKind::Work)],
        }
    }
}

impl CostExpr {
    /// Whether any term is of `kind`.
    pub fn uses(&self, kind: TermKind) -> bool {
        self.terms.iter().any(|(_, k)| *k == kind)
    }
}

impl std::str::FromStr for CostExpr {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let names = TermKind::ALL.map(|k| k.name()).join(", ");
        let mut terms = Vec::new();
        for raw in s.split('+') {
            let t = raw.trim();
            if t.is_empty() {
                return Err(format!("empty term in cost `{s}`"));
            }
            let (w, name) = match t.split_once('*') {
                Some((w, n)) => {
                    let w: f64 = w.trim().parse().map_err(|_| {
                        format!("weight `{}` in cost `{s}` is not a number", w.trim())
                    })?;
                    (w, n.trim())
                }
                None => (1.0, t),
            };
            if !(w.is_finite() && w >= 0.0) {
                return Err(format!("weight {w} in cost `{s}` must be finite and ≥ 0"));
            }
            let kind = TermKind::ALL
                .into_iter()
                .find(|k| k.name() == name)
                .ok_or_else(|| format!("unknown cost `{name}`, expected one of: {names}"))?;
            terms.push((w, kind));
        }
        if terms.iter().all(|(w, _)| *w == 0.0) {
            return Err(format!("cost `{s}` has no positive weight"));
        }
        Ok(CostExpr { terms })
    }
}

impl fmt::Display for CostExpr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.terms.len() == 1 && self.terms[0].0 == 1.0 {
            return f.write_str(self.terms[0].1.name());
        }
        let parts: Vec<String> = self
            .terms
            .iter()
            .map(|(w, k)| format!("{w}*{}", k.name()))
            .collect();
        f.write_str(&parts.join(" + "))
    }
}

impl Serialize for CostExpr {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for CostExpr {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

/// The cost-per-unit-force function g(v) of C_g.
#[derive(Debug, Clone, PartialEq)]
pub enum GFunction {
    /// Σ c_i v^i.
    Polynomial(Vec<f64>),
    /// Alexander–Minetti g = v_max γ(v/v_max)/φ(v/v_max) (uses f0/vmax/curvature).
    MinettiAlexander,
}

impl Default for GFunction {
    fn default() -> Self {
        GFunction::Polynomial(vec![0.0, 0.0, 1.0])
    }
}

fn parse_number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("`{}` is not a number", s.trim()))
}

impl std::str::FromStr for GFunction {
    type Err = String;

    /// Accepts `v^2`, `(v-c)^2`, `(v+c)^2`, `minetti-alexander`, or a
    /// polynomial such as `0.5 + 0.1*v + 2*v^2`.
    fn from_str(s: &str) -> Result<Self, String> {
        // "+-" as "-": older gaitopt wrote negative terms as "+ -1*v"
        let t: String = s.chars().filter(|c| !c.is_whitespace()).collect();
        let t = t.replace("+-", "-");
        if t == "minetti-alexander" {
            return Ok(GFunction::MinettiAlexander);
        }
        if let Some(inner) = t.strip_prefix("(v").and_then(|r| r.strip_suffix(")^2")) {
            let c = parse_number(inner).map_err(|e| format!("g `{s}`: {e}"))?;
            // (v + c)² = c² + 2c v + v²
            return Ok(GFunction::Polynomial(vec![c * c, 2.0 * c, 1.0]));
        }
        // polynomial: terms separated by + or - (a leading sign allowed)
        let mut coeffs = vec![0.0; 1];
        let mut term = String::new();
        let mut terms = Vec::new();
        for (i, ch) in t.chars().enumerate() {
            if (ch == '+' || ch == '-') && i > 0 && !term.ends_with('e') && !term.ends_with('^') {
                terms.push(std::mem::take(&mut term));
            }
            term.push(ch);
        }
        terms.push(term);
        for raw in terms {
            let (sign, body) = match raw.strip_prefix('-') {
                Some(b) => (-1.0, b.to_string()),
                None => (1.0, raw.trim_start_matches('+').to_string()),
            };
            if body.is_empty() {
                return Err(format!("g `{s}`: empty term"));
            }
            let (coef, power) = if let Some(pos) = body.find('v') {
                let c = body[..pos].trim_end_matches('*');
                let c = if c.is_empty() {
                    1.0
                } else {
                    parse_number(c).map_err(|e| format!("g `{s}`: {e}"))?
                };
                let rest = &body[pos + 1..];
                let p = if rest.is_empty() {
                    1
                } else {
                    rest.strip_prefix('^')
                        .and_then(|r| r.parse::<usize>().ok())
                        .filter(|p| *p <= 8)
                        .ok_or_else(|| format!("g `{s}`: bad power in `{body}` (use v^n, n ≤ 8)"))?
                };
                (c, p)
            } else {
                (parse_number(&body).map_err(|e| format!("g `{s}`: {e}"))?, 0)
            };
            if coeffs.len() <= power {
                coeffs.resize(power + 1, 0.0);
            }
            coeffs[power] += sign * coef;
        }
        Ok(GFunction::Polynomial(coeffs))
    }
}

impl fmt::Display for GFunction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GFunction::MinettiAlexander => f.write_str("minetti-alexander"),
            GFunction::Polynomial(c) => {
                // "0.25 - 1*v + 1*v^2": a negative coefficient is a minus
                // between terms (the parser reads "+ -1*v" as an empty term)
                let mut out = String::new();
                for (i, v) in c.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                    let term = match i {
                        0 => format!("{}", v.abs()),
                        1 => format!("{}*v", v.abs()),
                        _ => format!("{}*v^{i}", v.abs()),
                    };
                    let sign = v.is_sign_negative();
                    match (out.is_empty(), sign) {
                        (true, false) => {}
                        (true, true) => out.push('-'),
                        (false, false) => out.push_str(" + "),
                        (false, true) => out.push_str(" - "),
                    }
                    out.push_str(&term);
                }
                if out.is_empty() {
                    out.push('0');
                }
                f.write_str(&out)
            }
        }
    }
}

impl Serialize for GFunction {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for GFunction {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Either {
            Text(String),
            Coefficients(Vec<f64>),
        }
        match Either::deserialize(d)? {
            Either::Text(s) => s.parse().map_err(serde::de::Error::custom),
            Either::Coefficients(c) => Ok(GFunction::Polynomial(c)),
        }
    }
}

/// One resolved cost term.
#[derive(Debug, Clone, PartialEq)]
pub enum CostTerm {
    /// Work with inverse efficiencies and the supplement's ε-smoothing of [·]±.
    Work {
        /// Positive-work inverse efficiency.
        b1: f64,
        /// Negative-work inverse efficiency.
        b2: f64,
        /// ε.
        smoothing: f64,
    },
    /// F_m (Σ c_i v_m^i + constant).
    Polynomial {
        /// Coefficients.
        coeffs: Vec<f64>,
        /// Additive constant of g.
        constant: f64,
    },
    /// F_m (v_max γ/φ + constant).
    MinettiAlexander {
        /// The muscle.
        muscle: MinettiAlexander,
        /// Additive constant of g (fig. 19 adds 0.5).
        constant: f64,
    },
    /// |F_m|^β.
    ForcePower {
        /// β ≥ 1.
        beta: f64,
    },
    /// c · F_m v_m: the smooth part of the exact work cost, −b₂ P (see
    /// [`CostModel::exact_work`]).
    Power {
        /// The coefficient c.
        coefficient: f64,
    },
}

/// The work terms of an exact (unsmoothed) cost, rewritten for the NLP:
/// b₁ [P]⁺ + b₂ [P]⁻ = (b₁ + b₂) s − b₂ P with s = [P]⁺ = min { s ≥ 0,
/// s ≥ P } (physics notes, "exact non-smooth costs"). At an optimum s sits
/// at its lower bound whenever b₁ + b₂ > 0, so the objective is the exact
/// cost; the kink becomes a pair of linear inequalities.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactWork {
    /// Σ w (b₁ + b₂) over the work terms: the weight of the slack s.
    pub slack_weight: f64,
    /// The cost rate without the work terms' kink: every other term, plus
    /// −Σ w b₂ · P.
    pub smooth: CostModel,
}

/// A resolved cost model: Σ weight · term.
#[derive(Debug, Clone, PartialEq)]
pub struct CostModel {
    /// (weight, term).
    pub terms: Vec<(f64, CostTerm)>,
}

/// Smoothed positive part (x + √(x² + ε²))/2 (supplement §2.1).
#[inline]
pub fn smooth_positive<T: DualNum<Primitive = f64> + Copy>(x: T, eps: f64) -> T {
    (x + (x * x + eps * eps).sqrt()) * 0.5
}

impl CostModel {
    /// The plain work cost.
    pub fn work(b1: f64, b2: f64, smoothing: f64) -> Self {
        CostModel {
            terms: vec![(1.0, CostTerm::Work { b1, b2, smoothing })],
        }
    }

    /// The same cost without the ε-smoothing of [P]± (ε = 0: the exact
    /// b1 [P]⁺ + b2 [P]⁻ of eq. (5.1)), for reporting the metabolic cost of
    /// an optimum found with the smoothed one. Other terms are unchanged.
    pub fn unsmoothed(&self) -> Self {
        let mut c = self.clone();
        for (_, t) in &mut c.terms {
            if let CostTerm::Work { smoothing, .. } = t {
                *smoothing = 0.0;
            }
        }
        c
    }

    /// The exact reformulation of this cost's work terms, if they are
    /// exact (ε = 0) and weigh anything ([`ExactWork`]); `None` for a cost
    /// without work terms or with smoothed ones.
    pub fn exact_work(&self) -> Option<ExactWork> {
        let (mut b_sum, mut b2_sum, mut exact) = (0.0, 0.0, false);
        let mut terms = Vec::new();
        for (w, term) in &self.terms {
            match term {
                CostTerm::Work { b1, b2, smoothing } if *smoothing == 0.0 => {
                    exact = true;
                    b_sum += w * (b1 + b2);
                    b2_sum += w * b2;
                }
                other => terms.push((*w, other.clone())),
            }
        }
        if !exact || b_sum <= 0.0 {
            return None;
        }
        if b2_sum != 0.0 {
            terms.push((
                1.0,
                CostTerm::Power {
                    coefficient: -b2_sum,
                },
            ));
        }
        Some(ExactWork {
            slack_weight: b_sum,
            smooth: CostModel { terms },
        })
    }

    /// Whether a work term keeps its kink (ε = 0): the NLP then needs
    /// [`CostModel::exact_work`], never [`CostModel::rate`] at P = 0.
    pub fn has_exact_work(&self) -> bool {
        self.terms
            .iter()
            .any(|(_, t)| matches!(t, CostTerm::Work { smoothing, .. } if *smoothing == 0.0))
    }

    /// The rate, its gradient and its Hessian over (F_m, v_m) in closed form
    /// (the same function as [`CostModel::rate`]); `None` for a cost with a
    /// Minetti–Alexander term, whose γ/φ is left to dual numbers. For the
    /// work term, rate = b̄ r + b̃ P with P = F_m v_m, r = √(P² + ε²),
    /// b̄ = (b₁ + b₂)/2, b̃ = (b₁ − b₂)/2: ∂rate/∂P = b̃ + b̄ P/r,
    /// ∂²rate/∂P² = b̄ ε²/r³, ∇P = (v_m, F_m), ∇²P = [[0, 1], [1, 0]].
    pub fn rate_second(&self, fm: f64, vm: f64) -> Option<(f64, [f64; 2], [[f64; 2]; 2])> {
        let (mut val, mut grad, mut hess) = (0.0, [0.0; 2], [[0.0; 2]; 2]);
        for (w, term) in &self.terms {
            let (v, g, h) = match term {
                CostTerm::Work { b1, b2, smoothing } => {
                    let p = fm * vm;
                    let e2 = smoothing * smoothing;
                    let r = (p * p + e2).sqrt();
                    let (bbar, btilde) = (0.5 * (b1 + b2), 0.5 * (b1 - b2));
                    let d1 = btilde + bbar * p / r;
                    let d2 = bbar * e2 / (r * r * r);
                    let cross = d2 * vm * fm + d1;
                    (
                        bbar * r + btilde * p,
                        [d1 * vm, d1 * fm],
                        [[d2 * vm * vm, cross], [cross, d2 * fm * fm]],
                    )
                }
                CostTerm::Polynomial { coeffs, constant } => {
                    // g and its first two derivatives by Horner
                    let (mut g0, mut g1, mut g2) = (0.0, 0.0, 0.0);
                    for c in coeffs.iter().rev() {
                        g2 = g2 * vm + 2.0 * g1;
                        g1 = g1 * vm + g0;
                        g0 = g0 * vm + *c;
                    }
                    (
                        fm * (g0 + constant),
                        [g0 + constant, fm * g1],
                        [[0.0, g1], [g1, fm * g2]],
                    )
                }
                CostTerm::MinettiAlexander { .. } => return None,
                CostTerm::Power { coefficient: c } => {
                    (c * fm * vm, [c * vm, c * fm], [[0.0, *c], [*c, 0.0]])
                }
                CostTerm::ForcePower { beta } => {
                    if *beta == 2.0 {
                        (fm * fm, [2.0 * fm, 0.0], [[2.0, 0.0], [0.0, 0.0]])
                    } else {
                        let s = fm * fm + 1e-12;
                        let a = s.powf(0.5 * beta - 1.0);
                        let d2 = beta * a + beta * (beta - 2.0) * fm * fm * a / s;
                        (a * s, [beta * fm * a, 0.0], [[d2, 0.0], [0.0, 0.0]])
                    }
                }
            };
            val += w * v;
            for i in 0..2 {
                grad[i] += w * g[i];
                for j in 0..2 {
                    hess[i][j] += w * h[i][j];
                }
            }
        }
        Some((val, grad, hess))
    }

    /// Metabolic rate for muscle force `fm` (≥ 0) and shortening velocity `vm`.
    #[inline]
    pub fn rate<T: DualNum<Primitive = f64> + Copy>(&self, fm: T, vm: T) -> T {
        let mut total = T::from(0.0);
        for (w, term) in &self.terms {
            let r = match term {
                CostTerm::Work { b1, b2, smoothing } => {
                    // eq. (5.1) with P = F_m v_m, smoothed as in supplement §2.1
                    let p = fm * vm;
                    let r = (p * p + smoothing * smoothing).sqrt();
                    (p + r) * (0.5 * b1) + (r - p) * (0.5 * b2)
                }
                CostTerm::Polynomial { coeffs, constant } => {
                    // eq. (5.2): F_m g(v_m), Horner
                    let mut g = T::from(0.0);
                    for c in coeffs.iter().rev() {
                        g = g * vm + *c;
                    }
                    fm * (g + *constant)
                }
                CostTerm::MinettiAlexander { muscle, constant } => fm * (muscle.g(vm) + *constant),
                CostTerm::ForcePower { beta } => {
                    // eq. (5.3); F_m ≥ 0 for every model
                    if *beta == 2.0 {
                        fm * fm
                    } else {
                        (fm * fm + 1e-12).powf(0.5 * beta)
                    }
                }
                CostTerm::Power { coefficient } => fm * vm * *coefficient,
            };
            total += r * *w;
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_rate_derivatives_match_hyper_dual_numbers() {
        use num_dual::HyperDual64;
        let mixed = CostModel {
            terms: vec![
                (
                    0.9,
                    CostTerm::Work {
                        b1: 4.0,
                        b2: 0.8,
                        smoothing: 0.01,
                    },
                ),
                (0.1, CostTerm::ForcePower { beta: 2.0 }),
                (0.3, CostTerm::ForcePower { beta: 3.0 }),
                (
                    0.7,
                    CostTerm::Polynomial {
                        coeffs: vec![0.25, -1.0, 1.0, 0.5],
                        constant: 0.3,
                    },
                ),
            ],
        };
        // across the smoothed kink (P = F_m v_m near 0) and away from it
        for &(fm, vm) in &[
            (1.3, 0.4),
            (2.1, -0.7),
            (0.8, 1e-3),
            (1.0, 0.0),
            (0.05, -2.0),
        ] {
            let (val, g, h) = mixed
                .rate_second(fm, vm)
                .expect("no Minetti–Alexander term");
            let at = |i: usize, j: usize| {
                let mut z = [HyperDual64::from_re(fm), HyperDual64::from_re(vm)];
                z[i].eps1 = 1.0;
                z[j].eps2 = 1.0;
                mixed.rate(z[0], z[1])
            };
            // both exact: they differ by rounding only
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
            assert!(close(val, mixed.rate(fm, vm)), "value at ({fm}, {vm})");
            for i in 0..2 {
                assert!(close(g[i], at(i, i).eps1), "∂{i} at ({fm}, {vm})");
                for (j, &hij) in h[i].iter().enumerate() {
                    let r = at(i, j).eps1eps2;
                    assert!(close(hij, r), "∂{i}∂{j} at ({fm}, {vm}): {hij} vs {r}");
                }
            }
        }
        let ma = CostModel {
            terms: vec![(
                1.0,
                CostTerm::MinettiAlexander {
                    muscle: MinettiAlexander::new(3.0, 0.8, 4.0),
                    constant: 0.0,
                },
            )],
        };
        assert!(ma.rate_second(1.0, 0.1).is_none());
    }

    #[test]
    fn the_exact_work_split_is_the_work_cost_at_its_slack_minimum() {
        // b1 [P]⁺ + b2 [P]⁻ = (b1 + b2) [P]⁺ − b2 P, with another term kept
        let c = CostModel {
            terms: vec![
                (
                    0.9,
                    CostTerm::Work {
                        b1: 4.0,
                        b2: 0.8,
                        smoothing: 0.0,
                    },
                ),
                (0.1, CostTerm::ForcePower { beta: 2.0 }),
            ],
        };
        let e = c.exact_work().expect("exact work");
        assert!((e.slack_weight - 0.9 * 4.8).abs() < 1e-15);
        for &(fm, vm) in &[(1.3_f64, 0.4_f64), (2.1, -0.7), (0.8, 0.0)] {
            let s = (fm * vm).max(0.0);
            let split = e.smooth.rate(fm, vm) + e.slack_weight * s;
            assert!((split - c.rate(fm, vm)).abs() < 1e-12, "({fm}, {vm})");
        }
        // smoothed or weightless work is not split
        assert!(CostModel::work(1.0, 1.0, 0.01).exact_work().is_none());
        let none = CostModel {
            terms: vec![(
                0.0,
                CostTerm::Work {
                    b1: 1.0,
                    b2: 1.0,
                    smoothing: 0.0,
                },
            )],
        };
        assert!(none.exact_work().is_none());
    }

    #[test]
    fn smoothed_work_rate_approaches_the_exact_positive_and_negative_parts() {
        let c = CostModel::work(1.0, 2.0, 1e-6);
        assert!((c.rate(2.0f64, 0.5) - 1.0).abs() < 1e-9);
        assert!((c.rate(2.0f64, -0.5) - 2.0).abs() < 1e-9);
        // at P = 0 the smoothing floor is (b1 + b2) ε / 2
        let c = CostModel::work(1.0, 1.0, 0.01);
        assert!((c.rate(1.0f64, 0.0) - 0.01).abs() < 1e-15);
    }

    #[test]
    fn cost_expressions_and_g_functions_parse() {
        let e: CostExpr = "0.9*work + 0.1*force-power".parse().unwrap();
        assert_eq!(
            e.terms,
            vec![(0.9, TermKind::Work), (0.1, TermKind::ForcePower)]
        );
        assert_eq!(e.to_string().parse::<CostExpr>().unwrap(), e);
        assert!("0.5*joy"
            .parse::<CostExpr>()
            .unwrap_err()
            .contains("unknown cost"));
        assert!("x*work".parse::<CostExpr>().is_err());
        let g: GFunction = "(v-0.5)^2".parse().unwrap();
        assert_eq!(g, GFunction::Polynomial(vec![0.25, -1.0, 1.0]));
        let g: GFunction = "(v + 0.5)^2".parse().unwrap();
        assert_eq!(g, GFunction::Polynomial(vec![0.25, 1.0, 1.0]));
        let g: GFunction = "v^2".parse().unwrap();
        assert_eq!(g, GFunction::Polynomial(vec![0.0, 0.0, 1.0]));
        let g: GFunction = "0.5 - 2*v + 3v^2".parse().unwrap();
        assert_eq!(g, GFunction::Polynomial(vec![0.5, -2.0, 3.0]));
        assert!("v^x".parse::<GFunction>().is_err());
        // Display is the serialised form: it must parse back to itself,
        // negative coefficients included ((v − 0.5)² = 0.25 − v + v²)
        for g in [
            GFunction::Polynomial(vec![0.25, -1.0, 1.0]),
            GFunction::Polynomial(vec![-0.1, 0.0, -2.5, 1e-7]),
            GFunction::Polynomial(vec![0.0, -1.0]),
            GFunction::Polynomial(vec![0.0]),
            GFunction::MinettiAlexander,
        ] {
            let text = g.to_string();
            assert!(!text.contains("+ -"), "{text}");
            assert_eq!(text.parse::<GFunction>(), Ok(g), "{text}");
        }
        assert_eq!(
            GFunction::Polynomial(vec![0.25, -1.0, 1.0]).to_string(),
            "0.25 - 1*v + 1*v^2"
        );
        // what an older gaitopt wrote into manifests and caches
        let g: GFunction = "0.25 + -1*v + 1*v^2".parse().unwrap();
        assert_eq!(g, GFunction::Polynomial(vec![0.25, -1.0, 1.0]));
        assert!("banana".parse::<GFunction>().is_err());
    }

    #[test]
    fn generalized_cost_is_force_times_g() {
        let c = CostModel {
            terms: vec![(
                1.0,
                CostTerm::Polynomial {
                    coeffs: vec![0.25, -1.0, 1.0],
                    constant: 0.5,
                },
            )],
        };
        // F (v - 0.5)² + 0.5 F at F = 2, v = 1.5: 2 (1 + 0.5) = 3
        assert!((c.rate(2.0f64, 1.5) - 3.0).abs() < 1e-12);
        let fp = CostModel {
            terms: vec![(1.0, CostTerm::ForcePower { beta: 2.0 })],
        };
        assert_eq!(fp.rate(3.0f64, 7.0), 9.0);
    }
}
