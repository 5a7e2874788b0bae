//! Dense linear-algebra helpers and the Powell-damped BFGS update of the Hessian
//! approximation (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Procedure 18.2, θ
//! threshold 0.2).
//!
//! With s = x_{k+1} − x_k, y = ∇ₓL(x_{k+1}, λ) − ∇ₓL(x_k, λ):
//!
//! ```text
//! θ = 1                                if sᵀy >= 0.2·sᵀBs
//!     0.8·sᵀBs / (sᵀBs − sᵀy)          otherwise
//! r = θ y + (1 − θ) B s
//! B ← B − (Bs)(Bs)ᵀ/(sᵀBs) + r rᵀ/(sᵀr)
//! ```
//!
//! so B stays positive definite. The update is skipped when sᵀBs or sᵀr is not positive or
//! the result is not finite.

use super::engine::{Point, Workspace};

/// Powell's damping threshold for the BFGS update.
const DAMPING: f64 = 0.2;

/// Dot product (summed in index order).
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Overwrites the row-major n×n matrix `b` with the identity.
pub(super) fn set_identity(b: &mut [f64], n: usize) {
    b.fill(0.0);
    for i in 0..n {
        b[i * n + i] = 1.0;
    }
}

/// ∇ₓL = g − Jᵀλ into `r`.
pub(super) fn lagrangian_gradient_into(r: &mut [f64], p: &Point, lambda: &[f64]) {
    r.copy_from_slice(&p.g);
    for (row, l) in p.jac.iter().zip(lambda) {
        for (rj, aj) in r.iter_mut().zip(row) {
            *rj -= l * aj;
        }
    }
}

/// Powell-damped BFGS update of `ws.b` from `ws.s` and `ws.y` (scratch: `ws.bs`, `ws.r`,
/// `ws.nb`). Returns false if the update was skipped.
pub(super) fn damped_bfgs(ws: &mut Workspace, n: usize) -> bool {
    let (b, s, y) = (&mut ws.b, &ws.s, &ws.y);
    for (i, bsi) in ws.bs.iter_mut().enumerate() {
        *bsi = dot(&b[i * n..(i + 1) * n], s);
    }
    let bs = &ws.bs;
    let sbs = dot(s, bs);
    let sy = dot(s, y);
    if sbs.is_nan() || sbs <= 0.0 || !sbs.is_finite() || !sy.is_finite() {
        return false;
    }
    let theta = if sy >= DAMPING * sbs {
        1.0
    } else {
        (1.0 - DAMPING) * sbs / (sbs - sy)
    };
    for (i, ri) in ws.r.iter_mut().enumerate() {
        *ri = theta * y[i] + (1.0 - theta) * bs[i];
    }
    let r = &ws.r;
    let sr = dot(s, r);
    if sr.is_nan() || sr <= f64::EPSILON * sbs {
        return false;
    }
    let nb = &mut ws.nb;
    nb.copy_from_slice(b);
    for i in 0..n {
        for j in i..n {
            let v = b[i * n + j] - bs[i] * bs[j] / sbs + r[i] * r[j] / sr;
            nb[i * n + j] = v;
            nb[j * n + i] = v;
        }
    }
    if nb.iter().all(|v| v.is_finite()) {
        b.copy_from_slice(nb);
        true
    } else {
        false
    }
}
