//! The optimization history `history.jsonl`: one JSON object a line, appended as the run goes,
//! tied to its mission and checksummed.
//!
//! * The first line is the header `{"crc":…, "type":"header", "format":5,
//!   "mission_fnv1a64":hex, "version":…}`: the FNV-1a 64 of the resolved mission TOML
//!   ([`Mission::to_toml_string`], every section including `[calibration]` and the `--set`
//!   overrides) and the program version ([`HistoryIdentity`]).
//! * `{"crc":…, "type":"eval", "x":[hex…], "ok":…, "payload_kg":hex, "q_max_pa":hex,
//!   "n_max":hex, "alpha_max_deg":hex, "scale":hex, "slope":hex, "flights":…,
//!   "sizing_converged":…, "warm":…, "linearized":…, "payload_kg_value":…}` for every new
//!   evaluation; floats as the 16 hex digits of their bits, so a replay is exact. `scale`,
//!   `slope` and `sizing_converged` are the end of the point's sizing loop: the warm start of
//!   the points sized from it (`optimize`'s module docs, "Warm starts"), so a resumed run sizes
//!   its new points from the same bits as the interrupted run did; `linearized` marks a
//!   line-search trial carried to its sized scale from a probe pair and up to two refining
//!   probes instead ("Trials"); `flights` of a trial sized after its probes includes theirs
//!   (format 6; format 5 had trials sized without a flight bound and with the cold fall-back,
//!   format 4 unrefined trials, format 3 no linearized records, format 2 no sizing fields: all
//!   are refused).
//! * `{"crc":…, "type":"iteration", "iteration":…, "payload_kg":…, "max_violation":…,
//!   "step":…, "evaluations":…}` for every SQP iteration (information only).
//!
//! Every line starts with `{"crc":"<16 hex>",`; the checksum is the FNV-1a 64 of the line's
//! text without it (`{` followed by the rest of the line) — for the records prefixed by the
//! mission hash and the version, so a record copied from another run does not verify.
//!
//! Resume ([`History::open`] with `resume`): a history of another mission or version, or one
//! without a header, is refused; so is any damaged line, except an unterminated last line (an
//! interrupted write), which is dropped. The evaluation records are loaded into the memo, and
//! the file is rewritten atomically (a temporary file renamed over it) with the verified lines,
//! then appended to. Every write error is an error.

use super::memo::key;
use super::problem::Record;
use crate::mission::config::Mission;
use crate::mission::digest::Fnv1a64;
use crate::mission::sizing::SizingEnd;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why the history could not be read, opened or written.
#[derive(Debug, thiserror::Error)]
pub enum HistoryError {
    /// The mission could not be written as TOML for its identity hash.
    #[error(transparent)]
    Mission(#[from] crate::mission::config::MissionError),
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
    /// The first line is not a history header (an older format, or not a history).
    #[error(
        "{}:1: no history header (not a history of this ssto version's format): start a new run with --out",
        path.display()
    )]
    NoHeader {
        /// The history file.
        path: PathBuf,
    },
    /// The header names another mission or program version.
    #[error(
        "{}: written for another mission (mission {}, ssto {}); this run is mission {}, ssto {}: resume with the same mission file and --set options, or start a new run with --out",
        path.display(), found.mission_fnv1a64, found.version, expected.mission_fnv1a64, expected.version
    )]
    OtherMission {
        /// The history file.
        path: PathBuf,
        /// The identity in the file's header.
        found: HistoryIdentity,
        /// This run's identity.
        expected: HistoryIdentity,
    },
    /// The header's format is not this version's (an older history, whose records do not
    /// carry what a resumed run needs to rebuild its evaluations, e.g. the sizing ends).
    #[error(
        "{}:1: history format {found}, this ssto writes format {expected}: it cannot be resumed by this version; start a new run with --out",
        path.display()
    )]
    OtherFormat {
        /// The history file.
        path: PathBuf,
        /// The format in the file's header (as written).
        found: String,
        /// This version's format.
        expected: u64,
    },
    /// A line's checksum does not match its text (altered, or copied from another run).
    #[error(
        "{}:{line}: damaged record (checksum mismatch: altered, or from another run); refusing to resume",
        path.display()
    )]
    Damaged {
        /// The history file.
        path: PathBuf,
        /// Line number (1-based).
        line: usize,
    },
}

/// What a history is tied to: the mission and the program that wrote it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HistoryIdentity {
    /// FNV-1a 64 of the resolved mission TOML ([`Mission::to_toml_string`]), 16 hex digits.
    pub mission_fnv1a64: String,
    /// The program version (`CARGO_PKG_VERSION`).
    pub version: String,
}

impl HistoryIdentity {
    /// The identity of a run of `mission` by this program.
    pub fn of(mission: &Mission) -> Result<Self, HistoryError> {
        let mut h = Fnv1a64::new();
        h.bytes(mission.to_toml_string()?.as_bytes());
        Ok(HistoryIdentity {
            mission_fnv1a64: h.hex(),
            version: env!("CARGO_PKG_VERSION").to_string(),
        })
    }
    /// The prefix of every record's checksummed text.
    fn salt(&self) -> String {
        format!("{} {}\n", self.mission_fnv1a64, self.version)
    }
}

/// Format version of the header.
const FORMAT: u64 = 6;
/// Every line starts with this, then 16 hex digits and `",`.
const CRC_PREFIX: &str = "{\"crc\":\"";
/// Length of `{"crc":"<16 hex>",`.
const CRC_LEN: usize = CRC_PREFIX.len() + 16 + 2;

/// FNV-1a 64 of `salt` then `text`, as 16 hex digits.
fn checksum(salt: &str, text: &str) -> String {
    let mut h = Fnv1a64::new();
    h.bytes(salt.as_bytes());
    h.bytes(text.as_bytes());
    h.hex()
}

/// The line (with its newline) of JSON object `v` (not empty), checksummed with `salt`.
fn sealed(salt: &str, v: &serde_json::Value) -> String {
    let body = v.to_string();
    let crc = checksum(salt, &body);
    let rest = body.get(1..).unwrap_or("}");
    format!("{CRC_PREFIX}{crc}\",{rest}\n")
}

/// The checked JSON of one line (without its newline), or None if its checksum fails.
fn unsealed(salt: &str, line: &str) -> Option<serde_json::Value> {
    let crc = line.strip_prefix(CRC_PREFIX)?.get(..16)?;
    if line.get(CRC_PREFIX.len() + 16..CRC_LEN)? != "\"," {
        return None;
    }
    let body = format!("{{{}", line.get(CRC_LEN..)?);
    if checksum(salt, &body) != crc {
        return None;
    }
    serde_json::from_str(line).ok()
}

/// The header line of `id`.
fn header_line(id: &HistoryIdentity) -> String {
    sealed(
        "",
        &serde_json::json!({
            "type": "header",
            "format": FORMAT,
            "mission_fnv1a64": id.mission_fnv1a64,
            "version": id.version,
        }),
    )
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

/// Loads the evaluation records of a history file of the run `id` (a missing or empty file is
/// an empty history; an unterminated last line that does not verify, from an interrupted run,
/// is ignored).
pub fn load_history(
    path: &Path,
    id: &HistoryIdentity,
) -> Result<BTreeMap<Vec<u64>, Record>, HistoryError> {
    Ok(read_history(path, id)?.0)
}

/// The records and the verified lines (to keep) of a history file.
fn read_history(
    path: &Path,
    id: &HistoryIdentity,
) -> Result<(BTreeMap<Vec<u64>, Record>, String), HistoryError> {
    match std::fs::read_to_string(path) {
        Ok(text) => parse_history(path, &text, id),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok((BTreeMap::new(), String::new())),
        Err(source) => Err(HistoryError::Io {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// Parses the text of a history file (`path` for the messages) of the run `id`: its records
/// and its verified lines.
fn parse_history(
    path: &Path,
    text: &str,
    id: &HistoryIdentity,
) -> Result<(BTreeMap<Vec<u64>, Record>, String), HistoryError> {
    let mut memo = BTreeMap::new();
    let mut kept = String::new();
    let salt = id.salt();
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let n_lines = lines.len();
    for (n, raw) in lines.into_iter().enumerate() {
        let terminated = raw.ends_with('\n');
        let line = raw.strip_suffix('\n').unwrap_or(raw);
        let torn = !terminated && n + 1 == n_lines;
        if n == 0 {
            let header = unsealed("", line).filter(|v| v["type"] == "header");
            let Some(v) = header else {
                if torn {
                    break;
                }
                return Err(HistoryError::NoHeader {
                    path: path.to_path_buf(),
                });
            };
            let found = HistoryIdentity {
                mission_fnv1a64: v["mission_fnv1a64"].as_str().unwrap_or("?").to_string(),
                version: v["version"].as_str().unwrap_or("?").to_string(),
            };
            if v["format"] != FORMAT {
                return Err(HistoryError::OtherFormat {
                    path: path.to_path_buf(),
                    found: v["format"].to_string(),
                    expected: FORMAT,
                });
            }
            if found != *id {
                return Err(HistoryError::OtherMission {
                    path: path.to_path_buf(),
                    found,
                    expected: id.clone(),
                });
            }
            kept.push_str(line);
            kept.push('\n');
            continue;
        }
        let Some(v) = unsealed(&salt, line) else {
            if torn {
                break;
            }
            if serde_json::from_str::<serde_json::Value>(line).is_err() {
                return Err(HistoryError::NotJson {
                    path: path.to_path_buf(),
                    line: n + 1,
                });
            }
            return Err(HistoryError::Damaged {
                path: path.to_path_buf(),
                line: n + 1,
            });
        };
        kept.push_str(line);
        kept.push('\n');
        if v["type"] != "eval" {
            continue;
        }
        // Every element of x must parse (a dropped element would make a shorter, wrong key) and
        // `ok` must be present: anything else is a malformed record.
        let x: Option<Vec<f64>> = v["x"]
            .as_array()
            .and_then(|a| a.iter().map(unhex).collect::<Option<Vec<f64>>>())
            .filter(|x| x.len() == crate::design::param::N);
        let sizing = (|| {
            Some(SizingEnd {
                scale: unhex(&v["scale"])?,
                slope: unhex(&v["slope"])?,
                flights: u32::try_from(v["flights"].as_u64()?).ok()?,
                converged: v["sizing_converged"].as_bool()?,
                warm: v["warm"].as_bool()?,
            })
        })();
        let linearized = v["linearized"].as_bool();
        let (
            Some(x),
            Some(ok),
            Some(p),
            Some(q),
            Some(nm),
            Some(a),
            Some(sizing),
            Some(linearized),
        ) = (
            x,
            v["ok"].as_bool(),
            unhex(&v["payload_kg"]),
            unhex(&v["q_max_pa"]),
            unhex(&v["n_max"]),
            unhex(&v["alpha_max_deg"]),
            sizing,
            linearized,
        )
        else {
            return Err(HistoryError::Malformed {
                path: path.to_path_buf(),
                line: n + 1,
            });
        };
        memo.insert(
            key(&x),
            Record {
                ok,
                payload_kg: p,
                q_max_pa: q,
                n_max: nm,
                alpha_max_deg: a,
                sizing,
                linearized,
            },
        );
    }
    Ok((memo, kept))
}

/// Writes `text` to `path` atomically (a synced temporary file in the same directory renamed
/// over it; the temporary is removed on error).
fn replace_atomically(path: &Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension(format!("jsonl.tmp{}", std::process::id()));
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// The history writer (or none, for runs without a directory).
#[derive(Debug, Default)]
pub struct History {
    file: Option<(std::fs::File, PathBuf)>,
    salt: String,
}

impl History {
    /// No history file.
    pub fn none() -> Self {
        History::default()
    }

    /// Creates `dir` and opens `dir/history.jsonl` for the run `id`: a new file starting with
    /// its header, or with `resume` the existing one (verified, rewritten atomically with its
    /// verified lines), whose evaluation records are returned for the memo.
    pub fn open(
        dir: &Path,
        resume: bool,
        id: &HistoryIdentity,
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
        let (memo, mut kept) = if resume {
            read_history(&path, id)?
        } else {
            (BTreeMap::new(), String::new())
        };
        let file = if kept.is_empty() {
            // A new history: the header first (a fresh run, or a resume with nothing kept).
            let mut file = std::fs::File::create(&path).map_err(io)?;
            file.write_all(header_line(id).as_bytes()).map_err(io)?;
            file.flush().map_err(io)?;
            file
        } else {
            if !kept.ends_with('\n') {
                kept.push('\n');
            }
            replace_atomically(&path, &kept).map_err(io)?;
            std::fs::OpenOptions::new()
                .append(true)
                .open(&path)
                .map_err(io)?
        };
        Ok((
            History {
                file: Some((file, path)),
                salt: id.salt(),
            },
            memo,
        ))
    }

    /// Appends one checksummed line (one write, flushed).
    fn append(&mut self, line: &serde_json::Value) -> Result<(), HistoryError> {
        if let Some((h, path)) = self.file.as_mut() {
            let text = sealed(&self.salt, line);
            h.write_all(text.as_bytes())
                .and_then(|_| h.flush())
                .map_err(|source| HistoryError::Io {
                    path: path.clone(),
                    source,
                })?;
        }
        Ok(())
    }

    /// Appends the record of a new evaluation at scaled point `x`.
    pub fn append_eval(&mut self, x: &[f64], r: &Record) -> Result<(), HistoryError> {
        if self.file.is_none() {
            return Ok(());
        }
        let line = serde_json::json!({
            "type": "eval",
            "x": x.iter().map(|v| hex(*v)).collect::<Vec<_>>(),
            "ok": r.ok,
            "payload_kg": hex(r.payload_kg),
            "q_max_pa": hex(r.q_max_pa),
            "n_max": hex(r.n_max),
            "alpha_max_deg": hex(r.alpha_max_deg),
            "scale": hex(r.sizing.scale),
            "slope": hex(r.sizing.slope),
            "flights": r.sizing.flights,
            "sizing_converged": r.sizing.converged,
            "warm": r.sizing.warm,
            "linearized": r.linearized,
            "payload_kg_value": r.payload_kg,
        });
        self.append(&line)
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
    ) -> Result<(), HistoryError> {
        if self.file.is_none() {
            return Ok(());
        }
        let line = serde_json::json!({
            "type": "iteration", "iteration": iteration, "payload_kg": payload_kg,
            "max_violation": max_violation, "step": step, "evaluations": evaluations,
        });
        self.append(&line)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(mission: &str) -> HistoryIdentity {
        HistoryIdentity {
            mission_fnv1a64: mission.to_string(),
            version: "0.1.0".to_string(),
        }
    }

    #[test]
    fn sealed_lines_verify_and_any_changed_byte_or_salt_does_not() {
        let v = serde_json::json!({"type": "eval", "ok": true, "payload_kg": "40e49a6b5530271c"});
        let line = sealed("a", &v);
        assert!(line.starts_with("{\"crc\":\"") && line.ends_with("}\n"));
        let text = line.trim_end();
        let back = unsealed("a", text).unwrap();
        assert_eq!(back["payload_kg"], v["payload_kg"]);
        assert!(unsealed("b", text).is_none(), "another run's salt verified");
        let flipped = text.replacen("271c", "271d", 1);
        assert!(unsealed("a", &flipped).is_none(), "flipped record verified");
    }

    #[test]
    fn header_binds_the_history_to_its_identity() {
        let path = Path::new("h.jsonl");
        let text = header_line(&id("0123456789abcdef"));
        assert!(parse_history(path, &text, &id("0123456789abcdef")).is_ok());
        let e = parse_history(path, &text, &id("fedcba9876543210")).unwrap_err();
        assert!(e.to_string().contains("another mission"), "{e}");
        let e = parse_history(path, "{\"type\":\"eval\"}\n", &id("x")).unwrap_err();
        assert!(matches!(e, HistoryError::NoHeader { .. }), "{e}");
        // A torn (unterminated) last line is dropped, a terminated damaged one refused.
        let me = id("0123456789abcdef");
        let rec = sealed(&me.salt(), &serde_json::json!({"type": "iteration"}));
        let ok = format!("{text}{rec}{}", &rec[..rec.len() / 2]);
        let (_, kept) = parse_history(path, &ok, &me).unwrap();
        assert_eq!(kept, format!("{text}{rec}"));
        let bad = format!(
            "{text}{}\n",
            rec.trim_end().replacen("iteration", "iteratioN", 1)
        );
        let e = parse_history(path, &bad, &me).unwrap_err();
        assert!(matches!(e, HistoryError::Damaged { line: 2, .. }), "{e}");
    }

    #[test]
    fn an_older_format_is_refused_by_its_format_not_as_another_mission() {
        let path = Path::new("h.jsonl");
        let me = id("0123456789abcdef");
        let mut v = serde_json::json!({
            "type": "header",
            "format": 2,
            "mission_fnv1a64": me.mission_fnv1a64,
            "version": me.version,
        });
        let text = sealed("", &v);
        let e = parse_history(path, &text, &me).unwrap_err();
        assert!(
            matches!(e, HistoryError::OtherFormat { ref found, expected: FORMAT, .. } if found == "2"),
            "{e}"
        );
        assert!(e.to_string().contains("format 2"), "{e}");
        v["format"] = serde_json::json!(FORMAT);
        assert!(parse_history(path, &sealed("", &v), &me).is_ok());
    }
}
