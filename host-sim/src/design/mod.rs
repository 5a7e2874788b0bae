//! Design optimization: the design parameters, the SQP solver, and the optimizer that maximizes
//! payload at fixed TOGW over the nine Table 1 parameters (the paper's main loop, Fig. 5).
//!
//! | module | what |
//! |---|---|
//! | [`param`] | THE design-parameter list [`param::DESIGN_PARAMS`]: names, units, ranges, FD steps, accessors, scaling |
//! | [`sqp`] | line-search SQP (clarabel QP subproblems, ℓ1 merit, damped BFGS): engine + driver |
//! | [`problem`] | design space + mission → objective, constraints and the FD stencil |
//! | [`memo`] | evaluations keyed on the exact bits of x |
//! | [`history`] | `history.jsonl`: append, hex floats, resume replay, torn last line tolerated |
//! | [`progress`] | progress callback, payload trace, stall test |
//! | [`optimize`] | [`optimize::optimize`]: the pieces wired together |
//! | [`sweep`] | one-parameter sensitivity sweeps (`ssto sweep`) |
//! | [`elasticity`] | central-difference payload elasticities, smooth/stationary tests (`ssto elasticity`) |
//! | [`lsq`] | bounded Levenberg–Marquardt least squares, parallel FD Jacobian |
//! | [`calibrate`] | the calibration fit: fit file, residuals vs Table 1, the fit (`ssto calibrate`) |
//!
//! # Problem
//!
//! Design vector: the nine parameters of Table 1, each scaled to order one on its sensitivity
//! range, `x_i = (p_i − lo_i)/(hi_i − lo_i)` ([`param::scale`]; ranges in [`param`] and
//! `docs/model.md`, "Design optimization"). Objective: minimize `f(x) = −payload(x)/P_ref` with `P_ref = 20 000 kg`.
//! Inequality constraints `c_j(x) ≥ 0` (limits from the mission's `[limits]`):
//!
//! ```text
//! c_orbit = +1 if the mission reaches burnout and the orbit, −1 otherwise
//! c_q     = 1 − δ − q_max/q_limit
//! c_n     = 1 − δ − n_max/n_limit
//! c_α     = 1 − δ − α_max/α_limit          δ = 1e-3 (CONSTRAINT_MARGIN)
//! ```
//!
//! A design whose trajectory fails is a *failed evaluation*: `c_orbit = −1`, the objective is the
//! penalty `f = +5` (payload −100 t), the trajectory limits are taken as violated by 1 — the SQP line
//! search backs off from it; nothing crashes.
//!
//! # Gradients
//!
//! Forward differences with per-parameter steps `h_i` in scaled units
//! ([`param::DesignParam::fd_step`]); when the forward point fails (or lies beyond the upper
//! bound) the backward point is used. The base point and its nine perturbations are evaluated in
//! parallel (rayon), and every evaluation is memoized by the exact bits of x, so objective and
//! constraints share one simulation. Cache look-ups and insertions, and the history file, happen
//! serially in the fixed point order, so the results are bit-identical for any number of worker
//! threads.
//!
//! # History and resume
//!
//! Every new evaluation is appended to `history.jsonl` as it is made (one JSON object a line,
//! floats as their exact bits in hex). `--resume` loads the file into the memo and runs the same
//! deterministic optimization again: the evaluations already made are answered from the memo, so an
//! interrupted run loses nothing and ends with the same result bits as an uninterrupted one.

pub mod calibrate;
pub mod elasticity;
pub mod history;
pub mod lsq;
pub mod memo;
pub mod optimize;
pub mod param;
pub mod problem;
pub mod progress;
pub mod sqp;
pub mod sweep;
