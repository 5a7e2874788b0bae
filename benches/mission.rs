//! Criterion benches of the host side: one atmospheric trajectory of the reference mission (one
//! flight at the sized scale) and one full design evaluation (sizing inner loop + insertion +
//! weights), and one optimizer gradient (10 design evaluations in parallel). Run with
//! `cargo bench --bench mission`.

use criterion::{criterion_group, criterion_main, Criterion};
use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::{calibrated_tables, evaluate, flight_setup};
use host_sim::mission::flight::fly;
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let m = Mission::reference().expect("the embedded reference mission loads");
    let s = evaluate(&m, false).summary.vehicle_scale;
    let tables = calibrated_tables(&m, &guidance_core::reference::tables().unwrap());
    let setup = flight_setup(&m, &tables, s, false);
    assert!(fly(&setup).failure.is_none());
    c.bench_function("mission/trajectory", |b| {
        b.iter(|| black_box(fly(black_box(&setup))))
    });
    c.bench_function("mission/evaluation", |b| {
        b.iter(|| black_box(evaluate(black_box(&m), false)))
    });
    // One SQP gradient as the optimizer's first: the base design sized cold, then its probes (the
    // base at two scales, the nine stencil points twice: at the base's scale and at their
    // predicted scales), in parallel.
    let mut mi = m;
    mi.design = host_sim::design::optimize::INITIAL_DESIGN;
    let x0 = host_sim::design::param::scale(&host_sim::design::optimize::INITIAL_DESIGN);
    c.bench_function("optimize/gradient", |b| {
        b.iter(|| black_box(host_sim::design::optimize::gradient_at(black_box(&mi), &x0)))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(5)).warm_up_time(Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
