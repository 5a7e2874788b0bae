//! The optimizer's gradient from probes (`design::optimize`, "Gradients": the stencil flown at
//! the base's sized scale, one flight a point, and the sizing's effect added to first order
//! through the volume residual's slope in the scale) against the gradient of the sized stencil
//! (every point sized to the tolerance) at the embedded initial design; and a line-search
//! trial carried to its sized scale from a probe pair (`design::optimize`, "Trials") against
//! the sized evaluation of the same design. Release only: about 90 flights.

use host_sim::design::optimize::{
    gradient_at, gradient_at_with_model, sized_gradient_at, trial_at, INITIAL_DESIGN,
};
use host_sim::design::param::{scale, unscale, DESIGN_PARAMS};
use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::evaluate_sized;

#[test]
#[cfg_attr(debug_assertions, ignore = "about 50 flights: run with --release")]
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
    assert_eq!(probe.f, sized.f, "the same base record");
    assert_eq!(probe.c, sized.c);
    // Two flights a stencil point (at the base's scale, then at its predicted scale), plus the
    // base at its scale and at the scale step.
    assert_eq!(probe_flights, 2 * DESIGN_PARAMS.len() as u64 + 2);
    assert!(sizing_flights + probe_flights < sized_flights);
    let scale_g = probe.grad.iter().fold(0.0f64, |a, g| a.max(g.abs()));
    for (i, p) in DESIGN_PARAMS.iter().enumerate() {
        let (a, b) = (probe.grad[i], sized.grad[i]);
        println!(
            "{:<28} probe {a:+.6e}  with model {:+.6e}  sized {b:+.6e}",
            p.name, modelled.grad[i]
        );
        assert!(
            (a - b).abs() <= 5e-3 * b.abs().max(0.05 * scale_g),
            "{}: df/dx {a} (probes) vs {b} (sized)",
            p.name
        );
    }
    for (j, (rp, rs)) in probe.jac.iter().zip(&sized.jac).enumerate() {
        let scale_c = rs.iter().fold(0.0f64, |a, g| a.max(g.abs()));
        for (i, p) in DESIGN_PARAMS.iter().enumerate() {
            let (a, b) = (rp[i], rs[i]);
            assert!(
                (a - b).abs() <= 5e-3 * b.abs().max(0.05 * scale_c) + 1e-12,
                "constraint {j}, {}: dc/dx {a} (probes) vs {b} (sized)",
                p.name
            );
        }
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "about 40 flights: run with --release")]
fn val_linearized_trial_matches_the_sized_evaluation() {
    // Trials of the kind the line search makes: from the initial design, a short and a long
    // step in the two parameters with the largest scale effect (M_pull, turboramjet inlet).
    // Measured: 2.4e-3 kg and 0.50 kg off the sized payload (of changes of 437 and 3,923 kg).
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
    for (step, tol_kg) in [(0.005, 0.02), (0.05, 2.0)] {
        let mut x = x0.clone();
        x[i_m] += step;
        x[i_t] += step;
        let (r, flights) = trial_at(&m, &x0, &x);
        let mut mx = m;
        mx.design = unscale(&x, &m.design_parameters());
        let (ev, end) = evaluate_sized(&mx, false, None);
        println!(
            "step {step}: linearized {} kg at s {} ({flights} flights), sized {} kg at s {} ({} flights)",
            r.payload_kg, r.sizing.scale, ev.summary.payload_kg, end.scale, end.flights
        );
        assert!(r.linearized && r.ok, "{r:?}");
        assert_eq!(flights, 2);
        assert!(
            (r.payload_kg - ev.summary.payload_kg).abs() <= tol_kg,
            "step {step}: {} vs {}",
            r.payload_kg,
            ev.summary.payload_kg
        );
        assert!((r.sizing.scale / end.scale - 1.0).abs() <= 1e-4);
        assert!((r.q_max_pa / ev.summary.max_dynamic_pressure_pa - 1.0).abs() <= 1e-3);
    }
}
