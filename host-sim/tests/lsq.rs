//! The bounded Levenberg–Marquardt core (`host_sim::design::lsq`) on small analytic problems.

use host_sim::design::lsq::{solve, FnResiduals, Options, Status};

fn rosenbrock(x: &[f64]) -> Option<Vec<f64>> {
    Some(vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]])
}

#[test]
fn bounded_rosenbrock_ends_on_the_active_bound() {
    // min 100(x1 − x0²)² + (1 − x0)² with x0 ≤ 0.8: the solution is (0.8, 0.64), x0 on its bound.
    let o = Options::new(vec![-2.0, -1.0], vec![0.8, 2.0], vec![1e-7, 1e-7], 200);
    let fit = solve(&FnResiduals(rosenbrock), &[-1.2, 1.0], &o);
    assert!(
        matches!(
            fit.status,
            Status::Converged | Status::SmallReduction | Status::SmallStep
        ),
        "{:?}",
        fit.status
    );
    assert_eq!(fit.x[0], 0.8);
    assert!((fit.x[1] - 0.64).abs() < 1e-4, "{:?}", fit.x);
    assert!(fit.cost < 0.5 * 0.04 + 1e-6, "{}", fit.cost);
    assert!(fit.iterations <= 200);
}

#[test]
fn unbounded_rosenbrock_reaches_the_minimum() {
    let o = Options::new(vec![-5.0, -5.0], vec![5.0, 5.0], vec![1e-8, 1e-8], 200);
    let fit = solve(&FnResiduals(rosenbrock), &[-1.2, 1.0], &o);
    assert!(
        (fit.x[0] - 1.0).abs() < 1e-4 && (fit.x[1] - 1.0).abs() < 1e-4,
        "{:?}",
        fit.x
    );
}

#[test]
fn linear_least_squares_with_an_active_bound() {
    // r = (x0 − 2, x1 − 1, x0 + x1 − 3): unconstrained (2, 1); with x0 ≤ 1.5 the solution is
    // (1.5, 1.25) (∂/∂x1: (x1 − 1) + (x1 − 1.5) = 0).
    let r = |x: &[f64]| Some(vec![x[0] - 2.0, x[1] - 1.0, x[0] + x[1] - 3.0]);
    let o = Options::new(vec![0.0, 0.0], vec![1.5, 3.0], vec![1e-6, 1e-6], 50);
    let fit = solve(&FnResiduals(r), &[0.2, 0.2], &o);
    assert_eq!(fit.x[0], 1.5);
    assert!((fit.x[1] - 1.25).abs() < 1e-6, "{:?}", fit.x);
    assert_eq!(
        fit.log.last().map(|i| i.active_bounds),
        Some(1),
        "{:?}",
        fit.log
    );
    assert!(fit.iterations < 50, "{:?}", fit.status);
}

#[test]
fn failed_points_are_not_used_and_a_failed_start_is_a_status() {
    // Failing beyond x0 > 1.6: the fit stays where evaluations succeed.
    let r = |x: &[f64]| (x[0] <= 1.6).then(|| vec![x[0] - 2.0, x[1] - 1.0, x[0] + x[1] - 3.0]);
    let o = Options::new(vec![0.0, 0.0], vec![3.0, 3.0], vec![1e-6, 1e-6], 50);
    let fit = solve(&FnResiduals(r), &[0.2, 0.2], &o);
    assert!(fit.x[0] <= 1.6 && fit.cost.is_finite(), "{fit:?}");
    assert!(fit.log.iter().any(|i| i.failed_trials > 0));
    let fit = solve(&FnResiduals(|_: &[f64]| None), &[0.2, 0.2], &o);
    assert_eq!(fit.status, Status::StartFailed);
    // A start outside the box is clamped into it.
    let fit = solve(&FnResiduals(r), &[-1.0, 9.0], &o);
    assert_eq!(fit.r0, vec![-2.0, 2.0, 0.0]);
}

#[test]
fn a_column_that_fails_both_ways_holds_its_factor_and_the_others_move() {
    // Every point with x1 away from its start value fails: x1's column fails forward and
    // backward at every iterate, so x1 is held and x0 still goes to its least-squares value.
    let r = |x: &[f64]| (x[1] == 0.5).then(|| vec![x[0] - 2.0, x[1] - 1.0]);
    let o = Options::new(vec![0.0, 0.0], vec![3.0, 3.0], vec![1e-6, 1e-6], 20);
    let fit = solve(&FnResiduals(r), &[0.2, 0.5], &o);
    assert_eq!(fit.x[1], 0.5, "{fit:?}");
    assert!((fit.x[0] - 2.0).abs() < 1e-6, "{fit:?}");
    assert!(!fit.log.is_empty());
    assert!(fit.log.iter().all(|i| i.held_columns == 1), "{fit:?}");
    // Stationary over x0 alone is not an optimum: never `Converged`.
    assert_ne!(fit.status, Status::Converged, "{fit:?}");
    // Every column failing stops the run.
    let all = |x: &[f64]| (x[0] == 0.2 && x[1] == 0.5).then(|| vec![x[0] - 2.0, x[1] - 1.0]);
    let fit = solve(&FnResiduals(all), &[0.2, 0.5], &o);
    assert_eq!(fit.status, Status::JacobianFailed);
    assert_eq!((fit.x[0], fit.x[1]), (0.2, 0.5));
}

#[test]
fn iteration_bound_is_a_status_and_results_are_thread_count_independent() {
    let o = Options::new(vec![-2.0, -1.0], vec![0.8, 2.0], vec![1e-7, 1e-7], 3);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| solve(&FnResiduals(rosenbrock), &[-1.2, 1.0], &o))
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.status, Status::IterationLimit);
    assert_eq!(a.iterations, 3);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.x), bits(&b.x));
    assert_eq!(a.cost.to_bits(), b.cost.to_bits());
}
