//! # host-sim — the host harness around the guidance kernel
//!
//! Truth models and the mission around [`guidance_core`]:
//!
//! - [`physics`]: the truth physics — US76 atmosphere, rocket nozzle relations, burn-coast-burn
//!   insertion, HASA weights and the plant (typed state, truth vehicle, equations of motion, RK4).
//! - [`mission`]: one mission — mission files, table files, the flight loop against the kernel,
//!   the sizing inner loop and the design evaluation, the trajectory digest.
//! - the optimizer ([`sqp`], [`optimize`]), the Table 1 comparison ([`paper`]) and the
//!   hardware-in-the-loop harness ([`hil`]).
#![deny(missing_docs)]

pub mod hil;
pub mod math;
pub mod mission;
pub mod optimize;
pub mod paper;
pub mod physics;
pub mod sqp;

// Transitional re-exports at the pre-refactor paths (issue 8), so code not yet moved compiles
// unchanged; the coordinator removes them once every caller uses the new paths.
pub use mission::{config, digest, evaluate, flight, tables};
pub use physics::{atmosphere, insertion, rocket, weights};
