//! Using gaitopt as a library: pose fig. 4a, solve it, read the gait.
//!
//! `cargo run --release --example solve_library`

use gaitopt::search::{optimize, ProgressEvent, SearchOptions};
use gaitopt::spec::ProblemSpec;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // V = 0.39, D = 1.36, F_max = 3, work cost, springless telescoping legs
    let mut spec = ProblemSpec::new(0.39, 1.36);
    spec.solver.intervals = 120;
    let progress = |e: &ProgressEvent| {
        if let ProgressEvent::StartFinished {
            finished, total, ..
        } = e
        {
            eprintln!("start {finished}/{total} done");
        }
    };
    let sol = optimize(&spec, &SearchOptions::default(), &progress)?;
    let g = &sol.gait;
    println!(
        "{}: W+ = {:.5} per stride, double support {:.1} % of T, peak force {:.2}, solver {} in {} iterations",
        g.structure,
        g.positive_work,
        100.0 * g.double_support_fraction,
        g.peak_leg_force,
        sol.solver.status,
        sol.solver.iterations
    );
    Ok(())
}
