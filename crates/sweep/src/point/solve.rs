//! The steps of [`super::solve_point_at`]: choosing each structure's warm
//! seed, the warm attempts, the cold safety nets, and picking the winner.
//!
//! Structures are solved one after another, in the sweep's order, and the
//! nets that depend on the whole point (the boundary and asymmetric nets)
//! run only once every structure's warm start is known.

use super::{
    predictor, step_ratio, Continuation, Neighbour, Net, PointResult, Row, StructureSeed,
    ASYMMETRIC_NET_MARGIN, DOMINATED_NET_MARGIN, WARM_NET_ITERATIONS,
};
use gaitopt::gait::structure::Structure;
use gaitopt::search::{is_tie, Search, SearchError, SearchOptions, Solution};
use gaitopt::spec::{ProblemSpec, StructureChoice};
use gaitopt::transcription::Seed;
use std::time::Instant;

fn row_of(sol: &Solution, time_s: f64) -> Row {
    let g = &sol.gait;
    Row {
        structure: g.structure.clone(),
        gait_class: Some(g.gait_class.name().to_string()),
        status: sol.status.to_string(),
        cost: Some(g.cost),
        metabolic_cost: Some(g.metabolic_cost),
        positive_work: Some(g.positive_work),
        negative_work: Some(g.negative_work),
        cost_of_transport: Some(g.cost_of_transport),
        swing_cost: g.swing.as_ref().map(|w| w.swing_cost),
        optimal_stride_length: g.free_stride.as_ref().map(|f| f.stride_length),
        double_support_fraction: Some(g.double_support_fraction),
        flight_fraction: Some(g.flight_fraction),
        peak_leg_force: Some(g.peak_leg_force),
        symmetric: Some(g.symmetric),
        iterations: Some(sol.solver.iterations as u64),
        time_s,
        warm: false,
        winner: false,
        cost_formulation: Some(g.cost_formulation.to_string()),
        cost_smoothing: Some(g.cost_smoothing),
        tied_with: None,
        resolved: Some(sol.resimulation.resolved),
        ranked_cost: Some(ranked(sol)),
        message: None,
        net: None,
        skipped_net: None,
        warm_iterations: None,
        warm_cost: None,
        predicted: false,
        across: false,
    }
}

fn failed_row(st: &Structure, e: &SearchError, time_s: f64) -> Row {
    Row {
        structure: st.to_string(),
        status: e.status().to_string(),
        time_s,
        message: Some(e.to_string()),
        ..Row::default()
    }
}

/// One structure's outcome at a point, before it becomes a row.
struct Solved {
    result: Result<Solution, SearchError>,
    /// Wall time of every search run for it here.
    time_s: f64,
    /// Why its cold starts ran here, if they did (so no further net is due).
    net: Option<Net>,
    /// A triggered net ([`Net::ClassJump`], [`Net::LongWarm`],
    /// [`Net::Boundary`]) not yet run: it runs once every structure's warm
    /// start is known, unless the structure is dominated there
    /// ([`DOMINATED_NET_MARGIN`]); then it stays here, skipped.
    pending: Option<Net>,
    /// The warm start's failure, if cold starts replaced it.
    fallback: Option<String>,
    /// Whether an across start ran ([`PointSolver::across_starts`]), and
    /// whether its optimum is the one kept.
    across: bool,
    across_won: bool,
    /// Iterations of the warm start that counted (the predictor's, or the
    /// plain one's when the predictor failed).
    warm_iterations: Option<u64>,
    /// And its cost.
    warm_cost: Option<f64>,
    /// Whether that warm start was the predictor's.
    predicted: bool,
}

/// The better of two searches of the same structure at the same point: the
/// success that [`beats`] the other by more than round-off (`a`, the warm
/// one, when both reach the same optimum); with no success the second's
/// error (the cold starts' reason is the one to report).
fn better(
    a: Result<Solution, SearchError>,
    b: Result<Solution, SearchError>,
) -> Result<Solution, SearchError> {
    match (a, b) {
        (Ok(a), Ok(b)) => Ok(if improves(&b, &a) { b } else { a }),
        (Ok(a), Err(_)) => Ok(a),
        (Err(_), b) => b,
    }
}

/// Relative cost difference below which two optima of one structure are
/// the same (the solver's tolerance is 1e-8; costs agree to ~1e-7).
const SAME_POINT: f64 = 1e-6;

/// Whether `new` is a better optimum than `old` by more than round-off.
fn improves(new: &Solution, old: &Solution) -> bool {
    let (n, o) = (ranked(new), ranked(old));
    n < o - SAME_POINT * o.abs().max(1e-3)
}

/// A search and its wall time, seconds.
type Timed = (Result<Solution, SearchError>, f64);

fn timed(f: impl FnOnce() -> Result<Solution, SearchError>) -> Timed {
    let t0 = Instant::now();
    let r = f();
    (r, t0.elapsed().as_secs_f64())
}

/// Structure `st`'s (the `i`-th of the sweep) converged solve at `n`, if
/// it has one. The structure is checked as well as the index, so a seed of
/// another structure list is never used.
fn seed_of<'n>(n: &'n Neighbour, st: &Structure, i: usize) -> Option<&'n StructureSeed> {
    n.structures
        .get(i)
        .and_then(|s| s.as_ref())
        .filter(|s| &s.seed.structure == st)
}

/// The iterations and cost of the successful warm start of a search, if
/// it had one (the journal's `warm_iterations` and `warm_cost`).
fn warm_start(r: &Result<Solution, SearchError>) -> Option<(u64, f64)> {
    r.as_ref()
        .ok()
        .and_then(|s| s.starts.iter().find(|o| o.warm && o.status.is_success()))
        .map(|o| (o.iterations as u64, o.cost))
}

/// Whether `a` beats `b` for a point's win: the lower ranked cost wins
/// ([`gaitopt::resimulate::Resimulation::ranked_cost`]: an unresolved
/// optimum's cost plus its work's resimulation error), the first on equal
/// ones.
fn beats(a: &Solution, b: &Solution) -> bool {
    ranked(a) < ranked(b)
}

/// The cost a solution is ranked by: per stride, or with a free stride per
/// unit distance (the free stride's objective: each structure has its own
/// optimal D, so per-stride costs do not compare; ranking by them made
/// `f s1 d s2` skips win the swing preset at V ≥ 0.9 over runs of 2 % lower
/// cost of transport).
fn ranked(s: &Solution) -> f64 {
    let per_stride = s.resimulation.ranked_cost(s.gait.cost);
    match &s.gait.free_stride {
        Some(f) => per_stride / f.stride_length,
        None => per_stride,
    }
}

/// The point's winner: its best structure by [`beats`].
fn winner_of(res: &[Solved]) -> Option<&Solution> {
    res.iter()
        .filter_map(|r| r.result.as_ref().ok())
        .fold(None, |best: Option<&Solution>, s| match best {
            Some(b) if !beats(s, b) => Some(b),
            _ => Some(s),
        })
}

/// The rows that tie with the winner's row `w` ([`is_tie`]) with another
/// gait class, as `structure (class)` joined by `; `.
fn ties(rows: &[Row], w: usize) -> Option<String> {
    let (best, class) = (rows[w].cost?, rows[w].gait_class.as_ref()?);
    let tied: Vec<String> = rows
        .iter()
        .enumerate()
        .filter(|&(i, r)| i != w && r.gait_class.as_ref().is_some_and(|c| c != class))
        .filter(|(_, r)| r.resolved == rows[w].resolved && r.cost.is_some_and(|c| is_tie(c, best)))
        .map(|(_, r)| {
            format!(
                "{} ({})",
                r.structure,
                r.gait_class.as_deref().unwrap_or("")
            )
        })
        .collect();
    (!tied.is_empty()).then(|| tied.join("; "))
}

/// Whether a success within [`ASYMMETRIC_NET_MARGIN`] of the point's
/// winner is left–right asymmetric ([`Net::NearAsymmetric`]).
fn near_asymmetric(res: &[Solved]) -> bool {
    let Some(w) = winner_of(res) else {
        return false;
    };
    let limit = ranked(w) + ASYMMETRIC_NET_MARGIN * ranked(w).abs();
    res.iter()
        .filter_map(|r| r.result.as_ref().ok())
        .any(|s| !s.gait.symmetric && ranked(s) <= limit)
}

/// The point's cheapest success, resolved or not.
fn cheapest(res: &[Solved]) -> Option<&Solution> {
    res.iter()
        .filter_map(|r| r.result.as_ref().ok())
        .min_by(|a, b| a.gait.cost.total_cmp(&b.gait.cost))
}

/// The gait class of the point's winner.
fn winner_class(res: &[Solved]) -> Option<String> {
    winner_of(res).map(|s| s.gait.gait_class.name().to_string())
}

/// Give `why` to every structure whose cold starts have not run here yet,
/// unless another net is already pending for it.
fn mark_pending(results: &mut [Solved], why: Net) {
    for res in results.iter_mut().filter(|r| r.net.is_none()) {
        res.pending.get_or_insert(why);
    }
}

/// What one point's searches share: the spec, the structures, and the
/// neighbour and secant step the warm starts come from.
pub(super) struct PointSolver<'a> {
    spec: &'a ProblemSpec,
    /// The point's grid values (empty: no predictor).
    values: &'a [f64],
    structures: &'a [Structure],
    /// The previous point of the block, when continuation is on and this is
    /// not the block's first point; `None`: every structure cold.
    neighbour: Option<&'a Neighbour>,
    /// The secant step ratio from the neighbour's predecessor through the
    /// neighbour to this point, where the predictor applies.
    ratio: Option<f64>,
    /// Whether the periodic net is due here: every structure's cold starts
    /// run beside its warm start.
    net_due: bool,
    /// The point's other solved grid neighbours in its block.
    across: &'a [&'a Neighbour],
    opts: &'a SearchOptions,
}

impl<'a> PointSolver<'a> {
    /// The solver of the point `values` at position `step` of its block,
    /// continuing from `neighbour` by `cont`.
    pub(super) fn new(
        spec: &'a ProblemSpec,
        values: &'a [f64],
        structures: &'a [Structure],
        neighbour: Option<&'a Neighbour>,
        step: usize,
        cont: &Continuation,
        opts: &'a SearchOptions,
    ) -> Self {
        let neighbour = neighbour.filter(|_| cont.enabled && step > 0);
        let ratio = neighbour.filter(|_| cont.predictor).and_then(|n| {
            let before = n.previous.as_deref()?;
            step_ratio(&before.values, &n.values, values)
        });
        PointSolver {
            spec,
            values,
            structures,
            neighbour,
            ratio,
            net_due: step.is_multiple_of(cont.net_every.max(1)),
            across: &[],
            opts,
        }
    }

    /// The point's other solved grid neighbours (continuation only).
    pub(super) fn across(mut self, across: &'a [&'a Neighbour]) -> Self {
        if self.neighbour.is_some() {
            self.across = across;
        }
        self
    }

    /// Solve every structure, run the nets, and pick the winner.
    pub(super) fn solve(&self) -> PointResult {
        let mut results: Vec<Solved> = (0..self.structures.len())
            .map(|i| self.solve_structure(i))
            .collect();
        // the across starts first: what they find feeds the nets' triggers,
        // their dominance test and their pruning bound
        self.across_starts(&mut results);
        self.run_pending(&mut results);
        self.point_nets(&mut results);
        self.pick_winner(results)
    }

    /// Structure `i`'s seed from the neighbour, if it converged there.
    fn neighbour_seed(&self, i: usize) -> Option<&'a StructureSeed> {
        self.neighbour
            .and_then(|n| seed_of(n, &self.structures[i], i))
    }

    /// Structure `i`'s secant predictor seed, where the neighbour, the
    /// point before it and the step ratio allow one.
    fn predicted_seed(&self, i: usize) -> Option<Seed> {
        let n = self.neighbour?;
        let st = &self.structures[i];
        predictor(
            seed_of(n, st, i)?,
            seed_of(n.previous.as_deref()?, st, i)?,
            self.ratio?,
        )
    }

    /// The spec with its structure fixed to structure `i`.
    fn spec_of(&self, i: usize) -> ProblemSpec {
        let mut s = self.spec.clone();
        s.structure = StructureChoice::Fixed(self.structures[i].clone());
        s
    }

    /// Structure `i`'s cold starts, pruned against the objective `bound`.
    fn cold(&self, i: usize, bound: Option<f64>) -> Timed {
        self.cold_of(self.spec_of(i), bound)
    }

    /// Structure `i`'s first cold start alone ([`Net::Probe`]).
    fn cold_probe(&self, i: usize, bound: Option<f64>) -> Timed {
        let mut s = self.spec_of(i);
        s.solver.starts = 1;
        self.cold_of(s, bound)
    }

    /// The cold starts of spec `s`, pruned against the objective `bound`.
    fn cold_of(&self, s: ProblemSpec, bound: Option<f64>) -> Timed {
        timed(|| Search::new(&s).options(self.opts).incumbent(bound).run())
    }

    /// Structure `i`'s warm start from `seed`, with its cold starts beside
    /// it when `net`.
    fn warm(&self, i: usize, seed: &Seed, net: bool) -> Timed {
        let s = self.spec_of(i);
        let cold_starts = if net { s.solver.starts } else { 0 };
        timed(|| {
            Search::new(&s)
                .options(self.opts)
                .warm(std::slice::from_ref(seed))
                .cold_starts(cold_starts)
                .run()
        })
    }

    /// Structure `i`'s searches before the nets that depend on the whole
    /// point: cold starts alone without a neighbour seed, else the warm
    /// attempts and what their outcome calls for.
    fn solve_structure(&self, i: usize) -> Solved {
        let Some(nb) = self.neighbour_seed(i) else {
            let (result, time_s) = self.cold(i, None);
            return Solved {
                result,
                time_s,
                net: Some(Net::First),
                pending: None,
                fallback: None,
                across: false,
                across_won: false,
                warm_iterations: None,
                warm_cost: None,
                predicted: false,
            };
        };
        let (result, time_s, predicted) = self.warm_attempts(i, nb);
        self.after_warm(i, nb, result, time_s, predicted)
    }

    /// The warm attempts of structure `i`: the predictor's seed first, the
    /// plain neighbour seed `nb` if it fails. Returns the better search,
    /// the time of both, and whether the predictor's counted.
    fn warm_attempts(
        &self,
        i: usize,
        nb: &StructureSeed,
    ) -> (Result<Solution, SearchError>, f64, bool) {
        let mut predicted = false;
        let (mut result, mut time_s) = (Err(SearchError::Cancelled), 0.0);
        if let Some(p) = self.predicted_seed(i) {
            (result, time_s) = self.warm(i, &p, self.net_due);
            predicted = true;
        }
        if result.is_err() {
            // at a net step the cold starts already ran (and failed)
            // beside the predictor: the plain warm start alone
            let (r2, t2) = self.warm(i, &nb.seed, self.net_due && !predicted);
            result = better(result, r2);
            time_s += t2;
            predicted = false;
        }
        (result, time_s, predicted)
    }

    /// What structure `i`'s warm outcome calls for: its cold starts at once
    /// if it failed, a pending net if it jumped class or went a long way
    /// from the neighbour seed `nb`, otherwise nothing more.
    fn after_warm(
        &self,
        i: usize,
        nb: &StructureSeed,
        result: Result<Solution, SearchError>,
        time_s: f64,
        predicted: bool,
    ) -> Solved {
        let net_due = self.net_due;
        let (warm_iterations, warm_cost) = warm_start(&result).unzip();
        match result {
            // the warm start failed: the structure's cold starts instead
            // (with the net they already ran beside it)
            Err(e) if !net_due => {
                let (result, t2) = self.cold(i, None);
                Solved {
                    result,
                    time_s: time_s + t2,
                    net: Some(Net::WarmFailed),
                    pending: None,
                    fallback: Some(format!("warm start failed ({}: {e})", e.status())),
                    across: false,
                    across_won: false,
                    warm_iterations,
                    warm_cost,
                    predicted,
                }
            }
            // a branch jump (the warm optimum changed class from its
            // neighbour's) or a long way from the neighbour (many
            // iterations): the cold starts check it
            Ok(sol)
                if !net_due
                    && (sol.gait.gait_class.name() != nb.gait_class
                        || sol.solver.iterations > WARM_NET_ITERATIONS) =>
            {
                let why = if sol.gait.gait_class.name() != nb.gait_class {
                    Net::ClassJump
                } else {
                    Net::LongWarm
                };
                // run after every structure's warm start, unless dominated
                Solved {
                    result: Ok(sol),
                    time_s,
                    net: None,
                    pending: Some(why),
                    fallback: None,
                    across: false,
                    across_won: false,
                    warm_iterations,
                    warm_cost,
                    predicted,
                }
            }
            result => Solved {
                result,
                time_s,
                net: net_due.then_some(Net::Periodic),
                pending: None,
                fallback: None,
                across: false,
                across_won: false,
                warm_iterations,
                warm_cost,
                predicted,
            },
        }
    }

    /// The pending nets, except for structures clearly above the point's
    /// best (its winner so far, [`beats`]): their cold starts could only
    /// change the winner by finding an optimum more than the margin below
    /// their own warm one. A skipped net stays pending (the row's
    /// `skipped_net`). The cold starts are pruned against a resolved
    /// winner's objective, where they could no longer win; an unresolved
    /// one prunes nothing, as within a search (its cost is no bound: at
    /// V = 0.15, D = 2.1 of the exact bench-sweep map every cold start was
    /// pruned against an unresolved warm walk before it converged).
    fn run_pending(&self, results: &mut [Solved]) {
        let winner = winner_of(results);
        let best_cost = winner.map_or(f64::INFINITY, ranked);
        let bound = winner
            .filter(|s| s.resimulation.resolved)
            .map(|s| s.gait.objective);
        for (i, res) in results.iter_mut().enumerate() {
            let Some(why) = res.pending else { continue };
            let margin = match why {
                Net::Asymmetric | Net::NearAsymmetric => ASYMMETRIC_NET_MARGIN,
                // an unresolved best bounds nothing
                Net::Unresolved => f64::INFINITY,
                _ => DOMINATED_NET_MARGIN,
            };
            let dominated = res.result.as_ref().is_ok_and(|s| {
                best_cost.is_finite() && ranked(s) > best_cost + margin * best_cost.abs()
            });
            if dominated {
                // a warm start that jumped class or took the long way says
                // nothing of how far its branch lies above the structure's
                // best: one cold start checks it (the full net stays skipped)
                if matches!(why, Net::ClassJump | Net::LongWarm) {
                    let (r2, t2) = self.cold_probe(i, bound);
                    let r1 = std::mem::replace(&mut res.result, Err(SearchError::Cancelled));
                    res.result = better(r1, r2);
                    res.time_s += t2;
                    res.net = Some(Net::Probe);
                }
                continue;
            }
            let (r2, t2) = if why == Net::NearAsymmetric {
                self.cold_probe(i, bound)
            } else {
                self.cold(i, bound)
            };
            let r1 = std::mem::replace(&mut res.result, Err(SearchError::Cancelled));
            res.result = better(r1, r2);
            res.time_s += t2;
            res.net = Some(why);
            res.pending = None;
        }
    }

    /// The nets every structure gets from the point as a whole: near a
    /// class boundary (the winner's class differs from the neighbour's),
    /// then for an asymmetric winner, whose near-tied rival branch
    /// (symmetric, mirrored or another asymmetric walk) may be cheaper,
    /// which only cold starts can tell; last where the point's cheapest
    /// optimum is unresolved (whether it won or a dearer resolved one did),
    /// which only cold starts can check.
    fn point_nets(&self, results: &mut [Solved]) {
        if let Some(nb) = self.neighbour {
            if winner_class(results) != nb.winner_class {
                mark_pending(results, Net::Boundary);
                self.run_pending(results);
            }
        }
        if winner_of(results).is_some_and(|s| !s.gait.symmetric) {
            mark_pending(results, Net::Asymmetric);
            self.run_pending(results);
        } else if near_asymmetric(results) {
            mark_pending(results, Net::NearAsymmetric);
            self.run_pending(results);
        }
        if cheapest(results).is_some_and(|s| !s.resimulation.resolved) {
            // over any net skipped as dominated by that winner
            for res in results.iter_mut().filter(|r| r.net.is_none()) {
                res.pending = Some(Net::Unresolved);
            }
            self.run_pending(results);
        }
    }

    /// A warm start of each across neighbour's winning structure from its
    /// seed there (the row's `across`).
    fn across_starts(&self, results: &mut [Solved]) {
        for nb in self.across {
            let Some(w) = nb.winner else {
                continue;
            };
            let Some(st) = self.structures.get(w) else {
                continue;
            };
            let Some(seed) = seed_of(nb, st, w) else {
                continue;
            };
            let (r2, t2) = self.warm(w, &seed.seed, false);
            let res = &mut results[w];
            let r1 = std::mem::replace(&mut res.result, Err(SearchError::Cancelled));
            res.across_won = match (&r1, &r2) {
                (Ok(a), Ok(b)) => improves(b, a),
                (Err(_), Ok(_)) => true,
                _ => false,
            } || res.across_won;
            res.result = better(r1, r2);
            res.time_s += t2;
            res.across = true;
        }
    }

    /// What this point leaves for the next one, whose point before it in
    /// the block is then this point's neighbour.
    fn next_neighbour(&self, winner_class: Option<String>) -> Neighbour {
        Neighbour {
            structures: Vec::with_capacity(self.structures.len()),
            winner_class,
            winner: None,
            values: self.values.to_vec(),
            // the predictor needs only its primal points (extrapolating the
            // multipliers too took more iterations, not fewer: 76 against 72
            // on the speed chain of tests/sweep_warm.rs)
            previous: self.neighbour.map(|n| {
                let mut p = Neighbour {
                    previous: None,
                    ..n.clone()
                };
                for s in p.structures.iter_mut().flatten() {
                    s.seed.multipliers = None;
                }
                Box::new(p)
            }),
        }
    }

    /// The rows, the winner ([`beats`]: the success of least ranked cost) and
    /// the neighbour this point leaves, with every converged structure's
    /// seed.
    fn pick_winner(&self, results: Vec<Solved>) -> PointResult {
        let structures = self.structures;
        let mut rows = Vec::with_capacity(structures.len());
        let mut best: Option<Solution> = None;
        let mut best_row = None;
        let mut next = self.next_neighbour(winner_class(&results));
        for (i, solved) in results.into_iter().enumerate() {
            let dt = solved.time_s;
            let mut row = match solved.result {
                Ok(sol) => {
                    let mut row = row_of(&sol, dt);
                    row.warm = sol.warm;
                    let by = if solved.across_won {
                        "the across start"
                    } else {
                        "cold starts"
                    };
                    row.message = solved.fallback.map(|f| format!("{f}; solved from {by}"));
                    next.structures.push(Some(StructureSeed {
                        seed: sol.seed.clone(),
                        gait_class: sol.gait.gait_class.name().to_string(),
                        symmetric: Some(sol.gait.symmetric),
                    }));
                    let better = best.as_ref().is_none_or(|b| beats(&sol, b));
                    if better {
                        best_row = Some(rows.len());
                        best = Some(sol);
                    }
                    row
                }
                Err(e) => {
                    next.structures.push(None);
                    let mut row = failed_row(&structures[i], &e, dt);
                    if let Some(f) = solved.fallback {
                        row.message = Some(format!("{f}; cold starts failed too: {e}"));
                    }
                    row
                }
            };
            row.net = solved.net.map(|n| n.name().to_string());
            row.skipped_net = solved.pending.map(|n| n.name().to_string());
            row.warm_iterations = solved.warm_iterations;
            row.warm_cost = solved.warm_cost;
            row.predicted = solved.predicted;
            row.across = solved.across;
            rows.push(row);
        }
        next.winner = best_row;
        if let Some(i) = best_row {
            rows[i].winner = true;
            rows[i].tied_with = ties(&rows, i);
        }
        PointResult {
            rows,
            best,
            neighbour: next,
        }
    }
}
