//! On-target measurements of the step path: an instruction meter (SysTick) and a painted stack.
//!
//! **Instructions.** SysTick counts down the 25 MHz CPU clock of the MPS2-AN386 (qemu: 40 ns of
//! virtual time per tick). Under `qemu -icount shift=0` every guest instruction advances virtual
//! time by exactly 2⁰ = 1 ns, so one tick is 40 instructions and a step's tick count × 40 is its
//! instruction count, to ±40 (the tick resolution). Without `-icount` the same numbers are
//! virtual nanoseconds tied to host time, not instructions. Either way these are *instructions*
//! (or emulator time), not M4F cycles: qemu models no pipeline, wait states or flash latency.
//!
//! **Stack.** After the kernel is built, the free stack below the serve loop's frame (down to the
//! end of `.bss`/`.uninit`, cortex-m-rt's `_stack_end`) is filled with a pattern; at the end of
//! the run the lowest word that no longer holds it gives the deepest stack use of the step path
//! (frame handling, kernel step, encoding) below the serve loop, in bytes.

use core::ptr::{read_volatile, write_volatile};

const SYST_CSR: *mut u32 = 0xE000_E010 as *mut u32;
const SYST_RVR: *mut u32 = 0xE000_E014 as *mut u32;
const SYST_CVR: *mut u32 = 0xE000_E018 as *mut u32;
/// SysTick's 24-bit counter mask.
const MASK: u32 = 0x00FF_FFFF;
/// Nanoseconds of qemu virtual time per SysTick tick (25 MHz), = instructions at `-icount shift=0`.
pub const NS_PER_TICK: u64 = 40;
/// Word painted over the free stack.
const PAINT: u32 = 0x5AA5_C33C;
/// Bytes left unpainted below the current stack pointer (the painting function's own frame).
const PAINT_MARGIN_BYTES: usize = 256;

extern "C" {
    static _stack_end: u32;
}

/// Start SysTick free-running from the CPU clock.
pub fn start_systick() {
    // SAFETY: SysTick registers are architectural and used by nothing else.
    unsafe {
        write_volatile(SYST_RVR, MASK);
        write_volatile(SYST_CVR, 0);
        write_volatile(SYST_CSR, 0b101);
    }
}

/// The SysTick counter (counts down).
#[inline(always)]
pub fn ticks() -> u32 {
    // SAFETY: as in `start_systick`.
    unsafe { read_volatile(SYST_CVR) }
}

/// Ticks from `start` to `end` of the down-counter (one wrap at most: 0.67 s of virtual time).
pub fn elapsed(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & MASK
}

fn sp() -> usize {
    let sp: usize;
    // SAFETY: reads the stack pointer only.
    unsafe { core::arch::asm!("mov {}, sp", out(reg) sp) };
    sp
}

/// Paint the free stack; returns the stack pointer of the caller's frame (the reference the
/// high-water mark is measured from).
#[inline(never)]
pub fn paint_stack() -> usize {
    let top = sp();
    // SAFETY: `_stack_end` is the linker's end of static RAM; the words between it and this
    // frame's stack pointer (minus a margin) are free stack, unused by anything live.
    unsafe {
        let mut p = core::ptr::addr_of!(_stack_end) as usize;
        let end = top.saturating_sub(PAINT_MARGIN_BYTES) & !3;
        while p < end {
            write_volatile(p as *mut u32, PAINT);
            p += 4;
        }
    }
    top
}

/// Deepest stack use below `reference` (from [`paint_stack`]) since the painting, bytes.
pub fn stack_high_water_bytes(reference: usize) -> u64 {
    // SAFETY: reads the painted region only (static RAM end up to the reference).
    unsafe {
        let mut p = core::ptr::addr_of!(_stack_end) as usize;
        while p < reference && read_volatile(p as *const u32) == PAINT {
            p += 4;
        }
        reference.saturating_sub(p) as u64
    }
}

/// Histogram of per-step tick counts, 1-tick bins (the last bin collects the longer steps), with
/// exact count, sum, min and max: nearest-rank percentiles at the tick resolution. The node keeps
/// one per flight phase; the summaries take a slice of histograms and summarize their union (no
/// merged copy: a second 16 KB array would show in the stack high-water mark).
pub struct Histogram {
    bins: [u32; BINS],
    count: u64,
    sum: u64,
    /// `!min` (bitwise not of the shortest step, ticks; 0 = none yet), so that an empty
    /// histogram is all zeros and lives in `.bss`, not in the flash image of `.data`.
    min_not: u32,
    max: u32,
}

/// Number of histogram bins (4,096 ticks = 163,840 instructions).
const BINS: usize = 4096;

impl Histogram {
    /// Empty.
    pub const fn new() -> Self {
        Self {
            bins: [0; BINS],
            count: 0,
            sum: 0,
            min_not: 0,
            max: 0,
        }
    }

    /// Add one step of `t` ticks.
    pub fn add(&mut self, t: u32) {
        let i = (t as usize).min(BINS - 1);
        if let Some(b) = self.bins.get_mut(i) {
            *b += 1;
        }
        self.count += 1;
        self.sum += u64::from(t);
        self.min_not = self.min_not.max(!t);
        self.max = self.max.max(t);
    }
}

/// Steps in the union of `hs`.
fn count(hs: &[Histogram]) -> u64 {
    hs.iter().map(|h| h.count).sum()
}

/// Longest step of the union of `hs`, ticks.
fn max(hs: &[Histogram]) -> u32 {
    hs.iter().map(|h| h.max).max().unwrap_or(0)
}

/// Nearest-rank `num/den` quantile of the union of `hs`, ticks (the exact max if it falls in the
/// last bin).
fn quantile(hs: &[Histogram], num: u64, den: u64) -> u32 {
    let n = count(hs);
    if n == 0 {
        return 0;
    }
    let k = (n * num).div_ceil(den).clamp(1, n);
    let mut seen = 0u64;
    for i in 0..BINS {
        seen += hs
            .iter()
            .map(|h| u64::from(h.bins.get(i).copied().unwrap_or(0)))
            .sum::<u64>();
        if seen >= k {
            return if i == BINS - 1 { max(hs) } else { i as u32 };
        }
    }
    max(hs)
}

/// Timing summary of the union of `hs`, ns of virtual time (instructions at `-icount shift=0`).
pub struct Summary {
    /// Steps.
    pub count: u64,
    /// Shortest step.
    pub min: u64,
    /// Nearest-rank median.
    pub median: u64,
    /// Nearest-rank 99th percentile.
    pub p99: u64,
    /// Longest step.
    pub max: u64,
    /// Mean (integer division).
    pub mean: u64,
    /// Steps above the budget.
    pub over: u64,
}

/// Summarize the union of `hs` against `budget_ns`.
pub fn summary_ns(hs: &[Histogram], budget_ns: u64) -> Summary {
    let ns = |t: u32| u64::from(t) * NS_PER_TICK;
    let n = count(hs);
    if n == 0 {
        return Summary {
            count: 0,
            min: 0,
            median: 0,
            p99: 0,
            max: 0,
            mean: 0,
            over: 0,
        };
    }
    let sum: u64 = hs.iter().map(|h| h.sum).sum();
    // t ticks overrun when t · NS_PER_TICK > budget_ns, i.e. t ≥ ⌊budget_ns / NS_PER_TICK⌋ + 1.
    let first = usize::try_from((budget_ns / NS_PER_TICK).saturating_add(1)).unwrap_or(usize::MAX);
    let over = hs
        .iter()
        .flat_map(|h| h.bins.iter().skip(first))
        .map(|&b| u64::from(b))
        .sum();
    Summary {
        count: n,
        min: ns(!hs.iter().map(|h| h.min_not).max().unwrap_or(!0)),
        median: ns(quantile(hs, 1, 2)),
        p99: ns(quantile(hs, 99, 100)),
        max: ns(max(hs)),
        mean: sum * NS_PER_TICK / n,
        over,
    }
}
