//! # host-sim — the host harness around the guidance kernel
//!
//! Truth models and the mission around [`guidance_core`]: US76 atmosphere ([`atmosphere`]), the
//! rocket nozzle relations ([`rocket`]), the plant and the fixed-step RK4 flight loop
//! ([`flight`]), burn-coast-burn insertion ([`insertion`]), HASA weights ([`weights`]), the sizing
//! inner loop and the design evaluation ([`evaluate`]), mission files ([`config`]), table files
//! ([`tables`]), the trajectory digest ([`digest`]), the Table 1 comparison ([`paper`]) and the
//! hardware-in-the-loop harness ([`hil`]).
#![deny(missing_docs)]

pub mod atmosphere;
pub mod config;
pub mod design;
pub mod digest;
pub mod evaluate;
pub mod flight;
pub mod hil;
pub mod insertion;
pub mod math;
pub mod paper;
pub mod rocket;
pub mod tables;
pub mod weights;

// Old paths, kept while the other modules move (the coordinator removes them).
pub use design::{optimize, sqp};
