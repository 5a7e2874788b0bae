//! The truth physics the host flies the vehicle through (every quantity SI, units in the names).
//!
//! - [`atmosphere`]: U.S. Standard Atmosphere 1976 (ρ, p, a, density scale height vs altitude).
//! - [`rocket`]: the LOX/LH2 rocket's nozzle relations (thrust and mass flow vs ambient
//!   pressure) and its design-point performance.
//! - [`insertion`]: the analytic burn-coast-burn insertion from burnout to the circular orbit.
//! - [`weights`]: the HASA weight-estimating relationships (dry mass by item).
//! - [`inlet`]: additive/spillage drag of the air-breathing inlets.
//! - [`credible`]: the physical figures a calibration implies, each with its credible band.
//! - [`truth`]: the truth-model dispersions the plant flies (Monte Carlo, issue 13).
//! - [`hermite`]: functions tabulated on a uniform grid, cubic Hermite read-back (truth
//!   profiles, US76's pressure).
//! - [`plant`]: the truth vehicle, the typed plant state and the point-mass equations of motion
//!   (those of [`guidance_core::model::rates`], with truth forces) integrated by classical RK4.
//!
//! Nothing here knows about missions, files or the guidance kernel's configuration; the mission
//! layer ([`crate::mission`]) fills these models from a mission file.

pub mod atmosphere;
pub mod credible;
pub mod hermite;
pub mod inlet;
pub mod insertion;
pub mod plant;
pub mod rocket;
pub mod truth;
pub mod weights;
