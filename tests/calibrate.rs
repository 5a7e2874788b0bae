//! `ssto elasticity` and `ssto calibrate` on the command line: bad inputs exit 2 naming the
//! file, line and key (debug-fast: no mission is flown), and — release builds only — the
//! elasticity table of the reference mission at one step.

use std::process::Command;

fn ssto(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ssto"))
        .args(args)
        .output()
        .unwrap()
}

fn fit_file(name: &str, text: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("ssto_fit_{name}_{}.toml", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

const GOOD_FACTOR: &str = "[[factor]]\nkey = \"calibration.drag_cd0\"\nlower = 0.3\nupper = 1.0\nfd_step = 0.005\nsource = \"s\"\n";

fn bad_fit_exits_2(name: &str, text: &str, want: &[&str]) {
    let p = fit_file(name, text);
    let out = ssto(&["calibrate", "--fit", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{name}: {err}");
    assert!(out.stdout.is_empty(), "{name}");
    assert!(err.contains(p.to_str().unwrap()), "{name}: {err}");
    for w in want {
        assert!(err.contains(w), "{name}: `{w}` not in {err}");
    }
    let _ = std::fs::remove_file(p);
}

#[test]
fn bad_fit_files_exit_2_naming_file_line_and_key() {
    // unknown key in a factor (line 6)
    bad_fit_exits_2(
        "unknown",
        &format!("[[row]]\nname = \"payload\"\n{GOOD_FACTOR}lowr = 1.0\n")
            .replace("s\"\nlowr", "s\"\nlowr"),
        &["lowr"],
    );
    // a mission key that does not exist (line 4)
    bad_fit_exits_2(
        "nokey",
        &format!(
            "[[row]]\nname = \"payload\"\n{}",
            GOOD_FACTOR.replace("calibration.drag_cd0", "calibration.dragg")
        ),
        &[":4:", "calibration.dragg"],
    );
    // an empty band (line 6 = upper)
    bad_fit_exits_2(
        "band",
        &format!(
            "[[row]]\nname = \"payload\"\n{}",
            GOOD_FACTOR.replace("upper = 1.0", "upper = 0.2")
        ),
        &[":6:", "factor.upper", "calibration.drag_cd0"],
    );
    // a step wider than the band (line 7)
    bad_fit_exits_2(
        "step",
        &format!(
            "[[row]]\nname = \"payload\"\n{}",
            GOOD_FACTOR.replace("fd_step = 0.005", "fd_step = 5.0")
        ),
        &[":7:", "factor.fd_step"],
    );
    // a band end the mission rejects (calibration factors must be in (0, 10])
    bad_fit_exits_2(
        "reject",
        &format!(
            "[[row]]\nname = \"payload\"\n{}",
            GOOD_FACTOR.replace("lower = 0.3", "lower = -1.0")
        ),
        &[":4:", "calibration.drag_cd0", "rejected"],
    );
    // TOML syntax error (line 2)
    bad_fit_exits_2("syntax", "[[row]]\nname = \n", &[":2:"]);
    // nothing to fit
    bad_fit_exits_2("empty", GOOD_FACTOR, &["nothing to fit"]);
}

#[test]
fn bad_elasticity_options_exit_2() {
    for (args, want) in [
        (vec!["elasticity", "--steps", "1e-5,x"], "--steps"),
        (vec!["elasticity", "--steps", "0.7"], "relative step"),
        (vec!["elasticity", "--at", "/nonexistent/r.json"], "--at"),
        (vec!["elasticity", "--set", "nope=1"], "nope"),
        (
            vec!["calibrate", "--fit", "/nonexistent/fit.toml"],
            "/nonexistent/fit.toml",
        ),
    ] {
        let out = ssto(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn embedded_fit_file_parses_against_the_reference_mission() {
    let m = host_sim::mission::config::Mission::reference().unwrap();
    let spec = ssto::load_fit(None, &m).unwrap();
    assert!(!spec.factors.is_empty() && !spec.rows.is_empty());
    for f in &spec.factors {
        assert!(f.lower < f.upper && f.fd_step > 0.0, "{}", f.key);
        assert!(f.key.starts_with("calibration."), "{}", f.key);
        assert!(!f.source.is_empty(), "{}", f.key);
    }
    let block = host_sim::design::calibrate::block(
        &spec,
        &spec.factors.iter().map(|f| f.lower).collect::<Vec<_>>(),
    );
    assert!(
        block.contains("[calibration]\ndrag_cd0 = 0.45\ndrag_induced = 0.6\n"),
        "{block}"
    );
}

#[test]
#[cfg_attr(debug_assertions, ignore = "19 sized missions: run with --release")]
fn regress_elasticity_json_at_table_1_one_step_is_thread_count_independent() {
    let run = |threads: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_ssto"))
            .args(["elasticity", "--at", "table1", "--steps", "1e-3", "--json"])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    let a = run("1");
    assert_eq!(a, run("2"), "output depends on the thread count");
    let v: serde_json::Value = serde_json::from_slice(&a).unwrap();
    let rows = v["table"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    for r in rows {
        let s = &r["samples"][0];
        assert_eq!(s[0].as_f64(), Some(1e-3));
        assert!(s[1]["value"].as_f64().is_some_and(f64::is_finite), "{r}");
        assert_eq!(r["round"].as_bool().unwrap(), r["bound"].is_object());
    }
}
