//! Replays every kernel step of the sized reference flight, one `Guidance::step` per call of
//! [`one_step`], for a per-step instruction count under callgrind (the gungraun benches give the
//! mean and single steps, not the maximum):
//!
//! ```text
//! cargo build --release --example kernel_steps
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect='kernel_steps::one_step' \
//!     --dump-after='kernel_steps::one_step' --callgrind-out-file=DIR/cg.out \
//!     target/release/examples/kernel_steps > DIR/phases.txt
//! ```
//!
//! Each dump `DIR/cg.out.N` holds step N's instructions (N = 1, 2, …; its `summary:` line);
//! the program prints the phase the kernel was in when each step began, in order, one per line
//! (so the step that cuts the rocket off counts as the insertion's; `docs/performance.md`,
//! "Seventh session").

use guidance_core::{Command, Guidance, NavInput};
use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::{calibrated_tables, evaluate, flight_setup};
use host_sim::mission::flight::{fly_logged, kernel_for};
use std::hint::black_box;

/// One kernel step (not inlined: the unit callgrind toggles and dumps on).
#[inline(never)]
fn one_step(kernel: &mut Guidance, nav: &NavInput) -> Command {
    kernel.step(black_box(nav))
}

fn main() {
    let m = Mission::reference().expect("the embedded reference mission loads");
    let s = evaluate(&m, false).summary.vehicle_scale;
    let raw = guidance_core::reference::tables().expect("reference tables");
    let tables = calibrated_tables(&m, &raw);
    let setup = flight_setup(&m, &tables, s, false);
    let (traj, log) = fly_logged(&setup);
    assert!(traj.failure.is_none(), "reference flight failed: {traj:?}");
    let mut kernel = kernel_for(&setup).expect("reference kernel configuration");
    let mut out = String::new();
    for (nav, logged) in log.steps() {
        let phase = kernel.phase();
        let c = black_box(one_step(&mut kernel, nav));
        assert_eq!(
            format!("{c:?}"),
            format!("{logged:?}"),
            "replay diverged at tick {}",
            nav.tick
        );
        out.push_str(phase.name());
        out.push('\n');
    }
    print!("{out}");
}
