//! Inlet (additive/spillage) drag of the two air-breathing inlets, so that inlet area costs drag
//! as well as mass (issue 9).
//!
//! # Equations
//!
//! ```text
//! D_inlet = q·A_inlet·c_d,inlet(M)
//! running engine:   c_d = C_p,ramp(M)·max(0, 1 − CA(M))          (spilled capture fraction)
//! closed inlet:     c_d = c_closed·C_p,ramp(M)                    (faired-closed ramp, residual)
//! C_p,ramp(M) = r(M)·max(2·sin²θ, 2θ/sqrt(max(M² − 1, 0.44)))    θ = 10° compression ramp
//! r(M) = clamp((M − 1)/0.2, 0, 1)                                 (subsonic spill recovered)
//! ```
//!
//! The additive drag of a spilling supersonic inlet is the pressure on the stream tube that
//! does not enter, `D_add ≈ (p_s − p_0)·(A_c − A_0)` (Seddon & Goldsmith, *Intake
//! Aerodynamics*, 2nd ed. 1999, ch. 4; Heiser & Pratt, *Hypersonic Airbreathing Propulsion*,
//! AIAA 1994, §5.2 "additive drag"), i.e. the ramp pressure coefficient times the spilled
//! capture fraction `1 − A_0/A_c = 1 − CA`. The ramp pressure coefficient is the linear
//! (Ackeret) value, bounded below by the Newtonian one at hypersonic speed. Subsonic spillage
//! is largely recovered as lip suction (Seddon & Goldsmith), so the term fades in over M 1–1.2
//! (continuous in M). CA(M) is the GHAME engine deck's capture ratio at α = 0
//! (`SwaggyTyrion/CADAC`, `ghame3_prop_deck.asc`); where CA > 1 (forebody pre-compression at
//! hypersonic speed) nothing spills. A closed inlet is faired; `c_closed` = 0.1 is an estimate
//! of its residual step/gap drag (documented in docs/model.md as such).

use crate::math;

/// Compression-ramp deflection θ of the spillage model (rad): 10°.
pub const RAMP_ANGLE_RAD: f64 = 10.0 * core::f64::consts::PI / 180.0;
/// Residual drag of a closed (faired) inlet as a fraction of the ramp C_p (–), an estimate.
pub const CLOSED_INLET_FRACTION: f64 = 0.1;

/// GHAME capture ratio breakpoints: Mach (–).
const CA_MACH: [f64; 8] = [0.4, 0.8, 1.2, 2.0, 3.0, 6.0, 12.0, 24.0];
/// GHAME capture ratio CA = A_0/A_inlet at α = 0 (–).
const CA_VALUE: [f64; 8] = [1.188, 0.352, 0.240, 0.381, 0.683, 1.570, 2.973, 5.031];

/// GHAME capture ratio CA(M) (–), linear in Mach, clamped at the table ends.
pub fn capture_ratio(mach: f64) -> f64 {
    if mach.is_nan() || mach <= CA_MACH[0] {
        return CA_VALUE[0];
    }
    for i in 1..CA_MACH.len() {
        if mach <= CA_MACH[i] {
            let t = (mach - CA_MACH[i - 1]) / (CA_MACH[i] - CA_MACH[i - 1]);
            return CA_VALUE[i - 1] + t * (CA_VALUE[i] - CA_VALUE[i - 1]);
        }
    }
    CA_VALUE[CA_VALUE.len() - 1]
}

/// `sin θ` of the ramp angle (–): the value of `math::sin(RAMP_ANGLE_RAD)`, bit for bit (a unit
/// test checks it), kept as a constant so that the plant's hot path does not recompute it.
const SIN_RAMP_ANGLE: f64 = 0.173_648_177_666_930_33;

/// Ramp pressure coefficient C_p,ramp(M) (–), module docs; 0 below Mach 1.
pub fn ramp_pressure_coefficient(mach: f64) -> f64 {
    if mach.is_nan() || mach <= 1.0 {
        return 0.0;
    }
    let ramp_in = ((mach - 1.0) / 0.2).min(1.0);
    let s = SIN_RAMP_ANGLE;
    let linear = 2.0 * RAMP_ANGLE_RAD / math::sqrt((mach * mach - 1.0).max(0.44));
    ramp_in * linear.max(2.0 * s * s)
}

/// Inlet drag coefficient c_d,inlet(M) on the inlet area (–): spillage when `running`, the
/// closed-inlet residual otherwise (module docs).
pub fn inlet_drag_coefficient(mach: f64, running: bool) -> f64 {
    let cp = ramp_pressure_coefficient(mach);
    if running {
        cp * (1.0 - capture_ratio(mach)).max(0.0)
    } else {
        CLOSED_INLET_FRACTION * cp
    }
}

/// Mach number from which [`inlet_drag_coefficients`] takes its closed form (–): the ramp
/// C_p is the Newtonian floor `2·sin²θ` there (the Ackeret term, 0.0590 at M 6, is below the
/// floor's 0.0603 from M ≈ 5.87 on, [`newtonian_floor_mach`]) and the capture ratio is above 1
/// (1.570 at M 6, increasing), so the spillage is 0.
const CLOSED_FORM_MACH: f64 = 6.0;

/// [`inlet_drag_coefficient`] of two inlets at one Mach number, `running[i]` for each: the same
/// values bit for bit, with the ramp pressure coefficient and the capture ratio computed once
/// (and neither from [`CLOSED_FORM_MACH`] on, where they are the floor and 0: the same bits).
pub fn inlet_drag_coefficients(mach: f64, running: [bool; 2]) -> [f64; 2] {
    if mach >= CLOSED_FORM_MACH {
        let s = SIN_RAMP_ANGLE;
        let cp = 2.0 * s * s;
        return running.map(|on| if on { 0.0 } else { CLOSED_INLET_FRACTION * cp });
    }
    let cp = ramp_pressure_coefficient(mach);
    let spill = if running[0] || running[1] {
        cp * (1.0 - capture_ratio(mach)).max(0.0)
    } else {
        0.0
    };
    running.map(|on| {
        if on {
            spill
        } else {
            CLOSED_INLET_FRACTION * cp
        }
    })
}

/// Mach number above which the ramp pressure coefficient is the Newtonian floor `2·sin²θ` (–):
/// `2θ/sqrt(M² − 1) = 2·sin²θ` at `M = sqrt(1 + (θ/sin²θ)²)` ≈ 5.87.
pub fn newtonian_floor_mach() -> f64 {
    let s = math::sin(RAMP_ANGLE_RAD);
    let r = RAMP_ANGLE_RAD / (s * s);
    math::sqrt(1.0 + r * r)
}

/// Closed-inlet drag coefficient of the coast (–): `c_closed·2·sin²θ`, the value of
/// [`inlet_drag_coefficient`]`(M, false)` at every Mach above [`newtonian_floor_mach`]. The coast
/// after a rocket cut-off starts near orbital speed (M > 20) and stays hypersonic to the exit
/// altitude, so this constant is the plant's closed-inlet drag over the whole coast; the host
/// passes `Σ A_i/S` times it to the kernel's coast predictor
/// (`guidance_core::VehicleModel::coast_cd0_increment`).
pub fn closed_inlet_coast_coefficient() -> f64 {
    inlet_drag_coefficient(2.0 * newtonian_floor_mach(), false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_ramp_constant_is_libm_bit_for_bit() {
        assert_eq!(
            SIN_RAMP_ANGLE.to_bits(),
            math::sin(RAMP_ANGLE_RAD).to_bits()
        );
    }

    #[test]
    fn paired_coefficients_equal_single_ones() {
        let ends = [
            5.999_999_999,
            6.0,
            6.000_000_001,
            1e3,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        for mach in (0..4_000).map(|k| 0.01 * f64::from(k)).chain(ends) {
            for running in [[false, false], [true, false], [false, true], [true, true]] {
                let pair = inlet_drag_coefficients(mach, running);
                for (c, on) in pair.iter().zip(running) {
                    assert_eq!(c.to_bits(), inlet_drag_coefficient(mach, on).to_bits());
                }
            }
        }
    }

    #[test]
    fn capture_ratio_matches_ghame_and_clamps() {
        assert_eq!(capture_ratio(0.1), 1.188);
        assert_eq!(capture_ratio(3.0), 0.683);
        assert!((capture_ratio(2.5) - 0.532).abs() < 1e-12);
        assert_eq!(capture_ratio(40.0), 5.031);
        assert_eq!(capture_ratio(f64::NAN), 1.188);
    }

    #[test]
    fn drag_coefficient_is_continuous_and_bounded() {
        assert_eq!(inlet_drag_coefficient(0.8, true), 0.0);
        assert_eq!(inlet_drag_coefficient(1.0, true), 0.0);
        // M 2: Ackeret 2θ/sqrt(3) = 0.2015, spill 1 − 0.381.
        let c = inlet_drag_coefficient(2.0, true);
        assert!((c - 0.201_533 * 0.619).abs() < 1e-4, "{c}");
        // Hypersonic, CA > 1: no spill; closed inlet: Newtonian floor × 0.1.
        assert_eq!(inlet_drag_coefficient(10.0, true), 0.0);
        let s = math::sin(RAMP_ANGLE_RAD);
        assert!((inlet_drag_coefficient(20.0, false) - 0.2 * s * s).abs() < 1e-12);
        // The coast constant is the closed-inlet coefficient at every hypersonic Mach.
        let m_n = newtonian_floor_mach();
        assert!((m_n - 5.874).abs() < 1e-3, "{m_n}");
        let c_coast = closed_inlet_coast_coefficient();
        assert!((c_coast - 0.2 * s * s).abs() < 1e-15);
        for i in 0..=200 {
            let m = m_n + 1e-9 + 0.1 * f64::from(i);
            assert_eq!(inlet_drag_coefficient(m, false), c_coast, "M {m}");
        }
        assert!(inlet_drag_coefficient(m_n - 0.5, false) > c_coast);
        let mut prev = inlet_drag_coefficient(1.0, true);
        for i in 1..=400 {
            let c = inlet_drag_coefficient(1.0 + 0.001 * f64::from(i), true);
            assert!((c - prev).abs() < 0.01 && c.is_finite());
            prev = c;
        }
    }
}
