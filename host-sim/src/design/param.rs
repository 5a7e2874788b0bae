//! The design parameters of the optimizer: ONE list, [`DESIGN_PARAMS`], in Table 1 order.
//!
//! Each [`DesignParam`] carries the parameter's mission key (`[design]` in a mission file, the
//! field of [`guidance_core::DesignParameters`]), its unit, its range and finite-difference
//! step, and accessors into [`DesignParameters`]. Everything that enumerates the parameters —
//! the scaling of the SQP's design vector, its gradients, `ssto sweep`, the JSON and text
//! tables of `ssto optimize` and the report's design table — iterates this list.
//!
//! Adding a design parameter: (1) the field in [`DesignParameters`] (and its
//! [`DesignParameters::TABLE_1`] value), (2) one entry here, (3) its value in
//! `tables/reference_mission.toml`.
//!
//! # Scaling
//!
//! The optimizer works on `x_i = (p_i − lower_i)/(upper_i − lower_i)` ([`scale`]), and back
//! `p_i = lower_i + x_i·(upper_i − lower_i)` ([`unscale`]). The ranges (`docs/model.md`,
//! "Design optimization"): the five non-round ones and the lower ends come from sensitivity
//! sweeps of an earlier model (`ssto sweep`: where the mission reached orbit with a positive
//! payload, around the Table 1 value); the four parameters Table 1 gives as round numbers
//! (q_cruise, ε, A_t, ram/scramjet inlet) end at those values, read as the limits of the paper's
//! preliminary sensitivity analysis (issue 9).

use guidance_core::DesignParameters;

/// Number of design parameters (the length of [`DESIGN_PARAMS`]).
pub const N: usize = LIST.len();

/// One design parameter: name, unit, optimizer range, finite-difference step and accessors.
#[derive(Debug, Clone, Copy)]
pub struct DesignParam {
    /// Name: the mission key in `[design]` and the [`DesignParameters`] field.
    pub name: &'static str,
    /// Unit of the value (`Pa`, `rad/s`, `m^2`, `%`, `-`).
    pub unit: &'static str,
    /// Lower end of the optimizer's range, in `unit`.
    pub lower: f64,
    /// Upper end of the optimizer's range, in `unit`.
    pub upper: f64,
    /// Finite-difference step, in scaled units (fraction of `upper − lower`).
    pub fd_step: f64,
    /// Reads the parameter (in `unit`) from a design.
    pub get: fn(&DesignParameters) -> f64,
    /// Writes the parameter (in `unit`) into a design.
    pub set: fn(&mut DesignParameters, f64),
}

impl DesignParam {
    /// The parameter's value in `d`, in `unit`.
    pub fn value(&self, d: &DesignParameters) -> f64 {
        (self.get)(d)
    }
    /// `d` with this parameter set to `v` (in `unit`).
    pub fn with(&self, d: &DesignParameters, v: f64) -> DesignParameters {
        let mut out = *d;
        (self.set)(&mut out, v);
        out
    }
    /// Scaled value of `v` (in `unit`): `(v − lower)/(upper − lower)`.
    pub fn scaled(&self, v: f64) -> f64 {
        (v - self.lower) / (self.upper - self.lower)
    }
}

/// The design parameters in Table 1 order, with their optimizer ranges and FD steps.
///
/// (Written as a slice so that its length, [`N`], follows from the entries; `DESIGN_PARAMS`
/// is the same list as an array.)
const LIST: &[DesignParam] = &[
    DesignParam {
        name: "q_cruise_pa",
        unit: "Pa",
        lower: 50_000.0,
        upper: 90_000.0,
        fd_step: 0.01,
        get: |d| d.q_cruise_pa,
        set: |d, v| d.q_cruise_pa = v,
    },
    DesignParam {
        name: "ascent_gamma_rate_rad_s",
        unit: "rad/s",
        lower: 3e-4,
        upper: 3e-3,
        fd_step: 0.02,
        get: |d| d.ascent_gamma_rate_rad_s,
        set: |d, v| d.ascent_gamma_rate_rad_s = v,
    },
    DesignParam {
        name: "pullup_gamma_rate_rad_s",
        unit: "rad/s",
        lower: 2e-6,
        upper: 1e-4,
        fd_step: 0.01,
        get: |d| d.pullup_gamma_rate_rad_s,
        set: |d, v| d.pullup_gamma_rate_rad_s = v,
    },
    DesignParam {
        name: "mach_pull",
        unit: "-",
        lower: 12.0,
        upper: 17.0,
        fd_step: 0.01,
        get: |d| d.mach_pull,
        set: |d, v| d.mach_pull = v,
    },
    DesignParam {
        name: "thr",
        unit: "%",
        lower: 10.0,
        upper: 45.0,
        fd_step: 0.01,
        get: |d| d.thr,
        set: |d, v| d.thr = v,
    },
    DesignParam {
        name: "rocket_expansion_ratio",
        unit: "-",
        lower: 20.0,
        upper: 60.0,
        fd_step: 0.01,
        get: |d| d.rocket_expansion_ratio,
        set: |d, v| d.rocket_expansion_ratio = v,
    },
    DesignParam {
        name: "rocket_throat_area_m2",
        unit: "m^2",
        lower: 0.05,
        upper: 0.1,
        fd_step: 0.01,
        get: |d| d.rocket_throat_area_m2,
        set: |d, v| d.rocket_throat_area_m2 = v,
    },
    DesignParam {
        name: "turboramjet_inlet_area_m2",
        unit: "m^2",
        lower: 3.0,
        upper: 10.0,
        fd_step: 0.01,
        get: |d| d.turboramjet_inlet_area_m2,
        set: |d, v| d.turboramjet_inlet_area_m2 = v,
    },
    DesignParam {
        name: "ramscramjet_inlet_area_m2",
        unit: "m^2",
        lower: 16.0,
        upper: 24.0,
        fd_step: 0.01,
        get: |d| d.ramscramjet_inlet_area_m2,
        set: |d, v| d.ramscramjet_inlet_area_m2 = v,
    },
];

/// The design parameters in Table 1 order, with their optimizer ranges and FD steps.
pub const DESIGN_PARAMS: [DesignParam; N] = match LIST.first_chunk::<N>() {
    Some(list) => *list,
    // Not reached: N is the length of LIST.
    None => [LIST[0]; N],
};

/// Scaled design vector of `d` (see the module documentation).
pub fn scale(d: &DesignParameters) -> [f64; N] {
    let mut x = [0.0; N];
    for (xi, p) in x.iter_mut().zip(&DESIGN_PARAMS) {
        *xi = (p.value(d) - p.lower) / (p.upper - p.lower);
    }
    x
}

/// The design of scaled vector `x` (`N` entries; missing entries keep `base`'s values).
pub fn unscale(x: &[f64], base: &DesignParameters) -> DesignParameters {
    let mut d = *base;
    for (p, xi) in DESIGN_PARAMS.iter().zip(x) {
        (p.set)(&mut d, p.lower + xi * (p.upper - p.lower));
    }
    d
}

/// Index and entry of the design parameter called `name`.
pub fn by_name(name: &str) -> Option<(usize, &'static DesignParam)> {
    DESIGN_PARAMS
        .iter()
        .enumerate()
        .find(|(_, p)| p.name == name)
}

/// The parameter names, in Table 1 order.
pub fn names() -> Vec<&'static str> {
    DESIGN_PARAMS.iter().map(|p| p.name).collect()
}

/// One row of a design table: a parameter's values in two designs.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignRow {
    /// Parameter name (the mission key).
    pub name: String,
    /// Unit of the values.
    pub unit: String,
    /// Value in the initial design, in `unit`.
    pub initial: f64,
    /// Value in the optimum, in `unit`.
    pub optimum: f64,
}

/// The design table of `initial` vs `optimum`, one row per parameter in Table 1 order.
pub fn design_rows(initial: &DesignParameters, optimum: &DesignParameters) -> Vec<DesignRow> {
    DESIGN_PARAMS
        .iter()
        .map(|p| DesignRow {
            name: p.name.to_string(),
            unit: p.unit.to_string(),
            initial: p.value(initial),
            optimum: p.value(optimum),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_ranges_contain_table_1() {
        let d = DesignParameters::TABLE_1;
        for (i, p) in DESIGN_PARAMS.iter().enumerate() {
            assert_eq!(by_name(p.name).map(|(j, _)| j), Some(i));
            assert!(p.lower < p.upper && p.fd_step > 0.0, "{}", p.name);
            let v = p.value(&d);
            assert!(p.lower <= v && v <= p.upper, "{} = {v}", p.name);
        }
    }

    #[test]
    fn get_and_set_address_the_same_field() {
        let d = DesignParameters::TABLE_1;
        for (i, p) in DESIGN_PARAMS.iter().enumerate() {
            let e = p.with(&d, -1.0);
            assert_eq!(p.value(&e), -1.0, "{}", p.name);
            for (j, q) in DESIGN_PARAMS.iter().enumerate() {
                if i != j {
                    assert_eq!(q.value(&e), q.value(&d), "{} touched {}", p.name, q.name);
                }
            }
        }
    }

    #[test]
    fn scale_and_unscale_match_the_formulas() {
        let d = DesignParameters::TABLE_1;
        let x = scale(&d);
        for (xi, p) in x.iter().zip(&DESIGN_PARAMS) {
            assert_eq!(*xi, p.scaled(p.value(&d)));
        }
        let e = unscale(&x, &d);
        for (xi, p) in x.iter().zip(&DESIGN_PARAMS) {
            assert_eq!(p.value(&e), p.lower + xi * (p.upper - p.lower));
        }
    }
}
