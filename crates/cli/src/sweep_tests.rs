//! Unit tests of `sweep.rs`: the shard environment.
use super::*;
use std::collections::HashMap;

fn env_of(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
    let m: HashMap<String, String> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    move |k: &str| m.get(k).cloned()
}

fn shard(i: usize, n: usize) -> Shard {
    Shard::new(i, n).unwrap()
}

#[test]
fn shard_defaults_from_slurm_and_kubernetes() {
    let none = env_of(&[]);
    assert_eq!(shard_from(None, &none).unwrap(), (Shard::WHOLE, None));
    let slurm = env_of(&[
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ]);
    assert_eq!(shard_from(None, &slurm).unwrap(), (shard(3, 4), None));
    // 1-based Slurm array --array=1-4
    let slurm1 = env_of(&[
        ("SLURM_ARRAY_TASK_ID", "4"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
    ]);
    assert_eq!(shard_from(None, &slurm1).unwrap().0, shard(3, 4));
    let k8s = env_of(&[("JOB_COMPLETION_INDEX", "2"), (SHARD_COUNT_ENV, "5")]);
    assert_eq!(shard_from(None, &k8s).unwrap(), (shard(2, 5), None));
    // both engines agreeing is fine
    let both = env_of(&[
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "5"),
        ("JOB_COMPLETION_INDEX", "2"),
        (SHARD_COUNT_ENV, "5"),
    ]);
    assert_eq!(shard_from(None, &both).unwrap().0, shard(2, 5));
}

#[test]
fn contradictory_or_half_set_shard_environment_is_never_silent() {
    let err = |pairs: &[(&str, &str)]| {
        let e = shard_from(None, &env_of(pairs)).unwrap_err();
        assert!(e.is_bad_input());
        e.to_string()
    };
    let e = err(&[("JOB_COMPLETION_INDEX", "1")]);
    assert!(e.contains("shard") && e.contains(SHARD_COUNT_ENV), "{e}");
    let e = err(&[(SHARD_COUNT_ENV, "4")]);
    assert!(e.contains("JOB_COMPLETION_INDEX"), "{e}");
    let e = err(&[("JOB_COMPLETION_INDEX", "4"), (SHARD_COUNT_ENV, "4")]);
    assert!(
        e.contains("JOB_COMPLETION_INDEX") && e.contains("below N"),
        "{e}"
    );
    let e = err(&[("JOB_COMPLETION_INDEX", "x"), (SHARD_COUNT_ENV, "4")]);
    assert!(e.contains("JOB_COMPLETION_INDEX"), "{e}");
    let e = err(&[("SLURM_ARRAY_TASK_ID", "1")]);
    assert!(e.contains("SLURM_ARRAY_TASK_COUNT"), "{e}");
    let e = err(&[
        ("SLURM_ARRAY_TASK_ID", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
        ("JOB_COMPLETION_INDEX", "2"),
        (SHARD_COUNT_ENV, "4"),
    ]);
    assert!(e.contains("1/4") && e.contains("2/4"), "{e}");
    // a flag wins over a contradicting environment, with a warning
    let env = env_of(&[("JOB_COMPLETION_INDEX", "2"), (SHARD_COUNT_ENV, "4")]);
    let (s, w) = shard_from(Some("1/4"), &env).unwrap();
    assert_eq!(s, shard(1, 4));
    let w = w.expect("a warning");
    assert!(
        w.contains("JOB_COMPLETION_INDEX") && w.contains("2/4"),
        "{w}"
    );
    // an agreeing flag says nothing; a bad flag is an error even so
    assert_eq!(shard_from(Some("2/4"), &env).unwrap().1, None);
    assert!(shard_from(Some("5/4"), &env).is_err());
    let (_, w) = shard_from(Some("0/2"), &env_of(&[("JOB_COMPLETION_INDEX", "0")])).unwrap();
    assert!(w.unwrap().contains(SHARD_COUNT_ENV));
}
