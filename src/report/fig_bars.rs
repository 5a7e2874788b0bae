//! Figs. 9–12 of the paper redrawn as bar charts, each with the paper's value as a marker
//! ([`host_sim::paper`]): Fig. 9 propellant by kind [% of propellant], Fig. 10 propellant by
//! flight phase [% of propellant], Fig. 11 TOGW distribution [% of TOGW], Fig. 12 dry-weight
//! distribution [t].

use super::data::{axis_range, grouped, no_data, pct};
use super::{Area, Res, BAR_COLORS, C_GRID, C_PAPER, C_TEXT, FONT};
use host_sim::mission::evaluate::Summary;
use host_sim::paper;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

pub(super) fn fig9(root: &Area, s: &Summary) -> Res {
    let tot = s.lh2_kg + s.lox_kg;
    let bars = [
        ("LH2", s.lh2_kg, paper::LH2_SHARE_PCT.value),
        ("LOX", s.lox_kg, paper::LOX_SHARE_PCT),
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
        "Fig. 9 — Propellant consumption by kind",
        "share of propellant [%]",
        &bars,
        &format!(
            "paper ≈ {:.0} % LH2 / {:.0} % LOX",
            paper::LH2_SHARE_PCT.value,
            paper::LOX_SHARE_PCT
        ),
        &|v| format!("{v:.0}"),
    )
}

pub(super) fn fig10(root: &Area, s: &Summary) -> Res {
    let p = &s.propellant_by_phase_kg;
    let tot = s.propellant_kg;
    let bars = [
        (
            "initial ascent",
            p.initial_ascent,
            paper::INITIAL_ASCENT_SHARE_PCT,
        ),
        ("cruise", p.cruise, paper::CRUISE_SHARE_PCT.value),
        ("pull-up", p.pull_up, paper::PULL_UP_SHARE_PCT.value),
        (
            "constant pitch",
            p.constant_pitch,
            paper::CONSTANT_PITCH_SHARE_PCT.value,
        ),
        (
            "circularization",
            p.circularization,
            paper::CIRCULARIZATION_SHARE_PCT.value,
        ),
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

pub(super) fn fig11(root: &Area, s: &Summary) -> Res {
    const PAPER_TOGW: f64 = paper::TOGW_KG;
    const PAPER: [f64; 3] = [
        paper::PAYLOAD_KG.value,
        paper::DRY_WEIGHT_KG.value,
        paper::PROPELLANT_KG.value,
    ];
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

pub(super) fn fig12(root: &Area, s: &Summary) -> Res {
    let d = &s.dry_mass_breakdown_kg;
    let tot = s.dry_mass_kg;
    let bars = [
        ("structure", d.structure, None),
        ("TPS", d.tps, None),
        ("tanks", d.tanks, Some(paper::TANKS_T)),
        ("engines", d.engines, Some(paper::ENGINES_T)),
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
        // One legend entry for both markers (tanks and engines are both ≈ 40 t in Fig. 12).
        &format!("paper ≈ {:.0} t (Fig. 12)", paper::TANKS_T),
        &|v| format!("{v:.0}"),
    )
}
