//! The HTML + SVG report of a Monte Carlo run directory (`ssto report DIR`, issue 13).
//!
//! | file | content |
//! |---|---|
//! | `mc_hist.svg` | histograms: propellant margin \[t\], apogee error \[km\], correction Δv \[m/s\], peak q \[kPa\] |
//! | `mc_fans.svg` | trajectory fans of altitude \[km\], Mach \[-\] and q \[kPa\] vs time \[s\]: median, P25–P75 and P5–P95 bands over the first [`FAN_SAMPLES`] samples |
//! | `mc_scatter.svg` | correction Δv \[m/s\] vs density perturbation at 30 km, ram/scramjet and rocket thrust multipliers |
//!
//! Percentiles of the fans are nearest-rank over the samples still flying at each time of a
//! 5 s grid (at least 3 of them).

use super::data::{axis_range, tick};
use super::html::esc;
use super::{Area, FigFn, ReportError, Res, C_GRID, C_LINE, C_RK, FONT};
use host_sim::mission::config::LimitsSection;
use host_sim::mission::flight::Sample;
use host_sim::montecarlo::stats::Statistics;
use plotters::prelude::*;
use std::path::Path;

/// Samples re-flown for the trajectory fans.
pub const FAN_SAMPLES: usize = 100;

/// What the Monte Carlo report shows.
pub struct McInput<'a> {
    /// Statistics of the run directory.
    pub stats: &'a Statistics,
    /// The sample lines, parsed.
    pub outcomes: &'a [serde_json::Value],
    /// Recorded trajectories of the first samples.
    pub fans: &'a [Vec<Sample>],
    /// Campaign seed.
    pub seed: u64,
    /// The mission's limits.
    pub limits: &'a LimitsSection,
}

fn num(v: &serde_json::Value, path: &[&str]) -> Option<f64> {
    let mut x = v;
    for p in path {
        x = x.get(p)?;
    }
    x.as_f64().filter(|f| f.is_finite())
}

/// The P1–P99 range of `values` (nearest rank), or their whole range for fewer than 100.
fn central_range(values: &[f64]) -> (f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (0.0, 1.0);
    }
    v.sort_by(f64::total_cmp);
    if v.len() < 100 {
        return (v[0], v[v.len() - 1]);
    }
    (pct(&v, 1.0), pct(&v, 99.0))
}

fn histogram(area: &Area, title: &str, x_desc: &str, values: &[f64], color: RGBColor) -> Res {
    let (c0, c1) = central_range(values);
    let (lo, hi) = axis_range([c0, c1].into_iter(), false, 0.0);
    let bins = 30usize;
    let w = (hi - lo) / bins as f64;
    let mut counts = vec![0u32; bins];
    let mut outside = 0usize;
    for &v in values {
        if !(lo..=hi).contains(&v) {
            outside += 1;
            continue;
        }
        let b = (((v - lo) / w) as usize).min(bins - 1);
        counts[b] += 1;
    }
    let title = if outside > 0 {
        format!("{title}, {outside} outside P1–P99 not shown")
    } else {
        title.to_string()
    };
    let top = f64::from(counts.iter().copied().max().unwrap_or(1).max(1)) * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{title} (n = {})", values.len()), (FONT, 15))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(lo..hi, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("samples")
        .x_labels(6)
        .y_labels(5)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .bold_line_style(C_GRID.mix(0.8))
        .light_line_style(TRANSPARENT)
        .draw()?;
    chart.draw_series(counts.iter().enumerate().map(|(i, &c)| {
        let x0 = lo + i as f64 * w;
        Rectangle::new(
            [(x0, 0.0), (x0 + w, f64::from(c))],
            color.mix(0.75).filled(),
        )
    }))?;
    Ok(())
}

fn fig_hist(root: &Area, input: &McInput) -> Res {
    let body = root.titled("Monte Carlo outcomes", (FONT, 20))?;
    let col = |path: &[&str], k: f64| -> Vec<f64> {
        input
            .outcomes
            .iter()
            .filter_map(|o| num(o, path))
            .map(|v| v * k)
            .collect()
    };
    let areas = body.split_evenly((2, 2));
    histogram(
        &areas[0],
        "propellant margin",
        "margin [t]",
        &col(&["propellant_margin_kg"], 1e-3),
        C_LINE,
    )?;
    histogram(
        &areas[1],
        "apogee error after the coast",
        "apogee − 400 km [km]",
        &col(&["apogee_error_km"], 1.0),
        RGBColor(60, 160, 80),
    )?;
    histogram(
        &areas[2],
        "correction to the 400 km circular orbit",
        "Δv [m/s]",
        &col(&["correction_dv_m_s"], 1.0),
        RGBColor(230, 120, 20),
    )?;
    histogram(
        &areas[3],
        &format!(
            "peak dynamic pressure (limit {:.0} kPa)",
            input.limits.max_dynamic_pressure_pa / 1000.0
        ),
        "peak q [kPa]",
        &col(&["q_pa", "peak"], 1e-3),
        C_RK,
    )?;
    Ok(())
}

/// Nearest-rank percentile of sorted `v`.
fn pct(v: &[f64], p: f64) -> f64 {
    let n = v.len();
    let rank = ((p / 100.0) * n as f64).ceil() as usize;
    v[rank.clamp(1, n) - 1]
}

/// (t, P5, P25, P50, P75, P95) of `f` over the fans on a 5 s grid.
fn bands(fans: &[Vec<Sample>], f: fn(&Sample) -> f64) -> Vec<[f64; 6]> {
    let t_end = fans
        .iter()
        .filter_map(|s| s.last().map(|x| x.t_s))
        .fold(0.0f64, f64::max);
    let mut out = Vec::new();
    let mut t = 0.0;
    let mut k = 0u32;
    while t <= t_end {
        let mut v: Vec<f64> = fans
            .iter()
            .filter(|s| s.last().is_some_and(|x| x.t_s >= t))
            .filter_map(|s| {
                let i = s.partition_point(|x| x.t_s <= t);
                s.get(i.saturating_sub(1)).map(f)
            })
            .filter(|x| x.is_finite())
            .collect();
        if v.len() >= 3 {
            v.sort_by(f64::total_cmp);
            out.push([
                t,
                pct(&v, 5.0),
                pct(&v, 25.0),
                pct(&v, 50.0),
                pct(&v, 75.0),
                pct(&v, 95.0),
            ]);
        }
        k += 1;
        t = f64::from(k) * 5.0;
    }
    out
}

fn fan(
    area: &Area,
    title: &str,
    y_desc: &str,
    b: &[[f64; 6]],
    color: RGBColor,
    legend: SeriesLabelPosition,
) -> Res {
    if b.is_empty() {
        return super::data::no_data(area, "no trajectories");
    }
    let t1 = b.last().map_or(1.0, |x| x[0]).max(1.0);
    // The axis ends at the P98 over time of the P95 band: a spike of a few falling samples
    // (q of a re-entry) would flatten the rest; the chart clips it.
    let mut tops: Vec<f64> = b.iter().map(|x| x[5]).collect();
    tops.sort_by(f64::total_cmp);
    let top = pct(&tops, 98.0);
    let (y0, y1) = axis_range(b.iter().flat_map(|x| [x[1], x[5].min(top)]), true, 0.08);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 15))
        .margin(8)
        .margin_right(16)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..t1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(y_desc)
        .x_labels(6)
        .y_labels(5)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| tick(*v))
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .bold_line_style(C_GRID.mix(0.8))
        .light_line_style(TRANSPARENT)
        .draw()?;
    for (lo, hi, alpha, label) in [(1, 5, 0.18, "P5–P95"), (2, 4, 0.38, "P25–P75")] {
        let clip = |v: f64| v.clamp(y0, y1);
        let mut poly: Vec<(f64, f64)> = b.iter().map(|x| (x[0], clip(x[hi]))).collect();
        poly.extend(b.iter().rev().map(|x| (x[0], clip(x[lo]))));
        chart
            .draw_series(std::iter::once(Polygon::new(
                poly,
                color.mix(alpha).filled(),
            )))?
            .label(label)
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 16, y + 5)], color.mix(alpha).filled())
            });
    }
    chart
        .draw_series(LineSeries::new(
            b.iter().map(|x| (x[0], x[3].clamp(y0, y1))),
            color.stroke_width(2),
        ))?
        .label("median")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(legend)
        .label_font((FONT, 12))
        .background_style(WHITE.mix(0.85))
        .border_style(C_GRID)
        .draw()?;
    Ok(())
}

fn fig_fans(root: &Area, input: &McInput) -> Res {
    // The fans of the successful samples (all of them if fewer than 3 succeeded): a failed
    // flight's fall or runaway would swamp the bands.
    let ok: Vec<Vec<Sample>> = input
        .fans
        .iter()
        .zip(input.outcomes)
        .filter(|(_, o)| o["success"].as_bool().unwrap_or(false))
        .map(|(f, _)| f.clone())
        .collect();
    let (fans, which) = if ok.len() >= 3 {
        (ok.as_slice(), "successful")
    } else {
        (input.fans, "re-flown")
    };
    let body = root.titled(
        &format!(
            "Trajectory fans of the {} {which} samples among the first {} (take-off to the coast exit)",
            fans.len(),
            input.fans.len()
        ),
        (FONT, 18),
    )?;
    let areas = body.split_evenly((3, 1));
    fan(
        &areas[0],
        "altitude",
        "altitude [km]",
        &bands(fans, |s| s.h_m / 1000.0),
        RGBColor(40, 40, 40),
        SeriesLabelPosition::UpperLeft,
    )?;
    fan(
        &areas[1],
        "Mach number",
        "Mach [-]",
        &bands(fans, |s| s.mach),
        RGBColor(30, 100, 200),
        SeriesLabelPosition::UpperLeft,
    )?;
    fan(
        &areas[2],
        "dynamic pressure",
        "q [kPa]",
        &bands(fans, |s| s.q_pa / 1000.0),
        C_RK,
        SeriesLabelPosition::LowerLeft,
    )?;
    Ok(())
}

fn scatter(area: &Area, x_desc: &str, pts: &[(f64, f64, bool)]) -> Res {
    if pts.is_empty() {
        return super::data::no_data(area, "no closed orbits");
    }
    let (x0, x1) = axis_range(pts.iter().map(|p| p.0), false, 0.05);
    // y up to the P95 of the values; points above it are drawn on the top edge (as triangles).
    let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let mut sorted = ys.clone();
    sorted.sort_by(f64::total_cmp);
    let top = if sorted.len() >= 20 {
        pct(&sorted, 95.0)
    } else {
        sorted[sorted.len() - 1]
    };
    let (y0, y1) = axis_range(ys.iter().copied().filter(|&y| y <= top), false, 0.08);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .margin_right(16)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("correction Δv [m/s]")
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .bold_line_style(C_GRID.mix(0.8))
        .light_line_style(TRANSPARENT)
        .draw()?;
    chart.draw_series(pts.iter().filter(|p| p.1 <= y1).map(|&(x, y, ok)| {
        let c = if ok { C_LINE } else { C_RK };
        Circle::new((x, y), 2, c.mix(0.8).filled())
    }))?;
    chart.draw_series(pts.iter().filter(|p| p.1 > y1).map(|&(x, _, ok)| {
        let c = if ok { C_LINE } else { C_RK };
        TriangleMarker::new((x, y1), 4, c.mix(0.8).filled())
    }))?;
    Ok(())
}

fn fig_scatter(root: &Area, input: &McInput) -> Res {
    let body = root.titled(
        "Insertion error vs the main drivers (blue: success, red: failed)",
        (FONT, 20),
    )?;
    let areas = body.split_evenly((1, 3));
    for (area, key, desc, scale) in [
        (
            &areas[0],
            "atmosphere.density_at_30km",
            "density perturbation at 30 km [%]",
            100.0,
        ),
        (
            &areas[1],
            "propulsion.ramscramjet_thrust",
            "ram/scramjet thrust bias [%]",
            100.0,
        ),
        (
            &areas[2],
            "propulsion.rocket_thrust",
            "rocket thrust bias [%]",
            100.0,
        ),
    ] {
        let pts: Vec<(f64, f64, bool)> = input
            .outcomes
            .iter()
            .filter_map(|o| {
                Some((
                    num(o, &["drawn", key])? * scale,
                    num(o, &["correction_dv_m_s"])?,
                    o["success"].as_bool().unwrap_or(false),
                ))
            })
            .collect();
        scatter(area, desc, &pts)?;
    }
    Ok(())
}

fn index_html(input: &McInput) -> String {
    let s = input.stats;
    let f = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.3}"));
    let mut h = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>SSTO spaceplane — Monte Carlo report</title>\n<style>\n\
         body{font-family:sans-serif;margin:2em auto;max-width:1000px;color:#222;line-height:1.4}\n\
         table{border-collapse:collapse;margin:1em 0}\n th,td{border:1px solid #ccc;padding:3px 9px}\n\
         th{background:#f0f0f0}\n td.n{text-align:right;font-variant-numeric:tabular-nums}\n\
         figure{margin:2em 0}\n img{max-width:100%;border:1px solid #ddd}\n\
         figcaption{font-size:0.95em;color:#444;margin-top:0.3em}\n</style>\n</head>\n<body>\n\
         <h1>SSTO spaceplane — Monte Carlo dispersion report</h1>\n",
    );
    h.push_str(&format!(
        "<p>Seed {}, {} samples, <b>{} successes ({:.2} %)</b>. Samples digest <code>{}</code>, \
         statistics digest <code>{}</code>.</p>\n",
        input.seed,
        s.samples,
        s.successes,
        100.0 * s.success_rate,
        esc(&s.samples_digest),
        esc(&s.digest)
    ));
    h.push_str("<h2>Failure classes</h2>\n<table>\n<tr><th>class</th><th>samples</th></tr>\n");
    for (k, v) in &s.failure_classes {
        h.push_str(&format!(
            "<tr><td>{}</td><td class=\"n\">{v}</td></tr>\n",
            esc(k)
        ));
    }
    h.push_str("</table>\n<h2>Percentiles (nearest rank)</h2>\n<table>\n<tr><th>quantity</th><th>n</th><th>min</th><th>P1</th><th>P50</th><th>P99</th><th>max</th></tr>\n");
    for (name, p) in [
        ("propellant margin [kg]", &s.propellant_margin_kg),
        ("LH2 margin [kg]", &s.lh2_margin_kg),
        ("LOX margin [kg]", &s.lox_margin_kg),
        ("min margin / its reserve [-]", &s.margin_over_reserve),
        ("apogee error [km]", &s.apogee_error_km),
        ("correction Δv [m/s]", &s.correction_dv_m_s),
    ] {
        h.push_str(&format!(
            "<tr><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>\
             <td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td></tr>\n",
            esc(name),
            p.count,
            f(p.min),
            f(p.p1),
            f(p.p50),
            f(p.p99),
            f(p.max)
        ));
    }
    h.push_str("</table>\n<h2>Worst samples (lowest margin)</h2>\n<table>\n<tr><th>index</th><th>margin [kg]</th><th>class</th></tr>\n");
    for w in &s.worst {
        h.push_str(&format!(
            "<tr><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td></tr>\n",
            w.index,
            f(w.propellant_margin_kg),
            esc(w.failure_class.as_deref().unwrap_or("success"))
        ));
    }
    h.push_str("</table>\n<p>Re-fly one: <code>ssto montecarlo --seed SEED --samples N --sample I --out DIR</code>.</p>\n");
    for (file, cap) in [
        ("mc_hist.svg", "Histograms of the propellant margin, the apogee error after the atmospheric coast, the correction Δv to the 400 km circular orbit and the peak dynamic pressure, over the P1–P99 range of each (the count outside is in the title)."),
        ("mc_fans.svg", "Trajectory fans: median and P25–P75 / P5–P95 bands of altitude, Mach and dynamic pressure over the successful samples among the first 100 (the samples still flying at each time, 5 s grid)."),
        ("mc_scatter.svg", "Correction Δv to the target orbit (the insertion error in velocity) against the density perturbation at 30 km and the ram/scramjet and rocket thrust multipliers; blue: success, red: failed; triangles on the top edge: above the axis (beyond the P95 of all values)."),
    ] {
        h.push_str(&format!(
            "<figure><img src=\"{file}\" alt=\"{file}\"><figcaption>{}</figcaption></figure>\n",
            esc(cap)
        ));
    }
    h.push_str("</body>\n</html>\n");
    h
}

/// Write `index.html`, `mc_hist.svg`, `mc_fans.svg` and `mc_scatter.svg` into `dir`.
pub fn write_report(dir: &Path, input: &McInput) -> Result<(), ReportError> {
    let figures: [(&'static str, (u32, u32), FigFn); 3] = [
        ("mc_hist", (960, 700), &|a| fig_hist(a, input)),
        ("mc_fans", (900, 1000), &|a| fig_fans(a, input)),
        ("mc_scatter", (1200, 420), &|a| fig_scatter(a, input)),
    ];
    super::write_figures(dir, figures, &index_html(input))
}
