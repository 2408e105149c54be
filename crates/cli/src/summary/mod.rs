//! The human-readable summary that `gaitopt solve` prints: one labelled
//! line per fact, each number named (the unsmoothed metabolic cost is not
//! the objective the solver minimised) and given with its unit,
//! non-dimensional or, with a robot, SI throughout.

pub mod quantity;
pub mod starts;

use gaitopt::nlp::Status;
use gaitopt::search::Solution;
use gaitopt_sweep::reference::units::Robot;
use quantity::{short, Units};
use starts::Tally;
use std::fmt::Write as _;

/// Width of the label column.
const LABEL: usize = 12;

/// The printed summary of `sol`: in SI for `robot` when `si`, else
/// non-dimensional (naming the robot, if one is given).
pub fn summary(sol: &Solution, robot: Option<&Robot>, si: bool) -> String {
    let s = Summary {
        sol,
        robot,
        u: if si { Units::of(robot) } else { Units::Nondim },
        work_cost: cost_is_work(&sol.cost_model),
    };
    let mut o = String::new();
    let _ = writeln!(o, "{}", s.header());
    let mut lines = vec![s.units_line()];
    lines.extend(s.case());
    lines.push(s.gait());
    lines.push(s.cost());
    lines.push(s.objective());
    lines.extend(s.free_stride());
    lines.push(s.work());
    lines.extend(s.swing());
    lines.extend(s.legs());
    lines.push(s.phases());
    lines.push(s.feet());
    lines.push(s.forces());
    lines.extend(s.active());
    lines.push(s.symmetric());
    lines.push(s.search());
    lines.extend(s.polish());
    lines.push(("winner", starts::winner_origin(sol)));
    lines.push(s.optimum());
    lines.extend(s.tried());
    lines.push(s.solver());
    lines.push(s.resimulation());
    lines.extend(s.unresolved());
    lines.push((
        "total time",
        format!(
            "{:.3} s, the whole search (wall clock)",
            sol.total_wall_time_s
        ),
    ));
    for (label, text) in lines {
        let _ = writeln!(o, "  {label:<LABEL$} {text}");
    }
    o
}

/// Whether `cost_model` is a work, so that its cost per stride is in m g l
/// (J for a robot).
pub fn cost_is_work(cost_model: &str) -> bool {
    cost_model.trim() == "work"
}

/// `1 start`, `3 starts`.
fn plural(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// One line: its label and its text.
type Line = (&'static str, String);

struct Summary<'a> {
    sol: &'a Solution,
    robot: Option<&'a Robot>,
    u: Units,
    work_cost: bool,
}

impl Summary<'_> {
    /// A cost per stride, with its unit.
    fn cost_value(&self, x: f64) -> String {
        format!("{} per stride", self.u.cost(x, self.work_cost))
    }

    /// What the unit of a cost that is not a work is.
    fn cost_unit_note(&self) -> String {
        if self.work_cost {
            String::new()
        } else if self.u.is_si() {
            format!(
                " (non-dimensional: the `{}` cost is not a work and has no SI unit)",
                self.sol.cost_model
            )
        } else {
            format!(" (in the `{}` cost's own units)", self.sol.cost_model)
        }
    }

    fn header(&self) -> String {
        let sol = self.sol;
        let u = self.u;
        let free = if sol.gait.free_stride.is_some() {
            " (free: optimised)"
        } else {
            ""
        };
        let point = match u {
            Units::Nondim => format!(
                "speed V = {} √(g l), stride D = {} l{free}, period T = {}",
                short(sol.speed),
                short(sol.stride_length),
                u.time(sol.period, 4)
            ),
            Units::Si(_) => format!(
                "speed {}, stride {}{free}, period {}",
                u.speed(sol.speed, 4),
                u.length(sol.stride_length, 4),
                u.time(sol.period, 4)
            ),
        };
        format!(
            "gaitopt: {} biped, {} cost; {point}",
            sol.model, sol.cost_model
        )
    }

    fn units_line(&self) -> Line {
        let sol = self.sol;
        let text = match (self.robot, self.u) {
            (Some(r), Units::Si(_)) => format!(
                "robot l = {} m, m = {} kg, g = {} m/s², every physical value in SI; solved as the non-dimensional V = {}, D = {}, T = {}",
                short(r.leg_length_m),
                short(r.body_mass_kg),
                short(r.gravity_mps2),
                short(sol.speed),
                short(sol.stride_length),
                short(sol.period)
            ),
            (Some(r), Units::Nondim) => format!(
                "non-dimensional (--units nondim): l = leg length, m = body mass, g = gravity, all 1; the robot (l = {} m, m = {} kg, g = {} m/s²) has SI copies in the JSON and CSV",
                short(r.leg_length_m),
                short(r.body_mass_kg),
                short(r.gravity_mps2)
            ),
            (None, _) => "non-dimensional: l = leg length, m = body mass, g = gravity, all 1 (--leg-length-m and --body-mass-kg give SI)".to_string(),
        };
        ("units", text)
    }

    fn case(&self) -> Option<Line> {
        let m = self
            .sol
            .spec
            .meta
            .as_ref()
            .filter(|m| !m.claim.is_empty())?;
        Some((
            "case",
            format!("{} (fig. {}): {}", m.name, m.figure, m.claim),
        ))
    }

    fn gait(&self) -> Line {
        let g = &self.sol.gait;
        (
            "gait",
            format!(
                "{} (by its phases longer than 1 % of T), solved as structure {}",
                g.gait_class, g.structure
            ),
        )
    }

    fn cost(&self) -> Line {
        let g = &self.sol.gait;
        let cot = if self.work_cost {
            format!(
                "{:.6} (metabolic cost / (m g D), dimensionless)",
                g.cost_of_transport
            )
        } else {
            format!("{:.6} (metabolic cost / D)", g.cost_of_transport)
        };
        (
            "cost",
            format!(
                "{}{} (metabolic, unsmoothed); cost of transport {cot}",
                self.cost_value(g.metabolic_cost),
                self.cost_unit_note()
            ),
        )
    }

    /// What the solver minimised (exact or smoothed), split into its two
    /// terms.
    fn objective(&self) -> Line {
        let g = &self.sol.gait;
        let text = match &g.free_stride {
            Some(fs) => format!(
                "solved {}, objective {:.6} {} with a free stride: the minimised cost of transport {:.6} + control smoothing {:.6}",
                g.formulation_label(),
                g.objective,
                if self.work_cost {
                    "per body weight and distance (dimensionless)"
                } else {
                    "per distance"
                },
                fs.minimised_cost_of_transport,
                g.regularization
            ),
            None => {
                let c = |x: f64| self.u.cost(x, self.work_cost);
                format!(
                    "solved {}, objective {} per stride: the cost as minimised {} + control smoothing {}",
                    g.formulation_label(),
                    c(g.objective),
                    c(g.cost),
                    c(g.regularization)
                )
            }
        };
        ("objective", text)
    }

    fn free_stride(&self) -> Option<Line> {
        let g = &self.sol.gait;
        let fs = g.free_stride.as_ref()?;
        let u = self.u;
        let bound = fs.active_bound.as_deref().map_or(String::new(), |b| {
            format!(", at the bound {b}: the bound, not the model, sets D")
        });
        Some((
            "free stride",
            format!(
                "optimal D = {} (T = {}) in [{}, {}]{bound}; minimised cost of transport ({}) {:.6}",
                u.length(fs.stride_length, 4),
                u.time(fs.period, 4),
                u.length(fs.stride_length_min, 4),
                u.length(fs.stride_length_max, 4),
                g.cost_formulation,
                fs.minimised_cost_of_transport
            ),
        ))
    }

    fn work(&self) -> Line {
        let (sol, u) = (self.sol, self.u);
        let g = &sol.gait;
        let (v, d) = (sol.speed, sol.stride_length);
        let walk = v * v * d * d / 16.0;
        let run = d * d / (16.0 * v * v);
        (
            "muscle work",
            format!(
                "W+ {}, W- {} per stride (mean positive power {}); impulsive-limit W+: walking V²D²/16 = {}, running D²/16V² = {}",
                u.work(g.positive_work, 6),
                u.work(g.negative_work, 6),
                u.power(g.positive_work / sol.period, 6),
                u.work(walk, 6),
                u.work(run, 6)
            ),
        )
    }

    /// The additive swing cost, apart from the stance's, if there is one.
    fn swing(&self) -> Option<Line> {
        let (g, u) = (&self.sol.gait, self.u);
        let w = g.swing.as_ref()?;
        let t = |s: f64| u.time(s, 4);
        let work = w.positive_work.map_or(String::new(), |p| {
            format!(
                "; W+ per swing {} and {} (W- the same)",
                u.work(p[0], 6),
                u.work(p[1], 6)
            )
        });
        Some((
            "swing",
            format!(
                "{}: {} per stride, added to the stance's {} (the work above is the stance's); swing times {} and {}{work}",
                w.model,
                u.work(w.swing_cost, 6),
                u.work(w.stance_cost, 6),
                t(w.swing_time[0]),
                t(w.swing_time[1]),
            ),
        ))
    }

    /// The legs' work, where it differs from the muscles' (springs).
    fn legs(&self) -> Option<Line> {
        let g = &self.sol.gait;
        if !(g.leg_positive_work > g.positive_work * 1.01 + 1e-12 || g.work_free) {
            return None;
        }
        Some((
            "leg work",
            format!(
                "the legs' W+ on the body {} per stride, more than the muscles': the springs return the rest{}",
                self.u.work(g.leg_positive_work, 6),
                if g.work_free {
                    "; work-free (muscle W+ + W- below 1 % of the legs'): the springs do the work, a spring-mass gait"
                } else {
                    ""
                }
            ),
        ))
    }

    fn phases(&self) -> Line {
        let g = &self.sol.gait;
        let phases: Vec<String> = g
            .phases
            .iter()
            .map(|p| format!("{} {}", p.kind, self.u.time_number(p.duration, 4)))
            .collect();
        (
            "phases",
            format!(
                "{} {}   (double support {:.2} %, flight {:.2} % of T)",
                phases.join(", "),
                self.u.time_unit(),
                100.0 * g.double_support_fraction,
                100.0 * g.flight_fraction
            ),
        )
    }

    fn feet(&self) -> Line {
        let g = &self.sol.gait;
        (
            "feet",
            format!(
                "x_c1 = {}, x_c2 = {} (the body at x = 0 at t = 0)",
                self.u.length(g.foot_positions[0], 5),
                self.u.length(g.foot_positions[1], 5)
            ),
        )
    }

    fn forces(&self) -> Line {
        let g = &self.sol.gait;
        let s = &g.samples;
        let knee = if s.knee_moment_1.is_empty() {
            String::new()
        } else {
            let peak = s
                .knee_moment_1
                .iter()
                .chain(&s.knee_moment_2)
                .fold(0.0f64, |m, x| m.max(x.abs()));
            format!("; peak knee moment {}", self.u.moment(peak, 4))
        };
        (
            "forces",
            format!("peak leg force {}{knee}", self.u.force(g.peak_leg_force, 4)),
        )
    }

    fn active(&self) -> Option<Line> {
        let bound: Vec<String> = self
            .sol
            .gait
            .active_constraints
            .iter()
            .filter(|a| a.active_fraction > 0.0)
            .map(|a| format!("{} {:.0} %", a.name, 100.0 * a.active_fraction))
            .collect();
        (!bound.is_empty()).then(|| {
            (
                "active",
                format!(
                    "{} (share of stance nodes where the bound binds)",
                    bound.join(", ")
                ),
            )
        })
    }

    fn symmetric(&self) -> Line {
        let g = &self.sol.gait;
        (
            "symmetric",
            format!(
                "{} (left–right asymmetry {:.2} %; symmetric below 2 %)",
                if g.symmetric { "yes" } else { "no" },
                100.0 * g.symmetry_error
            ),
        )
    }

    /// The starts asked for and added, and how they ended.
    fn search(&self) -> Line {
        let sol = self.sol;
        let asked = sol.spec.solver.starts;
        let n = sol.structures_tried.len();
        let t = Tally::of(&sol.starts, asked);
        let not_run = if sol.starts_not_run > 0 {
            format!(
                "; {} not run: the deadline passed first",
                sol.starts_not_run
            )
        } else {
            String::new()
        };
        let pruned = if t.with_status(Status::Pruned) > 0 {
            " (pruned: stopped early, dominated by a cheaper start; not a failure)"
        } else {
            ""
        };
        (
            "search",
            format!(
                "{} asked per structure × {}; {} = {} run: {}{pruned}{not_run}",
                plural(asked, "cold start"),
                plural(n, "structure"),
                t.origins(),
                plural(t.total(), "start"),
                t.outcomes()
            ),
        )
    }

    /// The polish starts the search added, and from where.
    fn polish(&self) -> Option<Line> {
        let sol = self.sol;
        let t = Tally::of(&sol.starts, sol.spec.solver.starts);
        let polish = t.count(starts::Origin::Polish);
        if polish == 0 {
            return None;
        }
        let probe = t.count(starts::Origin::Probe);
        Some((
            "polish",
            format!(
                "{} mapped from the optimum of {} onto the other structures{}",
                plural(polish, "start"),
                starts::polish_sources(sol).join(", then of "),
                if probe > 0 {
                    format!(
                        ", and {}, one per other structure",
                        plural(probe, "probe cold start")
                    )
                } else {
                    String::new()
                }
            ),
        ))
    }

    fn optimum(&self) -> Line {
        let sol = self.sol;
        let degenerate = if sol.distinct_gaits_at_best > 1 {
            format!(
                ", reaching {} different gaits at equal cost: a degenerate optimum",
                sol.distinct_gaits_at_best
            )
        } else {
            String::new()
        };
        (
            "optimum",
            format!(
                "{} of the {} run reached the winner's minimised cost within 0.1 %{degenerate}",
                sol.starts_at_best,
                plural(sol.starts.len(), "start")
            ),
        )
    }

    /// One line per structure: its best cost and its starts.
    fn tried(&self) -> Vec<Line> {
        let sol = self.sol;
        let asked = sol.spec.solver.starts;
        let free = sol.gait.free_stride.is_some();
        let formulation = sol.gait.cost_formulation;
        let width = sol
            .structures_tried
            .iter()
            .map(|s| s.structure.len())
            .max()
            .unwrap_or(0);
        sol.structures_tried
            .iter()
            .map(|st| {
                let t = Tally::of(
                    sol.starts.iter().filter(|s| s.structure == st.structure),
                    asked,
                );
                let best = match st.best_cost {
                    None => "no converged start".to_string(),
                    Some(c) if free => format!("best {formulation} cost of transport {c:.6}"),
                    Some(c) => format!("best {formulation} cost {}", self.cost_value(c)),
                };
                let note = if st.resolved == Some(false) {
                    " (unresolved: its resimulated work disagrees)"
                } else {
                    ""
                };
                (
                    "tried",
                    format!(
                        "{:<width$}  {best}{note}; {}: {}",
                        st.structure,
                        t.origins(),
                        t.outcomes()
                    ),
                )
            })
            .collect()
    }

    fn solver(&self) -> Line {
        let s = &self.sol.solver;
        (
            "solver",
            format!(
                "the winner's solve: {} in {} iterations, {} factorizations; scaled KKT error {:.1e}, max constraint violation {:.1e}; {:.3} s ({:.3} s evaluating, {:.3} s linear algebra); NLP of {} variables, {} constraints",
                s.status,
                s.iterations,
                s.factorizations,
                s.kkt_residual,
                s.primal_infeasibility,
                s.wall_time_s,
                s.eval_time_s,
                s.linear_solver_time_s,
                s.variables,
                s.constraints
            ),
        )
    }

    fn resimulation(&self) -> Line {
        let g = &self.sol.gait;
        let r = &self.sol.resimulation;
        let rel = if g.positive_work > 0.0 {
            100.0 * (r.positive_work - g.positive_work) / g.positive_work
        } else {
            0.0
        };
        (
            "resimulation",
            format!(
                "RK45 re-integration of the optimal forces: max state defect {:.2e} (non-dimensional: positions in l, velocities in √(g l)); W+ {} ({rel:+.2} % vs collocation)",
                r.max_defect,
                self.u.work(r.positive_work, 6)
            ),
        )
    }

    /// The warning of a gait whose work the collocation does not resolve.
    fn unresolved(&self) -> Option<Line> {
        (!self.sol.resimulation.resolved).then(|| {
            (
                "warning",
                format!("the collocation does not resolve this gait's work: its resimulation finds {} more or less work, so its cost is uncertain by that much (it won at its cost plus that error, against every resolved optimum); raise --intervals", self.u.work(self.sol.resimulation.cost_error, 6)),
            )
        })
    }
}
