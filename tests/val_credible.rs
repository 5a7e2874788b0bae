//! The two calibrations of issue 9 (docs/model.md, "Three calibrations"):
//! - the credible mission (`tables/credible_mission.toml`): every physical figure its calibration
//!   implies is inside its credible band (`host_sim::physics::credible`), except the figures of
//!   the written exception list;
//! - the embedded reference mission (`tables/reference_mission.toml`, the paper-fit calibration
//!   that puts Table 1 within tolerance, `tests/val_paper.rs`): the EXACT set of its figures out
//!   of band is pinned, so it cannot grow silently; docs/model.md argues each.

use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::evaluate;
use host_sim::physics::credible::{figures, kuchemann_ld, polar_ld_max, Status, EXCEPTIONS};

/// The enforced figures of the paper-fit reference mission outside their credible bands (each
/// argued in docs/model.md, "Three calibrations"). Regenerate only with a refit, and update the
/// docs' table with it.
const REFERENCE_OUT_OF_BAND: &[&str] = &[
    "L/D_max at M 24",
    "scramjet Isp at M 6",
    "scramjet Isp at M 15",
    "landing gear fraction of TOGW",
    "subsystems (hydraulics, avionics, electrical) WER factor",
    "body structure per wetted area",
];

#[test]
fn regress_reference_mission_out_of_band_set_is_pinned() {
    let m = Mission::reference().unwrap();
    let ev = evaluate(&m, false);
    let raw = guidance_core::reference::tables().unwrap();
    let figs = figures(&m, &raw, &ev);
    print!("{}", host_sim::physics::credible::report(&figs));
    let out: Vec<&str> = figs
        .iter()
        .filter(|f| matches!(f.status, Status::Out | Status::Excepted))
        .map(|f| f.name.as_str())
        .collect();
    assert_eq!(
        out, REFERENCE_OUT_OF_BAND,
        "out-of-band set of the reference mission moved"
    );
}

#[test]
fn val_credible_every_figure_in_its_band_or_argued() {
    let m = Mission::credible().unwrap();
    let ev = evaluate(&m, false);
    let raw = guidance_core::reference::tables().unwrap();
    let figs = figures(&m, &raw, &ev);
    print!("{}", host_sim::physics::credible::report(&figs));
    let out: Vec<_> = figs.iter().filter(|f| f.status == Status::Out).collect();
    assert!(out.is_empty(), "figures outside their bands: {out:#?}");
    // Every exception names a figure that exists and carries an argument.
    for (name, why) in EXCEPTIONS {
        assert!(figs.iter().any(|f| f.name == *name), "{name}");
        assert!(why.len() > 80, "{name}: argue it");
    }
    // The Küchemann check covers every supersonic aero-table Mach.
    let n = figs
        .iter()
        .filter(|f| f.name.starts_with("L/D_max at M"))
        .count();
    assert_eq!(n, raw.aero.len());
}

#[test]
fn val_credible_polar_ld_max_is_the_maximum() {
    // CD = 0.0252 + 1.7523·(CL − 0.002)²: raw GHAME M12, L/D_max ≈ 2.42 (2.38 without the cl0 offset, model-data.md).
    let ld = polar_ld_max(0.0252, 0.002, 1.7523);
    assert!((ld - 2.419).abs() < 0.001, "{ld}");
    for i in 0..200 {
        let cl = 0.001 * f64::from(i);
        let cd = 0.0252 + 1.7523 * (cl - 0.002) * (cl - 0.002);
        assert!(cl / cd <= ld + 1e-12);
    }
    assert!((kuchemann_ld(12.0) - 5.0).abs() < 1e-12);
}
