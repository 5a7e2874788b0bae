//! Dry-mass estimate of the accelerator from HASA weight-estimating relationships (WERs).
//!
//! The relations are those of HASA, the Hypersonic Aerospace Sizing Analysis (Harloff &
//! Berkowitz, NASA CR-182226, 1988; NTRS 19890005736), as carried by its public ports, plus a
//! LOX-tank density from Akin's mass estimating relations (University of Maryland, ENAE 791,
//! "Mass Estimating Relations"). They are written for the paper's vehicle: a wingless lifting-body
//! accelerator with horizontal take-off, turboramjets, dual-mode ram/scramjets and one LOX/LH2
//! rocket.
//!
//! # Units
//!
//! The public API is SI (kg, m, m², m³, Pa, N, kg/s). HASA is fitted in lb, ft, ft², ft³, psf,
//! lbf, lb/s, and its power-law exponents make it valid only in those units, so [`estimate`]
//! converts every input with the named constants of this module ([`LB_PER_KG`], [`FT_PER_M`],
//! ...), evaluates each relation in its original units in its own small function, and converts
//! the resulting weight back to kg.
//!
//! # Decisions on the open points of the public ports
//!
//! * **TPS area.** The ports disagree on which area the insulation unit weight multiplies. Here
//!   it is the caller's [`WeightInputs::tps_area_m2`] (the area actually protected) times the
//!   unit mass [`WeightFactors::tps_unit_mass_kg_m2`] (default 2.0 lb/ft², within HASA's
//!   1.5–3.0 lb/ft² range; 3.0 is the Shuttle average).
//! * **Scramjet mass per inlet area (issue 9).** HASA's height-only relation makes a wider inlet
//!   almost free (at a fixed module count the height grows only as √A). The dual-mode modules
//!   of a lifting-body accelerator are sized in height by the forebody boundary layer and
//!   compression and added side by side in width, so their mass grows with the inlet (cowl)
//!   area: `m_sj = σ_sj·A_inlet`. The default σ_sj is HASA's relation evaluated at the
//!   reference module (H = 1.414 m, width/height 4, 8 m² per module): 228.1 kg/m² (HASA over
//!   1–2 m modules gives 171–294 kg/m², the credible band of `physics::credible`).
//! * **Rocket at a realistic T/W (issue 9).** HASA's `0.00766·T + 0.00033·T·√ε + 130·N`
//!   (T/W ≈ 117 at this size) is replaced by a thrust-to-weight relation plus an areal nozzle:
//!   `m_rk = F_vac/(g0·(T/W)_core) + σ_noz·ε·A_t`. `(T/W)_core` is the engine without its
//!   nozzle extension/plug; σ_noz the regeneratively cooled extension (or linear plug) mass per
//!   m² of exit area (order 100–200 kg/m², engine data). The whole engine's T/W
//!   (`physics::credible`) must sit in 50–75 (RS-25 ≈ 73 at Pc 20.6 MPa).
//! * **Scramjet height unit.** `N·(87.5·H_sj − 850)` is evaluated with `H_sj` in **inches**. With
//!   feet a module of any plausible size comes out negative (1.6 m = 5.25 ft gives
//!   87.5·5.25 − 850 = −391 lb) and only an engine over 9.7 ft (3 m) high weighs anything at
//!   all; with inches a 1.6 m (63 in) module weighs 4,662 lb (2.1 t), a plausible figure. The
//!   per-module value is floored at zero (modules under 850/87.5 = 9.7 in would otherwise be
//!   negative).
//! * **Equipment.** The ports carry an equipment relation with a visible typo that cannot be
//!   repaired without the original report. It is **omitted**: no equipment item appears in
//!   [`DryMassBreakdown`], and any allowance for it belongs to the calibration or margins decided
//!   elsewhere.
//! * **Ramjet.** HASA's separate ramjet relation (`0.01·T`) is not used: the turboramjet relation
//!   covers the turboramjets' ramjet mode and the dual-mode ram/scramjets use the scramjet
//!   relation.
//! * **Lifting body.** There is no wing or tail. Hydraulics use the body wetted area as the
//!   control-surface-area term and the body length alone (no span term); landing gear and
//!   avionics/electrical use TOGW (horizontal take-off).
//!
//! Every item has a multiplicative technology/calibration factor in [`WeightFactors`]. All
//! defaults are 1.0 (uncalibrated HASA); the calibration itself is decided elsewhere.
//!
//! Inputs are expected positive and finite (engine counts may be zero, which removes that
//! engine's mass and its share of the thrust structure). A non-positive body length or volume
//! gives non-finite results.

use crate::math;

/// Pounds (avoirdupois) per kilogram (lb/kg).
pub const LB_PER_KG: f64 = 2.204_622_62;
/// Feet per metre (ft/m).
pub const FT_PER_M: f64 = 3.280_839_90;
/// Square feet per square metre (ft²/m²).
pub const FT2_PER_M2: f64 = FT_PER_M * FT_PER_M;
/// Cubic feet per cubic metre (ft³/m³).
pub const FT3_PER_M3: f64 = FT2_PER_M2 * FT_PER_M;
/// Inches per metre (in/m).
pub const IN_PER_M: f64 = 12.0 * FT_PER_M;
/// Newtons per pound-force (N/lbf).
pub const N_PER_LBF: f64 = 4.448_221_615_260_5;
/// Pounds-force per newton (lbf/N).
pub const LBF_PER_N: f64 = 1.0 / N_PER_LBF;
/// Pounds-force per square foot per pascal (psf/Pa).
pub const PSF_PER_PA: f64 = LBF_PER_N / FT2_PER_M2;
/// (lb/s) per (kg/s): mass-flow conversion, equal to [`LB_PER_KG`].
pub const LB_S_PER_KG_S: f64 = LB_PER_KG;
/// (lb/ft²) per (kg/m²): areal-density conversion.
pub const LB_FT2_PER_KG_M2: f64 = LB_PER_KG / FT2_PER_M2;
/// (lb/ft³) per (kg/m³): density conversion.
pub const LB_FT3_PER_KG_M3: f64 = LB_PER_KG / FT3_PER_M3;

/// Volumetric efficiency η_vol used in HASA's equivalent body diameter (–).
const ETA_VOL: f64 = 0.7;
/// HASA technology (mass) factor `mf` of the public ports (–).
const HASA_MF: f64 = 1.12;
/// Default TPS unit weight in HASA units (lb/ft²).
const TPS_UNIT_WEIGHT_LB_FT2: f64 = 2.0;
/// HASA default LH2 tank weight per unit of tank volume (lb/ft³).
const LH2_TANK_LB_FT3: f64 = 1.0;
/// Default LOX tank mass per unit of tank volume (kg/m³), mid-range of Akin's 9–12 kg/m³.
const LOX_TANK_KG_M3: f64 = 11.0;

/// Vehicle data the relations need, in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightInputs {
    /// Take-off gross weight, as a mass (kg).
    pub togw_kg: f64,
    /// Body length (m).
    pub body_length_m: f64,
    /// Total internal body volume (m³).
    pub body_volume_m3: f64,
    /// Total body wetted area (m²).
    pub wetted_area_m2: f64,
    /// Area protected by the thermal protection system (m²).
    pub tps_area_m2: f64,
    /// Design maximum dynamic pressure (Pa).
    pub q_max_pa: f64,
    /// Ultimate load factor, e.g. 1.5 × limit load factor (–).
    pub ultimate_load_factor: f64,
    /// LH2 tank volume (m³).
    pub lh2_volume_m3: f64,
    /// LOX tank volume (m³).
    pub lox_volume_m3: f64,
    /// Number of turboramjets (–).
    pub turboramjet_count: u32,
    /// Design air mass flow of one turboramjet (kg/s).
    pub turboramjet_airflow_kg_s: f64,
    /// Total maximum thrust of all turboramjets (N).
    pub turboramjet_thrust_n: f64,
    /// Number of ram/scramjet modules (–).
    pub scramjet_count: u32,
    /// Total ram/scramjet inlet (cowl) area, all modules (m²).
    pub scramjet_inlet_area_m2: f64,
    /// Total maximum thrust of all ram/scramjet modules (N).
    pub scramjet_thrust_n: f64,
    /// Number of rocket engines (–).
    pub rocket_count: u32,
    /// Total vacuum thrust of the vehicle's rocket engines (N).
    pub rocket_vacuum_thrust_n: f64,
    /// Rocket nozzle (or plug) exit area ε·A_t, all engines (m²).
    pub rocket_exit_area_m2: f64,
}

/// Technology/calibration factors and unit masses.
///
/// Each `*_factor` multiplies the HASA value of one item (dimensionless, default 1.0 =
/// uncalibrated HASA). The unit masses and `mf` are HASA's own parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightFactors {
    /// Multiplier on the body structure (–).
    pub body_structure_factor: f64,
    /// Multiplier on the thermal protection system (–).
    pub tps_factor: f64,
    /// Multiplier on the LH2 tank (–).
    pub lh2_tank_factor: f64,
    /// Multiplier on the LOX tank (–).
    pub lox_tank_factor: f64,
    /// Multiplier on the turboramjets (–).
    pub turboramjets_factor: f64,
    /// Multiplier on the ram/scramjets (–).
    pub scramjets_factor: f64,
    /// Multiplier on the rocket engine(s) (–).
    pub rocket_factor: f64,
    /// Multiplier on the thrust structure (–).
    pub thrust_structure_factor: f64,
    /// Multiplier on the landing gear (–).
    pub landing_gear_factor: f64,
    /// Multiplier on the hydraulics (–).
    pub hydraulics_factor: f64,
    /// Multiplier on the avionics (–).
    pub avionics_factor: f64,
    /// Multiplier on the electrical power system (–).
    pub electrical_factor: f64,
    /// TPS mass per unit of protected area (kg/m²). Default 2.0 lb/ft² ≈ 9.765 kg/m²
    /// (HASA range 1.5–3.0 lb/ft²).
    pub tps_unit_mass_kg_m2: f64,
    /// LH2 tank mass per unit of tank volume (kg/m³). Default HASA's 1.0 lb/ft³ ≈ 16.018 kg/m³.
    pub lh2_tank_kg_per_m3: f64,
    /// LOX tank mass per unit of tank volume (kg/m³). Default 11 kg/m³ (Akin, ENAE 791:
    /// about 9–12 kg/m³).
    pub lox_tank_kg_per_m3: f64,
    /// HASA technology (mass) factor `mf` of the body-structure relation (–). Default 1.12.
    pub mf: f64,
    /// Ram/scramjet mass per m² of inlet area (kg/m²). Default HASA at the reference module,
    /// ≈ 228.1 kg/m² (module docs).
    pub scramjet_kg_per_inlet_m2: f64,
    /// Rocket thrust-to-weight without the nozzle extension, F_vac/(m·g0) (–). Default 75.
    pub rocket_core_thrust_to_weight: f64,
    /// Nozzle extension/plug mass per m² of exit area (kg/m²). Default 150.
    pub nozzle_kg_per_exit_m2: f64,
}

/// Sutton–Graves stagnation-point convective heating constant for Earth air, k in
/// `q̇ = k·sqrt(ρ/R_n)·V³` (kg^0.5/m; Sutton & Graves, NASA TR R-376, 1971).
pub const SUTTON_GRAVES_K: f64 = 1.7415e-4;
/// Reference nose radius of the heat-load proxy (m).
pub const PROXY_NOSE_RADIUS_M: f64 = 1.0;

/// Stagnation heat flux proxy (W/m²) at dynamic pressure `q_pa` and speed `v_m_s`:
/// `q̇ = k·sqrt(ρ/R_n)·V³ = k·sqrt(2q/R_n)·V²` (ρ = 2q/V²), R_n = 1 m; 0 for non-positive input.
pub fn stagnation_heat_flux_w_m2(q_pa: f64, v_m_s: f64) -> f64 {
    if q_pa > 0.0 && v_m_s > 0.0 {
        SUTTON_GRAVES_K * math::sqrt(2.0 * q_pa / PROXY_NOSE_RADIUS_M) * v_m_s * v_m_s
    } else {
        0.0
    }
}

/// Standard gravity used to turn a thrust-to-weight ratio into a mass (m/s²).
pub const G0_M_S2: f64 = 9.806_65;
/// Reference ram/scramjet module height for the areal default (m).
const SJ_REF_HEIGHT_M: f64 = 1.414;
/// Reference ram/scramjet module width/height ratio for the areal default (–).
const SJ_REF_ASPECT: f64 = 4.0;

/// HASA's scramjet relation per m² of inlet at a module of height `h_m` and width/height ratio
/// `aspect` (kg/m²).
pub fn hasa_scramjet_kg_per_inlet_m2(h_m: f64, aspect: f64) -> f64 {
    scramjets_lb(1, h_m * IN_PER_M) / LB_PER_KG / (aspect * h_m * h_m)
}

impl Default for WeightFactors {
    /// All item factors 1.0; HASA's unit masses and `mf = 1.12`.
    fn default() -> Self {
        Self {
            body_structure_factor: 1.0,
            tps_factor: 1.0,
            lh2_tank_factor: 1.0,
            lox_tank_factor: 1.0,
            turboramjets_factor: 1.0,
            scramjets_factor: 1.0,
            rocket_factor: 1.0,
            thrust_structure_factor: 1.0,
            landing_gear_factor: 1.0,
            hydraulics_factor: 1.0,
            avionics_factor: 1.0,
            electrical_factor: 1.0,
            tps_unit_mass_kg_m2: TPS_UNIT_WEIGHT_LB_FT2 / LB_FT2_PER_KG_M2,
            lh2_tank_kg_per_m3: LH2_TANK_LB_FT3 / LB_FT3_PER_KG_M3,
            lox_tank_kg_per_m3: LOX_TANK_KG_M3,
            mf: HASA_MF,
            scramjet_kg_per_inlet_m2: hasa_scramjet_kg_per_inlet_m2(SJ_REF_HEIGHT_M, SJ_REF_ASPECT),
            rocket_core_thrust_to_weight: 75.0,
            nozzle_kg_per_exit_m2: 150.0,
        }
    }
}

/// Dry mass by item (kg), factors applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DryMassBreakdown {
    /// Body structure (kg).
    pub body_structure_kg: f64,
    /// Thermal protection system (kg).
    pub tps_kg: f64,
    /// LH2 tank (kg).
    pub lh2_tank_kg: f64,
    /// LOX tank (kg).
    pub lox_tank_kg: f64,
    /// All turboramjets (kg).
    pub turboramjets_kg: f64,
    /// All ram/scramjet modules (kg).
    pub scramjets_kg: f64,
    /// Rocket engine(s) (kg).
    pub rocket_kg: f64,
    /// Thrust structure, air-breathing and rocket (kg).
    pub thrust_structure_kg: f64,
    /// Landing gear (kg).
    pub landing_gear_kg: f64,
    /// Hydraulics (kg).
    pub hydraulics_kg: f64,
    /// Avionics (kg).
    pub avionics_kg: f64,
    /// Electrical power system (kg).
    pub electrical_kg: f64,
}

impl DryMassBreakdown {
    /// Total dry mass (kg): structure + TPS + tanks + engines + subsystems.
    pub fn total_kg(&self) -> f64 {
        self.structure_kg()
            + self.tps_kg
            + self.tanks_kg()
            + self.engines_kg()
            + self.subsystems_kg()
    }

    /// Structure (kg): body structure + thrust structure + landing gear (TPS not included).
    pub fn structure_kg(&self) -> f64 {
        self.body_structure_kg + self.thrust_structure_kg + self.landing_gear_kg
    }

    /// Propellant tanks (kg): LH2 tank + LOX tank.
    pub fn tanks_kg(&self) -> f64 {
        self.lh2_tank_kg + self.lox_tank_kg
    }

    /// Engines (kg): turboramjets + ram/scramjets + rocket.
    pub fn engines_kg(&self) -> f64 {
        self.turboramjets_kg + self.scramjets_kg + self.rocket_kg
    }

    /// Subsystems (kg): hydraulics + avionics + electrical.
    pub fn subsystems_kg(&self) -> f64 {
        self.hydraulics_kg + self.avionics_kg + self.electrical_kg
    }
}

/// Estimates the dry mass, item by item, of the vehicle described by `inputs` (SI), with the
/// technology/calibration `factors`. Returns masses in kg.
pub fn estimate(inputs: &WeightInputs, factors: &WeightFactors) -> DryMassBreakdown {
    // Inputs in HASA units.
    let w_g_lb = inputs.togw_kg * LB_PER_KG;
    let l_b_ft = inputs.body_length_m * FT_PER_M;
    let v_tot_ft3 = inputs.body_volume_m3 * FT3_PER_M3;
    let s_btot_ft2 = inputs.wetted_area_m2 * FT2_PER_M2;
    let s_tps_ft2 = inputs.tps_area_m2 * FT2_PER_M2;
    let q_max_psf = inputs.q_max_pa * PSF_PER_PA;
    let v_lh2_ft3 = inputs.lh2_volume_m3 * FT3_PER_M3;
    let v_lox_ft3 = inputs.lox_volume_m3 * FT3_PER_M3;
    let w_a_lb_s = inputs.turboramjet_airflow_kg_s * LB_S_PER_KG_S;
    let w_ins_lb_ft2 = factors.tps_unit_mass_kg_m2 * LB_FT2_PER_KG_M2;
    let rho_lh2_tank_lb_ft3 = factors.lh2_tank_kg_per_m3 * LB_FT3_PER_KG_M3;
    let rho_lox_tank_lb_ft3 = factors.lox_tank_kg_per_m3 * LB_FT3_PER_KG_M3;

    // Engines that are not fitted carry no thrust, hence no thrust structure.
    let thrust_if_fitted = |count: u32, thrust_n: f64| if count > 0 { thrust_n } else { 0.0 };
    let t_ab_lbf = (thrust_if_fitted(inputs.turboramjet_count, inputs.turboramjet_thrust_n)
        + thrust_if_fitted(inputs.scramjet_count, inputs.scramjet_thrust_n))
        * LBF_PER_N;
    let t_rk_lbf = thrust_if_fitted(inputs.rocket_count, inputs.rocket_vacuum_thrust_n) * LBF_PER_N;

    let kg = |weight_lb: f64, factor: f64| factor * weight_lb / LB_PER_KG;

    DryMassBreakdown {
        body_structure_kg: kg(
            body_structure_lb(
                l_b_ft,
                inputs.ultimate_load_factor,
                q_max_psf,
                s_btot_ft2,
                v_tot_ft3,
                factors.mf,
            ),
            factors.body_structure_factor,
        ),
        tps_kg: kg(tps_lb(w_ins_lb_ft2, s_tps_ft2), factors.tps_factor),
        lh2_tank_kg: kg(
            lh2_tank_lb(rho_lh2_tank_lb_ft3, v_lh2_ft3),
            factors.lh2_tank_factor,
        ),
        lox_tank_kg: kg(
            lox_tank_lb(rho_lox_tank_lb_ft3, v_lox_ft3),
            factors.lox_tank_factor,
        ),
        turboramjets_kg: kg(
            turboramjets_lb(inputs.turboramjet_count, w_a_lb_s),
            factors.turboramjets_factor,
        ),
        scramjets_kg: factors.scramjets_factor
            * if inputs.scramjet_count > 0 {
                factors.scramjet_kg_per_inlet_m2 * inputs.scramjet_inlet_area_m2
            } else {
                0.0
            },
        rocket_kg: factors.rocket_factor
            * rocket_kg(
                inputs.rocket_count,
                inputs.rocket_vacuum_thrust_n,
                inputs.rocket_exit_area_m2,
                factors.rocket_core_thrust_to_weight,
                factors.nozzle_kg_per_exit_m2,
            ),
        thrust_structure_kg: kg(
            thrust_structure_lb(t_ab_lbf, t_rk_lbf),
            factors.thrust_structure_factor,
        ),
        landing_gear_kg: kg(landing_gear_lb(w_g_lb), factors.landing_gear_factor),
        hydraulics_kg: kg(
            hydraulics_lb(s_btot_ft2, q_max_psf, l_b_ft),
            factors.hydraulics_factor,
        ),
        avionics_kg: kg(avionics_lb(w_g_lb), factors.avionics_factor),
        electrical_kg: kg(electrical_lb(w_g_lb, l_b_ft), factors.electrical_factor),
    }
}

/// Equivalent body diameter (ft): `Dbe = sqrt(4·Vtot / (π·Lb·η_vol))`, η_vol = 0.7, with
/// `Vtot` in ft³ and `Lb` in ft (HASA, Harloff & Berkowitz, NASA CR-182226, 1988).
fn body_equivalent_diameter_ft(v_tot_ft3: f64, l_b_ft: f64) -> f64 {
    math::sqrt(4.0 * v_tot_ft3 / (core::f64::consts::PI * l_b_ft * ETA_VOL))
}

/// Body structure (lb): `Wb = 0.341·mf·[(Lb·ULF/Dbe)^0.15 · Qmax^0.16 · Sbtot^1.05]`, with `Lb`
/// in ft, `Qmax` in psf, `Sbtot` (total body wetted area) in ft², `Dbe` from
/// [`body_equivalent_diameter_ft`] (HASA, Harloff & Berkowitz, NASA CR-182226, 1988).
fn body_structure_lb(
    l_b_ft: f64,
    ulf: f64,
    q_max_psf: f64,
    s_btot_ft2: f64,
    v_tot_ft3: f64,
    mf: f64,
) -> f64 {
    let d_be_ft = body_equivalent_diameter_ft(v_tot_ft3, l_b_ft);
    0.341
        * mf
        * (math::pow(l_b_ft * ulf / d_be_ft, 0.15)
            * math::pow(q_max_psf, 0.16)
            * math::pow(s_btot_ft2, 1.05))
}

/// Thermal protection system (lb): `Wtps = Wins·Stps`, `Wins` in lb/ft² (HASA: 1.5–3.0),
/// `Stps` the protected area in ft² (HASA, Harloff & Berkowitz, NASA CR-182226, 1988).
fn tps_lb(w_ins_lb_ft2: f64, s_tps_ft2: f64) -> f64 {
    w_ins_lb_ft2 * s_tps_ft2
}

/// LH2 tank (lb): `Wt = ρt·V`, `ρt` tank weight per volume in lb/ft³ (HASA default 1.0), `V` in
/// ft³ (HASA, Harloff & Berkowitz, NASA CR-182226, 1988).
fn lh2_tank_lb(rho_tank_lb_ft3: f64, v_ft3: f64) -> f64 {
    rho_tank_lb_ft3 * v_ft3
}

/// LOX tank (lb): `Wt = ρt·V`, `ρt` in lb/ft³, `V` in ft³; HASA takes the tank density as an
/// input, whose default here (11 kg/m³ ≈ 0.687 lb/ft³) comes from Akin's regressions of about
/// 9–12 kg of tank per m³ (Akin, UMd ENAE 791, "Mass Estimating Relations").
fn lox_tank_lb(rho_tank_lb_ft3: f64, v_ft3: f64) -> f64 {
    rho_tank_lb_ft3 * v_ft3
}

/// Landing gear (lb): `Wgear = 0.00916·Wg^1.124`, `Wg` the gross weight in lb (TOGW, horizontal
/// take-off) (HASA, Harloff & Berkowitz, NASA CR-182226, 1988).
fn landing_gear_lb(w_g_lb: f64) -> f64 {
    0.00916 * math::pow(w_g_lb, 1.124)
}

/// Thrust structure (lb): `Wts = (0.00625·T_ab + 69) + 0.0025·T_rk`, `T_ab` the total
/// air-breathing thrust and `T_rk` the rocket thrust, both in lbf (HASA, Harloff & Berkowitz,
/// NASA CR-182226, 1988). `T_ab` sums turboramjets and ram/scramjets (separate installations,
/// each with its own load path); the air-breathing term is dropped when `T_ab` is zero.
fn thrust_structure_lb(t_ab_lbf: f64, t_rk_lbf: f64) -> f64 {
    let air_breathing = if t_ab_lbf > 0.0 {
        0.00625 * t_ab_lbf + 69.0
    } else {
        0.0
    };
    air_breathing + 0.0025 * t_rk_lbf
}

/// Turboramjets (lb): `Wtrj = N·1782.63·exp(0.003·Wa)`, `Wa` the design airflow of one engine in
/// lb/s (HASA, Harloff & Berkowitz, NASA CR-182226, 1988).
fn turboramjets_lb(n: u32, w_a_lb_s: f64) -> f64 {
    f64::from(n) * 1782.63 * math::exp(0.003 * w_a_lb_s)
}

/// Ram/scramjets (lb): `Wsj = N·max(0, 87.5·H_sj − 850)`, `H_sj` the engine height of one module
/// in **inches** (see the module docs for why not feet) (HASA, Harloff & Berkowitz, NASA
/// CR-182226, 1988).
fn scramjets_lb(n: u32, h_sj_in: f64) -> f64 {
    f64::from(n) * (87.5 * h_sj_in - 850.0).max(0.0)
}

/// Rocket (kg): `m_rk = F_vac/(g0·(T/W)_core) + σ_noz·A_e`, `F_vac` the total vacuum thrust in
/// N, `A_e = ε·A_t` the exit area in m², σ_noz in kg/m²; zero when `N = 0` (module docs).
fn rocket_kg(n: u32, f_vac_n: f64, exit_area_m2: f64, tw_core: f64, nozzle_kg_m2: f64) -> f64 {
    if n == 0 {
        return 0.0;
    }
    f_vac_n / (G0_M_S2 * tw_core) + nozzle_kg_m2 * exit_area_m2
}

/// Hydraulics (lb): `Whydr = 2.64·[(S·Qmax/1000)^0.334 · Lb^0.5]`, `S` in ft² (for this lifting
/// body the body wetted area, in place of HASA's reference plus fin areas), `Qmax` in psf, `Lb`
/// in ft (no wing-span term) (HASA, Harloff & Berkowitz, NASA CR-182226, 1988).
fn hydraulics_lb(s_ft2: f64, q_max_psf: f64, l_b_ft: f64) -> f64 {
    2.64 * (math::pow(s_ft2 * q_max_psf / 1000.0, 0.334) * math::sqrt(l_b_ft))
}

/// Avionics (lb): `Wav = 66.37·Wgtot^0.361`, `Wgtot` the gross weight in lb (HASA, Harloff &
/// Berkowitz, NASA CR-182226, 1988).
fn avionics_lb(w_g_lb: f64) -> f64 {
    66.37 * math::pow(w_g_lb, 0.361)
}

/// Electrical power system (lb): `Wel = 1.167·Wgtot^0.5·Lb^0.25`, `Wgtot` in lb, `Lb` in ft
/// (HASA, Harloff & Berkowitz, NASA CR-182226, 1988).
fn electrical_lb(w_g_lb: f64, l_b_ft: f64) -> f64 {
    1.167 * math::sqrt(w_g_lb) * math::pow(l_b_ft, 0.25)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative closeness.
    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    /// Plausible reference case of the paper's optimum.
    fn reference() -> WeightInputs {
        WeightInputs {
            togw_kg: 416_000.0,
            body_length_m: 50.5,
            body_volume_m3: 4200.0,
            wetted_area_m2: 2300.0,
            tps_area_m2: 2300.0,
            q_max_pa: 90_000.0,
            ultimate_load_factor: 3.75,
            lh2_volume_m3: 2340.0,
            lox_volume_m3: 97.0,
            turboramjet_count: 8,
            turboramjet_airflow_kg_s: 274.0,
            turboramjet_thrust_n: 2.4e6,
            scramjet_count: 3,
            scramjet_inlet_area_m2: 24.0,
            scramjet_thrust_n: 2.0e6,
            rocket_count: 1,
            rocket_vacuum_thrust_n: 4.0e6,
            rocket_exit_area_m2: 6.0,
        }
    }

    /// A calibration that brings the reference case near the paper's dry-weight split
    /// (a suggestion only; defaults stay at 1.0).
    fn suggested_calibration() -> WeightFactors {
        let s = 0.39;
        let e = 0.80;
        WeightFactors {
            body_structure_factor: s,
            tps_factor: s,
            thrust_structure_factor: s,
            landing_gear_factor: s,
            hydraulics_factor: s,
            avionics_factor: s,
            electrical_factor: s,
            lh2_tank_factor: 1.04,
            turboramjets_factor: e,
            scramjets_factor: e,
            rocket_factor: e,
            ..WeightFactors::default()
        }
    }

    fn all_values(b: &DryMassBreakdown) -> [f64; 12] {
        [
            b.body_structure_kg,
            b.tps_kg,
            b.lh2_tank_kg,
            b.lox_tank_kg,
            b.turboramjets_kg,
            b.scramjets_kg,
            b.rocket_kg,
            b.thrust_structure_kg,
            b.landing_gear_kg,
            b.hydraulics_kg,
            b.avionics_kg,
            b.electrical_kg,
        ]
    }

    // ---- each relation in its original units against an independent value ----

    #[test]
    fn body_structure_relation() {
        // python3: D = sqrt(4*148000/(pi*165*0.7)) = 40.39195974821393
        //          0.341*1.12*((165*3.75/D)**0.15 * 1880**0.16 * 24750**1.05) = 78863.2488019005
        let d = body_equivalent_diameter_ft(148_000.0, 165.0);
        assert!(close(d, 40.391_959_748_213_93, 1e-12));
        // D² by plain arithmetic: 4·V/(π·L·0.7).
        assert!(close(
            d * d,
            4.0 * 148_000.0 / (core::f64::consts::PI * 165.0 * 0.7),
            1e-12
        ));
        let w = body_structure_lb(165.0, 3.75, 1880.0, 24_750.0, 148_000.0, 1.12);
        assert!(close(w, 78_863.248_801_900_5, 1e-10), "{w}");
    }

    #[test]
    fn tps_and_tank_relations() {
        // 2.0 lb/ft² × 24750 ft² = 49500 lb.
        assert!(close(tps_lb(2.0, 24_750.0), 49_500.0, 1e-15));
        // 1.0 lb/ft³ × 82600 ft³ = 82600 lb.
        assert!(close(lh2_tank_lb(1.0, 82_600.0), 82_600.0, 1e-15));
        // 0.7 lb/ft³ × 3400 ft³ = 2380 lb.
        assert!(close(lox_tank_lb(0.7, 3400.0), 2380.0, 1e-15));
    }

    #[test]
    fn landing_gear_relation() {
        // python3: 0.00916*917000**1.124 = 46089.14026274371
        assert!(close(
            landing_gear_lb(917_000.0),
            46_089.140_262_743_71,
            1e-10
        ));
    }

    #[test]
    fn thrust_structure_relation() {
        // 0.00625·989000 + 69 + 0.0025·899000 = 6181.25 + 69 + 2247.5 = 8497.75 lb.
        assert!(close(
            thrust_structure_lb(989_000.0, 899_000.0),
            8497.75,
            1e-14
        ));
        // No air-breathing thrust: rocket term only, 0.0025·899000 = 2247.5 lb.
        assert!(close(thrust_structure_lb(0.0, 899_000.0), 2247.5, 1e-14));
    }

    #[test]
    fn turboramjet_relation() {
        // python3: 8*1782.63*math.exp(0.003*600) = 86274.26447589161
        assert!(close(
            turboramjets_lb(8, 600.0),
            86_274.264_475_891_61,
            1e-12
        ));
        // Wa = 0: N·1782.63 exactly.
        assert!(close(turboramjets_lb(2, 0.0), 3565.26, 1e-15));
    }

    #[test]
    fn scramjet_relation_and_height_unit() {
        // 3·(87.5·63 − 850) = 3·4662.5 = 13987.5 lb.
        assert!(close(scramjets_lb(3, 63.0), 13_987.5, 1e-15));
        // 9 in: 787.5 − 850 < 0, floored at zero.
        assert_eq!(scramjets_lb(3, 9.0), 0.0);
        // Why inches: the same 1.6 m module read in feet (5.25 ft) would be negative before the
        // floor, 87.5·5.25 − 850 = −390.625 lb, i.e. a massless engine.
        let h_ft = 1.6 * FT_PER_M;
        assert!(87.5 * h_ft - 850.0 < 0.0);
        assert_eq!(scramjets_lb(3, h_ft), 0.0);
        // In inches it is 87.5·62.99 − 850 ≈ 4662 lb per module.
        let h_in = 1.6 * IN_PER_M;
        assert!(close(
            scramjets_lb(1, h_in),
            87.5 * 1.6 * 39.370_078_74 - 850.0,
            1e-8
        ));
    }

    #[test]
    fn rocket_relation() {
        // 4 MN at core T/W 75: 4e6/(9.80665·75) = 5438.5 kg, + 150 kg/m² × 6 m² = 900 kg.
        let m = rocket_kg(1, 4.0e6, 6.0, 75.0, 150.0);
        assert!(close(m, 4.0e6 / (9.806_65 * 75.0) + 900.0, 1e-14));
        assert_eq!(rocket_kg(0, 4.0e6, 6.0, 75.0, 150.0), 0.0);
        // HASA's scramjet relation per inlet area at the reference module: 228.1 kg/m².
        let a = hasa_scramjet_kg_per_inlet_m2(1.414, 4.0);
        assert!(close(a, 228.1, 0.002), "{a}");
        assert!(hasa_scramjet_kg_per_inlet_m2(1.0, 4.0) > hasa_scramjet_kg_per_inlet_m2(2.0, 4.0));
    }

    #[test]
    fn hydraulics_relation() {
        // python3: 2.64*((24750*1880/1000)**0.334 * 165**0.5) = 1228.4818332279278
        assert!(close(
            hydraulics_lb(24_750.0, 1880.0, 165.0),
            1_228.481_833_227_927_8,
            1e-12
        ));
    }

    #[test]
    fn avionics_relation() {
        // python3: 66.37*917000**0.361 = 9427.296096904805
        assert!(close(avionics_lb(917_000.0), 9_427.296_096_904_805, 1e-12));
    }

    #[test]
    fn electrical_relation() {
        // 1.167·sqrt(1e6)·16^0.25 = 1.167·1000·2 = 2334 lb.
        assert!(close(electrical_lb(1.0e6, 16.0), 2334.0, 1e-14));
    }

    // ---- units ----

    #[test]
    fn unit_conversion_round_trips() {
        // Independent definitions: 1 lb = 0.45359237 kg, 1 ft = 0.3048 m, 1 lbf = 4.4482216152605 N.
        assert!(close(LB_PER_KG * 0.453_592_37, 1.0, 1e-8));
        assert!(close(FT_PER_M * 0.3048, 1.0, 1e-8));
        assert!(close(IN_PER_M * 0.0254, 1.0, 1e-8));
        assert!(close(FT2_PER_M2 * 0.3048 * 0.3048, 1.0, 1e-8));
        assert!(close(FT3_PER_M3 * 0.3048 * 0.3048 * 0.3048, 1.0, 1e-8));
        // 1 psf = 4.4482216152605 / 0.09290304 = 47.880259 Pa.
        assert!(close(PSF_PER_PA * 47.880_259, 1.0, 1e-8));
        assert!(close(LBF_PER_N * N_PER_LBF, 1.0, 1e-15));
        // 1 lb/ft³ = 16.018463 kg/m³; 1 lb/ft² = 4.8824276 kg/m².
        assert!(close(1.0 / LB_FT3_PER_KG_M3, 16.018_463, 1e-7));
        assert!(close(1.0 / LB_FT2_PER_KG_M2, 4.882_427_6, 1e-7));
        // SI → HASA → SI round trips.
        for x in [1.0e-3, 0.7, 50.5, 4200.0, 416_000.0, 4.0e6] {
            assert!(close(x * LB_PER_KG / LB_PER_KG, x, 1e-15));
            assert!(close(x * FT_PER_M / FT_PER_M, x, 1e-15));
            assert!(close(x * FT3_PER_M3 / FT3_PER_M3, x, 1e-15));
            assert!(close(x * PSF_PER_PA / PSF_PER_PA, x, 1e-15));
            assert!(close(x * LBF_PER_N * N_PER_LBF, x, 1e-15));
        }
        // Through estimate(): a density-times-volume item comes back as SI density × SI volume.
        let b = estimate(&reference(), &WeightFactors::default());
        assert!(close(b.lox_tank_kg, 11.0 * 97.0, 1e-12));
        assert!(close(b.lh2_tank_kg, 2340.0 * 16.018_463, 1e-7));
        assert!(close(b.tps_kg, 2300.0 * 2.0 * 4.882_427_6, 1e-7));
    }

    #[test]
    fn defaults() {
        let f = WeightFactors::default();
        for x in [
            f.body_structure_factor,
            f.tps_factor,
            f.lh2_tank_factor,
            f.lox_tank_factor,
            f.turboramjets_factor,
            f.scramjets_factor,
            f.rocket_factor,
            f.thrust_structure_factor,
            f.landing_gear_factor,
            f.hydraulics_factor,
            f.avionics_factor,
            f.electrical_factor,
        ] {
            assert_eq!(x, 1.0);
        }
        assert_eq!(f.mf, 1.12);
        assert!(close(f.tps_unit_mass_kg_m2, 9.764_855, 1e-6));
        assert!(close(f.lh2_tank_kg_per_m3, 16.018_463, 1e-7));
        assert_eq!(f.lox_tank_kg_per_m3, 11.0);
    }

    // ---- estimate() ----

    #[test]
    fn estimate_matches_relations_in_original_units() {
        let i = reference();
        let b = estimate(&i, &WeightFactors::default());
        let l = 50.5 / 0.3048;
        let s = 2300.0 / (0.3048 * 0.3048);
        let v = 4200.0 / (0.3048 * 0.3048 * 0.3048);
        let q = 90_000.0 / 47.880_259;
        let wg = 416_000.0 / 0.453_592_37;
        let lb = 0.453_592_37;
        let body = body_structure_lb(l, 3.75, q, s, v, 1.12) * lb;
        assert!(close(b.body_structure_kg, body, 1e-7));
        assert!(close(b.landing_gear_kg, landing_gear_lb(wg) * lb, 1e-7));
        let w_a = 274.0 / 0.453_592_37;
        assert!(close(b.turboramjets_kg, turboramjets_lb(8, w_a) * lb, 1e-7));
        let t_ab = 4.4e6 / 4.448_221_615_260_5;
        let t_rk = 4.0e6 / 4.448_221_615_260_5;
        assert!(close(
            b.thrust_structure_kg,
            (0.00625 * t_ab + 69.0 + 0.0025 * t_rk) * lb,
            1e-7
        ));
        assert!(close(
            b.rocket_kg,
            4.0e6 / (9.806_65 * 75.0) + 150.0 * 6.0,
            1e-12
        ));
        assert!(close(
            b.scramjets_kg,
            24.0 * WeightFactors::default().scramjet_kg_per_inlet_m2,
            1e-12
        ));
    }

    #[test]
    fn factors_scale_their_item_only() {
        let i = reference();
        let base = estimate(&i, &WeightFactors::default());
        let f = WeightFactors {
            rocket_factor: 2.0,
            ..WeightFactors::default()
        };
        let b = estimate(&i, &f);
        assert!(close(b.rocket_kg, 2.0 * base.rocket_kg, 1e-15));
        assert_eq!(b.turboramjets_kg, base.turboramjets_kg);
        assert_eq!(b.thrust_structure_kg, base.thrust_structure_kg);
        // mf is linear in the body structure.
        let f = WeightFactors {
            mf: 2.24,
            ..WeightFactors::default()
        };
        assert!(close(
            estimate(&i, &f).body_structure_kg,
            2.0 * base.body_structure_kg,
            1e-14
        ));
    }

    #[test]
    fn groups_add_up() {
        let b = estimate(&reference(), &WeightFactors::default());
        let sum: f64 = all_values(&b).iter().sum();
        assert!(close(b.total_kg(), sum, 1e-14));
        assert!(close(
            b.structure_kg(),
            b.body_structure_kg + b.thrust_structure_kg + b.landing_gear_kg,
            1e-15
        ));
        assert!(close(
            b.engines_kg(),
            b.turboramjets_kg + b.scramjets_kg + b.rocket_kg,
            1e-15
        ));
        assert!(close(b.tanks_kg(), b.lh2_tank_kg + b.lox_tank_kg, 1e-15));
        assert!(close(
            b.subsystems_kg(),
            b.hydraulics_kg + b.avionics_kg + b.electrical_kg,
            1e-15
        ));
    }

    #[test]
    fn no_engines_no_engine_mass() {
        let i = WeightInputs {
            turboramjet_count: 0,
            scramjet_count: 0,
            rocket_count: 0,
            ..reference()
        };
        let b = estimate(&i, &WeightFactors::default());
        assert_eq!(b.engines_kg(), 0.0);
        assert_eq!(b.thrust_structure_kg, 0.0);
    }

    #[test]
    fn all_finite_and_positive_on_reference() {
        let b = estimate(&reference(), &WeightFactors::default());
        for x in all_values(&b) {
            assert!(x.is_finite() && x > 0.0, "{b:?}");
        }
        assert!(b.total_kg().is_finite());
    }

    #[test]
    fn monotonic_in_obvious_inputs() {
        let f = WeightFactors::default();
        let base = reference();
        let b0 = estimate(&base, &f);
        let up = |g: &dyn Fn(&mut WeightInputs)| {
            let mut i = base;
            g(&mut i);
            estimate(&i, &f)
        };
        let b = up(&|i| i.togw_kg *= 1.1);
        assert!(b.landing_gear_kg > b0.landing_gear_kg);
        assert!(b.avionics_kg > b0.avionics_kg);
        assert!(b.electrical_kg > b0.electrical_kg);
        let b = up(&|i| i.body_length_m *= 1.1);
        assert!(b.body_structure_kg > b0.body_structure_kg);
        assert!(b.hydraulics_kg > b0.hydraulics_kg);
        assert!(b.electrical_kg > b0.electrical_kg);
        let b = up(&|i| i.wetted_area_m2 *= 1.1);
        assert!(b.body_structure_kg > b0.body_structure_kg);
        assert!(b.hydraulics_kg > b0.hydraulics_kg);
        let b = up(&|i| i.q_max_pa *= 1.1);
        assert!(b.body_structure_kg > b0.body_structure_kg);
        assert!(b.hydraulics_kg > b0.hydraulics_kg);
        let b = up(&|i| i.ultimate_load_factor *= 1.1);
        assert!(b.body_structure_kg > b0.body_structure_kg);
        let b = up(&|i| i.tps_area_m2 *= 1.1);
        assert!(b.tps_kg > b0.tps_kg);
        let b = up(&|i| i.lh2_volume_m3 *= 1.1);
        assert!(b.lh2_tank_kg > b0.lh2_tank_kg);
        let b = up(&|i| i.lox_volume_m3 *= 1.1);
        assert!(b.lox_tank_kg > b0.lox_tank_kg);
        let b = up(&|i| i.turboramjet_airflow_kg_s *= 1.1);
        assert!(b.turboramjets_kg > b0.turboramjets_kg);
        let b = up(&|i| i.turboramjet_count += 1);
        assert!(b.turboramjets_kg > b0.turboramjets_kg);
        let b = up(&|i| i.turboramjet_thrust_n *= 1.1);
        assert!(b.thrust_structure_kg > b0.thrust_structure_kg);
        let b = up(&|i| i.scramjet_inlet_area_m2 *= 1.1);
        assert!(b.scramjets_kg > b0.scramjets_kg);
        // Areal relation: the same inlet area split into more modules weighs the same.
        let b = up(&|i| i.scramjet_count += 1);
        assert_eq!(b.scramjets_kg, b0.scramjets_kg);
        let b = up(&|i| i.scramjet_thrust_n *= 1.1);
        assert!(b.thrust_structure_kg > b0.thrust_structure_kg);
        let b = up(&|i| i.rocket_vacuum_thrust_n *= 1.1);
        assert!(b.rocket_kg > b0.rocket_kg);
        assert!(b.thrust_structure_kg > b0.thrust_structure_kg);
        let b = up(&|i| i.rocket_exit_area_m2 *= 1.1);
        assert!(b.rocket_kg > b0.rocket_kg);
        // Mass per thrust: splitting the same thrust over more engines weighs the same.
        let b = up(&|i| i.rocket_count += 1);
        assert_eq!(b.rocket_kg, b0.rocket_kg);
        // A fatter body of the same length and wetted area is relatively stiffer: lighter.
        let b = up(&|i| i.body_volume_m3 *= 1.1);
        assert!(b.body_structure_kg < b0.body_structure_kg);
        // Every factor raises the total.
        let b = estimate(
            &base,
            &WeightFactors {
                tps_unit_mass_kg_m2: 1.1 * f.tps_unit_mass_kg_m2,
                lh2_tank_kg_per_m3: 1.1 * f.lh2_tank_kg_per_m3,
                lox_tank_kg_per_m3: 1.1 * f.lox_tank_kg_per_m3,
                mf: 1.1 * f.mf,
                ..f
            },
        );
        assert!(b.tps_kg > b0.tps_kg && b.tanks_kg() > b0.tanks_kg());
        assert!(b.body_structure_kg > b0.body_structure_kg);
    }

    fn print_breakdown(title: &str, b: &DryMassBreakdown) {
        println!("{title}");
        let rows = [
            ("body structure", b.body_structure_kg),
            ("TPS", b.tps_kg),
            ("LH2 tank", b.lh2_tank_kg),
            ("LOX tank", b.lox_tank_kg),
            ("turboramjets", b.turboramjets_kg),
            ("ram/scramjets", b.scramjets_kg),
            ("rocket", b.rocket_kg),
            ("thrust structure", b.thrust_structure_kg),
            ("landing gear", b.landing_gear_kg),
            ("hydraulics", b.hydraulics_kg),
            ("avionics", b.avionics_kg),
            ("electrical", b.electrical_kg),
        ];
        for (name, kg) in rows {
            println!("  {name:<18} {kg:>10.0} kg");
        }
        println!(
            "  structure {:.0} + TPS {:.0} = {:.0} kg",
            b.structure_kg(),
            b.tps_kg,
            b.structure_kg() + b.tps_kg
        );
        println!("  tanks {:.0} kg", b.tanks_kg());
        println!("  engines {:.0} kg", b.engines_kg());
        println!("  subsystems {:.0} kg", b.subsystems_kg());
        println!("  total {:.0} kg (paper 115417 kg)", b.total_kg());
    }

    #[test]
    fn reference_case_breakdown() {
        let b = estimate(&reference(), &WeightFactors::default());
        print_breakdown("reference case, default (uncalibrated) factors:", &b);
        // Uncalibrated HASA lands at ≈ 178 t, ≈ 55% above the paper's 115.4 t, mostly in
        // structure, TPS and gear; the bound is a sanity check only.
        let t = b.total_kg();
        assert!((100_000.0..=250_000.0).contains(&t), "{t}");
        // Items the reference's plausibility estimates anticipate.
        assert!(close(b.lh2_tank_kg, 37_480.0, 0.01));
        assert!(close(b.turboramjets_kg, 39_600.0, 0.02));
        // Rocket at T/W 75 plus a 6 m² nozzle at 150 kg/m²: 5.44 + 0.90 t.
        assert!(close(b.rocket_kg, 6_338.5, 0.001));
    }

    #[test]
    fn suggested_calibration_reaches_paper_split() {
        let b = estimate(&reference(), &suggested_calibration());
        print_breakdown("reference case, suggested calibration:", &b);
        // Paper: dry 115,417 kg (±5%); structure+TPS ≈ 35 t, tanks ≈ 40 t, engines ≈ 40 t.
        assert!(close(b.total_kg(), 115_417.0, 0.05));
        assert!(close(
            b.structure_kg() + b.tps_kg + b.subsystems_kg(),
            35_000.0,
            0.05
        ));
        assert!(close(b.tanks_kg(), 40_000.0, 0.05));
        assert!(close(b.engines_kg(), 40_000.0, 0.05));
    }
}
