//! The paper's claim of each figure preset, in numbers: one predicate per
//! case over the solved gait. The gallery's "claim holds / differs" line,
//! the verdict column of `summary.md` and `tests/figures.rs` all call
//! [`verdict`], so the three cannot disagree.
//!
//! A claim is a list of [`Check`]s, each a measured number against the
//! paper's statement (e.g. "flight > 10 % of T"). The thresholds are
//! qualitative, so that a claim holds at 120 intervals per stance as at the
//! presets' 240. Cross-checks that need a second solve (a springless twin
//! of a springy case, the runner-up structure) stay in `tests/figures.rs`.

use gaitopt::gait::GaitClass;
use gaitopt::solution::Gait;
use gaitopt::spec::ProblemSpec;
use serde::Serialize;

/// One measured statement of a claim.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// What the paper says, as a condition, e.g. `flight > 10 % of T`.
    pub claim: String,
    /// Whether the gait meets it.
    pub holds: bool,
    /// What was measured, e.g. `flight 56 % of T`.
    pub measured: String,
}

/// Whether a case's gait bears out the paper's claim.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// Every check holds.
    pub holds: bool,
    /// The checks, in the order the claim states them.
    pub checks: Vec<Check>,
}

impl Verdict {
    fn of(checks: Vec<Check>) -> Self {
        Verdict {
            holds: checks.iter().all(|c| c.holds),
            checks,
        }
    }

    /// One line for a reader: `claim holds`, or `claim differs:` and the
    /// checks that fail with what was measured.
    pub fn line(&self) -> String {
        if self.holds {
            return "claim holds".into();
        }
        let failed: Vec<String> = self
            .checks
            .iter()
            .filter(|c| !c.holds)
            .map(|c| format!("{} (measured: {})", c.claim, c.measured))
            .collect();
        format!("claim differs: {}", failed.join("; "))
    }
}

/// The verdict of the preset `case` (its file stem, e.g. `fig08_force_squared_run`)
/// solved as `spec`; `None` for a case without a stated claim.
pub fn verdict(case: &str, spec: &ProblemSpec, g: &Gait) -> Option<Verdict> {
    let c = Claims { spec, g };
    let checks = match case {
        "fig04a_walk" => c.fig04a(),
        "fig04d_run" => c.fig04d(),
        "fig05_pendular_run" => c.fig05(),
        "fig06a_fv_walk" => c.fig06a(),
        "fig06d_fv_run" => c.fig06d(),
        "fig07a_minetti_alexander" | "fig07c_g_v2" | "fig07e_g_v_minus_half" => {
            let mut v = c.walking();
            v.push(c.double_support_below(0.03));
            v
        }
        "fig08_force_squared_run" => vec![
            c.class_in(&[GaitClass::Run, GaitClass::PendularRun]),
            c.flight_above(0.1),
        ],
        "fig09a_force_rate" => c.fig09a(),
        "fig09e_force_second_derivative" => c.fig09e(),
        "fig10a_force_rate_run" => {
            let mut v = c.fig10();
            v.push(c.active_above("force_rate_max", 0.8));
            v
        }
        "fig10d_force_second_derivative_run" => c.fig10(),
        "fig11_kneed_walk" => c.fig11(),
        "fig12_kneed_run" => vec![c.class_in(&[GaitClass::Run]), c.flight_above(0.1)],
        "fig13a_kneed_fv_walk" => vec![
            c.flight_below(0.01),
            c.active_below("force_velocity_linear", 0.05),
        ],
        "fig13g_kneed_fv_run" => vec![
            c.flight_above(0.1),
            c.active_above("force_velocity_linear", 0.2),
            c.fore_aft_asymmetric(0.1),
        ],
        "fig14_springy_work_free" => vec![c.work_free(true), c.flight_above(0.1)],
        "fig15_springy_walk" => c.fig15(),
        "fig16_springy_mixed_09" => vec![c.work_free(true), c.symmetric()],
        "fig17_springy_mixed_075" => vec![c.work_free(false)],
        "fig18_springy_stiff" => {
            let mut v = vec![c.class_in(&[GaitClass::Walk]), c.flight_below(0.01)];
            v.push(c.walking_work_near_impulsive());
            v
        }
        "fig19_springy_kneed_ma" => c.fig19(),
        "sec11_swing_walk" => c.sec11_swing(),
        _ => return None,
    };
    Some(Verdict::of(checks))
}

/// Percent, for reading.
fn pc(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn check(claim: impl Into<String>, holds: bool, measured: impl Into<String>) -> Check {
    Check {
        claim: claim.into(),
        holds,
        measured: measured.into(),
    }
}

/// Share of stance nodes at which constraint `name` binds.
pub fn active(g: &Gait, name: &str) -> f64 {
    g.active_constraints
        .iter()
        .find(|a| a.name == name)
        .map_or(0.0, |a| a.active_fraction)
}

/// (time, force, leg length) of `leg`'s stance samples, touchdown to
/// lift-off, rotated so that a stance wrapping the stride end is contiguous.
pub fn stance(g: &Gait, leg: usize) -> Vec<(f64, f64, f64)> {
    let s = &g.samples;
    let (f, l) = if leg == 0 {
        (&s.leg_force_1, &s.leg_length_1)
    } else {
        (&s.leg_force_2, &s.leg_length_2)
    };
    let on: Vec<bool> = l.iter().map(|v| *v > 0.0).collect();
    let n = on.len();
    let start = (0..n).find(|&i| on[i] && !on[(i + n - 1) % n]).unwrap_or(0);
    let period = s.t[n - 1];
    (0..n)
        .map(|k| (start + k) % n)
        .take_while(|&i| on[i])
        .map(|i| {
            let t = if i < start { s.t[i] + period } else { s.t[i] };
            (t, f[i], l[i])
        })
        .collect()
}

/// Local maxima of a force profile that stand out by `prominence` × peak.
pub fn humps(p: &[(f64, f64, f64)], prominence: f64) -> usize {
    let peak = p.iter().map(|q| q.1).fold(0.0, f64::max);
    let mut count = 0;
    let mut low = f64::INFINITY;
    let mut rising = true;
    let mut high = 0.0f64;
    for q in p {
        if rising {
            high = high.max(q.1);
            if q.1 < high - prominence * peak {
                count += 1;
                rising = false;
                low = q.1;
            }
        } else {
            low = low.min(q.1);
            if q.1 > low + prominence * peak {
                rising = true;
                high = q.1;
            }
        }
    }
    // a profile that ends on a rise ends on a maximum
    if rising && high > 0.0 {
        count += 1;
    }
    count
}

/// Pearson correlation of force with leg compression 1 − l over a stance.
pub fn force_compression_correlation(p: &[(f64, f64, f64)]) -> f64 {
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| 1.0 - q.2).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for q in p {
        let (dx, dy) = (1.0 - q.2 - mx, q.1 - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    sxy / (sxx * syy).sqrt()
}

struct Claims<'a> {
    spec: &'a ProblemSpec,
    g: &'a Gait,
}

impl Claims<'_> {
    fn class_in(&self, classes: &[GaitClass]) -> Check {
        let names: Vec<&str> = classes.iter().map(|c| c.name()).collect();
        check(
            format!("gait class {}", names.join(" or ")),
            classes.contains(&self.g.gait_class),
            format!("{} ({})", self.g.gait_class, self.g.structure),
        )
    }
    fn flight_above(&self, x: f64) -> Check {
        let f = self.g.flight_fraction;
        check(
            format!("flight > {} of T", pc(x)),
            f > x,
            format!("flight {} of T", pc(f)),
        )
    }
    fn flight_below(&self, x: f64) -> Check {
        let f = self.g.flight_fraction;
        check(
            format!("flight < {} of T", pc(x)),
            f < x,
            format!("flight {} of T", pc(f)),
        )
    }
    fn double_support_below(&self, x: f64) -> Check {
        let d = self.g.double_support_fraction;
        check(
            format!("double support < {} of T", pc(x)),
            d < x,
            format!("double support {} of T", pc(d)),
        )
    }
    fn double_support_above(&self, x: f64) -> Check {
        let d = self.g.double_support_fraction;
        check(
            format!("double support > {} of T", pc(x)),
            d > x,
            format!("double support {} of T", pc(d)),
        )
    }
    fn active_above(&self, name: &str, x: f64) -> Check {
        let a = active(self.g, name);
        check(
            format!("{name} binds on > {} of stance", pc(x)),
            a > x,
            format!("{name} on {}", pc(a)),
        )
    }
    fn active_below(&self, name: &str, x: f64) -> Check {
        let a = active(self.g, name);
        check(
            format!("{name} binds on < {} of stance", pc(x)),
            a < x,
            format!("{name} on {}", pc(a)),
        )
    }
    fn fore_aft_asymmetric(&self, x: f64) -> Check {
        let a = self.g.time_reversal_asymmetry;
        check(
            format!("fore–aft asymmetric force (> {})", pc(x)),
            a > x,
            format!("asymmetry {}", pc(a)),
        )
    }
    fn symmetric(&self) -> Check {
        check(
            "left–right symmetric",
            self.g.symmetric,
            format!("asymmetry {}", pc(self.g.symmetry_error)),
        )
    }
    fn work_free(&self, expect: bool) -> Check {
        let (m, l) = (
            self.g.positive_work + self.g.negative_work,
            self.g.leg_positive_work,
        );
        check(
            if expect {
                "muscle work ≈ 0 (work-free: < 1 % of the legs')"
            } else {
                "non-zero muscle work"
            },
            self.g.work_free == expect,
            format!("muscle W⁺ + W⁻ {m:.2e}, legs' W⁺ {l:.3} m g l"),
        )
    }
    fn peak_below_fmax(&self) -> Check {
        let (p, fmax) = (self.g.peak_leg_force, self.spec.constraints.max_leg_force);
        check(
            format!("peak force below F_max = {fmax}"),
            p < 0.99 * fmax,
            format!("peak {p:.3} m g"),
        )
    }
    /// Muscle W⁺ above the impulsive walking limit V²D²/16 (finite forces
    /// cost more), and below three times it.
    fn walking_work_near_impulsive(&self) -> Check {
        let (v, d) = (self.spec.speed, self.spec.stride_length());
        let imp = v * v * d * d / 16.0;
        let w = self.g.positive_work;
        check(
            "W⁺ between V²D²/16 and 3× it",
            w > imp && w < 3.0 * imp,
            format!("W⁺ {w:.4} m g l, V²D²/16 = {imp:.4}"),
        )
    }
    /// Inverted-pendulum walking: no flight, and a leg of constant length
    /// vaulting the body through mid-stance (30–70 % of each stance).
    fn walking(&self) -> Vec<Check> {
        let mut v = vec![self.class_in(&[GaitClass::Walk]), self.flight_below(0.01)];
        let mut worst = (0.0f64, f64::INFINITY);
        for leg in 0..2 {
            let st = stance(self.g, leg);
            let (Some(a), Some(b)) = (st.first(), st.last()) else {
                worst = (f64::INFINITY, 0.0);
                continue;
            };
            let (t0, t1) = (a.0, b.0);
            let (lo, hi) = st
                .iter()
                .filter(|q| q.0 > t0 + 0.3 * (t1 - t0) && q.0 < t0 + 0.7 * (t1 - t0))
                .fold((f64::INFINITY, 0.0f64), |(a, b), q| {
                    (a.min(q.2), b.max(q.2))
                });
            worst = (worst.0.max(hi - lo), worst.1.min(lo));
        }
        v.push(check(
            "circular arcs: mid-stance leg length constant (spread < 0.002), above 0.97",
            worst.0 < 2e-3 && worst.1 > 0.97,
            format!("spread {:.4}, shortest {:.4}", worst.0, worst.1),
        ));
        v
    }
    fn each_leg(&self, claim: &str, ok: impl Fn(&[(f64, f64, f64)]) -> (bool, String)) -> Check {
        let res: Vec<(bool, String)> = (0..2).map(|leg| ok(&stance(self.g, leg))).collect();
        check(
            claim,
            res.iter().all(|r| r.0),
            format!("leg 1: {}; leg 2: {}", res[0].1, res[1].1),
        )
    }
    fn humps_at_least(&self, n: usize) -> Check {
        self.each_leg(&format!("force with ≥ {n} humps"), |st| {
            let h = humps(st, 0.05);
            (h >= n, format!("{h} humps"))
        })
    }
    fn correlation_above(&self, r: f64) -> Check {
        self.each_leg(
            &format!("force nearly linear in compression (correlation > {r})"),
            |st| {
                let c = force_compression_correlation(st);
                (c > r, format!("{c:.3}"))
            },
        )
    }

    fn fig04a(&self) -> Vec<Check> {
        let mut v = self.walking();
        v.push(self.double_support_below(0.02));
        v.push(self.walking_work_near_impulsive());
        v
    }
    fn fig04d(&self) -> Vec<Check> {
        let (sp, d) = (self.spec.speed, self.spec.stride_length());
        let imp = d * d / (16.0 * sp * sp);
        let w = self.g.positive_work;
        vec![
            self.class_in(&[GaitClass::Run]),
            self.flight_above(0.3),
            self.symmetric(),
            self.active_above("any_force_bound", 0.9),
            check(
                "W⁺ within 20 % above D²/16V²",
                w > imp && w < 1.2 * imp,
                format!("W⁺ {w:.4} m g l, D²/16V² = {imp:.4}"),
            ),
        ]
    }
    fn fig05(&self) -> Vec<Check> {
        let g = self.g;
        let stance: f64 = g
            .phases
            .iter()
            .filter(|p| p.kind.is_single_stance())
            .map(|p| p.duration)
            .sum::<f64>()
            / 2.0;
        let period = self.spec.stride_length() / self.spec.speed;
        vec![
            self.class_in(&[GaitClass::PendularRun]),
            self.flight_above(0.05),
            check(
                "long stance (> 25 % of T per leg)",
                stance > 0.25 * period,
                format!("stance {} of T", pc(stance / period)),
            ),
        ]
    }
    fn fig06a(&self) -> Vec<Check> {
        let mut v = self.walking();
        v.push(self.active_above("force_velocity_linear", 0.05));
        v.push(self.walking_work_near_impulsive());
        v
    }
    fn fig06d(&self) -> Vec<Check> {
        vec![
            self.flight_above(0.3),
            self.active_above("any_force_bound", 0.9),
            self.active_above("force_velocity_linear", 0.2),
            self.fore_aft_asymmetric(0.05),
        ]
    }
    fn fig09a(&self) -> Vec<Check> {
        let r = self
            .spec
            .constraints
            .force_rate_max
            .unwrap_or(f64::INFINITY);
        let mut rate = 0.0f64;
        let mut ends = 0.0f64;
        for leg in 0..2 {
            let st = stance(self.g, leg);
            for w in st.windows(2) {
                if w[1].0 > w[0].0 + 1e-9 {
                    rate = rate.max((w[1].1 - w[0].1).abs() / (w[1].0 - w[0].0));
                }
            }
            if let (Some(a), Some(b)) = (st.first(), st.last()) {
                ends = ends.max(a.1.abs()).max(b.1.abs());
            }
        }
        vec![
            self.double_support_above(0.05),
            self.peak_below_fmax(),
            self.active_above("force_rate_max", 0.2),
            check(
                format!("|Ḟ| ≤ {r} on the samples, F = 0 at touchdown and lift-off"),
                rate <= r * (1.0 + 1e-4) && ends < 1e-9,
                format!("largest |ΔF/Δt| {rate:.3}, force at stance ends {ends:.1e}"),
            ),
        ]
    }
    fn fig09e(&self) -> Vec<Check> {
        vec![
            self.double_support_above(0.05),
            self.peak_below_fmax(),
            self.humps_at_least(2),
        ]
    }
    fn fig10(&self) -> Vec<Check> {
        vec![
            self.flight_above(0.01),
            self.each_leg("unimodal force (one hump)", |st| {
                let h = humps(st, 0.05);
                (h == 1, format!("{h} humps"))
            }),
            self.correlation_above(0.9),
        ]
    }
    fn fig11(&self) -> Vec<Check> {
        vec![
            self.class_in(&[GaitClass::Walk]),
            self.flight_below(0.01),
            self.double_support_below(0.02),
            self.each_leg("straight knee (l > 0.99) for > 60 % of stance", |st| {
                let s = st.iter().filter(|q| q.2 > 0.99).count() as f64 / st.len().max(1) as f64;
                (s > 0.6, pc(s))
            }),
        ]
    }
    fn fig15(&self) -> Vec<Check> {
        vec![
            self.work_free(true),
            self.flight_below(0.01),
            self.symmetric(),
            self.humps_at_least(2),
            self.correlation_above(0.95),
        ]
    }
    /// §11: the walk of fig. 4a survives a swing cost, which is paid.
    fn sec11_swing(&self) -> Vec<Check> {
        let mut v = self.walking();
        v.push(self.double_support_below(0.02));
        let s = self.g.swing.as_ref().map_or(0.0, |w| w.swing_cost);
        v.push(check(
            "a swing cost is paid (> 0)",
            s > 0.0,
            format!("swing cost {s:.4} m g l per stride"),
        ));
        v
    }
    fn fig19(&self) -> Vec<Check> {
        let (m, l) = (self.g.positive_work, self.g.leg_positive_work);
        vec![
            check(
                "muscle W⁺ < 5 % of the legs'",
                m < 0.05 * l,
                format!("muscle W⁺ {m:.4}, legs' {l:.4} m g l"),
            ),
            self.correlation_above(0.8),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hump_counter_and_correlation_helpers_measure_what_they_claim() {
        let prof = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64, f64)> {
            (0..=100)
                .map(|i| i as f64 / 100.0)
                .map(|s| (s, f(s), 1.0 - 0.1 * f(s)))
                .collect()
        };
        let pi = std::f64::consts::PI;
        assert_eq!(humps(&prof(&|s| (pi * s).sin()), 0.05), 1);
        assert_eq!(
            humps(
                &prof(&|s| (pi * s).sin() * (1.0 - 0.8 * (pi * s).sin())),
                0.05
            ),
            2
        );
        assert_eq!(humps(&prof(&|s| 3.0 * (1.0 - s) + 0.1), 0.05), 1);
        assert!((force_compression_correlation(&prof(&|s| (pi * s).sin())) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_verdict_line_names_what_differs() {
        let v = Verdict::of(vec![
            check("flight > 10 % of T", true, "flight 56 % of T"),
            check("gait class run", false, "hop (f s1 d s2)"),
        ]);
        assert!(!v.holds);
        assert_eq!(
            v.line(),
            "claim differs: gait class run (measured: hop (f s1 d s2))"
        );
        assert_eq!(Verdict::of(vec![]).line(), "claim holds");
    }
}
