//! The plant: the truth vehicle, its typed state and its equations of motion, integrated by RK4.
//!
//! # State
//!
//! [`PlantState`] `= (V, γ, h, x, m, m_LH2, m_LOX, I, Δv_eff)`: speed relative to the atmosphere
//! \[m/s\], flight-path angle \[rad\], altitude \[m\], ground range \[m\], mass \[kg\], LH2 and LOX
//! consumed \[kg\], total impulse delivered \[N·s\], effective velocity increment
//! `Δv_eff = ∫(T·cosα − D)/m dt` \[m/s\]. The same struct holds the time derivative (each field
//! per second).
//!
//! # Equations
//!
//! V̇ and γ̇ are [`guidance_core::model::rates`] — the kernel's own point-mass equations (Vinh,
//! equatorial, eastward, rotating spherical Earth, inverse-square gravity) — evaluated with the
//! *truth* forces of the [`TruthVehicle`] at full air-breathing throttle factor (φ = 1, the
//! commanded throttles being already in the engine thrusts):
//!
//! ```text
//! air:     US76 (crate::physics::atmosphere) at h → ρ, p, a;  q = ½ρV², M = V/a
//! aero:    CL = cla0 + cla·α_deg;  CD = k_D·(cd0 + ckk·(CL − cl0)²);  L = qS·CL, D = qS·CD
//! air-breathers: T_i = φ_i·C_T,i(M)·(M·a_ref/V)·q·A_i;  ṁ_i = T_i/(g0·Isp_i(M)·r_I(φ_i, x₁))  (LH2)
//!          (C_T referred to the local speed, guidance_core::model::local_speed_factor;
//!          r_I = guidance_core::model::isp_throttle_ratio, the lean-burning Isp gain of the ideal
//!          ramjet cycle, x₁ = f_st·h_PR/(c_p·T_t0), T_t0 = T(h)·(1 + 0.2·M²) from US76)
//! inlets:  CD += Σ_i c_d,inlet,i(M)·A_i/S       (additive/spillage drag, crate::physics::inlet)
//! rocket:  F(p) and ṁ from the nozzle relations (crate::physics::rocket);
//!          ṁ_LH2 = ṁ/(1+OF), ṁ_LOX = ṁ·OF/(1+OF)
//! forces:  ForceModel { S, T_ab = T_trj + T_sj, T_rk }, rates(·, α, φ = 1) → V̇, γ̇, L, D, T
//! dh/dt = V·sinγ,  dx/dt = V·cosγ·R_E/r,  r = R_E + h
//! dm/dt = −(ṁ_trj + ṁ_sj + ṁ_rk),  dI/dt = T,  dΔv_eff/dt = (T·cosα − D)/m
//! load factor n = (L·cosα + D·sinα)/(m·g0)      (aerodynamic normal force)
//! ```
//!
//! (The drag factor k_D and the C_T/Isp calibration factors are already applied to the truth
//! tables by the mission layer.)
//!
//! # Integration
//!
//! Classical fourth-order Runge–Kutta with the command held over the step:
//! `y₁ = y + (h/6)·(k₁ + 2k₂ + 2k₃ + k₄)`, `k₂ = f(y + ½h·k₁)`, `k₃ = f(y + ½h·k₂)`,
//! `k₄ = f(y + h·k₃)`, written field by field over [`PlantState`] (deterministic: the same
//! operations in the same order on every platform).

use crate::math;
use crate::physics::atmosphere::{us76, AirState};
use crate::physics::inlet::inlet_drag_coefficients;
use crate::physics::rocket::RocketPerformance;
use crate::physics::truth::TruthModel;
use guidance_core::model::{
    heat_release_parameter, isp_throttle_ratio, local_speed_factor, rates_with_trig,
    stagnation_temperature_k, AeroCoefficients, FlightCondition, ForceModel, GammaTrig,
    OnboardTables,
};
use guidance_core::table::Cursor;
use guidance_core::{Command, Planet};

/// The plant state (module docs); also its time derivative, each field per second.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantState {
    /// Speed relative to the atmosphere V, m/s.
    pub speed_m_s: f64,
    /// Flight-path angle γ, rad.
    pub gamma_rad: f64,
    /// Altitude h, m.
    pub altitude_m: f64,
    /// Ground range x, m.
    pub range_m: f64,
    /// Mass m, kg.
    pub mass_kg: f64,
    /// LH2 consumed, kg.
    pub lh2_used_kg: f64,
    /// LOX consumed, kg.
    pub lox_used_kg: f64,
    /// Total impulse delivered I, N·s.
    pub impulse_n_s: f64,
    /// Effective velocity increment Δv_eff = ∫(T·cosα − D)/m dt, m/s.
    pub effective_dv_m_s: f64,
}

impl PlantState {
    /// Number of components.
    pub const LEN: usize = 9;

    /// The components in declaration order.
    pub fn to_array(&self) -> [f64; Self::LEN] {
        [
            self.speed_m_s,
            self.gamma_rad,
            self.altitude_m,
            self.range_m,
            self.mass_kg,
            self.lh2_used_kg,
            self.lox_used_kg,
            self.impulse_n_s,
            self.effective_dv_m_s,
        ]
    }

    /// From the components in declaration order.
    pub fn from_array(a: [f64; Self::LEN]) -> Self {
        let [speed_m_s, gamma_rad, altitude_m, range_m, mass_kg, lh2_used_kg, lox_used_kg, impulse_n_s, effective_dv_m_s] =
            a;
        Self {
            speed_m_s,
            gamma_rad,
            altitude_m,
            range_m,
            mass_kg,
            lh2_used_kg,
            lox_used_kg,
            impulse_n_s,
            effective_dv_m_s,
        }
    }

    /// The take-off state: speed (m/s), flight-path angle (rad), altitude (m) and mass (kg), the
    /// range and every consumed/accumulated quantity zero.
    pub fn initial(speed_m_s: f64, gamma_rad: f64, altitude_m: f64, mass_kg: f64) -> Self {
        Self {
            speed_m_s,
            gamma_rad,
            altitude_m,
            mass_kg,
            ..Self::default()
        }
    }

    /// True if every component is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    fn zip_with(&self, other: &Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.to_array(), other.to_array());
        Self::from_array(core::array::from_fn(|i| f(a[i], b[i])))
    }

    /// `self + h·k`, component by component (`y[i] + h * k[i]`).
    pub fn add_scaled(&self, k: &Self, h: f64) -> Self {
        self.zip_with(k, |y, k| y + h * k)
    }

    /// `self + k`, component by component.
    pub fn add(&self, k: &Self) -> Self {
        self.zip_with(k, |y, k| y + k)
    }
}

/// The truth vehicle the plant flies: the sized geometry and engines (not the flight software's
/// model of them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthVehicle {
    /// Aerodynamic reference area S, m².
    pub reference_area_m2: f64,
    /// Turboramjet inlet (capture) area, all units, m².
    pub turboramjet_inlet_area_m2: f64,
    /// Ram/scramjet inlet (cowl) area, all units, m².
    pub ramscramjet_inlet_area_m2: f64,
    /// The rocket, design point solved.
    pub rocket: RocketPerformance,
}

/// Forces and flows at one state under one command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantEval {
    /// Time derivative of the state (each field per second).
    pub rates: PlantState,
    /// Dynamic pressure, Pa.
    pub q_pa: f64,
    /// Mach number [-].
    pub mach: f64,
    /// Turboramjet thrust, N.
    pub turboramjet_thrust_n: f64,
    /// Ram/scramjet thrust, N.
    pub ramscramjet_thrust_n: f64,
    /// Rocket thrust, N.
    pub rocket_thrust_n: f64,
    /// Aerodynamic load factor n = (L·cosα + D·sinα)/(m·g0) [-].
    pub load_factor: f64,
}

/// `sin α` and `cos α` of a command's angle of attack, computed once per command (the command is
/// held over a step, so every RK4 stage shares them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaTrig {
    /// sin α [-].
    pub sin: f64,
    /// cos α [-].
    pub cos: f64,
}

impl AlphaTrig {
    /// `(sin α, cos α)` of `c.alpha_rad` through [`crate::math`].
    pub fn of(c: &Command) -> Self {
        let (sin, cos) = math::sin_cos(c.alpha_rad);
        Self { sin, cos }
    }
}

/// The plant: truth vehicle, truth tables (calibrated) and planet, with remembered table brackets.
#[derive(Debug, Clone)]
pub struct Plant<'a> {
    vehicle: &'a TruthVehicle,
    tables: &'a OnboardTables,
    planet: &'a Planet,
    truth: Option<&'a TruthModel>,
    aero_cursor: Cursor,
    trj_cursor: Cursor,
    sj_cursor: Cursor,
}

impl<'a> Plant<'a> {
    /// A plant flying `vehicle` through `tables` (truth, calibrated) around `planet`.
    pub fn new(vehicle: &'a TruthVehicle, tables: &'a OnboardTables, planet: &'a Planet) -> Self {
        Self {
            vehicle,
            tables,
            planet,
            truth: None,
            aero_cursor: Cursor::new(),
            trj_cursor: Cursor::new(),
            sj_cursor: Cursor::new(),
        }
    }

    /// The same plant flying the dispersed truth `truth` ([`crate::physics::truth`]): air,
    /// aerodynamics, engines and wind differ from the nominal models; `None` is the nominal plant.
    pub fn with_truth(mut self, truth: Option<&'a TruthModel>) -> Self {
        self.truth = truth;
        self
    }

    /// The truth air at altitude `h_m`: US76, or its dispersed version.
    pub fn air(&self, h_m: f64) -> AirState {
        match self.truth {
            Some(t) => t.air(h_m),
            None => us76(h_m),
        }
    }

    /// Forces, flows and the state derivative at `y` under command `c` (module docs).
    pub fn eval(&mut self, y: &PlantState, c: &Command) -> PlantEval {
        let air = self.air(y.altitude_m);
        self.eval_with(y, c, &air, AlphaTrig::of(c))
    }

    /// [`Plant::eval`] with the truth air state at `y`'s altitude ([`Plant::air`]`(y.altitude_m)`:
    /// US76 or its dispersed version, which the caller already has) and the command's [`AlphaTrig`]: the same operations, bit for bit.
    ///
    /// Always inlined: in the RK4 stages, which keep only the rates, the compiler drops the
    /// unused outputs (load factor, peaks); the same operations on what is kept, so the same bits.
    #[inline(always)]
    pub fn eval_with(
        &mut self,
        y: &PlantState,
        c: &Command,
        air: &AirState,
        trig: AlphaTrig,
    ) -> PlantEval {
        let veh = self.vehicle;
        let p = self.planet;
        let (v, gamma, h, m) = (y.speed_m_s, y.gamma_rad, y.altitude_m, y.mass_kg);
        let q = 0.5 * air.density_kg_m3 * v * v;
        let mach = v / air.speed_of_sound_m_s;
        let a_row = self.tables.aero.lookup(&mut self.aero_cursor, mach).values;
        let mut aero = AeroCoefficients::from_row(a_row);
        if let Some(t) = self.truth {
            // Dispersed lift and drag (CL and CD scaled as wholes: cla0, cla; cd0, ckk).
            let (kl, kd) = t.aero_factors(mach);
            aero.cla0 *= kl;
            aero.cla_per_rad *= kl;
            aero.cd0 *= kd;
            aero.ckk *= kd;
        }
        // Inlet additive/spillage drag as a zero-lift drag increment on the reference area.
        let trj_on = c.turboramjet_throttle > 0.0;
        let sj_on = c.ramscramjet_throttle > 0.0;
        // (A vehicle with no reference area carries no aerodynamic force at all.)
        if veh.reference_area_m2 > 0.0 {
            let [cd_trj, cd_sj] = inlet_drag_coefficients(mach, [trj_on, sj_on]);
            aero.cd0 += (cd_trj * veh.turboramjet_inlet_area_m2
                + cd_sj * veh.ramscramjet_inlet_area_m2)
                / veh.reference_area_m2;
        }
        let k_v = local_speed_factor(mach, v);
        let x1 = heat_release_parameter(stagnation_temperature_k(air.temperature_k, mach));
        let (t_trj, mdot_trj) = if c.turboramjet_throttle > 0.0 {
            let r = self
                .tables
                .turboramjet
                .lookup(&mut self.trj_cursor, mach)
                .values;
            let mut t = c.turboramjet_throttle * r[0] * k_v * q * veh.turboramjet_inlet_area_m2;
            let mut isp = r[1] * isp_throttle_ratio(c.turboramjet_throttle, x1);
            if let Some(d) = self.truth {
                t *= d.dispersion().turboramjet_thrust_factor;
                isp *= d.dispersion().turboramjet_isp_factor;
            }
            (t, t / (p.g0_m_s2 * isp))
        } else {
            (0.0, 0.0)
        };
        let (t_sj, mdot_sj) = if c.ramscramjet_throttle > 0.0 {
            let r = self
                .tables
                .ramscramjet
                .lookup(&mut self.sj_cursor, mach)
                .values;
            let mut t = c.ramscramjet_throttle * r[0] * k_v * q * veh.ramscramjet_inlet_area_m2;
            let mut isp = r[1] * isp_throttle_ratio(c.ramscramjet_throttle, x1);
            if let Some(d) = self.truth {
                t *= d.dispersion().ramscramjet_thrust_factor;
                isp *= d.dispersion().ramscramjet_isp_factor;
            }
            (t, t / (p.g0_m_s2 * isp))
        } else {
            (0.0, 0.0)
        };
        let (t_rk, mdot_rk) = if c.rocket_on {
            match self.truth {
                Some(t) => (
                    veh.rocket.thrust_n(air.pressure_pa) * t.dispersion().rocket_thrust_factor,
                    veh.rocket.mass_flow_kg_s * t.dispersion().rocket_thrust_factor
                        / t.dispersion().rocket_isp_factor,
                ),
                None => (
                    veh.rocket.thrust_n(air.pressure_pa),
                    veh.rocket.mass_flow_kg_s,
                ),
            }
        } else {
            (0.0, 0.0)
        };
        let of = veh.rocket.engine.mixture_ratio;
        let r = p.radius_m + h;
        let fc = FlightCondition {
            speed_m_s: v,
            gamma_rad: gamma,
            radius_m: r,
            mass_kg: m,
            q_pa: q,
            mu_m3_s2: p.mu_m3_s2,
            omega_rad_s: p.omega_rad_s,
        };
        // φ = 1: the throttles are already in the engine thrusts; 1·x is exact and
        // (T_trj + T_sj) + T_rk is the association of the total thrust.
        let fm = ForceModel {
            aero,
            reference_area_m2: veh.reference_area_m2,
            ab_full_thrust_n: t_trj + t_sj,
            rocket_thrust_n: t_rk,
        };
        // sin/cos of γ once for the rates and ḣ, sin/cos of α from the step's command (the same
        // libm calls on the same angles: the bits of `rates`).
        let gt = GammaTrig::of(gamma);
        let eom = rates_with_trig(&fc, &fm, c.alpha_rad, 1.0, gt, trig.sin, trig.cos);
        let (thrust, lift, drag) = (eom.thrust_n, eom.lift_n, eom.drag_n);
        let (sa, ca) = (trig.sin, trig.cos);
        let (sg, cg) = (gt.sin, gt.cos);
        let mdot = mdot_trj + mdot_sj + mdot_rk;
        let (mut v_dot, mut gamma_dot, mut range_dot) =
            (eom.v_dot_m_s2, eom.gamma_dot_rad_s, v * cg * p.radius_m / r);
        if let Some(d) = self.truth {
            // Wind W(h) along track: the air-relative equations in a moving air mass.
            let (w, dw_dh) = d.wind(h);
            if w != 0.0 || dw_dh != 0.0 {
                let h_dot = v * sg;
                v_dot -= dw_dh * h_dot * cg;
                gamma_dot += dw_dh * h_dot * sg / v;
                range_dot += w * p.radius_m / r;
            }
        }
        PlantEval {
            rates: PlantState {
                speed_m_s: v_dot,
                gamma_rad: gamma_dot,
                altitude_m: v * sg,
                range_m: range_dot,
                mass_kg: -mdot,
                lh2_used_kg: mdot_trj + mdot_sj + mdot_rk / (1.0 + of),
                lox_used_kg: mdot_rk * of / (1.0 + of),
                impulse_n_s: thrust,
                effective_dv_m_s: (thrust * ca - drag) / m,
            },
            q_pa: q,
            mach,
            turboramjet_thrust_n: t_trj,
            ramscramjet_thrust_n: t_sj,
            rocket_thrust_n: t_rk,
            load_factor: (lift * ca + drag * sa) / (m * p.g0_m_s2),
        }
    }

    /// One classical RK4 step of length `h` s from `y` with command `c` held (module docs).
    pub fn rk4(&mut self, y: &PlantState, c: &Command, h: f64) -> PlantState {
        let trig = AlphaTrig::of(c);
        let air = self.air(y.altitude_m);
        let k1 = self.eval_with(y, c, &air, trig).rates;
        self.rk4_from(y, c, h, &k1, trig)
    }

    /// [`Plant::rk4`] with its first stage `k1` (the rates of [`Plant::eval`] at `y` under `c`)
    /// and the command's [`AlphaTrig`] given: a caller that has evaluated the plant at `y`
    /// already (the flight loop, every trial step of the burnout bisection from one `y`) saves one
    /// evaluation per step; the result is bit for bit the one of [`Plant::rk4`].
    pub fn rk4_from(
        &mut self,
        y: &PlantState,
        c: &Command,
        h: f64,
        k1: &PlantState,
        trig: AlphaTrig,
    ) -> PlantState {
        let k1 = *k1;
        let y2 = y.add_scaled(&k1, 0.5 * h);
        let air = self.air(y2.altitude_m);
        let k2 = self.eval_with(&y2, c, &air, trig).rates;
        let y3 = y.add_scaled(&k2, 0.5 * h);
        let air = self.air(y3.altitude_m);
        let k3 = self.eval_with(&y3, c, &air, trig).rates;
        let y4 = y.add_scaled(&k3, h);
        let air = self.air(y4.altitude_m);
        let k4 = self.eval_with(&y4, c, &air, trig).rates;
        // (k1 + 2·k2 + 2·k3 + k4), left to right, then y + (h/6)·sum.
        let sum = k1.add_scaled(&k2, 2.0).add_scaled(&k3, 2.0).add(&k4);
        y.add_scaled(&sum, h / 6.0)
    }
}

/// Osculating apogee altitude (m) of a plant state around `planet`.
pub fn apogee_altitude_m(y: &PlantState, planet: &Planet) -> f64 {
    let r = planet.radius_m + y.altitude_m;
    guidance_core::orbit::apogee_radius_m(
        y.speed_m_s,
        y.gamma_rad,
        r,
        planet.omega_rad_s,
        planet.mu_m3_s2,
    ) - planet.radius_m
}

#[cfg(test)]
mod tests;
