//! The `ssto` command-line program's library: simulation output ([`output`], re-exported at the
//! crate root), the HTML report ([`report`]), and the `hil`, `pil`, `optimize`, `report`, `sweep`,
//! `elasticity`, `calibrate` and `montecarlo` commands.
#![deny(missing_docs)]

pub mod output;
pub mod report;

pub use output::*;

pub mod hil;
pub use hil::*;

pub mod pil;
pub use pil::*;

pub mod optimize;
pub use optimize::*;

pub mod calibrate;
pub use calibrate::*;

pub mod montecarlo;
pub use montecarlo::*;
