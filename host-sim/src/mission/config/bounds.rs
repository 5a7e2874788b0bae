//! The bounds of every mission value (issue 10) and the kernel's own configuration check run at
//! load time, so that every rejection is a config error naming the key (exit 2, nothing
//! written); and the concise number format of the messages.

use super::{FileError, Mission, MissionError};

/// Largest number of guidance periods in `max_flight_time_s` (keeps the tick count, a `u64`,
/// far from overflow and the `--out` trajectory bounded).
pub const MAX_GUIDANCE_TICKS: f64 = 1e7;

/// Least height of the target orbit above the coast exit altitude, m (the apogee must be reached
/// on a Kepler arc that starts at the exit).
pub const COAST_EXIT_MARGIN_M: f64 = 20_000.0;

/// A number for a message: the shortest round-trip decimal for ordinary magnitudes, scientific
/// notation (`1e300`, `4e-320`) for huge and tiny ones, so no message holds 300 digits.
pub fn concise(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// "a number in [lo, hi]" with concise bounds.
pub(super) fn in_range(lo: f64, hi: f64) -> String {
    format!("a number in [{}, {}]", concise(lo), concise(hi))
}

/// The mission key behind a field of the kernel's configuration.
fn kernel_field_key(field: &str) -> &'static str {
    match field {
        "q_cruise_pa" => "design.q_cruise_pa",
        "ascent_gamma_rate_rad_s" => "design.ascent_gamma_rate_rad_s",
        "pullup_gamma_rate_rad_s" => "design.pullup_gamma_rate_rad_s",
        "mach_pull" => "design.mach_pull",
        "thr" => "design.thr",
        "rocket_expansion_ratio" => "design.rocket_expansion_ratio",
        "rocket_throat_area_m2" | "rocket_vacuum_thrust_n" => "design.rocket_throat_area_m2",
        "rocket_exit_area_m2" => "rocket.thrust_efficiency",
        "turboramjet_inlet_area_m2" => "design.turboramjet_inlet_area_m2",
        "ramscramjet_inlet_area_m2" => "design.ramscramjet_inlet_area_m2",
        "reference_area_m2" => "vehicle.initial_scale",
        "tau_q_s" => "law.tau_q_s",
        "q_dot_max_pa_s" => "law.q_dot_max_pa_s",
        "tau_gamma_s" => "law.tau_gamma_s",
        "gamma_q_max_rad" => "law.gamma_q_max_deg",
        "mach_switch" => "law.mach_switch",
        "q_ab_min_pa" => "law.q_ab_min_pa",
        "mach_ab_max" => "law.mach_ab_max",
        "alpha_min_rad" => "law.alpha_min_deg",
        "alpha_max_rad" => "law.alpha_max_deg",
        "phi_min" => "law.phi_min",
        "tau_gamma_track_s" => "law.tau_gamma_track_s",
        "tau_gamma_dot_bias_s" => "law.tau_gamma_dot_bias_s",
        "pu_gain_late" => "law.pu_gain_late",
        "pu_gain_early" => "law.pu_gain_early",
        "pu_lh2_fraction_at_pull" => "law.pu_lh2_fraction_at_pull",
        "pu_lh2_fraction_per_mach" => "law.pu_lh2_fraction_per_mach",
        "pu_mach_shift_max" => "law.pu_mach_shift_max",
        "tau_v_dot_bias_s" => "law.tau_v_dot_bias_s",
        "pitch_hold_min_rad" => "law.pitch_hold_min_deg",
        "cruise_accel_mach_exponent" => "law.cruise_accel_mach_exponent",
        "guidance_period_s" => "mission.guidance_period_s",
        "target_orbit_altitude_m" => "mission.target_orbit_altitude_m",
        _ => "mission",
    }
}

impl Mission {
    /// Upper and lower bounds on every value (issue 10): each value a finite number in a range
    /// wide enough for any sensible vehicle and narrow enough that no product or tick count
    /// overflows (`max_flight_time_s / guidance_period_s ≤` [`MAX_GUIDANCE_TICKS`]).
    pub(super) fn validate_bounds(&self, file: &str) -> Result<(), MissionError> {
        let bad = |key: &str, value: f64, expected: String| {
            MissionError::from(FileError::Invalid {
                file: file.to_string(),
                key: key.to_string(),
                value: concise(value),
                expected,
            })
        };
        let m = &self.mission;
        let d = &self.design;
        let l = &self.law;
        let v = &self.vehicle;
        let r = &self.rocket;
        let p = &self.propellant;
        let lim = &self.limits;
        let bounds: [(&str, f64, f64, f64); 37] = [
            ("mission.guidance_period_s", m.guidance_period_s, 0.01, 5.0),
            ("mission.togw_kg", m.togw_kg, 1_000.0, 1e7),
            // The coast predictor's US76 profiles end at 120 km; below 80 km is not a coast.
            (
                "mission.coast_exit_altitude_m",
                m.coast_exit_altitude_m,
                80_000.0,
                120_000.0,
            ),
            ("mission.max_flight_time_s", m.max_flight_time_s, 1.0, 1e5),
            (
                "mission.target_orbit_altitude_m",
                m.target_orbit_altitude_m,
                80_000.0,
                2_000_000.0,
            ),
            (
                "mission.initial_speed_m_s",
                m.initial_speed_m_s,
                1.0,
                5_000.0,
            ),
            ("design.mach_pull", d.mach_pull, 0.5, 30.0),
            ("design.thr", d.thr, 0.01, 1e4),
            (
                "design.rocket_expansion_ratio",
                d.rocket_expansion_ratio,
                1.0,
                1e3,
            ),
            (
                "design.rocket_throat_area_m2",
                d.rocket_throat_area_m2,
                1e-4,
                100.0,
            ),
            (
                "design.turboramjet_inlet_area_m2",
                d.turboramjet_inlet_area_m2,
                1e-3,
                1e4,
            ),
            (
                "design.ramscramjet_inlet_area_m2",
                d.ramscramjet_inlet_area_m2,
                1e-3,
                1e4,
            ),
            ("law.tau_q_s", l.tau_q_s, 0.1, 1e5),
            ("law.q_dot_max_pa_s", l.q_dot_max_pa_s, 0.1, 1e6),
            ("law.tau_gamma_s", l.tau_gamma_s, 0.1, 1e5),
            ("law.gamma_q_max_deg", l.gamma_q_max_deg, 0.1, 90.0),
            ("law.mach_switch", l.mach_switch, 0.1, 30.0),
            ("law.mach_ab_max", l.mach_ab_max, 0.1, 50.0),
            ("vehicle.reference_length_m", v.reference_length_m, 1.0, 1e3),
            (
                "vehicle.reference_volume_m3",
                v.reference_volume_m3,
                1.0,
                1e7,
            ),
            (
                "vehicle.reference_wetted_area_m2",
                v.reference_wetted_area_m2,
                1.0,
                1e6,
            ),
            (
                "vehicle.reference_aero_area_m2",
                v.reference_aero_area_m2,
                1.0,
                1e6,
            ),
            (
                "vehicle.lh2_volume_fraction",
                v.lh2_volume_fraction,
                1e-3,
                0.95,
            ),
            (
                "vehicle.lox_volume_fraction",
                v.lox_volume_fraction,
                1e-3,
                0.95,
            ),
            (
                "vehicle.ultimate_load_factor",
                v.ultimate_load_factor,
                0.5,
                20.0,
            ),
            ("vehicle.initial_scale", v.initial_scale, 0.05, 20.0),
            (
                "vehicle.scramjet_module_aspect_ratio",
                v.scramjet_module_aspect_ratio,
                0.05,
                100.0,
            ),
            (
                "rocket.chamber_pressure_pa",
                r.chamber_pressure_pa,
                1e5,
                1e8,
            ),
            ("rocket.c_star_m_s", r.c_star_m_s, 100.0, 1e4),
            ("rocket.thrust_efficiency", r.thrust_efficiency, 0.1, 1.0),
            ("rocket.mixture_ratio", r.mixture_ratio, 0.1, 50.0),
            (
                "propellant.lh2_density_kg_m3",
                p.lh2_density_kg_m3,
                1.0,
                2_000.0,
            ),
            (
                "propellant.lox_density_kg_m3",
                p.lox_density_kg_m3,
                1.0,
                5_000.0,
            ),
            (
                "limits.max_dynamic_pressure_pa",
                lim.max_dynamic_pressure_pa,
                100.0,
                1e7,
            ),
            ("limits.max_load_factor", lim.max_load_factor, 0.1, 100.0),
            ("limits.max_alpha_deg", lim.max_alpha_deg, 0.1, 90.0),
            ("sizing.tolerance", self.sizing.tolerance, 1e-15, 0.1),
        ];
        for (k, x, lo, hi) in bounds {
            if !(x.is_finite() && x >= lo && x <= hi) {
                return Err(bad(k, x, in_range(lo, hi)));
            }
        }
        // Every value above is finite here.
        if m.max_flight_time_s / m.guidance_period_s > MAX_GUIDANCE_TICKS {
            return Err(bad(
                "mission.max_flight_time_s",
                m.max_flight_time_s,
                format!(
                    "at most {} guidance periods ({} s each)",
                    concise(MAX_GUIDANCE_TICKS),
                    concise(m.guidance_period_s)
                ),
            ));
        }
        // The target apogee must lie above the coast exit: a lower one can never be predicted
        // (the predictor stops at the exit) and the plant coast would never leave the air.
        if m.target_orbit_altitude_m < m.coast_exit_altitude_m + COAST_EXIT_MARGIN_M {
            return Err(bad(
                "mission.target_orbit_altitude_m",
                m.target_orbit_altitude_m,
                format!(
                    "at least {} m above mission.coast_exit_altitude_m = {}",
                    concise(COAST_EXIT_MARGIN_M),
                    concise(m.coast_exit_altitude_m)
                ),
            ));
        }
        if l.alpha_max_deg - l.alpha_min_deg < 0.1 {
            return Err(bad(
                "law.alpha_max_deg",
                l.alpha_max_deg,
                format!(
                    "at least 0.1 deg above law.alpha_min_deg = {}",
                    concise(l.alpha_min_deg)
                ),
            ));
        }
        for (k, n) in [
            ("vehicle.turboramjet_count", v.turboramjet_count),
            ("vehicle.scramjet_count", v.scramjet_count),
        ] {
            if n > 100 {
                return Err(bad(k, f64::from(n), "an integer in [1, 100]".to_string()));
            }
        }
        Ok(())
    }

    /// The kernel's own check ([`guidance_core::GuidanceConfig::validate`]) of the configuration
    /// this mission gives it at `vehicle.initial_scale`, run here so that a rejection is a config
    /// error naming the mission key (the bounds above should make it unreachable).
    pub(super) fn validate_kernel_config(&self, file: &str) -> Result<(), MissionError> {
        let s = self.vehicle.initial_scale;
        let rocket = crate::physics::rocket::RocketPerformance::new(
            crate::mission::evaluate::rocket_engine(self),
        );
        let config = guidance_core::GuidanceConfig {
            design: self.design_parameters(),
            vehicle: guidance_core::VehicleModel {
                reference_area_m2: self.vehicle.reference_aero_area_m2 * s * s,
                rocket_vacuum_thrust_n: rocket.vacuum_thrust_n,
                rocket_exit_area_m2: rocket.engine.thrust_efficiency * rocket.exit_area_m2,
                turboramjet_ct_factor: 1.0,
                ramscramjet_ct_factor: 1.0,
                coast_cd0_increment: 0.0,
            },
            law: self.law_parameters(),
            planet: guidance_core::Planet::EARTH,
        };
        config.validate().map_err(|e| FileError::Invalid {
            file: file.to_string(),
            key: kernel_field_key(e.field).to_string(),
            value: "(as given)".to_string(),
            expected: format!(
                "a value the guidance kernel accepts (its `{}`: {})",
                e.field, e.expected
            ),
        })?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn concise_keeps_ordinary_numbers_and_shortens_huge_and_tiny_ones() {
        assert_eq!(concise(0.2), "0.2");
        assert_eq!(concise(416000.0), "416000");
        assert_eq!(concise(1e300), "1e300");
        assert_eq!(concise(-4e18), "-4e18");
        assert_eq!(concise(1e-300), "1e-300");
        assert_eq!(concise(f64::NAN), "NaN");
    }

    #[test]
    fn the_reference_mission_is_inside_every_bound_and_the_kernel_accepts_it() {
        let m = Mission::reference().unwrap();
        m.validate_bounds("ref").unwrap();
        m.validate_kernel_config("ref").unwrap();
    }
}
