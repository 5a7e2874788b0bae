//! The host harness's only door to transcendental math: the guidance kernel's own wrappers.
//!
//! Every transcendental function the host-sim crate uses goes through this module. It is a
//! re-export of [`guidance_core::math`] (portable `libm`, no fused multiply-add), so the plant and
//! the kernel share one implementation by construction: the same inputs give the same output bits
//! on every platform, in debug and release. `tests/parity.rs` pins the outputs bit for bit.

pub use guidance_core::math::*;
