//! [`Ldl`] on Clarabel's QDLDL.

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};

use super::Ldl;

/// Clarabel's QDLDL, dynamic regularisation off (the inertia is read from
/// the signs of D, see [`crate::kkt`]), with the slots 0..nnz of K that
/// [`Ldl::load`] passes to QDLDL's indexed update.
pub(crate) struct Qdldl(QDLDLFactorisation<f64>, Vec<usize>);

impl Qdldl {
    /// A logical factorisation of the upper-triangle CSC `k` (values only
    /// need the pattern) in the fill-reducing order `perm` (new → old).
    pub fn new(k: &CscMatrix<f64>, nv: usize, perm: &[usize]) -> Result<Qdldl, String> {
        let mut signs = vec![1i8; k.n];
        for s in signs.iter_mut().skip(nv) {
            *s = -1;
        }
        let mut builder = QDLDLSettingsBuilder::default();
        builder
            .logical(true)
            .regularize_enable(false)
            .Dsigns(signs)
            .perm(perm.to_vec());
        let settings = builder.build().map_err(|e| e.to_string())?;
        let factor = QDLDLFactorisation::new(k, Some(settings)).map_err(|e| e.to_string())?;
        Ok(Qdldl(factor, (0..k.nnz()).collect()))
    }
}

impl Ldl for Qdldl {
    fn update_values(&mut self, idx: &[usize], vals: &[f64]) {
        self.0.update_values(idx, vals);
    }

    fn load(&mut self, vals: &[f64]) {
        self.0.update_values(&self.1, vals);
    }

    fn refactor(&mut self) -> bool {
        self.0.refactor().is_ok()
    }

    fn positive_inertia(&self) -> usize {
        self.0.positive_inertia()
    }

    fn d_finite(&self) -> bool {
        self.0.D.iter().all(|d| d.is_finite())
    }

    fn solve(&mut self, b: &mut [f64]) {
        self.0.solve(b);
    }
}
