//! The optimizer's gradient from probes (`design::optimize`, "Gradients": the stencil flown at
//! the base's sized scale, one flight a point, and the sizing's effect added to first order
//! through the volume residual's slope in the scale) against the gradient of the sized stencil
//! (every point sized to the tolerance) at the embedded initial design. Release only: about 50
//! flights.

use host_sim::design::optimize::{
    gradient_at, gradient_at_with_model, sized_gradient_at, INITIAL_DESIGN,
};
use host_sim::design::param::{scale, DESIGN_PARAMS};
use host_sim::mission::config::Mission;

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
