//! Occupancy histogram matching (OHM), the new landmark recogniser of Duckett
//! & Nehmzow (AAAI 2000, section "New System: Occupancy Histogram Matching").
//!
//! What the paper specifies, and we implement:
//! - the map is "a list of places added at 1.5 m intervals"; at each, the
//!   local occupancy grid of the scan (64 × 64 cells of 15 cm,
//!   [`crate::sonar::occupancy`]) is reduced to "a pair of histograms (one in x
//!   direction, and one in y direction)": for each of the 64 columns, and
//!   for each of the 64 rows, the numbers of occupied, empty and unknown
//!   cells ([`OccupancyHistograms`]); the grid itself is not stored;
//! - matching two histograms `T^a`, `T^b`:
//!   `Match(T^a, T^b) = Σ_j min(O^a_j, O^b_j) + min(E^a_j, E^b_j) + min(U^a_j, U^b_j)`,
//!   "the stored histogram is kept stationary and the recognition histogram
//!   is translated against it, using the above function to calculate the
//!   best match over the 64 elements of the stored histogram. Any
//!   non-overlapping elements in the recognition histogram due to the
//!   translation are assumed to consist entirely of unknown cells"
//!   ([`histogram_match`]);
//! - the score of place `i` is `M_i = Match_x × Match_y`, each the best over
//!   its translations; "the place with the best match score M_i is taken as
//!   the robot's response".
//!
//! Choices where the paper is silent:
//! - "1.5 m intervals" of travel are measured on the training frames' true
//!   distance travelled, [`crate::GroundTruth::travelled`] (the paper's
//!   retrospectively corrected odometry), exactly as the nearest-neighbour
//!   classifier does ([`crate::NearestNeighbourClassifier`]): the first frame
//!   is a place, then each frame at least the spacing (less 1 µm) past the
//!   last place. The spacing is the parameter [`calibrate`](crate::calibrate) tunes.
//! - **How far the recognition histogram is translated**
//!   ([`TranslationSearch`], [`OhmParameters::translation`]). The paper finds
//!   "the best match over the 64 elements of the stored histogram" and does
//!   not say over which translations. Read as every translation at which the
//!   histograms overlap (±63 cells, ±9.45 m), the search breaks the method:
//!   non-overlapping elements count as unknown, and a single scan's grid is
//!   mostly unknown (two thirds or more of its cells in the built-in worlds),
//!   so translating the recognition histogram off the stored one scores the
//!   stored histogram's own unknown counts. An alignment with almost no
//!   overlap can then win, and a stored place whose scan heard little (an
//!   open hall) matches every scan better than the right place does (a test
//!   below shows both). The translation only has to undo the robot's offset
//!   from the place it is at: places are stored every spacing `s` of
//!   travel (1.5 m) while the robot stops every 0.5 m, so a stop lies at most
//!   `s / 2` along its route from the nearest place, and a later lap runs
//!   beside the first by a lateral offset (a wall follower's laps differ by
//!   a few tens of centimetres). This is also the assumption of the system
//!   OHM replaces: Yamauchi & Langley's matcher uses "hill climbing to find
//!   the best alignment between current perceptions and learned" grids, a
//!   local search from the zero translation, not a global one
//!   ([`crate::sonar::grid_matching`]). So by default each axis's translation is
//!   bounded by `s / 2 + m` metres with a lateral margin `m` = 0.30 m
//!   ([`TranslationSearch::PlaceOffset`]): 1.05 m, 7 cells, at the paper's
//!   spacing, following the spacing when [`calibrate`](crate::calibrate)
//!   tunes it (an offset along a diagonal route splits between the axes, so
//!   the bound holds on each axis). The bound in cells is the largest whole
//!   number of cells not beyond it. The whole-grid search of earlier
//!   versions stays available ([`TranslationSearch::WholeGrid`]), as does a
//!   fixed bound in metres ([`TranslationSearch::Metres`]).
//! - The best shift is the first best met going out from 0 (0, −1, +1, −2,
//!   ...), so ties go to the smallest translation.
//! - Speed (the paper's point): the recognition histogram is padded once per
//!   scan with the all-unknown elements ([`PaddedHistogram`]), so each
//!   translation reads one window; `Σ min(a, b)` is computed as
//!   `(Σa + Σb − Σ|a − b|) / 2`, the L1 distance of byte counts being one
//!   SSE2 `psadbw` per 16 elements on x86-64 (`kernels::ohm`). The result is exactly the
//!   paper's sum of minima (a test checks it against the formula).
//! - Ties between places go to the earlier place. The confidence is
//!   `M_i / (n²)²`, the fraction of the largest possible score (two identical
//!   histograms of `n` elements of `n` cells match `n²`).

#[cfg(test)]
use crate::calibration::Tunable;
use crate::kernels;
use crate::sonar::occupancy::{OccupancyGrid, OccupancyGridConfig};
use crate::sonar::places::{PlaceFeature, PlaceMatcher, TranslationSearch};
use serde::{Deserialize, Serialize};

const NAME: &str = "occupancy histogram matching";

/// The counts of occupied, empty and unknown cells in each column or each row.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct AxisHistogram {
    /// Occupied cells in each element.
    pub occupied: Vec<u8>,
    /// Empty cells in each element.
    pub empty: Vec<u8>,
    /// Unknown cells in each element.
    pub unknown: Vec<u8>,
}

impl AxisHistogram {
    /// The number of elements (columns or rows).
    pub fn len(&self) -> usize {
        self.occupied.len()
    }

    /// Whether it has no elements.
    pub fn is_empty(&self) -> bool {
        self.occupied.is_empty()
    }

    fn reset(&mut self, n: usize) {
        for v in [&mut self.occupied, &mut self.empty, &mut self.unknown] {
            v.clear();
            v.resize(n, 0);
        }
    }
}

/// The x (column) and y (row) histograms of an occupancy grid: Duckett &
/// Nehmzow's signature of a place.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct OccupancyHistograms {
    /// One element per column `x` (west to east): its cells' states counted over all rows.
    pub x: AxisHistogram,
    /// One element per row `y` (south to north): its cells' states counted over all columns.
    pub y: AxisHistogram,
}

impl OccupancyHistograms {
    /// The histograms of `grid`.
    pub fn of(grid: &OccupancyGrid) -> Self {
        let mut h = Self::default();
        h.fill_from(grid);
        h
    }

    /// Recompute these histograms from `grid`, reusing their memory.
    pub fn fill_from(&mut self, grid: &OccupancyGrid) {
        let n = grid.cells();
        self.x.reset(n);
        self.y.reset(n);
        // Counted as branch-free sums of the signs, so that the compiler
        // vectorises along each row; unknown is what is left of n.
        for (row, values) in grid.values().chunks_exact(n).enumerate() {
            let mut row_occupied = 0u8;
            let mut row_empty = 0u8;
            for ((&v, o), e) in values
                .iter()
                .zip(self.x.occupied.iter_mut())
                .zip(self.x.empty.iter_mut())
            {
                let (is_o, is_e) = (u8::from(v > 0.0), u8::from(v < 0.0));
                *o += is_o;
                *e += is_e;
                row_occupied += is_o;
                row_empty += is_e;
            }
            self.y.occupied[row] = row_occupied;
            self.y.empty[row] = row_empty;
            self.y.unknown[row] = n as u8 - row_occupied - row_empty;
        }
        for ((u, &o), &e) in self
            .x
            .unknown
            .iter_mut()
            .zip(&self.x.occupied)
            .zip(&self.x.empty)
        {
            *u = n as u8 - o - e;
        }
    }
}

/// A recognition histogram padded on both sides with `n − 1` all-unknown
/// elements, so that every translation reads one window of `n` elements.
///
/// Matching uses `min(a, b) = (a + b − |a − b|) / 2`: the sum of minima over
/// a window is half of (stored total + window total − L1 distance), and the
/// L1 distance of byte counts is the fastest thing to compute.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PaddedHistogram {
    n: usize,
    /// Occupied, empty and unknown counts, each `3n − 2` long.
    blocks: [Vec<u8>; 3],
    /// `prefix[k]`: total cells of padded elements `0..k`.
    prefix: Vec<u32>,
}

impl PaddedHistogram {
    /// Pad `recognition`. The all-unknown elements hold as many cells as its
    /// fullest element (every element of a grid's histogram holds the same
    /// number: the grid's side).
    pub fn new(recognition: &AxisHistogram) -> Self {
        let mut p = Self::default();
        p.fill_from(recognition);
        p
    }

    /// Re-pad from `recognition`, reusing memory.
    /// A histogram whose three counts differ in length pads to nothing (and
    /// then matches nothing).
    pub fn fill_from(&mut self, recognition: &AxisHistogram) {
        let n = if consistent(recognition, recognition.len()) {
            recognition.len()
        } else {
            0
        };
        self.n = n;
        let cells = (0..n)
            .map(|j| {
                u16::from(recognition.occupied[j])
                    + u16::from(recognition.empty[j])
                    + u16::from(recognition.unknown[j])
            })
            .max()
            .unwrap_or(0)
            .min(255) as u8;
        let pad = n.saturating_sub(1);
        let sources = [
            (&recognition.occupied, 0u8),
            (&recognition.empty, 0),
            (&recognition.unknown, cells),
        ];
        for (block, (source, fill)) in self.blocks.iter_mut().zip(sources) {
            block.clear();
            block.resize(pad, fill);
            block.extend_from_slice(source);
            block.resize(2 * pad + n, fill);
        }
        self.prefix.clear();
        self.prefix.reserve(2 * pad + n + 1);
        self.prefix.push(0);
        let mut total = 0u32;
        for _ in 0..pad {
            total += u32::from(cells);
            self.prefix.push(total);
        }
        for j in 0..n {
            total += u32::from(recognition.occupied[j])
                + u32::from(recognition.empty[j])
                + u32::from(recognition.unknown[j]);
            self.prefix.push(total);
        }
        for _ in 0..pad {
            total += u32::from(cells);
            self.prefix.push(total);
        }
    }

    /// The number of elements of the histogram padded.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the histogram padded has no elements.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

/// Whether the three counts of a histogram have `n` elements each.
fn consistent(h: &AxisHistogram, n: usize) -> bool {
    h.occupied.len() == n && h.empty.len() == n && h.unknown.len() == n
}

/// The best match of `recognition` translated over the stationary `stored`
/// (see the module docs): the score and the translation, in elements, at
/// which recognition element `j − shift` lies over stored element `j`.
/// Shifts run over `−max_shift..=max_shift` (capped at `n − 1`); elements of
/// `stored` with nothing of `recognition` over them meet an all-unknown
/// element (as many cells as the fullest recognition element), and so score
/// their own unknown count.
///
/// Histograms whose counts are not all of one length `n > 0` score 0 at shift 0.
pub fn histogram_match(
    stored: &AxisHistogram,
    recognition: &AxisHistogram,
    max_shift: usize,
) -> (u32, i32) {
    let n = stored.len();
    if n == 0 || !consistent(stored, n) || !consistent(recognition, n) {
        return (0, 0);
    }
    padded_histogram_match(stored, &PaddedHistogram::new(recognition), max_shift)
}

/// [`histogram_match`] against a recognition histogram padded once for all places.
pub fn padded_histogram_match(
    stored: &AxisHistogram,
    recognition: &PaddedHistogram,
    max_shift: usize,
) -> (u32, i32) {
    let n = stored.len();
    if n == 0 || recognition.n != n || !consistent(stored, n) {
        return (0, 0);
    }
    let stored_total: u32 = [&stored.occupied, &stored.empty, &stored.unknown]
        .iter()
        .map(|b| b.iter().map(|&c| u32::from(c)).sum::<u32>())
        .sum();
    let pad = n - 1;
    let max_shift = max_shift.min(pad) as i32;
    let blocks = [&stored.occupied, &stored.empty, &stored.unknown];
    let sse2 = kernels::ohm::sse2();
    best_shift(max_shift, |shift| {
        let start = (pad as i32 - shift) as usize;
        let window_total = recognition.prefix[start + n] - recognition.prefix[start];
        let window = |k: usize| &recognition.blocks[k][start..start + n];
        let l1 = kernels::ohm::abs_diff_sum3(
            [
                (blocks[0].as_slice(), window(0)),
                (blocks[1].as_slice(), window(1)),
                (blocks[2].as_slice(), window(2)),
            ],
            sse2,
        );
        (stored_total + window_total - l1) / 2
    })
}

/// The best score of `at` over shifts `0, −1, +1, −2, +2, ..., ±max_shift`,
/// the first best met kept.
#[inline]
fn best_shift(max_shift: i32, at: impl Fn(i32) -> u32) -> (u32, i32) {
    let mut best = (at(0), 0i32);
    for s in 1..=max_shift {
        let minus = at(-s);
        if minus > best.0 {
            best = (minus, -s);
        }
        let plus = at(s);
        if plus > best.0 {
            best = (plus, s);
        }
    }
    best
}

/// How one scan matched one stored place.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlaceMatch {
    /// `M_i = Match_x × Match_y`.
    pub score: u64,
    /// The best x match and its translation, in columns.
    pub x: (u32, i32),
    /// The best y match and its translation, in rows.
    pub y: (u32, i32),
}

/// The parameters of occupancy histogram matching.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OhmParameters {
    /// Distance travelled between places, in metres, at least 0. Default
    /// 1.5 m (Duckett & Nehmzow 2000). The calibrated parameter.
    pub spacing: f64,
    /// How far the recognition histograms are translated over each stored
    /// place's. Default [`TranslationSearch::PlaceOffset`] with a 0.30 m
    /// margin: ±(0.75 + 0.30) m = ±7 cells at the default spacing (see the
    /// module docs).
    pub translation: TranslationSearch,
    /// The grid and sonar model. Default [`OccupancyGridConfig::default`]
    /// (64 × 64 cells of 0.15 m).
    pub grid: OccupancyGridConfig,
}

impl Default for OhmParameters {
    fn default() -> Self {
        Self {
            spacing: 1.5,
            translation: TranslationSearch::default(),
            grid: OccupancyGridConfig::default(),
        }
    }
}

impl OhmParameters {
    /// The largest translation tried, in cells, along each axis.
    pub fn max_shift(&self) -> usize {
        self.translation
            .max_cells(self.spacing, self.grid.cell_size, self.grid.cells)
    }
}

/// What OHM keeps of a place (its grid's histograms) and how it scores a
/// scan against it (`M_i`).
#[derive(Clone, Copy, Debug)]
struct Histograms;

/// A scan's histograms and their padded recognition copies.
#[derive(Clone, Debug, Default)]
struct HistogramQuery {
    histograms: OccupancyHistograms,
    x: PaddedHistogram,
    y: PaddedHistogram,
}

impl PlaceFeature for Histograms {
    type Place = OccupancyHistograms;
    type Query = HistogramQuery;
    type Score = u64;

    fn place(grid: &OccupancyGrid) -> OccupancyHistograms {
        OccupancyHistograms::of(grid)
    }

    fn query(grid: &OccupancyGrid, query: &mut HistogramQuery) {
        query.histograms.fill_from(grid);
        query.x.fill_from(&query.histograms.x);
        query.y.fill_from(&query.histograms.y);
    }

    fn score(place: &OccupancyHistograms, query: &HistogramQuery, max_shift: usize) -> u64 {
        place_match(place, &query.x, &query.y, max_shift).score
    }

    /// `M_i / (n²)²`, the fraction of the largest possible score.
    fn confidence(_: &OccupancyHistograms, score: u64, cells: usize) -> f64 {
        let full = (cells * cells) as f64;
        (score as f64 / (full * full)).clamp(0.0, 1.0)
    }
}

/// `M_i` of padded recognition histograms against one stored place's.
fn place_match(
    stored: &OccupancyHistograms,
    x: &PaddedHistogram,
    y: &PaddedHistogram,
    max_shift: usize,
) -> PlaceMatch {
    let x = padded_histogram_match(&stored.x, x, max_shift);
    let y = padded_histogram_match(&stored.y, y, max_shift);
    PlaceMatch {
        score: u64::from(x.0) * u64::from(y.0),
        x,
        y,
    }
}

/// Duckett & Nehmzow's occupancy histogram matching (see the module docs).
#[derive(Clone, Debug)]
pub struct OccupancyHistogramMatcher {
    parameters: OhmParameters,
    matcher: PlaceMatcher<Histograms>,
}

impl OccupancyHistogramMatcher {
    /// The stored places' histograms, numbered as the responses.
    pub fn places(&self) -> &[OccupancyHistograms] {
        self.matcher.places()
    }

    /// Match recognition histograms against one stored place's.
    pub fn match_histograms(
        &self,
        stored: &OccupancyHistograms,
        recognition: &OccupancyHistograms,
    ) -> PlaceMatch {
        self.match_padded(
            stored,
            &PaddedHistogram::new(&recognition.x),
            &PaddedHistogram::new(&recognition.y),
        )
    }

    /// Match padded recognition histograms against one stored place's.
    pub fn match_padded(
        &self,
        stored: &OccupancyHistograms,
        x: &PaddedHistogram,
        y: &PaddedHistogram,
    ) -> PlaceMatch {
        place_match(stored, x, y, self.parameters.max_shift())
    }
}

crate::sonar::places::place_matcher_recogniser!(OccupancyHistogramMatcher, OhmParameters);
crate::sonar::places::place_spacing_tunable!(OccupancyHistogramMatcher);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::{CalibrationOptions, calibrate};
    use crate::observation::{Observation, TrainingRun};
    use crate::recogniser::Recogniser;
    use crate::recogniser::RecogniserError;
    use crate::sonar::input::rooms::*;
    use crate::sonar::occupancy::CellState;
    use crate::sonar::occupancy::OccupancyGridBuilder;

    fn axis(o: &[u8], e: &[u8], u: &[u8]) -> AxisHistogram {
        AxisHistogram {
            occupied: o.to_vec(),
            empty: e.to_vec(),
            unknown: u.to_vec(),
        }
    }

    #[test]
    fn histograms_count_each_column_and_row() {
        // One reading east at 2.0 m: cells on the arc are occupied, before it empty.
        let b = OccupancyGridBuilder::new(OccupancyGridConfig::default()).unwrap();
        let scan = crate::observation::SonarScan {
            readings: vec![crate::observation::SonarReading {
                bearing: 0.0,
                range: Some(2.0),
            }],
            max_range: 6.5,
        };
        let grid = b.build(&scan).unwrap();
        let h = OccupancyHistograms::of(&grid);
        for x in 0..64 {
            let mut c = (0u8, 0u8, 0u8);
            for y in 0..64 {
                match grid.state(x, y) {
                    CellState::Occupied => c.0 += 1,
                    CellState::Empty => c.1 += 1,
                    CellState::Unknown => c.2 += 1,
                }
            }
            assert_eq!((h.x.occupied[x], h.x.empty[x], h.x.unknown[x]), c);
            assert_eq!(c.0 + c.1 + c.2, 64);
        }
        // The cone points east: no column west of the robot has anything known.
        assert!(h.x.unknown[..32].iter().all(|&u| u == 64));
        let (o, e, _) = grid.counts();
        assert_eq!(
            h.y.occupied.iter().map(|&v| usize::from(v)).sum::<usize>(),
            o
        );
        assert_eq!(h.y.empty.iter().map(|&v| usize::from(v)).sum::<usize>(), e);
    }

    #[test]
    fn histogram_match_by_hand() {
        // Elements of 4 cells. Stored: (O, E, U) = (1,3,0) (0,4,0) (2,0,2).
        let stored = axis(&[1, 0, 2], &[3, 4, 0], &[0, 0, 2]);
        // Recognition: (0,4,0) (2,0,2) (0,0,4).
        let rec = axis(&[0, 2, 0], &[4, 0, 0], &[0, 2, 4]);
        // Shift 0: min per element: (0,3,0)=3, (0,0,0)=0, (0,0,2)=2: 5.
        // Shift +1 (rec j-1 over stored j): stored 0 meets all-unknown (0,0,4): min = U=0;
        //   stored 1 (0,4,0) vs rec 0 (0,4,0): 4; stored 2 (2,0,2) vs rec 1 (2,0,2): 4. Total 8.
        // Shift -1 (rec j+1 over stored j): stored 0 (1,3,0) vs rec 1 (2,0,2): 1;
        //   stored 1 (0,4,0) vs rec 2 (0,0,4): 0; stored 2 meets unknown: U = 2. Total 3.
        // Shift +2: stored 0, 1 meet unknown: 0 + 0; stored 2 vs rec 0 (0,4,0): 0. Total 0.
        // Shift -2: stored 0 vs rec 2 (0,0,4): 0; stored 1, 2 unknown: 0 + 2. Total 2.
        assert_eq!(histogram_match(&stored, &rec, 2), (8, 1));
        assert_eq!(histogram_match(&stored, &rec, 0), (5, 0));
        // Identical histograms match fully at shift 0: n elements x 4 cells.
        assert_eq!(histogram_match(&stored, &stored, 2), (12, 0));
        // Ties go to the smallest translation: all-unknown histograms score
        // 12 at every shift.
        let blank = axis(&[0, 0, 0], &[0, 0, 0], &[4, 4, 4]);
        assert_eq!(histogram_match(&blank, &blank, 2), (12, 0));
        // An all-unknown stored histogram against `rec`: shift 0 scores
        // 0 + 2 + 4 = 6, +1: 4 + 0 + 2 = 6, -1: 2 + 4 + 4 = 10, +2: 4 + 4 + 0 = 8,
        // -2: 4 + 4 + 4 = 12 (translating the recognition away leaves unknown).
        assert_eq!(histogram_match(&blank, &rec, 2), (12, -2));
        assert_eq!(histogram_match(&blank, &rec, 1), (10, -1));
    }

    /// The paper's formula, directly: for each shift, the sum over stored
    /// elements of the per-state minima, an all-unknown element of `cells`
    /// cells where nothing of the recognition lies.
    fn naive_match(stored: &AxisHistogram, rec: &AxisHistogram, cells: u8, max: i32) -> (u32, i32) {
        let n = stored.len() as i32;
        let score = |s: i32| -> u32 {
            (0..n)
                .map(|j| {
                    let r = j - s;
                    let (o, e, u) = if (0..n).contains(&r) {
                        let r = r as usize;
                        (rec.occupied[r], rec.empty[r], rec.unknown[r])
                    } else {
                        (0, 0, cells)
                    };
                    let j = j as usize;
                    u32::from(stored.occupied[j].min(o))
                        + u32::from(stored.empty[j].min(e))
                        + u32::from(stored.unknown[j].min(u))
                })
                .sum()
        };
        let mut best = (score(0), 0);
        for s in 1..=max {
            for t in [-s, s] {
                if score(t) > best.0 {
                    best = (score(t), t);
                }
            }
        }
        best
    }

    fn random_axis(rng: &mut rand_chacha::ChaCha8Rng, n: usize, cells: u8) -> AxisHistogram {
        use rand::RngExt;
        let mut h = AxisHistogram::default();
        h.reset(n);
        for j in 0..n {
            let o = rng.random_range(0..=cells);
            let e = rng.random_range(0..=cells - o);
            h.occupied[j] = o;
            h.empty[j] = e;
            h.unknown[j] = cells - o - e;
        }
        h
    }

    #[test]
    fn the_fast_match_equals_the_formula() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for (n, cells, max) in [(64, 64u8, 63), (64, 64, 10), (10, 10, 9), (7, 30, 3)] {
            for _ in 0..20 {
                let a = random_axis(&mut rng, n, cells);
                let b = random_axis(&mut rng, n, cells);
                assert_eq!(
                    histogram_match(&a, &b, max as usize),
                    naive_match(&a, &b, cells, max),
                    "n = {n}"
                );
            }
        }
        // Histograms of different lengths match nothing.
        let a = random_axis(&mut rng, 5, 5);
        let b = random_axis(&mut rng, 6, 6);
        assert_eq!(histogram_match(&a, &b, 3), (0, 0));
    }

    #[test]
    fn a_shifted_scan_still_matches_its_place_and_rooms_are_told_apart() {
        // Places: the centres of three rooms of different shapes.
        let rooms = [(4.0, 3.0), (8.0, 2.0), (3.0, 6.0)];
        let run = room_centres_run(&rooms);
        let mut ohm = OccupancyHistogramMatcher::new(OhmParameters::default()).unwrap();
        ohm.learn(&run).unwrap();
        assert_eq!(ohm.response_count(), 3);
        for (i, &(w, d)) in rooms.iter().enumerate() {
            // Moved by 2 cells east and 1 cell north (0.30 m, 0.15 m).
            let scan = room_scan(w, d, w / 2.0 + 0.30, d / 2.0 + 0.15);
            let r = ohm.respond(&observation(scan.clone()), i).unwrap();
            assert_eq!(r.response, Some(i), "room {i}");
            // The best translation is the move: walls appear 2 columns west
            // and 1 row south in the new grid, so the recognition histogram
            // is shifted by +2 and +1 to lie over the stored one... or near it.
            let grid = ohm.builder().build(&scan).unwrap();
            let m = ohm.match_histograms(&ohm.places()[i], &OccupancyHistograms::of(&grid));
            assert!((m.x.1 - 2).abs() <= 1 && (m.y.1 - 1).abs() <= 1, "{m:?}");
        }
    }

    #[test]
    fn the_translation_bound_by_hand() {
        // Places 1.5 m apart: a stop is at most 0.75 m from one along the
        // route, plus the 0.30 m lateral margin: 1.05 m = 7 cells of 0.15 m.
        let p = OhmParameters::default();
        assert_eq!(p.translation.bound_metres(1.5), 1.05);
        assert_eq!(p.max_shift(), 7);
        let at = |translation, spacing| OhmParameters {
            translation,
            spacing,
            ..Default::default()
        };
        // Spacing 0: the margin alone, 0.30 m = 2 cells; 3 m: 1.8 m = 12 cells.
        assert_eq!(at(TranslationSearch::default(), 0.0).max_shift(), 2);
        assert_eq!(at(TranslationSearch::default(), 3.0).max_shift(), 12);
        // 0.5 m is 3.33 cells: the 3 whole cells not beyond it.
        let half = TranslationSearch::Metres { metres: 0.5 };
        assert_eq!(at(half, 1.5).max_shift(), 3);
        // Capped at the grid: 63 cells either way.
        assert_eq!(at(TranslationSearch::default(), 500.0).max_shift(), 63);
        assert_eq!(at(TranslationSearch::WholeGrid, 1.5).max_shift(), 63);
        let bad = TranslationSearch::PlaceOffset {
            lateral_margin: -0.1,
        };
        assert_eq!(
            OccupancyHistogramMatcher::new(at(bad, 1.5)).err(),
            Some(RecogniserError::BadParameter {
                recogniser: NAME,
                parameter: "translation.lateral_margin",
                value: -0.1,
                expected: "a finite distance >= 0 m",
            })
        );
    }

    /// Regression (issue 11): with every overlapping translation tried, a
    /// stored place whose scan heard nothing (an all-unknown grid) matches
    /// any scan translated off it almost perfectly, since non-overlapping
    /// elements count as unknown, and so beats the right place. The bounded
    /// search of the default finds the right place, at the right shift.
    #[test]
    fn a_place_that_heard_nothing_does_not_win_every_scan() {
        // Place 0: a 6 m x 4 m room, scanned at (2.5, 2.0). Place 1: the
        // centre of a 14 m x 14 m hall, every wall beyond the 6.5 m range.
        let hall = room_scan(14.0, 14.0, 7.0, 7.0);
        assert!(hall.readings.iter().all(|r| r.range.is_none()));
        let run = TrainingRun {
            frames: vec![
                frame(room_scan(6.0, 4.0, 2.5, 2.0), 0.0, 0.0, 0.0, 0),
                frame(hall, 10.0, 0.0, 10.0, 1),
            ],
            ..Default::default()
        };
        // Back in the room, 0.30 m east and 0.15 m north of the place.
        let scan = room_scan(6.0, 4.0, 2.8, 2.15);
        let mut whole = OccupancyHistogramMatcher::new(OhmParameters {
            translation: TranslationSearch::WholeGrid,
            ..Default::default()
        })
        .unwrap();
        whole.learn(&run).unwrap();
        let grid = whole.builder().build(&scan).unwrap();
        let h = OccupancyHistograms::of(&grid);
        let (room, far) = (
            whole.match_histograms(&whole.places()[0], &h),
            whole.match_histograms(&whole.places()[1], &h),
        );
        // The hall is all unknown: once the recognition histogram is
        // translated far enough that its known elements have left the hall's
        // 64, every element meets unknown against unknown, a perfect score
        // of 64 x 64 per axis, with (almost) nothing of the scans overlapping.
        assert_eq!((far.x.0, far.y.0), (64 * 64, 64 * 64), "{far:?}");
        assert!(far.x.1.abs() > 40 && far.y.1.abs() > 40, "{far:?}");
        assert!(far.score > room.score, "{far:?} {room:?}");
        let r = whole.respond(&observation(scan.clone()), 0).unwrap();
        assert_eq!(r.response, Some(1), "the whole-grid search picks the hall");

        let mut ohm = OccupancyHistogramMatcher::new(OhmParameters::default()).unwrap();
        ohm.learn(&run).unwrap();
        let r = ohm.respond(&observation(scan), 0).unwrap();
        assert_eq!(r.response, Some(0), "the bounded search picks the room");
        let m = ohm.match_histograms(&ohm.places()[0], &h);
        // The walls appear 2 columns west and 1 row south: shift (+2, +1).
        assert!((m.x.1 - 2).abs() <= 1 && (m.y.1 - 1).abs() <= 1, "{m:?}");
        let hall = ohm.match_histograms(&ohm.places()[1], &h);
        assert!(hall.x.1.abs() <= 7 && hall.y.1.abs() <= 7, "{hall:?}");
        assert!(m.score > hall.score, "{m:?} {hall:?}");
    }

    #[test]
    fn places_every_spacing_and_calibration() {
        let run = run_through_rooms(&[(6.0, 3.0), (4.0, 2.0)], 0.5);
        let mut ohm = OccupancyHistogramMatcher::new(OhmParameters::default()).unwrap();
        ohm.learn(&run).unwrap();
        // 18 frames, travelled 0..8.5 m every 0.5 m: places at 0, 1.5, ..., 7.5 m.
        assert_eq!(ohm.place_frames(), &[0, 3, 6, 9, 12, 15]);
        let c = calibrate(&mut ohm, &run, 9, &CalibrationOptions::default()).unwrap();
        assert!(c.exact, "{c:?}");
        assert_eq!(ohm.response_count(), 9);
        // A stored frame's own scan gets its own place back, at full confidence.
        let r = ohm.respond(&run.frames[0].observation, 0).unwrap();
        assert_eq!(r.response, Some(0));
        assert_eq!(r.confidence, 1.0);
    }

    #[test]
    fn bad_input_is_an_error() {
        let mut ohm = OccupancyHistogramMatcher::new(OhmParameters::default()).unwrap();
        assert_eq!(
            ohm.respond(&observation(room_scan(4.0, 3.0, 2.0, 1.5)), 0),
            Err(RecogniserError::NotTrained { recogniser: NAME })
        );
        assert!(matches!(
            ohm.learn(&TrainingRun::default()),
            Err(RecogniserError::BadTraining { .. })
        ));
        let run = run_through_rooms(&[(4.0, 3.0)], 0.5);
        ohm.learn(&run).unwrap();
        assert_eq!(
            ohm.respond(&Observation::default(), 7),
            Err(RecogniserError::MissingSensor {
                recogniser: NAME,
                sensor: "sonar",
                frame: 7
            })
        );
        let mut scan = room_scan(4.0, 3.0, 2.0, 1.5);
        scan.readings[5].range = Some(-1.0);
        assert!(matches!(
            ohm.respond(&observation(scan), 3),
            Err(RecogniserError::BadObservation { frame: 3, .. })
        ));
        assert!(matches!(
            ohm.set_parameter(-1.0),
            Err(RecogniserError::BadParameter { .. })
        ));
        assert!(matches!(
            OccupancyHistogramMatcher::new(OhmParameters {
                grid: OccupancyGridConfig {
                    cell_size: 0.0,
                    ..Default::default()
                },
                ..Default::default()
            }),
            Err(RecogniserError::BadParameter {
                parameter: "cell_size",
                ..
            })
        ));
    }
}
