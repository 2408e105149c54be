//! Solving one grid point: one [`optimize`] per structure (the spec's
//! `structure` fixed to it), so every structure gets a full row of gait
//! figures, not only a best cost. The cheapest successful structure wins.

use crate::gait::structure::Structure;
use crate::search::{optimize, SearchOptions, Solution};
use crate::spec::{ProblemSpec, StructureChoice};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One (point, structure) row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Structure solved, e.g. `s1 d s2 d`.
    pub structure: String,
    /// Gait class of the optimum (none when the solve failed).
    pub gait_class: Option<String>,
    /// `converged`, `acceptable`, or the failure (`infeasible`,
    /// `not_converged`, `time_limit`, `invalid_request`, …).
    pub status: String,
    /// Smoothed cost per stride (the objective without control smoothing).
    pub cost: Option<f64>,
    /// Exact metabolic cost b1 W⁺ + b2 W⁻ per stride.
    pub metabolic_cost: Option<f64>,
    /// Positive muscle work per stride.
    pub positive_work: Option<f64>,
    /// Negative muscle work per stride (magnitude).
    pub negative_work: Option<f64>,
    /// Cost per unit weight and distance.
    pub cost_of_transport: Option<f64>,
    /// With a free stride length, the optimal D (leg lengths) at this point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimal_stride_length: Option<f64>,
    /// Fraction of T in double stance.
    pub double_support_fraction: Option<f64>,
    /// Fraction of T in flight.
    pub flight_fraction: Option<f64>,
    /// Largest leg force, body weights.
    pub peak_leg_force: Option<f64>,
    /// Whether the gait is left–right symmetric.
    pub symmetric: Option<bool>,
    /// Interior-point iterations of the winning start.
    pub iterations: Option<u64>,
    /// Wall time of this structure's search, seconds.
    pub time_s: f64,
    /// Whether the winning start was warm (from a neighbour).
    pub warm: bool,
    /// Whether this structure is the point's best.
    pub winner: bool,
    /// Error message of a failed solve.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

/// A solved point: its rows and the winning solution.
pub struct PointResult {
    /// One row per structure, in the order given.
    pub rows: Vec<Row>,
    /// The winning structure's solution, if any structure succeeded.
    pub best: Option<Solution>,
}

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
        optimal_stride_length: g.free_stride.as_ref().map(|f| f.stride_length),
        double_support_fraction: Some(g.double_support_fraction),
        flight_fraction: Some(g.flight_fraction),
        peak_leg_force: Some(g.peak_leg_force),
        symmetric: Some(g.symmetric),
        iterations: Some(sol.solver.iterations as u64),
        time_s,
        warm: false,
        winner: false,
        message: None,
    }
}

/// Solve one point for every structure. `neighbour` is a converged solution
/// of an adjacent point, the future warm start; it is not used yet (every
/// start is cold and every row says `warm = false`).
pub fn solve_point(
    spec: &ProblemSpec,
    structures: &[Structure],
    neighbour: Option<&Solution>,
    opts: &SearchOptions,
) -> PointResult {
    let _ = neighbour;
    let mut rows = Vec::with_capacity(structures.len());
    let mut best: Option<Solution> = None;
    let mut best_row = None;
    for st in structures {
        let mut s = spec.clone();
        s.structure = StructureChoice::Fixed(st.clone());
        let t0 = Instant::now();
        let r = optimize(&s, opts, &|_| {});
        let dt = t0.elapsed().as_secs_f64();
        match r {
            Ok(sol) => {
                let row = row_of(&sol, dt);
                let better = best.as_ref().is_none_or(|b| sol.gait.cost < b.gait.cost);
                if better {
                    best_row = Some(rows.len());
                    best = Some(sol);
                }
                rows.push(row);
            }
            Err(e) => rows.push(Row {
                structure: st.to_string(),
                gait_class: None,
                status: e.status().to_string(),
                cost: None,
                metabolic_cost: None,
                positive_work: None,
                negative_work: None,
                cost_of_transport: None,
                optimal_stride_length: None,
                double_support_fraction: None,
                flight_fraction: None,
                peak_leg_force: None,
                symmetric: None,
                iterations: None,
                time_s: dt,
                warm: false,
                winner: false,
                message: Some(e.to_string()),
            }),
        }
    }
    if let Some(i) = best_row {
        rows[i].winner = true;
    }
    PointResult { rows, best }
}
