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
//! | `fig6.svg` | Fig. 6 | payload \[kg\] vs SQP iteration |
//! | `fig7.svg` | Fig. 7 | altitude, Mach, dynamic pressure, flight-path angle, angle of attack, throttle vs time |
//! | `fig8.svg` | Fig. 8 | thrust of each engine \[MN\] and altitude \[km\] vs time, phases shaded |
//! | `fig9.svg` | Fig. 9 | propellant by kind (LH2, LOX) |
//! | `fig10.svg` | Fig. 10 | propellant by flight phase |
//! | `fig11.svg` | Fig. 11 | TOGW distribution |
//! | `fig12.svg` | Fig. 12 | dry-weight distribution |
//!
//! With a processor-in-the-loop run ([`ReportInput::pil`], from `ssto pil --json`) the page
//! gains its section (`pil.rs`): instructions per step in total and per flight phase against
//! the issue-12 budget, the cycle estimate and its assumptions, stack, flash and RAM.
//!
//! Trajectory series are thinned to at most [`MAX_POINTS`] points each by min/max decimation,
//! which keeps every peak and trough.

mod data;
mod fig_bars;
mod fig_history;
mod fig_trajectory;
mod html;
pub mod montecarlo;
mod pil;
#[cfg(test)]
mod tests;

use fig_bars::{fig10, fig11, fig12, fig9};
use fig_history::fig6;
use fig_trajectory::{fig7, fig8};
use host_sim::mission::evaluate::{Evaluation, Summary};
use html::index_html;
pub use pil::{InsnRow, PilSection};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Why [`write_report`] failed: the directory, file or figure, and the underlying error.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The report directory could not be created.
    #[error("{}: cannot create: {source}", dir.display())]
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A report file could not be written (atomically, see [`crate::write_atomic`]).
    #[error("{}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error("{figure}: {source}")]
    Plot {
        /// The figure's file stem (`fig6` … `fig12`).
        figure: &'static str,
        /// The plotters error.
        source: PlotError,
    },
}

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
    /// A processor-in-the-loop run of the design (`ssto pil --json`), shown in its own
    /// section when given.
    pub pil: Option<&'a PilSection>,
}

/// At most this many points are plotted per trajectory series.
pub const MAX_POINTS: usize = 2000;

/// A drawing error of plotters' SVG backend.
pub type PlotError = DrawingAreaErrorKind<std::io::Error>;

type Res<T = ()> = Result<T, PlotError>;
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
pub fn write_report(dir: &Path, input: &ReportInput) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    })?;
    let s = &input.optimum.summary;
    let samples = &input.optimum.samples;
    let figures: [(&'static str, (u32, u32), FigFn); 7] = [
        ("fig6", (W, H), &|a| fig6(a, input.history)),
        ("fig7", (960, 800), &|a| fig7(a, samples)),
        ("fig8", (W, 480), &|a| fig8(a, samples)),
        ("fig9", (W, H), &|a| fig9(a, s)),
        ("fig10", (W, H), &|a| fig10(a, s)),
        ("fig11", (W, H), &|a| fig11(a, s)),
        ("fig12", (W, H), &|a| fig12(a, s)),
    ];
    write_figures(dir, figures, &index_html(input))
}

/// Render each `(name, (width, height), draw)` figure to `dir/name.svg`, then write `index` to
/// `dir/index.html`, each atomically ([`crate::write_atomic`]); the first failure is returned.
pub(crate) fn write_figures<const N: usize>(
    dir: &Path,
    figures: [(&'static str, (u32, u32), FigFn); N],
    index: &str,
) -> Result<(), ReportError> {
    let write = |path: PathBuf, bytes: &[u8]| {
        crate::write_atomic(&path, bytes).map_err(|source| ReportError::Write { path, source })
    };
    for (name, size, draw) in figures {
        let svg = render(size, draw).map_err(|source| ReportError::Plot {
            figure: name,
            source,
        })?;
        write(dir.join(format!("{name}.svg")), svg.as_bytes())?;
    }
    write(dir.join("index.html"), index.as_bytes())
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
