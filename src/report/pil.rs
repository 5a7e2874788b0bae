//! The processor-in-the-loop section of the report: the figures of one `ssto pil --json` run
//! (its `hil` object, `src/pil.rs`) — digest against the in-process one, Thumb-2 instructions per
//! step in total and per flight phase (mean, p99, max), the issue-12 budget, the cycle estimate
//! with its assumptions, stack high-water mark, flash and static RAM.
//!
//! qemu counts instructions, not cycles: the time per step is an estimate, instructions × an
//! assumed 1.25–1.5 cycles per instruction at an assumed 168 MHz clock (the values the run
//! recorded in `worst_step_estimate_us`).

use super::data::grouped;
use super::html::esc;
use serde_json::Value;

/// Issue-12 budget of the mean step, Thumb-2 instructions.
pub const BUDGET_MEAN_INSNS: u64 = 40_000;
/// Issue-12 budget of the longest step, Thumb-2 instructions.
pub const BUDGET_MAX_INSNS: u64 = 64_000;
/// Issue-12 budget of the stack, bytes.
pub const BUDGET_STACK_BYTES: u64 = 2048;
/// Issue-12 budget of the flash image, bytes.
pub const BUDGET_FLASH_BYTES: u64 = 32 * 1024;

/// Instruction counts of one group of steps (all, or one phase), Thumb-2 instructions.
#[derive(Debug, Clone, PartialEq)]
pub struct InsnRow {
    /// "all steps" or the phase name.
    pub name: String,
    /// Steps, count.
    pub count: u64,
    /// Mean, instructions.
    pub mean: u64,
    /// Nearest-rank median, instructions.
    pub median: u64,
    /// Nearest-rank 99th percentile, instructions.
    pub p99: u64,
    /// Longest step, instructions.
    pub max: u64,
    /// Steps above 64,000 instructions, count.
    pub over: u64,
}

/// What the PIL section shows, read from the JSON of `ssto pil --json`.
#[derive(Debug, Clone, PartialEq)]
pub struct PilSection {
    /// Trajectory digest of the PIL flight.
    pub digest: String,
    /// The in-process digest it is compared with.
    pub in_process_digest: String,
    /// True if both (and the step counts) are equal.
    pub matches: bool,
    /// The target and meter description.
    pub target: String,
    /// All steps.
    pub total: InsnRow,
    /// Per flight phase, in phase order (phases without steps are absent).
    pub phases: Vec<InsnRow>,
    /// Painted-stack high-water mark of the step path, bytes.
    pub stack_bytes: u64,
    /// Flash image, bytes (`None`: llvm-size was not available).
    pub flash_bytes: Option<u64>,
    /// Static RAM, bytes (`None`: llvm-size was not available).
    pub static_ram_bytes: Option<u64>,
    /// Clock of the cycle estimate, Hz.
    pub clock_hz: f64,
    /// Cycles per instruction of the estimate, (low, high), assumed.
    pub cpi: (f64, f64),
}

fn u(v: &Value, key: &str) -> Result<u64, String> {
    v.get(key)
        .and_then(Value::as_u64)
        .ok_or_else(|| key.to_string())
}

fn row(name: &str, v: &Value) -> Result<InsnRow, String> {
    Ok(InsnRow {
        name: name.to_string(),
        count: u(v, "count")?,
        mean: u(v, "mean")?,
        median: u(v, "median")?,
        p99: u(v, "p99")?,
        max: u(v, "max")?,
        over: u(v, "over_64000")?,
    })
}

impl PilSection {
    /// Read the section from the JSON of `ssto pil --json`; the error names the missing or
    /// mistyped key (`hil.thumb2_instructions_per_step.mean`, ...).
    ///
    /// # Errors
    ///
    /// The dotted path of the first key that is missing or of the wrong type.
    pub fn from_json(v: &Value) -> Result<Self, String> {
        let h = v.get("hil").ok_or("hil")?;
        let pre = |k: String| format!("hil.{k}");
        let s = |key: &str| {
            h.get(key)
                .and_then(Value::as_str)
                .map(str::to_string)
                .ok_or_else(|| pre(key.into()))
        };
        let ins = h
            .get("thumb2_instructions_per_step")
            .ok_or_else(|| pre("thumb2_instructions_per_step".into()))?;
        let total =
            row("all steps", ins).map_err(|k| pre(format!("thumb2_instructions_per_step.{k}")))?;
        let phases = h
            .get("thumb2_instructions_per_phase")
            .and_then(Value::as_array)
            .ok_or_else(|| pre("thumb2_instructions_per_phase".into()))?
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let name = p
                    .get("phase")
                    .and_then(Value::as_str)
                    .ok_or_else(|| format!("hil.thumb2_instructions_per_phase[{i}].phase"))?;
                row(name, p).map_err(|k| format!("hil.thumb2_instructions_per_phase[{i}].{k}"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let est = h
            .get("worst_step_estimate_us")
            .ok_or_else(|| pre("worst_step_estimate_us".into()))?;
        let f = |key: &str| {
            est.get(key)
                .and_then(Value::as_f64)
                .ok_or_else(|| pre(format!("worst_step_estimate_us.{key}")))
        };
        let fp = h.get("footprint").filter(|f| !f.is_null());
        let fp_u = |key: &str| fp.and_then(|f| f.get(key)).and_then(Value::as_u64);
        Ok(Self {
            digest: v
                .get("trajectory_digest")
                .and_then(Value::as_str)
                .ok_or("trajectory_digest")?
                .to_string(),
            in_process_digest: s("in_process_digest")?,
            matches: h
                .get("digest_matches_in_process")
                .and_then(Value::as_bool)
                .ok_or_else(|| pre("digest_matches_in_process".into()))?,
            target: s("target")?,
            total,
            phases,
            stack_bytes: h
                .get("stack_high_water_bytes")
                .and_then(Value::as_u64)
                .ok_or_else(|| pre("stack_high_water_bytes".into()))?,
            flash_bytes: fp_u("flash_bytes"),
            static_ram_bytes: fp_u("static_ram_bytes"),
            clock_hz: f("clock_hz")?,
            cpi: (f("cpi_low")?, f("cpi_high")?),
        })
    }

    /// Estimated time of `insns` instructions, ms, (low, high) (the assumed CPI range).
    pub fn estimate_ms(&self, insns: u64) -> (f64, f64) {
        let ms = |cpi: f64| insns as f64 * cpi / self.clock_hz * 1e3;
        (ms(self.cpi.0), ms(self.cpi.1))
    }
}

/// `<td>` of a figure against a budget: green when within, red when over.
fn judged(value: u64, budget: u64) -> String {
    format!(
        "<td class=\"n {}\">{}</td>",
        if value <= budget { "good" } else { "bad" },
        grouped(value as f64)
    )
}

/// The HTML of the section.
pub(super) fn pil_html(p: &PilSection) -> String {
    let mut h = String::new();
    h.push_str("<h2 id=\"pil\">Processor-in-the-loop: the kernel on an emulated Cortex-M4F</h2>\n");
    h.push_str(&format!(
        "<p>The guidance kernel flew this mission as firmware ({}) in closed-loop lockstep over \
         the emulated UART: trajectory digest <code>{}</code>, in-process <code>{}</code>: \
         <b>{}</b>.</p>\n",
        esc(&p.target),
        esc(&p.digest),
        esc(&p.in_process_digest),
        if p.matches { "identical" } else { "DIFFERENT" }
    ));
    h.push_str(
        "<p>Thumb-2 instructions per guidance step (qemu <code>-icount shift=0</code>, read \
         through SysTick, ±40), by the phase the step began in. qemu counts \
         <b>instructions, not cycles</b>: it models no pipeline, flash wait states or caches. \
         The times are an <b>estimate</b>: instructions × ",
    );
    h.push_str(&format!(
        "{}–{} cycles per instruction (assumed, for soft-float <code>f64</code> code from \
         zero-wait-state memory) at {:.0} MHz (assumed clock).</p>\n",
        p.cpi.0,
        p.cpi.1,
        p.clock_hz / 1e6
    ));
    h.push_str(
        "<table>\n<tr><th>steps of</th><th>count</th><th>mean</th><th>median</th><th>p99</th>\
         <th>max</th><th>&gt; 64,000</th><th>mean ms (est.)</th><th>max ms (est.)</th></tr>\n",
    );
    for (i, r) in core::iter::once(&p.total)
        .chain(p.phases.iter())
        .enumerate()
    {
        let (mlo, mhi) = p.estimate_ms(r.mean);
        let (xlo, xhi) = p.estimate_ms(r.max);
        let name = if i == 0 {
            format!("<b>{}</b>", esc(&r.name))
        } else {
            esc(&r.name)
        };
        h.push_str(&format!(
            "<tr><td>{name}</td><td class=\"n\">{}</td>{}<td class=\"n\">{}</td>\
             <td class=\"n\">{}</td>{}<td class=\"n\">{}</td><td class=\"n\">{mlo:.3}–{mhi:.3}</td>\
             <td class=\"n\">{xlo:.3}–{xhi:.3}</td></tr>\n",
            grouped(r.count as f64),
            judged(r.mean, BUDGET_MEAN_INSNS),
            grouped(r.median as f64),
            grouped(r.p99 as f64),
            judged(r.max, BUDGET_MAX_INSNS),
            grouped(r.over as f64),
        ));
    }
    h.push_str("</table>\n");
    let opt = |v: Option<u64>| {
        v.map_or("not measured (no llvm-size)".to_string(), |b| {
            format!("{} B", grouped(b as f64))
        })
    };
    h.push_str(&format!(
        "<table>\n<tr><th>resource</th><th>measured</th><th>issue-12 budget</th></tr>\n\
         <tr><td>mean step</td>{}<td class=\"n\">≤ {} instructions</td></tr>\n\
         <tr><td>longest step</td>{}<td class=\"n\">≤ {} instructions</td></tr>\n\
         <tr><td>stack high-water of the step path (painted)</td>{}<td class=\"n\">≤ {} B</td></tr>\n\
         <tr><td>flash</td>{}<td class=\"n\">≤ {} B</td></tr>\n\
         <tr><td>static RAM</td><td class=\"n\">{}</td><td class=\"n\">–</td></tr>\n</table>\n",
        judged(p.total.mean, BUDGET_MEAN_INSNS),
        grouped(BUDGET_MEAN_INSNS as f64),
        judged(p.total.max, BUDGET_MAX_INSNS),
        grouped(BUDGET_MAX_INSNS as f64),
        judged(p.stack_bytes, BUDGET_STACK_BYTES),
        grouped(BUDGET_STACK_BYTES as f64),
        p.flash_bytes.map_or_else(
            || format!("<td class=\"n\">{}</td>", opt(None)),
            |b| judged(b, BUDGET_FLASH_BYTES)
        ),
        grouped(BUDGET_FLASH_BYTES as f64),
        opt(p.static_ram_bytes),
    ));
    h
}
