//! One mission: from a mission file to a flown, sized, weighed design.
//!
//! - [`config`]: the mission file (TOML, serde), `--set` overrides and domain validation; the
//!   `[design]` section is the kernel's own [`guidance_core::DesignParameters`].
//! - [`tables`]: run-time loading of the `tables/` data sets into the kernel's table types.
//! - [`flight`]: the flight loop — the plant ([`crate::physics::plant`]) flown against the guidance
//!   kernel, one kernel call per guidance tick, burnout located within the step.
//! - [`sizing`]: the sizing inner loop (vehicle scale s from the propellant the mission burns).
//! - [`evaluate`]: one design evaluation (size, fly, insert, weigh) and its [`evaluate::Summary`],
//!   with the typed [`evaluate::MissionStatus`].
//! - [`digest`]: the word-wise trajectory digest over every guidance input and command (and
//!   FNV-1a 64 for byte strings).

pub mod config;
pub mod digest;
pub mod evaluate;
pub mod flight;
pub mod sizing;
pub mod tables;
