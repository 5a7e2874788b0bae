//! # host-sim — the host harness around the guidance kernel
//!
//! Truth models and the mission around [`guidance_core`], one folder per concern:
//!
//! - [`physics`]: the truth physics — US76 atmosphere, rocket nozzle relations, burn-coast-burn
//!   insertion, HASA weights and the plant (typed state, truth vehicle, equations of motion, RK4).
//! - [`mission`]: one mission — mission files, table files, the flight loop against the kernel,
//!   the sizing inner loop and the design evaluation, the trajectory digest.
//! - [`design`]: design optimization — the one design-parameter list, the SQP engine and driver,
//!   the design problem with its memo, history and progress, sweeps.
//! - [`hil`]: the hardware-in-the-loop harness — the guidance node, the plant-side remote
//!   guidance, transports, seeded fault injection, timing.
//! - [`montecarlo`]: Monte Carlo dispersion campaigns (truth dispersions, counter-based draws,
//!   per-sample outcomes, statistics).
//! - [`paper`]: every number quoted from the seed paper (Table 1, Figs. 8–12), in one place.
//! - [`math`]: the kernel's door to libm, re-exported.
#![deny(missing_docs)]
// Failures are values in the host too: no unwrap, expect, panic or unreachable outside tests.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

pub mod design;
pub mod hil;
pub mod math;
pub mod mission;
pub mod montecarlo;
pub mod paper;
pub mod physics;
