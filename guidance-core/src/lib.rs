//! # guidance-core — the onboard four-phase ascent guidance kernel
//!
//! A `no_std`, allocation-free, panic-free kernel implementing the ascent guidance law of the DMA /
//! La Sapienza SSTO design tool (seed paper, sections "Vehicle reference configuration" and "Ascent
//! strategy"): initial ascent at constant γ̇, constant-q cruise, pull-up with rocket ignition at
//! the THR trigger, constant-pitch orbit insertion with onboard burnout (apogee) cut-off.
//!
//! One call, [`Guidance::step`], takes a plain [`NavInput`] (integer tick, V, γ, h, range, mass, air
//! data) and returns a plain [`Command`] (α, each engine's throttle, rocket on/off, phase,
//! [`Faults`], [`Telemetry`]). The kernel has no I/O, no clock and no allocation; its whole state
//! is the [`Guidance`] value (configuration, tables and [`GuidanceState`]), whose size is the
//! compile-time constant [`GUIDANCE_STATE_BYTES`].
//!
//! # Modules
//!
//! * [`config`]: design parameters (Table 1), vehicle model, law parameters, planet, their one
//!   validation, [`ConfigError`].
//! * [`io`]: the step's input and output types and the [`Faults`] flag set.
//! * [`validate`]: the input checks (domain, plausibility bands, air-data consistency, tick gate).
//! * [`guidance`]: the kernel and its step (validate → schedule → phase law → transition).
//! * [`phase`]: the phases and every transition trigger; [`schedule`]: engine scheduling and THR.
//! * [`law`]: commanded rates and the bounded (α, φ) solve; [`model`]: the onboard vehicle model
//!   and the point-mass equations of motion it inverts ([`model::rates`]).
//! * [`orbit`]: the one orbit module (onboard closed-form apogee for the cut-off, robust Kepler
//!   elements for the host's insertion).
//! * [`table`], [`table_text`]: fixed-capacity 1-D tables and their text format; [`reference`](mod@reference):
//!   the compiled-in reference tables and the reference configuration fixture.
//! * [`link`]: the hardware-in-the-loop wire protocol (NAV / CMD step frames, BYE / STATS
//!   control frames and [`link::NodeStats`], CRC-32).
//! * [`math`]: the only door to transcendental math (libm).
//!
//! **Totality.** Every input, NaN and infinities included, gives a finite command within the
//! actuator limits and finite telemetry: an input that fails validation is rejected, the previous valid command is held
//! and [`Faults::INPUT_REJECTED`] plus the reason are raised. **Determinism.** All transcendental
//! math goes through [`math`] (libm), no fused multiply-add, fixed iteration bounds: identical
//! inputs give identical output bits on every target.
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
// `!(x > y)` is used on purpose throughout: it is true for NaN, which must take the safe branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

pub mod coast;
pub mod config;
pub mod guidance;
pub mod io;
pub mod law;
pub mod link;
pub mod math;
pub mod model;
pub mod orbit;
pub mod phase;
pub mod pu;
pub mod reference;
pub mod schedule;
pub mod table;
pub mod table_text;
pub mod validate;

pub use config::{
    ConfigError, CruiseThrottle, DesignParameters, GuidanceConfig, LawParameters, Planet,
    VehicleModel,
};
pub use guidance::{Guidance, GuidanceState, GUIDANCE_STATE_BYTES};
pub use io::{Command, Faults, NavInput, Telemetry, MIN_SPEED_M_S};
pub use phase::Phase;
