//! A dataset in VPR-Bench's layout, for deep place-recognition pipelines.
//!
//! VPR-Bench (Zaffar et al., "VPR-Bench: An Open-Source Visual Place
//! Recognition Evaluation Framework with Quantifiable Viewpoint and
//! Illumination Invariance", IJCV 2021; its code at
//! `github.com/MubarizZaffar/VPR-Bench`) reads a dataset folder as its
//! `evaluate_vpr_techniques.py` and `performance_comparison.py` do:
//!
//! ```text
//! DIR/
//!   ref/0000000.jpg ...     the reference (map) images, JPEG: the code globs
//!                           `*.jpg` and sorts by the integer before the dot
//!   query/0000000.jpg ...   the query images, likewise
//!   ground_truth_new.npy    NumPy object array of shape (queries, 2): row q
//!                           is [q, [indices of the references that are a
//!                           correct match for query q]], read with
//!                           np.load(..., allow_pickle=True)
//! ```
//!
//! Beside those, for people and for other tools: `ref.csv` and `query.csv`
//! (index, the source frame, its lap, time and true pose, its location
//! label), `ground_truth.csv` (query, then the correct references separated
//! by spaces) and `placebench-export.json` (the rule that made the ground
//! truth, and the counts).
//!
//! The images are the unwarped panoramic rings (the width is the azimuth,
//! 360° from the robot's heading). The ground truth is a documented choice,
//! not VPR-Bench's (each of its datasets brings its own): a reference is a
//! correct match when its true position lies within a radius of the
//! query's ([`VprTruth::Within`]), or when it carries the same location
//! label ([`VprTruth::SameLocation`], for datasets without positions).
//!
//! `ground_truth_new.npy` is written as NumPy's own `np.save` writes an
//! object array (format 1.0, `|O`), its payload a pickle of protocol 2
//! (VPR-Bench runs under Python 2, which reads protocols up to 2; its
//! `helper_functions/pickle_protocol_change.py` says as much), naming
//! `numpy.core.multiarray._reconstruct`, which NumPy 1 and 2 both load.

use super::DatasetError;
use super::folder::{csv_err, csv_writer, num, write};
use super::target::{Target, remove_partial};
use crate::record::Recording;
use std::fmt::Write as _;
use std::fs;
use std::path::Path;

/// When a reference is a correct match for a query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VprTruth {
    /// Its true position lies within `metres` of the query's.
    Within {
        /// The radius, in metres.
        metres: f64,
    },
    /// It carries the same location label (`truth.location`).
    SameLocation,
}

/// How to write the export.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VprBenchOptions {
    /// The ground-truth rule.
    pub truth: VprTruth,
    /// JPEG quality, 1 ..= 100.
    pub quality: u8,
}

impl Default for VprBenchOptions {
    /// Within 1 m (about the spacing of the built-in worlds' location grid
    /// cells), JPEG quality 95.
    fn default() -> Self {
        VprBenchOptions {
            truth: VprTruth::Within { metres: 1.0 },
            quality: 95,
        }
    }
}

/// Frames of a recording taken as references or as queries.
#[derive(Clone, Copy, Debug)]
pub struct VprFrames<'a> {
    /// The recording.
    pub recording: &'a Recording,
    /// Indices into its frames, in the order the images are numbered.
    pub frames: &'a [usize],
}

/// What an export wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct VprSummary {
    /// Reference images.
    pub references: usize,
    /// Query images.
    pub queries: usize,
    /// Queries with no correct reference at all.
    pub queries_without_match: usize,
    /// Correct references per query, on average.
    pub matches_per_query: f64,
}

/// The correct references of each query under `truth`.
pub fn vpr_ground_truth(
    references: VprFrames<'_>,
    queries: VprFrames<'_>,
    truth: VprTruth,
) -> Vec<Vec<usize>> {
    queries
        .frames
        .iter()
        .map(|&q| {
            let qt = &queries.recording.frames[q].truth;
            references
                .frames
                .iter()
                .enumerate()
                .filter(|&(_, &r)| {
                    let rt = &references.recording.frames[r].truth;
                    match truth {
                        VprTruth::Within { metres } => rt.pose.distance_to(&qt.pose) <= metres,
                        VprTruth::SameLocation => rt.location == qt.location,
                    }
                })
                .map(|(i, _)| i)
                .collect()
        })
        .collect()
}

/// Write `references` and `queries` to the folder `out` in VPR-Bench's
/// layout (see the module docs), atomically: into `.NAME.partial-PID`
/// beside it, renamed into place when complete. An existing `out` is
/// replaced only when it is empty or an earlier export (holds
/// `placebench-export.json`).
///
/// Errors: a frame without a ring (named by recording frame number); a
/// radius that is not positive and finite; a quality outside 1 ..= 100;
/// `out` is something else; any write.
pub fn write_vpr_bench(
    out: &Path,
    references: VprFrames<'_>,
    queries: VprFrames<'_>,
    options: &VprBenchOptions,
) -> Result<VprSummary, DatasetError> {
    let invalid = |message: String| DatasetError::Parse {
        file: out.to_path_buf(),
        message,
    };
    if let VprTruth::Within { metres } = options.truth
        && !(metres.is_finite() && metres > 0.0)
    {
        return Err(invalid(format!(
            "the ground-truth radius {metres} m is not a positive number of metres"
        )));
    }
    if !(1..=100).contains(&options.quality) {
        return Err(invalid(format!(
            "JPEG quality {} is outside 1 ..= 100",
            options.quality
        )));
    }
    if references.frames.is_empty() || queries.frames.is_empty() {
        return Err(invalid(format!(
            "{} reference and {} query frames: VPR-Bench needs at least one of each",
            references.frames.len(),
            queries.frames.len()
        )));
    }
    for (what, set) in [("reference", &references), ("query", &queries)] {
        if let Some(&f) = set.frames.iter().find(|&&f| {
            set.recording
                .frames
                .get(f)
                .is_none_or(|x| x.observation.ring.is_none())
        }) {
            return Err(invalid(format!(
                "{what} frame {f} has no ring image (record with the camera on)"
            )));
        }
    }
    if out.exists() && out.is_dir() {
        let empty = fs::read_dir(out)
            .map_err(DatasetError::io(out))?
            .next()
            .is_none();
        if !empty && !out.join("placebench-export.json").is_file() {
            return Err(invalid(
                "exists and is neither empty nor an earlier export (no placebench-export.json); not overwriting it".into(),
            ));
        }
    }
    let target = Target::claim(out)?;
    let partial = target.partial().to_path_buf();
    let written = write_into(&partial, references, queries, options);
    match written {
        Ok(summary) => {
            target.commit().inspect_err(|_| remove_partial(&partial))?;
            Ok(summary)
        }
        Err(e) => {
            remove_partial(&partial);
            Err(e)
        }
    }
}

fn write_into(
    dir: &Path,
    references: VprFrames<'_>,
    queries: VprFrames<'_>,
    options: &VprBenchOptions,
) -> Result<VprSummary, DatasetError> {
    let truth = vpr_ground_truth(references, queries, options.truth);
    for (sub, set) in [("ref", &references), ("query", &queries)] {
        let folder = dir.join(sub);
        fs::create_dir_all(&folder).map_err(DatasetError::io(&folder))?;
        let table_path = dir.join(format!("{sub}.csv"));
        let mut table = csv_writer(&table_path)?;
        table
            .write_record([
                "index", "frame", "lap", "time", "x", "y", "heading", "location",
            ])
            .map_err(csv_err(&table_path))?;
        for (i, &f) in set.frames.iter().enumerate() {
            let frame = &set.recording.frames[f];
            let ring = frame.observation.ring.as_ref().expect("checked above");
            let path = folder.join(format!("{i:07}.jpg"));
            let jpeg = encode_jpeg(ring, options.quality).map_err(|e| DatasetError::Parse {
                file: path.clone(),
                message: format!("encoding frame {f}'s ring as JPEG: {e}"),
            })?;
            write(path, &jpeg)?;
            let p = frame.truth.pose;
            let lap = set.recording.extras.get(f).map_or(0, |e| e.lap);
            let location = set
                .recording
                .locations
                .names
                .get(frame.truth.location)
                .cloned()
                .unwrap_or_else(|| frame.truth.location.to_string());
            table
                .write_record([
                    i.to_string(),
                    f.to_string(),
                    lap.to_string(),
                    num(frame.observation.time),
                    num(p.x),
                    num(p.y),
                    num(p.heading),
                    location,
                ])
                .map_err(csv_err(&table_path))?;
        }
        table.flush().map_err(DatasetError::io(&table_path))?;
    }
    let rows: Vec<(usize, Vec<usize>)> = truth.iter().cloned().enumerate().collect();
    write(dir.join("ground_truth_new.npy"), &npy_ground_truth(&rows))?;
    let mut text = String::from("query,references\n");
    for (q, refs) in &rows {
        let refs: Vec<String> = refs.iter().map(|r| r.to_string()).collect();
        let _ = writeln!(text, "{q},{}", refs.join(" "));
    }
    write(dir.join("ground_truth.csv"), text.as_bytes())?;
    let without = truth.iter().filter(|t| t.is_empty()).count();
    let summary = VprSummary {
        references: references.frames.len(),
        queries: queries.frames.len(),
        queries_without_match: without,
        matches_per_query: truth.iter().map(Vec::len).sum::<usize>() as f64 / truth.len() as f64,
    };
    let rule = match options.truth {
        VprTruth::Within { metres } => {
            format!(
                "a reference is correct when its true position lies within {metres} m of the query's"
            )
        }
        VprTruth::SameLocation => {
            "a reference is correct when it carries the query's location label".to_string()
        }
    };
    let json = serde_json::json!({
        "format": "VPR-Bench (Zaffar et al., IJCV 2021): ref/, query/, ground_truth_new.npy",
        "software": format!("placebench {}", env!("CARGO_PKG_VERSION")),
        "ground_truth": rule,
        "images": "the unwarped panoramic rings, JPEG",
        "jpeg_quality": options.quality,
        "references": summary.references,
        "queries": summary.queries,
        "queries_without_match": summary.queries_without_match,
        "matches_per_query": summary.matches_per_query,
    });
    let json = serde_json::to_string_pretty(&json).expect("a JSON value serialises");
    write(
        dir.join("placebench-export.json"),
        format!("{json}\n").as_bytes(),
    )?;
    Ok(summary)
}

fn encode_jpeg(ring: &observations::Ring, quality: u8) -> Result<Vec<u8>, String> {
    let (w, h) = (ring.width, ring.height);
    let (w16, h16) = (
        u16::try_from(w).map_err(|_| format!("{w} pixels wide is beyond JPEG's 65,535"))?,
        u16::try_from(h).map_err(|_| format!("{h} pixels high is beyond JPEG's 65,535"))?,
    );
    let data: Vec<u8> = ring.pixels.iter().flatten().copied().collect();
    let mut out = Vec::new();
    let encoder = jpeg_encoder::Encoder::new(&mut out, quality);
    encoder
        .encode(&data, w16, h16, jpeg_encoder::ColorType::Rgb)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// `ground_truth_new.npy`: the rows `[query, [references]]` as NumPy's
/// `np.save` writes an object array of shape `(rows, 2)` (see the module
/// docs for the pickle protocol and the names it uses).
pub fn npy_ground_truth(rows: &[(usize, Vec<usize>)]) -> Vec<u8> {
    let mut p: Vec<u8> = vec![0x80, 2]; // PROTO 2
    let global = |p: &mut Vec<u8>, module: &str, name: &str| {
        p.push(b'c');
        p.extend_from_slice(module.as_bytes());
        p.push(b'\n');
        p.extend_from_slice(name.as_bytes());
        p.push(b'\n');
    };
    let unicode = |p: &mut Vec<u8>, s: &str| {
        p.push(b'X'); // BINUNICODE
        p.extend_from_slice(&(s.len() as u32).to_le_bytes());
        p.extend_from_slice(s.as_bytes());
    };
    let int = |p: &mut Vec<u8>, v: usize| {
        if v < 256 {
            p.extend_from_slice(&[b'K', v as u8]); // BININT1
        } else if v < 65_536 {
            p.push(b'M'); // BININT2
            p.extend_from_slice(&(v as u16).to_le_bytes());
        } else {
            p.push(b'J'); // BININT
            p.extend_from_slice(&(v as i32).to_le_bytes());
        }
    };
    // numpy.core.multiarray._reconstruct(numpy.ndarray, (0,), b"b")
    global(&mut p, "numpy.core.multiarray", "_reconstruct");
    global(&mut p, "numpy", "ndarray");
    int(&mut p, 0);
    p.push(0x85); // TUPLE1
    global(&mut p, "_codecs", "encode");
    unicode(&mut p, "b");
    unicode(&mut p, "latin1");
    p.extend_from_slice(&[0x86, b'R', 0x87, b'R']); // TUPLE2 REDUCE TUPLE3 REDUCE
    // The state: (1, (rows, 2), dtype("O8"), False, [items]).
    p.push(b'('); // MARK
    int(&mut p, 1);
    int(&mut p, rows.len());
    int(&mut p, 2);
    p.push(0x86); // TUPLE2
    global(&mut p, "numpy", "dtype");
    unicode(&mut p, "O8");
    p.extend_from_slice(&[0x89, 0x88, 0x87, b'R']); // False True TUPLE3 REDUCE
    // The dtype's state: (3, "|", None, None, None, -1, -1, 63).
    p.push(b'(');
    int(&mut p, 3);
    unicode(&mut p, "|");
    p.extend_from_slice(b"NNN");
    p.extend_from_slice(&[b'J', 0xff, 0xff, 0xff, 0xff, b'J', 0xff, 0xff, 0xff, 0xff]);
    int(&mut p, 63);
    p.extend_from_slice(b"tb"); // TUPLE BUILD
    p.push(0x89); // False: C order
    p.push(b']'); // EMPTY_LIST
    if !rows.is_empty() {
        p.push(b'(');
        for (q, refs) in rows {
            int(&mut p, *q);
            p.push(b']');
            if !refs.is_empty() {
                p.push(b'(');
                for &r in refs {
                    int(&mut p, r);
                }
                p.push(b'e'); // APPENDS
            }
        }
        p.push(b'e');
    }
    p.extend_from_slice(b"tb."); // TUPLE BUILD STOP
    let mut header = format!(
        "{{'descr': '|O', 'fortran_order': False, 'shape': ({}, 2), }}",
        rows.len()
    );
    // Padded with spaces to a multiple of 64 bytes with the 10 before it,
    // and ended by a newline, as NumPy pads it.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(&p);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pickle of the rows [[0, [0, 1]], [1, [1]]], written out by hand
    /// from NumPy 2.4's `pickle.dumps(array, protocol=2)` of that object
    /// array (its memo opcodes left out, its module named `numpy.core`),
    /// and checked to load in NumPy 2.4 as an array of shape (2, 2).
    const TWO_ROWS: &[u8] = b"\x80\x02cnumpy.core.multiarray\n_reconstruct\ncnumpy\nndarray\nK\x00\x85c_codecs\nencode\nX\x01\x00\x00\x00bX\x06\x00\x00\x00latin1\x86R\x87R(K\x01K\x02K\x02\x86cnumpy\ndtype\nX\x02\x00\x00\x00O8\x89\x88\x87R(K\x03X\x01\x00\x00\x00|NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK?tb\x89](K\x00](K\x00K\x01eK\x01]K\x01aetb.";

    #[test]
    fn the_ground_truth_is_numpys_object_array() {
        let bytes = npy_ground_truth(&[(0, vec![0, 1]), (1, vec![1])]);
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + len) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
        assert!(header.starts_with("{'descr': '|O', 'fortran_order': False, 'shape': (2, 2), }"));
        assert!(header.ends_with('\n'));
        // Python's pickler writes [1] as EMPTY_LIST, BININT1 1, APPEND; a
        // one-item APPENDS is the same list to the unpickler.
        let ours = &bytes[10 + len..];
        let expected: Vec<u8> = {
            let s = TWO_ROWS;
            let at = s.windows(5).position(|w| w == b"]K\x01ae").unwrap();
            [&s[..at], b"](K\x01ee", &s[at + 5..]].concat()
        };
        assert_eq!(ours, &expected[..]);
    }

    #[test]
    fn larger_indices_take_two_and_four_byte_integers() {
        let bytes = npy_ground_truth(&[(300, vec![70_000])]);
        let payload = &bytes[bytes.iter().position(|&b| b == 0x80).unwrap()..];
        assert!(
            payload.windows(3).any(|w| w == [b'M', 0x2c, 0x01]),
            "300 as BININT2"
        );
        assert!(
            payload
                .windows(5)
                .any(|w| w == [b'J', 0x70, 0x11, 0x01, 0x00]),
            "70,000 as BININT"
        );
    }
}
