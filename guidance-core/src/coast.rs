//! Onboard coast predictor and the rocket cut-off predicate (project issue 9).
//!
//! After burnout the vehicle coasts, engines off, at the coast attitude [`coast_alpha_rad`]
//! (α = 0 clamped to the α limits: the vehicle flies its zero-α lift `CL0` and drag `CD(CL0)`),
//! through what is left of the atmosphere up to the exit altitude
//! [`LawParameters::coast_exit_altitude_m`] (120 km), then on its Kepler orbit. The cut-off must
//! aim so that the apogee *after* the drag loss is the target, so the kernel predicts that coast.
//!
//! # Predictor ([`predict`])
//!
//! Unpowered point-mass equations ([`crate::model::rates`] with zero thrust, the onboard aero
//! table at the coast α), mass constant, RK4 with the fixed step [`COAST_STEP_S`] for at most
//! [`COAST_MAX_STEPS`] steps, from the navigation state. The atmosphere is a locally exponential
//! one anchored on the navigation air data at the start (ρ0 and H0 measured) whose scale height
//! follows the standard's profile shape ([`STD_SCALE_HEIGHT_M`], the US76 density scale height
//! every 5 km from 20 to 120 km, piecewise linear, clamped outside); the speed of sound likewise
//! ([`STD_SPEED_OF_SOUND_M_S`]) for the Mach number of the aero lookup:
//!
//! ```text
//! ρ0 = 2·q/V²,  H(h) = H_std(h)·H0/H_std(h0),  H0 = nav.density_scale_height_m
//! d ln(ρ/ρ0)/dt = −ḣ/H(h)   (integrated with the state),  q = ½ρV²
//! a(h) = a_std(h)·a0/a_std(h0),  a0 = V0/M0,  M = V/a(h)  (aero table lookup)
//! ```
//!
//! (A single exponential with H0 — the first design — over-predicted the reference coast's drag
//! loss by about a quarter, 10 km of apogee: the scale height falls from 8.5 km at 55 km to
//! 5.5 km at 95 km; holding the speed of sound left another 1.5 km, through the table's
//! cd0(M). Scaling an onboard standard profile by measured air data is the usual
//! entry-guidance practice.)
//!
//! The integration stops at the first step end with `h ≥ h_exit` (the apogee is then the Kepler
//! apogee of that state, [`crate::orbit::apogee_radius_m`]), or when the vehicle falls back
//! (its Kepler apogee is below `h_exit`: it can no longer leave the atmosphere), or after the last
//! step; the last two report `exit_reached = false` and, as their "apogee", the last predicted
//! altitude (below the exit, so the cut-off never fires on them). A descending start (γ < 0) is integrated on
//! through perigee.
//!
//! # Cut-off predicate ([`cutoff`])
//!
//! Armed from rocket ignition (pull-up with the rocket lit, or orbit insertion). The vacuum apogee
//! of the state (the Kepler apogee, no drag) is computed every step; only when it is at or above
//! the target is the predictor run (so the nominal step cost stays one closed form), and the
//! cut-off fires when the predicted post-drag apogee is at or above the target:
//!
//! ```text
//! reached = r_a,vac − R_E ≥ h_target  ∧  h_a,pred ≥ h_target
//! ```
//!
//! The host (`host_sim::mission::flight`) locates the cut-off inside the guidance step with this
//! very function ([`Cutoff::reached`]). The kernel's own phase transition confirms it with
//! [`Cutoff::confirmed`], the same prediction against `h_target − ` [`CUTOFF_CONFIRM_BAND_M`]:
//! the tick after an in-step cut-off sees the coasting state, whose prediction equals the target
//! only to within the predictor's model noise (a few metres), and the dead band makes that tick
//! confirm it. A tick-level cut-off the band fires early costs at most that band of apogee.
//!
//! Totality: any input (NaN, inf) gives a finite or NaN prediction and a `false` predicate for
//! NaN; no allocation, no panic, fixed iteration bound.

use crate::config::{GuidanceConfig, LawParameters};
use crate::io::NavInput;
use crate::math;
use crate::model::{rates, AeroCoefficients, AeroTable, FlightCondition, ForceModel};
use crate::orbit;
use crate::table::Cursor;

/// Fixed integration step of the coast predictor, s.
pub const COAST_STEP_S: f64 = 2.0;
/// Largest number of predictor steps (bound on the predicted coast: 1024 s).
pub const COAST_MAX_STEPS: u32 = 512;
/// US76 density scale height at 20, 25, …, 120 km (m), the shape of the predictor's atmosphere.
pub const STD_SCALE_HEIGHT_M: [f64; 21] = [
    6382.0, 6350.0, 6503.0, 6469.0, 6858.0, 7248.0, 8047.0, 8459.0, 8026.0, 7591.0, 7156.0, 6633.0,
    6332.0, 6031.0, 5574.0, 5491.0, 5704.0, 5704.0, 6782.0, 6782.0, 9973.0,
];

/// US76 speed of sound at 20, 25, …, 120 km (m/s), the shape of the predictor's Mach profile.
pub const STD_SPEED_OF_SOUND_M_S: [f64; 21] = [
    295.1, 298.4, 301.7, 308.3, 317.2, 325.8, 329.8, 323.7, 315.1, 306.2, 297.1, 289.4, 282.5,
    275.5, 274.3, 276.3, 282.8, 300.9, 320.1, 357.8, 399.9,
];

/// [`STD_SCALE_HEIGHT_M`] at altitude `h_m` (m), piecewise linear, clamped outside 20–120 km.
pub fn std_scale_height_m(h_m: f64) -> f64 {
    std_profile(&STD_SCALE_HEIGHT_M, h_m)
}

/// [`STD_SPEED_OF_SOUND_M_S`] at altitude `h_m` (m), piecewise linear, clamped outside
/// 20–120 km.
pub fn std_speed_of_sound_m_s(h_m: f64) -> f64 {
    std_profile(&STD_SPEED_OF_SOUND_M_S, h_m)
}

/// A 5-km profile from 20 km at `h_m` (m), piecewise linear, clamped.
fn std_profile(table: &[f64; 21], h_m: f64) -> f64 {
    let x = (h_m - 20_000.0) / 5_000.0;
    let last = table.len() - 1;
    let x = if x.is_nan() || x < 0.0 {
        0.0
    } else if x > last as f64 {
        last as f64
    } else {
        x
    };
    let i = x as usize;
    let lo = table.get(i).copied().unwrap_or(1.0);
    let hi = table.get(i + 1).copied().unwrap_or(lo);
    lo + (hi - lo) * (x - i as f64)
}

/// Dead band of the kernel's cut-off confirmation below the target apogee, m (module docs).
pub const CUTOFF_CONFIRM_BAND_M: f64 = 50.0;

/// The coast attitude: α = 0 clamped to the law's α limits, rad.
pub fn coast_alpha_rad(law: &LawParameters) -> f64 {
    let (lo, hi) = (law.alpha_min_rad, law.alpha_max_rad);
    if 0.0 < lo {
        lo
    } else if 0.0 > hi {
        hi
    } else {
        0.0
    }
}

/// Result of [`predict`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoastPrediction {
    /// Predicted apogee altitude after the atmospheric coast (Kepler apogee of the state at the
    /// exit), m; when the exit is not reached, the last predicted altitude (below the exit).
    pub apogee_altitude_m: f64,
    /// Predicted velocity lost to drag, ∫D/m dt, m/s.
    pub drag_loss_m_s: f64,
    /// Predicted duration of the atmospheric coast, s.
    pub coast_time_s: f64,
    /// True if the predicted coast reached the exit altitude.
    pub exit_reached: bool,
}

/// Predicted coast state (V, γ, h, ln(ρ/ρ0)).
#[derive(Clone, Copy)]
struct Y {
    v: f64,
    g: f64,
    h: f64,
    l: f64,
}

/// Predict the unpowered coast from `nav` to the exit altitude (module docs); `cfg` gives the
/// planet, the reference area, the α limits and the exit altitude, `aero` the onboard table.
pub fn predict(nav: &NavInput, cfg: &GuidanceConfig, aero: &AeroTable) -> CoastPrediction {
    let planet = cfg.planet;
    let law = cfg.law;
    let exit = law.coast_exit_altitude_m;
    let alpha = coast_alpha_rad(&law);
    let v0 = nav.speed_m_s;
    let rho0 = 2.0 * nav.q_pa / (v0 * v0);
    let h_ratio = nav.density_scale_height_m / std_scale_height_m(nav.altitude_m);
    let a0 = if nav.mach > 1e-6 {
        v0 / nav.mach
    } else {
        300.0
    };
    let a_ratio = a0 / std_speed_of_sound_m_s(nav.altitude_m);
    let h0 = nav.altitude_m;
    let mut cursor = Cursor::new();
    let mut f = |y: &Y| -> (Y, f64) {
        let rho = rho0 * math::exp(y.l);
        let q = 0.5 * rho * y.v * y.v;
        let a = a_ratio * std_speed_of_sound_m_s(y.h);
        let row = aero.lookup(&mut cursor, y.v / a).values;
        let fc = FlightCondition {
            speed_m_s: y.v,
            gamma_rad: y.g,
            radius_m: planet.radius_m + y.h,
            mass_kg: nav.mass_kg,
            q_pa: q,
            mu_m3_s2: planet.mu_m3_s2,
            omega_rad_s: planet.omega_rad_s,
        };
        let fm = ForceModel {
            aero: AeroCoefficients::from_row(row),
            reference_area_m2: cfg.vehicle.reference_area_m2,
            ab_full_thrust_n: 0.0,
            rocket_thrust_n: 0.0,
        };
        let r = rates(&fc, &fm, alpha, 0.0);
        let h_dot = y.v * math::sin(y.g);
        let dy = Y {
            v: r.v_dot_m_s2,
            g: r.gamma_dot_rad_s,
            h: h_dot,
            l: -h_dot / (h_ratio * std_scale_height_m(y.h)),
        };
        (dy, r.drag_n / nav.mass_kg)
    };
    let add = |y: &Y, k: &Y, s: f64| Y {
        v: y.v + s * k.v,
        g: y.g + s * k.g,
        h: y.h + s * k.h,
        l: y.l + s * k.l,
    };
    let dt = COAST_STEP_S;
    let mut y = Y {
        v: v0,
        g: nav.gamma_rad,
        h: h0,
        l: 0.0,
    };
    let mut loss = 0.0;
    let mut time = 0.0;
    let mut exit_reached = y.h >= exit;
    let mut n = 0;
    while !exit_reached && n < COAST_MAX_STEPS {
        // Falls back: its Kepler apogee is below the exit (NaN stops too).
        let ra = orbit::apogee_radius_m(
            y.v,
            y.g,
            planet.radius_m + y.h,
            planet.omega_rad_s,
            planet.mu_m3_s2,
        );
        if !(ra - planet.radius_m >= exit) {
            break;
        }
        let (k1, d1) = f(&y);
        let (k2, d2) = f(&add(&y, &k1, 0.5 * dt));
        let (k3, d3) = f(&add(&y, &k2, 0.5 * dt));
        let (k4, d4) = f(&add(&y, &k3, dt));
        let sum = add(&add(&add(&k1, &k2, 2.0), &k3, 2.0), &k4, 1.0);
        y = add(&y, &sum, dt / 6.0);
        loss += (dt / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
        n += 1;
        time = f64::from(n) * dt;
        exit_reached = y.h >= exit;
    }
    let ra = orbit::apogee_radius_m(
        y.v,
        y.g,
        planet.radius_m + y.h,
        planet.omega_rad_s,
        planet.mu_m3_s2,
    );
    // A coast that does not leave the atmosphere within the bound reports the last altitude
    // (below the exit, so below any target above it): never a cut-off.
    let apogee = if exit_reached {
        ra - planet.radius_m
    } else if y.h < exit {
        y.h
    } else {
        exit
    };
    CoastPrediction {
        apogee_altitude_m: apogee,
        drag_loss_m_s: loss,
        coast_time_s: time,
        exit_reached,
    }
}

/// The cut-off predicate at one navigation state (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cutoff {
    /// Vacuum (Kepler) apogee altitude of the state, m.
    pub vacuum_apogee_altitude_m: f64,
    /// Predicted post-drag apogee altitude, m: the [`predict`] result when the vacuum apogee is at
    /// or above the target, else the vacuum apogee (the predictor is not run).
    pub predicted_apogee_altitude_m: f64,
    /// Target orbit altitude, m.
    pub target_altitude_m: f64,
}

impl Cutoff {
    /// The cut-off condition: vacuum and predicted apogee both at or above the target.
    pub fn reached(&self) -> bool {
        self.vacuum_apogee_altitude_m >= self.target_altitude_m
            && self.predicted_apogee_altitude_m >= self.target_altitude_m
    }
    /// The kernel's confirmation: as [`Cutoff::reached`] with the target lowered by
    /// [`CUTOFF_CONFIRM_BAND_M`].
    pub fn confirmed(&self) -> bool {
        let t = self.target_altitude_m - CUTOFF_CONFIRM_BAND_M;
        self.vacuum_apogee_altitude_m >= t && self.predicted_apogee_altitude_m >= t
    }
}

/// Evaluate the cut-off predicate at `nav` (the predictor only when the vacuum apogee is within
/// [`CUTOFF_CONFIRM_BAND_M`] of the target or above it).
pub fn cutoff(nav: &NavInput, cfg: &GuidanceConfig, aero: &AeroTable) -> Cutoff {
    let planet = cfg.planet;
    let target = cfg.law.target_orbit_altitude_m;
    let vac = orbit::apogee_radius_m(
        nav.speed_m_s,
        nav.gamma_rad,
        planet.radius_m + nav.altitude_m,
        planet.omega_rad_s,
        planet.mu_m3_s2,
    ) - planet.radius_m;
    let predicted = if vac >= target - CUTOFF_CONFIRM_BAND_M {
        predict(nav, cfg, aero).apogee_altitude_m
    } else {
        vac
    };
    Cutoff {
        vacuum_apogee_altitude_m: vac,
        predicted_apogee_altitude_m: predicted,
        target_altitude_m: target,
    }
}

#[cfg(test)]
mod tests;
