//! Fixed-capacity interpolation tables over one breakpoint axis (Mach).
//!
//! A [`Table1<N, C>`] holds up to `N` breakpoints `x_0 < x_1 < … < x_{n-1}` and, at each, `C`
//! values (one row of columns). Breakpoints are validated once, when the table is built: every value
//! finite, the axis strictly increasing, at least [`MIN_POINTS`] points, no more than the capacity
//! `N` (overflow is an error value, not a panic).
//!
//! Lookup is piecewise linear:
//!
//! ```text
//! k such that x_k <= x < x_{k+1};  w = (x - x_k) / (x_{k+1} - x_k)
//! y_j(x) = y_j,k + w * (y_j,k+1 - y_j,k)            (exact at breakpoints: w = 0)
//! ```
//!
//! Outside `[x_0, x_{n-1}]` the value is clamped to the end row and the lookup says so
//! ([`Range::Below`] / [`Range::Above`]); a non-finite `x` gives the first row and
//! [`Range::Invalid`]. A [`Cursor`] remembers the last bracket `k`, so successive lookups along a
//! trajectory (where `x` moves by a small amount each call) cost O(1) amortized: the bracket is
//! walked from where it was, never searched from the start. The walk is bounded by `N` steps.
//!
//! The 2-D data this project needs (the GHAME polar CL(M, α), CD(M, CL)) are separable as
//! Mach-dependent coefficients of closed forms in α and CL, so a 2-D table type is not needed.

use core::fmt;

/// Fewest breakpoints a table may have (linear interpolation needs a bracket).
pub const MIN_POINTS: usize = 2;

/// Why a table could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableError {
    /// Fewer than [`MIN_POINTS`] rows.
    TooFewPoints {
        /// Rows given.
        rows: usize,
    },
    /// More rows than the table's capacity `N`.
    CapacityExceeded {
        /// The capacity `N` of the table type.
        capacity: usize,
    },
    /// A breakpoint or value is NaN or infinite.
    NonFinite {
        /// Zero-based row.
        row: usize,
        /// Zero-based column (0 = breakpoint, 1.. = value columns).
        column: usize,
    },
    /// Breakpoint `row` is not strictly greater than the one before it.
    NotIncreasing {
        /// Zero-based row of the offending breakpoint.
        row: usize,
    },
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            TableError::TooFewPoints { rows } => {
                write!(f, "table has {rows} rows, at least {MIN_POINTS} are needed")
            }
            TableError::CapacityExceeded { capacity } => {
                write!(f, "table has more rows than its capacity of {capacity}")
            }
            TableError::NonFinite { row, column } => write!(
                f,
                "data row {} column {}: value is not a finite number",
                row + 1,
                column + 1
            ),
            TableError::NotIncreasing { row } => write!(
                f,
                "data row {}: breakpoint is not strictly greater than the previous one",
                row + 1
            ),
        }
    }
}

/// Where a lookup argument fell relative to the table's breakpoint range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// Inside `[x_0, x_{n-1}]`: interpolated.
    Inside,
    /// Below `x_0`: clamped to the first row.
    Below,
    /// Above `x_{n-1}`: clamped to the last row.
    Above,
    /// The argument was NaN: the first row is returned.
    Invalid,
}

impl Range {
    /// True unless the lookup was inside the table.
    pub fn is_out_of_range(self) -> bool {
        self != Range::Inside
    }
}

/// Result of one lookup: the `C` interpolated values and where the argument fell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lookup<const C: usize> {
    /// Interpolated (or clamped) values, one per value column.
    pub values: [f64; C],
    /// Position of the argument relative to the breakpoints.
    pub range: Range,
}

/// Remembered bracket of a table lookup (the index `k` of the last lower breakpoint).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Cursor {
    k: usize,
}

impl Cursor {
    /// A cursor at the first bracket.
    pub const fn new() -> Self {
        Self { k: 0 }
    }
}

/// A validated 1-D table: up to `N` breakpoints, `C` value columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1<const N: usize, const C: usize> {
    x: heapless::Vec<f64, N>,
    y: heapless::Vec<[f64; C], N>,
}

/// `y0 + w·(y1 − y0)` column by column, `w = (x − x0)/(x1 − x0)`; exactly `y0` at `x = x0`.
#[inline]
fn interpolate<const C: usize>(x: f64, x0: f64, x1: f64, y0: &[f64; C], y1: &[f64; C]) -> [f64; C] {
    let mut values = *y0;
    if x != x0 {
        let w = (x - x0) / (x1 - x0);
        for (v, (a, b)) in values.iter_mut().zip(y0.iter().zip(y1.iter())) {
            *v = a + w * (b - a);
        }
    }
    values
}

impl<const N: usize, const C: usize> Table1<N, C> {
    /// Build from breakpoints and rows of values, validating once.
    ///
    /// `x.len()` and `y.len()` must agree; the shorter one decides the row count otherwise.
    pub fn new(x: &[f64], y: &[[f64; C]]) -> Result<Self, TableError> {
        let rows = if x.len() < y.len() { x.len() } else { y.len() };
        if rows < MIN_POINTS {
            return Err(TableError::TooFewPoints { rows });
        }
        if rows > N {
            return Err(TableError::CapacityExceeded { capacity: N });
        }
        let mut tx: heapless::Vec<f64, N> = heapless::Vec::new();
        let mut ty: heapless::Vec<[f64; C], N> = heapless::Vec::new();
        let mut prev = f64::NEG_INFINITY;
        for (row, (xi, yi)) in x.iter().zip(y.iter()).enumerate() {
            if !xi.is_finite() {
                return Err(TableError::NonFinite { row, column: 0 });
            }
            for (j, v) in yi.iter().enumerate() {
                if !v.is_finite() {
                    return Err(TableError::NonFinite { row, column: j + 1 });
                }
            }
            if *xi <= prev {
                return Err(TableError::NotIncreasing { row });
            }
            prev = *xi;
            tx.push(*xi)
                .map_err(|_| TableError::CapacityExceeded { capacity: N })?;
            ty.push(*yi)
                .map_err(|_| TableError::CapacityExceeded { capacity: N })?;
        }
        Ok(Self { x: tx, y: ty })
    }

    /// Number of breakpoints.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Always false for a built table (it has at least [`MIN_POINTS`] rows).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The breakpoints, increasing.
    pub fn breakpoints(&self) -> &[f64] {
        &self.x
    }

    /// The value rows, one per breakpoint.
    pub fn rows(&self) -> &[[f64; C]] {
        &self.y
    }

    /// First breakpoint.
    pub fn x_min(&self) -> f64 {
        self.x.first().copied().unwrap_or(0.0)
    }

    /// Last breakpoint.
    pub fn x_max(&self) -> f64 {
        self.x.last().copied().unwrap_or(0.0)
    }

    /// Interpolate at `x`, walking the bracket from `cursor` (updated).
    ///
    /// A lookup inside the remembered bracket returns at once; otherwise the bracket is walked,
    /// and the end rows are copied only when returned. The same bracket and the same operations
    /// as a plain walk from the cursor, so the same bits.
    // The in-bracket case is inlined into its callers on the host (the walk is not); on the
    // bare-metal target the lookup stays one function, the walk inlined in it (flash bound,
    // tests/pil.rs).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    pub fn lookup(&self, cursor: &mut Cursor, x: f64) -> Lookup<C> {
        let xs: &[f64] = &self.x;
        let ys: &[[f64; C]] = &self.y;
        // The common case: `x` still in the remembered bracket, x_k <= x <= x_{k+1} (false for
        // NaN). The walk below would stay at k and the range tests would pass (x_0 <= x_k and
        // x_{k+1} <= x_{n-1}): the same k, the same interpolation.
        if let (Some(&[x0, x1]), Some([y0, y1])) = (
            xs.get(cursor.k..cursor.k + 2),
            ys.get(cursor.k..cursor.k + 2),
        ) {
            if x0 <= x && x <= x1 {
                return Lookup {
                    values: interpolate(x, x0, x1, y0, y1),
                    range: Range::Inside,
                };
            }
        }
        self.lookup_walk(cursor, x)
    }

    /// [`Table1::lookup`] outside the remembered bracket: the range tests and the walk (part of
    /// the lookup's one function on the bare-metal target).
    #[cfg_attr(not(target_os = "none"), inline(never))]
    #[cfg_attr(target_os = "none", inline(always))]
    fn lookup_walk(&self, cursor: &mut Cursor, x: f64) -> Lookup<C> {
        let xs: &[f64] = &self.x;
        let ys: &[[f64; C]] = &self.y;
        let n = xs.len();
        let (x_first, x_last) = match (xs.first(), xs.last()) {
            (Some(&a), Some(&b)) if !x.is_nan() && n >= MIN_POINTS => (a, b),
            _ => {
                return Lookup {
                    values: ys.first().copied().unwrap_or([0.0; C]),
                    range: Range::Invalid,
                }
            }
        };
        if x < x_first {
            cursor.k = 0;
            return Lookup {
                values: ys.first().copied().unwrap_or([0.0; C]),
                range: Range::Below,
            };
        }
        if x > x_last {
            cursor.k = n - 2;
            return Lookup {
                values: ys.last().copied().unwrap_or([0.0; C]),
                range: Range::Above,
            };
        }
        // Walk the bracket: at most n steps in either direction (k stays in 0..=n-2).
        let mut k = if cursor.k > n - 2 { n - 2 } else { cursor.k };
        for _ in 0..n {
            let Some(&[lo, hi]) = xs.get(k..k + 2) else {
                break;
            };
            if x < lo && k > 0 {
                k -= 1;
            } else if x > hi && k + 2 < n {
                k += 1;
            } else {
                break;
            }
        }
        cursor.k = k;
        let (x0, x1) = match xs.get(k..k + 2) {
            Some(&[x0, x1]) => (x0, x1),
            _ => (0.0, 1.0),
        };
        let (y0, y1) = match ys.get(k..k + 2) {
            Some([y0, y1]) => (*y0, *y1),
            _ => ([0.0; C], [0.0; C]),
        };
        Lookup {
            values: interpolate(x, x0, x1, &y0, &y1),
            range: Range::Inside,
        }
    }

    /// Interpolate at `x` with a throw-away cursor (O(n) walk from the start).
    pub fn eval(&self, x: f64) -> Lookup<C> {
        let mut c = Cursor::new();
        self.lookup(&mut c, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sample() -> Table1<8, 2> {
        Table1::new(
            &[0.0, 1.0, 3.0, 6.0],
            &[[0.0, 10.0], [1.0, 20.0], [5.0, 10.0], [2.0, 0.0]],
        )
        .unwrap()
    }

    #[test]
    fn exact_at_breakpoints() {
        let t = sample();
        let mut c = Cursor::new();
        for (x, y) in t.breakpoints().iter().zip(t.rows().iter()) {
            let l = t.lookup(&mut c, *x);
            assert_eq!(l.values, *y);
            assert_eq!(l.range, Range::Inside);
        }
        // and backwards, with the cursor at the end
        for (x, y) in t.breakpoints().iter().zip(t.rows().iter()).rev() {
            assert_eq!(t.lookup(&mut c, *x).values, *y);
        }
    }

    #[test]
    fn linear_between_breakpoints() {
        let t = sample();
        let l = t.eval(2.0);
        assert_eq!(l.values, [3.0, 15.0]);
        let l = t.eval(4.5);
        assert_eq!(l.values, [3.5, 5.0]);
    }

    #[test]
    fn clamped_outside_with_flag() {
        let t = sample();
        let mut c = Cursor::new();
        let lo = t.lookup(&mut c, -1.0);
        assert_eq!(lo.values, [0.0, 10.0]);
        assert_eq!(lo.range, Range::Below);
        let hi = t.lookup(&mut c, 100.0);
        assert_eq!(hi.values, [2.0, 0.0]);
        assert_eq!(hi.range, Range::Above);
        let inf = t.lookup(&mut c, f64::INFINITY);
        assert_eq!(inf.range, Range::Above);
        let nan = t.lookup(&mut c, f64::NAN);
        assert_eq!(nan.range, Range::Invalid);
        assert_eq!(nan.values, [0.0, 10.0]);
    }

    #[test]
    fn validation_rejects_bad_axes() {
        assert_eq!(
            Table1::<4, 1>::new(&[0.0], &[[1.0]]),
            Err(TableError::TooFewPoints { rows: 1 })
        );
        assert_eq!(
            Table1::<4, 1>::new(&[0.0, 1.0, 1.0], &[[1.0], [2.0], [3.0]]),
            Err(TableError::NotIncreasing { row: 2 })
        );
        assert_eq!(
            Table1::<4, 1>::new(&[0.0, f64::NAN], &[[1.0], [2.0]]),
            Err(TableError::NonFinite { row: 1, column: 0 })
        );
        assert_eq!(
            Table1::<4, 1>::new(&[0.0, 1.0], &[[1.0], [f64::INFINITY]]),
            Err(TableError::NonFinite { row: 1, column: 1 })
        );
        assert_eq!(
            Table1::<2, 1>::new(&[0.0, 1.0, 2.0], &[[1.0], [2.0], [3.0]]),
            Err(TableError::CapacityExceeded { capacity: 2 })
        );
    }

    proptest! {
        #[test]
        fn cursor_lookup_equals_fresh_lookup(xs in proptest::collection::vec(-2.0f64..8.0, 1..50)) {
            let t = sample();
            let mut c = Cursor::new();
            for x in xs {
                let a = t.lookup(&mut c, x);
                let b = t.eval(x);
                prop_assert_eq!(a, b);
                let lo = a.values[0].min(5.0);
                prop_assert!(a.values[0] >= 0.0 && lo <= 5.0);
            }
        }
    }
}
