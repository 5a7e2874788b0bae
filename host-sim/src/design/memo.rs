//! The memo of design evaluations, keyed on the exact bits of the scaled design vector x.
//!
//! Objective and constraints share one simulation, the line search's trial points are reused
//! by the gradient stencil, and a resumed run answers the evaluations of its history from here.
//! `BTreeMap` order is the bit order of x: fixed, independent of threads and of hashing.

use super::problem::{Probe, Record};
use std::collections::{BTreeMap, BTreeSet};

/// The memo key of x: the bits of each entry.
pub fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// The indices of the keys not in `map`, each key once (its first occurrence), in key order.
fn first_missing<V>(
    keys: impl Iterator<Item = Vec<u64>>,
    map: &BTreeMap<Vec<u64>, V>,
) -> Vec<usize> {
    let mut seen = BTreeMap::new();
    for (i, k) in keys.enumerate() {
        if !map.contains_key(&k) {
            seen.entry(k).or_insert(i);
        }
    }
    seen.into_values().collect()
}

/// Records by the bits of x, and the distinct points requested in this run.
#[derive(Debug, Clone, Default)]
pub struct Memo {
    records: BTreeMap<Vec<u64>, Record>,
    requested: BTreeSet<Vec<u64>>,
    evaluations: u32,
}

impl Memo {
    /// A memo holding `records` (e.g. replayed from a history file); nothing requested yet.
    pub fn with_records(records: BTreeMap<Vec<u64>, Record>) -> Self {
        Memo {
            records,
            ..Memo::default()
        }
    }
    /// Counts the points not requested before in this run; returns their indices in `points`
    /// (the first of equal points).
    pub fn request(&mut self, points: &[Vec<f64>]) -> Vec<usize> {
        let mut new = Vec::new();
        for (i, p) in points.iter().enumerate() {
            if self.requested.insert(key(p)) {
                self.evaluations += 1;
                new.push(i);
            }
        }
        new
    }
    /// Distinct designs requested in this run (each a sized mission or a line-search trial
    /// carried to its sized scale from its probes, answered by a simulation or from a resumed
    /// history).
    pub fn evaluations(&self) -> u32 {
        self.evaluations
    }
    /// The points without a record, each once (the index in `points` of its first occurrence),
    /// in the bit order of x.
    pub fn missing(&self, points: &[Vec<f64>]) -> Vec<usize> {
        first_missing(points.iter().map(|p| key(p)), &self.records)
    }
    /// Stores the record of x.
    pub fn insert(&mut self, x: &[f64], r: Record) {
        self.records.insert(key(x), r);
    }
    /// The record of x, if any.
    pub fn get(&self, x: &[f64]) -> Option<Record> {
        self.records.get(&key(x)).copied()
    }
}

/// The memo key of a probe of x at scale s: the bits of x, then those of s.
pub fn probe_key(x: &[f64], s: f64) -> Vec<u64> {
    let mut k = key(x);
    k.push(s.to_bits());
    k
}

/// Gradient probes (one flight of x at a fixed scale s) by the bits of (x, s), and the distinct
/// probes requested in this run. Probes are not written to the history: a resumed run flies
/// them again, to the same bits (a probe is a function of x and s alone).
#[derive(Debug, Clone, Default)]
pub struct ProbeMemo {
    probes: BTreeMap<Vec<u64>, Probe>,
    requested: BTreeSet<Vec<u64>>,
}

impl ProbeMemo {
    /// Counts the probes not requested before in this run.
    pub fn request(&mut self, jobs: &[(Vec<f64>, f64)]) -> u64 {
        jobs.iter()
            .filter(|(x, s)| self.requested.insert(probe_key(x, *s)))
            .count() as u64
    }
    /// The probes without a result, each once (the index in `jobs` of its first occurrence), in
    /// the bit order of (x, s).
    pub fn missing(&self, jobs: &[(Vec<f64>, f64)]) -> Vec<usize> {
        first_missing(jobs.iter().map(|(x, s)| probe_key(x, *s)), &self.probes)
    }
    /// Stores the probe of x at s.
    pub fn insert(&mut self, x: &[f64], s: f64, p: Probe) {
        self.probes.insert(probe_key(x, s), p);
    }
    /// The probe of x at s, if any.
    pub fn get(&self, x: &[f64], s: f64) -> Option<Probe> {
        self.probes.get(&probe_key(x, s)).copied()
    }
}
