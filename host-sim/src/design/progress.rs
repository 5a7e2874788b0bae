//! Progress of the optimization: one [`Progress`] per SQP iteration to the caller's callback,
//! the payload trace, and the stall test that ends a run whose steps no longer move the design.
//!
//! Stall: a step norm below [`STALL_STEP`] (scaled units) in two successive iterations — far
//! below the finite-difference steps, so there is nothing left to resolve.

use std::time::Instant;

/// Step norm (scaled units) below which an iteration counts as stalled; two stalled iterations in
/// a row end the optimization (far below the finite-difference steps: nothing left to resolve).
pub const STALL_STEP: f64 = 1e-5;

/// One optimizer iteration, for progress reporting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Iteration number (0 = initial design).
    pub iteration: u32,
    /// Payload at the iterate, kg.
    pub payload_kg: f64,
    /// Largest constraint violation (≥ 0, [-]).
    pub max_violation: f64,
    /// Step norm in scaled units.
    pub step: f64,
    /// Simulations run or answered from the history so far.
    pub evaluations: u32,
    /// Wall time since the start, s.
    pub elapsed_s: f64,
    /// Iteration bound.
    pub max_iterations: u32,
}

/// Calls the progress callback, keeps the payload trace and counts stalled iterations.
pub struct ProgressReporter<'a> {
    callback: &'a mut dyn FnMut(&Progress),
    started: Instant,
    max_iterations: u32,
    stalled: u32,
    trace: Vec<(u32, f64)>,
}

impl<'a> ProgressReporter<'a> {
    /// A reporter for a run of at most `max_iterations` iterations; the clock starts now.
    pub fn new(callback: &'a mut dyn FnMut(&Progress), max_iterations: u32) -> Self {
        ProgressReporter {
            callback,
            started: Instant::now(),
            max_iterations,
            stalled: 0,
            trace: Vec::new(),
        }
    }

    /// Reports iteration `iteration` (payload in kg, step in scaled units); false when the run
    /// has stalled and should stop.
    pub fn report(
        &mut self,
        iteration: u32,
        payload_kg: f64,
        max_violation: f64,
        step: f64,
        evaluations: u32,
    ) -> bool {
        self.trace.push((iteration, payload_kg));
        let p = Progress {
            iteration,
            payload_kg,
            max_violation,
            step,
            evaluations,
            elapsed_s: self.started.elapsed().as_secs_f64(),
            max_iterations: self.max_iterations,
        };
        (self.callback)(&p);
        self.stalled = if iteration > 0 && step < STALL_STEP {
            self.stalled + 1
        } else {
            0
        };
        self.stalled < 2
    }

    /// Payload per iteration (iteration, kg); iteration 0 is the initial design.
    pub fn into_trace(self) -> Vec<(u32, f64)> {
        self.trace
    }
}
