//! Every number quoted from the seed paper, in one place, and the side-by-side comparison table.
//!
//! The values and the acceptance tolerances come from `shared/reference/paper-targets.md`, which
//! transcribes the seed paper:
//!
//! | item | paper source |
//! |---|---|
//! | [`DESIGN`]: the nine optimal design parameters | Table 1 (design), held by [`guidance_core::DesignParameters::TABLE_1`] |
//! | [`TOGW_KG`]: take-off gross weight of the design | Table 1 (design condition) |
//! | [`PAYLOAD_KG`] … [`COAST_TIME_S`]: the performances | Table 1 (performances) |
//! | [`ENGINE_SWITCH_MACH`], [`CRUISE_END_MACH`]: engine switch and end of cruise | Fig. 8, Table 1 (`M_pull`) |
//! | [`SCRAMJET_SATURATION_TIME_S`]: ram/scramjet at full throttle in cruise (third thrust maximum; shown, and a row of [`fit_rows`], not of [`rows`]) | Fig. 8 |
//! | [`LH2_SHARE_PCT`], [`LOX_SHARE_PCT`]: propellant by kind | Fig. 9 |
//! | [`INITIAL_ASCENT_SHARE_PCT`] … [`CIRCULARIZATION_SHARE_PCT`]: propellant by phase | Fig. 10 |
//! | TOGW distribution: [`PAYLOAD_KG`], [`DRY_WEIGHT_KG`], [`PROPELLANT_KG`], reserves = rest | Fig. 11 (from Table 1) |
//! | [`STRUCTURE_TPS_T`], [`TANKS_T`], [`ENGINES_T`]: dry-weight distribution | Fig. 12 |
//!
//! A [`Target`] pairs a paper value with the tolerance the model is accepted within: relative
//! (`0.05` = ±5 %) for the Table 1 performances, absolute percentage points for the shares.
//! [`rows`] compares a [`Summary`] with every target: the difference is
//! `(model − paper) / paper`, or `model − paper` for shares, and a row is within tolerance when
//! `|difference| ≤ tolerance`.

use crate::mission::evaluate::Summary;
use guidance_core::DesignParameters;

/// A value quoted from the paper with its acceptance tolerance: relative (`0.05` = ±5 %), or
/// absolute percentage points when the value is a share in percent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// The paper's value, in the unit named by the constant.
    pub value: f64,
    /// Acceptance tolerance: relative [-], or percentage points for shares.
    pub tolerance: f64,
}

/// The paper's optimal design (Table 1, design parameters; SI units).
pub const DESIGN: DesignParameters = DesignParameters::TABLE_1;

/// Take-off gross weight of the Table 1 design, kg.
pub const TOGW_KG: f64 = 416_000.0;

/// Table 1: payload, kg (±15 %).
pub const PAYLOAD_KG: Target = Target {
    value: 19_214.0,
    tolerance: 0.15,
};
/// Table 1: total flight time to circular orbit, s (±10 %).
pub const TOTAL_FLIGHT_TIME_S: Target = Target {
    value: 6_775.0,
    tolerance: 0.10,
};
/// Table 1: dry weight, kg (±5 %).
pub const DRY_WEIGHT_KG: Target = Target {
    value: 115_417.0,
    tolerance: 0.05,
};
/// Table 1: propellant consumption, kg (±5 %).
pub const PROPELLANT_KG: Target = Target {
    value: 275_851.0,
    tolerance: 0.05,
};
/// Table 1: average specific impulse, s (±10 %).
pub const AVERAGE_ISP_S: Target = Target {
    value: 699.0,
    tolerance: 0.10,
};
/// Table 1: payload ratio (payload / TOGW) [-] (±15 %).
pub const PAYLOAD_RATIO: Target = Target {
    value: 0.0461,
    tolerance: 0.15,
};
/// Table 1: mass ratio (TOGW / burnout mass) [-] (±5 %).
pub const MASS_RATIO: Target = Target {
    value: 2.968,
    tolerance: 0.05,
};
/// Table 1: structural ratio (dry weight / TOGW) [-] (±5 %).
pub const STRUCTURAL_RATIO: Target = Target {
    value: 0.294,
    tolerance: 0.05,
};
/// Table 1: propellant ratio (propellant / TOGW) [-] (±5 %).
pub const PROPELLANT_RATIO: Target = Target {
    value: 0.663,
    tolerance: 0.05,
};
/// Table 1: vehicle length, m (±5 %).
pub const VEHICLE_LENGTH_M: Target = Target {
    value: 50.5,
    tolerance: 0.05,
};
/// Table 1: atmospheric flight time (take-off to burnout), s (±15 %).
pub const ATMOSPHERIC_FLIGHT_TIME_S: Target = Target {
    value: 4_500.0,
    tolerance: 0.15,
};
/// Table 1: coast time before circularization, s (±15 %).
pub const COAST_TIME_S: Target = Target {
    value: 2_260.0,
    tolerance: 0.15,
};
/// Fig. 8: Mach number of the turboramjet → ram/scramjet switch [-] (±2 %).
pub const ENGINE_SWITCH_MACH: Target = Target {
    value: 3.0,
    tolerance: 0.02,
};
/// Table 1 / Fig. 8: Mach number at the end of cruise, the design's `M_pull` [-] (±2 %).
pub const CRUISE_END_MACH: Target = Target {
    value: DESIGN.mach_pull,
    tolerance: 0.02,
};
/// Fig. 8: the third thrust maximum, where the ram/scramjet reaches full throttle in the cruise,
/// s ("about t = 1600 s"; shown with the events and fitted by `ssto calibrate`
/// ([`SCRAMJET_FULL_THROTTLE_S`]), not an acceptance row of [`rows`]: docs/model.md, "The cruise
/// throttle", says why the model does not reach it).
pub const SCRAMJET_SATURATION_TIME_S: f64 = 1_600.0;
/// Fig. 8 as a fit row ([`fit_rows`]): the time the ram/scramjet first flies full throttle, s,
/// ±15 % (the maximum is read off a figure).
pub const SCRAMJET_FULL_THROTTLE_S: Target = Target {
    value: SCRAMJET_SATURATION_TIME_S,
    tolerance: 0.15,
};
/// Fig. 9: LH2 share of the propellant consumed, % (±8 points).
pub const LH2_SHARE_PCT: Target = Target {
    value: 60.0,
    tolerance: 8.0,
};
/// Fig. 9: LOX share of the propellant consumed, % (shown, not an acceptance row).
pub const LOX_SHARE_PCT: f64 = 40.0;
/// Fig. 10: initial-ascent share of the propellant, % (the rest of the other phases; shown, not
/// an acceptance row).
pub const INITIAL_ASCENT_SHARE_PCT: f64 = 2.0;
/// Fig. 10: cruise share of the propellant, % (±8 points).
pub const CRUISE_SHARE_PCT: Target = Target {
    value: 48.0,
    tolerance: 8.0,
};
/// Fig. 10: pull-up share of the propellant, % (±8 points).
pub const PULL_UP_SHARE_PCT: Target = Target {
    value: 22.0,
    tolerance: 8.0,
};
/// Fig. 10: constant-pitch share of the propellant, % (±8 points).
pub const CONSTANT_PITCH_SHARE_PCT: Target = Target {
    value: 27.0,
    tolerance: 8.0,
};
/// Fig. 10: circularization-burn share of the propellant, % (±8 points).
pub const CIRCULARIZATION_SHARE_PCT: Target = Target {
    value: 1.0,
    tolerance: 8.0,
};
/// Fig. 12: structure + thermal protection, t (approximate; shown, not an acceptance row).
pub const STRUCTURE_TPS_T: f64 = 35.0;
/// Fig. 12: tanks, t (approximate; shown, not an acceptance row).
pub const TANKS_T: f64 = 40.0;
/// Fig. 12: engines, t (approximate; shown, not an acceptance row).
pub const ENGINES_T: f64 = 40.0;

/// One comparison row: name, unit, model value, paper value, tolerance (relative, or absolute
/// percentage points when `points` is true).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Quantity.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Model value.
    pub model: f64,
    /// Paper value.
    pub paper: f64,
    /// Tolerance: relative (0.05 = ±5%) or, if `points`, absolute percentage points.
    pub tolerance: f64,
    /// Tolerance in percentage points of a share (model and paper are percentages).
    pub points: bool,
}

impl Row {
    /// Relative difference (model − paper)/paper, or the point difference for shares.
    pub fn difference(&self) -> f64 {
        if self.points {
            self.model - self.paper
        } else {
            (self.model - self.paper) / self.paper
        }
    }
    /// True when inside the tolerance.
    pub fn ok(&self) -> bool {
        self.difference().abs() <= self.tolerance
    }
}

fn pct(x: f64, total: f64) -> f64 {
    100.0 * x / total
}

/// Every acceptance row for a summary.
pub fn rows(s: &Summary) -> Vec<Row> {
    let r = |name, unit, model, t: Target| Row {
        name,
        unit,
        model,
        paper: t.value,
        tolerance: t.tolerance,
        points: false,
    };
    let p = |name, model, t: Target| Row {
        name,
        unit: "%",
        model,
        paper: t.value,
        tolerance: t.tolerance,
        points: true,
    };
    let ph = &s.propellant_by_phase_kg;
    let tot = s.propellant_kg;
    vec![
        r("payload", "kg", s.payload_kg, PAYLOAD_KG),
        r(
            "total flight time",
            "s",
            s.total_flight_time_s,
            TOTAL_FLIGHT_TIME_S,
        ),
        r("dry weight", "kg", s.dry_mass_kg, DRY_WEIGHT_KG),
        r(
            "propellant consumption",
            "kg",
            s.propellant_kg,
            PROPELLANT_KG,
        ),
        r(
            "average specific impulse",
            "s",
            s.average_isp_s,
            AVERAGE_ISP_S,
        ),
        r("payload ratio", "-", s.payload_ratio, PAYLOAD_RATIO),
        r("mass ratio", "-", s.mass_ratio, MASS_RATIO),
        r(
            "structural ratio",
            "-",
            s.structural_ratio,
            STRUCTURAL_RATIO,
        ),
        r(
            "propellant ratio",
            "-",
            s.propellant_ratio,
            PROPELLANT_RATIO,
        ),
        r("vehicle length", "m", s.vehicle_length_m, VEHICLE_LENGTH_M),
        r(
            "atmospheric flight time",
            "s",
            s.atmospheric_flight_time_s,
            ATMOSPHERIC_FLIGHT_TIME_S,
        ),
        r("coast time", "s", s.coast_time_s, COAST_TIME_S),
        r(
            "engine switch Mach",
            "-",
            s.engine_switch_mach.unwrap_or(f64::NAN),
            ENGINE_SWITCH_MACH,
        ),
        r(
            "cruise end Mach",
            "-",
            s.cruise_end_mach.unwrap_or(f64::NAN),
            CRUISE_END_MACH,
        ),
        p("LH2 share of propellant", pct(s.lh2_kg, tot), LH2_SHARE_PCT),
        p(
            "cruise propellant share",
            pct(ph.cruise, tot),
            CRUISE_SHARE_PCT,
        ),
        p(
            "pull-up propellant share",
            pct(ph.pull_up, tot),
            PULL_UP_SHARE_PCT,
        ),
        p(
            "constant-pitch propellant share",
            pct(ph.constant_pitch, tot),
            CONSTANT_PITCH_SHARE_PCT,
        ),
        p(
            "circularization propellant share",
            pct(ph.circularization, tot),
            CIRCULARIZATION_SHARE_PCT,
        ),
    ]
}

/// The rows `ssto calibrate` can fit: [`rows`] and Fig. 8's "ram/scramjet full throttle time",
/// the saturation in the cruise or, when the cruise never saturates, the pull-up (full throttle
/// from there), so that the row is continuous as the saturation moves to the end of the cruise.
pub fn fit_rows(s: &Summary) -> Vec<Row> {
    let mut v = rows(s);
    let t = s
        .scramjet_saturation_time_s
        .or(s.pull_up_start_time_s)
        .unwrap_or(f64::NAN);
    v.push(Row {
        name: "ram/scramjet full throttle time",
        unit: "s",
        model: t,
        paper: SCRAMJET_FULL_THROTTLE_S.value,
        tolerance: SCRAMJET_FULL_THROTTLE_S.tolerance,
        points: false,
    });
    v
}

/// The side-by-side text table.
pub fn table(s: &Summary) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "{:<34} {:>14} {:>14} {:>9} {:>8}  {}\n",
        "quantity", "model", "paper", "diff", "tol", "ok"
    ));
    for row in rows(s) {
        let (diff, tol) = if row.points {
            (
                format!("{:+.1}pt", row.difference()),
                format!("±{:.0}pt", row.tolerance),
            )
        } else {
            (
                format!("{:+.1}%", 100.0 * row.difference()),
                format!("±{:.0}%", 100.0 * row.tolerance),
            )
        };
        let fmt = |x: f64| {
            if x.abs() >= 100.0 {
                format!("{x:.0}")
            } else {
                format!("{x:.4}")
            }
        };
        out.push_str(&format!(
            "{:<34} {:>14} {:>14} {:>9} {:>8}  {}\n",
            format!("{} [{}]", row.name, row.unit),
            fmt(row.model),
            fmt(row.paper),
            diff,
            tol,
            if row.ok() { "yes" } else { "NO" }
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_1_rows_carry_the_named_targets() {
        let s = crate::mission::evaluate::evaluate(
            &crate::mission::config::Mission::reference().unwrap(),
            false,
        )
        .summary;
        let rows = rows(&s);
        let find = |name: &str| rows.iter().find(|r| r.name == name).map(|r| r.paper);
        assert_eq!(find("payload"), Some(PAYLOAD_KG.value));
        assert_eq!(find("dry weight"), Some(DRY_WEIGHT_KG.value));
        assert_eq!(find("propellant consumption"), Some(PROPELLANT_KG.value));
        assert_eq!(find("cruise end Mach"), Some(DESIGN.mach_pull));
        assert_eq!(rows.len(), 19);
    }
}
