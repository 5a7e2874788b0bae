//! Figs. 7 and 8 of the paper redrawn from the optimum's trajectory samples: Fig. 7 the
//! atmospheric flight (altitude [km], Mach [-], dynamic pressure [kPa], flight-path angle [deg],
//! angle of attack [deg], air-breathing throttle φ [-] vs time [s]); Fig. 8 the thrust of each
//! engine [MN] (left axis) and altitude [km] (right axis) vs time [s], flight phases shaded.

use super::data::{axis_range, no_data, phase_bands, running, series, tick, time_range};
use super::{phase_style, Area, Res, C_ALT, C_GRID, C_RK, C_SJ, C_TEXT, C_TRJ, FONT};
use host_sim::mission::flight::Sample;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

struct Panel {
    title: &'static str,
    y_desc: &'static str,
    color: RGBColor,
    f: fn(&Sample) -> f64,
    from_zero: bool,
}

pub(super) fn fig7(root: &Area, samples: &[Sample]) -> Res {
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

pub(super) fn fig8(root: &Area, samples: &[Sample]) -> Res {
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
