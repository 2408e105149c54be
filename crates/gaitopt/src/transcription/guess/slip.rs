//! The spring-mass (SLIP) running orbit: a point mass (m = 1, g = 1) on a
//! massless linear spring leg of rest length L and stiffness k, whose
//! actuator holds its length, so that the leg force is F = k (L − l) in
//! stance and the muscle does no work (v_m = l̇ + Ḟ/k = 0, physics notes:
//! springy telescoping). It is the work-free gait that §9 / fig. 14 find as
//! the optimum of a springy biped's work cost, and the start of a springy
//! search.
//!
//! The orbit is symmetric: each stance is time-reversal symmetric about its
//! mid-stance, where the leg is vertical and the body at its lowest, and the
//! two steps of a stride are mirror images. Starting at mid-stance (x = 0,
//! y = y₀, ẋ = u, ẏ = 0) the stance is integrated to lift-off (l = L); the
//! flight is ballistic and by symmetry lands at lift-off height. Two
//! equations fix the orbit: the step takes T/2 and covers D/2.
//!
//! The spring-mass gaits form a family (any L, §9); the smoothed work cost
//! of a work-free gait is its ε-floor (b₁ + b₂) ε/2 per unit stance time,
//! so the cheapest member has the shortest stance, hence the largest peak
//! force. The orbit is chosen with its peak force (at mid-stance, k (L −
//! y₀)) at a given target, usually just below F_max, or with its lowest leg
//! length at a given floor when the target would go below `min_leg_length`.

/// RK4 steps per unit time of the stance integration (the stance natural
/// period 2π/√k is ≥ 0.05 for k ≤ 16 000, so even stiff legs get ≥ 100
/// steps per period; RK4's error at h = 5e-4, k = 16 is ~1e-12 per step).
const STEPS_PER_TIME: f64 = 2000.0;

/// Newton's tolerance on the step time and step length residuals (units of
/// √(l/g) and l): far below the transcription's resolution (T/240).
const TOLERANCE: f64 = 1e-10;

/// Why no spring-mass orbit was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SlipError {
    /// Newton's method did not meet [`TOLERANCE`] (no orbit near the start,
    /// e.g. a step too short for a flight at this peak force).
    #[error("no spring-mass running orbit: residual {residual:e} after Newton")]
    NoOrbit {
        /// max |residual| reached.
        residual: f64,
    },
    /// The orbit found violates a bound of the problem.
    #[error("spring-mass orbit violates `{bound}`")]
    Bound {
        /// The bound's name.
        bound: &'static str,
    },
}

/// What the orbit must achieve and respect (dimensionless: m = g = l = 1).
#[derive(Debug, Clone, Copy)]
pub struct SlipTarget {
    /// Spring stiffness k (force per unit length).
    pub stiffness: f64,
    /// Mean horizontal speed V.
    pub speed: f64,
    /// Stride length D (two steps).
    pub stride_length: f64,
    /// Peak leg force wanted, k (L − y₀).
    pub peak_force: f64,
    /// Leg length bound: L ≤ this.
    pub max_leg_length: f64,
    /// Lowest leg length allowed (y₀ ≥ this), if bounded.
    pub min_leg_length: Option<f64>,
}

/// A symmetric spring-mass running orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct SlipOrbit {
    /// Stiffness k.
    pub stiffness: f64,
    /// Rest length L (leg length at touchdown and lift-off).
    pub rest_length: f64,
    /// Body height at mid-stance (lowest leg length).
    pub mid_height: f64,
    /// Horizontal speed at mid-stance.
    pub mid_speed: f64,
    /// Stance duration (one leg).
    pub stance_time: f64,
    /// Flight duration (each of the two flights).
    pub flight_time: f64,
    /// Body state relative to the foot at touchdown: (x, y, ẋ, ẏ), x < 0.
    pub touchdown: [f64; 4],
}

/// Stance dynamics with the foot at the origin: ẍ = F x/l, ÿ = F y/l − 1,
/// F = k (L − l)⁺.
fn rhs(k: f64, rest: f64, s: &[f64; 4]) -> [f64; 4] {
    let l = s[0].hypot(s[1]);
    let f = (k * (rest - l)).max(0.0);
    [s[2], s[3], f * s[0] / l, f * s[1] / l - 1.0]
}

fn rk4(k: f64, rest: f64, s: &[f64; 4], h: f64) -> [f64; 4] {
    let add = |a: &[f64; 4], b: &[f64; 4], c: f64| std::array::from_fn(|i| a[i] + c * b[i]);
    let k1 = rhs(k, rest, s);
    let k2 = rhs(k, rest, &add(s, &k1, 0.5 * h));
    let k3 = rhs(k, rest, &add(s, &k2, 0.5 * h));
    let k4 = rhs(k, rest, &add(s, &k3, h));
    std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Integrate from mid-stance to lift-off (l = L with l̇ > 0): the half-stance
/// time and the lift-off state, or `None` if the body does not leave the
/// ground within `t_max`.
fn half_stance(k: f64, rest: f64, y0: f64, u: f64, t_max: f64) -> Option<(f64, [f64; 4])> {
    let h = 1.0 / STEPS_PER_TIME;
    let mut s = [0.0, y0, u, 0.0];
    let mut t = 0.0;
    let len = |s: &[f64; 4]| s[0].hypot(s[1]) - rest;
    if len(&s) >= 0.0 || y0 <= 0.0 {
        return None;
    }
    while t < t_max {
        let next = rk4(k, rest, &s, h);
        if len(&next) >= 0.0 {
            // bisect the crossing within this step
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if len(&rk4(k, rest, &s, mid)) >= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some((t + hi, rk4(k, rest, &s, hi)));
        }
        if next[1] <= 0.0 {
            return None;
        }
        s = next;
        t += h;
    }
    None
}

impl SlipTarget {
    /// Mid-stance height for rest length `rest`: the peak-force target, or
    /// the leg-length floor if that is higher.
    fn mid_height(&self, rest: f64) -> f64 {
        let y = rest - self.peak_force / self.stiffness;
        match self.min_leg_length {
            Some(m) => y.max(m),
            None => y,
        }
    }

    /// Step time and step length residuals at (L, u).
    fn residual(&self, rest: f64, u: f64) -> Option<[f64; 2]> {
        let step_time = 0.5 * self.stride_length / self.speed;
        let (th, lo) = half_stance(
            self.stiffness,
            rest,
            self.mid_height(rest),
            u,
            2.0 * step_time,
        )?;
        // ballistic flight from lift-off back to the same height (g = 1)
        let tf = 2.0 * lo[3];
        Some([
            2.0 * th + tf - step_time,
            2.0 * lo[0] + lo[2] * tf - 0.5 * self.stride_length,
        ])
    }

    /// The orbit: a scan over L for a start, then Newton on (L, u) with a
    /// finite-difference Jacobian and backtracking. Deterministic.
    pub fn solve(&self) -> Result<SlipOrbit, SlipError> {
        let norm = |r: &[f64; 2]| r[0].abs().max(r[1].abs());
        let lo_rest = self.peak_force / self.stiffness + 0.02;
        let hi_rest = self.max_leg_length;
        let mut best: Option<(f64, f64, f64)> = None;
        for i in 0..=40 {
            let rest = lo_rest + (hi_rest - lo_rest) * i as f64 / 40.0;
            if let Some(r) = self.residual(rest, self.speed) {
                if best.is_none_or(|b| norm(&r) < b.2) {
                    best = Some((rest, self.speed, norm(&r)));
                }
            }
        }
        let Some((mut rest, mut u, mut err)) = best else {
            return Err(SlipError::NoOrbit {
                residual: f64::INFINITY,
            });
        };
        let mut r = self.residual(rest, u).expect("scanned");
        for _ in 0..50 {
            if err <= TOLERANCE {
                break;
            }
            let h = 1e-7;
            let (Some(rl), Some(ru)) = (self.residual(rest + h, u), self.residual(rest, u + h))
            else {
                break;
            };
            let j = [
                [(rl[0] - r[0]) / h, (ru[0] - r[0]) / h],
                [(rl[1] - r[1]) / h, (ru[1] - r[1]) / h],
            ];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det.abs() < 1e-14 {
                break;
            }
            let dl = -(j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let du = -(j[0][0] * r[1] - j[1][0] * r[0]) / det;
            let mut step = 1.0;
            let mut moved = false;
            for _ in 0..30 {
                let (nl, nu) = (rest + step * dl, u + step * du);
                if let Some(nr) = self.residual(nl, nu) {
                    if norm(&nr) < err {
                        (rest, u, r, err) = (nl, nu, nr, norm(&nr));
                        moved = true;
                        break;
                    }
                }
                step *= 0.5;
            }
            if !moved {
                break;
            }
        }
        if err > TOLERANCE {
            return Err(SlipError::NoOrbit { residual: err });
        }
        let y0 = self.mid_height(rest);
        let step_time = 0.5 * self.stride_length / self.speed;
        let (th, lo) =
            half_stance(self.stiffness, rest, y0, u, 2.0 * step_time).expect("converged");
        let orbit = SlipOrbit {
            stiffness: self.stiffness,
            rest_length: rest,
            mid_height: y0,
            mid_speed: u,
            stance_time: 2.0 * th,
            flight_time: 2.0 * lo[3],
            touchdown: [-lo[0], lo[1], lo[2], -lo[3]],
        };
        if orbit.flight_time <= 0.0 {
            return Err(SlipError::Bound { bound: "flight" });
        }
        if rest > self.max_leg_length + 1e-12 {
            return Err(SlipError::Bound {
                bound: "max_leg_length",
            });
        }
        Ok(orbit)
    }
}

impl SlipOrbit {
    /// Leg force F = k (L − l)⁺ at body state `s` (relative to the foot).
    pub fn leg_force(&self, s: &[f64; 4]) -> f64 {
        (self.stiffness * (self.rest_length - s[0].hypot(s[1]))).max(0.0)
    }

    /// Force rate Ḟ = −k l̇ in stance (0 where the spring is slack).
    pub fn leg_force_rate(&self, s: &[f64; 4]) -> f64 {
        let l = s[0].hypot(s[1]);
        if l >= self.rest_length {
            return 0.0;
        }
        -self.stiffness * (s[0] * s[2] + s[1] * s[3]) / l
    }

    /// Stance states (relative to the foot) at `n + 1` equally spaced times
    /// from touchdown (index 0) to lift-off (index n), integrated from the
    /// touchdown state with RK4 at no more than 1/[`STEPS_PER_TIME`].
    pub fn stance_samples(&self, n: usize) -> Vec<[f64; 4]> {
        let n = n.max(1);
        let dt = self.stance_time / n as f64;
        let sub = ((dt * STEPS_PER_TIME).ceil() as usize).max(1);
        let h = dt / sub as f64;
        let mut s = self.touchdown;
        let mut out = Vec::with_capacity(n + 1);
        out.push(s);
        for _ in 0..n {
            for _ in 0..sub {
                s = rk4(self.stiffness, self.rest_length, &s, h);
            }
            out.push(s);
        }
        out
    }
}
