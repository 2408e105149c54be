//! Property-based fuzzing of request decoding and validation: whatever
//! the request, `build_spec` returns (no panic), an error names a field
//! (in backticks), and an accepted spec is within the node's limits. Only
//! the public API of `gaitopt_ros::request` is used.

use gaitopt_ros::msgs::{OptimizeGaitRequest, OptimizeGaitResponse};
use gaitopt_ros::params::NodeParams;
use gaitopt_ros::request::{build_spec, MAX_MESSAGE_BYTES};
use proptest::prelude::*;

/// A request of the paper's fig. 4a point, everything else unset.
fn req() -> OptimizeGaitRequest {
    OptimizeGaitRequest {
        speed: 0.39,
        stride_length: 1.36,
        ..Default::default()
    }
}

/// Names an error may cite: request fields, spec fields (and their
/// TOML aliases), `request` and the job count.
const FIELDS: &[&str] = &[
    "model",
    "cost",
    "speed",
    "stride_length",
    "max_leg_force",
    "structure",
    "intervals",
    "starts",
    "seed",
    "options",
    "request",
    "structures × starts",
    "max_leg_length",
    "auto_structures",
    "double_intervals",
    "smoothing",
    "b1",
    "b2",
    "beta",
    "g",
    "g_constant",
    "f0",
    "vmax",
    "curvature",
    "force_velocity",
    "max_knee_moment",
    "min_leg_length",
    "force_rate_max",
    "force_accel_max",
    "force_regularization",
    "symmetric",
    "min_stance_time",
    "max_iterations",
    "time_limit_s",
    "meta",
    "stiffness",
    "kind",
    "F_max",
    "fmax",
    "l_max",
    "lmax",
    "epsilon",
];

fn names_a_field(msg: &str) -> bool {
    // "`name`" for one of FIELDS, or serde's "unknown field `x`" /
    // "missing field `x`", which name the offending key itself
    FIELDS.iter().any(|f| msg.contains(&format!("`{f}`")))
        || msg.contains("unknown field `")
        || msg.contains("missing field `")
}

fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MIN_POSITIVE / 2.0),
        Just(1e300),
        Just(-0.0),
        0.01f64..12.0,
        any::<f64>(),
    ]
}

fn word() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just("telescoping".to_string()),
        Just("kneed".to_string()),
        Just("springy-kneed".to_string()),
        Just("work".to_string()),
        Just("0.9*work + 0.1*force-power".to_string()),
        Just("1e400*work".to_string()),
        Just("auto".to_string()),
        Just("s1 d s2 d".to_string()),
        Just("s2 d s2 f".to_string()),
        Just("s1 s1 s1".to_string()),
        "[a-z0-9 .*+-]{0,24}",
        "\\PC{0,12}",
        (1usize..400).prop_map(|n| "q".repeat(n)),
    ]
}

fn toml_value() -> impl Strategy<Value = String> {
    prop_oneof![
        float().prop_map(|f| format!("{f:?}").replace("NaN", "nan")),
        any::<i64>().prop_map(|i| i.to_string()),
        Just("true".to_string()),
        Just("\"auto\"".to_string()),
        Just("\"s1 f s2 f\"".to_string()),
        word().prop_map(|w| format!("{w:?}")),
        Just("[]".to_string()),
        Just("[\"s1 d s2 d\", \"s1 d s2 d\", \"f s1 d s2\"]".to_string()),
        Just("{ kind = \"springy-telescoping\", stiffness = 16 }".to_string()),
        Just("{ kind = \"kneed\", stifness = 1 }".to_string()),
        Just("{ name = \"x\" }".to_string()),
        Just("[1, \"a\"]".to_string()),
    ]
}

fn options() -> impl Strategy<Value = String> {
    let key = prop_oneof![
        proptest::sample::select(FIELDS).prop_map(str::to_string),
        "[a-z_]{1,10}",
    ];
    prop_oneof![
        3 => proptest::collection::vec((key, toml_value()), 0..5).prop_map(|kv| {
            kv.into_iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join("\n")
        }),
        1 => "\\PC{0,40}",
        1 => "[=\\[\\]{}\"a-z0-9 \n]{0,40}",
    ]
}

fn request() -> impl Strategy<Value = OptimizeGaitRequest> {
    (
        (word(), word(), word()),
        (float(), float(), float()),
        (
            prop_oneof![Just(0u32), 1u32..3000, any::<u32>()],
            prop_oneof![Just(0u32), 1u32..300, any::<u32>()],
            prop_oneof![Just(0u64), any::<u64>()],
        ),
        options(),
    )
        .prop_map(
            |(
                (model, cost, structure),
                (speed, stride_length, max_leg_force),
                (intervals, starts, seed),
                options,
            )| {
                OptimizeGaitRequest {
                    model,
                    cost,
                    speed,
                    stride_length,
                    max_leg_force,
                    structure,
                    intervals,
                    starts,
                    seed,
                    options,
                }
            },
        )
}

fn check_one(p: &NodeParams, r: &OptimizeGaitRequest) -> Result<(), TestCaseError> {
    match build_spec(p, r) {
        Ok(s) => {
            prop_assert!(s.solver.intervals <= p.max_intervals as usize);
            prop_assert!(s.double_stance_intervals() <= p.max_intervals as usize);
            prop_assert!(s.solver.starts <= p.max_starts as usize);
            prop_assert!(s.structures().len() * s.solver.starts <= p.max_jobs as usize);
            prop_assert!(s.validate().is_ok());
        }
        Err(e) => {
            let m = e.to_string();
            prop_assert!(names_a_field(&m), "error names no field: {m}");
            let cut = OptimizeGaitResponse::failure("x", m).message;
            prop_assert!(cut.len() <= MAX_MESSAGE_BYTES + 40);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 4000,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("regressions"),
        )),
        // deterministic unless PROPTEST_RNG_SEED asks for another seed
        rng_seed: match ProptestConfig::default().rng_seed {
            proptest::test_runner::RngSeed::Random => {
                proptest::test_runner::RngSeed::Fixed(0x6a17_0b7e)
            }
            chosen => chosen,
        },
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_request_is_answered_with_a_named_field(r in request()) {
        check_one(&NodeParams::default(), &r)?;
    }

    #[test]
    fn speeds_and_strides_near_valid_requests(
        speed in float(), stride in float(), options in options(),
        limit in 4u32..2000, jobs in 1u32..64,
    ) {
        let p = NodeParams { max_intervals: limit, max_jobs: jobs, ..NodeParams::default() };
        let r = OptimizeGaitRequest {
            speed, stride_length: stride, options, ..Default::default()
        };
        check_one(&p, &r)?;
    }
}

/// Failures found by the fuzzer, kept as regression cases.
#[test]
fn regressions() {
    let p = NodeParams::default();
    for r in [
        OptimizeGaitRequest {
            options: "auto_structures = []".into(),
            ..req()
        },
        OptimizeGaitRequest {
            speed: f64::MIN_POSITIVE / 2.0,
            ..req()
        },
    ] {
        check_one(&p, &r).unwrap();
    }
}
