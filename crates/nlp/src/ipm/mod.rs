//! The primal-dual interior-point method (W&B 2006, Algorithm A).
//!
//! [`run`] is the algorithm's outline. Its state is a [`Solver`]; each phase
//! is a method of it in its own file:
//!
//! | file | content |
//! | --- | --- |
//! | `iterate.rs` | [`iterate::Iterate`]: the primal-dual point, its values, μ and τ |
//! | `init.rs` | the starting point and the least-squares multipliers (§3.6) |
//! | `termination.rs` | the optimality errors (eq. (5)) and the stopping tests (A-2) |
//! | `mu.rs`, `oracle.rs`, `quality_function.rs` | the barrier-parameter update: monotone, or adaptive with its oracles |
//! | `direction.rs` | [`direction::Direction`]: the Newton step (eq. (13), (11)) and the fraction to the boundary (A-4) |
//! | `line_search.rs`, `soc.rs`, `watchdog.rs`, `damping.rs` | the filter line search (A-5 … A-8) |
//! | `restore.rs` | the hand-off to the restoration phase and back (A-9) |
//! | `outcome.rs` | the result in user space |
//! | `log.rs` | the verbose iteration table |
//! | `vector.rs` | dense vector kernels |

mod damping;
mod direction;
mod init;
mod iterate;
mod line_search;
mod log;
mod mu;
mod oracle;
mod outcome;
mod quality_function;
mod restore;
mod soc;
mod termination;
mod vector;
mod watchdog;

use std::time::Instant;

use crate::filter::Filter;
use crate::hooks::Hooks;
use crate::options::Options;
use crate::problem::Nlp;
use crate::reformulation::Problem;
use crate::status::{SolveError, Stats, Status};

use damping::ProximalDamping;
use direction::{Direction, Newton};
pub(crate) use init::push_into_bounds;
pub(crate) use iterate::{barrier, Iterate};
use line_search::{LineSearch, Verdict};
use log::LastStep;
use mu::MuControl;
pub(crate) use outcome::Outcome;
use quality_function::QualityFunction;
use termination::Termination;
use watchdog::WatchdogState;

/// Ipopt's `bound_relax_factor`.
const BOUND_RELAX: f64 = 1e-8;

/// Starting point given by the restoration phase (skips the bound push).
pub(crate) struct WarmStart {
    pub x: Vec<f64>,
    pub z_l: Vec<f64>,
    pub z_u: Vec<f64>,
    pub y: Vec<f64>,
}

/// The restoration phase's exit test on the current user-space point.
pub(crate) type ExitTest<'h> = &'h mut dyn FnMut(&[f64]) -> bool;

/// What a solve inherits from its caller, and what a nested restoration
/// solve inherits from it: the clock, the iteration budget and the hooks.
#[derive(Clone, Copy)]
pub(crate) struct Limits<'h> {
    pub start: Instant,
    /// Regular plus restoration iterations.
    pub max_iter: usize,
    pub hooks: &'h Hooks,
}

pub(crate) struct Context<'h> {
    pub limits: Limits<'h>,
    /// Whether this is the restoration phase's inner solve.
    pub restoration: bool,
    pub warm: Option<WarmStart>,
    pub mu_init: f64,
    pub exit_test: Option<ExitTest<'h>>,
}

/// The state of one solve, shared by its phases.
struct Solver<'a, 'h> {
    prob: Problem<'a>,
    opts: &'a Options,
    limits: Limits<'h>,
    is_resto: bool,
    exit_test: Option<ExitTest<'h>>,
    /// The current iterate and the Newton direction from it.
    it: Iterate,
    dir: Direction,
    /// The KKT system and its right-hand sides.
    newton: Newton,
    /// The quality-function oracle's work directions (empty unless used).
    quality: QualityFunction,
    mu_control: MuControl,
    filter: Filter,
    /// `θ_min` of the switching condition (W&B 2006 eq. (19)).
    theta_min: f64,
    line_search: LineSearch,
    watchdog: WatchdogState,
    damping: ProximalDamping,
    termination: Termination,
    /// Regular iterations so far.
    iter: usize,
    /// The last accepted step, for the log.
    last: LastStep,
    stats: Stats,
}

/// Run the interior-point algorithm on `nlp`.
pub(crate) fn run(nlp: &dyn Nlp, opts: &Options, ctx: Context) -> Result<Outcome, SolveError> {
    let resto = ctx.restoration;
    let prob = Problem::new(
        nlp,
        if resto {
            None
        } else {
            opts.nlp_scaling_max_gradient
        },
        if resto { 0.0 } else { BOUND_RELAX },
    )?;
    if prob.nv == 0 {
        return Ok(outcome::all_fixed(&prob, opts));
    }
    let mut s = Solver::new(prob, opts, ctx)?;
    let (status, errs) = loop {
        // residuals, log, stopping tests
        let errs = s.optimality_errors();
        s.log_iteration(&errs);
        if let Some(status) = s.stop_test(&errs) {
            break (status, errs);
        }
        // the barrier parameter; the μ oracles solve with the Newton
        // matrix, which does not depend on μ
        let mu_before = s.it.mu;
        let oracle = s.update_mu(&errs);
        let factorized = s.factorize_newton_matrix();
        if let Some(o) = oracle {
            s.mu_from_oracle(&o, factorized);
        }
        if s.it.mu != mu_before {
            // the watchdog's stored φ belongs to the old barrier problem
            s.watchdog.drop_stored();
        }
        // the search direction; A-5 … A-8: the line search
        let verdict = if s.search_direction(factorized) {
            s.line_search(&errs)
        } else {
            Verdict::Restore
        };
        match verdict {
            Verdict::Accept(step) => {
                if !s.accept(&step) {
                    break (Status::NumericalFailure, errs);
                }
            }
            //
            Verdict::Restore => {
                if let Err(status) = s.restore(&errs) {
                    break (status, errs);
                }
            }
            Verdict::Stop(status) => break (status, errs),
        }
        s.iter += 1;
    };
    Ok(s.finish(status, &errs))
}
