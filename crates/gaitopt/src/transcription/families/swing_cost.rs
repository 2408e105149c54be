//! The additive leg-swing cost in the objective ([`crate::cost::swing`]):
//! per leg a function S(t_sw, D) of its swing time, the sum of the
//! durations of the phases it is off the ground in (linear in τ), and of
//! the stride length D (a constant, or a free stride's variable). It has
//! no rows; [`super::cost`] adds its value, gradient and Hessian to the
//! cost per stride C, so with a free stride it is divided by D with C.

use crate::transcription::emit::Emit;
use crate::transcription::layout::Layout;
use crate::transcription::nlp::GaitNlp;

/// The duration indices of the phases leg `leg` swings in (not in
/// contact), in phase order.
pub fn swing_durations(layout: &Layout, leg: usize) -> Vec<usize> {
    layout
        .phases
        .iter()
        .filter(|ph| ph.contact_index(leg).is_none())
        .map(|ph| ph.duration)
        .collect()
}

/// Each leg's swing time at `x`.
pub fn swing_times(nlp: &GaitNlp, x: &[f64]) -> [f64; 2] {
    std::array::from_fn(|leg| nlp.swing_durations[leg].iter().map(|&i| x[i]).sum())
}

/// The swing cost per stride at `x` (0 without one).
pub fn value(nlp: &GaitNlp, x: &[f64]) -> f64 {
    let Some(sc) = nlp.options.swing_cost else {
        return 0.0;
    };
    let d = nlp.layout.stride_length_at(x);
    sc.per_stride(nlp.options.speed, d, swing_times(nlp, x))
}

/// Add ∇S to `grad` (its τ entries and, with a free stride, its D entry)
/// and return S.
pub fn add_gradient(nlp: &GaitNlp, x: &[f64], grad: &mut [f64]) -> f64 {
    let Some(sc) = nlp.options.swing_cost else {
        return 0.0;
    };
    let d = nlp.layout.stride_length_at(x);
    let mut total = 0.0;
    let t = swing_times(nlp, x);
    for (taus, s) in nlp.swing_durations.iter().zip(t) {
        let (v, g, _) = sc.leg(nlp.options.speed, d, s);
        total += v;
        for &i in taus {
            grad[i] += g[0];
        }
        if let Some(f) = nlp.layout.free_stride {
            grad[f.index] += g[1];
        }
    }
    total
}

/// The Hessian entries of σ S/D (free stride) or σ S that the cost's other
/// terms do not emit: S's own second derivatives over the swing durations
/// and D, and with a free stride the parts of ∂²(C/D)/∂D∂· that come from
/// S's gradient where [`super::cost`]'s free-stride block does not reach
/// (flight durations, and −2σ ∂S/∂D / D² at (D, D)). The pattern depends
/// on the swing cost's form and the layout only.
pub fn hessian(nlp: &GaitNlp, x: &[f64], sigma: f64, e: &mut Emit) {
    let Some(sc) = nlp.options.swing_cost else {
        return;
    };
    let lay = &nlp.layout;
    let d = lay.stride_length_at(x);
    let free = lay.free_stride.map(|f| f.index);
    let scale = free.map_or(1.0, |_| 1.0 / d);
    // ∂S/∂τ of each flight phase (both legs swing in it), and ∂S/∂D
    let mut flight_grad = 0.0;
    let mut grad_d = 0.0;
    let t = swing_times(nlp, x);
    for (taus, s) in nlp.swing_durations.iter().zip(t) {
        let (_, g, h) = sc.leg(nlp.options.speed, d, s);
        grad_d += g[1];
        flight_grad += g[0];
        if sc.uses_swing_time() {
            for (a, &ia) in taus.iter().enumerate() {
                for &ib in &taus[..=a] {
                    e.push_sym(ia, ib, sigma * scale * h[0]);
                }
                if let Some(di) = free {
                    e.push_sym(di, ia, sigma * scale * h[1]);
                }
            }
        }
        if let Some(di) = free {
            e.push_sym(di, di, sigma * scale * h[2]);
        }
    }
    if let Some(di) = free {
        if sc.uses_swing_time() {
            for ph in lay.phases.iter().filter(|ph| !ph.is_collocated()) {
                e.push_sym(di, ph.duration, -sigma * flight_grad / (d * d));
            }
        }
        e.push_sym(di, di, -2.0 * sigma * grad_d / (d * d));
    }
}
