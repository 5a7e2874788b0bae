//! Unit tests of the report: decimation, escaping and formatting, and complete reports.

use super::data::{decimate, fmt_value, grouped};
use super::html::esc;
use super::*;

#[test]
fn decimate_keeps_extremes_and_bounds() {
    let pts: Vec<(f64, f64)> = (0..10_000)
        .map(|i| {
            let t = f64::from(i);
            (t, if i == 4321 { 100.0 } else { (t / 50.0).sin() })
        })
        .collect();
    let d = decimate(&pts, 500);
    assert!(d.len() <= 500, "{}", d.len());
    assert!(d.contains(&(4321.0, 100.0)));
    assert_eq!(d.first(), pts.first());
    assert_eq!(d.last(), pts.last());
    assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
}

#[test]
fn escape_and_formatting() {
    assert_eq!(
        esc("<a href=\"x\">&'</a>"),
        "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;"
    );
    assert_eq!(grouped(1_234_567.4), "1,234,567");
    assert_eq!(grouped(999.0), "999");
    assert_eq!(fmt_value(0.00118), "1.180e-3");
    assert_eq!(fmt_value(0.0461), "0.0461");
    assert_eq!(fmt_value(f64::NAN), "–");
}

#[test]
fn degenerate_input_still_writes_every_file() {
    let m = host_sim::mission::config::Mission::reference().unwrap();
    let mut ev = host_sim::mission::evaluate::evaluate(&m, false);
    ev.samples.clear();
    ev.summary.propellant_kg = 0.0;
    ev.summary.lh2_kg = 0.0;
    ev.summary.lox_kg = 0.0;
    ev.summary.payload_kg = f64::NAN;
    let initial = ev.summary.clone();
    let dir = std::env::temp_dir().join(format!("ssto_report_empty_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let input = ReportInput {
        optimum: &ev,
        initial: &initial,
        history: &[],
        design: &[],
        pil: None,
    };
    write_report(&dir, &input).expect("report written");
    for f in [
        "index.html",
        "fig6.svg",
        "fig7.svg",
        "fig8.svg",
        "fig9.svg",
        "fig10.svg",
        "fig11.svg",
        "fig12.svg",
    ] {
        let text = std::fs::read_to_string(dir.join(f)).expect(f);
        assert!(text.len() > 200, "{f}");
    }
    let fig7 = std::fs::read_to_string(dir.join("fig7.svg")).expect("fig7");
    assert!(fig7.contains("no trajectory samples recorded"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn writes_report_with_figures() {
    let m = host_sim::mission::config::Mission::reference().unwrap();
    let ev = host_sim::mission::evaluate::evaluate(&m, true);
    assert!(!ev.samples.is_empty());
    let mut initial = ev.summary.clone();
    initial.payload_kg *= 0.5;
    let history: Vec<(u32, f64)> = (0..=8)
        .map(|i| {
            let x = f64::from(i) / 8.0;
            (
                i,
                initial.payload_kg + (ev.summary.payload_kg - initial.payload_kg) * x.sqrt(),
            )
        })
        .collect();
    let row = |name: &str, unit: &str, initial, optimum| host_sim::design::param::DesignRow {
        name: name.to_string(),
        unit: unit.to_string(),
        initial,
        optimum,
    };
    let design = vec![
        row("cruise dynamic pressure <q>", "Pa", 80_000.0, 90_000.0),
        row("pull-up rate", "rad/s", 1e-5, 1.02e-5),
    ];
    let dir = std::env::temp_dir().join(format!("ssto_report_test_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let input = ReportInput {
        optimum: &ev,
        initial: &initial,
        history: &history,
        design: &design,
        pil: Some(&pil_fixture()),
    };
    write_report(&dir, &input).expect("report written");

    let html = std::fs::read_to_string(dir.join("index.html")).expect("index.html");
    assert!(html.len() > 3000);
    assert!(html.contains("cruise dynamic pressure &lt;q&gt;"));
    assert!(!html.contains("<q>"));
    assert!(html.contains("payload"));
    assert!(html.contains("19,214"));
    assert!(html.contains("Processor-in-the-loop"));
    assert!(html.contains("instructions, not cycles"));
    for phase in ["initial ascent", "orbit insertion", "all steps"] {
        assert!(html.contains(phase), "{phase}");
    }
    // 2,800,000-instruction worst step: over the budget, red.
    assert!(html.contains("<td class=\"n bad\">2,800,000</td>"));
    assert!(html.contains("<td class=\"n good\">1,240</td>"));
    for n in 6..=12 {
        assert!(html.contains(&format!("<img src=\"fig{n}.svg\"")), "fig{n}");
        assert!(html.contains(&format!("paper Fig. {n}")), "fig{n}");
    }

    let expect: [(&str, &[&str]); 7] = [
        ("fig6", &["SQP iteration [-]", "payload [kg]", "Fig. 6"]),
        (
            "fig7",
            &[
                "time [s]",
                "altitude [km]",
                "Mach [-]",
                "dyn. pressure [kPa]",
                "flight-path angle [deg]",
                "angle of attack [deg]",
            ],
        ),
        (
            "fig8",
            &[
                "time [s]",
                "thrust [MN]",
                "altitude [km]",
                "turboramjet",
                "ram/scramjet",
                "rocket",
                "initial ascent",
                "cruise",
                "pull-up",
                "constant pitch",
            ],
        ),
        ("fig9", &["share of propellant [%]", "LH2", "LOX"]),
        (
            "fig10",
            &["share of total propellant [%]", "cruise", "circularization"],
        ),
        ("fig11", &["share of TOGW [%]", "payload", "reserves"]),
        (
            "fig12",
            &["mass [t]", "structure", "TPS", "tanks", "engines"],
        ),
    ];
    for (name, labels) in expect {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).expect(name);
        assert!(svg.starts_with("<svg"), "{name}");
        assert!(svg.trim_end().ends_with("</svg>"), "{name}");
        assert!(svg.len() > 2000, "{name}: {} bytes", svg.len());
        assert!(svg.len() < 400_000, "{name}: {} bytes", svg.len());
        for l in labels {
            assert!(svg.contains(l), "{name} lacks {l:?}");
        }
    }
    if std::env::var_os("SSTO_REPORT_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn uncreatable_directory_is_a_typed_error_naming_it() {
    let m = host_sim::mission::config::Mission::reference().unwrap();
    let ev = host_sim::mission::evaluate::evaluate(&m, false);
    let file = std::env::temp_dir().join(format!("ssto_report_file_{}", std::process::id()));
    std::fs::write(&file, "not a directory").expect("temp file");
    let dir = file.join("report");
    let input = ReportInput {
        optimum: &ev,
        initial: &ev.summary,
        history: &[],
        design: &[],
        pil: None,
    };
    let e = write_report(&dir, &input).expect_err("cannot create under a file");
    assert!(
        matches!(&e, ReportError::CreateDir { dir: d, .. } if d == &dir),
        "{e:?}"
    );
    assert!(e
        .to_string()
        .starts_with(&format!("{}: cannot create: ", dir.display())));
    let _ = std::fs::remove_file(&file);
}

/// A PIL section read back from the JSON `src/pil.rs` writes (the same function), so the
/// report and the run cannot drift apart on key names.
fn pil_fixture() -> PilSection {
    use host_sim::hil::{LinkStats, TimingStats};
    let t = |count, mean, max| TimingStats {
        count,
        min_ns: mean / 2,
        median_ns: mean,
        p99_ns: max / 2,
        max_ns: max,
        mean_ns: mean,
        overruns: count / 3,
        budget_ns: 64_000,
    };
    let mut link = LinkStats {
        node_stack_high_water_bytes: 1240,
        ..LinkStats::default()
    };
    link.node_phase_timing[0] = t(300, 30_000, 40_000);
    link.node_phase_timing[3] = t(200, 20_000, 2_800_000);
    let footprint = Some(crate::pil::Footprint {
        flash_bytes: 30_000,
        static_ram_bytes: 82_000,
    });
    let (hil, _) = crate::pil::measurements("fw.elf", footprint, &t(500, 26_000, 2_800_000), &link);
    let mut v = serde_json::json!({
        "trajectory_digest": "0123456789abcdef",
        "hil": {"in_process_digest": "0123456789abcdef", "digest_matches_in_process": true},
    });
    if let (Some(h), serde_json::Value::Object(add)) = (v["hil"].as_object_mut(), hil) {
        h.extend(add);
    }
    let p = PilSection::from_json(&v).expect("PIL JSON");
    assert_eq!(p.phases.len(), 2);
    assert_eq!(p.phases[1].name, "orbit insertion");
    assert_eq!((p.total.mean, p.total.max), (26_000, 2_800_000));
    assert_eq!(
        PilSection::from_json(&serde_json::json!({"hil": {}})).unwrap_err(),
        "hil.thumb2_instructions_per_step"
    );
    p
}
