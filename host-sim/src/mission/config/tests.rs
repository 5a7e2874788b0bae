//! Unit tests of `config`.

use super::*;

#[test]
fn embedded_reference_mission_is_valid_and_has_table_1_design() {
    let m = Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &[]).unwrap();
    assert_eq!(m.design_parameters(), DesignParameters::TABLE_1);
    assert_eq!(m.mission.togw_kg, 416_000.0);
}

#[test]
fn reference_loads_and_round_trips_through_its_toml() {
    let m = Mission::reference().unwrap();
    let again = Mission::from_toml_str(&m.to_toml_string().unwrap(), "again", &[]).unwrap();
    assert_eq!(again, m);
}

#[test]
fn unknown_key_is_named_with_line() {
    let text = REFERENCE_MISSION_TOML.replace("q_cruise_pa = 90000.0", "q_cruise_kpa = 90.0");
    let e = Mission::from_toml_str(&text, "m.toml", &[]).unwrap_err();
    let s = e.to_string();
    assert!(s.starts_with("m.toml:"), "{s}");
    assert!(s.contains("q_cruise_kpa"), "{s}");
}

#[test]
fn removed_cruise_accel_key_is_named_with_line_and_reason() {
    let text = REFERENCE_MISSION_TOML.replace(
        "tau_gamma_s = 20.0",
        "cruise_accel_m_s2 = 1.1\ntau_gamma_s = 20.0",
    );
    let e = Mission::from_toml_str(&text, "m.toml", &[]).unwrap_err();
    let MissionError::File(FileError::Parse { line, .. }) = &e else {
        panic!("{e:?}");
    };
    let want = text
        .lines()
        .position(|l| l.starts_with("cruise_accel_m_s2"))
        .unwrap()
        + 1;
    assert_eq!(*line, want);
    let s = e.to_string();
    assert!(s.starts_with("m.toml:"), "{s}");
    assert!(s.contains("`law.cruise_accel_m_s2` was removed"), "{s}");
    assert!(s.contains("effective specific impulse"), "{s}");
    // through --set too
    let e = Mission::from_toml_str(
        REFERENCE_MISSION_TOML,
        "m.toml",
        &["law.cruise_accel_m_s2=1.1".to_string()],
    )
    .unwrap_err();
    assert!(e.to_string().contains("was removed"), "{e}");
}

#[test]
fn negative_area_and_bad_togw_and_q_range_are_named() {
    for (from, to, key) in [
        (
            "turboramjet_inlet_area_m2 = 6.578",
            "turboramjet_inlet_area_m2 = -1.0",
            "design.turboramjet_inlet_area_m2",
        ),
        ("togw_kg = 416000.0", "togw_kg = 0.0", "mission.togw_kg"),
        (
            "q_cruise_pa = 90000.0",
            "q_cruise_pa = 900000.0",
            "design.q_cruise_pa",
        ),
    ] {
        let text = REFERENCE_MISSION_TOML.replace(from, to);
        let e = Mission::from_toml_str(&text, "m.toml", &[]).unwrap_err();
        assert!(e.to_string().contains(key), "{e}");
    }
}

#[test]
fn set_overrides_and_rejects() {
    let m = Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &["q_cruise_pa=80000".into()])
        .unwrap();
    assert_eq!(m.design.q_cruise_pa, 80_000.0);
    let m = Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &["law.tau_q_s=30.5".into()])
        .unwrap();
    assert_eq!(m.law.tau_q_s, 30.5);
    assert!(Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &["nope=1".into()]).is_err());
    assert!(
        Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &["q_cruise_pa".into()]).is_err()
    );
    let e = Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &["q_cruise_pa=-5".into()])
        .unwrap_err();
    assert!(e.to_string().contains("design.q_cruise_pa"), "{e}");
    let e =
        Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &["thr=\"x\"".into()]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--set thr=\"x\": invalid type: string \"x\", expected f64"
    );
    // An integer for a float key is widened.
    let m = Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &["thr=27".into()]).unwrap();
    assert_eq!(m.design.thr, 27.0);
}

#[test]
fn cruise_throttle_key_parses_sets_and_rejects_with_line() {
    let m = Mission::reference().unwrap();
    assert_eq!(m.law.cruise_throttle, CruiseThrottle::Handover);
    assert_eq!(m.law_parameters().cruise_throttle, CruiseThrottle::Handover);
    let m = Mission::from_toml_str(
        REFERENCE_MISSION_TOML,
        "ref",
        &["law.cruise_throttle=\"max_effective_isp\"".into()],
    )
    .unwrap();
    assert_eq!(m.law.cruise_throttle, CruiseThrottle::MaxEffectiveIsp);
    // Absent: the paper's law.
    let text = REFERENCE_MISSION_TOML.replace("cruise_throttle = \"handover\"", "");
    let m = Mission::from_toml_str(&text, "m.toml", &[]).unwrap();
    assert_eq!(m.law.cruise_throttle, CruiseThrottle::Handover);
    // A bad value names the file, the line and the accepted values.
    let text = REFERENCE_MISSION_TOML.replace(
        "cruise_throttle = \"handover\"",
        "cruise_throttle = \"fast\"",
    );
    let line = text
        .lines()
        .position(|l| l.starts_with("cruise_throttle"))
        .unwrap()
        + 1;
    let e = Mission::from_toml_str(&text, "m.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with(&format!("m.toml:{line}:")), "{e}");
    assert!(e.contains("fast") && e.contains("max_effective_isp"), "{e}");
}

#[test]
fn flight_path_feedback_keys_parse_default_to_off_set_and_reject_out_of_range() {
    let m = Mission::reference().unwrap();
    assert_eq!(m.law.tau_gamma_track_s, 10.0);
    assert_eq!(m.law.tau_gamma_dot_bias_s, 30.0);
    let l = m.law_parameters();
    assert_eq!(l.tau_gamma_track_s, 10.0);
    assert_eq!(l.tau_gamma_dot_bias_s, 30.0);
    assert_eq!(l.guidance_period_s, m.mission.guidance_period_s);
    // Absent: the paper's open-loop laws (0).
    let text = REFERENCE_MISSION_TOML
        .replace("tau_gamma_track_s = 10.0", "")
        .replace("tau_gamma_dot_bias_s = 30.0", "");
    let m = Mission::from_toml_str(&text, "m.toml", &[]).unwrap();
    assert_eq!(m.law.tau_gamma_track_s, 0.0);
    assert_eq!(m.law.tau_gamma_dot_bias_s, 0.0);
    // --set reaches them.
    let m = Mission::from_toml_str(
        REFERENCE_MISSION_TOML,
        "ref",
        &[
            "law.tau_gamma_track_s=5".into(),
            "tau_gamma_dot_bias_s=0".into(),
        ],
    )
    .unwrap();
    assert_eq!(m.law.tau_gamma_track_s, 5.0);
    assert_eq!(m.law.tau_gamma_dot_bias_s, 0.0);
    // Negative: an error naming the dotted key.
    for key in ["law.tau_gamma_track_s", "law.tau_gamma_dot_bias_s"] {
        let e = Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &[format!("{key}=-1")])
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{e}");
    }
}

#[test]
fn propellant_utilization_keys_default_to_off_set_and_reject_out_of_range() {
    let m = Mission::reference().unwrap();
    let l = m.law_parameters();
    // The reference mission carries the keys with both gains 0 (PU off: the kernel of before).
    assert_eq!((l.pu_gain_late, l.pu_gain_early), (0.0, 0.0));
    assert_eq!(l.pu_lh2_fraction_at_pull, 0.32863);
    assert_eq!(l.pu_lh2_fraction_per_mach, 0.02810);
    assert_eq!(l.pu_mach_shift_max, 2.0);
    // Absent: 0.
    let mut text = REFERENCE_MISSION_TOML.to_string();
    for k in [
        "pu_gain_late = 0.0",
        "pu_gain_early = 0.0",
        "pu_lh2_fraction_at_pull = 0.32863",
        "pu_lh2_fraction_per_mach = 0.02810",
        "pu_mach_shift_max = 2.0",
    ] {
        assert!(text.contains(k), "{k}");
        text = text.replace(k, "");
    }
    let l = Mission::from_toml_str(&text, "m.toml", &[])
        .unwrap()
        .law_parameters();
    assert_eq!(
        (
            l.pu_gain_late,
            l.pu_gain_early,
            l.pu_lh2_fraction_at_pull,
            l.pu_lh2_fraction_per_mach,
            l.pu_mach_shift_max
        ),
        (0.0, 0.0, 0.0, 0.0, 0.0)
    );
    // --set reaches them.
    let m = Mission::from_toml_str(
        REFERENCE_MISSION_TOML,
        "ref",
        &["law.pu_gain_late=0.75".into(), "pu_gain_early=0.25".into()],
    )
    .unwrap();
    assert_eq!((m.law.pu_gain_late, m.law.pu_gain_early), (0.75, 0.25));
    // Negative: an error naming the dotted key; a gain without a slope names the slope.
    for key in [
        "law.pu_gain_late",
        "law.pu_gain_early",
        "law.pu_lh2_fraction_at_pull",
        "law.pu_lh2_fraction_per_mach",
        "law.pu_mach_shift_max",
    ] {
        let e = Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &[format!("{key}=-1")])
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{e}");
    }
    let e = Mission::from_toml_str(
        REFERENCE_MISSION_TOML,
        "ref",
        &[
            "law.pu_gain_late=1".into(),
            "law.pu_lh2_fraction_per_mach=0".into(),
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("law.pu_lh2_fraction_per_mach"), "{e}");
}

#[test]
fn acceleration_feedback_and_lox_reserve_keys_default_set_and_reject_out_of_range() {
    let m = Mission::reference().unwrap();
    assert_eq!(m.law.tau_v_dot_bias_s, 30.0);
    assert_eq!(m.law_parameters().tau_v_dot_bias_s, 30.0);
    assert_eq!(m.propellant.lox_reserve(), 0.02);
    // Absent: no estimate, and the LOX reserve is the LH2 one.
    let text = REFERENCE_MISSION_TOML
        .replace("tau_v_dot_bias_s = 30.0", "")
        .replace("lox_reserve_fraction = 0.02", "");
    let m = Mission::from_toml_str(&text, "m.toml", &["reserve_fraction=0.05".into()]).unwrap();
    assert_eq!(m.law_parameters().tau_v_dot_bias_s, 0.0);
    assert_eq!(m.propellant.lox_reserve_fraction, None);
    assert_eq!(
        (m.propellant.lh2_reserve(), m.propellant.lox_reserve()),
        (0.05, 0.05)
    );
    // --set reaches them; out of range names the dotted key.
    let m = Mission::from_toml_str(
        REFERENCE_MISSION_TOML,
        "ref",
        &[
            "law.tau_v_dot_bias_s=10".into(),
            "propellant.lox_reserve_fraction=0.08".into(),
        ],
    )
    .unwrap();
    assert_eq!(m.law.tau_v_dot_bias_s, 10.0);
    assert_eq!(m.propellant.lox_reserve(), 0.08);
    for (key, bad) in [
        ("law.tau_v_dot_bias_s", "-1"),
        ("propellant.lox_reserve_fraction", "0.6"),
    ] {
        let e = Mission::from_toml_str(REFERENCE_MISSION_TOML, "ref", &[format!("{key}={bad}")])
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{e}");
    }
}
