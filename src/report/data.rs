//! Data and text helpers of the report: min/max decimation of trajectory series, engine-on runs,
//! padded axis ranges, phase bands, and number formatting (grouped digits, table values, ticks).
//!
//! Decimation keeps, in each of `(max − 2) / 2` equal buckets of the series, the bucket's minimum
//! and maximum in time order, plus the first and last points: every peak and trough survives.

use super::{Area, Res, C_TEXT, FONT};
use host_sim::mission::flight::Sample;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Min/max decimation: at most about `max` points, keeping each bucket's extremes in time order.
pub(super) fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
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
pub(super) fn series(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| (s.t_s, f(s)))
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    decimate(&pts, super::MAX_POINTS)
}

/// The runs of `pts` where the value is non-zero, each extended by its neighbouring zero
/// points so that switch-on and switch-off show as vertical steps.
pub(super) fn running(pts: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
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
pub(super) fn axis_range(
    values: impl Iterator<Item = f64>,
    from_zero: bool,
    pad_top: f64,
) -> (f64, f64) {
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
pub(super) fn phase_bands(samples: &[Sample]) -> Vec<(u8, f64, f64)> {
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

pub(super) fn time_range(samples: &[Sample]) -> (f64, f64) {
    let t0 = samples.first().map(|s| s.t_s).unwrap_or(0.0);
    let t1 = samples.last().map(|s| s.t_s).unwrap_or(1.0);
    if t0.is_finite() && t1.is_finite() && t1 > t0 {
        (t0.min(0.0), t1)
    } else {
        (0.0, 1.0)
    }
}

/// `12345.6` → `"12,346"`.
pub(super) fn grouped(x: f64) -> String {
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
pub(super) fn fmt_value(x: f64) -> String {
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

pub(super) fn pct(part: f64, total: f64) -> f64 {
    if total != 0.0 {
        100.0 * part / total
    } else {
        f64::NAN
    }
}

/// An axis tick label: at most 3 decimals, trailing zeros dropped (plotters' ticks are multiples
/// of 1, 2 or 5 × 10^k).
pub(super) fn tick(v: f64) -> String {
    let t = format!("{v:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".into()
    } else {
        t.replace('-', "−")
    }
}

pub(super) fn no_data(area: &Area, what: &str) -> Res {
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
