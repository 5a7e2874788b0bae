//! Reference data compiled into the kernel: the tables of `tables/` (bit-exact constants written
//! by the build script) and the reference test configuration.
//!
//! * [`aero`], [`turboramjet`], [`ramscramjet`], [`tables`]: the tables, parsed at build time by
//!   the same parser the host uses at run time ([`crate::table_text`]) and emitted as
//!   `f64::from_bits` arrays, so the compiled-in values equal the parsed ones bit for bit.
//! * [`config`]: the one reference [`GuidanceConfig`] fixture the kernel tests, the link tests
//!   and the kernel benchmark (`benches/guidance.rs`) share (Table 1 design, reference law parameters,
//!   Earth, and a round-number vehicle model). It is *not* the sized vehicle of a mission, nor
//!   the mission's law parameters: the host builds that configuration from the mission file
//!   (`host_sim::mission::evaluate::flight_setup`), with the mission's `[law]` values and the
//!   reference area, vacuum thrust and effective exit area η_F·A_e of the sized vehicle.

include!(concat!(env!("OUT_DIR"), "/reference_tables.rs"));

use crate::config::{DesignParameters, GuidanceConfig, LawParameters, Planet, VehicleModel};
use crate::model::{AeroTable, EngineTable, OnboardTables};
use crate::table::TableError;

/// The compiled-in aerodynamic table.
pub fn aero() -> Result<AeroTable, TableError> {
    AeroTable::new(&AERO_X, &AERO_Y)
}
/// The compiled-in turboramjet table.
pub fn turboramjet() -> Result<EngineTable, TableError> {
    EngineTable::new(&TURBORAMJET_X, &TURBORAMJET_Y)
}
/// The compiled-in ram/scramjet table.
pub fn ramscramjet() -> Result<EngineTable, TableError> {
    EngineTable::new(&RAMSCRAMJET_X, &RAMSCRAMJET_Y)
}
/// All three, ready for the kernel.
pub fn tables() -> Result<OnboardTables, TableError> {
    Ok(OnboardTables::new(aero()?, turboramjet()?, ramscramjet()?))
}

/// The reference kernel configuration (test and benchmark fixture, module docs):
/// [`DesignParameters::TABLE_1`], [`LawParameters::REFERENCE`], [`Planet::EARTH`], a vehicle of
/// S = 450 m², F_vac = 1.3 MN, effective exit area 6 m², uncalibrated (1.0) C_T factors and no coast drag increment. The kernel's
/// per-phase parity pins are taken with it.
pub const fn config() -> GuidanceConfig {
    GuidanceConfig {
        design: DesignParameters::TABLE_1,
        vehicle: VehicleModel {
            reference_area_m2: 450.0,
            rocket_vacuum_thrust_n: 1.3e6,
            rocket_exit_area_m2: 6.0,
            turboramjet_ct_factor: 1.0,
            ramscramjet_ct_factor: 1.0,
            coast_cd0_increment: 0.0,
        },
        law: LawParameters::REFERENCE,
        planet: Planet::EARTH,
    }
}
