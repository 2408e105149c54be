//! Tests of the spec as a whole: defaults, presets, round trips.

use super::*;
use std::path::Path;

#[test]
fn a_speed_whose_period_overflows_is_named() {
    // D/V = 3.1/1e-308 is +inf: found by the spec fuzzer
    let s = ProblemSpec::new(1.059056028895825e-308, 3.131815874641468);
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("`speed`") && e.contains("period"), "{e}");
    // the bound itself is allowed, a free stride is bounded by its longest D
    ProblemSpec::new(1e-3, 1.0).validate().unwrap();
    let mut free = ProblemSpec::new(1e-3, 1.0);
    free.stride = Stride::free(None, None);
    let e = free.validate().unwrap_err().to_string();
    assert!(e.contains("stride_length_max"), "{e}");
}

#[test]
fn defaults_validate_and_bad_fields_are_named() {
    ProblemSpec::default_case().validate().unwrap();
    let mut s = ProblemSpec::new(-1.0, 1.0);
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("speed") && e.contains("(0, 10]"), "{e}");
    s.speed = 0.5;
    s.stride = Stride::Fixed(f64::NAN);
    assert!(s
        .validate()
        .unwrap_err()
        .to_string()
        .contains("stride_length"));
    s.stride = Stride::Fixed(1.0);
    s.constraints.max_leg_force = 0.0;
    assert!(s
        .validate()
        .unwrap_err()
        .to_string()
        .contains("max_leg_force"));
    s.constraints.max_leg_force = 3.0;
    s.solver.intervals = MAX_INTERVALS + 1;
    assert!(s.validate().unwrap_err().to_string().contains("intervals"));
}

#[test]
fn toml_round_trip_and_unknown_model_is_a_clear_error() {
    let s = ProblemSpec::default_case();
    let text = toml::to_string(&s).unwrap();
    assert_eq!(ProblemSpec::from_toml_str(&text, "x").unwrap(), s);
    let e = ProblemSpec::from_toml_str("model = \"wheel\"\nspeed = 1\nstride_length = 2", "x")
        .unwrap_err()
        .to_string();
    assert!(e.contains("wheel") && e.contains("springy-kneed"), "{e}");
    let e = ProblemSpec::from_toml_str("speed = 1\nstride_length = 2\nstructure = \"s1 q\"", "x")
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown phase"), "{e}");
}

#[test]
fn every_preset_is_valid_and_warns_of_nothing() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/cases");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let s = ProblemSpec::from_toml_file(&p).unwrap();
            s.validate()
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert!(
                s.warnings(&[]).is_empty(),
                "{}: {:?}",
                p.display(),
                s.warnings(&[])
            );
            n += 1;
        }
    }
    assert!(n >= 20);
}

#[test]
fn symmetric_applies_to_running_and_walking_only() {
    for st in Structure::all_primary() {
        let mut s = ProblemSpec::new(1.0, 2.0);
        s.constraints.symmetric = true;
        s.structure = StructureChoice::Fixed(st.clone());
        let r = s.validate();
        if st.half_stride_swap().is_some() {
            r.unwrap();
        } else {
            assert!(
                matches!(
                    r,
                    Err(SpecError::Invalid {
                        field: "symmetric",
                        ..
                    })
                ),
                "{st}"
            );
        }
    }
    let mut s = ProblemSpec::new(1.0, 2.0);
    s.constraints.symmetric = true;
    s.auto_structures = vec![Structure::skipping()];
    assert!(matches!(
        s.validate(),
        Err(SpecError::Invalid {
            field: "symmetric",
            ..
        })
    ));
    s.auto_structures = Structure::default_search_set();
    s.validate().unwrap();
    assert_eq!(s.structures(), [Structure::running(), Structure::walking()]);
    assert!(s
        .warnings(&[])
        .iter()
        .any(|w| w.contains("skips f s1 d s2")));
}

#[test]
fn free_stride_reads_and_round_trips() {
    let text = "speed = 1\nstride_length = \"free\"\nstride_length_min = 0.5\n";
    let s = ProblemSpec::from_toml_str(text, "x").unwrap();
    assert!(s.stride.is_free());
    s.validate().unwrap();
    // initial D: 2.5 V^0.6 = 2.5 at V = 1, inside [0.5, 4]
    assert_eq!(s.stride_length(), 2.5);
    assert_eq!(s.stride.bounds(), Some((0.5, DEFAULT_STRIDE_LENGTH_MAX)));
    let t = toml::to_string(&s).unwrap();
    assert!(t.contains("stride_length = \"free\""), "{t}");
    assert_eq!(ProblemSpec::from_toml_str(&t, "x").unwrap(), s);
    let j = serde_json::to_value(&s).unwrap();
    assert_eq!(j["stride_length"], "free");
    assert_eq!(serde_json::from_value::<ProblemSpec>(j).unwrap(), s);
    // a NaN read from input is an invalid number, never "free"
    let n = ProblemSpec::from_toml_str("speed = 1\nstride_length = nan\n", "x").unwrap();
    assert!(!n.stride.is_free());
    assert!(n
        .validate()
        .unwrap_err()
        .to_string()
        .contains("stride_length"));
}

#[test]
fn solver_settings_keep_the_problem_other_fields_change_it() {
    let a = ProblemSpec::default_case();
    let mut b = a.clone();
    b.solver.intervals = 20;
    b.solver.starts = 1;
    b.solver.seed = 7;
    b.solver.time_limit_s = Some(3.0);
    assert!(a.same_problem(&b));
    b.cost.beta = 3.0;
    assert!(!a.same_problem(&b));
}

#[test]
fn overflowing_weights_and_coefficients_are_named() {
    let mut s = ProblemSpec::new(1.0, 2.0);
    s.cost.expr = "1e308*work".parse().unwrap();
    assert!(matches!(
        s.validate(),
        Err(SpecError::Invalid { field: "cost", .. })
    ));
    s.cost.expr = "generalized".parse().unwrap();
    s.cost.g = crate::cost::GFunction::Polynomial(vec![0.0, 1e300]);
    assert!(matches!(
        s.validate(),
        Err(SpecError::Invalid { field: "g", .. })
    ));
}

#[test]
fn field_names_are_the_written_fields_and_the_model_keys() {
    for f in wire::FlatSpec::FIELDS {
        assert!(FIELD_NAMES.contains(f), "{f}");
    }
    // a fully written spec has no key outside the list
    let mut s = ProblemSpec::default_case();
    s.muscle.f0 = Some(3.0);
    s.muscle.vmax = Some(2.0);
    s.stride = Stride::free(None, None);
    for k in s.to_table().keys() {
        assert!(FIELD_NAMES.contains(&k.as_str()), "{k}");
    }
}

#[test]
fn a_spec_round_trips_through_its_table() {
    let mut s = ProblemSpec::default_case();
    s.model.kind = crate::model::ModelKind::SpringyKneed;
    s.model.stiffness = Some(10.0);
    s.stride = Stride::free(Some(0.4), None);
    s.solver.double_intervals = Some(7);
    let back: ProblemSpec = toml::Value::Table(s.to_table()).try_into().unwrap();
    assert_eq!(back, s);
}

#[test]
fn swing_cost_parameters_are_checked_and_named() {
    use crate::cost::swing::SwingKind;
    let table = |extra: &str| -> Result<ProblemSpec, SpecError> {
        let s: ProblemSpec = toml::from_str(&format!("speed = 0.4\nstride_length = 1.3\n{extra}"))
            .map_err(|e| SpecError::Parse {
                path: "test".into(),
                message: e.to_string(),
            })?;
        s.validate().map(|_| s)
    };
    for (extra, field) in [
        (
            "swing_cost = \"bang-coast-bang\"\nswing_foot_mass = -0.1",
            "swing_foot_mass",
        ),
        (
            "swing_cost = \"bang-coast-bang\"\nswing_foot_mass = nan",
            "swing_foot_mass",
        ),
        (
            "swing_cost = \"power-law\"\nswing_coefficient = inf",
            "swing_coefficient",
        ),
        ("swing_cost = \"power-law\"", "swing_coefficient"),
        (
            "swing_cost = \"power-law\"\nswing_coefficient = 1\nswing_exponent = 0",
            "swing_exponent",
        ),
        ("swing_cost = \"wobble\"", "swing_cost"),
    ] {
        let e = table(extra).unwrap_err().to_string();
        assert!(e.contains(field), "{extra}: {e}");
    }
    // a swing cost with a fixed stride is a valid problem (it changes the
    // duty factor); it round-trips through the written form
    let s = table("swing_cost = \"bang-coast-bang\"\nswing_foot_mass = 0.1").unwrap();
    assert_eq!(s.cost.swing.kind, SwingKind::BangCoastBang);
    assert!(s.warnings(&[]).is_empty(), "{:?}", s.warnings(&[]));
    let back: ProblemSpec = toml::from_str(&toml::to_string(&s).unwrap()).unwrap();
    assert_eq!(back, s);
    // the power law is a constant at a fixed stride: valid, with a warning
    let p = table("swing_cost = \"power-law\"\nswing_coefficient = 0.2").unwrap();
    assert!(p.warnings(&[]).iter().any(|w| w.contains("swing_cost")));
    // a parameter of the other form has no effect: a warning names it
    let q = table("swing_foot_mass = 0.2").unwrap();
    assert!(q
        .warnings(&[])
        .iter()
        .any(|w| w.contains("swing_foot_mass")));
    // without a swing cost nothing new is written
    let plain = toml::to_string(&ProblemSpec::default_case()).unwrap();
    assert!(!plain.contains("swing"), "{plain}");
}
