//! Statistics of a set of sample lines (one campaign, one shard, or merged shards).
//!
//! Statistics are computed from the JSON **text** of the sample lines, sorted by index, never
//! from in-memory values, so a merged set of shards and one unsharded run give the same bits:
//! same lines, same parse, same arithmetic.
//!
//! ```text
//! success rate       = successes / samples
//! percentile P_p     = nearest rank: the ⌈p/100·n⌉-th smallest value (1-based), n ≥ 1
//! samples_digest     = FNV-1a 64 over the lines (each followed by '\n'), in index order
//! digest             = FNV-1a 64 over the statistics' JSON text without the digest
//! ```
//!
//! Percentiles are over the samples where the value exists (the propellant margin and the
//! insertion errors exist when the orbit closed). The worst samples are the
//! [`WORST`] lowest margins, samples without a margin first, ties by index.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Number of worst samples listed.
pub const WORST: usize = 10;

/// Why a set of lines has no statistics.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StatsError {
    /// A line is not a sample line.
    #[error("{source_name}: line {line}: {message}")]
    BadLine {
        /// Where the line came from.
        source_name: String,
        /// 1-based line.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// Two lines have the same index.
    #[error("sample {index} appears twice")]
    Duplicate {
        /// The index.
        index: u64,
    },
}

/// The fields of a sample line the statistics read.
#[derive(Debug, Clone, Deserialize)]
struct Row {
    index: u64,
    success: bool,
    failure_class: Option<String>,
    propellant_margin_kg: Option<f64>,
    #[serde(default)]
    lh2_margin_kg: Option<f64>,
    #[serde(default)]
    lox_margin_kg: Option<f64>,
    margin_over_reserve: Option<f64>,
    apogee_error_km: Option<f64>,
    correction_dv_m_s: Option<f64>,
}

/// Percentiles of one quantity (nearest rank, module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Percentiles {
    /// Number of values.
    pub count: u64,
    /// Smallest.
    pub min: Option<f64>,
    /// P1.
    pub p1: Option<f64>,
    /// P50.
    pub p50: Option<f64>,
    /// P99.
    pub p99: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
}

/// Nearest-rank percentiles of `v` (sorted here).
pub fn percentiles(mut v: Vec<f64>) -> Percentiles {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let at = |p: f64| -> Option<f64> {
        if n == 0 {
            return None;
        }
        let rank = ((p / 100.0) * n as f64).ceil() as usize;
        v.get(rank.clamp(1, n) - 1).copied()
    };
    Percentiles {
        count: n as u64,
        min: v.first().copied(),
        p1: at(1.0),
        p50: at(50.0),
        p99: at(99.0),
        max: v.last().copied(),
    }
}

/// One of the worst samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Worst {
    /// Sample index.
    pub index: u64,
    /// Its margin, kg (None: no closed orbit).
    pub propellant_margin_kg: Option<f64>,
    /// Its failure class (None: success).
    pub failure_class: Option<String>,
}

/// The statistics (the `statistics.json` object).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Statistics {
    /// Samples.
    pub samples: u64,
    /// Successes.
    pub successes: u64,
    /// Success rate [-].
    pub success_rate: f64,
    /// Failure class → count.
    pub failure_classes: BTreeMap<String, u64>,
    /// Propellant margin, kg.
    pub propellant_margin_kg: Percentiles,
    /// LH2 margin, kg.
    pub lh2_margin_kg: Percentiles,
    /// LOX margin, kg.
    pub lox_margin_kg: Percentiles,
    /// The smaller margin over its nominal reserve [-].
    pub margin_over_reserve: Percentiles,
    /// Apogee − target, km.
    pub apogee_error_km: Percentiles,
    /// Correction Δv to the target orbit, m/s.
    pub correction_dv_m_s: Percentiles,
    /// Worst samples by margin.
    pub worst: Vec<Worst>,
    /// First and last sample index.
    pub index_range: Option<(u64, u64)>,
    /// FNV-1a 64 of the sample lines in index order.
    pub samples_digest: String,
    /// FNV-1a 64 of the statistics JSON without this field.
    pub digest: String,
}

fn fnv(bytes: &[u8], mut h: u64) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// Sort `lines` (from `source_name`) by sample index; an unparsable line or a repeated index is
/// an error.
pub fn sort_lines(lines: Vec<(String, String, usize)>) -> Result<Vec<(u64, String)>, StatsError> {
    let mut out = Vec::with_capacity(lines.len());
    for (src, l, n) in lines {
        let v: serde_json::Value = serde_json::from_str(&l).map_err(|e| StatsError::BadLine {
            source_name: src.clone(),
            line: n,
            message: e.to_string(),
        })?;
        let i = v["index"].as_u64().ok_or_else(|| StatsError::BadLine {
            source_name: src,
            line: n,
            message: "no integer `index`".into(),
        })?;
        out.push((i, l));
    }
    out.sort_by_key(|x| x.0);
    for w in out.windows(2) {
        if w[0].0 == w[1].0 {
            return Err(StatsError::Duplicate { index: w[0].0 });
        }
    }
    Ok(out)
}

/// The statistics of sample lines sorted by index ([`sort_lines`]).
pub fn statistics(lines: &[(u64, String)]) -> Result<Statistics, StatsError> {
    let mut rows = Vec::with_capacity(lines.len());
    for (n, (_, l)) in lines.iter().enumerate() {
        let r: Row = serde_json::from_str(l).map_err(|e| StatsError::BadLine {
            source_name: "samples".into(),
            line: n + 1,
            message: e.to_string(),
        })?;
        rows.push(r);
    }
    let samples = rows.len() as u64;
    let successes = rows.iter().filter(|r| r.success).count() as u64;
    let mut classes = BTreeMap::new();
    for r in &rows {
        if let Some(c) = &r.failure_class {
            *classes.entry(c.clone()).or_insert(0u64) += 1;
        }
    }
    let col = |f: fn(&Row) -> Option<f64>| percentiles(rows.iter().filter_map(f).collect());
    let mut worst: Vec<&Row> = rows.iter().collect();
    worst.sort_by(|a, b| {
        let ka = a.propellant_margin_kg.unwrap_or(f64::NEG_INFINITY);
        let kb = b.propellant_margin_kg.unwrap_or(f64::NEG_INFINITY);
        ka.total_cmp(&kb).then(a.index.cmp(&b.index))
    });
    let mut sd = FNV_OFFSET;
    for (_, l) in lines {
        sd = fnv(l.as_bytes(), sd);
        sd = fnv(b"\n", sd);
    }
    let mut s = Statistics {
        samples,
        successes,
        success_rate: if samples > 0 {
            successes as f64 / samples as f64
        } else {
            0.0
        },
        failure_classes: classes,
        propellant_margin_kg: col(|r| r.propellant_margin_kg),
        lh2_margin_kg: col(|r| r.lh2_margin_kg),
        lox_margin_kg: col(|r| r.lox_margin_kg),
        margin_over_reserve: col(|r| r.margin_over_reserve),
        apogee_error_km: col(|r| r.apogee_error_km),
        correction_dv_m_s: col(|r| r.correction_dv_m_s),
        worst: worst
            .into_iter()
            .take(WORST)
            .map(|r| Worst {
                index: r.index,
                propellant_margin_kg: r.propellant_margin_kg,
                failure_class: r.failure_class.clone(),
            })
            .collect(),
        index_range: match (rows.first(), rows.last()) {
            (Some(a), Some(b)) => Some((a.index, b.index)),
            _ => None,
        },
        samples_digest: format!("{sd:016x}"),
        digest: String::new(),
    };
    let text = serde_json::to_string(&s).unwrap_or_default();
    s.digest = format!("{:016x}", fnv(text.as_bytes(), FNV_OFFSET));
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let p = percentiles((1..=100).map(f64::from).collect());
        assert_eq!(
            (p.p1, p.p50, p.p99, p.count),
            (Some(1.0), Some(50.0), Some(99.0), 100)
        );
        let e = percentiles(vec![]);
        assert_eq!((e.count, e.p50), (0, None));
    }

    #[test]
    fn duplicates_are_refused_and_order_does_not_matter() {
        let l = |i: u64, m: f64| {
            format!(
                "{{\"index\":{i},\"success\":{},\"failure_class\":null,\"propellant_margin_kg\":{m},\
                 \"margin_over_reserve\":1.0,\"apogee_error_km\":0.1,\"correction_dv_m_s\":2.0}}",
                m >= 0.0
            )
        };
        let a = vec![
            ("a".to_string(), l(1, 5.0), 1),
            ("a".to_string(), l(0, -1.0), 2),
        ];
        let b = vec![
            ("b".to_string(), l(0, -1.0), 1),
            ("b".to_string(), l(1, 5.0), 2),
        ];
        let sa = statistics(&sort_lines(a).unwrap()).unwrap();
        let sb = statistics(&sort_lines(b).unwrap()).unwrap();
        assert_eq!(sa, sb);
        assert_eq!(sa.successes, 1);
        assert_eq!(sa.worst[0].index, 0);
        let d = vec![
            ("a".to_string(), l(1, 5.0), 1),
            ("b".to_string(), l(1, 5.0), 1),
        ];
        assert_eq!(sort_lines(d), Err(StatsError::Duplicate { index: 1 }));
    }
}
