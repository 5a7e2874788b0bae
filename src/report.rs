//! The HTML + SVG report of an optimized design: the paper's Table 1 comparison and its
//! Figures 6–12 redrawn from the model (seed paper, `shared/reference/paper-targets.md`).
//!
//! [`write_report`] writes `index.html` and `fig6.svg` … `fig12.svg` into a directory. The
//! figures are drawn with `plotters`' SVG backend without any font file: text goes into the SVG
//! as `<text>` elements rendered by the viewer with its own `sans-serif` font (plotters' built-in
//! "naive" layout estimate places them).
//!
//! | file | paper figure | content |
//! |---|---|---|
//! | `fig6.svg` | Fig. 6 | payload [kg] vs SQP iteration |
//! | `fig7.svg` | Fig. 7 | altitude, Mach, dynamic pressure, flight-path angle, angle of attack, throttle vs time |
//! | `fig8.svg` | Fig. 8 | thrust of each engine [MN] and altitude [km] vs time, phases shaded |
//! | `fig9.svg` | Fig. 9 | propellant by kind (LH2, LOX) |
//! | `fig10.svg` | Fig. 10 | propellant by flight phase |
//! | `fig11.svg` | Fig. 11 | TOGW distribution |
//! | `fig12.svg` | Fig. 12 | dry-weight distribution |
//!
//! Trajectory series are thinned to at most [`MAX_POINTS`] points each by min/max decimation,
//! which keeps every peak and trough.

use host_sim::evaluate::{Evaluation, Summary};
use host_sim::flight::Sample;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Everything the report shows.
pub struct ReportInput<'a> {
    /// The optimum, with its trajectory samples recorded.
    pub optimum: &'a Evaluation,
    /// The initial design's summary.
    pub initial: &'a Summary,
    /// (iteration, payload kg) of the optimizer; iteration 0 is the initial design.
    pub history: &'a [(u32, f64)],
    /// The design table, one row per parameter ([`host_sim::design::param::design_rows`]).
    pub design: &'a [host_sim::design::param::DesignRow],
}

/// At most this many points are plotted per trajectory series.
pub const MAX_POINTS: usize = 2000;

type Res<T = ()> = Result<T, Box<dyn std::error::Error>>;
type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

const FONT: &str = "sans-serif";
const W: u32 = 800;
const H: u32 = 450;

const C_TRJ: RGBColor = RGBColor(230, 120, 20);
const C_SJ: RGBColor = RGBColor(30, 100, 200);
const C_RK: RGBColor = RGBColor(200, 30, 40);
const C_ALT: RGBColor = RGBColor(40, 40, 40);
const C_LINE: RGBColor = RGBColor(20, 90, 170);
const C_PAPER: RGBColor = RGBColor(20, 20, 20);
const C_GRID: RGBColor = RGBColor(215, 215, 215);
const C_TEXT: RGBColor = RGBColor(30, 30, 30);

/// Phase code → (name, band fill, label colour).
fn phase_style(code: u8) -> (String, RGBColor, RGBColor) {
    match code {
        1 => (
            "initial ascent".into(),
            RGBColor(255, 236, 190),
            RGBColor(150, 100, 0),
        ),
        2 => (
            "cruise".into(),
            RGBColor(218, 234, 250),
            RGBColor(30, 80, 150),
        ),
        3 => (
            "pull-up".into(),
            RGBColor(214, 240, 210),
            RGBColor(30, 120, 40),
        ),
        4 => (
            "constant pitch".into(),
            RGBColor(236, 222, 246),
            RGBColor(110, 50, 150),
        ),
        n => (
            format!("phase {n}"),
            RGBColor(235, 235, 235),
            RGBColor(80, 80, 80),
        ),
    }
}

/// Bar colours of the categorical charts.
const BAR_COLORS: [RGBColor; 6] = [
    RGBColor(66, 133, 200),
    RGBColor(230, 120, 20),
    RGBColor(60, 160, 80),
    RGBColor(200, 60, 70),
    RGBColor(140, 90, 180),
    RGBColor(120, 120, 120),
];

/// Write `dir/index.html` plus `fig6.svg` … `fig12.svg` (each atomically via
/// [`crate::write_atomic`]), creating `dir` if needed.
pub fn write_report(dir: &Path, input: &ReportInput) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let s = &input.optimum.summary;
    let samples = &input.optimum.samples;
    let figures: [(&str, (u32, u32), FigFn); 7] = [
        ("fig6", (W, H), &|a| fig6(a, input.history)),
        ("fig7", (960, 800), &|a| fig7(a, samples)),
        ("fig8", (W, 480), &|a| fig8(a, samples)),
        ("fig9", (W, H), &|a| fig9(a, s)),
        ("fig10", (W, H), &|a| fig10(a, s)),
        ("fig11", (W, H), &|a| fig11(a, s)),
        ("fig12", (W, H), &|a| fig12(a, s)),
    ];
    for (name, size, draw) in figures {
        let svg = render(size, draw).map_err(|e| format!("{name}: {e}"))?;
        let path = dir.join(format!("{name}.svg"));
        crate::write_atomic(&path, svg.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let path = dir.join("index.html");
    crate::write_atomic(&path, index_html(input).as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))
}

type FigFn<'f> = &'f dyn Fn(&Area) -> Res;

/// Draw one figure into an SVG string.
fn render(size: (u32, u32), draw: FigFn) -> Res<String> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(buf)
}

// ----------------------------------------------------------------------------------------------
// Data helpers

/// Min/max decimation: at most about `max` points, keeping each bucket's extremes in time order.
fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max || max < 4 {
        return points.to_vec();
    }
    let buckets = (max - 2) / 2;
    let n = points.len();
    let mut out = Vec::with_capacity(max);
    out.push(points[0]);
    for b in 0..buckets {
        let lo = 1 + b * (n - 2) / buckets;
        let hi = 1 + (b + 1) * (n - 2) / buckets;
        if lo >= hi {
            continue;
        }
        let slice = &points[lo..hi];
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in slice.iter().enumerate() {
            if p.1 < slice[imin].1 {
                imin = i;
            }
            if p.1 > slice[imax].1 {
                imax = i;
            }
        }
        let (a, b2) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push(slice[a]);
        if b2 != a {
            out.push(slice[b2]);
        }
    }
    out.push(points[n - 1]);
    out
}

/// One trajectory series (finite points only), decimated.
fn series(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| (s.t_s, f(s)))
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    decimate(&pts, MAX_POINTS)
}

/// The runs of `pts` where the value is non-zero, each extended by its neighbouring zero
/// points so that switch-on and switch-off show as vertical steps.
fn running(pts: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut i = 0;
    while i < pts.len() {
        if pts[i].1 == 0.0 {
            i += 1;
            continue;
        }
        let start = i.saturating_sub(1);
        while i < pts.len() && pts[i].1 != 0.0 {
            i += 1;
        }
        let end = (i + 1).min(pts.len());
        runs.push(pts[start..end].to_vec());
    }
    runs
}

/// A padded axis range covering `values` (and `0` when `from_zero`).
fn axis_range(values: impl Iterator<Item = f64>, from_zero: bool, pad_top: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if from_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if hi - lo < 1e-9 * (1.0 + hi.abs()) {
        let d = if hi.abs() > 0.0 { 0.1 * hi.abs() } else { 1.0 };
        return (lo - d, hi + d);
    }
    let span = hi - lo;
    let lo = if from_zero && lo >= 0.0 {
        0.0
    } else {
        lo - 0.05 * span
    };
    (lo, hi + pad_top * span)
}

/// Contiguous phase runs: (phase code, start time, end time).
fn phase_bands(samples: &[Sample]) -> Vec<(u8, f64, f64)> {
    let mut bands: Vec<(u8, f64, f64)> = Vec::new();
    for s in samples.iter().filter(|s| s.t_s.is_finite()) {
        match bands.last_mut() {
            Some(b) if b.0 == s.phase => b.2 = s.t_s,
            Some(b) => {
                b.2 = s.t_s;
                bands.push((s.phase, s.t_s, s.t_s));
            }
            None => bands.push((s.phase, s.t_s, s.t_s)),
        }
    }
    bands
}

fn time_range(samples: &[Sample]) -> (f64, f64) {
    let t0 = samples.first().map(|s| s.t_s).unwrap_or(0.0);
    let t1 = samples.last().map(|s| s.t_s).unwrap_or(1.0);
    if t0.is_finite() && t1.is_finite() && t1 > t0 {
        (t0.min(0.0), t1)
    } else {
        (0.0, 1.0)
    }
}

/// `12345.6` → `"12,346"`.
fn grouped(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    let neg = x < 0.0;
    let digits = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    if neg && digits != "0" {
        format!("−{out}")
    } else {
        out
    }
}

/// A table value: grouped integer from 100 up, 3 decimals from 1, 4 decimals from 0.01,
/// scientific below.
fn fmt_value(x: f64) -> String {
    if !x.is_finite() {
        "–".into()
    } else if x.abs() >= 100.0 {
        grouped(x)
    } else if x.abs() >= 1.0 {
        format!("{x:.3}")
    } else if x == 0.0 || x.abs() >= 0.01 {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

fn pct(part: f64, total: f64) -> f64 {
    if total != 0.0 {
        100.0 * part / total
    } else {
        f64::NAN
    }
}

/// An axis tick label: at most 3 decimals, trailing zeros dropped (plotters' ticks are multiples
/// of 1, 2 or 5 × 10^k).
fn tick(v: f64) -> String {
    let t = format!("{v:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".into()
    } else {
        t.replace('-', "−")
    }
}

fn no_data(area: &Area, what: &str) -> Res {
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new(
        what.to_string(),
        (w as i32 / 2, h as i32 / 2),
        (FONT, 18)
            .into_font()
            .color(&C_TEXT)
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// Fig. 6

fn fig6(root: &Area, history: &[(u32, f64)]) -> Res {
    let title = "Fig. 6 — Convergence history of the objective function (payload)";
    let mut pts: Vec<(u32, f64)> = history
        .iter()
        .copied()
        .filter(|p| p.1.is_finite())
        .collect();
    pts.sort_by_key(|p| p.0);
    if pts.is_empty() {
        let area = root.titled(title, (FONT, 20))?;
        return no_data(&area, "no optimizer history");
    }
    const PAPER: f64 = 19_214.0;
    let it_max = pts.iter().map(|p| p.0).max().unwrap_or(1).max(1);
    let (y0, y1) = axis_range(pts.iter().map(|p| p.1).chain([PAPER]), true, 0.18);
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 20))
        .margin(12)
        .margin_right(28)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(0u32..it_max, y0..y1)?;
    let yfmt = |v: &f64| grouped(*v);
    chart
        .configure_mesh()
        .x_desc("SQP iteration [-]")
        .y_desc("payload [kg]")
        .x_labels((it_max as usize + 1).min(16))
        .y_labels(8)
        .y_label_formatter(&yfmt)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .bold_line_style(C_GRID)
        .light_line_style(WHITE)
        .draw()?;
    chart
        .draw_series(DashedLineSeries::new(
            [(0u32, PAPER), (it_max, PAPER)],
            8,
            6,
            C_PAPER.stroke_width(1),
        ))?
        .label("paper optimum 19,214 kg (Table 1)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], C_PAPER));
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), C_LINE.stroke_width(2)))?
        .label("model payload")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], C_LINE.stroke_width(2)));
    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, C_LINE.filled())))?;
    let first = pts[0];
    let last = pts[pts.len() - 1];
    let style = (FONT, 14).into_font().color(&C_TEXT);
    chart.draw_series([
        EmptyElement::at(first)
            + Text::new(
                format!("initial {} kg", grouped(first.1)),
                (8, 6),
                style.pos(Pos::new(HPos::Left, VPos::Top)),
            ),
        EmptyElement::at(last)
            + Text::new(
                if first.1 > 0.0 {
                    format!("optimum {} kg (×{:.2})", grouped(last.1), last.1 / first.1)
                } else {
                    format!("optimum {} kg", grouped(last.1))
                },
                (-6, -10),
                style.pos(Pos::new(HPos::Right, VPos::Bottom)),
            ),
    ])?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .margin(14)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.9))
        .border_style(C_GRID)
        .draw()?;
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// Fig. 7

struct Panel {
    title: &'static str,
    y_desc: &'static str,
    color: RGBColor,
    f: fn(&Sample) -> f64,
    from_zero: bool,
}

fn fig7(root: &Area, samples: &[Sample]) -> Res {
    let body = root.titled(
        "Fig. 7 — Atmospheric flight details of the optimum (take-off to burnout)",
        (FONT, 20),
    )?;
    if samples.is_empty() {
        return no_data(&body, "no trajectory samples recorded");
    }
    let (legend, grid) = body.split_vertically(26);
    phase_legend(&legend, samples)?;
    let panels = [
        Panel {
            title: "altitude",
            y_desc: "altitude [km]",
            color: C_ALT,
            f: |s| s.h_m / 1000.0,
            from_zero: true,
        },
        Panel {
            title: "Mach number",
            y_desc: "Mach [-]",
            color: C_SJ,
            f: |s| s.mach,
            from_zero: true,
        },
        Panel {
            title: "dynamic pressure",
            y_desc: "dyn. pressure [kPa]",
            color: C_RK,
            f: |s| s.q_pa / 1000.0,
            from_zero: true,
        },
        Panel {
            title: "flight-path angle",
            y_desc: "flight-path angle [deg]",
            color: RGBColor(40, 140, 60),
            f: |s| s.gamma_deg,
            from_zero: false,
        },
        Panel {
            title: "angle of attack",
            y_desc: "angle of attack [deg]",
            color: RGBColor(130, 60, 170),
            f: |s| s.alpha_deg,
            from_zero: false,
        },
        Panel {
            title: "air-breathing throttle",
            y_desc: "throttle φ [-]",
            color: C_TRJ,
            f: |s| s.phi,
            from_zero: true,
        },
    ];
    let (t0, t1) = time_range(samples);
    let bands = phase_bands(samples);
    for (area, p) in grid.split_evenly((3, 2)).iter().zip(panels.iter()) {
        let pts = series(samples, p.f);
        let (y0, y1) = axis_range(pts.iter().map(|q| q.1), p.from_zero, 0.08);
        let mut chart = ChartBuilder::on(area)
            .caption(p.title, (FONT, 15))
            .margin(6)
            .margin_right(16)
            .x_label_area_size(36)
            .y_label_area_size(62)
            .build_cartesian_2d(t0..t1, y0..y1)?;
        chart.draw_series(bands.iter().map(|&(code, a, b)| {
            let (_, fill, _) = phase_style(code);
            Rectangle::new([(a, y0), (b, y1)], fill.filled())
        }))?;
        let yfmt = |v: &f64| tick(*v);
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc(p.y_desc)
            .x_labels(6)
            .y_labels(5)
            .y_label_formatter(&yfmt)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .bold_line_style(C_GRID.mix(0.8))
            .light_line_style(TRANSPARENT)
            .draw()?;
        chart.draw_series(LineSeries::new(pts, p.color.stroke_width(2)))?;
    }
    Ok(())
}

/// A row of phase swatches with their names, centred in `area`.
fn phase_legend(area: &Area, samples: &[Sample]) -> Res {
    let mut codes: Vec<u8> = Vec::new();
    for b in phase_bands(samples) {
        if !codes.contains(&b.0) {
            codes.push(b.0);
        }
    }
    let items: Vec<(String, RGBColor)> = codes
        .iter()
        .map(|&c| {
            let (name, fill, _) = phase_style(c);
            (name, fill)
        })
        .collect();
    let char_w = 5.4;
    let widths: Vec<i32> = items
        .iter()
        .map(|(n, _)| 22 + (n.chars().count() as f64 * char_w) as i32 + 28)
        .collect();
    let total: i32 = widths.iter().sum::<i32>() + 70;
    let (w, h) = area.dim_in_pixel();
    let mut x = (w as i32 - total) / 2;
    let y = h as i32 / 2;
    let style = (FONT, 14).into_font().color(&C_TEXT);
    area.draw(&Text::new(
        "phases:",
        (x, y),
        style.pos(Pos::new(HPos::Left, VPos::Center)),
    ))?;
    x += 70;
    for ((name, fill), wdt) in items.iter().zip(widths) {
        area.draw(&Rectangle::new(
            [(x, y - 7), (x + 16, y + 7)],
            fill.filled(),
        ))?;
        area.draw(&Rectangle::new([(x, y - 7), (x + 16, y + 7)], C_GRID))?;
        area.draw(&Text::new(
            name.clone(),
            (x + 22, y),
            style.pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
        x += wdt;
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// Fig. 8

fn fig8(root: &Area, samples: &[Sample]) -> Res {
    let body = root.titled(
        "Fig. 8 — Altitude and thrust of each engine vs time",
        (FONT, 20),
    )?;
    if samples.is_empty() {
        return no_data(&body, "no trajectory samples recorded");
    }
    let mn = 1e-6;
    let trj = series(samples, |s| s.thrust_turboramjet_n * mn);
    let sj = series(samples, |s| s.thrust_ramscramjet_n * mn);
    let rk = series(samples, |s| s.thrust_rocket_n * mn);
    let alt = series(samples, |s| s.h_m / 1000.0);
    let (t0, t1) = time_range(samples);
    let (f0, f1) = axis_range(trj.iter().chain(&sj).chain(&rk).map(|p| p.1), true, 0.12);
    let (h0, h1) = axis_range(alt.iter().map(|p| p.1), true, 0.12);
    let label_rows = 2;
    let row_h = 18;
    let mut chart = ChartBuilder::on(&body)
        .margin(10)
        .margin_top(6 + label_rows * row_h)
        .x_label_area_size(44)
        .y_label_area_size(62)
        .right_y_label_area_size(62)
        .build_cartesian_2d(t0..t1, f0..f1)?
        .set_secondary_coord(t0..t1, h0..h1);
    let bands = phase_bands(samples);
    chart.draw_series(bands.iter().map(|&(code, a, b)| {
        let (_, fill, _) = phase_style(code);
        Rectangle::new([(a, f0), (b, f1)], fill.filled())
    }))?;
    let ffmt = |v: &f64| tick(*v);
    let hfmt = |v: &f64| tick(*v);
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc("thrust [MN]")
        .x_labels(10)
        .y_labels(8)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&ffmt)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .bold_line_style(C_GRID.mix(0.8))
        .light_line_style(TRANSPARENT)
        .draw()?;
    chart
        .configure_secondary_axes()
        .y_desc("altitude [km]")
        .y_labels(8)
        .y_label_formatter(&hfmt)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .draw()?;
    for (pts, color, name) in [
        (trj, C_TRJ, "turboramjet thrust"),
        (sj, C_SJ, "ram/scramjet thrust"),
        (rk, C_RK, "rocket thrust"),
    ] {
        // Only where the engine runs: no lines piled up along the time axis.
        let mut first = true;
        for run in running(&pts) {
            let anno = chart.draw_series(LineSeries::new(run, color.stroke_width(2)))?;
            if first {
                anno.label(name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2))
                });
                first = false;
            }
        }
    }
    chart
        .draw_secondary_series(DashedLineSeries::new(alt, 9, 4, C_ALT.stroke_width(2)))?
        .label("altitude (right axis)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], C_ALT.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperMiddle)
        .margin(10)
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.9))
        .border_style(C_GRID)
        .draw()?;

    // Phase labels in the strip above the plot, centred on their bands, staggered when they
    // would overlap.
    let top = chart.backend_coord(&(t0, f1)).1;
    let (px0, px1) = (
        chart.backend_coord(&(t0, f0)).0,
        chart.backend_coord(&(t1, f0)).0,
    );
    let char_w = 7.0;
    // Rows counted from the plot upwards; each label takes the lowest row where it fits.
    let mut row_end = vec![i32::MIN; label_rows as usize];
    let mut placed: Vec<(String, RGBColor, i32, i32, i32, usize)> = Vec::new();
    for &(code, a, b) in &bands {
        let (name, _, ink) = phase_style(code);
        let xa = chart.backend_coord(&(a, f0)).0;
        let xb = chart.backend_coord(&(b, f0)).0;
        let cx = (xa + xb) / 2;
        let half = (name.chars().count() as f64 * char_w / 2.0) as i32 + 2;
        let lx = cx.clamp(px0 + half, (px1 - half).max(px0 + half));
        let row = row_end
            .iter()
            .position(|&end| lx - half > end + 6)
            .unwrap_or(label_rows as usize - 1);
        row_end[row] = lx + half;
        placed.push((name, ink, cx, lx, half, row));
    }
    for (name, ink, cx, lx, _, row) in &placed {
        let ly = top - 4 - *row as i32 * row_h;
        // `backend_coord` is absolute: draw on the untranslated root.
        root.draw(&Text::new(
            name.clone(),
            (*lx, ly),
            (FONT, 14)
                .into_font()
                .color(ink)
                .pos(Pos::new(HPos::Center, VPos::Bottom)),
        ))?;
        // A leader down to the band unless a label in a lower row is in the way.
        let blocked = placed
            .iter()
            .any(|o| o.5 < *row && (o.3 - o.4..=o.3 + o.4).contains(cx));
        if !blocked {
            root.draw(&PathElement::new(
                vec![(*cx, ly + 1), (*cx, top)],
                ink.stroke_width(1),
            ))?;
        }
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// Figs. 9–12: bar charts

struct Bar {
    name: String,
    value: f64,
    labels: Vec<String>,
    paper: Option<f64>,
}

fn bar_chart(
    root: &Area,
    title: &str,
    y_desc: &str,
    bars: &[Bar],
    paper_label: &str,
    unit_fmt: &dyn Fn(f64) -> String,
) -> Res {
    if bars.is_empty() || bars.iter().all(|b| !b.value.is_finite()) {
        let area = root.titled(title, (FONT, 20))?;
        return no_data(&area, "no data");
    }
    // An integer range a..b is inclusive in plotters' segmented coordinates: 0..n−1 gives n bars.
    let last = bars.len().max(2) as u32 - 1;
    let (y0, y1) = axis_range(
        bars.iter()
            .map(|b| b.value)
            .chain(bars.iter().filter_map(|b| b.paper)),
        true,
        // Headroom for the value labels and, when there are paper markers, the legend.
        if bars.iter().any(|b| b.paper.is_some()) {
            0.32
        } else {
            0.2
        },
    );
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 20))
        .margin(12)
        .margin_right(20)
        .x_label_area_size(40)
        .y_label_area_size(58)
        .build_cartesian_2d((0u32..last).into_segmented(), y0..y1)?;
    let names: Vec<String> = bars.iter().map(|b| b.name.clone()).collect();
    let xfmt = move |v: &SegmentValue<u32>| match v {
        SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
            names.get(*i as usize).cloned().unwrap_or_default()
        }
        SegmentValue::Last => String::new(),
    };
    let yfmt = |v: &f64| unit_fmt(*v);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .y_desc(y_desc)
        .x_labels(bars.len())
        .y_labels(8)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .x_label_style((FONT, 15))
        .y_label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .bold_line_style(C_GRID)
        .light_line_style(WHITE)
        .draw()?;
    let seg_px = {
        let a = chart.backend_coord(&(SegmentValue::Exact(0), y0)).0;
        let b = chart.backend_coord(&(SegmentValue::Exact(1), y0)).0;
        (b - a).max(4)
    };
    let bar_margin = (f64::from(seg_px) * 0.22) as u32;
    let half_bar = (seg_px - 2 * bar_margin as i32) / 2;
    let finite = || {
        bars.iter()
            .enumerate()
            .filter(|b| b.1.value.is_finite())
            .map(|(i, b)| (i as u32, b))
    };
    chart.draw_series(finite().map(|(i, b)| {
        let color = BAR_COLORS[i as usize % BAR_COLORS.len()];
        let mut r = Rectangle::new(
            [
                (SegmentValue::Exact(i), 0.0),
                (SegmentValue::Exact(i + 1), b.value),
            ],
            color.mix(0.85).filled(),
        );
        r.set_margin(0, 0, bar_margin, bar_margin);
        r
    }))?;
    // Paper values: a black bar-wide marker (with end ticks) at the paper's height.
    let mut first = true;
    for (i, b) in finite() {
        if let Some(p) = b.paper.filter(|p| p.is_finite()) {
            let w = half_bar + 8;
            let anno = chart.draw_series([EmptyElement::at((SegmentValue::CenterOf(i), p))
                + PathElement::new(vec![(-w, 0), (w, 0)], C_PAPER.stroke_width(3))
                + PathElement::new(vec![(-w, -5), (-w, 5)], C_PAPER.stroke_width(2))
                + PathElement::new(vec![(w, -5), (w, 5)], C_PAPER.stroke_width(2))])?;
            if first {
                anno.label(paper_label).legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], C_PAPER.stroke_width(3))
                });
                first = false;
            }
        }
    }
    // Value labels above the bar and above the paper marker, whichever is higher.
    let text = (FONT, 14).into_font().color(&C_TEXT);
    for (i, b) in finite() {
        let k = b.labels.len() as i32;
        let top = b
            .value
            .max(b.paper.filter(|p| p.is_finite()).unwrap_or(b.value));
        for (j, l) in b.labels.iter().enumerate() {
            let dy = -8 - (k - 1 - j as i32) * 17;
            chart.draw_series([EmptyElement::at((SegmentValue::CenterOf(i), top))
                + Text::new(
                    l.clone(),
                    (0, dy),
                    text.pos(Pos::new(HPos::Center, VPos::Bottom)),
                )])?;
        }
    }
    if !first {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .margin(10)
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.9))
            .border_style(C_GRID)
            .draw()?;
    }
    Ok(())
}

fn fig9(root: &Area, s: &Summary) -> Res {
    let tot = s.lh2_kg + s.lox_kg;
    let bars = [("LH2", s.lh2_kg, 60.0), ("LOX", s.lox_kg, 40.0)]
        .into_iter()
        .map(|(name, kg, paper)| Bar {
            name: name.into(),
            value: pct(kg, tot),
            labels: vec![
                format!("{:.1} %", pct(kg, tot)),
                format!("{} kg", grouped(kg)),
            ],
            paper: Some(paper),
        })
        .collect::<Vec<_>>();
    bar_chart(
        root,
        "Fig. 9 — Propellant consumption by kind",
        "share of propellant [%]",
        &bars,
        "paper ≈ 60 % LH2 / 40 % LOX",
        &|v| format!("{v:.0}"),
    )
}

fn fig10(root: &Area, s: &Summary) -> Res {
    let p = &s.propellant_by_phase_kg;
    let tot = s.propellant_kg;
    let bars = [
        ("initial ascent", p.initial_ascent, 2.0),
        ("cruise", p.cruise, 48.0),
        ("pull-up", p.pull_up, 22.0),
        ("constant pitch", p.constant_pitch, 27.0),
        ("circularization", p.circularization, 1.0),
    ]
    .into_iter()
    .map(|(name, kg, paper)| Bar {
        name: name.into(),
        value: pct(kg, tot),
        labels: vec![
            format!("{:.1} %", pct(kg, tot)),
            format!("{} kg", grouped(kg)),
        ],
        paper: Some(paper),
    })
    .collect::<Vec<_>>();
    bar_chart(
        root,
        "Fig. 10 — Propellant consumption of each flight phase",
        "share of total propellant [%]",
        &bars,
        "paper (Fig. 10; initial ascent = rest)",
        &|v| format!("{v:.0}"),
    )
}

fn fig11(root: &Area, s: &Summary) -> Res {
    const PAPER_TOGW: f64 = 416_000.0;
    const PAPER: [f64; 3] = [19_214.0, 115_417.0, 275_851.0];
    let paper_reserve = PAPER_TOGW - PAPER.iter().sum::<f64>();
    let bars = [
        ("payload", s.payload_kg, PAPER[0]),
        ("dry weight", s.dry_mass_kg, PAPER[1]),
        ("propellant", s.propellant_kg, PAPER[2]),
        ("reserves", s.reserve_kg, paper_reserve),
    ]
    .into_iter()
    .map(|(name, kg, paper)| Bar {
        name: name.into(),
        value: pct(kg, s.togw_kg),
        labels: vec![
            format!("{:.1} %", pct(kg, s.togw_kg)),
            format!("{} kg", grouped(kg)),
        ],
        paper: Some(pct(paper, PAPER_TOGW)),
    })
    .collect::<Vec<_>>();
    bar_chart(
        root,
        &format!(
            "Fig. 11 — Take-off gross weight distribution (TOGW {} kg)",
            grouped(s.togw_kg)
        ),
        "share of TOGW [%]",
        &bars,
        "paper (Table 1)",
        &|v| format!("{v:.0}"),
    )
}

fn fig12(root: &Area, s: &Summary) -> Res {
    let d = &s.dry_mass_breakdown_kg;
    let tot = s.dry_mass_kg;
    let bars = [
        ("structure", d.structure, None),
        ("TPS", d.tps, None),
        ("tanks", d.tanks, Some(40.0)),
        ("engines", d.engines, Some(40.0)),
        ("subsystems", d.subsystems, None),
    ]
    .into_iter()
    .map(|(name, kg, paper)| Bar {
        name: name.into(),
        value: kg / 1000.0,
        labels: vec![
            format!("{:.1} t", kg / 1000.0),
            format!("{:.1} %", pct(kg, tot)),
        ],
        paper,
    })
    .collect::<Vec<_>>();
    bar_chart(
        root,
        &format!(
            "Fig. 12 — Dry weight distribution (dry weight {:.1} t)",
            tot / 1000.0
        ),
        "mass [t]",
        &bars,
        "paper ≈ 40 t (Fig. 12)",
        &|v| format!("{v:.0}"),
    )
}

// ----------------------------------------------------------------------------------------------
// index.html

/// Escape text for HTML content and attribute values.
fn esc(s: &str) -> String {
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

fn index_html(input: &ReportInput) -> String {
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
        esc(s.status),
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
                "Propellant consumption by kind: LH2 {} kg, LOX {} kg (paper: ≈ 60 % / 40 %).",
                grouped(s.lh2_kg),
                grouped(s.lox_kg)
            ),
        ),
        (
            10,
            "Share of the total propellant consumed in each flight phase, circularization burn \
             included (paper: cruise ≈ 48 %, pull-up ≈ 22 %, constant pitch ≈ 27 %, \
             circularization ≈ 1 %)."
                .to_string(),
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
            "Dry weight distribution among structure (body, thrust structure, landing gear), \
             thermal protection, tanks, engines and subsystems (paper: structure + TPS ≈ 35 t, \
             tanks ≈ 40 t, engines ≈ 40 t)."
                .to_string(),
        ),
    ];
    for (n, caption) in figures {
        h.push_str(&format!(
            "<figure id=\"fig{n}\">\n<img src=\"fig{n}.svg\" alt=\"Figure {n}\">\n\
             <figcaption><b>Figure {n}</b> (paper Fig. {n}). {}</figcaption>\n</figure>\n",
            esc(&caption)
        ));
    }
    h.push_str("</body>\n</html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimate_keeps_extremes_and_bounds() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| {
                let t = f64::from(i);
                (t, if i == 4321 { 100.0 } else { (t / 50.0).sin() })
            })
            .collect();
        let d = decimate(&pts, 500);
        assert!(d.len() <= 500, "{}", d.len());
        assert!(d.contains(&(4321.0, 100.0)));
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn escape_and_formatting() {
        assert_eq!(
            esc("<a href=\"x\">&'</a>"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;"
        );
        assert_eq!(grouped(1_234_567.4), "1,234,567");
        assert_eq!(grouped(999.0), "999");
        assert_eq!(fmt_value(0.00118), "1.180e-3");
        assert_eq!(fmt_value(0.0461), "0.0461");
        assert_eq!(fmt_value(f64::NAN), "–");
    }

    #[test]
    fn degenerate_input_still_writes_every_file() {
        let m = host_sim::config::Mission::reference();
        let mut ev = host_sim::evaluate::evaluate(&m, false);
        ev.samples.clear();
        ev.summary.propellant_kg = 0.0;
        ev.summary.lh2_kg = 0.0;
        ev.summary.lox_kg = 0.0;
        ev.summary.payload_kg = f64::NAN;
        let initial = ev.summary.clone();
        let dir = std::env::temp_dir().join(format!("ssto_report_empty_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let input = ReportInput {
            optimum: &ev,
            initial: &initial,
            history: &[],
            design: &[],
        };
        write_report(&dir, &input).expect("report written");
        for f in [
            "index.html",
            "fig6.svg",
            "fig7.svg",
            "fig8.svg",
            "fig9.svg",
            "fig10.svg",
            "fig11.svg",
            "fig12.svg",
        ] {
            let text = std::fs::read_to_string(dir.join(f)).expect(f);
            assert!(text.len() > 200, "{f}");
        }
        let fig7 = std::fs::read_to_string(dir.join("fig7.svg")).expect("fig7");
        assert!(fig7.contains("no trajectory samples recorded"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn writes_report_with_figures() {
        let m = host_sim::config::Mission::reference();
        let ev = host_sim::evaluate::evaluate(&m, true);
        assert!(!ev.samples.is_empty());
        let mut initial = ev.summary.clone();
        initial.payload_kg *= 0.5;
        let history: Vec<(u32, f64)> = (0..=8)
            .map(|i| {
                let x = f64::from(i) / 8.0;
                (
                    i,
                    initial.payload_kg + (ev.summary.payload_kg - initial.payload_kg) * x.sqrt(),
                )
            })
            .collect();
        let row = |name: &str, unit: &str, initial, optimum| host_sim::design::param::DesignRow {
            name: name.to_string(),
            unit: unit.to_string(),
            initial,
            optimum,
        };
        let design = vec![
            row("cruise dynamic pressure <q>", "Pa", 80_000.0, 90_000.0),
            row("pull-up rate", "rad/s", 1e-5, 1.02e-5),
        ];
        let dir = std::env::temp_dir().join(format!("ssto_report_test_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let input = ReportInput {
            optimum: &ev,
            initial: &initial,
            history: &history,
            design: &design,
        };
        write_report(&dir, &input).expect("report written");

        let html = std::fs::read_to_string(dir.join("index.html")).expect("index.html");
        assert!(html.len() > 3000);
        assert!(html.contains("cruise dynamic pressure &lt;q&gt;"));
        assert!(!html.contains("<q>"));
        assert!(html.contains("payload"));
        assert!(html.contains("19,214"));
        for n in 6..=12 {
            assert!(html.contains(&format!("<img src=\"fig{n}.svg\"")), "fig{n}");
            assert!(html.contains(&format!("paper Fig. {n}")), "fig{n}");
        }

        let expect: [(&str, &[&str]); 7] = [
            ("fig6", &["SQP iteration [-]", "payload [kg]", "Fig. 6"]),
            (
                "fig7",
                &[
                    "time [s]",
                    "altitude [km]",
                    "Mach [-]",
                    "dyn. pressure [kPa]",
                    "flight-path angle [deg]",
                    "angle of attack [deg]",
                ],
            ),
            (
                "fig8",
                &[
                    "time [s]",
                    "thrust [MN]",
                    "altitude [km]",
                    "turboramjet",
                    "ram/scramjet",
                    "rocket",
                    "initial ascent",
                    "cruise",
                    "pull-up",
                    "constant pitch",
                ],
            ),
            ("fig9", &["share of propellant [%]", "LH2", "LOX"]),
            (
                "fig10",
                &["share of total propellant [%]", "cruise", "circularization"],
            ),
            ("fig11", &["share of TOGW [%]", "payload", "reserves"]),
            (
                "fig12",
                &["mass [t]", "structure", "TPS", "tanks", "engines"],
            ),
        ];
        for (name, labels) in expect {
            let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).expect(name);
            assert!(svg.starts_with("<svg"), "{name}");
            assert!(svg.trim_end().ends_with("</svg>"), "{name}");
            assert!(svg.len() > 2000, "{name}: {} bytes", svg.len());
            assert!(svg.len() < 400_000, "{name}: {} bytes", svg.len());
            for l in labels {
                assert!(svg.contains(l), "{name} lacks {l:?}");
            }
        }
        if std::env::var_os("SSTO_REPORT_KEEP").is_none() {
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}
