//! Fig. 6 of the paper redrawn: payload [kg] at each SQP iteration (iteration 0 = the initial
//! design), with the paper's optimum payload (Table 1, [`host_sim::paper::PAYLOAD_KG`]) dashed.

use super::data::{axis_range, grouped, no_data};
use super::{Area, Res, C_GRID, C_LINE, C_PAPER, C_TEXT, FONT};
use host_sim::paper;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub(super) fn fig6(root: &Area, history: &[(u32, f64)]) -> Res {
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
    const PAPER: f64 = paper::PAYLOAD_KG.value;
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
        .label(format!("paper optimum {} kg (Table 1)", grouped(PAPER)))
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
