//! The SQP engine (`host_sim::design::sqp`) on Hock–Schittkowski problems with analytic and
//! forward-difference derivatives, its failure handling (NaN/infinite evaluations, bad input,
//! wrong shapes), determinism and the iteration callback.
//!
//! W. Hock, K. Schittkowski, *Test Examples for Nonlinear Programming Codes*, Lecture Notes in
//! Economics and Mathematical Systems 187, Springer, 1981.
//!
//! # Why clarabel and not the `slsqp` crate
//!
//! The project rule is a well-kept crate for the numerics: either `slsqp` 1.0.2 (a c2rust
//! translation of NLopt 2.7.1's C port of Kraft's SLSQP) or an SQP loop on `clarabel` QPs.
//! Both were run on the same Hock–Schittkowski problems with the same analytic derivatives.
//! The count is calls of `evaluate`, i.e. simulations. `slsqp` was called through an adapter
//! caching one evaluation for the objective and constraint callbacks, with its equalities
//! split into pairs of inequalities, `ftol_rel` 1e-10, `xtol_rel` 1e-8 and `maxeval` 500. This
//! module ran with `tolerance` 1e-10. The last column is the error of the point `slsqp`
//! *returns*.
//!
//! | problem (n, constraints)       | this module: evals, status, abs(f − f*) | slsqp crate: evals, status, abs(f − f*)  |
//! |--------------------------------|-----------------------------------|-------------------------------------|
//! | HS001 Rosenbrock (2, bound)    | 25, Converged, 3e-11              | 31, FtolReached, 0                  |
//! | ROSEN-BOX, x1 <= 0.8 active    | 42, Converged, 1e-12              | 52, FtolReached, 2e-17              |
//! | HS006 (2, 1 eq)                | 11 (12 as 2 ineq), Converged, 6e-22 | 13, FtolReached, 0                |
//! | HS021 (2, 1 ineq + bounds)     | 3, Converged, 2e-11               | 3, FtolReached, 0                   |
//! | HS035 (3, 1 ineq + bounds)     | 7, Converged, 1e-12               | 9, FtolReached, 4e-16               |
//! | HS043 Rosen–Suzuki (4, 3)      | 12, Converged, 4e-10              | 37, RoundoffLimited, **5.8**        |
//! | HS071 (4, 1 eq + 1 ineq)       | 6 (6 as ineqs), Converged, 1e-8¹  | 181, RoundoffLimited, 1e-8¹         |
//! | HS076 (4, 3 ineq + bounds)     | 6, Converged, 2e-10               | 7, FtolReached, 2e-14               |
//! | HS100 (7, 4 ineq)              | 21, Converged, 7e-8¹              | 72, RoundoffLimited, **10.0**       |
//! | HS108 (9, 13 ineq + bound)     | 14, Converged, 2e-11              | 164, RoundoffLimited, 2e-11         |
//!
//! ¹ Against the 9–10-digit reference f*.
//!
//! Both reach the same local minimum f = 4.9412 on HS002 from its standard start.
//!
//! With forward-difference gradients and default [`Options`], this module took 5 (HS071),
//! 20 (HS100) and 12 (HS108) evaluations; `slsqp` took 37, 43 (returning f = 690.6 instead
//! of 680.6) and 312.
//!
//! `slsqp` *does* take user gradients (every callback asks for one), box bounds, inequality
//! constraints (`c(x) <= 0`) and an evaluation limit, and it is deterministic (checked bit
//! for bit). It was rejected because:
//! - its `minimize` fixes the constraint tolerance to 0. A point on an active nonlinear
//!   constraint with a 1e-13 violation counts as infeasible, so the ftol/xtol tests (checked
//!   only at "feasible" points) never fire and the run ends in `RoundoffLimited` or at
//!   `maxeval`. It also returns the best *exactly* feasible point seen: −38.16 on HS043 and
//!   690.6 on HS100, although its last iterates were at the optimum.
//! - Kraft's own accuracy test is disabled (`acc = 0`), and there is no major-iteration limit,
//!   iteration callback, user stop, iteration count or multipliers.
//! - `minimize` exposes no equality constraints.
//! - a NaN objective makes it spin until `maxeval` and report the success status
//!   `MaxEvalReached`, even with f = NaN when the start itself fails.
//! - it needs rustc >= 1.85 (edition 2024), while the workspace declares 1.80, and it is
//!   largely `unsafe` transpiled C.
//!
//! `clarabel` is a maintained interior-point QP/conic solver (Oxford control group). Used
//! here, it gives the multipliers and the infeasibility detection that the termination test
//! and elastic mode need.

use host_sim::design::sqp::{
    minimize, Options, Outcome, PointEval, Problem, ShapeError, SqpError, SqpStatus,
};

/// The failure message of an outcome (empty unless failed).
trait StatusMessage {
    fn status_message(&self) -> String;
}

impl StatusMessage for Outcome {
    fn status_message(&self) -> String {
        match &self.status {
            SqpStatus::Failed(e) => e.to_string(),
            _ => String::new(),
        }
    }
}

/// A Hock–Schittkowski test problem with analytic derivatives.
#[derive(Clone)]
struct Hs {
    name: &'static str,
    n: usize,
    n_eq: usize,
    n_ineq: usize,
    x0: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    f_star: f64,
    x_star: Option<Vec<f64>>,
    func: fn(&[f64]) -> PointEval,
    /// Every evaluated point: (f, max violation), for the cost accounting.
    trace: Vec<(f64, f64)>,
}

impl Problem for Hs {
    fn dim(&self) -> usize {
        self.n
    }
    fn n_ineq(&self) -> usize {
        self.n_ineq
    }
    fn n_eq(&self) -> usize {
        self.n_eq
    }
    fn evaluate(&mut self, x: &[f64]) -> PointEval {
        let e = (self.func)(x);
        let viol =
            e.c.iter()
                .enumerate()
                .map(|(i, &c)| {
                    if i < self.n_eq {
                        c.abs()
                    } else {
                        (-c).max(0.0)
                    }
                })
                .fold(0.0, f64::max);
        self.trace.push((e.f, viol));
        e
    }
}

impl Hs {
    /// The same problem with each equality c = 0 written as c >= 0 and -c >= 0.
    fn eq_as_ineq(&self) -> Hs {
        let mut p = self.clone();
        p.n_ineq += 2 * p.n_eq;
        p.n_eq = 0;
        p.name = match self.name {
            "HS006" => "HS006/ineq",
            "HS071" => "HS071/ineq",
            other => other,
        };
        p.func = match self.name {
            "HS006" => |x| split_eq(hs006(x), 1),
            "HS071" => |x| split_eq(hs071(x), 1),
            _ => self.func,
        };
        p
    }
    /// Index of the first evaluation that is within `tol` (relative) of f* and feasible to `tol`.
    fn evals_to(&self, tol: f64) -> Option<usize> {
        self.trace.iter().position(|&(f, v)| {
            (f - self.f_star).abs() <= tol * self.f_star.abs().max(1.0) && v <= tol
        })
    }
}

/// Rewrites the first `n_eq` entries (equalities) as pairs of inequalities.
fn split_eq(e: PointEval, n_eq: usize) -> PointEval {
    let mut c = Vec::new();
    let mut jac = Vec::new();
    for i in 0..n_eq {
        c.push(e.c[i]);
        jac.push(e.jac[i].clone());
        c.push(-e.c[i]);
        jac.push(e.jac[i].iter().map(|v| -v).collect());
    }
    c.extend_from_slice(&e.c[n_eq..]);
    jac.extend_from_slice(&e.jac[n_eq..]);
    PointEval {
        f: e.f,
        grad: e.grad,
        c,
        jac,
    }
}

const INF: f64 = f64::INFINITY;

fn rosenbrock(x: &[f64]) -> PointEval {
    let (a, b) = (x[0], x[1]);
    PointEval {
        f: 100.0 * (b - a * a).powi(2) + (1.0 - a).powi(2),
        grad: vec![
            -400.0 * a * (b - a * a) - 2.0 * (1.0 - a),
            200.0 * (b - a * a),
        ],
        c: vec![],
        jac: vec![],
    }
}

/// HS001: Rosenbrock with x2 >= -1.5 (bound inactive at the optimum).
fn hs001_problem() -> Hs {
    Hs {
        name: "HS001",
        n: 2,
        n_eq: 0,
        n_ineq: 0,
        x0: vec![-2.0, 1.0],
        lower: vec![-INF, -1.5],
        upper: vec![INF, INF],
        f_star: 0.0,
        x_star: Some(vec![1.0, 1.0]),
        func: rosenbrock,
        trace: vec![],
    }
}

/// HS002: Rosenbrock with x2 >= 1.5 (bound active at the optimum).
fn hs002_problem() -> Hs {
    Hs {
        name: "HS002",
        n: 2,
        n_eq: 0,
        n_ineq: 0,
        x0: vec![-2.0, 1.0],
        lower: vec![-INF, 1.5],
        upper: vec![INF, INF],
        f_star: 0.050_426_187_893_607_08,
        x_star: Some(vec![1.224_370_748_736_352_4, 1.5]),
        func: rosenbrock,
        trace: vec![],
    }
}

fn hs006(x: &[f64]) -> PointEval {
    PointEval {
        f: (1.0 - x[0]).powi(2),
        grad: vec![-2.0 * (1.0 - x[0]), 0.0],
        c: vec![10.0 * (x[1] - x[0] * x[0])],
        jac: vec![vec![-20.0 * x[0], 10.0]],
    }
}

fn hs006_problem() -> Hs {
    Hs {
        name: "HS006",
        n: 2,
        n_eq: 1,
        n_ineq: 0,
        x0: vec![-1.2, 1.0],
        lower: vec![-INF; 2],
        upper: vec![INF; 2],
        f_star: 0.0,
        x_star: Some(vec![1.0, 1.0]),
        func: hs006,
        trace: vec![],
    }
}

fn hs021(x: &[f64]) -> PointEval {
    PointEval {
        f: 0.01 * x[0] * x[0] + x[1] * x[1] - 100.0,
        grad: vec![0.02 * x[0], 2.0 * x[1]],
        c: vec![10.0 * x[0] - x[1] - 10.0],
        jac: vec![vec![10.0, -1.0]],
    }
}

fn hs021_problem() -> Hs {
    Hs {
        name: "HS021",
        n: 2,
        n_eq: 0,
        n_ineq: 1,
        x0: vec![-1.0, -1.0],
        lower: vec![2.0, -50.0],
        upper: vec![50.0, 50.0],
        f_star: -99.96,
        x_star: Some(vec![2.0, 0.0]),
        func: hs021,
        trace: vec![],
    }
}

fn hs035(x: &[f64]) -> PointEval {
    let (a, b, c) = (x[0], x[1], x[2]);
    PointEval {
        f: 9.0 - 8.0 * a - 6.0 * b - 4.0 * c
            + 2.0 * a * a
            + 2.0 * b * b
            + c * c
            + 2.0 * a * b
            + 2.0 * a * c,
        grad: vec![
            -8.0 + 4.0 * a + 2.0 * b + 2.0 * c,
            -6.0 + 4.0 * b + 2.0 * a,
            -4.0 + 2.0 * c + 2.0 * a,
        ],
        c: vec![3.0 - a - b - 2.0 * c],
        jac: vec![vec![-1.0, -1.0, -2.0]],
    }
}

fn hs035_problem() -> Hs {
    Hs {
        name: "HS035",
        n: 3,
        n_eq: 0,
        n_ineq: 1,
        x0: vec![0.5; 3],
        lower: vec![0.0; 3],
        upper: vec![INF; 3],
        f_star: 1.0 / 9.0,
        x_star: Some(vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]),
        func: hs035,
        trace: vec![],
    }
}

fn hs043(x: &[f64]) -> PointEval {
    let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
    PointEval {
        f: a * a + b * b + 2.0 * c * c + d * d - 5.0 * a - 5.0 * b - 21.0 * c + 7.0 * d,
        grad: vec![2.0 * a - 5.0, 2.0 * b - 5.0, 4.0 * c - 21.0, 2.0 * d + 7.0],
        c: vec![
            8.0 - a * a - b * b - c * c - d * d - a + b - c + d,
            10.0 - a * a - 2.0 * b * b - c * c - 2.0 * d * d + a + d,
            5.0 - 2.0 * a * a - b * b - c * c - 2.0 * a + b + d,
        ],
        jac: vec![
            vec![
                -2.0 * a - 1.0,
                -2.0 * b + 1.0,
                -2.0 * c - 1.0,
                -2.0 * d + 1.0,
            ],
            vec![-2.0 * a + 1.0, -4.0 * b, -2.0 * c, -4.0 * d + 1.0],
            vec![-4.0 * a - 2.0, -2.0 * b + 1.0, -2.0 * c, 1.0],
        ],
    }
}

fn hs043_problem() -> Hs {
    Hs {
        name: "HS043",
        n: 4,
        n_eq: 0,
        n_ineq: 3,
        x0: vec![0.0; 4],
        lower: vec![-INF; 4],
        upper: vec![INF; 4],
        f_star: -44.0,
        x_star: Some(vec![0.0, 1.0, 2.0, -1.0]),
        func: hs043,
        trace: vec![],
    }
}

/// HS071: the equality x·x = 40 comes first, then x1 x2 x3 x4 >= 25.
fn hs071(x: &[f64]) -> PointEval {
    let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
    PointEval {
        f: a * d * (a + b + c) + c,
        grad: vec![d * (2.0 * a + b + c), a * d, a * d + 1.0, a * (a + b + c)],
        c: vec![a * a + b * b + c * c + d * d - 40.0, a * b * c * d - 25.0],
        jac: vec![
            vec![2.0 * a, 2.0 * b, 2.0 * c, 2.0 * d],
            vec![b * c * d, a * c * d, a * b * d, a * b * c],
        ],
    }
}

fn hs071_problem() -> Hs {
    Hs {
        name: "HS071",
        n: 4,
        n_eq: 1,
        n_ineq: 1,
        x0: vec![1.0, 5.0, 5.0, 1.0],
        lower: vec![1.0; 4],
        upper: vec![5.0; 4],
        f_star: 17.014_017_3,
        x_star: Some(vec![1.0, 4.742_999_4, 3.821_150_3, 1.379_408_2]),
        func: hs071,
        trace: vec![],
    }
}

fn hs076(x: &[f64]) -> PointEval {
    let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
    PointEval {
        f: a * a + 0.5 * b * b + c * c + 0.5 * d * d - a * c + c * d - a - 3.0 * b + c - d,
        grad: vec![
            2.0 * a - c - 1.0,
            b - 3.0,
            2.0 * c - a + d + 1.0,
            d + c - 1.0,
        ],
        c: vec![
            5.0 - a - 2.0 * b - c - d,
            4.0 - 3.0 * a - b - 2.0 * c + d,
            b + 4.0 * c - 1.5,
        ],
        jac: vec![
            vec![-1.0, -2.0, -1.0, -1.0],
            vec![-3.0, -1.0, -2.0, 1.0],
            vec![0.0, 1.0, 4.0, 0.0],
        ],
    }
}

fn hs076_problem() -> Hs {
    Hs {
        name: "HS076",
        n: 4,
        n_eq: 0,
        n_ineq: 3,
        x0: vec![0.5; 4],
        lower: vec![0.0; 4],
        upper: vec![INF; 4],
        f_star: -4.681_818_181_818_182,
        x_star: Some(vec![3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0]),
        func: hs076,
        trace: vec![],
    }
}

fn hs100(x: &[f64]) -> PointEval {
    let (x1, x2, x3, x4, x5, x6, x7) = (x[0], x[1], x[2], x[3], x[4], x[5], x[6]);
    PointEval {
        f: (x1 - 10.0).powi(2)
            + 5.0 * (x2 - 12.0).powi(2)
            + x3.powi(4)
            + 3.0 * (x4 - 11.0).powi(2)
            + 10.0 * x5.powi(6)
            + 7.0 * x6 * x6
            + x7.powi(4)
            - 4.0 * x6 * x7
            - 10.0 * x6
            - 8.0 * x7,
        grad: vec![
            2.0 * (x1 - 10.0),
            10.0 * (x2 - 12.0),
            4.0 * x3.powi(3),
            6.0 * (x4 - 11.0),
            60.0 * x5.powi(5),
            14.0 * x6 - 4.0 * x7 - 10.0,
            4.0 * x7.powi(3) - 4.0 * x6 - 8.0,
        ],
        c: vec![
            127.0 - 2.0 * x1 * x1 - 3.0 * x2.powi(4) - x3 - 4.0 * x4 * x4 - 5.0 * x5,
            282.0 - 7.0 * x1 - 3.0 * x2 - 10.0 * x3 * x3 - x4 + x5,
            196.0 - 23.0 * x1 - x2 * x2 - 6.0 * x6 * x6 + 8.0 * x7,
            -4.0 * x1 * x1 - x2 * x2 + 3.0 * x1 * x2 - 2.0 * x3 * x3 - 5.0 * x6 + 11.0 * x7,
        ],
        jac: vec![
            vec![
                -4.0 * x1,
                -12.0 * x2.powi(3),
                -1.0,
                -8.0 * x4,
                -5.0,
                0.0,
                0.0,
            ],
            vec![-7.0, -3.0, -20.0 * x3, -1.0, 1.0, 0.0, 0.0],
            vec![-23.0, -2.0 * x2, 0.0, 0.0, 0.0, -12.0 * x6, 8.0],
            vec![
                -8.0 * x1 + 3.0 * x2,
                -2.0 * x2 + 3.0 * x1,
                -4.0 * x3,
                0.0,
                0.0,
                -5.0,
                11.0,
            ],
        ],
    }
}

fn hs100_problem() -> Hs {
    Hs {
        name: "HS100",
        n: 7,
        n_eq: 0,
        n_ineq: 4,
        x0: vec![1.0, 2.0, 0.0, 4.0, 0.0, 1.0, 1.0],
        lower: vec![-INF; 7],
        upper: vec![INF; 7],
        f_star: 680.630_057_3,
        x_star: Some(vec![
            2.330_499,
            1.951_372,
            -0.477_541_4,
            4.365_726,
            -0.624_487_0,
            1.038_131,
            1.594_227,
        ]),
        func: hs100,
        trace: vec![],
    }
}

/// HS108: nine variables, thirteen inequalities (area of a hexagon of unit diameter).
fn hs108(x: &[f64]) -> PointEval {
    let (x1, x2, x3, x4, x5, x6, x7, x8, x9) =
        (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]);
    let z = 0.0;
    PointEval {
        f: -0.5 * (x1 * x4 - x2 * x3 + x3 * x9 - x5 * x9 + x5 * x8 - x6 * x7),
        grad: vec![
            -0.5 * x4,
            0.5 * x3,
            -0.5 * (x9 - x2),
            -0.5 * x1,
            -0.5 * (x8 - x9),
            0.5 * x7,
            0.5 * x6,
            -0.5 * x5,
            -0.5 * (x3 - x5),
        ],
        c: vec![
            1.0 - x3 * x3 - x4 * x4,
            1.0 - x9 * x9,
            1.0 - x5 * x5 - x6 * x6,
            1.0 - x1 * x1 - (x2 - x9).powi(2),
            1.0 - (x1 - x5).powi(2) - (x2 - x6).powi(2),
            1.0 - (x1 - x7).powi(2) - (x2 - x8).powi(2),
            1.0 - (x3 - x5).powi(2) - (x4 - x6).powi(2),
            1.0 - (x3 - x7).powi(2) - (x4 - x8).powi(2),
            1.0 - x7 * x7 - (x8 - x9).powi(2),
            x1 * x4 - x2 * x3,
            x3 * x9,
            -x5 * x9,
            x5 * x8 - x6 * x7,
        ],
        jac: vec![
            vec![z, z, -2.0 * x3, -2.0 * x4, z, z, z, z, z],
            vec![z, z, z, z, z, z, z, z, -2.0 * x9],
            vec![z, z, z, z, -2.0 * x5, -2.0 * x6, z, z, z],
            vec![
                -2.0 * x1,
                -2.0 * (x2 - x9),
                z,
                z,
                z,
                z,
                z,
                z,
                2.0 * (x2 - x9),
            ],
            vec![
                -2.0 * (x1 - x5),
                -2.0 * (x2 - x6),
                z,
                z,
                2.0 * (x1 - x5),
                2.0 * (x2 - x6),
                z,
                z,
                z,
            ],
            vec![
                -2.0 * (x1 - x7),
                -2.0 * (x2 - x8),
                z,
                z,
                z,
                z,
                2.0 * (x1 - x7),
                2.0 * (x2 - x8),
                z,
            ],
            vec![
                z,
                z,
                -2.0 * (x3 - x5),
                -2.0 * (x4 - x6),
                2.0 * (x3 - x5),
                2.0 * (x4 - x6),
                z,
                z,
                z,
            ],
            vec![
                z,
                z,
                -2.0 * (x3 - x7),
                -2.0 * (x4 - x8),
                z,
                z,
                2.0 * (x3 - x7),
                2.0 * (x4 - x8),
                z,
            ],
            vec![
                z,
                z,
                z,
                z,
                z,
                z,
                -2.0 * x7,
                -2.0 * (x8 - x9),
                2.0 * (x8 - x9),
            ],
            vec![x4, -x3, -x2, x1, z, z, z, z, z],
            vec![z, z, x9, z, z, z, z, z, x3],
            vec![z, z, z, z, -x9, z, z, z, -x5],
            vec![z, z, z, z, x8, -x7, -x6, x5, z],
        ],
    }
}

fn hs108_problem() -> Hs {
    let mut lower = vec![-INF; 9];
    lower[8] = 0.0;
    Hs {
        name: "HS108",
        n: 9,
        n_eq: 0,
        n_ineq: 13,
        x0: vec![1.0; 9],
        lower,
        upper: vec![INF; 9],
        f_star: -0.866_025_403_8,
        x_star: None,
        func: hs108,
        trace: vec![],
    }
}

fn all_problems() -> Vec<Hs> {
    vec![
        hs001_problem(),
        hs002_problem(),
        hs006_problem(),
        hs006_problem().eq_as_ineq(),
        hs021_problem(),
        hs035_problem(),
        hs043_problem(),
        hs071_problem(),
        hs071_problem().eq_as_ineq(),
        hs076_problem(),
        hs100_problem(),
        hs108_problem(),
    ]
}

/// Checks the analytic derivatives of a problem against central differences.
fn check_derivatives(p: &Hs, x: &[f64]) {
    let e = (p.func)(x);
    for j in 0..p.n {
        let h = 1e-6 * x[j].abs().max(1.0);
        let mut xp = x.to_vec();
        let mut xm = x.to_vec();
        xp[j] += h;
        xm[j] -= h;
        let (ep, em) = ((p.func)(&xp), (p.func)(&xm));
        let fd = (ep.f - em.f) / (2.0 * h);
        assert!(
            (fd - e.grad[j]).abs() <= 1e-5 * (1.0 + fd.abs()),
            "{} df/dx{j}",
            p.name
        );
        for i in 0..e.c.len() {
            let fd = (ep.c[i] - em.c[i]) / (2.0 * h);
            let an = e.jac[i][j];
            assert!(
                (fd - an).abs() <= 1e-5 * (1.0 + fd.abs()),
                "{} dc{i}/dx{j}",
                p.name
            );
        }
    }
}

/// Rosenbrock in a box whose bound x1 <= 0.8 is active at the optimum (0.8, 0.64).
fn rosen_box_problem() -> Hs {
    Hs {
        name: "ROSEN-BOX",
        n: 2,
        n_eq: 0,
        n_ineq: 0,
        x0: vec![-1.2, 1.0],
        lower: vec![-2.0, -1.0],
        upper: vec![0.8, 2.0],
        f_star: 0.04,
        x_star: Some(vec![0.8, 0.64]),
        func: rosenbrock,
        trace: vec![],
    }
}

fn run(p: &mut Hs, options: &Options) -> Outcome {
    let (x0, lo, up) = (p.x0.clone(), p.lower.clone(), p.upper.clone());
    minimize(p, &x0, &lo, &up, options)
}

fn tight() -> Options {
    Options {
        tolerance: 1e-10,
        constraint_tolerance: 1e-9,
        ..Options::default()
    }
}

/// Converged, f within `f_tol` (relative to max(1, |f*|)), feasible to 1e-8, x within
/// `x_tol` of x* (max norm) and inside the bounds.
fn assert_solved(p: &Hs, o: &Outcome, f_tol: f64, x_tol: f64) {
    assert_solved_to(p, o, f_tol, x_tol, 1e-8);
}

fn assert_solved_to(p: &Hs, o: &Outcome, f_tol: f64, x_tol: f64, viol_tol: f64) {
    assert_eq!(o.status, SqpStatus::Converged, "{}: {o:?}", p.name);
    let f_err = (o.f - p.f_star).abs() / p.f_star.abs().max(1.0);
    assert!(
        f_err <= f_tol,
        "{}: f = {} (f* = {}), {o:?}",
        p.name,
        o.f,
        p.f_star
    );
    assert!(o.max_violation <= viol_tol, "{}: {o:?}", p.name);
    if let Some(xs) = &p.x_star {
        let x_err =
            o.x.iter()
                .zip(xs)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
        assert!(x_err <= x_tol, "{}: x = {:?}, x* = {xs:?}", p.name, o.x);
    }
    for j in 0..p.n {
        assert!(
            p.lower[j] <= o.x[j] && o.x[j] <= p.upper[j],
            "{}: bounds",
            p.name
        );
    }
    assert_eq!(o.evaluations as usize, p.trace.len());
}

#[test]
fn test_problem_derivatives_are_right() {
    for p in all_problems().into_iter().chain([rosen_box_problem()]) {
        check_derivatives(&p, &p.x0);
        let shifted: Vec<f64> =
            p.x0.iter()
                .enumerate()
                .map(|(j, x)| x + 0.1 + 0.03 * j as f64)
                .collect();
        check_derivatives(&p, &shifted);
    }
}

#[test]
fn hs071_with_equality_constraint() {
    // Reference f* = 17.0140173 and x* are given to 8-9 digits.
    let mut p = hs071_problem();
    let o = run(&mut p, &tight());
    assert_solved(&p, &o, 1e-8, 1e-6);
    assert!(o.evaluations <= 10, "{o:?}");
}

#[test]
fn hs071_with_equality_as_two_inequalities() {
    let mut p = hs071_problem().eq_as_ineq();
    assert_eq!((p.n_eq, p.n_ineq), (0, 3));
    let o = run(&mut p, &tight());
    assert_solved(&p, &o, 1e-8, 1e-6);
}

#[test]
fn hs035_reaches_the_optimum() {
    let mut p = hs035_problem();
    let o = run(&mut p, &tight());
    assert_solved(&p, &o, 1e-10, 1e-6);
}

#[test]
fn hs021_reaches_the_optimum() {
    let mut p = hs021_problem();
    let o = run(&mut p, &tight());
    assert_solved(&p, &o, 1e-10, 1e-6);
}

#[test]
fn hs076_reaches_the_optimum() {
    let mut p = hs076_problem();
    let o = run(&mut p, &tight());
    // The KKT measure is quadratic in the distance to x*: x is good to ~sqrt(tolerance).
    assert_solved(&p, &o, 1e-10, 1e-4);
}

#[test]
fn rosenbrock_with_active_bound() {
    let mut p = rosen_box_problem();
    let o = run(&mut p, &tight());
    assert_solved(&p, &o, 1e-10, 1e-6);
}

#[test]
fn rosenbrock_hs001() {
    let mut p = hs001_problem();
    let o = run(&mut p, &tight());
    // f is accurate to the tolerance; x only to about its square root (Rosenbrock's valley).
    assert_solved(&p, &o, 1e-10, 1e-4);
}

#[test]
fn hs002_reaches_a_local_minimum() {
    // From x0 = (-2, 1) SQP methods (this one and the slsqp crate) go to the local minimum
    // on the x1 < 0 side of the active bound x2 = 1.5, not to HS's f* = 0.0504.
    let mut p = hs002_problem();
    let o = run(&mut p, &tight());
    assert_eq!(o.status, SqpStatus::Converged);
    let x1 = o.x[0];
    assert!((o.x[1] - 1.5).abs() < 1e-9, "{o:?}");
    let g1 = -400.0 * x1 * (1.5 - x1 * x1) - 2.0 * (1.0 - x1);
    assert!(x1 < 0.0 && g1.abs() < 1e-6, "{o:?}");
    assert!((o.f - 4.941_229_318).abs() < 1e-8, "{o:?}");
}

#[test]
fn more_hs_problems() {
    for (mut p, f_tol, x_tol) in [
        (hs006_problem(), 1e-10, 1e-5),
        (hs006_problem().eq_as_ineq(), 1e-10, 1e-5),
        (hs043_problem(), 1e-9, 1e-5),
        (hs100_problem(), 1e-9, 1e-5),
        (hs108_problem(), 1e-9, 0.0),
    ] {
        let o = run(&mut p, &tight());
        assert_solved(&p, &o, f_tol, x_tol);
    }
}

/// Forward-difference derivatives (h = 1e-7·max(1, |x|)), as the design tool computes them.
struct ForwardDifferences(Hs);

impl Problem for ForwardDifferences {
    fn dim(&self) -> usize {
        self.0.n
    }
    fn n_ineq(&self) -> usize {
        self.0.n_ineq
    }
    fn n_eq(&self) -> usize {
        self.0.n_eq
    }
    fn evaluate(&mut self, x: &[f64]) -> PointEval {
        let mut e = self.0.evaluate(x);
        for j in 0..x.len() {
            let h = 1e-7 * x[j].abs().max(1.0);
            let mut xp = x.to_vec();
            xp[j] += h;
            let ep = (self.0.func)(&xp);
            e.grad[j] = (ep.f - e.f) / h;
            for i in 0..e.c.len() {
                e.jac[i][j] = (ep.c[i] - e.c[i]) / h;
            }
        }
        e
    }
}

#[test]
fn finite_difference_gradients_with_default_options() {
    for (p, f_tol) in [
        (hs071_problem(), 1e-7),
        (hs035_problem(), 1e-7),
        (hs076_problem(), 1e-6),
        (hs100_problem(), 1e-7),
        (hs108_problem(), 1e-6),
    ] {
        let mut fd = ForwardDifferences(p);
        let (x0, lo, up) = (fd.0.x0.clone(), fd.0.lower.clone(), fd.0.upper.clone());
        let options = Options::default();
        let o = minimize(&mut fd, &x0, &lo, &up, &options);
        assert_solved_to(&fd.0, &o, f_tol, 1e-3, options.constraint_tolerance);
    }
}

/// Wraps a problem: records every evaluated x, can corrupt evaluations and stop early.
struct Wrapped<F: FnMut(usize, PointEval) -> PointEval> {
    inner: Hs,
    corrupt: F,
    points: Vec<Vec<f64>>,
    stop_at: Option<u32>,
    iterations_seen: Vec<(u32, f64, f64)>,
}

impl<F: FnMut(usize, PointEval) -> PointEval> Wrapped<F> {
    fn new(inner: Hs, corrupt: F) -> Self {
        Wrapped {
            inner,
            corrupt,
            points: vec![],
            stop_at: None,
            iterations_seen: vec![],
        }
    }
    fn run(&mut self, options: &Options) -> Outcome {
        let (x0, lo, up) = (
            self.inner.x0.clone(),
            self.inner.lower.clone(),
            self.inner.upper.clone(),
        );
        minimize(self, &x0, &lo, &up, options)
    }
}

impl<F: FnMut(usize, PointEval) -> PointEval> Problem for Wrapped<F> {
    fn dim(&self) -> usize {
        self.inner.n
    }
    fn n_ineq(&self) -> usize {
        self.inner.n_ineq
    }
    fn n_eq(&self) -> usize {
        self.inner.n_eq
    }
    fn evaluate(&mut self, x: &[f64]) -> PointEval {
        self.points.push(x.to_vec());
        let e = self.inner.evaluate(x);
        (self.corrupt)(self.points.len(), e)
    }
    fn iteration(&mut self, it: u32, _x: &[f64], f: f64, viol: f64, step: f64) -> bool {
        assert!(f.is_finite() && viol.is_finite() && step.is_finite());
        self.iterations_seen.push((it, f, step));
        self.stop_at != Some(it)
    }
}

fn nan_objective(mut e: PointEval) -> PointEval {
    e.f = f64::NAN;
    e
}

#[test]
fn nan_everywhere_after_the_start_fails_cleanly() {
    let options = Options::default();
    let mut p = Wrapped::new(
        hs071_problem(),
        |k, e| if k > 1 { nan_objective(e) } else { e },
    );
    let o = p.run(&options);
    assert!(
        matches!(
            o.status,
            SqpStatus::Failed(SqpError::LineSearch { non_finite, .. }) if non_finite > 0
        ) && o.status_message().contains("non-finite"),
        "{o:?}"
    );
    // One start, then one line search, a Hessian reset and a second line search.
    assert_eq!(o.evaluations, 1 + 2 * options.max_line_search);
    assert_eq!(o.iterations, 0);
    assert_eq!(o.x, p.points[0], "the outcome keeps the last good point");
    assert!(o.f.is_finite());
}

#[test]
fn nan_or_infinity_in_any_field_is_handled() {
    type Corrupt = fn(PointEval) -> PointEval;
    let corruptions: [Corrupt; 4] = [
        |mut e| {
            e.grad[0] = f64::NAN;
            e
        },
        |mut e| {
            e.c[1] = f64::NEG_INFINITY;
            e
        },
        |mut e| {
            e.jac[0][2] = f64::INFINITY;
            e
        },
        |mut e| {
            e.f = f64::INFINITY;
            e
        },
    ];
    for corrupt in corruptions {
        let mut p = Wrapped::new(hs071_problem(), |k, e| if k > 1 { corrupt(e) } else { e });
        let o = p.run(&Options::default());
        assert!(matches!(o.status, SqpStatus::Failed(_)), "{o:?}");
        assert!(o.evaluations <= 21);
    }
}

#[test]
fn nan_at_the_start_fails_cleanly() {
    let mut p = Wrapped::new(hs035_problem(), |_, e| nan_objective(e));
    let o = p.run(&Options::default());
    assert!(matches!(o.status, SqpStatus::Failed(_)), "{o:?}");
    assert_eq!(o.evaluations, 1);
    assert!(o.f.is_nan());
}

#[test]
fn a_failed_simulation_inside_the_line_search_is_backtracked() {
    // PointEval 2 is the first full step: it "crashes", the line search backs off.
    for p in [hs071_problem(), hs100_problem()] {
        let mut w = Wrapped::new(p, |k, e| if k == 2 { nan_objective(e) } else { e });
        let o = w.run(&tight());
        let (p, trace) = (w.inner.clone(), w.inner.trace.len());
        assert_eq!(trace, o.evaluations as usize);
        assert_solved(&p, &o, 1e-8, 1e-5);
    }
}

#[test]
fn a_large_penalty_for_a_failed_simulation_is_backtracked() {
    let mut w = Wrapped::new(hs071_problem(), |k, mut e| {
        if k == 2 {
            e.f = 1e30;
        }
        e
    });
    let o = w.run(&tight());
    let p = w.inner.clone();
    assert_solved(&p, &o, 1e-8, 1e-5);
}

#[test]
fn same_inputs_give_the_same_bits() {
    for p in [hs071_problem(), hs108_problem(), rosen_box_problem()] {
        let mut a = Wrapped::new(p.clone(), |_, e| e);
        let mut b = Wrapped::new(p, |_, e| e);
        let (oa, ob) = (a.run(&tight()), b.run(&tight()));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        assert_eq!(a.points.len(), b.points.len());
        for (pa, pb) in a.points.iter().zip(&b.points) {
            assert_eq!(bits(pa), bits(pb));
        }
        assert_eq!(bits(&oa.x), bits(&ob.x));
        assert_eq!(oa.f.to_bits(), ob.f.to_bits());
        assert_eq!(oa.max_violation.to_bits(), ob.max_violation.to_bits());
        assert_eq!(
            (oa.iterations, oa.evaluations),
            (ob.iterations, ob.evaluations)
        );
        assert_eq!(oa.status, ob.status);
    }
}

#[test]
fn the_iteration_callback_sees_every_iteration_and_can_stop() {
    let mut p = Wrapped::new(hs100_problem(), |_, e| e);
    p.stop_at = Some(3);
    let o = p.run(&Options::default());
    assert_eq!(o.status, SqpStatus::Stopped);
    assert_eq!(o.iterations, 3);
    let its: Vec<u32> = p.iterations_seen.iter().map(|s| s.0).collect();
    assert_eq!(its, vec![1, 2, 3]);
    // Iterate 3 of HS100 is infeasible: the outcome is the best feasible accepted iterate (the
    // incumbent), whose objective the callback saw at its own iteration.
    match o.incumbent {
        None => assert_eq!(p.iterations_seen[2].1, o.f),
        Some(k) => {
            assert!((1..=2).contains(&k), "incumbent {k}");
            assert_eq!(p.iterations_seen[k as usize - 1].1, o.f);
            assert!(o.max_violation <= Options::default().constraint_tolerance);
        }
    }
    assert!(p.iterations_seen.iter().all(|s| s.2 > 0.0));
}

#[test]
fn a_run_ending_infeasible_returns_its_best_feasible_iterate() {
    // HS100 stopped at each of its first iterates: whenever the last accepted iterate violates
    // a constraint and a feasible one came before, the outcome is that feasible one (lowest f).
    let mut seen_incumbent = false;
    for stop in 1..=8 {
        let mut p = Wrapped::new(hs100_problem(), |_, e| e);
        p.stop_at = Some(stop);
        let o = p.run(&Options::default());
        assert!(
            o.max_violation <= Options::default().constraint_tolerance || o.incumbent.is_none(),
            "stop {stop}: {o:?}"
        );
        if let Some(k) = o.incumbent {
            seen_incumbent = true;
            assert!(k < stop);
        }
    }
    assert!(seen_incumbent, "no stop ended at an infeasible iterate");
}

#[test]
fn the_iteration_limit_is_a_status() {
    let options = Options {
        max_iterations: 2,
        ..Options::default()
    };
    let mut p = hs100_problem();
    let o = run(&mut p, &options);
    assert_eq!(o.status, SqpStatus::MaxIterations);
    assert_eq!(o.iterations, 2);
    assert!(o.evaluations <= 1 + 2 * options.max_line_search);
    let mut p = hs100_problem();
    let o = run(
        &mut p,
        &Options {
            max_iterations: 0,
            ..options
        },
    );
    assert_eq!(
        (o.status, o.iterations, o.evaluations),
        (SqpStatus::MaxIterations, 0, 1)
    );
}

#[test]
fn bad_input_is_a_failure_not_a_panic() {
    let mut p = hs035_problem();
    let o = minimize(
        &mut p,
        &[0.5, 0.5],
        &[0.0; 3],
        &[1.0; 3],
        &Options::default(),
    );
    assert!(matches!(o.status, SqpStatus::Failed(_)) && o.evaluations == 0);
    let o = minimize(
        &mut p,
        &[0.5; 3],
        &[0.0, 2.0, 0.0],
        &[1.0; 3],
        &Options::default(),
    );
    assert!(matches!(o.status, SqpStatus::Failed(_)) && o.evaluations == 0);
    let o = minimize(
        &mut p,
        &[0.5, f64::NAN, 0.5],
        &[0.0; 3],
        &[1.0; 3],
        &Options::default(),
    );
    assert!(matches!(o.status, SqpStatus::Failed(_)) && o.evaluations == 0);
    let o = minimize(
        &mut p,
        &[0.5; 3],
        &[f64::NAN; 3],
        &[1.0; 3],
        &Options::default(),
    );
    assert!(matches!(o.status, SqpStatus::Failed(_)) && o.evaluations == 0);
    // An evaluation of the wrong shape.
    let mut w = Wrapped::new(hs035_problem(), |k, mut e| {
        if k == 2 {
            e.jac[0].pop();
        }
        e
    });
    let o = w.run(&Options::default());
    assert!(
        matches!(
            o.status,
            SqpStatus::Failed(SqpError::Shape(ShapeError::JacobianRow {
                row: 0,
                got: 2,
                n: 3
            }))
        ) && o.status_message().contains("Jacobian"),
        "{o:?}"
    );
    // A start outside the bounds is projected onto them (HS021 starts at x1 = -1 < 2).
    let mut p = hs021_problem();
    run(&mut p, &Options::default());
    assert_eq!(p.trace.len(), 3);
}

#[test]
fn no_constraints_and_no_bounds() {
    let mut p = Hs {
        lower: vec![-INF; 2],
        upper: vec![INF; 2],
        ..hs001_problem()
    };
    let o = run(&mut p, &tight());
    assert_solved(&p, &o, 1e-10, 1e-4);
}

/// The table in the module documentation: `cargo test -p host-sim --test sqp_hs hs_table -- --nocapture`.
#[test]
fn hs_table() {
    for mut p in all_problems().into_iter().chain([rosen_box_problem()]) {
        let o = run(&mut p, &tight());
        println!(
            "{:11} {:?} iterations {:2} evaluations {:2} (first within 1e-6: {:?}) f {:.10} \
             |f - f*| {:.1e} violation {:.1e}",
            p.name,
            o.status,
            o.iterations,
            o.evaluations,
            p.evals_to(1e-6).map(|k| k + 1),
            o.f,
            (o.f - p.f_star).abs(),
            o.max_violation,
        );
        assert!(matches!(o.status, SqpStatus::Converged));
    }
}
