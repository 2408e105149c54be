//! A library keeps its gait class through a tie: where the winner at a
//! speed changes class from the speed below it, but another structure's
//! optimum there ties it ([`is_tie`]), that structure is solved alone, and
//! its gait replaces the winner when it has the class of the speed below
//! and still ties. So the library changes class only where one class is
//! cheaper by more than the tie window, and not back and forth as rounding
//! orders two equal optima.

use gaitopt::gait::structure::Structure;
use gaitopt::gait::GaitClass;
use gaitopt::search::{is_tie, optimize, SearchError, SearchOptions, Solution};
use gaitopt::spec::{ProblemSpec, StructureChoice};

/// Go through `sols` (one per spec of `specs`, same order) by increasing
/// speed and replace a class change on a tie as described in the module
/// documentation. Returns a note per replacement, for
/// [`super::Library::notes`].
pub fn keep_class_through_ties(
    specs: &[ProblemSpec],
    sols: &mut [Solution],
    opts: &SearchOptions,
) -> Result<Vec<String>, (f64, SearchError)> {
    let mut order: Vec<usize> = (0..sols.len()).collect();
    order.sort_by(|&a, &b| sols[a].speed.total_cmp(&sols[b].speed));
    let mut notes = Vec::new();
    for w in order.windows(2) {
        let (prev, cur) = (w[0], w[1]);
        let want = sols[prev].gait.gait_class;
        if sols[cur].gait.gait_class == want {
            continue;
        }
        if let Some(sol) = tied_of_class(&specs[cur], &sols[cur], want, opts)? {
            notes.push(format!(
                "speed {}: kept class {} through a tie ({} {:.6} against the winner {} {} {:.6})",
                sols[cur].speed,
                want.name(),
                sol.gait.structure,
                sol.gait.cost,
                sols[cur].gait.structure,
                sols[cur].gait.gait_class.name(),
                sols[cur].gait.cost,
            ));
            sols[cur] = sol;
        }
    }
    Ok(notes)
}

/// The optimum of class `want` among the structures that tie with `sol`'s
/// winner at `spec`, each solved alone; `None` when none ties or none of
/// them ends in class `want`.
fn tied_of_class(
    spec: &ProblemSpec,
    sol: &Solution,
    want: GaitClass,
    opts: &SearchOptions,
) -> Result<Option<Solution>, (f64, SearchError)> {
    let best = sol.gait.cost;
    for tried in &sol.structures_tried {
        let tied = tried.best_cost.is_some_and(|c| is_tie(c, best));
        if !tied || tried.structure == sol.gait.structure {
            continue;
        }
        let Ok(structure) = tried.structure.parse::<Structure>() else {
            continue;
        };
        let mut alone = spec.clone();
        alone.structure = StructureChoice::Fixed(structure);
        let s = optimize(&alone, opts, &|_| {}).map_err(|e| (spec.speed, e))?;
        if s.gait.gait_class == want && is_tie(s.gait.cost, best) {
            return Ok(Some(s));
        }
    }
    Ok(None)
}
