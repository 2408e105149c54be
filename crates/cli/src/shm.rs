//! `gaitopt solve --publish-shm`: publish the result on iceoryx2 and linger.

use gaitopt::gait::structure::{PhaseKind, Structure};
use gaitopt::search::Solution;
use gaitopt::spec::ProblemSpec;
use gaitopt_shm::{self as shm, GaitPublisher, WaitEnd, MAX_SAMPLES};
use std::time::Duration;

/// Exit code when `--publish-shm` could not publish (the gait itself was
/// found and written to the requested files).
pub const EXIT_PUBLISH_FAILED: i32 = 3;

/// Default of `--linger`, seconds.
pub const DEFAULT_LINGER_S: f64 = 5.0;

/// What `--publish-shm` will do, validated before the solve.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Service name.
    pub service: String,
    /// How long to serve late joiners; `None`: until SIGINT/SIGTERM.
    pub linger: Option<Duration>,
}

/// Samples `decode` produces for `structure`: intervals + 1 per collocated
/// phase, 17 per flight arc.
pub fn predicted_sample_count(structure: &Structure, spec: &ProblemSpec) -> usize {
    structure
        .phases()
        .iter()
        .map(|k| match k {
            PhaseKind::Flight => 17,
            PhaseKind::Double => spec.double_stance_intervals() + 1,
            _ => spec.solver.intervals + 1,
        })
        .sum()
}

/// Validate the flags (and that some candidate structure fits into a
/// message) before spending time on the solve. Errors are bad input.
pub fn plan(
    service: Option<&str>,
    linger: Option<f64>,
    spec: &ProblemSpec,
) -> Result<Plan, String> {
    // iceoryx2 logs e.g. "no config file loaded" as a warning; IOX2_LOG_LEVEL overrides
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let service = service.unwrap_or(shm::DEFAULT_SERVICE_NAME).to_string();
    shm::service_name(&service).map_err(|e| e.to_string())?;
    let secs = linger.unwrap_or(DEFAULT_LINGER_S);
    let linger = if secs.is_nan() || secs < 0.0 {
        return Err(format!(
            "invalid `linger` = {secs}: must be a number of seconds ≥ 0, or inf"
        ));
    } else if secs.is_infinite() || secs > 1e9 {
        None
    } else {
        Some(Duration::from_secs_f64(secs))
    };
    let fewest = spec
        .structures()
        .iter()
        .map(|s| predicted_sample_count(s, spec))
        .min()
        .unwrap_or(0);
    if fewest > MAX_SAMPLES {
        return Err(format!(
            "--publish-shm: the gait would have {fewest} samples, more than the {MAX_SAMPLES} \
             a shared-memory message holds; lower --intervals / --double-intervals"
        ));
    }
    Ok(Plan { service, linger })
}

/// Publish `sol`, then serve late joiners; returns the exit code.
pub fn publish(plan: &Plan, sol: &Solution, quiet: bool) -> i32 {
    if let Err(e) = shm::check_fits(sol) {
        errln!("error: {e}");
        return EXIT_PUBLISH_FAILED;
    }
    let publisher = match GaitPublisher::new(&plan.service) {
        Ok(p) => p,
        Err(e) => {
            errln!("error: {e}");
            return EXIT_PUBLISH_FAILED;
        }
    };
    // install the SIGINT/SIGTERM handler now (iceoryx2 does so on the first
    // wait): a signal right after "published …" is printed must end the
    // linger cleanly, not kill the process before `linger` started
    let _ = publisher.wait(Duration::ZERO);
    let seq = match publisher.publish(sol) {
        Ok(s) => s,
        Err(e) => {
            errln!("error: {e}");
            return EXIT_PUBLISH_FAILED;
        }
    };
    if !quiet {
        let how_long = match plan.linger {
            Some(d) => format!("for {} s", d.as_secs_f64()),
            None => "until SIGINT/SIGTERM".to_string(),
        };
        outln!(
            "published gait #{seq} ({} samples) on shared-memory service `{}`; serving late consumers {how_long}",
            sol.gait.samples.t.len(),
            plan.service
        );
    }
    match publisher.linger(plan.linger) {
        Ok(WaitEnd::Elapsed) => 0,
        Ok(WaitEnd::Terminated) => {
            if !quiet {
                outln!("terminated by signal; shared-memory service released");
            }
            0
        }
        Err(e) => {
            errln!("error: {e}");
            EXIT_PUBLISH_FAILED
        }
    }
}
