//! `val_*`: the reference mission against the seed paper's Table 1 and figure facts
//! (`shared/reference/paper-targets.md`), and `regress_*`: its pinned trajectory digest.

use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::{evaluate, MissionStatus};
use host_sim::paper;

#[test]
fn val_reference_mission_reproduces_table_1_and_figure_facts() {
    let ev = evaluate(&Mission::reference().unwrap(), false);
    let s = &ev.summary;
    assert_eq!(s.status, MissionStatus::Orbit, "{:?}", s.failure);
    assert!(s.sizing_converged, "sizing loop did not converge");
    let mut failures = Vec::new();
    for row in paper::rows(s) {
        if !row.ok() {
            failures.push(format!(
                "{} model {} paper {} (tol {})",
                row.name, row.model, row.paper, row.tolerance
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "outside tolerance:\n{}\n{}",
        failures.join("\n"),
        paper::table(s)
    );
    // Fig. 8: scramjet and rocket overlap; the switch at Mach 3; cruise ends at M_pull.
    assert!(
        s.scramjet_rocket_overlap_s > 0.0,
        "no scramjet + rocket overlap"
    );
    assert!((s.engine_switch_mach.unwrap() - paper::ENGINE_SWITCH_MACH.value).abs() < 0.05);
    assert!(s.cruise_end_mach.unwrap() >= paper::CRUISE_END_MACH.value);
    let ign = s.rocket_ignition_time_s.unwrap();
    let pull = s.pull_up_start_time_s.unwrap();
    let e = s.airbreathing_shutdown_time_s.unwrap();
    assert!(
        pull < ign && ign < e,
        "pull-up {pull}, ignition {ign}, shutdown {e}"
    );
    // Fig. 12: dry weight split roughly equal between structure + TPS, tanks and engines.
    let b = &s.dry_mass_breakdown_kg;
    for (name, x) in [
        ("structure+tps", b.structure + b.tps),
        ("tanks", b.tanks),
        ("engines", b.engines),
    ] {
        let f = x / s.dry_mass_kg;
        assert!(
            (0.2..=0.45).contains(&f),
            "{name} is {:.0}% of the dry mass",
            100.0 * f
        );
    }
    // Fig. 11: propellant + tanks about 66% of TOGW, dry about 30%.
    let prop_tanks = (s.propellant_kg + b.tanks) / s.togw_kg;
    assert!(
        (0.6..=0.8).contains(&prop_tanks),
        "propellant + tanks {prop_tanks}"
    );
}

/// The command is held over the guidance period (zero-order hold), a first-order effect in Δt
/// that RK4 does not remove: measured payload 18,989 / 18,958 / 18,946 kg at Δt 0.2 / 0.1 /
/// 0.05 s (docs/model.md, "Integration and convergence"). The handover cruise makes the
/// payload sensitive to the trajectory up to the engine switch (elasticity to a_h ≈ 3), so the
/// bound is 0.3 % of the payload (≈ 0.014 % of TOGW), measured 0.16 %.
#[test]
fn val_halving_the_step_changes_payload_by_less_than_0_3_percent() {
    let m = Mission::reference().unwrap();
    let mut h = m;
    h.mission.guidance_period_s = 0.5 * m.mission.guidance_period_s;
    let p1 = evaluate(&m, false).summary.payload_kg;
    let p2 = evaluate(&h, false).summary.payload_kg;
    assert!(((p1 - p2) / p1).abs() < 3e-3, "{p1} vs {p2}");
}

#[test]
fn val_crashing_mission_is_a_result_not_a_panic() {
    let m = Mission::from_toml_str(
        host_sim::mission::config::REFERENCE_MISSION_TOML,
        "ref",
        &["turboramjet_inlet_area_m2=1.0".into()],
    )
    .unwrap();
    let s = evaluate(&m, false).summary;
    assert_eq!(s.status, MissionStatus::Failed);
    let f = s.failure.expect("a failure reason");
    assert!(f.time_s > 0.0);
}
