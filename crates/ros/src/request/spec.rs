//! A request → a validated [`ProblemSpec`], layered over the node's defaults.

use super::error::RequestError;
use super::limits::{apply_limits, check_size};
use crate::msgs::OptimizeGaitRequest;
use crate::params::NodeParams;
use gaitopt::spec::{ProblemSpec, SpecError, SpecPatch};

/// The spec that `req` asks for on a node with parameters `params`: the
/// node's default problem, then the request's set typed fields, then its
/// `options` table, each field set through a [`SpecPatch`].
pub fn build_spec(
    params: &NodeParams,
    req: &OptimizeGaitRequest,
) -> Result<ProblemSpec, RequestError> {
    check_size(params, req)?;
    let base = params.default_problem_table();
    let mut patch = SpecPatch::new();
    for (k, v) in [
        ("model", &req.model),
        ("cost", &req.cost),
        ("structure", &req.structure),
    ] {
        if !v.trim().is_empty() {
            patch.set(k, v.trim())?;
        }
    }
    // 0 is "unset"; anything else (NaN and negatives included) is used and validated
    for (k, v) in [
        ("speed", req.speed),
        ("stride_length", req.stride_length),
        ("max_leg_force", req.max_leg_force),
    ] {
        if v != 0.0 {
            patch.set(k, v)?;
        }
    }
    for (k, v) in [("intervals", req.intervals), ("starts", req.starts)] {
        if v != 0 {
            patch.set(k, i64::from(v))?;
        }
    }
    if req.seed != 0 {
        let s = i64::try_from(req.seed).map_err(|_| RequestError::Field {
            field: "seed",
            value: req.seed.to_string(),
            allowed: format!("must be at most {}", i64::MAX),
        })?;
        patch.set("seed", s)?;
    }
    if !req.options.trim().is_empty() {
        let opts: toml::Table = req
            .options
            .parse()
            .map_err(|e: toml::de::Error| RequestError::Options(one_line(&e.to_string())))?;
        patch.set_all(opts)?;
    }
    let given: Vec<&str> = patch.fields().collect();
    for (k, what) in [("speed", "V"), ("stride_length", "D")] {
        if !base.contains_key(k) && !given.contains(&k) {
            return Err(RequestError::Field {
                field: if k == "speed" { "speed" } else { "stride_length" },
                value: "0 (unset)".into(),
                allowed: format!(
                    "required: set {what} in (0, 10] in the request (the node has no default `{k}` parameter)"
                ),
            });
        }
    }
    let mut spec = patch.apply_to_table(base, "request").map_err(|e| match e {
        SpecError::Parse { message, .. } => RequestError::Spec(one_line(&message)),
        other => RequestError::Invalid(other),
    })?;
    spec.validate()?;
    apply_limits(params, &mut spec)?;
    Ok(spec)
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::super::fig4a_request as req;
    use super::*;

    #[test]
    fn layers_defaults_typed_fields_then_options() {
        let p = NodeParams {
            intervals: 100,
            options: "smoothing = 0.005\nb2 = 2".into(),
            ..NodeParams::default()
        };
        let mut r = req();
        r.structure = "s1 d s2 d".into();
        r.starts = 2;
        r.options = "b1 = 3\nintervals = 50".into();
        let s = build_spec(&p, &r).unwrap();
        assert_eq!(s.solver.intervals, 50); // options beat typed fields and defaults
        assert_eq!(s.solver.starts, 2);
        assert_eq!((s.cost.b1, s.cost.b2, s.cost.smoothing), (3.0, 2.0, 0.005));
        assert_eq!(s.structure, "s1 d s2 d".parse().unwrap());
        assert_eq!(s.constraints.max_leg_force, 3.0);
    }

    #[test]
    fn model_and_cost_strings_and_model_tables() {
        use gaitopt::cost::TermKind;
        use gaitopt::model::ModelKind;
        let p = NodeParams::default();
        let mut r = req();
        r.model = "kneed".into();
        r.cost = "0.9*work + 0.1*force-power".into();
        let s = build_spec(&p, &r).unwrap();
        assert_eq!(s.model.kind, ModelKind::Kneed);
        assert_eq!(
            s.cost.expr.terms,
            vec![(0.9, TermKind::Work), (0.1, TermKind::ForcePower)]
        );
        // a table model through `options` replaces the typed string
        r.options = "model = { kind = \"springy-telescoping\", stiffness = 12.0 }".into();
        let s = build_spec(&p, &r).unwrap();
        assert_eq!(s.model.kind, ModelKind::SpringyTelescoping);
        assert_eq!(s.model.stiffness, Some(12.0));
        r.options.clear();
        r.cost = "work + walking".into();
        let e = build_spec(&p, &r).unwrap_err().to_string();
        assert!(e.contains("walking"), "{e}");
    }

    #[test]
    fn bad_requests_name_the_field() {
        let p = NodeParams::default();
        let check = |r: OptimizeGaitRequest, needle: &str| {
            let e = build_spec(&p, &r).unwrap_err().to_string();
            assert!(e.contains(needle), "`{needle}` not in: {e}");
        };
        check(
            OptimizeGaitRequest {
                speed: f64::NAN,
                ..req()
            },
            "speed",
        );
        check(
            OptimizeGaitRequest {
                speed: -1.0,
                ..req()
            },
            "speed",
        );
        check(
            OptimizeGaitRequest {
                model: "wheel".into(),
                ..req()
            },
            "wheel",
        );
        check(
            OptimizeGaitRequest {
                options: "b1 = = 2".into(),
                ..req()
            },
            "options",
        );
        check(
            OptimizeGaitRequest {
                intervals: 5000,
                ..req()
            },
            "intervals",
        );
        check(
            OptimizeGaitRequest {
                options: "no_such_field = 1".into(),
                ..req()
            },
            "no_such_field",
        );
        check(
            OptimizeGaitRequest {
                speed: 0.0,
                ..req()
            },
            "speed",
        );
    }
}
