//! Per-step timing statistics of a HIL run: min, nearest-rank median and 99th percentile, max and
//! the overruns against a budget, all in ns; and their conversion from the node's STATS frame
//! ([`guidance_core::link::NodeStats`]).
//!
//! Nearest rank: the p-quantile of n sorted samples is sample number ⌈p·n⌉ (1-based, clamped to
//! 1..=n).

use guidance_core::link::NodeStats;
use serde::Serialize;

/// Per-step timing summary, ns.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct TimingStats {
    /// Samples.
    pub count: u64,
    /// Minimum, ns.
    pub min_ns: u64,
    /// Median, ns.
    pub median_ns: u64,
    /// 99th percentile, ns.
    pub p99_ns: u64,
    /// Maximum, ns.
    pub max_ns: u64,
    /// Mean (integer division), ns.
    pub mean_ns: u64,
    /// Samples above the budget.
    pub overruns: u64,
    /// The budget, ns.
    pub budget_ns: u64,
}

impl TimingStats {
    /// Summarize samples (ns) against a budget (ns) (nearest-rank percentiles).
    pub fn from_samples(samples: &[u64], budget_ns: u64) -> Self {
        let mut s = samples.to_vec();
        s.sort_unstable();
        let (Some(&min_ns), Some(&max_ns)) = (s.first(), s.last()) else {
            return Self {
                budget_ns,
                ..Self::default()
            };
        };
        let rank = |p: f64| {
            let k = ((p * s.len() as f64).ceil() as usize).clamp(1, s.len());
            s.get(k - 1).copied().unwrap_or(max_ns)
        };
        let sum: u128 = s.iter().map(|&x| u128::from(x)).sum();
        Self {
            count: s.len() as u64,
            mean_ns: (sum / s.len() as u128) as u64,
            min_ns,
            median_ns: rank(0.5),
            p99_ns: rank(0.99),
            max_ns,
            overruns: s.iter().filter(|&&x| x > budget_ns).count() as u64,
            budget_ns,
        }
    }

    /// The kernel step timing of a node's STATS report.
    pub fn from_node_stats(n: &NodeStats) -> Self {
        Self {
            count: n.steps,
            min_ns: n.step_min_ns,
            median_ns: n.step_median_ns,
            p99_ns: n.step_p99_ns,
            max_ns: n.step_max_ns,
            mean_ns: n.step_mean_ns,
            overruns: n.overruns,
            budget_ns: n.budget_ns,
        }
    }

    /// A node's STATS report: this kernel step timing and the node's rejected-frame counters.
    pub fn to_node_stats(&self, corrupt_frames: u64, stale_frames: u64) -> NodeStats {
        NodeStats {
            steps: self.count,
            step_min_ns: self.min_ns,
            step_median_ns: self.median_ns,
            step_p99_ns: self.p99_ns,
            step_max_ns: self.max_ns,
            overruns: self.overruns,
            budget_ns: self.budget_ns,
            corrupt_frames,
            stale_frames,
            foreign_frames: 0,
            step_mean_ns: self.mean_ns,
            stack_high_water_bytes: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_percentiles_nearest_rank() {
        let s: Vec<u64> = (1..=100).collect();
        let t = TimingStats::from_samples(&s, 95);
        assert_eq!(
            (t.min_ns, t.median_ns, t.p99_ns, t.max_ns, t.overruns),
            (1, 50, 99, 100, 5)
        );
        let e = TimingStats::from_samples(&[], 7);
        assert_eq!(
            e,
            TimingStats {
                budget_ns: 7,
                ..TimingStats::default()
            }
        );
        let one = TimingStats::from_samples(&[42], 10);
        assert_eq!(
            (
                one.count,
                one.min_ns,
                one.median_ns,
                one.p99_ns,
                one.max_ns,
                one.overruns
            ),
            (1, 42, 42, 42, 42, 1)
        );
    }

    #[test]
    fn node_stats_round_trip() {
        let t = TimingStats::from_samples(&[5, 1, 9, 3], 4);
        let n = t.to_node_stats(2, 3);
        assert_eq!((n.corrupt_frames, n.stale_frames), (2, 3));
        assert_eq!(TimingStats::from_node_stats(&n), t);
    }
}
