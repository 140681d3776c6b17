//! The study's report, drawn from results alone: whatever produced the
//! results (the built-in study, a scenario file, a sweep), the same files.
//!
//! [`write()`] writes into a folder:
//! - `results.json`, every number, with the papers' values beside ours;
//!   `timings.json`, measured times (not deterministic, so kept apart);
//! - `index.html`, one self-contained page (inline CSS, no scripts, no
//!   network): what produced the results, the papers' tables beside ours
//!   with the computed agreements, every figure, and each scenario's
//!   recordings, summaries, confusion tables and plans ([`page`]);
//! - `figures/*.png`, drawn with plotters and the `worlds` crate's plans,
//!   text in the embedded Noto Sans ([`chart`], [`plan`]);
//! - `csv/*.csv`, one per table ([`tables`]).
//!
//! The same results and timings give the same bytes in every file. Each
//! file is written atomically (a temporary file, then a rename), the page
//! last, so it never links to a file not yet written; PNG and CSV files
//! of an earlier report in the same folder that this one does not make
//! are removed.
//!
//! ```no_run
//! # fn demo(results: &scenarios::study::StudyResults, timings: &scenarios::study::StudyTimings) {
//! let written = report::write(std::path::Path::new("placebench-out"), results, timings).unwrap();
//! println!("{}", written.index.display());
//! # }
//! ```

#![forbid(unsafe_code)]

pub mod chart;
pub mod files;
pub mod glyphs;
pub mod page;
pub mod plan;
pub mod tables;
pub mod text;

use scenarios::study::{StudyResults, StudyTimings};
use std::path::{Path, PathBuf};

/// What went wrong writing a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The results could not be serialised.
    #[error("cannot serialise {what}: {message}")]
    Serialise {
        /// What.
        what: &'static str,
        /// Why.
        message: String,
    },
    /// A figure could not be drawn.
    #[error("cannot draw {file}: {message}")]
    Draw {
        /// The figure's path in the report.
        file: String,
        /// Why.
        message: String,
    },
    /// A table could not be written as CSV.
    #[error("cannot write the table {file}: {message}")]
    Csv {
        /// The CSV's path in the report.
        file: String,
        /// Why.
        message: String,
    },
    /// The world a scenario's results carry does not read back.
    #[error("the world recorded in the results of scenario {scenario:?} does not read: {message}")]
    World {
        /// The scenario.
        scenario: String,
        /// Why.
        message: String,
    },
}

/// The files a report wrote.
#[derive(Clone, Debug)]
pub struct Written {
    /// `results.json`.
    pub results: PathBuf,
    /// `timings.json`.
    pub timings: PathBuf,
    /// `index.html`.
    pub index: PathBuf,
    /// The PNG figures, in the order the page shows them.
    pub figures: Vec<PathBuf>,
    /// The CSV tables.
    pub csv: Vec<PathBuf>,
}

/// Write `bytes` to `path` atomically: a temporary file beside it, then a rename.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let io = |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
    {
        std::fs::create_dir_all(parent).map_err(io)?;
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// Write the report of a study into `out`.
pub fn write(
    out: &Path,
    results: &StudyResults,
    timings: &StudyTimings,
) -> Result<Written, ReportError> {
    let json = |what, v: &dyn erased::Json| {
        v.to_json()
            .map_err(|message| ReportError::Serialise { what, message })
    };
    let results_path = out.join("results.json");
    write_atomically(&results_path, json("results", results)?.as_bytes())?;
    let timings_path = out.join("timings.json");
    write_atomically(&timings_path, json("timings", timings)?.as_bytes())?;

    let mut files = files::Files::default();
    let page = page::index(results, timings, &mut files)?;
    let mut figures = Vec::new();
    let mut csv = Vec::new();
    for (rel, bytes) in &files.list {
        let path = out.join(rel);
        write_atomically(&path, bytes)?;
        if rel.starts_with(files::FIGURES) {
            figures.push(path);
        } else {
            csv.push(path);
        }
    }
    remove_stale(out, files::FIGURES, "png", &figures)?;
    remove_stale(out, files::CSV, "csv", &csv)?;
    let index = out.join("index.html");
    write_atomically(&index, page.as_bytes())?;
    Ok(Written {
        results: results_path,
        timings: timings_path,
        index,
        figures,
        csv,
    })
}

/// Remove `*.ext` files of `out/dir` that this report did not write (an
/// earlier report's figures for scenarios no longer run).
fn remove_stale(out: &Path, dir: &str, ext: &str, keep: &[PathBuf]) -> Result<(), ReportError> {
    let folder = out.join(dir);
    let Ok(entries) = std::fs::read_dir(&folder) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == ext) && path.is_file() && !keep.contains(&path) {
            std::fs::remove_file(&path).map_err(|source| ReportError::Io {
                path: path.clone(),
                source,
            })?;
        }
    }
    Ok(())
}

mod erased {
    /// Pretty JSON of anything serialisable, behind a trait object.
    pub trait Json {
        fn to_json(&self) -> Result<String, String>;
    }
    impl<T: serde::Serialize> Json for T {
        fn to_json(&self) -> Result<String, String> {
            serde_json::to_string_pretty(self)
                .map(|mut s| {
                    s.push('\n');
                    s
                })
                .map_err(|e| e.to_string())
        }
    }
}
