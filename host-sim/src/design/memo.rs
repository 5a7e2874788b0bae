//! The memo of design evaluations, keyed on the exact bits of the scaled design vector x.
//!
//! Objective and constraints share one simulation, the line search's trial points are reused
//! by the gradient stencil, and a resumed run answers the evaluations of its history from here.
//! `BTreeMap` order is the bit order of x: fixed, independent of threads and of hashing.

use super::problem::Record;
use std::collections::{BTreeMap, BTreeSet};

/// The memo key of x: the bits of each entry.
pub fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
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
    /// Distinct designs requested in this run (each a full sized mission, answered by a
    /// simulation or from a resumed history).
    pub fn evaluations(&self) -> u32 {
        self.evaluations
    }
    /// The points without a record, each once (the index in `points` of its first occurrence),
    /// in the bit order of x.
    pub fn missing(&self, points: &[Vec<f64>]) -> Vec<usize> {
        let mut seen = BTreeMap::new();
        for (i, p) in points.iter().enumerate() {
            if !self.records.contains_key(&key(p)) {
                seen.entry(key(p)).or_insert(i);
            }
        }
        seen.into_values().collect()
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
