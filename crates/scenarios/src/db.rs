//! A sweep's results in SQLite: one row per point, written as each point
//! finishes, in a schema any SQLite client can query.
//!
//! The database is in WAL mode and every point is one transaction, so a
//! sweep killed at any moment (`kill -9` included) leaves every finished
//! point whole and no half-written row; started again it skips the points
//! it has (key: the scenario's hash and the point's id).
//!
//! Tables (`placebench sweep` creates them; README "Sweeps" has example queries):
//! - `scenarios`: one row per scenario swept: `scenario_hash` (key), `name`,
//!   `paper`, `source`, `scenario_file` (the file as read), `scenario_json`
//!   (as run), `world`, `world_toml`, `points` (the grid's size);
//! - `tests`: one row per assignment, seed and test: `scenario_hash`,
//!   `assignment`, `seed`, `test`, `info_json` (the test's frames and stops,
//!   the seed's recordings, the location names; [`TestInfo`]);
//! - `points`: one row per point: `scenario_hash`, `point` (the two the
//!   key), `ordinal` (its place in the grid), `assignment` (`path=value,
//!   ...`), `assignment_index`, `sweep_json` (the assignment's values),
//!   `seed`, `test`, `test_index`, `recogniser` (its label),
//!   `recogniser_index`, `method`, `parameters` and `varied` (JSON), one
//!   REAL column per score ([`SCORE_COLUMNS`], NULL where it does not
//!   apply), the measured cost ([`COST_COLUMNS`], seconds; not
//!   deterministic), `result_json` (the whole
//!   [`RecogniserResult`]), `software` and `commit`.

use crate::results::{RecogniserResult, RecordingSummary, TestResult, Timing};
use rusqlite::{Connection, OptionalExtension, params};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

/// Every score a point's row has a column for, in column order: the names
/// of [`RecogniserResult::scores`].
pub const SCORE_COLUMNS: &[&str] = &[
    "responses_stored",
    "responses_used",
    "bytes_per_place",
    "u_cells",
    "u_cells_chance",
    "u_cells_corrected",
    "u_rooms",
    "u_rooms_chance",
    "u_rooms_corrected",
    "confident_correct",
    "confident_wrong",
    "uncertain",
    "confused",
    "average_confidence",
    "sigma_bar",
    "mean_max",
    "sigma_bar_chance",
    "sigma_bar_oracle",
    "aliases",
    "outliers",
];

/// The measured cost of a point, in seconds ([`Timing`]'s fields).
pub const COST_COLUMNS: &[&str] = &[
    "learn_s",
    "per_learned_frame_s",
    "per_response_s",
    "per_match_s",
];

/// What a database operation failed at.
#[derive(Debug, thiserror::Error)]
pub enum DbError {
    /// SQLite refused.
    #[error("{}: {what}: {source}", path.display())]
    Sqlite {
        /// The database file.
        path: PathBuf,
        /// What was being done.
        what: String,
        /// SQLite's error.
        source: rusqlite::Error,
    },
    /// A stored value does not read back.
    #[error("{}: {what}: {message}", path.display())]
    Corrupt {
        /// The database file.
        path: PathBuf,
        /// Where.
        what: String,
        /// Why.
        message: String,
    },
    /// Two databases hold one point with different results.
    #[error("{0}")]
    Conflict(Box<Conflict>),
    /// A file could not be moved into place.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// A point two databases hold with different results.
#[derive(Debug, thiserror::Error)]
#[error("point {point:?} of scenario {scenario} ({hash}) is in {} and in {} with different results ({differs}): these shards were not run from the same scenario and software", first.display(), second.display())]
pub struct Conflict {
    /// The scenario's name.
    pub scenario: String,
    /// Its hash.
    pub hash: String,
    /// The point's id.
    pub point: String,
    /// The database it was first met in.
    pub first: PathBuf,
    /// The other.
    pub second: PathBuf,
    /// Which column differs.
    pub differs: String,
}

/// One test of one seed of one assignment, for a report: the test's
/// result without recognisers, the seed's recordings, the location names.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestInfo {
    /// The test (its `recognisers` empty).
    pub test: TestResult,
    /// The seed's recordings.
    pub recordings: Vec<RecordingSummary>,
    /// Location names under the labelling.
    pub locations: Vec<String>,
    /// Cell names.
    pub cells: Vec<String>,
    /// Room names.
    pub rooms: Vec<String>,
}

/// A scenario row.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioRow {
    /// Its hash.
    pub hash: String,
    /// Its name.
    pub name: String,
    /// The paper it reproduces.
    pub paper: Option<String>,
    /// Where it came from.
    pub source: String,
    /// The file as read.
    pub scenario_file: String,
    /// The scenario as run (JSON).
    pub scenario_json: String,
    /// The world's name.
    pub world: String,
    /// The world (TOML).
    pub world_toml: String,
    /// The number of points of the whole grid.
    pub points: usize,
}

/// A point's row.
#[derive(Clone, Debug, PartialEq)]
pub struct PointRow {
    /// Its id.
    pub point: String,
    /// Its place in the grid.
    pub ordinal: usize,
    /// Its assignment's label.
    pub assignment: String,
    /// Its assignment's index.
    pub assignment_index: usize,
    /// The assignment's values (JSON).
    pub sweep_json: String,
    /// The seed.
    pub seed: u64,
    /// The test's name.
    pub test: String,
    /// The test's index.
    pub test_index: usize,
    /// The recogniser's index.
    pub recogniser_index: usize,
    /// The result.
    pub result: RecogniserResult,
    /// The measured cost.
    pub timing: Timing,
}

/// An open results database.
pub struct Db {
    conn: Connection,
    path: PathBuf,
}

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS scenarios (
    scenario_hash TEXT PRIMARY KEY,
    name TEXT NOT NULL,
    paper TEXT,
    source TEXT NOT NULL,
    scenario_file TEXT NOT NULL,
    scenario_json TEXT NOT NULL,
    world TEXT NOT NULL,
    world_toml TEXT NOT NULL,
    points INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS tests (
    scenario_hash TEXT NOT NULL,
    assignment TEXT NOT NULL,
    seed INTEGER NOT NULL,
    test TEXT NOT NULL,
    info_json TEXT NOT NULL,
    PRIMARY KEY (scenario_hash, assignment, seed, test)
);
";

fn points_schema() -> String {
    let scores: String = SCORE_COLUMNS
        .iter()
        .chain(COST_COLUMNS)
        .map(|c| format!("    {c} REAL,\n"))
        .collect();
    format!(
        "CREATE TABLE IF NOT EXISTS points (
    scenario_hash TEXT NOT NULL,
    point TEXT NOT NULL,
    ordinal INTEGER NOT NULL,
    assignment TEXT NOT NULL,
    assignment_index INTEGER NOT NULL,
    sweep_json TEXT NOT NULL,
    seed INTEGER NOT NULL,
    test TEXT NOT NULL,
    test_index INTEGER NOT NULL,
    recogniser TEXT NOT NULL,
    recogniser_index INTEGER NOT NULL,
    method TEXT NOT NULL,
    parameters TEXT NOT NULL,
    varied TEXT NOT NULL,
{scores}    result_json TEXT NOT NULL,
    software TEXT NOT NULL,
    [commit] TEXT,
    PRIMARY KEY (scenario_hash, point)
);"
    )
}

/// The first columns of a `points` row: what the point is, before its
/// scores, costs and results.
const POINT_KEY_COLUMNS: &[&str] = &[
    "scenario_hash",
    "point",
    "ordinal",
    "assignment",
    "assignment_index",
    "sweep_json",
    "seed",
    "test",
    "test_index",
    "recogniser",
    "recogniser_index",
    "method",
    "parameters",
    "varied",
];

/// The columns of `points` that are a function of the scenario alone (not
/// the measured cost, software or commit): what resuming and merging compare.
pub fn deterministic_columns() -> Vec<&'static str> {
    let mut c = POINT_KEY_COLUMNS.to_vec();
    c.extend_from_slice(SCORE_COLUMNS);
    c.push("result_json");
    c
}

fn json<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).expect("results are plain data and always serialise")
}

impl Db {
    /// Open (creating if need be) the database at `path`, in WAL mode.
    pub fn open(path: &Path) -> Result<Db, DbError> {
        let e = |what: &str| {
            let path = path.to_path_buf();
            let what = what.to_string();
            move |source| DbError::Sqlite {
                path: path.clone(),
                what: what.clone(),
                source,
            }
        };
        let conn = Connection::open(path).map_err(e("opening"))?;
        conn.busy_timeout(std::time::Duration::from_secs(30))
            .map_err(e("setting the busy timeout"))?;
        let mode: String = conn
            .query_row("PRAGMA journal_mode = WAL", [], |r| r.get(0))
            .map_err(e("setting WAL mode"))?;
        if !mode.eq_ignore_ascii_case("wal") {
            return Err(DbError::Corrupt {
                path: path.to_path_buf(),
                what: "setting WAL mode".into(),
                message: format!("the journal mode stays {mode:?}"),
            });
        }
        // In WAL mode NORMAL is safe against a killed process (only a lost
        // power supply can lose the last commits, never corrupt).
        // A checkpoint copies the log into the database and syncs both (two
        // fsyncs, a few milliseconds each here, most of a sweep's SQLite
        // time at SQLite's default of one every 1,000 pages). One every
        // 10,000 pages (about 40 MB of log; about 1,500 points of the
        // Werner sweep) keeps the log bounded and checkpoints rare; it
        // changes nothing of what survives a kill.
        conn.execute_batch("PRAGMA synchronous = NORMAL; PRAGMA wal_autocheckpoint = 10000;")
            .map_err(e("setting synchronous"))?;
        conn.execute_batch(SCHEMA)
            .map_err(e("creating the tables"))?;
        conn.execute_batch(&points_schema())
            .map_err(e("creating the points table"))?;
        Ok(Db {
            conn,
            path: path.to_path_buf(),
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn err(&self, what: impl Into<String>) -> impl Fn(rusqlite::Error) -> DbError + '_ {
        let what = what.into();
        move |source| DbError::Sqlite {
            path: self.path.clone(),
            what: what.clone(),
            source,
        }
    }

    /// Record the scenario of a sweep (once; later calls keep the first).
    pub fn put_scenario(&self, row: &ScenarioRow) -> Result<(), DbError> {
        self.conn
            .execute(
                "INSERT OR IGNORE INTO scenarios VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
                params![
                    row.hash,
                    row.name,
                    row.paper,
                    row.source,
                    row.scenario_file,
                    row.scenario_json,
                    row.world,
                    row.world_toml,
                    row.points as i64
                ],
            )
            .map_err(self.err(format!("recording scenario {}", row.name)))?;
        Ok(())
    }

    /// Every scenario, by hash.
    pub fn scenarios(&self) -> Result<Vec<ScenarioRow>, DbError> {
        let mut q = self
            .conn
            .prepare("SELECT scenario_hash, name, paper, source, scenario_file, scenario_json, world, world_toml, points FROM scenarios ORDER BY name, scenario_hash")
            .map_err(self.err("reading scenarios"))?;
        let rows = q
            .query_map([], |r| {
                Ok(ScenarioRow {
                    hash: r.get(0)?,
                    name: r.get(1)?,
                    paper: r.get(2)?,
                    source: r.get(3)?,
                    scenario_file: r.get(4)?,
                    scenario_json: r.get(5)?,
                    world: r.get(6)?,
                    world_toml: r.get(7)?,
                    points: r.get::<_, i64>(8)? as usize,
                })
            })
            .map_err(self.err("reading scenarios"))?;
        rows.collect::<Result<_, _>>()
            .map_err(self.err("reading scenarios"))
    }

    /// The tests of scenario `hash`: `(assignment, seed, test) → info`.
    pub fn tests(&self, hash: &str) -> Result<BTreeMap<(String, u64, String), TestInfo>, DbError> {
        let mut q = self
            .conn
            .prepare("SELECT assignment, seed, test, info_json FROM tests WHERE scenario_hash = ?1")
            .map_err(self.err("reading tests"))?;
        let rows: Vec<(String, i64, String, String)> = q
            .query_map([hash], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
            .map_err(self.err("reading tests"))?
            .collect::<Result<_, _>>()
            .map_err(self.err("reading tests"))?;
        let mut out = BTreeMap::new();
        for (a, seed, t, info) in rows {
            let info: TestInfo = serde_json::from_str(&info).map_err(|e| DbError::Corrupt {
                path: self.path.clone(),
                what: format!("tests row ({a:?}, seed {seed}, {t:?}) info_json"),
                message: e.to_string(),
            })?;
            out.insert((a, seed as u64, t), info);
        }
        Ok(out)
    }

    /// The ids of the points of scenario `hash` already stored.
    pub fn finished(&self, hash: &str) -> Result<HashSet<String>, DbError> {
        let mut q = self
            .conn
            .prepare("SELECT point FROM points WHERE scenario_hash = ?1")
            .map_err(self.err("reading finished points"))?;
        let ids = q
            .query_map([hash], |r| r.get::<_, String>(0))
            .map_err(self.err("reading finished points"))?;
        ids.collect::<Result<_, _>>()
            .map_err(self.err("reading finished points"))
    }

    /// The N_R a stored point's recogniser stores, if the point is stored.
    pub fn responses_stored(&self, hash: &str, point: &str) -> Result<Option<usize>, DbError> {
        self.conn
            .query_row(
                "SELECT responses_stored FROM points WHERE scenario_hash = ?1 AND point = ?2",
                [hash, point],
                |r| r.get::<_, f64>(0),
            )
            .optional()
            .map(|v| v.map(|v| v as usize))
            .map_err(self.err(format!("reading point {point:?}")))
    }

    /// Store one finished point whose row was prepared beforehand (see
    /// [`PreparedPoint`]), in one transaction.
    pub fn put_prepared(&mut self, point: &PreparedPoint) -> Result<(), DbError> {
        let path = self.path.clone();
        let e = |source| DbError::Sqlite {
            path: path.clone(),
            what: format!("storing point {:?}", point.point),
            source,
        };
        let tx = self.conn.transaction().map_err(e)?;
        insert_prepared(&tx, point).map_err(e)?;
        tx.commit().map_err(e)
    }

    /// Every point of scenario `hash`, in grid order.
    pub fn points(&self, hash: &str) -> Result<Vec<PointRow>, DbError> {
        let mut cost = String::new();
        for c in COST_COLUMNS {
            cost.push_str(", ");
            cost.push_str(c);
        }
        let mut q = self
            .conn
            .prepare(&format!("SELECT point, ordinal, assignment, assignment_index, sweep_json, seed, test, test_index, recogniser_index, result_json{cost} FROM points WHERE scenario_hash = ?1 ORDER BY ordinal"))
            .map_err(self.err("reading points"))?;
        type Raw = (
            String,
            i64,
            String,
            i64,
            String,
            i64,
            String,
            i64,
            i64,
            String,
            [f64; 4],
        );
        let raw: Vec<Raw> = q
            .query_map([hash], |r| {
                Ok((
                    r.get(0)?,
                    r.get(1)?,
                    r.get(2)?,
                    r.get(3)?,
                    r.get(4)?,
                    r.get(5)?,
                    r.get(6)?,
                    r.get(7)?,
                    r.get(8)?,
                    r.get(9)?,
                    [r.get(10)?, r.get(11)?, r.get(12)?, r.get(13)?],
                ))
            })
            .map_err(self.err("reading points"))?
            .collect::<Result<_, _>>()
            .map_err(self.err("reading points"))?;
        let mut out = Vec::with_capacity(raw.len());
        for (point, ordinal, assignment, ai, sweep_json, seed, test, ti, ri, result, c) in raw {
            let result: RecogniserResult =
                serde_json::from_str(&result).map_err(|e| DbError::Corrupt {
                    path: self.path.clone(),
                    what: format!("point {point:?} result_json"),
                    message: e.to_string(),
                })?;
            let timing = Timing {
                scenario: String::new(),
                seed: seed as u64,
                test: test.clone(),
                label: result.label.clone(),
                learn_s: c[0],
                per_learned_frame_s: c[1],
                per_response_s: c[2],
                per_match_s: c[3],
                responses_stored: result.responses_stored,
            };
            out.push(PointRow {
                point,
                ordinal: ordinal as usize,
                assignment,
                assignment_index: ai as usize,
                sweep_json,
                seed: seed as u64,
                test,
                test_index: ti as usize,
                recogniser_index: ri as usize,
                result,
                timing,
            });
        }
        Ok(out)
    }
}

/// A point's row as the values of its columns, ready to insert: the
/// results serialised to JSON and every column filled. Preparing it takes
/// most of the time a stored point costs (the JSON of every response), so a
/// sweep prepares rows on its worker threads and holds the database only to
/// insert and commit.
///
/// The row of the point's test (what the test's recordings and labels
/// were) goes in the same transaction, once per test: a point is never
/// stored without its test.
#[derive(Clone, Debug)]
pub struct PreparedPoint {
    point: String,
    values: Vec<rusqlite::types::Value>,
    test: std::sync::Arc<PreparedTest>,
}

impl PreparedPoint {
    /// The row of `row`, a point of scenario `hash` in the test `test`.
    pub fn new(hash: &str, row: &PointRow, test: std::sync::Arc<PreparedTest>) -> PreparedPoint {
        PreparedPoint {
            point: row.point.clone(),
            values: point_values(hash, row),
            test,
        }
    }
}

/// A test's row (see [`TestInfo`]), serialised once for all its points.
#[derive(Clone, Debug)]
pub struct PreparedTest {
    hash: String,
    assignment: String,
    seed: i64,
    test: String,
    info_json: String,
}

impl PreparedTest {
    /// The row of test `info` of scenario `hash`, run for `assignment` and `seed`.
    pub fn new(hash: &str, assignment: &str, seed: u64, info: &TestInfo) -> PreparedTest {
        PreparedTest {
            hash: hash.to_string(),
            assignment: assignment.to_string(),
            seed: seed as i64,
            test: info.test.name.clone(),
            info_json: json(info),
        }
    }
}

/// The columns of a point's row, in the order [`point_values`] fills them.
fn point_columns() -> Vec<&'static str> {
    let mut columns = POINT_KEY_COLUMNS.to_vec();
    columns.extend_from_slice(SCORE_COLUMNS);
    columns.extend_from_slice(COST_COLUMNS);
    columns.extend_from_slice(&["result_json", "software", "[commit]"]);
    columns
}

/// The values of a point's row, column by column (see [`point_columns`]).
fn point_values(hash: &str, row: &PointRow) -> Vec<rusqlite::types::Value> {
    let scores = row.result.scores();
    let mut values: Vec<rusqlite::types::Value> = vec![
        hash.to_string().into(),
        row.point.clone().into(),
        (row.ordinal as i64).into(),
        row.assignment.clone().into(),
        (row.assignment_index as i64).into(),
        row.sweep_json.clone().into(),
        (row.seed as i64).into(),
        row.test.clone().into(),
        (row.test_index as i64).into(),
        row.result.label.clone().into(),
        (row.recogniser_index as i64).into(),
        row.result.method.clone().into(),
        json(&row.result.parameters).into(),
        json(&row.result.varied).into(),
    ];
    for c in SCORE_COLUMNS {
        values.push(match scores.get(*c) {
            Some(v) => (*v).into(),
            None => rusqlite::types::Value::Null,
        });
    }
    let t = &row.timing;
    for v in [
        t.learn_s,
        t.per_learned_frame_s,
        t.per_response_s,
        t.per_match_s,
    ] {
        values.push(v.into());
    }
    values.push(json(&row.result).into());
    values.push(format!("placebench {}", env!("CARGO_PKG_VERSION")).into());
    values.push(match option_env!("PLACEBENCH_COMMIT") {
        Some(c) => c.to_string().into(),
        None => rusqlite::types::Value::Null,
    });
    values
}

fn insert_prepared(tx: &Connection, point: &PreparedPoint) -> Result<(), rusqlite::Error> {
    static INSERT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    let sql = INSERT.get_or_init(|| {
        let columns = point_columns();
        let marks: Vec<String> = (1..=columns.len()).map(|i| format!("?{i}")).collect();
        format!(
            "INSERT INTO points ({}) VALUES ({})",
            columns.join(", "),
            marks.join(", ")
        )
    });
    // The statements are compiled once per connection and reused.
    let t = &point.test;
    tx.prepare_cached("INSERT OR IGNORE INTO tests VALUES (?1, ?2, ?3, ?4, ?5)")?
        .execute(params![t.hash, t.assignment, t.seed, t.test, t.info_json])?;
    let mut statement = tx.prepare_cached(sql)?;
    statement.execute(rusqlite::params_from_iter(point.values.iter()))?;
    Ok(())
}

/// Every row of `points` in `path`, deterministic columns only, as text,
/// sorted by key: what two runs of one sweep must agree on.
pub fn deterministic_rows(path: &Path) -> Result<Vec<Vec<String>>, DbError> {
    let db = Db::open(path)?;
    let columns = deterministic_columns();
    let select: Vec<String> = columns.iter().map(|c| format!("quote({c})")).collect();
    let mut q = db
        .conn
        .prepare(&format!(
            "SELECT {} FROM points ORDER BY scenario_hash, point",
            select.join(", ")
        ))
        .map_err(db.err("reading points"))?;
    let n = columns.len();
    let rows = q
        .query_map([], |r| (0..n).map(|i| r.get::<_, String>(i)).collect())
        .map_err(db.err("reading points"))?;
    rows.collect::<Result<_, _>>()
        .map_err(db.err("reading points"))
}

/// What a merge did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Merged {
    /// Points written.
    pub points: usize,
    /// Points met twice with identical results (kept once).
    pub duplicates: usize,
    /// Scenarios.
    pub scenarios: usize,
}

/// Merge the databases `inputs` into a new database `out` (written beside
/// it under a temporary name and renamed into place when whole). A point
/// met twice with the same results is kept once; with different results it
/// is an error naming the point and both files.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<Merged, DbError> {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "merged.sqlite".into());
    let tmp = out.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    let cleanup = |tmp: &Path| {
        for suffix in ["", "-wal", "-shm"] {
            let _ = std::fs::remove_file(format!("{}{suffix}", tmp.display()));
        }
    };
    cleanup(&tmp);
    let result = merge_into(inputs, &tmp);
    match result {
        Ok(m) => {
            std::fs::rename(&tmp, out).map_err(|source| {
                cleanup(&tmp);
                DbError::Io {
                    path: out.to_path_buf(),
                    source,
                }
            })?;
            cleanup(&tmp);
            Ok(m)
        }
        Err(e) => {
            cleanup(&tmp);
            Err(e)
        }
    }
}

fn merge_into(inputs: &[PathBuf], tmp: &Path) -> Result<Merged, DbError> {
    let target = Db::open(tmp)?;
    let mut merged = Merged {
        points: 0,
        duplicates: 0,
        scenarios: 0,
    };
    let mut first_seen: BTreeMap<String, PathBuf> = BTreeMap::new();
    for input in inputs {
        if !input.is_file() {
            return Err(DbError::Io {
                path: input.clone(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such database"),
            });
        }
        // Opened once on its own: creates nothing in a database of ours,
        // and refuses a file that is not one.
        drop(Db::open(input)?);
        let e = |what: String| {
            move |source| DbError::Sqlite {
                path: input.clone(),
                what,
                source,
            }
        };
        let c = &target.conn;
        c.execute(
            "ATTACH DATABASE ?1 AS src",
            [input.to_string_lossy().as_ref()],
        )
        .map_err(e("attaching".into()))?;
        let outcome = (|| -> Result<(), DbError> {
            c.execute_batch("BEGIN")
                .map_err(e("starting the merge".into()))?;
            // Rows are copied as stored, value for value: a point's
            // numbers are never re-parsed on the way.
            let conflict: Option<(String, String, String, String)> = c
                .query_row(
                    "SELECT a.scenario_hash, s.name, a.point, CASE WHEN a.result_json != b.result_json THEN 'result_json' ELSE 'scores' END
                     FROM src.points a JOIN main.points b USING (scenario_hash, point)
                     LEFT JOIN src.scenarios s USING (scenario_hash)
                     WHERE a.result_json != b.result_json LIMIT 1",
                    [],
                    |r| Ok((r.get(0)?, r.get::<_, Option<String>>(1)?.unwrap_or_default(), r.get(2)?, r.get(3)?)),
                )
                .optional()
                .map_err(e("comparing points".into()))?;
            if let Some((hash, scenario, point, differs)) = conflict {
                return Err(DbError::Conflict(Box::new(Conflict {
                    first: first_seen
                        .get(&format!("{hash}\u{0}{point}"))
                        .cloned()
                        .unwrap_or_else(|| PathBuf::from("an earlier input")),
                    scenario,
                    hash,
                    point,
                    second: input.clone(),
                    differs,
                })));
            }
            let test_conflict: Option<(String, String, i64, String)> = c
                .query_row(
                    "SELECT a.scenario_hash, a.assignment, a.seed, a.test FROM src.tests a JOIN main.tests b USING (scenario_hash, assignment, seed, test) WHERE a.info_json != b.info_json LIMIT 1",
                    [],
                    |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)),
                )
                .optional()
                .map_err(e("comparing tests".into()))?;
            if let Some((hash, a, seed, t)) = test_conflict {
                return Err(DbError::Conflict(Box::new(Conflict {
                    scenario: String::new(),
                    hash,
                    point: format!("test {t:?} of seed {seed} [{a}]"),
                    first: PathBuf::from("an earlier input"),
                    second: input.clone(),
                    differs: "info_json".into(),
                })));
            }
            let duplicates: i64 = c
                .query_row(
                    "SELECT count(*) FROM src.points a JOIN main.points b USING (scenario_hash, point)",
                    [],
                    |r| r.get(0),
                )
                .map_err(e("counting duplicates".into()))?;
            merged.duplicates += duplicates as usize;
            {
                let mut q = c
                    .prepare("SELECT a.scenario_hash, a.point FROM src.points a LEFT JOIN main.points b USING (scenario_hash, point) WHERE b.point IS NULL")
                    .map_err(e("listing points".into()))?;
                let new: Vec<(String, String)> = q
                    .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
                    .map_err(e("listing points".into()))?
                    .collect::<Result<_, _>>()
                    .map_err(e("listing points".into()))?;
                merged.points += new.len();
                for (h, p) in new {
                    first_seen.insert(format!("{h}\u{0}{p}"), input.clone());
                }
            }
            merged.scenarios += c
                .execute(
                    "INSERT OR IGNORE INTO main.scenarios SELECT * FROM src.scenarios",
                    [],
                )
                .map_err(e("merging scenarios".into()))?;
            c.execute(
                "INSERT OR IGNORE INTO main.tests SELECT * FROM src.tests",
                [],
            )
            .map_err(e("merging tests".into()))?;
            c.execute(
                "INSERT OR IGNORE INTO main.points SELECT * FROM src.points",
                [],
            )
            .map_err(e("merging points".into()))?;
            c.execute_batch("COMMIT")
                .map_err(e("committing the merge".into()))?;
            Ok(())
        })();
        if outcome.is_err() {
            let _ = c.execute_batch("ROLLBACK");
        }
        let _ = c.execute_batch("DETACH DATABASE src");
        outcome?;
    }
    // Fold the write-ahead log into the file so the rename moves it whole.
    target
        .conn
        .execute_batch("PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode = DELETE;")
        .map_err(|source| DbError::Sqlite {
            path: tmp.to_path_buf(),
            what: "checkpointing".into(),
            source,
        })?;
    drop(target);
    Ok(merged)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_score_has_a_column() {
        // A result with every optional score present.
        let r = RecogniserResult {
            label: "x".into(),
            method: "m".into(),
            parameters: serde_json::json!({}),
            varied: BTreeMap::new(),
            calibration: None,
            responses_stored: 1,
            responses_used: 1,
            bytes_per_place: Some(1.0),
            unanswered: 0,
            uncertainty_cells: Some(crate::results::UncertaintyScore {
                u: 0.5,
                chance: 0.1,
                chance_sd: 0.0,
                corrected: 0.4,
                frames: 1,
                locations: 1,
            }),
            uncertainty_rooms: None,
            classification: Some(crate::results::ClassificationTable {
                confident_correct: 0.0,
                confident_wrong: 0.0,
                uncertain_location: 0.0,
                uncertain_transition: 0.0,
                confused_location: 0.0,
                confused_transition: 0.0,
                average_confidence: 0.0,
                transition_frames: 0,
                confident_wrong_transition: 0.0,
            }),
            werner: None,
            confusion: None,
        };
        for name in r.scores().keys() {
            assert!(
                SCORE_COLUMNS.contains(&name.as_str()),
                "{name} has no column"
            );
        }
        for name in [
            "sigma_bar",
            "mean_max",
            "sigma_bar_chance",
            "sigma_bar_oracle",
            "aliases",
            "outliers",
            "u_rooms",
            "u_rooms_chance",
            "u_rooms_corrected",
        ] {
            assert!(SCORE_COLUMNS.contains(&name));
        }
    }
}
