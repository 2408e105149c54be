//! Helpers shared by the integration tests (`mod common;` in each).

// Each test binary uses only some of them.
#![allow(dead_code)]

use std::ops::Deref;
use std::path::Path;

/// A fresh directory of one test under the system temp dir, with a unique
/// name (so another copy of the test can run beside it), removed with its
/// contents when dropped. Derefs to its [`Path`].
pub struct Scratch(tempfile::TempDir);

/// A new [`Scratch`] directory; `tag` (test file and case) starts its name,
/// for finding what a failed test left while it still runs.
pub fn scratch(tag: &str) -> Scratch {
    Scratch(
        tempfile::Builder::new()
            .prefix(&format!("gaitopt-{tag}-"))
            .tempdir()
            .expect("a temporary directory"),
    )
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        self.0.path()
    }
}

impl Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0.path()
    }
}

/// Linear interpolation of samples (ts, vs) at t (the right limit at a
/// repeated time, e.g. a phase boundary).
pub fn interp(ts: &[f64], vs: &[f64], t: f64) -> f64 {
    let j = ts.partition_point(|&q| q <= t).clamp(1, ts.len() - 1);
    let (a, b) = (ts[j - 1], ts[j]);
    if b > a {
        vs[j - 1] + (vs[j] - vs[j - 1]) * (t - a) / (b - a)
    } else {
        vs[j]
    }
}

/// Fig. 14's springy biped (k = 16, V = 1, D = 2.4, |Ḟ| ≤ 20, l ≥ 0.7) at
/// 60 intervals with the exact work cost: its spring-mass gaits of several
/// structures are all nearly work-free, a tie.
pub fn springy_k16_exact() -> gaitopt::spec::ProblemSpec {
    gaitopt::spec::ProblemSpec::from_toml_str(
        "model = { kind = \"springy-telescoping\", stiffness = 16.0 }\n\
         speed = 1.0\nstride_length = 2.4\nforce_rate_max = 20.0\n\
         min_leg_length = 0.7\nintervals = 60\n",
        "springy-k16",
    )
    .expect("valid spec")
}
