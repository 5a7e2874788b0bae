//! The optimizer's gradient from probes (`design::optimize`, "Gradients": each stencil point
//! flown at a fixed scale, at its predicted one when the last gradient gives a prediction and
//! twice without one, and the sizing's effect added to first order through the volume
//! residual's slope in the scale) against the gradient of the sized stencil
//! (every point sized to the tolerance) at the embedded initial design; and a line-search
//! trial carried to its sized scale from a probe pair (`design::optimize`, "Trials") against
//! the sized evaluation of the same design. Release only: about 180 flights.

use host_sim::design::optimize::{
    gradient_at, gradient_at_with_model, sized_gradient_at, trial_at, INITIAL_DESIGN,
};
use host_sim::design::param::{scale, unscale, DESIGN_PARAMS};
use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::evaluate_sized;

#[test]
#[cfg_attr(debug_assertions, ignore = "about 110 flights: run with --release")]
fn val_probe_gradient_matches_the_sized_stencil_at_the_initial_design() {
    let mut m = Mission::reference().unwrap();
    m.design = INITIAL_DESIGN;
    let x = scale(&m.design_parameters());
    let (probe, sizing_flights, probe_flights) = gradient_at(&m, &x);
    let (sized, sized_flights) = sized_gradient_at(&m, &x);
    let (modelled, _, _) = gradient_at_with_model(&m, &x);
    println!(
        "probes: {sizing_flights} sizing + {probe_flights} probe flights; sized stencil: {sized_flights} flights"
    );
    // The base is sized cold in both; the probe gradient returns its values re-estimated from
    // its probes at the sized scale (the same flight, carried by −H/H_s with |H| ≤ tol).
    assert!(
        (probe.f - sized.f).abs() <= 1e-9,
        "{} vs {}",
        probe.f,
        sized.f
    );
    for (a, b) in probe.c.iter().zip(&sized.c) {
        assert!((a - b).abs() <= 1e-9, "{a} vs {b}");
    }
    // Two flights a stencil point (at the base's scale, then at its predicted scale), plus the
    // base at its scale and at the scale step.
    assert_eq!(probe_flights, 2 * DESIGN_PARAMS.len() as u64 + 2);
    assert!(sizing_flights + probe_flights < sized_flights);
    for (i, p) in DESIGN_PARAMS.iter().enumerate() {
        println!(
            "{:<28} probe {:+.6e}  with model {:+.6e}  sized {:+.6e}",
            p.name, probe.grad[i], modelled.grad[i], sized.grad[i]
        );
    }
    // Worst error of each derivative row against the sized stencil, relative to
    // max(|sized|, 5 % of the row's largest |sized|) (a row's near-zero entries are compared
    // with the row's scale). Measured: df/dx 3.2e-4 and dc/dx 6.2e-4 for the first gradient
    // (its stencil probed twice), 2.2e-6 and 2.9e-6 with a model (every later gradient). (Of
    // its own small value, the ascent γ̇'s df/dx is off by 8.2e-4 and 8.6e-4.)
    let worst = |a: &[f64], b: &[f64]| {
        let row = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        a.iter().zip(b).fold(0.0f64, |m, (x, y)| {
            m.max((x - y).abs() / y.abs().max(0.05 * row).max(1e-300))
        })
    };
    for (name, g, tol_f, tol_c) in [
        ("first gradient", &probe, 1e-3, 2e-3),
        ("with a model", &modelled, 1e-4, 1e-4),
    ] {
        let e_f = worst(&g.grad, &sized.grad);
        let e_c = g
            .jac
            .iter()
            .zip(&sized.jac)
            .skip(1) // the orbit row is 0 by construction
            .fold(0.0f64, |m, (a, b)| m.max(worst(a, b)));
        println!("{name}: df/dx within {e_f:.2e}, dc/dx within {e_c:.2e}");
        assert!(e_f <= tol_f, "{name}: df/dx off by {e_f}");
        assert!(e_c <= tol_c, "{name}: dc/dx off by {e_c}");
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "about 60 flights: run with --release")]
fn val_linearized_trial_matches_the_sized_evaluation() {
    // Trials of the kind the line search makes: from the initial design, steps of 0.005 to
    // 0.3 (scaled) in the two parameters with the largest scale effect (M_pull, turboramjet
    // inlet). The first three are carried to their sized scales from their probes (the pair,
    // plus one and two refining probes); the last needs a 2.8 % scale change, beyond
    // LINEARIZED_MAX_CHANGE, and is sized, its pair's 2 flights booked with it. Measured:
    // 2.8e-2, 2.9e-4 and 8.7e-4 kg off the sized payload (of changes of 437, 3,923 and
    // 9,133 kg). The bound is what the sized reference itself is good for at this design: near
    // the first trial's scale its volume residual steps by ≈ 1.8e-7 about every 2.4e-5 in s
    // (the THR ignition's time tag wrapping across a tick) and has spikes of 2e-6 where the
    // kernel's cut-off dead band cuts at a tick (docs/performance.md, "Eighth session"): 1.8e-7
    // is 4e-8 in s, 0.03 kg of payload, which the first trial's 2.8e-2 is (2.4e-3 before the
    // air data's scale height was made continuous, the steps then falling elsewhere).
    let mut m = Mission::reference().unwrap();
    m.design = INITIAL_DESIGN;
    let x0 = scale(&m.design_parameters());
    let i_m = DESIGN_PARAMS
        .iter()
        .position(|p| p.name == "mach_pull")
        .unwrap();
    let i_t = DESIGN_PARAMS
        .iter()
        .position(|p| p.name == "turboramjet_inlet_area_m2")
        .unwrap();
    for (step, linearized, probe_flights) in [
        (0.005, true, 2),
        (0.05, true, 3),
        (0.15, true, 4),
        (0.3, false, 2),
    ] {
        let mut x = x0;
        x[i_m] += step;
        x[i_t] += step;
        let (r, flights) = trial_at(&m, &x0, &x);
        let mut mx = m;
        mx.design = unscale(&x, &m.design_parameters());
        let (ev, end) = evaluate_sized(&mx, false, None, true);
        println!(
            "step {step}: trial {} kg at s {} ({flights} flights, linearized {}), sized {} kg at s {} ({} flights)",
            r.payload_kg, r.sizing.scale, r.linearized, ev.summary.payload_kg, end.scale, end.flights
        );
        assert!(r.ok, "{r:?}");
        assert_eq!(r.linearized, linearized, "step {step}");
        if linearized {
            assert_eq!(flights, probe_flights);
            assert!(
                (r.payload_kg - ev.summary.payload_kg).abs() <= 0.05,
                "step {step}: {} vs {}",
                r.payload_kg,
                ev.summary.payload_kg
            );
            assert!((r.sizing.scale / end.scale - 1.0).abs() <= 1e-7);
            assert!((r.q_max_pa - ev.summary.max_dynamic_pressure_pa).abs() <= 1.0);
        } else {
            // Sized from the model's prediction, with the pair's flights.
            assert_eq!(flights, u64::from(r.sizing.flights));
            assert!(u64::from(r.sizing.flights) > probe_flights);
        }
    }
}
