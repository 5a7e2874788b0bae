//! The sizing loop's warm start (`host_sim::mission::sizing::size`), as the optimizer uses it
//! on a finite-difference stencil point: sized from its base point's end, it converges to the
//! same tolerance in fewer flights than from `initial_scale`; a warm start that does not
//! converge falls back to the cold loop's result, bits and all. (About 20 flights: 8 s in a
//! debug build.)

use host_sim::design::optimize::INITIAL_DESIGN;
use host_sim::design::param::{scale, unscale, DESIGN_PARAMS};
use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::evaluate;
use host_sim::mission::sizing::{size, WarmStart};

/// The optimizer's embedded initial design.
fn initial() -> Mission {
    let mut m = Mission::reference().unwrap();
    m.design = INITIAL_DESIGN;
    m
}

#[test]
fn warm_started_stencil_point_converges_to_the_tolerance_in_fewer_flights() {
    let base = initial();
    let raw = guidance_core::reference::tables().unwrap();
    // The base point, cold (as the optimizer's initial design).
    let (_, end_b) = size(&base, &raw, false, None);
    assert!(end_b.converged && !end_b.warm);
    let warm = end_b
        .warm_start()
        .expect("a converged base offers a warm start");
    assert!(warm.slope.is_finite() && warm.slope < 0.0, "{warm:?}");
    // Its forward stencil point in the turboramjet inlet area.
    let i = DESIGN_PARAMS
        .iter()
        .position(|p| p.name == "turboramjet_inlet_area_m2")
        .unwrap();
    let mut x = scale(&base.design_parameters());
    x[i] += DESIGN_PARAMS[i].fd_step;
    let mut point = base;
    point.design = unscale(&x, &base.design_parameters());
    let (ev_c, end_c) = size(&point, &raw, false, None);
    let (ev_w, end_w) = size(&point, &raw, false, Some(warm));
    assert!(end_c.converged && end_w.converged && end_w.warm);
    println!(
        "base s {} ({} flights, slope {}); stencil point cold s {} ({} flights), warm s {} ({} flights)",
        end_b.scale, end_b.flights, end_b.slope, end_c.scale, end_c.flights, end_w.scale, end_w.flights
    );
    assert!(
        end_w.flights < end_c.flights,
        "warm {} flights, cold {}",
        end_w.flights,
        end_c.flights
    );
    assert_eq!(ev_w.summary.sizing_iterations, end_w.flights);
    assert!(ev_w.summary.sizing_converged);
    assert_eq!(ev_w.summary.vehicle_scale, end_w.scale);
    // Converged to the tolerance: sized again from its own scale, the loop stops at its first
    // flight (the stopping test |F(s)| <= tol·s, the only exit of a first flight that flew),
    // at the same bits.
    let again = WarmStart {
        scale: end_w.scale,
        slope: f64::NAN,
    };
    let (ev_a, end_a) = size(&point, &raw, false, Some(again));
    assert_eq!((end_a.flights, end_a.converged), (1, true));
    assert_eq!(end_a.scale.to_bits(), end_w.scale.to_bits());
    assert_eq!(
        ev_a.summary.payload_kg.to_bits(),
        ev_w.summary.payload_kg.to_bits()
    );
    // Another s within the tolerance than the cold loop's, not another vehicle.
    let ds = (end_w.scale - end_c.scale).abs() / end_c.scale;
    assert!(ds < 1e-5, "warm s {} cold s {}", end_w.scale, end_c.scale);
    let dp = (ev_w.summary.payload_kg - ev_c.summary.payload_kg).abs();
    assert!(
        dp < 1.0,
        "payload warm {} cold {}",
        ev_w.summary.payload_kg,
        ev_c.summary.payload_kg
    );
}

#[test]
fn warm_start_that_does_not_converge_falls_back_to_the_cold_loop() {
    // One flight per loop: a warm start 1 % off the sized scale cannot stop at its first
    // flight, so the result is the cold loop's (here not converged either: one flight from
    // initial_scale), flights of both counted.
    let mut m = initial();
    m.sizing.max_iterations = 1;
    let raw = guidance_core::reference::tables().unwrap();
    let warm = WarmStart {
        scale: 1.01 * m.vehicle.initial_scale,
        slope: -3.0,
    };
    let (ev, end) = size(&m, &raw, false, Some(warm));
    let cold = evaluate(&m, false);
    assert!(!end.warm && !end.converged);
    assert_eq!(end.flights, 2);
    assert_eq!(ev.summary.sizing_iterations, 1);
    assert_eq!(
        ev.summary.vehicle_scale.to_bits(),
        cold.summary.vehicle_scale.to_bits()
    );
    assert_eq!(
        ev.summary.payload_kg.to_bits(),
        cold.summary.payload_kg.to_bits()
    );
    assert_eq!(ev.summary.trajectory_digest, cold.summary.trajectory_digest);
    // Without a warm start, `size` is `evaluate`'s cold loop.
    let (ev0, end0) = size(&m, &raw, false, None);
    assert_eq!(
        ev0.summary.trajectory_digest,
        cold.summary.trajectory_digest
    );
    assert_eq!((end0.flights, end0.warm), (1, false));
}
