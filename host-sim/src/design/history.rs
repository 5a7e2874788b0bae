//! The optimization history `history.jsonl`: one JSON object a line, appended as the run goes.
//!
//! * `{"type":"eval", "x":[hex…], "ok":…, "payload_kg":hex, "q_max_pa":hex, "n_max":hex,
//!   "alpha_max_deg":hex, "payload_kg_value":…}` for every new evaluation; floats as the 16 hex
//!   digits of their bits, so a replay is exact.
//! * `{"type":"iteration", "iteration":…, "payload_kg":…, "max_violation":…, "step":…,
//!   "evaluations":…}` for every SQP iteration (information only).
//!
//! Resume ([`History::open`] with `resume`): the evaluation records are loaded into the memo, a
//! torn last line (an interrupted write) is dropped, and the file is rewritten without it and
//! appended to. Writes are best effort (a full disk does not stop the optimization), and each
//! line is flushed.

use super::memo::key;
use super::problem::Record;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why the history could not be read or opened.
#[derive(Debug, thiserror::Error)]
pub enum HistoryError {
    /// The run directory could not be created.
    #[error("{}: cannot create: {source}", dir.display())]
    CreateDir {
        /// The run directory.
        dir: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The history file could not be read, written or opened.
    #[error("{}: {source}", path.display())]
    Io {
        /// The history file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A line other than the last is not JSON.
    #[error("{}:{line}: not a JSON object", path.display())]
    NotJson {
        /// The history file.
        path: PathBuf,
        /// Line number (1-based).
        line: usize,
    },
    /// An `eval` record lacks a field or has a malformed hex float.
    #[error("{}:{line}: malformed evaluation record", path.display())]
    Malformed {
        /// The history file.
        path: PathBuf,
        /// Line number (1-based).
        line: usize,
    },
}

/// The 16 hex digits of the bits of `x`.
fn hex(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

/// The float of a hex string (see [`hex`]).
fn unhex(v: &serde_json::Value) -> Option<f64> {
    v.as_str()
        .and_then(|s| u64::from_str_radix(s, 16).ok())
        .map(f64::from_bits)
}

/// Loads the evaluation records of a history file (a missing file is an empty history; a
/// truncated last line from an interrupted run is ignored).
pub fn load_history(path: &Path) -> Result<BTreeMap<Vec<u64>, Record>, HistoryError> {
    match std::fs::read_to_string(path) {
        Ok(text) => parse_history(path, &text),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(BTreeMap::new()),
        Err(source) => Err(HistoryError::Io {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// Parses the text of a history file (`path` for the messages).
fn parse_history(path: &Path, text: &str) -> Result<BTreeMap<Vec<u64>, Record>, HistoryError> {
    let mut memo = BTreeMap::new();
    let n_lines = text.lines().count();
    for (n, line) in text.lines().enumerate() {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
            if n + 1 == n_lines {
                break;
            }
            return Err(HistoryError::NotJson {
                path: path.to_path_buf(),
                line: n + 1,
            });
        };
        if v["type"] != "eval" {
            continue;
        }
        let x: Option<Vec<f64>> = v["x"]
            .as_array()
            .map(|a| a.iter().filter_map(unhex).collect());
        let (Some(x), Some(p), Some(q), Some(nm), Some(a)) = (
            x,
            unhex(&v["payload_kg"]),
            unhex(&v["q_max_pa"]),
            unhex(&v["n_max"]),
            unhex(&v["alpha_max_deg"]),
        ) else {
            return Err(HistoryError::Malformed {
                path: path.to_path_buf(),
                line: n + 1,
            });
        };
        memo.insert(
            key(&x),
            Record {
                ok: v["ok"].as_bool().unwrap_or(false),
                payload_kg: p,
                q_max_pa: q,
                n_max: nm,
                alpha_max_deg: a,
            },
        );
    }
    Ok(memo)
}

/// The history writer (or none, for runs without a directory).
#[derive(Debug, Default)]
pub struct History {
    file: Option<std::fs::File>,
}

impl History {
    /// No history file.
    pub fn none() -> Self {
        History { file: None }
    }

    /// Creates `dir` and opens `dir/history.jsonl`: a new file, or with `resume` the existing
    /// one, whose evaluation records are returned for the memo.
    pub fn open(
        dir: &Path,
        resume: bool,
    ) -> Result<(Self, BTreeMap<Vec<u64>, Record>), HistoryError> {
        std::fs::create_dir_all(dir).map_err(|source| HistoryError::CreateDir {
            dir: dir.to_path_buf(),
            source,
        })?;
        let path = dir.join("history.jsonl");
        let io = |source| HistoryError::Io {
            path: path.clone(),
            source,
        };
        if !resume {
            let file = std::fs::File::create(&path).map_err(io)?;
            return Ok((History { file: Some(file) }, BTreeMap::new()));
        }
        let memo = load_history(&path)?;
        // Rewrite the history without a possibly truncated last line, then append.
        let kept: String = std::fs::read_to_string(&path)
            .unwrap_or_default()
            .lines()
            .filter(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
            .map(|l| format!("{l}\n"))
            .collect();
        std::fs::write(&path, kept).map_err(io)?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(io)?;
        Ok((History { file: Some(file) }, memo))
    }

    /// Appends one line (best effort, flushed).
    fn append(&mut self, line: &serde_json::Value) {
        if let Some(h) = self.file.as_mut() {
            // Best effort: a failed history write must not stop the optimization.
            let _ = writeln!(h, "{line}").and_then(|_| h.flush());
        }
    }

    /// Appends the record of a new evaluation at scaled point `x`.
    pub fn append_eval(&mut self, x: &[f64], r: &Record) {
        if self.file.is_none() {
            return;
        }
        let line = serde_json::json!({
            "type": "eval",
            "x": x.iter().map(|v| hex(*v)).collect::<Vec<_>>(),
            "ok": r.ok,
            "payload_kg": hex(r.payload_kg),
            "q_max_pa": hex(r.q_max_pa),
            "n_max": hex(r.n_max),
            "alpha_max_deg": hex(r.alpha_max_deg),
            "payload_kg_value": r.payload_kg,
        });
        self.append(&line);
    }

    /// Appends an iteration line: payload (kg), largest violation, step norm (scaled units)
    /// and the evaluations so far.
    pub fn append_iteration(
        &mut self,
        iteration: u32,
        payload_kg: f64,
        max_violation: f64,
        step: f64,
        evaluations: u32,
    ) {
        if self.file.is_none() {
            return;
        }
        let line = serde_json::json!({
            "type": "iteration", "iteration": iteration, "payload_kg": payload_kg,
            "max_violation": max_violation, "step": step, "evaluations": evaluations,
        });
        self.append(&line);
    }
}
