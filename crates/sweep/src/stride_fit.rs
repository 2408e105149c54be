//! The power law D = c V^e of optimal stride lengths against speed, fitted
//! by least squares on (ln V, ln D): the form of the human law
//! D = 2.5 V^0.6 (Alexander), so the two compare by their coefficients.

use serde::Serialize;

/// The human preferred stride D = 2.5 V^0.6 (Alexander; the paper's law).
pub const HUMAN_STRIDE: PowerLaw = PowerLaw {
    coefficient: 2.5,
    exponent: 0.6,
    points: 0,
    rms_log_residual: 0.0,
};

/// A fitted D = coefficient · V^exponent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerLaw {
    /// c (leg lengths at V = 1).
    pub coefficient: f64,
    /// e.
    pub exponent: f64,
    /// Points fitted.
    pub points: usize,
    /// Root-mean-square residual of ln D (0.01 ≈ 1 %).
    pub rms_log_residual: f64,
}

impl PowerLaw {
    /// D at speed `v`.
    pub fn at(&self, v: f64) -> f64 {
        self.coefficient * v.powf(self.exponent)
    }

    /// Least squares of ln D = ln c + e ln V over the points (V, D) with
    /// both positive and finite; `None` below two such points or without
    /// two distinct speeds.
    pub fn fit(points: &[(f64, f64)]) -> Option<PowerLaw> {
        let logs: Vec<(f64, f64)> = points
            .iter()
            .filter(|(v, d)| v.is_finite() && d.is_finite() && *v > 0.0 && *d > 0.0)
            .map(|(v, d)| (v.ln(), d.ln()))
            .collect();
        let n = logs.len() as f64;
        if logs.len() < 2 {
            return None;
        }
        let (mx, my) = (
            logs.iter().map(|p| p.0).sum::<f64>() / n,
            logs.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
        if sxx <= 1e-12 {
            return None;
        }
        let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let e = sxy / sxx;
        let lc = my - e * mx;
        let rms = (logs
            .iter()
            .map(|p| (p.1 - lc - e * p.0).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
        Some(PowerLaw {
            coefficient: lc.exp(),
            exponent: e,
            points: logs.len(),
            rms_log_residual: rms,
        })
    }
}

impl std::fmt::Display for PowerLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "D = {:.3} V^{:.3}", self.coefficient, self.exponent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exact_power_law_is_recovered() {
        let pts: Vec<(f64, f64)> = [0.2, 0.5, 1.0, 2.0]
            .iter()
            .map(|&v| (v, 1.7 * f64::powf(v, 0.42)))
            .collect();
        let f = PowerLaw::fit(&pts).unwrap();
        assert!((f.coefficient - 1.7).abs() < 1e-12 && (f.exponent - 0.42).abs() < 1e-12);
        assert!(f.rms_log_residual < 1e-12);
        assert!(PowerLaw::fit(&pts[..1]).is_none());
        assert!(PowerLaw::fit(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
    }
}
