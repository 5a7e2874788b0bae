//! Run-time loading of the `tables/` data sets into the kernel's own table types.
//!
//! The files are parsed by `guidance_core::table_text::parse_table` — the same parser the kernel's
//! build script uses — so a file loaded here and the compiled-in constant are the same bits (a
//! test checks it). Errors name the file, line and column and say what was expected.

use guidance_core::model::{AeroTable, EngineTable, OnboardTables};
use guidance_core::table_text::{parse_table, ParseError};
use std::path::{Path, PathBuf};

/// Header names of the aerodynamic table.
pub const AERO_COLUMNS: [&str; 6] = ["mach", "cd0", "cl0", "ckk", "cla_per_deg", "cla0"];
/// Header names of an air-breathing engine table.
pub const ENGINE_COLUMNS: [&str; 3] = ["mach", "ct", "isp_s"];

/// A table file that could not be loaded.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TableFileError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// File.
        file: PathBuf,
        /// OS message.
        message: String,
    },
    /// The text is malformed or exceeds the capacity.
    #[error("{file}:{}", .error)]
    Parse {
        /// File.
        file: PathBuf,
        /// Position and reason.
        error: ParseError,
    },
}

fn read(path: &Path) -> Result<String, TableFileError> {
    std::fs::read_to_string(path).map_err(|e| TableFileError::Io {
        file: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Load the aerodynamic table file.
pub fn load_aero(path: &Path) -> Result<AeroTable, TableFileError> {
    let text = read(path)?;
    parse_table(&text, &AERO_COLUMNS).map_err(|error| TableFileError::Parse {
        file: path.to_path_buf(),
        error,
    })
}

/// Load an air-breathing engine table file.
pub fn load_engine(path: &Path) -> Result<EngineTable, TableFileError> {
    let text = read(path)?;
    parse_table(&text, &ENGINE_COLUMNS).map_err(|error| TableFileError::Parse {
        file: path.to_path_buf(),
        error,
    })
}

/// Load the three reference tables from a directory laid out like `tables/`.
pub fn load_dir(dir: &Path) -> Result<OnboardTables, TableFileError> {
    Ok(OnboardTables::new(
        load_aero(&dir.join("aero_lifting_body.csv"))?,
        load_engine(&dir.join("turboramjet.csv"))?,
        load_engine(&dir.join("ramscramjet.csv"))?,
    ))
}

/// Scale the value columns `cols` (0-based among the value columns) of `table` by `factor` [-];
/// on the (impossible for finite inputs) rejection of the scaled table, the table is returned
/// unscaled.
pub fn scale_column<const C: usize>(
    table: &guidance_core::table::Table1<16, C>,
    cols: &[usize],
    factor: f64,
) -> guidance_core::table::Table1<16, C> {
    let rows: Vec<[f64; C]> = table
        .rows()
        .iter()
        .map(|r| {
            let mut r = *r;
            for &c in cols {
                if let Some(v) = r.get_mut(c) {
                    *v *= factor;
                }
            }
            r
        })
        .collect();
    match guidance_core::table::Table1::new(table.breakpoints(), &rows) {
        Ok(t) => t,
        // Scaling finite values by a validated finite factor keeps a valid table.
        Err(_) => table.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables")
    }

    #[test]
    fn files_equal_compiled_in_tables_bit_for_bit() {
        let t = load_dir(&dir()).unwrap();
        assert_eq!(t.aero, guidance_core::reference::aero().unwrap());
        assert_eq!(
            t.turboramjet,
            guidance_core::reference::turboramjet().unwrap()
        );
        assert_eq!(
            t.ramscramjet,
            guidance_core::reference::ramscramjet().unwrap()
        );
    }

    #[test]
    fn malformed_file_names_file_line_and_column() {
        let tmp = std::env::temp_dir().join(format!("ssto_bad_table_{}.csv", std::process::id()));
        std::fs::write(&tmp, "# c\nmach,ct,isp_s\n0.5,1.0,3000\n1.0,abc,3000\n").unwrap();
        let e = load_engine(&tmp).unwrap_err().to_string();
        std::fs::remove_file(&tmp).ok();
        assert!(e.contains("ssto_bad_table_"), "{e}");
        assert!(e.contains("line 4, column 5"), "{e}");
        assert!(e.contains("expected a decimal number"), "{e}");
    }

    #[test]
    fn oversize_file_is_a_capacity_error() {
        let tmp = std::env::temp_dir().join(format!("ssto_big_table_{}.csv", std::process::id()));
        let mut s = String::from("mach,ct,isp_s\n");
        for i in 0..20 {
            s.push_str(&format!("{i},1,1\n"));
        }
        std::fs::write(&tmp, s).unwrap();
        let e = load_engine(&tmp).unwrap_err().to_string();
        std::fs::remove_file(&tmp).ok();
        assert!(e.contains("capacity of 16"), "{e}");
    }
}
