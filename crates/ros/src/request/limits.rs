//! The limits of a request: string sizes checked before any parsing, the
//! node's per-request work limits on a valid spec, and the length of a
//! reply's message.

use super::error::RequestError;
use crate::msgs::OptimizeGaitRequest;
use crate::params::NodeParams;
use gaitopt::spec::ProblemSpec;

/// Longest `model`, `cost` or `structure` string of a request, in bytes.
pub const MAX_NAME_BYTES: usize = 256;

/// Longest `message` of a reply, in bytes; longer ones (that echo a long bad
/// value) are cut in the middle by [`truncate_message`].
pub const MAX_MESSAGE_BYTES: usize = 1024;

/// `s`, cut in the middle to at most about `max` bytes (on char boundaries),
/// with a note of how much was left out: error messages name the field first
/// and the allowed values last, and echo the bad value in between.
pub fn truncate_message(s: &str, max: usize) -> String {
    if s.len() <= max {
        return s.to_string();
    }
    let head_len = max * 3 / 4;
    let tail_len = max / 8;
    let mut h = head_len.min(s.len());
    while !s.is_char_boundary(h) {
        h -= 1;
    }
    let mut t = s.len().saturating_sub(tail_len).max(h);
    while !s.is_char_boundary(t) {
        t += 1;
    }
    format!("{} …[{} bytes cut]… {}", &s[..h], t - h, &s[t..])
}

/// Size checks that come before any parsing: every string field, and all of
/// them together, against [`MAX_NAME_BYTES`] and `max_request_bytes`.
pub fn check_size(params: &NodeParams, req: &OptimizeGaitRequest) -> Result<(), RequestError> {
    for (field, v) in [
        ("model", &req.model),
        ("cost", &req.cost),
        ("structure", &req.structure),
    ] {
        if v.len() > MAX_NAME_BYTES {
            return Err(RequestError::TooLong {
                field,
                bytes: v.len(),
                limit: MAX_NAME_BYTES,
                why: "longest model, cost or structure name",
            });
        }
    }
    let limit = params.max_request_bytes as usize;
    if req.options.len() > limit {
        return Err(RequestError::TooLong {
            field: "options",
            bytes: req.options.len(),
            limit,
            why: "parameter max_request_bytes",
        });
    }
    let total = req.model.len() + req.cost.len() + req.structure.len() + req.options.len() + 64;
    if total > limit {
        return Err(RequestError::TooLong {
            field: "request",
            bytes: total,
            limit,
            why: "parameter max_request_bytes",
        });
    }
    Ok(())
}

/// The node's per-request work limits on a valid spec, after de-duplicating
/// `auto_structures` (a structure named twice is solved once).
pub fn apply_limits(params: &NodeParams, spec: &mut ProblemSpec) -> Result<(), RequestError> {
    let mut seen = Vec::with_capacity(spec.auto_structures.len());
    spec.auto_structures.retain(|s| {
        if seen.contains(s) {
            false
        } else {
            seen.push(s.clone());
            true
        }
    });
    let over = |field, value: usize, limit: u32, parameter| {
        if value > limit as usize {
            Err(RequestError::Limit {
                field,
                value,
                limit: limit as usize,
                parameter,
            })
        } else {
            Ok(())
        }
    };
    over(
        "intervals",
        spec.solver.intervals,
        params.max_intervals,
        "max_intervals",
    )?;
    over(
        "double_intervals",
        spec.double_stance_intervals(),
        params.max_intervals,
        "max_intervals",
    )?;
    over(
        "starts",
        spec.solver.starts,
        params.max_starts,
        "max_starts",
    )?;
    let jobs = spec.structures().len().saturating_mul(spec.solver.starts);
    over("structures × starts", jobs, params.max_jobs, "max_jobs")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::{build_spec, fig4a_request as req};
    use super::*;

    #[test]
    fn work_limits_name_the_parameter() {
        let p = NodeParams {
            max_intervals: 300,
            max_starts: 4,
            max_jobs: 6,
            ..NodeParams::default()
        };
        let check = |r: OptimizeGaitRequest, needles: &[&str]| {
            let e = build_spec(&p, &r).unwrap_err().to_string();
            for n in needles {
                assert!(e.contains(n), "`{n}` not in: {e}");
            }
        };
        check(
            OptimizeGaitRequest {
                intervals: 301,
                ..req()
            },
            &["`intervals` = 301", "300", "max_intervals"],
        );
        check(
            OptimizeGaitRequest {
                intervals: 100,
                options: "double_intervals = 2000".into(),
                ..req()
            },
            &["double_intervals", "max_intervals"],
        );
        check(
            OptimizeGaitRequest { starts: 5, ..req() },
            &["`starts` = 5", "max_starts"],
        );
        // auto: 3 structures × 3 starts = 9 > 6
        check(
            OptimizeGaitRequest {
                structure: "auto".into(),
                starts: 3,
                ..req()
            },
            &["structures × starts", "= 9", "max_jobs"],
        );
        // a structure named 2000 times is one structure: 1 × 4 jobs
        let many = vec!["\"s1 d s2 d\""; 2000].join(", ");
        let r = OptimizeGaitRequest {
            structure: "auto".into(),
            starts: 4,
            options: format!("auto_structures = [{many}]"),
            ..req()
        };
        let s = build_spec(&p, &r).unwrap();
        assert_eq!(s.auto_structures.len(), 1);
        assert_eq!(s.structures().len() * s.solver.starts, 4);
        // at the limits: accepted
        let s = build_spec(
            &p,
            &OptimizeGaitRequest {
                intervals: 300,
                starts: 4,
                structure: "s1 d s2 d".into(),
                ..req()
            },
        )
        .unwrap();
        assert_eq!((s.solver.intervals, s.solver.starts), (300, 4));
    }

    #[test]
    fn sizes_are_capped_and_echoes_cut() {
        let p = NodeParams::default();
        let t0 = std::time::Instant::now();
        let e = build_spec(
            &p,
            &OptimizeGaitRequest {
                model: "x".repeat(4 << 20),
                ..req()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(t0.elapsed() < std::time::Duration::from_millis(100));
        assert!(e.contains("`model`") && e.contains("4194304 bytes"), "{e}");
        assert!(e.len() < 200, "{}", e.len());
        let e = build_spec(
            &p,
            &OptimizeGaitRequest {
                options: "#".repeat(70_000),
                ..req()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("`options`") && e.contains("max_request_bytes"),
            "{e}"
        );
        // a long bad value inside options is echoed, then cut
        let e = build_spec(
            &p,
            &OptimizeGaitRequest {
                options: format!("model = \"{}\"", "w".repeat(60_000)),
                ..req()
            },
        )
        .unwrap_err()
        .to_string();
        // (the spec's own error already quotes only the start of the value)
        assert!(e.len() < 1000, "{} bytes: {}", e.len(), &e[..200]);
        let cut = truncate_message(&e.repeat(20), MAX_MESSAGE_BYTES);
        assert!(cut.len() <= MAX_MESSAGE_BYTES + 40, "{}", cut.len());
        assert!(cut.contains("bytes cut"), "{cut}");
        let m = crate::msgs::OptimizeGaitResponse::failure("invalid_request", e).message;
        assert!(m.len() <= MAX_MESSAGE_BYTES + 40);
        // short messages and multi-byte text survive
        assert_eq!(truncate_message("abc", 10), "abc");
        let t = truncate_message(&"é×".repeat(1000), 101);
        assert!(t.contains("bytes cut"));
    }
}
