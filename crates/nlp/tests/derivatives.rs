//! `check_derivatives` catches wrong derivatives and passes correct ones.
#![allow(clippy::needless_range_loop)]

mod common;
use gaitopt_nlp::check_derivatives;

const X: [f64; 4] = [1.3, 4.1, 3.2, 1.7];

#[test]
fn correct_problem_passes() {
    let p = common::hs071();
    let c = check_derivatives(&p, &X, 1e-6);
    eprintln!("{c:?}");
    assert!(c.passes(1e-6), "{c:?}");
    // duplicates are summed before comparison
    let c = check_derivatives(&common::hs071_duplicated(), &X, 1e-6);
    assert!(c.passes(1e-6), "{c:?}");
}

#[test]
fn wrong_hessian_is_caught() {
    let mut p = common::hs071();
    let h = p.hess;
    // drop the λ-part of entry (3,1)
    p.hess = Box::new(move |x, s, l, v| {
        h(x, s, l, v);
        v[7] = s * x[0];
    });
    let c = check_derivatives(&p, &X, 1e-6);
    assert!(!c.passes(1e-4));
    assert_eq!(c.hessian_worst, (3, 1));
    assert!(c.gradient_max_rel_error < 1e-6 && c.jacobian_max_rel_error < 1e-6);
}

#[test]
fn missing_structure_entries_are_caught() {
    let mut p = common::hs071();
    // drop (1, 3) from the Jacobian structure
    p.js.remove(7);
    let j = p.jac;
    p.jac = Box::new(move |x, v| {
        let mut t = [0.0; 8];
        j(x, &mut t);
        v.copy_from_slice(&t[..7]);
    });
    // and (2, 2) from the Hessian
    p.hs.remove(5);
    let h = p.hess;
    p.hess = Box::new(move |x, s, l, v| {
        let mut t = [0.0; 10];
        h(x, s, l, &mut t);
        v[..5].copy_from_slice(&t[..5]);
        v[5..].copy_from_slice(&t[6..]);
    });
    let c = check_derivatives(&p, &X, 1e-6);
    assert_eq!(c.jacobian_missing, vec![(1, 3)]);
    assert_eq!(c.hessian_missing, vec![(2, 2)]);
    assert!(!c.passes(1e-4));
}

#[test]
fn wrong_gradient_is_caught() {
    let mut p = common::hs071();
    let g = p.grad;
    p.grad = Box::new(move |x, out| {
        g(x, out);
        out[2] += 1e-3;
    });
    let c = check_derivatives(&p, &X, 1e-6);
    assert_eq!(c.gradient_worst, 2);
    assert!(c.gradient_max_abs_error > 0.9e-3 && c.gradient_max_abs_error < 1.1e-3);
}
