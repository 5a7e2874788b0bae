//! The sizing loop's volume residual H(s) = v(s) − s³ (`mission::sizing`, module docs) near the
//! reference mission's sized scale: no steps. Flights at 41 fixed scales over ±1e-4 of s* (one
//! probe each, `mission::sizing::probe`); every local slope between neighbours within 2 % of the
//! chord's. A step of H where a flight event moves across a guidance tick shows as one local
//! slope far off: on this test's grid the old code's worst was 17 % off. (On a grid 1e-6 apart,
//! the air data's density scale height stepping at the tropopause gave a local slope of 0.10 of
//! the mean, a step of 1.8e-6 in H, 1,100 times the sizing tolerance, and the V̇-error estimate
//! counting the turboramjet's period at the Mach-3 switch one of 0.33, 1.4e-6; both are
//! continuous now: docs/performance.md, "Eighth session".) What is left are steps of about
//! 1e-8 where a time-tagged event's crossing moves across a tick (the held command is a tick
//! older, `guidance_core::phase`, "Time-tagged events"): 0.1–0.3 % of a local slope here.
//! Release only: 46 flights (the reference sized once, then the 41 probes).

use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::evaluate;
use host_sim::mission::sizing::probe;

#[test]
#[cfg_attr(debug_assertions, ignore = "46 flights: run with --release")]
fn sizing_residual_has_no_steps_near_the_reference_scale() {
    let m = Mission::reference().unwrap();
    let s0 = evaluate(&m, false).summary.vehicle_scale;
    let raw = guidance_core::reference::tables().unwrap();
    let n = 20;
    let half_width = 1e-4;
    let points: Vec<(f64, f64)> = (-n..=n)
        .map(|k| {
            let s = s0 * (1.0 + half_width * f64::from(k) / f64::from(n));
            let (ev, h) = probe(&m, &raw, s);
            assert!(
                ev.summary.failure.is_none(),
                "s = {s}: {:?}",
                ev.summary.failure
            );
            (s, h)
        })
        .collect();
    let (first, last) = (points[0], points[points.len() - 1]);
    let chord = (last.1 - first.1) / (last.0 - first.0);
    assert!(chord < 0.0, "H falls with s (larger tanks): {chord}");
    let mut worst = 0.0f64;
    for w in points.windows(2) {
        let local = (w[1].1 - w[0].1) / (w[1].0 - w[0].0);
        let off = (local / chord - 1.0).abs();
        worst = worst.max(off);
        assert!(
            off <= 0.02,
            "local slope {local} at s = {} vs the chord's {chord} ({off:e} off)",
            w[0].0
        );
    }
    println!("chord slope {chord}, worst local slope {worst:e} off");
}
