//! The transcription's exact sparse derivatives agree with central
//! differences, for every primary structure, at perturbed starting points.

use gaitopt::gait::structure::Structure;
use gaitopt::nlp::{check_derivatives, Nlp};
use gaitopt::spec::ProblemSpec;
use gaitopt::transcription::{start_spec, transcribe};

#[test]
fn jacobian_and_hessian_match_finite_differences_for_all_structures() {
    let mut spec = ProblemSpec::new(0.9, 2.0);
    spec.intervals = 6;
    spec.double_intervals = Some(3);
    for s in Structure::all_primary() {
        for start in [0usize, 4] {
            let nlp = transcribe(&spec, &s, start_spec(start, 7));
            let mut x = vec![0.0; nlp.num_variables()];
            nlp.initial_point(&mut x);
            let c = check_derivatives(&nlp, &x, 1e-6);
            if start == 0 {
                eprintln!(
                    "{s}: grad {:.1e} jac {:.1e} hess {:.1e}",
                    c.gradient_max_rel_error, c.jacobian_max_rel_error, c.hessian_max_rel_error
                );
            }
            assert!(c.passes(1e-5), "{s} start {start}: {c:?}");
        }
    }
}
