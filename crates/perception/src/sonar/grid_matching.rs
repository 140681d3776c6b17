//! Occupancy-grid matching, the place recogniser of Yamauchi & Langley
//! (1997), as Duckett & Nehmzow (AAAI 2000, section "Occupancy Grid
//! Matching") compared it.
//!
//! What Duckett & Nehmzow specify: "the robot's map consists of a set of
//! stored occupancy grids, one for each place visited by the robot"; "grid
//! patterns were added to the robot's map at 1.5 m intervals, as for the
//! nearest neighbour classifier"; "during localisation, a recognition grid is
//! constructed from the robot's immediate sensor readings and then matched
//! against each of the stored grids. A hill climbing procedure is used to
//! search the space of possible translations between the recognition and
//! stored grids, using an evaluation function to determine the quality of
//! the match. The best matching grid pattern determines the location of the
//! robot." Their footnote: "the self-orientation component of this system
//! was disabled, using the compass instead" — so translations only.
//!
//! What we take from Yamauchi & Langley (1997, "Place recognition in dynamic
//! environments", J. Robotic Systems 14(2)) and from Moravec & Elfes (1985),
//! whose map correlation it follows:
//! - the grids are the local grids of [`crate::sonar::occupancy`] (64 × 64 cells of
//!   0.15 m), each cell occupied, empty or unknown;
//! - the evaluation function of a translation is the sum, over the cells of
//!   the stored grid, of the product of the two cells' values with occupied
//!   = +1, empty = −1, unknown = 0 ([`crate::CellState::signed`]): +1 for
//!   each cell on which the grids agree (both occupied or both empty), −1
//!   for each on which they contradict each other, nothing where either is
//!   unknown — the discrete form of the "sum of products of corresponding
//!   cells" with which Moravec & Elfes matched maps whose values run from −1
//!   (empty) through 0 (unknown) to +1 (occupied). We could not consult the
//!   1997 paper's text here; this is our reading of its evaluation
//!   function, written down so that it can be checked;
//! - recognition-grid cells translated in from outside the grid are unknown
//!   (they contribute nothing), as OHM assumes for its histograms;
//! - the hill climbing starts from the zero translation and moves, one cell
//!   in x or in y at a time (the four neighbours), to the neighbour with the
//!   highest score while that is strictly higher than the current score; it
//!   stops at a local maximum or at the bound of
//!   [`GridMatchingParameters::translation`]. Ties between neighbours go in
//!   the order −x, +x, −y, +y.
//! - the translation may be bounded as OHM's is ([`crate::TranslationSearch`],
//!   see [`crate::sonar::ohm`]), but by default it is not
//!   ([`crate::TranslationSearch::WholeGrid`], ±63 cells). OHM needs the
//!   bound because its match counts unknown against unknown, so that a far
//!   alignment scores the stored grid's own unknown cells; here cells
//!   translated in from outside, and unknown cells, score 0, so a far
//!   alignment cannot beat a good one, and the climb from the zero
//!   translation is already a local search. Measured on duckett-a..d (three
//!   laps, the first mapping, places every 1.5 m), the winning climb ends
//!   0.14–0.56 m from the zero translation on average, against OHM's
//!   1.8–6.4 m over the whole grid; bounding it at ±7 cells moves U(L|R) by
//!   −0.007 to +0.008 (and by +0.004 to +0.018 in the built-in duckett-a..d
//!   scenarios, 7 laps and 3 seeds, each within the 95 % interval over
//!   seeds), against OHM's +0.10 to +0.32. So the default keeps the
//!   unbounded climb; [`crate::TranslationSearch::PlaceOffset`] bounds it
//!   like OHM's.
//!
//! Choices shared with [`crate::OccupancyHistogramMatcher`]: places every
//! 1.5 m of true travel (the first frame, then each at least the spacing past
//! the last place); the response is the place with the highest score, ties
//! to the earlier place. The confidence is the best score divided by the
//! number of known cells of that stored grid, clamped to [0, 1].

use crate::sonar::occupancy::{OccupancyGrid, OccupancyGridConfig};
use crate::sonar::places::{PlaceFeature, PlaceMatcher, TranslationSearch};
use serde::{Deserialize, Serialize};

const NAME: &str = "occupancy grid matching";

/// The evaluation function of one translation (see the module docs): the sum
/// over stored cells `(x, y)` of `stored(x, y) · recognition(x − dx, y − dy)`,
/// with cells from outside the recognition grid counting 0. Both grids are
/// `n × n` signed cell values, row-major.
pub fn grid_match_score(stored: &[i8], recognition: &[i8], n: usize, dx: i32, dy: i32) -> i32 {
    let ni = n as i32;
    if dx.abs() >= ni || dy.abs() >= ni || stored.len() != n * n || recognition.len() != n * n {
        return 0;
    }
    let (x0, x1) = (dx.max(0) as usize, (ni + dx.min(0)) as usize);
    let (y0, y1) = (dy.max(0) as usize, (ni + dy.min(0)) as usize);
    let mut total = 0i32;
    for y in y0..y1 {
        let ry = (y as i32 - dy) as usize;
        let s = &stored[y * n + x0..y * n + x1];
        let rx0 = (x0 as i32 - dx) as usize;
        let r = &recognition[ry * n + rx0..ry * n + rx0 + (x1 - x0)];
        total += s
            .iter()
            .zip(r)
            .map(|(&a, &b)| i32::from(a) * i32::from(b))
            .sum::<i32>();
    }
    total
}

/// The result of hill climbing one stored grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GridMatch {
    /// The score at the local maximum.
    pub score: i32,
    /// The translation found, in cells: recognition cell `(x − dx, y − dy)`
    /// lies over stored cell `(x, y)`.
    pub shift: (i32, i32),
    /// How many translations were scored.
    pub evaluations: usize,
}

/// Hill-climb over integer translations from `(0, 0)` to a local maximum of
/// [`grid_match_score`] (see the module docs), never beyond `max_shift` cells
/// in x or y.
pub fn hill_climb(stored: &[i8], recognition: &[i8], n: usize, max_shift: usize) -> GridMatch {
    let limit = max_shift.min(n.saturating_sub(1)) as i32;
    let mut at = (0i32, 0i32);
    let mut score = grid_match_score(stored, recognition, n, 0, 0);
    let mut evaluations = 1;
    let mut came_from: Option<(i32, i32)> = None;
    loop {
        let mut best: Option<((i32, i32), i32)> = None;
        for (ddx, ddy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
            let next = (at.0 + ddx, at.1 + ddy);
            if next.0.abs() > limit || next.1.abs() > limit || Some(next) == came_from {
                // Where we came from scored lower than here: no need to look again.
                continue;
            }
            let s = grid_match_score(stored, recognition, n, next.0, next.1);
            evaluations += 1;
            if best.is_none_or(|(_, b)| s > b) {
                best = Some((next, s));
            }
        }
        match best {
            Some((next, s)) if s > score => {
                came_from = Some(at);
                at = next;
                score = s;
            }
            _ => break,
        }
    }
    GridMatch {
        score,
        shift: at,
        evaluations,
    }
}

/// The parameters of occupancy-grid matching.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridMatchingParameters {
    /// Distance travelled between stored grids, in metres, at least 0.
    /// Default 1.5 m (Duckett & Nehmzow 2000). The calibrated parameter.
    pub spacing: f64,
    /// How far the hill climbing may translate, in x and in y. Default
    /// [`TranslationSearch::WholeGrid`]: up to the grid's cells less one,
    /// no limit (see the module docs for why not OHM's bound).
    pub translation: TranslationSearch,
    /// The grid and sonar model. Default [`OccupancyGridConfig::default`].
    pub grid: OccupancyGridConfig,
}

impl Default for GridMatchingParameters {
    fn default() -> Self {
        Self {
            spacing: 1.5,
            translation: TranslationSearch::WholeGrid,
            grid: OccupancyGridConfig::default(),
        }
    }
}

impl GridMatchingParameters {
    /// The largest translation the climb may reach, in cells, in x and in y.
    pub fn max_shift(&self) -> usize {
        self.translation
            .max_cells(self.spacing, self.grid.cell_size, self.grid.cells)
    }
}

/// What occupancy-grid matching keeps of a place (its grid's signed cell
/// values and its number of known cells) and how it scores a scan against
/// it (the hill climb's local maximum).
#[derive(Clone, Copy, Debug)]
struct SignedGrid;

/// A recognition grid's signed cell values, row-major, and its side in cells.
#[derive(Clone, Debug, Default)]
struct Recognition {
    signed: Vec<i8>,
    cells: usize,
}

impl PlaceFeature for SignedGrid {
    type Place = (Vec<i8>, usize);
    type Query = Recognition;
    type Score = i32;

    fn place(grid: &OccupancyGrid) -> (Vec<i8>, usize) {
        let signed = grid.signed_states();
        let known = signed.iter().filter(|&&v| v != 0).count();
        (signed, known)
    }

    fn query(grid: &OccupancyGrid, query: &mut Recognition) {
        query.signed = grid.signed_states();
        query.cells = grid.cells();
    }

    fn score((stored, _): &(Vec<i8>, usize), recognition: &Recognition, max_shift: usize) -> i32 {
        hill_climb(stored, &recognition.signed, recognition.cells, max_shift).score
    }

    /// The best score over the stored grid's known cells.
    fn confidence(&(_, known): &(Vec<i8>, usize), score: i32, _: usize) -> f64 {
        (f64::from(score.max(0)) / known.max(1) as f64).clamp(0.0, 1.0)
    }
}

/// Yamauchi & Langley's occupancy-grid matching (see the module docs).
#[derive(Clone, Debug)]
pub struct OccupancyGridMatcher {
    parameters: GridMatchingParameters,
    matcher: PlaceMatcher<SignedGrid>,
}

impl OccupancyGridMatcher {
    /// Each stored grid's signed cell values, row-major, numbered as the responses.
    pub fn place_grid(&self, place: usize) -> Option<&[i8]> {
        self.matcher.places().get(place).map(|(g, _)| g.as_slice())
    }

    /// Hill-climb the recognition grid's signed values over stored grid `place`.
    pub fn match_place(&self, place: usize, recognition: &[i8]) -> Option<GridMatch> {
        let (stored, _) = self.matcher.places().get(place)?;
        Some(hill_climb(
            stored,
            recognition,
            self.matcher.builder().config().cells,
            self.parameters.max_shift(),
        ))
    }
}

crate::sonar::places::place_matcher_recogniser!(OccupancyGridMatcher, GridMatchingParameters);
crate::sonar::places::place_spacing_tunable!(OccupancyGridMatcher);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::{CalibrationOptions, calibrate};
    use crate::observation::Observation;
    use crate::recogniser::Recogniser;
    use crate::recogniser::RecogniserError;
    use crate::sonar::input::rooms::*;

    #[test]
    fn the_score_by_hand() {
        // 3 x 3 grids, row-major, row 0 first.
        #[rustfmt::skip]
        let stored = [
            1, 0, -1,
            -1, -1, 1,
            0, 1, 1,
        ];
        #[rustfmt::skip]
        let rec = [
            -1, 1, 0,
            1, 1, 0,
            0, 0, 0,
        ];
        // Shift 0: 1*-1 + 0 + 0 + (-1*1) + (-1*1) + 0 + 0 = -3.
        assert_eq!(grid_match_score(&stored, &rec, 3, 0, 0), -3);
        // dx = 1: stored (x, y) meets rec (x - 1, y): row 0: 0*-1 + -1*1 = -1;
        // row 1: -1*1 + 1*1 = 0; row 2: 1*0 + 1*0 = 0. Total -1.
        assert_eq!(grid_match_score(&stored, &rec, 3, 1, 0), -1);
        // dy = 1, dx = 1: stored (x, y) meets rec (x - 1, y - 1): row 1
        // (stored -1, 1 at x = 1, 2) meets rec row 0 x = 0, 1: -1*-1 + 1*1 = 2;
        // row 2 (1, 1) meets rec row 1 (1, 1): 2. Total 4.
        assert_eq!(grid_match_score(&stored, &rec, 3, 1, 1), 4);
        // Nothing overlaps at |shift| >= 3.
        assert_eq!(grid_match_score(&stored, &rec, 3, 3, 0), 0);
        // Hill climbing from (0, 0), score -3. Its neighbours: (-1, 0): 1 + -1 = 0;
        // (1, 0): -1; (0, -1): stored rows 0, 1 meet rec rows 1, 2: 1 + 0 = 1;
        // (0, 1): stored rows 1, 2 meet rec rows 0, 1: 0 + 1 = 1. The first
        // best, (0, -1), is taken. Its new neighbours: (-1, -1): 1; (1, -1): -1;
        // (0, -2): stored row 0 meets rec row 2: 0. None beats 1: stop.
        let m = hill_climb(&stored, &rec, 3, 2);
        assert_eq!(
            m,
            GridMatch {
                score: 1,
                shift: (0, -1),
                evaluations: 8
            }
        );
        // The climb stops at a local maximum, not at the global one (4 at (1, 1)).
    }

    #[test]
    fn hill_climbing_finds_a_known_translation() {
        // A grid with one distinctive pattern; the recognition grid is the
        // same pattern moved by (-3, +2) cells: recognition (x - dx, y - dy)
        // over stored (x, y) with dx = -3... the pattern at stored (20, 20)
        // appears at recognition (17, 22), so dx = 3, dy = -2.
        let n = 64;
        let mut stored = vec![0i8; n * n];
        let mut rec = vec![0i8; n * n];
        for y in 10..40 {
            for x in 10..40 {
                let v = if x == 10 || y == 10 || x == 39 || y == 39 {
                    1
                } else {
                    -1
                };
                stored[y * n + x] = v;
                rec[(y + 2) * n + (x - 3)] = v;
            }
        }
        let m = hill_climb(&stored, &rec, n, 63);
        assert_eq!(m.shift, (3, -2));
        assert_eq!(m.score, 30 * 30);
        // Capped: it cannot go past one cell.
        assert!(hill_climb(&stored, &rec, n, 1).shift.0.abs() <= 1);
    }

    #[test]
    fn a_shifted_scan_still_matches_its_place_and_rooms_are_told_apart() {
        let rooms = [(4.0, 3.0), (8.0, 2.0), (3.0, 6.0)];
        let run = room_centres_run(&rooms);
        let mut og = OccupancyGridMatcher::new(GridMatchingParameters::default()).unwrap();
        og.learn(&run).unwrap();
        assert_eq!(og.response_count(), 3);
        for (i, &(w, d)) in rooms.iter().enumerate() {
            // Moved 0.30 m east and 0.15 m north: the walls move 2 columns
            // west and 1 row south in the new grid, so the best translation
            // is (+2, +1).
            let scan = room_scan(w, d, w / 2.0 + 0.30, d / 2.0 + 0.15);
            let r = og.respond(&observation(scan.clone()), i).unwrap();
            assert_eq!(r.response, Some(i), "room {i}");
            let rec = og.builder().build(&scan).unwrap().signed_states();
            let m = og.match_place(i, &rec).unwrap();
            assert!(
                (m.shift.0 - 2).abs() <= 1 && (m.shift.1 - 1).abs() <= 1,
                "{m:?}"
            );
        }
    }

    #[test]
    fn places_every_spacing_and_calibration() {
        let run = run_through_rooms(&[(6.0, 3.0), (4.0, 2.0)], 0.5);
        let mut og = OccupancyGridMatcher::new(GridMatchingParameters::default()).unwrap();
        og.learn(&run).unwrap();
        assert_eq!(og.place_frames(), &[0, 3, 6, 9, 12, 15]);
        let c = calibrate(&mut og, &run, 4, &CalibrationOptions::default()).unwrap();
        assert!(c.exact, "{c:?}");
        assert_eq!(og.response_count(), 4);
        let r = og.respond(&run.frames[0].observation, 0).unwrap();
        assert_eq!(r.response, Some(0));
        assert_eq!(r.confidence, 1.0);
    }

    #[test]
    fn bad_input_is_an_error() {
        let mut og = OccupancyGridMatcher::new(GridMatchingParameters::default()).unwrap();
        assert_eq!(
            og.respond(&observation(room_scan(4.0, 3.0, 2.0, 1.5)), 0),
            Err(RecogniserError::NotTrained { recogniser: NAME })
        );
        og.learn(&run_through_rooms(&[(4.0, 3.0)], 0.5)).unwrap();
        assert!(matches!(
            og.respond(&Observation::default(), 2),
            Err(RecogniserError::MissingSensor { frame: 2, .. })
        ));
        let mut scan = room_scan(4.0, 3.0, 2.0, 1.5);
        scan.readings[0].bearing = f64::INFINITY;
        assert!(matches!(
            og.respond(&observation(scan), 4),
            Err(RecogniserError::BadObservation { frame: 4, .. })
        ));
        let mut bad_run = run_through_rooms(&[(4.0, 3.0)], 0.5);
        bad_run.frames[2].truth.travelled = f64::NAN;
        assert!(matches!(
            og.learn(&bad_run),
            Err(RecogniserError::BadTraining { .. })
        ));
    }
}
