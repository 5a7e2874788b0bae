//! The physical figures a calibration implies, each with its credible band and source (issue 9).
//!
//! [`figures`] evaluates, from the mission as configured and its sized, flown vehicle
//! ([`crate::mission::evaluate::Evaluation`]), every figure the calibration factors put
//! somewhere physical, and compares each with its band (`/shared/reference/credible-ranges.md`,
//! sources in each [`Figure::source`]):
//!
//! ```text
//! L/D_max(M) = CL*/(cd0 + ckk·(CL* − cl0)²),  CL* = sqrt(cl0² + cd0/ckk)   (calibrated polar)
//!            ≤ 1.05·4(M + 3)/M  (Küchemann)         at every aero-table Mach ≥ 1
//!            3–4.5 subsonic (lifting bodies)        check only (not enforced), M < 1
//! turboramjet specific thrust  k_T·f_st·g0·Isp(M)   N·s/kg of captured air, max over M ≤ 3
//! turboramjet T/W              T_trj,max/(m_trj·g0)
//! scramjet Isp(M)              k_Isp·Isp(M), band linear in M from 3000–4000 s (M6) to
//!                              1000–1500 s (M15), at every table Mach in [6, 15]
//! scramjet φ at full throttle  k_T/k_Isp (fuel/air over stoichiometric) ≤ 1
//! rocket T/W                   F_vac/(m_rk·g0) (engine with its nozzle/plug)
//! nozzle areal mass, TPS areal mass, gear fraction m_gear/TOGW, subsystem WER factor,
//! body structure per wetted area, LH2/LOX tank kg per m³, tank volume / (need·(1+r)(1+u)/ρ)
//! ```
//!
//! A figure outside its band fails `tests/val_credible.rs` unless it is in [`EXCEPTIONS`], each
//! with its written physical argument (repeated in docs/model.md, "Credible figures").

use crate::mission::config::Mission;
use crate::mission::evaluate::{calibrated_tables, rocket_engine, tank_volume_m3, Evaluation};
use crate::physics::rocket::RocketPerformance;
use crate::physics::weights::G0_M_S2;
use guidance_core::model::OnboardTables;
use serde::Serialize;

/// Stoichiometric fuel/air ratio of hydrogen in air (–).
pub const F_ST_H2: f64 = 0.0292;

/// Where a figure stands against its band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Inside the band.
    In,
    /// Outside the band, not excepted: a failure.
    Out,
    /// Outside the band, in [`EXCEPTIONS`] with a written argument.
    Excepted,
    /// A documented check only (not enforced), inside or outside.
    Check,
}

/// One physical figure implied by the calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure {
    /// Name (unique; the key of [`EXCEPTIONS`]).
    pub name: String,
    /// Value, in `unit`.
    pub value: f64,
    /// Unit.
    pub unit: &'static str,
    /// Lower bound of the credible band, in `unit`.
    pub lower: f64,
    /// Upper bound of the credible band, in `unit`.
    pub upper: f64,
    /// Source of the band.
    pub source: &'static str,
    /// In, out, excepted or check-only.
    pub status: Status,
}

/// Figures allowed outside their band, each with its physical argument.
pub const EXCEPTIONS: &[(&str, &str)] = &[(
    "body structure per wetted area",
    "The LH2 tank is integral and load-bearing: its 16 kg/m³ (HASA) wall carries the body loads \
     over the tank section, so HASA's body-structure WER over the whole wetted area counts that \
     section twice. The tank section is ≈ 59% of the internal volume; crediting it leaves the \
     body-structure WER on the rest of the body, an areal figure on the whole wetted area of \
     ≈ 0.4 × HASA.",
)];

/// L/D_max of the polar `CD = cd0 + ckk·(CL − cl0)²` (–).
pub fn polar_ld_max(cd0: f64, cl0: f64, ckk: f64) -> f64 {
    let cl = crate::math::sqrt(cl0 * cl0 + cd0 / ckk);
    let d = cl - cl0;
    cl / (cd0 + ckk * d * d)
}

/// Küchemann's barrier 4(M + 3)/M (–).
pub fn kuchemann_ld(mach: f64) -> f64 {
    4.0 * (mach + 3.0) / mach
}

fn figure(
    name: String,
    value: f64,
    unit: &'static str,
    band: (f64, f64),
    source: &'static str,
    enforced: bool,
) -> Figure {
    let inside = value.is_finite() && value >= band.0 && value <= band.1;
    let status = if !enforced {
        Status::Check
    } else if inside {
        Status::In
    } else if EXCEPTIONS.iter().any(|(n, _)| *n == name) {
        Status::Excepted
    } else {
        Status::Out
    };
    Figure {
        name,
        value,
        unit,
        lower: band.0,
        upper: band.1,
        source,
        status,
    }
}

/// Every figure of `mission` calibrated as configured, with the raw tables `raw`, for its
/// evaluation `ev` (the sized, flown vehicle).
pub fn figures(mission: &Mission, raw: &OnboardTables, ev: &Evaluation) -> Vec<Figure> {
    let c = &mission.calibration;
    let t = calibrated_tables(mission, raw);
    let mut out = Vec::new();
    // Aerodynamics.
    for (m, row) in t.aero.breakpoints().iter().zip(t.aero.rows()) {
        let ld = polar_ld_max(row[0], row[1], row[2]);
        if *m >= 1.0 {
            out.push(figure(
                format!("L/D_max at M {m}"),
                ld,
                "-",
                (0.0, 1.05 * kuchemann_ld(*m)),
                "Kuchemann 1978: L/D <= 4(M+3)/M (+5%)",
                true,
            ));
        } else {
            out.push(figure(
                format!("L/D_max at M {m} (subsonic check)"),
                ld,
                "-",
                (3.0, 4.5),
                "NASA lifting-body flight programmes (NTRS 19990052613)",
                false,
            ));
        }
    }
    // Turboramjet.
    let st = t
        .turboramjet
        .rows()
        .iter()
        .map(|r| F_ST_H2 * G0_M_S2 * (r[1] / c.turboramjet_isp) * c.turboramjet_ct)
        .fold(0.0, f64::max);
    out.push(figure(
        "turboramjet specific thrust".into(),
        st,
        "N*s/kg air",
        (1000.0, 1400.0),
        "H2 cycle analysis (ideal stoichiometric ~1400); J58 ~1100",
        true,
    ));
    let m_trj = ev.dry.turboramjets_kg;
    let tw_trj = ev.summary.max_turboramjet_thrust_n / (m_trj * G0_M_S2);
    out.push(figure(
        "turboramjet engine T/W".into(),
        tw_trj,
        "-",
        (5.0, 10.0),
        "J58 ~5; advanced-engine studies up to ~10",
        true,
    ));
    // Scramjet.
    for (m, row) in t.ramscramjet.breakpoints().iter().zip(t.ramscramjet.rows()) {
        if (6.0..=15.0).contains(m) {
            let f = (m - 6.0) / 9.0;
            let band = (3000.0 - 2000.0 * f, 4000.0 - 2500.0 * f);
            out.push(figure(
                format!("scramjet Isp at M {m}"),
                row[1],
                "s",
                band,
                "NASP studies (National Academies 1989): 3000-4000 s at M6 to 1000-1500 s at M15",
                true,
            ));
        }
    }
    // M15 by interpolation of the calibrated table.
    let isp15 = t.ramscramjet.eval(15.0).values[1];
    out.push(figure(
        "scramjet Isp at M 15".into(),
        isp15,
        "s",
        (1000.0, 1500.0),
        "NASP studies (National Academies 1989)",
        true,
    ));
    out.push(figure(
        "scramjet full-throttle equivalence ratio".into(),
        c.ramscramjet_ct / c.ramscramjet_isp,
        "-",
        (0.0, 1.0),
        "stoichiometric limit: thrust per air at most f_st*g0*Isp",
        true,
    ));
    // Rocket.
    let rk = RocketPerformance::new(rocket_engine(mission));
    out.push(figure(
        "rocket T/W (with nozzle)".into(),
        rk.vacuum_thrust_n / (ev.dry.rocket_kg * G0_M_S2),
        "-",
        (50.0, 75.0),
        "engine data sheets: LOX/LH2 50-75, RS-25 ~73 at Pc 20.6 MPa",
        true,
    ));
    out.push(figure(
        "nozzle/plug areal mass".into(),
        c.nozzle_kg_per_exit_m2,
        "kg/m2 exit",
        (100.0, 200.0),
        "engine data: regeneratively cooled extensions",
        true,
    ));
    out.push(figure(
        "rocket vacuum Isp".into(),
        rk.vacuum_isp_s,
        "s",
        (440.0, 460.0),
        "engine data, LOX/LH2 at eps 60-120",
        true,
    ));
    // Weights.
    let s = ev.summary.vehicle_scale;
    let v = &mission.vehicle;
    let wetted = v.reference_wetted_area_m2 * s * s;
    out.push(figure(
        "TPS areal mass".into(),
        ev.dry.tps_kg / (v.tps_area_fraction * wetted),
        "kg/m2",
        (7.3, 14.6),
        "HASA (NASA CR-182226): 1.5-3 lb/ft2",
        true,
    ));
    out.push(figure(
        "landing gear fraction of TOGW".into(),
        ev.dry.landing_gear_kg / mission.mission.togw_kg,
        "-",
        (0.03, 0.045),
        "aircraft practice; HASA gear WER",
        true,
    ));
    out.push(figure(
        "subsystems (hydraulics, avionics, electrical) WER factor".into(),
        c.subsystems,
        "-",
        (0.7, 1.0),
        "HASA WERs present; advanced technology saves up to ~30%",
        true,
    ));
    out.push(figure(
        "body structure per wetted area".into(),
        ev.dry.body_structure_kg / wetted,
        "kg/m2",
        (0.7 * 15.5, 15.5),
        "HASA ~15.5 kg/m2; advanced composites save 10-30%",
        true,
    ));
    out.push(figure(
        "ram/scramjet areal mass".into(),
        c.scramjet_kg_per_inlet_m2,
        "kg/m2 inlet",
        (171.0, 294.0),
        "HASA scramjet WER over 1-2 m modules, width/height 4",
        true,
    ));
    let p = &mission.propellant;
    let lh2_v = tank_volume_m3(
        mission,
        ev.summary.lh2_kg,
        p.lh2_density_kg_m3,
        p.lh2_reserve(),
    );
    let lox_v = tank_volume_m3(
        mission,
        ev.summary.lox_kg,
        p.lox_density_kg_m3,
        p.lox_reserve(),
    );
    out.push(figure(
        "LH2 tank mass per volume".into(),
        ev.dry.lh2_tank_kg / lh2_v,
        "kg/m3",
        (14.4, 17.6),
        "HASA ~16 kg/m3 (1 lb/ft3) +-10%",
        true,
    ));
    out.push(figure(
        "LOX tank mass per volume".into(),
        ev.dry.lox_tank_kg / lox_v,
        "kg/m3",
        (9.0, 12.0),
        "Akin, UMd ENAE 791 MERs: 9-12 kg/m3",
        true,
    ));
    for (name, tank, need) in [
        (
            "LH2 tank volume / need",
            ev.summary.lh2_tank_volume_m3,
            lh2_v,
        ),
        (
            "LOX tank volume / need",
            ev.summary.lox_tank_volume_m3,
            lox_v,
        ),
    ] {
        out.push(figure(
            name.into(),
            tank / need,
            "-",
            (0.999_999, 1.000_001),
            "tanks hold the propellant burned + reserve + ullage, not more",
            true,
        ));
    }
    out
}

/// The figures as a plain-text table (name, value, band, status, source).
pub fn report(figs: &[Figure]) -> String {
    let mut s = String::from(
        "\ncredible figures (physics::credible)\nfigure                                                     value      lower      upper  status    source\n",
    );
    for f in figs {
        let st = match f.status {
            Status::In => "in",
            Status::Out => "OUT",
            Status::Excepted => "excepted",
            Status::Check => "check",
        };
        s.push_str(&format!(
            "{:<56} {:>10.4} {:>10.4} {:>10.4}  {:<9} {} [{}]\n",
            f.name, f.value, f.lower, f.upper, st, f.source, f.unit
        ));
    }
    s
}

/// The figures of the evaluation `ev` of `mission` with the compiled-in reference tables, as a
/// text table; an empty string if those tables cannot be loaded.
pub fn report_for(mission: &Mission, ev: &Evaluation) -> String {
    match guidance_core::reference::tables() {
        Ok(raw) => report(&figures(mission, &raw, ev)),
        Err(_) => String::new(),
    }
}
