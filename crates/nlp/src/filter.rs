//! The filter of the line search (W&B 2006 §2.3–2.4).

/// A set of forbidden `(θ, φ)` corners, stored already shifted by the margins
/// of W&B 2006 eq. (18): `((1 − γ_θ) θ_k, φ_k − γ_φ θ_k)`.
#[derive(Debug, Clone)]
pub(crate) struct Filter {
    entries: Vec<(f64, f64)>,
    theta_max: f64,
}

impl Filter {
    pub fn new(theta_max: f64) -> Self {
        Filter {
            entries: Vec::new(),
            theta_max,
        }
    }

    /// Reset after a barrier-parameter change (W&B 2006 Algorithm A, step A-3).
    pub fn reset(&mut self) {
        self.entries.clear();
    }

    /// `true` when `(θ, φ)` is not in the filter region, including the initial
    /// entry `{θ >= θ_max}` (W&B 2006 eq. (21)).
    pub fn acceptable(&self, theta: f64, phi: f64) -> bool {
        if theta.is_nan() || theta >= self.theta_max || !phi.is_finite() {
            return false;
        }
        self.entries.iter().all(|&(t, p)| theta < t || phi < p)
    }

    /// Augment the filter with the corner of `(θ_k, φ_k)`
    /// (W&B 2006 Algorithm A, step A-7 / eq. (22)).
    pub fn augment(&mut self, theta: f64, phi: f64, gamma_theta: f64, gamma_phi: f64) {
        let t = (1.0 - gamma_theta) * theta;
        let p = phi - gamma_phi * theta;
        // drop entries dominated by the new one
        self.entries.retain(|&(te, pe)| !(te >= t && pe >= p));
        self.entries.push((t, p));
    }
}
