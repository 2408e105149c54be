//! Which shard of a sweep this process runs: `--shard I/N`, or the array
//! engine's environment (Slurm, Kubernetes Indexed Jobs).

use gaitopt_sweep::order::Shard;
use gaitopt_sweep::SweepError;

use super::gerr;

/// Environment variable giving the shard count of a Kubernetes Indexed Job
/// (set it to the Job's `completions`); the index is Kubernetes'
/// `JOB_COMPLETION_INDEX`.
pub const SHARD_COUNT_ENV: &str = "GAITOPT_SHARD_COUNT";

/// The shard an array engine's environment asks for: Slurm's
/// `SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT` (minus
/// `SLURM_ARRAY_TASK_MIN`, for 1-based arrays), or Kubernetes'
/// `JOB_COMPLETION_INDEX` with [`SHARD_COUNT_ENV`]. `None` when neither is
/// set; an error when one is half set or the two disagree.
fn shard_from_env(
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<Option<(Shard, String)>, SweepError> {
    let slurm = match (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT")) {
        (None, None) => None,
        (Some(i), Some(n)) => {
            let min = env("SLURM_ARRAY_TASK_MIN")
                .and_then(|m| m.trim().parse::<usize>().ok())
                .unwrap_or(0);
            let i: usize = i.trim().parse().map_err(|_| {
                gerr(
                    "shard",
                    format!("SLURM_ARRAY_TASK_ID = `{i}` is not an integer"),
                )
            })?;
            let sh = Shard::parse(&format!("{}/{}", i.saturating_sub(min), n.trim()))
                .map_err(|e| gerr("shard", format!("from SLURM_ARRAY_TASK_ID/COUNT: {e}")))?;
            Some((sh, "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT".to_string()))
        }
        _ => {
            return Err(gerr(
                "shard",
                "SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT must be set together",
            ))
        }
    };
    let k8s = match (env("JOB_COMPLETION_INDEX"), env(SHARD_COUNT_ENV)) {
        (None, None) => None,
        (Some(i), Some(n)) => {
            let sh = Shard::parse(&format!("{}/{}", i.trim(), n.trim())).map_err(|e| {
                gerr(
                    "shard",
                    format!("from JOB_COMPLETION_INDEX/{SHARD_COUNT_ENV}: {e}"),
                )
            })?;
            Some((sh, format!("JOB_COMPLETION_INDEX/{SHARD_COUNT_ENV}")))
        }
        (Some(_), None) => {
            return Err(gerr(
                "shard",
                format!(
                    "JOB_COMPLETION_INDEX is set but {SHARD_COUNT_ENV} is not: set it to the Indexed Job's completions"
                ),
            ))
        }
        (None, Some(_)) => {
            return Err(gerr(
                "shard",
                format!("{SHARD_COUNT_ENV} is set but JOB_COMPLETION_INDEX is not"),
            ))
        }
    };
    match (slurm, k8s) {
        (Some((a, wa)), Some((b, wb))) if a != b => Err(gerr(
            "shard",
            format!(
                "{wa} say {}/{} but {wb} say {}/{}",
                a.index, a.count, b.index, b.count
            ),
        )),
        (Some(s), _) | (None, Some(s)) => Ok(Some(s)),
        (None, None) => Ok(None),
    }
}

/// The shard of this process: `--shard`, else the environment's (see
/// [`shard_from_env`]), else the whole sweep. A flag that contradicts the
/// environment wins, with a warning (returned) naming both.
pub(super) fn shard_from(
    flag: Option<&str>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(Shard, Option<String>), SweepError> {
    let from_env = shard_from_env(env);
    let Some(s) = flag else {
        return Ok((from_env?.map_or(Shard::WHOLE, |(s, _)| s), None));
    };
    let sh = Shard::parse(s)?;
    let warning = match from_env {
        Ok(Some((e, what))) if e != sh => Some(format!(
            "--shard {}/{} overrides {what} ({}/{})",
            sh.index, sh.count, e.index, e.count
        )),
        Err(e) => Some(format!(
            "--shard {}/{} given; ignoring the environment: {e}",
            sh.index, sh.count
        )),
        _ => None,
    };
    Ok((sh, warning))
}

#[cfg(test)]
mod tests {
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
}
