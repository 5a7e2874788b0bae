//! `index.html` of the report: the optimum's status, the Table 1 comparison (model optimum,
//! paper, initial design, difference and tolerance from [`host_sim::paper::rows`]), the design
//! parameters, the mission events, the seven figures with their captions, and the
//! processor-in-the-loop section when a PIL run is given.

use super::data::{fmt_value, grouped};
use super::ReportInput;
use host_sim::paper;

pub(super) fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

pub(super) fn index_html(input: &ReportInput) -> String {
    let s = &input.optimum.summary;
    let mut h = String::new();
    h.push_str(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>SSTO spaceplane — optimal design report</title>\n<style>\n\
         body{font-family:sans-serif;margin:2em auto;max-width:1000px;color:#222;line-height:1.4}\n\
         table{border-collapse:collapse;margin:1em 0}\n\
         th,td{border:1px solid #ccc;padding:3px 9px}\n\
         th{background:#f0f0f0}\n td.n{text-align:right;font-variant-numeric:tabular-nums}\n\
         td.bad{color:#b00020;font-weight:bold}\n td.good{color:#17702e}\n\
         figure{margin:2em 0}\n img{max-width:100%;border:1px solid #ddd}\n\
         figcaption{font-size:0.95em;color:#444;margin-top:0.3em}\n\
         </style>\n</head>\n<body>\n",
    );
    h.push_str("<h1>SSTO spaceplane — optimal design report</h1>\n");
    let failure = s
        .failure
        .map(|f| {
            format!(
                " — {} at t = {:.1} s in {}",
                f.reason.describe(),
                f.time_s,
                f.phase
            )
        })
        .unwrap_or_default();
    h.push_str(&format!(
        "<p>Optimum: status <b>{}</b>{}; payload {} kg (initial design {} kg), \
         vehicle scale {:.4}, {} sizing iterations{}, trajectory digest <code>{}</code>.</p>\n",
        esc(s.status.as_str()),
        esc(&failure),
        esc(&grouped(s.payload_kg)),
        esc(&grouped(input.initial.payload_kg)),
        s.vehicle_scale,
        s.sizing_iterations,
        if s.sizing_converged {
            ""
        } else {
            " (not converged)"
        },
        esc(&s.trajectory_digest)
    ));

    // Table 1 comparison.
    h.push_str(
        "<h2>Table 1 — performances: model optimum, paper, initial design</h2>\n<table>\n\
         <tr><th>quantity</th><th>unit</th><th>optimum (model)</th><th>paper</th>\
         <th>initial design</th><th>optimum − paper</th><th>tolerance</th><th>optimum within</th></tr>\n",
    );
    let init_rows = host_sim::paper::rows(input.initial);
    for row in host_sim::paper::rows(s) {
        let init = init_rows
            .iter()
            .find(|r| r.name == row.name)
            .map(|r| r.model)
            .unwrap_or(f64::NAN);
        let (diff, tol) = if row.points {
            (
                format!("{:+.1} pt", row.difference()),
                format!("±{:.0} pt", row.tolerance),
            )
        } else {
            (
                format!("{:+.1} %", 100.0 * row.difference()),
                format!("±{:.0} %", 100.0 * row.tolerance),
            )
        };
        let ok = row.ok();
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>\
             <td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>\
             <td class=\"{}\">{}</td></tr>\n",
            esc(row.name),
            esc(row.unit),
            esc(&fmt_value(row.model)),
            esc(&fmt_value(row.paper)),
            esc(&fmt_value(init)),
            esc(&diff),
            esc(&tol),
            if ok { "good" } else { "bad" },
            if ok { "yes" } else { "NO" }
        ));
    }
    h.push_str("</table>\n");

    // Design parameters.
    h.push_str(
        "<h2>Design parameters — initial design vs optimum</h2>\n<table>\n\
         <tr><th>parameter</th><th>unit</th><th>initial</th><th>optimum</th><th>change</th></tr>\n",
    );
    for row in input.design {
        let (name, unit, a, b) = (&row.name, &row.unit, &row.initial, &row.optimum);
        let change = if *a != 0.0 && a.is_finite() && b.is_finite() {
            format!("{:+.1} %", 100.0 * (b - a) / a.abs())
        } else {
            "–".into()
        };
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>\
             <td class=\"n\">{}</td></tr>\n",
            esc(name),
            esc(unit),
            esc(&fmt_value(*a)),
            esc(&fmt_value(*b)),
            esc(&change)
        ));
    }
    h.push_str("</table>\n");

    // Events of the optimum.
    let t = |x: Option<f64>| x.map(|v| format!("{v:.1} s")).unwrap_or_else(|| "–".into());
    h.push_str("<h2>Mission events of the optimum</h2>\n<ul>\n");
    for (what, when) in [
        (
            format!(
                "turboramjet → ram/scramjet switch (Mach {})",
                s.engine_switch_mach
                    .map(|m| format!("{m:.2}"))
                    .unwrap_or_else(|| "–".into())
            ),
            t(s.engine_switch_time_s),
        ),
        ("pull-up start".to_string(), t(s.pull_up_start_time_s)),
        ("rocket ignition".to_string(), t(s.rocket_ignition_time_s)),
        (
            "air-breathing shutdown".to_string(),
            t(s.airbreathing_shutdown_time_s),
        ),
        (
            "burnout (end of atmospheric flight)".to_string(),
            format!("{:.1} s", s.atmospheric_flight_time_s),
        ),
        (
            "circular orbit reached (after coast and circularization)".to_string(),
            format!("{:.1} s", s.total_flight_time_s),
        ),
    ] {
        h.push_str(&format!("<li>{}: {}</li>\n", esc(&what), esc(&when)));
    }
    h.push_str(&format!(
        "<li>scramjet + rocket overlap {:.1} s; peak dynamic pressure {:.1} kPa; \
         peak load factor {:.2}; peak angle of attack {:.2} deg</li>\n</ul>\n",
        s.scramjet_rocket_overlap_s,
        s.max_dynamic_pressure_pa / 1000.0,
        s.max_load_factor,
        s.max_alpha_deg
    ));

    // Figures.
    h.push_str("<h2>Figures</h2>\n");
    let figures = [
        (
            6,
            "Convergence history of the objective function: payload [kg] at each SQP \
             iteration (iteration 0 = initial design); dashed line: the paper's optimum."
                .to_string(),
        ),
        (
            7,
            "Atmospheric flight details of the optimum from take-off to burnout: altitude, \
             Mach number, dynamic pressure, flight-path angle, angle of attack and air-breathing \
             throttle against time; flight phases shaded."
                .to_string(),
        ),
        (
            8,
            "Thrust of the turboramjets, the ram/scramjets and the rocket [MN] (left axis) and \
             altitude [km] (right axis, dashed) against time, with the flight phases shaded \
             (initial ascent, cruise, pull-up, constant pitch)."
                .to_string(),
        ),
        (
            9,
            format!(
                "Propellant consumption by kind: LH2 {} kg, LOX {} kg (paper: ≈ {:.0} % / {:.0} %).",
                grouped(s.lh2_kg),
                grouped(s.lox_kg),
                paper::LH2_SHARE_PCT.value,
                paper::LOX_SHARE_PCT
            ),
        ),
        (
            10,
            format!(
                "Share of the total propellant consumed in each flight phase, circularization \
                 burn included (paper: cruise ≈ {:.0} %, pull-up ≈ {:.0} %, constant pitch \
                 ≈ {:.0} %, circularization ≈ {:.0} %).",
                paper::CRUISE_SHARE_PCT.value,
                paper::PULL_UP_SHARE_PCT.value,
                paper::CONSTANT_PITCH_SHARE_PCT.value,
                paper::CIRCULARIZATION_SHARE_PCT.value
            ),
        ),
        (
            11,
            "Take-off gross weight distribution: payload, dry weight, propellant consumed and \
             reserves/residuals as % of TOGW (paper values from Table 1, its reserves being TOGW \
             minus the other three)."
                .to_string(),
        ),
        (
            12,
            format!(
                "Dry weight distribution among structure (body, thrust structure, landing gear), \
                 thermal protection, tanks, engines and subsystems (paper: structure + TPS \
                 ≈ {:.0} t, tanks ≈ {:.0} t, engines ≈ {:.0} t).",
                paper::STRUCTURE_TPS_T,
                paper::TANKS_T,
                paper::ENGINES_T
            ),
        ),
    ];
    for (n, caption) in figures {
        h.push_str(&format!(
            "<figure id=\"fig{n}\">\n<img src=\"fig{n}.svg\" alt=\"Figure {n}\">\n\
             <figcaption><b>Figure {n}</b> (paper Fig. {n}). {}</figcaption>\n</figure>\n",
            esc(&caption)
        ));
    }
    if let Some(p) = input.pil {
        h.push_str(&super::pil::pil_html(p));
    }
    h.push_str("</body>\n</html>\n");
    h
}
