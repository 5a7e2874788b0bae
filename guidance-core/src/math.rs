//! The guidance kernel's only door to transcendental math.
//!
//! Every transcendental function the guidance kernel uses goes through this module, and every one of
//! them is `libm`'s portable implementation, so the same inputs give the same output bits on every
//! platform, in debug and release, whatever `std` would have picked. Fused multiply-add is never
//! used. The host harness uses this very module (`host_sim::math` is a re-export of it); the
//! outputs are pinned bit for bit by `tests/parity.rs`.

/// Sine of `x_rad` (radians).
#[inline]
pub fn sin(x_rad: f64) -> f64 {
    libm::sin(x_rad)
}
/// Cosine of `x_rad` (radians).
#[inline]
pub fn cos(x_rad: f64) -> f64 {
    libm::cos(x_rad)
}
/// Sine and cosine of `x_rad` (radians), one argument reduction for both: `(sin, cos)`, the same
/// bits as [`sin`] and [`cos`] called apart (`tests/parity.rs` checks it).
#[inline]
pub fn sin_cos(x_rad: f64) -> (f64, f64) {
    libm::sincos(x_rad)
}
/// Tangent of `x_rad` (radians).
#[inline]
pub fn tan(x_rad: f64) -> f64 {
    libm::tan(x_rad)
}
/// Arc sine, result in radians.
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}
/// Arc cosine, result in radians.
#[inline]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}
/// Arc tangent, result in radians.
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}
/// Four-quadrant arc tangent of `y / x`, result in radians.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}
/// Exponential `e^x`.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}
/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}
/// Square root.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}
/// `x` raised to the power `y`.
#[inline]
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}
/// Hyperbolic tangent.
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}
/// Largest integer not greater than `x`.
#[inline]
pub fn floor(x: f64) -> f64 {
    libm::floor(x)
}
/// Nearest integer to `x`, halfway cases away from zero.
#[inline]
pub fn round(x: f64) -> f64 {
    libm::round(x)
}
