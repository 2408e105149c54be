//! Property-based fuzzing of problem-spec parsing and validation:
//! random TOML documents of spec fields (sane, extreme, mistyped and unknown
//! values) and raw TOML-like text. Properties: nothing panics; every
//! validation error is `SpecError::Invalid` naming a spec field; every parse
//! error names a key; a valid spec survives a TOML round trip and every
//! derived quantity is computable.
//!
//! Failing cases found by proptest are kept in `tests/fuzz_spec.proptest-regressions`
//! (proptest re-runs them first) and as named regression tests at the end.

use gaitopt::spec::{ProblemSpec, SpecError, FIELD_NAMES, MAX_SPEC_BYTES};
use proptest::prelude::*;
use toml::Value;

fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0f64..12.0,
        2 => 0.0f64..1.0,
        1 => prop::sample::select(vec![
            0.0, -0.0, 1e-300, -1e-300, 1e-9, 1e3, 1e5, 1e6, 1e308, -1e308,
            f64::MAX, f64::MIN_POSITIVE, f64::INFINITY, f64::NEG_INFINITY, f64::NAN,
        ]),
        1 => any::<f64>(),
    ]
}

fn int() -> impl Strategy<Value = i64> {
    prop_oneof![
        4 => 0i64..300,
        1 => 1990i64..2010,
        1 => prop::sample::select(vec![-1, 0, 1, 2, 3, 4, 256, 257, 2000, 2001, i64::MAX, i64::MIN]),
    ]
}

fn structure() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(vec![
            "s1 f s2 f", "s1 d s2 d", "f s1 d s2", "s1 d s1 f", "s2 d s1 f", "s2 d s2 f",
            "auto", "AUTO", "s1 d s2 f", "s1 s2", "d", "s1 d", "f", "", "s1 q",
        ]).prop_map(String::from),
        1 => prop::collection::vec(prop::sample::select(vec!["s1", "s2", "d", "f", "x", ","]), 0..6)
            .prop_map(|v| v.join(" ")),
    ]
}

fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "telescoping",
            "kneed",
            "springy-telescoping",
            "springy-kneed",
            "wheel",
            "work",
            "generalized",
            "minetti-alexander",
            "force-power",
            "0.9*work + 0.1*force-power",
            "1e308*work",
            "-1*work",
            "0*work",
            "work +",
            "nan*work",
            "v^2",
            "(v-0.5)^2",
            "0.1 + v^2",
            "v^9",
            "1e400*v",
            "linear",
            "",
        ])
        .prop_map(String::from),
        "[ -~]{0,24}",
    ]
}

/// A value of any TOML type, biased to the field's own type.
fn value_for(field: &'static str) -> BoxedStrategy<Value> {
    let own: BoxedStrategy<Value> = match field {
        "model" => prop_oneof![
            text().prop_map(Value::String),
            (
                text(),
                prop::option::of(float()),
                prop::option::of(float()),
                prop::option::of("[a-z_]{1,20}"),
            )
                .prop_map(|(k, st, e, extra)| {
                    let mut t = toml::Table::new();
                    t.insert("kind".into(), Value::String(k));
                    if let Some(st) = st {
                        t.insert("stiffness".into(), Value::Float(st));
                    }
                    if let Some(e) = e {
                        t.insert("knee_regularization".into(), Value::Float(e));
                    }
                    if let Some(x) = extra {
                        t.insert(x, Value::Integer(1));
                    }
                    Value::Table(t)
                }),
        ]
        .boxed(),
        "cost" | "force_velocity" => text().prop_map(Value::String).boxed(),
        // a number, or "free" (a decision variable), or a wrong string
        "stride_length" => prop_oneof![
            3 => Just(Value::String("free".into())),
            1 => text().prop_map(Value::String),
            2 => float().prop_map(Value::Float),
        ]
        .boxed(),
        "g" => prop_oneof![
            text().prop_map(Value::String),
            prop::collection::vec(float().prop_map(Value::Float), 0..12).prop_map(Value::Array),
        ]
        .boxed(),
        "structure" => structure().prop_map(Value::String).boxed(),
        "auto_structures" => prop_oneof![
            prop::collection::vec(structure().prop_map(Value::String), 0..9).prop_map(Value::Array),
            // many repeats of the primary structures (the 156 kB request of the issue)
            (1usize..400).prop_map(|n| Value::Array(
                (0..n * 6)
                    .map(|i| Value::String(
                        [
                            "s1 f s2 f",
                            "s1 d s2 d",
                            "f s1 d s2",
                            "s1 d s1 f",
                            "s2 d s1 f",
                            "s2 d s2 f"
                        ][i % 6]
                            .into()
                    ))
                    .collect()
            )),
        ]
        .boxed(),
        "intervals" | "double_intervals" | "starts" | "seed" | "max_iterations" => {
            int().prop_map(Value::Integer).boxed()
        }
        "symmetric" => any::<bool>().prop_map(Value::Boolean).boxed(),
        "meta" => ("[ -~]{0,12}", "[ -~]{0,12}")
            .prop_map(|(n, f)| {
                let mut t = toml::Table::new();
                t.insert("name".into(), Value::String(n));
                t.insert("figure".into(), Value::String(f));
                Value::Table(t)
            })
            .boxed(),
        _ => float().prop_map(Value::Float).boxed(),
    };
    prop_oneof![
        12 => own,
        1 => float().prop_map(Value::Float),
        1 => int().prop_map(Value::Integer),
        1 => text().prop_map(Value::String),
        1 => any::<bool>().prop_map(Value::Boolean),
        1 => Just(Value::Array(vec![])),
    ]
    .boxed()
}

const SPEC_KEYS: [&str; 35] = [
    "meta",
    "model",
    "cost",
    "speed",
    "stride_length",
    "stride_length_min",
    "stride_length_max",
    "max_leg_force",
    "max_leg_length",
    "structure",
    "auto_structures",
    "intervals",
    "double_intervals",
    "starts",
    "seed",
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
    "F_max",
];

/// A spec document: speed and stride length (usually), a few other fields,
/// sometimes an unknown key.
fn document() -> impl Strategy<Value = toml::Table> {
    let fields = prop::sample::subsequence(SPEC_KEYS.to_vec(), 0..8).prop_flat_map(|keys| {
        keys.into_iter()
            .map(|k| value_for(k).prop_map(move |v| (k, v)))
            .collect::<Vec<_>>()
    });
    (
        prop::option::weighted(0.9, 0.05f64..3.0),
        prop::option::weighted(0.9, 0.05f64..4.0),
        fields,
        prop::option::weighted(0.05, "[a-z_]{1,12}"),
    )
        .prop_map(|(v, d, fields, unknown)| {
            let mut t = toml::Table::new();
            if let Some(v) = v {
                t.insert("speed".into(), Value::Float(v));
            }
            if let Some(d) = d {
                t.insert("stride_length".into(), Value::Float(d));
            }
            for (k, v) in fields {
                t.insert(k.into(), v);
            }
            if let Some(u) = unknown {
                t.insert(u, Value::Integer(1));
            }
            t
        })
}

/// The properties every spec text must have; returns the validated spec.
fn check(text: &str, keys: Option<&[String]>) -> Option<ProblemSpec> {
    match ProblemSpec::from_toml_str(text, "fuzz") {
        Err(SpecError::Parse { message, .. }) => {
            assert!(!message.is_empty());
            assert!(
                message.len() < 8000,
                "an error echoes its input whole: {} bytes",
                message.len()
            );
            assert!(!message.contains("untagged"), "{message}\n{text}");
            // a document of spec keys (as opposed to a syntax error): the
            // message names the key, or quotes the line that holds it
            if let Some(keys) = keys {
                assert!(
                    keys.iter().any(|k| message.contains(k.as_str()))
                        || FIELD_NAMES.iter().any(|f| message.contains(f)),
                    "a parse error names no key: {message}\n{text}"
                );
            }
            None
        }
        Err(e) => panic!("unexpected error kind {e}"),
        Ok(spec) => {
            assert!(
                spec.auto_structures.len() <= 6,
                "auto_structures not capped"
            );
            match spec.validate() {
                Err(SpecError::Invalid { field, .. }) => {
                    assert!(FIELD_NAMES.contains(&field), "unknown field name `{field}`");
                    let shown = spec.validate().unwrap_err().to_string();
                    assert!(shown.contains(&format!("`{field}`")), "{shown}");
                    assert!(shown.len() < 2000, "{shown}");
                    None
                }
                Err(e) => panic!("validation gave a non-field error: {e}"),
                Ok(()) => Some(spec),
            }
        }
    }
}

/// What must hold of a valid spec.
fn check_valid(spec: &ProblemSpec) {
    let structures = spec.structures();
    assert!(
        !structures.is_empty() && structures.len() <= 6,
        "{structures:?}"
    );
    if spec.constraints.symmetric {
        assert!(structures.iter().all(|s| s.half_stride_swap().is_some()));
    }
    assert!(spec.period().is_finite() && spec.period() > 4.0 * spec.constraints.min_stance_time);
    let _ = spec.cost_model();
    let _ = spec.force_velocity_bounds();
    let _ = spec.effective_force_rate_max();
    let _ = spec.double_stance_intervals();
    for w in spec.warnings(&["beta", "g", "f0"]) {
        assert!(
            FIELD_NAMES.iter().any(|f| w.contains(&format!("`{f}`"))),
            "{w}"
        );
    }
    // a TOML round trip gives a valid spec again (float printing is exact)
    let text = toml::to_string(spec).expect("a valid spec serialises");
    let again = ProblemSpec::from_toml_str(&text, "round trip").expect("re-parses");
    again.validate().expect("still valid");
    assert!(again.same_problem(spec), "{text}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: Some(Box::new(
        proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"))),
        // deterministic unless PROPTEST_RNG_SEED asks for another seed
        rng_seed: match ProptestConfig::default().rng_seed {
            proptest::test_runner::RngSeed::Random => proptest::test_runner::RngSeed::Fixed(0x6a17_0b7e),
            chosen => chosen,
        },
        ..ProptestConfig::default() })]

    #[test]
    fn spec_documents_never_panic_and_errors_name_a_field(doc in document()) {
        let keys: Vec<String> = doc.keys().cloned().collect();
        let text = toml::to_string(&doc).unwrap();
        if let Some(spec) = check(&text, Some(&keys)) {
            check_valid(&spec);
        }
    }

    #[test]
    fn toml_like_text_never_panics(text in "([a-z_]{1,14} = ([-+]?[0-9.e]{1,8}|inf|nan|\"[ -~]{0,10}\"|\\[[ -~]{0,16}\\]|\\{[ -~]{0,20}\\}|true)\n){0,6}") {
        let _ = check(&text, None);
    }

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        let _ = ProblemSpec::from_toml_str(&text, "fuzz");
    }
}

#[test]
fn regression_deeply_nested_and_huge_values_are_errors_with_short_messages() {
    for text in [
        format!(
            "speed = 1\nstride_length = 2\nauto_structures = {}{}",
            "[".repeat(100_000),
            "]".repeat(100_000)
        ),
        format!(
            "speed = 1\nstride_length = 2\nmodel = {}1{}",
            "{a=".repeat(50_000),
            "}".repeat(50_000)
        ),
        format!(
            "speed = 1\nstride_length = 2\nmeta = {{ name = \"{}\" }}\nwheel = 1",
            "x".repeat(900_000)
        ),
    ] {
        match ProblemSpec::from_toml_str(&text, "deep") {
            Err(SpecError::Parse { message, .. }) => {
                assert!(message.len() < 8000, "{}", message.len())
            }
            other => panic!("{other:?}"),
        }
    }
    let big = "#".repeat(MAX_SPEC_BYTES + 1);
    assert!(matches!(
        ProblemSpec::from_toml_str(&big, "big"),
        Err(SpecError::TooLarge { .. })
    ));
}

#[test]
fn regression_six_structures_2000_times_are_six_jobs() {
    let list: Vec<String> = (0..2000)
        .flat_map(|_| {
            [
                "s1 f s2 f",
                "s1 d s2 d",
                "f s1 d s2",
                "s1 d s1 f",
                "s2 d s1 f",
                "s2 d s2 f",
            ]
        })
        .map(|s| format!("\"{s}\""))
        .collect();
    let text = format!(
        "speed = 1\nstride_length = 2\nauto_structures = [{}]\n",
        list.join(", ")
    );
    assert!(text.len() > 100_000);
    let spec = ProblemSpec::from_toml_str(&text, "many").unwrap();
    spec.validate().unwrap();
    assert_eq!(spec.auto_structures.len(), 6);
    assert_eq!(spec.structures().len(), 6);
    // as the ROS node builds it: a toml::Table converted with try_into
    let table: toml::Table = text.parse().unwrap();
    let spec: ProblemSpec = Value::Table(table).try_into().unwrap();
    assert_eq!(spec.structures().len(), 6);
    // a library user's Vec of duplicates: structures() de-duplicates
    let mut s = ProblemSpec::new(1.0, 2.0);
    s.auto_structures = (0..3000)
        .map(|_| gaitopt::gait::structure::Structure::running())
        .collect();
    s.validate().unwrap();
    assert_eq!(s.structures().len(), 1);
}

/// Found by proptest: a polynomial g whose text form (`… + -1e-300*v^2`,
/// written with every decimal digit) did not read back: a spec written by
/// gaitopt (e.g. the `spec` of gait.json) must read back as the same spec.
#[test]
fn regression_g_with_negative_or_tiny_coefficients_round_trips() {
    for g in [
        "[-0.1701216057746623, 0.0]",
        "[0.75, 0.017, -1e-300]",
        "[1, -2, 3]",
    ] {
        let text = format!("speed = 0.05\nstride_length = 0.05\ncost = \"generalized\"\ng = {g}\n");
        let spec = check(&text, None).expect("valid");
        check_valid(&spec);
    }
}

/// Found by proptest: a syntax error names no key (there is none); it must
/// still be a parse error, not a panic.
#[test]
fn regression_syntax_errors_are_parse_errors() {
    let e = ProblemSpec::from_toml_str("_ = {:}\n_ = .\n", "x").unwrap_err();
    assert!(matches!(e, SpecError::Parse { .. }), "{e}");
}
