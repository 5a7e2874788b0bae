//! Functions tabulated on a uniform grid and read back by cubic Hermite interpolation.
//!
//! # Equations
//!
//! Nodes `x_i = lo + i·Δx`, `i = 0 … n`, with `n = ⌊(hi − lo)/Δx⌋ + 1` (the last node is the first
//! at or above `hi`). Each channel k stores its exact value `v_i = f_k(x_i)` and scaled slope
//! `s_i = f_k'(x_i)·Δx`. At `x`, with `u = (x − lo)/Δx`, `i = ⌊u⌋`, `t = u − i`:
//!
//! ```text
//! f(x)  = v_i + (v_{i+1} − v_i)·h₀₁ + s_i·h₁₀ + s_{i+1}·h₁₁
//! f'(x) = ((v_{i+1} − v_i)·g₀₁ + s_i·g₁₀ + s_{i+1}·g₁₁)/Δx
//! h₀₁ = 3t² − 2t³,  h₁₀ = t³ − 2t² + t,  h₁₁ = t³ − t²
//! g₀₁ = 6(t − t²),  g₁₀ = 3t² − 4t + 1,  g₁₁ = 3t² − 2t
//! ```
//!
//! the cubic Hermite basis (C¹ across nodes, exact at them). For a function with bounded fourth
//! derivative the value's error is at most `Δx⁴·max|f⁗|/384` (de Boor, *A Practical Guide to
//! Splines*, 1978, ch. 2). One bracket and one set of weights serve every channel of a grid.
//! Used by the truth model's perturbation profiles ([`crate::physics::truth`]) and US76's
//! hydrostatic pressure ([`crate::physics::atmosphere`]).

use crate::math;

/// The most nodes a [`Grid`] takes; a table that would need more is not built.
pub const MAX_NODES: usize = 1 << 16;

/// `K` smooth functions f_k(x) tabulated on one uniform grid (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid<const K: usize> {
    x0: f64,
    inv_dx: f64,
    /// Node count − 1, as f64 (the last interval's end in grid units).
    last: f64,
    /// Per node and channel: [f_k(x_i), f_k'(x_i)·Δx].
    nodes: Vec<[[f64; 2]; K]>,
}

/// The bracket `i` and the Hermite weights at fraction `t` of its interval (module docs).
#[derive(Debug, Clone, Copy)]
pub struct Weights {
    i: usize,
    h01: f64,
    h10: f64,
    h11: f64,
    g01: f64,
    g10: f64,
    g11: f64,
}

impl<const K: usize> Grid<K> {
    /// The table of `f` (per channel: value and slope at x) on `[lo, hi]` with spacing `dx`;
    /// `None` for an empty or invalid range or more than [`MAX_NODES`] nodes.
    pub fn new(lo: f64, hi: f64, dx: f64, f: impl Fn(f64) -> [(f64, f64); K]) -> Option<Self> {
        let valid = hi > lo && dx > 0.0 && dx.is_finite();
        if !valid {
            return None;
        }
        let intervals = math::floor((hi - lo) / dx) + 1.0;
        if !(intervals >= 1.0 && intervals < MAX_NODES as f64) {
            return None;
        }
        let n = intervals as usize + 1;
        let nodes = (0..n)
            .map(|i| f(lo + i as f64 * dx).map(|(v, s)| [v, s * dx]))
            .collect();
        Some(Self {
            x0: lo,
            inv_dx: 1.0 / dx,
            last: intervals,
            nodes,
        })
    }

    /// The bracket and weights at x, or `None` outside the table (NaN included).
    #[inline(always)]
    pub fn weights(&self, x: f64) -> Option<Weights> {
        let u = (x - self.x0) * self.inv_dx;
        if !(u >= 0.0 && u < self.last) {
            return None;
        }
        let i = u as usize;
        let t = u - i as f64;
        let t2 = t * t;
        let t3 = t2 * t;
        Some(Weights {
            i,
            h01: 3.0 * t2 - 2.0 * t3,
            h10: t3 - 2.0 * t2 + t,
            h11: t3 - t2,
            g01: 6.0 * (t - t2),
            g10: 3.0 * t2 - 4.0 * t + 1.0,
            g11: 3.0 * t2 - 2.0 * t,
        })
    }

    /// f_k at the point of `w` ([`Grid::weights`]).
    #[inline(always)]
    pub fn value_at(&self, w: &Weights, k: usize) -> f64 {
        let ([v0, s0], [v1, s1]) = (self.nodes[w.i][k], self.nodes[w.i + 1][k]);
        v0 + (v1 - v0) * w.h01 + s0 * w.h10 + s1 * w.h11
    }

    /// f_k and df_k/dx at the point of `w` ([`Grid::weights`]).
    #[inline(always)]
    pub fn value_slope_at(&self, w: &Weights, k: usize) -> (f64, f64) {
        let ([v0, s0], [v1, s1]) = (self.nodes[w.i][k], self.nodes[w.i + 1][k]);
        let value = v0 + (v1 - v0) * w.h01 + s0 * w.h10 + s1 * w.h11;
        let slope = ((v1 - v0) * w.g01 + s0 * w.g10 + s1 * w.g11) * self.inv_dx;
        (value, slope)
    }

    /// f_k(x) and df_k/dx of channel `k`, or `None` outside the table.
    #[inline(always)]
    pub fn value_slope(&self, x: f64, k: usize) -> Option<(f64, f64)> {
        self.weights(x).map(|w| self.value_slope_at(&w, k))
    }

    /// Every channel's f_k(x) (no slopes), or `None` outside the table.
    #[inline(always)]
    pub fn values(&self, x: f64) -> Option<[f64; K]> {
        self.weights(x)
            .map(|w| core::array::from_fn(|k| self.value_at(&w, k)))
    }
}
