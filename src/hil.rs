//! `ssto hil`: parse its options, size and fly the mission in process, then fly the final flight
//! against a guidance node process over the link ([`host_sim::hil`]) and compare the trajectory
//! digests; the text and JSON reports.
//!
//! Errors are typed: [`OptionError`] for bad options (the CLI exits with code 2) and [`HilError`]
//! for a failed run (exit code 1), with the messages the harness has always printed.

use host_sim::hil::{
    HilError, HilOptions, Injection, LinkStats, OptionError, RemoteGuidance, TimingStats,
};
use host_sim::mission::config::Mission;
use std::path::Path;

/// Parse the `ssto hil` options: transport name, `KIND:RATE` injections, injector seed, attempt
/// timeout (ms) and kernel step budget (µs).
///
/// # Errors
///
/// [`OptionError`] for an unknown transport or fault kind, a bad rate or a zero timeout.
pub fn hil_options(
    transport: &str,
    injections: &[String],
    seed: u64,
    timeout_ms: u64,
    budget_us: u64,
) -> Result<HilOptions, OptionError> {
    let injections = injections
        .iter()
        .map(|s| s.parse::<Injection>())
        .collect::<Result<Vec<_>, _>>()?;
    if timeout_ms == 0 {
        return Err(OptionError::ZeroTimeout);
    }
    Ok(HilOptions {
        transport: transport.parse()?,
        injections,
        seed,
        attempt_timeout: std::time::Duration::from_millis(timeout_ms),
        budget_us,
        ..HilOptions::default()
    })
}

/// What `ssto hil` prints.
pub struct HilReport {
    /// The text report.
    pub text: String,
    /// The JSON object (summary + `hil`).
    pub json: String,
}

/// The `ssto node` arguments that configure the node exactly like the in-process run: mission
/// file and `--set`s, the vehicle scale as its 16 hex digits of bits, the budget (µs) and the
/// testing hook.
fn node_args(
    mission_file: Option<&Path>,
    sets: &[String],
    vehicle_scale: f64,
    budget_us: u64,
    (node_exit_after, node_bad_command_after): (Option<u64>, Option<u64>),
) -> Vec<String> {
    let mut args: Vec<String> = Vec::new();
    if let Some(f) = mission_file {
        args.push("--mission".into());
        args.push(f.display().to_string());
    }
    for s in sets {
        args.push("--set".into());
        args.push(s.clone());
    }
    args.push("--scale-bits".into());
    args.push(format!("{:016x}", vehicle_scale.to_bits()));
    args.push("--budget-us".into());
    args.push(budget_us.to_string());
    if let Some(n) = node_exit_after {
        args.push("--exit-after".into());
        args.push(n.to_string());
    }
    if let Some(n) = node_bad_command_after {
        args.push("--bad-command-after".into());
        args.push(n.to_string());
    }
    args
}

/// Size and fly the mission in process, then fly the final flight against a guidance node over
/// the link and compare the digests. `hooks`: the node's testing hooks (exit after n steps, send
/// NaN α after n steps). Commands are range-checked against the mission's α limits.
///
/// # Errors
///
/// [`HilError`] when the node cannot be started, the link is lost (naming the step) or the node
/// does not report its statistics.
pub fn run_hil(
    m: &Mission,
    mission_file: Option<&Path>,
    sets: &[String],
    mut options: HilOptions,
    hooks: (Option<u64>, Option<u64>),
) -> Result<HilReport, HilError> {
    use host_sim::mission::evaluate::{calibrated_tables, evaluate, flight_setup};
    let local = evaluate(m, false).summary;
    let raw = guidance_core::reference::tables().map_err(|error| HilError::Tables { error })?;
    let law = flight_setup(m, &calibrated_tables(m, &raw), local.vehicle_scale, false)
        .guidance
        .law;
    options.command_limits = host_sim::hil::CommandLimits {
        alpha_min_rad: law.alpha_min_rad,
        alpha_max_rad: law.alpha_max_rad,
    };
    let exe = std::env::current_exe().map_err(|source| HilError::CurrentExe { source })?;
    let args = node_args(
        mission_file,
        sets,
        local.vehicle_scale,
        options.budget_us,
        hooks,
    );
    let transport = options.transport;
    let remote = RemoteGuidance::start(&exe, &args, options)?;
    fly_remote(m, &local, remote, transport.name(), None)
}

/// Fly the final flight of `m` (sized as in `local`, the in-process run) against `remote`, compare
/// the digests and build the reports; `label` names the link in them; `extra`, given the node's
/// kernel step statistics and the link counters, returns a JSON object merged into the `hil`
/// object and text appended to the report.
///
/// # Errors
///
/// [`HilError`] when the link is lost (naming the step) or the node does not report its
/// statistics.
pub(crate) fn fly_remote(
    m: &Mission,
    local: &host_sim::mission::evaluate::Summary,
    mut remote: RemoteGuidance,
    label: &str,
    extra: Option<Extra<'_>>,
) -> Result<HilReport, HilError> {
    use host_sim::mission::evaluate::evaluate_flight;
    let ev = evaluate_flight(
        m,
        local.vehicle_scale,
        (local.sizing_iterations, local.sizing_converged),
        &mut remote,
        false,
    );
    if let Some(message) = ev.link_error {
        let e = remote
            .take_error()
            .unwrap_or(HilError::LinkLost { message });
        remote.kill();
        return Err(e);
    }
    let (link, kernel, rtt) = remote.finish()?;
    let (extra_json, extra_text) = extra.map_or((None, String::new()), |f| {
        let (j, t) = f(&kernel, &link);
        (Some(j), t)
    });
    let matches = ev.summary.trajectory_digest == local.trajectory_digest
        && ev.summary.guidance_steps == local.guidance_steps;
    let mut v = serde_json::to_value(&ev.summary)?;
    if let Some(o) = v.as_object_mut() {
        o.insert(
            "hil".into(),
            serde_json::json!({
                "transport": label,
                "in_process_digest": local.trajectory_digest,
                "digest_matches_in_process": matches,
                "link": link,
                "kernel_step_timing_ns": kernel,
                "round_trip_timing_ns": rtt,
            }),
        );
        if let (Some(serde_json::Value::Object(add)), Some(serde_json::Value::Object(h))) =
            (extra_json, o.get_mut("hil"))
        {
            h.extend(add);
        }
    }
    let json = serde_json::to_string_pretty(&v)?;
    let mut text = String::new();
    text.push_str(&format!(
        "ssto hil over {}: status {}, {} guidance steps\n",
        label, ev.summary.status, ev.summary.guidance_steps
    ));
    text.push_str(&format!(
        "digest {} (in-process {}): {}\n\n",
        ev.summary.trajectory_digest,
        local.trajectory_digest,
        if matches { "identical" } else { "DIFFERENT" }
    ));
    text.push_str(&format!(
        "{:<22} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
        "per-step timing", "count", "min us", "median us", "p99 us", "max us", "overruns"
    ));
    for (name, t) in [("kernel step (node)", kernel), ("round trip (plant)", rtt)] {
        text.push_str(&format!(
            "{:<22} {:>10} {:>10.3} {:>10.3} {:>10.3} {:>10.3} {:>10}\n",
            name,
            t.count,
            t.min_ns as f64 / 1e3,
            t.median_ns as f64 / 1e3,
            t.p99_ns as f64 / 1e3,
            t.max_ns as f64 / 1e3,
            t.overruns
        ));
    }
    text.push_str(&format!(
        "budget {} us per step\n\n",
        kernel.budget_ns / 1000
    ));
    text.push_str(&format!(
        "link: sent {} received {} retransmissions {} timeouts {}\n\
         injected: drop {} corrupt {} duplicate {} reorder {} late {}\n\
         detected: plant bad replies {} stale replies {} late replies {} bad commands {}; node corrupt frames {} stale frames {} foreign frames {}\n",
        link.frames_sent, link.frames_received, link.retransmissions, link.timeouts,
        link.injected_drop, link.injected_corrupt, link.injected_duplicate, link.injected_reorder, link.injected_late,
        link.bad_replies, link.stale_replies, link.late_replies, link.bad_commands, link.node_corrupt_frames, link.node_stale_frames, link.node_foreign_frames
    ));
    text.push_str(&extra_text);
    Ok(HilReport { text, json })
}

/// The extension hook of [`fly_remote`]: (node kernel timing, link counters) → (JSON object
/// merged into `hil`, text appended).
pub(crate) type Extra<'a> =
    Box<dyn FnOnce(&TimingStats, &LinkStats) -> (serde_json::Value, String) + 'a>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_errors_keep_their_messages() {
        let e = hil_options("carrier-pigeon", &[], 1, 25, 1000).unwrap_err();
        assert!(e.to_string().contains("unknown transport"));
        let e = hil_options("pipe", &["gremlins:0.1".into()], 1, 25, 1000).unwrap_err();
        assert!(e.to_string().contains("unknown kind"));
        let e = hil_options("pipe", &[], 1, 0, 1000).unwrap_err();
        assert_eq!(e, OptionError::ZeroTimeout);
        let o = hil_options("udp", &["drop:0.5".into()], 9, 10, 500).unwrap();
        assert_eq!(
            (
                o.transport,
                o.seed,
                o.attempt_timeout.as_millis(),
                o.budget_us
            ),
            (host_sim::hil::Transport::Udp, 9, 10, 500)
        );
    }

    #[test]
    fn node_args_carry_the_exact_scale_bits() {
        let a = node_args(None, &["a=1".into()], 1.5, 1000, (Some(50), None));
        assert_eq!(
            a,
            [
                "--set",
                "a=1",
                "--scale-bits",
                "3ff8000000000000",
                "--budget-us",
                "1000",
                "--exit-after",
                "50"
            ]
        );
    }
}
