//! Entropy-constrained colour clustering and the histograms it gives
//! (Werner, Sitte & Maire 2007, section II-A, after the entropy-constrained
//! vector quantiser of Chou, Lookabaugh & Gray 1989).
//!
//! The pixels of a set of training rings are clustered in RGB (3-D) or in the
//! hue–saturation plane of HSI (2-D). A pixel `x` goes to the centroid `c_j`
//! minimising Werner's equation (3),
//!
//! ```text
//! d_e(x, c_j) = |x − c_j|² − λ e_j,    e_j = −ln p(c_j)    (equations 2–4)
//! ```
//!
//! where `p(c_j)` is the share of the (weighted) pixels the cluster held in
//! the previous iteration and `λ ≥ 0` is chosen to maximise the entropy
//! `I(C) = −Σ p(c_j) ln p(c_j)` of the clustering (equation 1).
//!
//! # The sign convention
//! Werner et al. *subtract* `λ e_j`: a cluster holding many pixels has a small
//! self-information `e_j`, gets little subtracted, and its region shrinks; a
//! rare cluster gets much subtracted and grows. The clustering is pushed
//! towards equal shares, which is why its entropy can be raised by `λ`
//! ("similar to histogram equalisation"). Chou et al.'s ECVQ *adds* `λ e_j`
//! (a rate penalty) and so lowers the entropy; this module follows Werner.
//! With `λ = 0` the algorithm is exactly Lloyd's k-means (a test holds it to
//! that, bit for bit).
//!
//! # Choices where the paper is vague
//! - **Hue's circularity.** In HS the pixel is the point
//!   `(S cos H, S sin H)` of the colour disc, with `S` in 0..=255 units and
//!   `H` the HSI hue: hues 359° and 1° are neighbours, and every grey
//!   (whose hue is undefined) is the origin. Werner quantise H and S to 256
//!   levels each (section II-A); so do we, before the embedding, so a ring
//!   has at most 65,536 distinct HS points. HSI is Gonzalez & Woods', on
//!   the 8-bit grid of [`colour::rgb_to_hsi_hs_u8`]: hue level
//!   `floor(256 H / 360°)` at angle `level · 2π / 256`, saturation level
//!   `min(255, floor(256 S))` as the radius.
//! - **Exact de-duplication.** Training pixels with the same quantised colour
//!   are merged into one point weighted by its count; Lloyd's and Werner's
//!   updates on the weighted points equal those on the raw pixels.
//! - **Initial centroids**: k-means++ (D² sampling, weighted by pixel counts)
//!   with a seeded ChaCha8 generator. In the first iteration every cluster
//!   has `p = 1/k`, so the penalty is the same for all and the first
//!   assignment is the plain nearest centroid.
//! - **Empty clusters are dropped**, not reseeded: `e_j = −ln 0` is infinite
//!   and would take every pixel. The clustering then has fewer than `k`
//!   centroids; [`EntropyConstrainedClustering::centroid_count`] says how many.
//! - **Stopping**: when the weight of reassigned pixels is at most
//!   `tolerance` times the total, or after `max_iterations`.
//! - **The λ search** ([`LambdaSearch`]): `λ` is measured in units of `D₀`,
//!   the mean squared distortion of the `λ = 0` (k-means) solution, so the
//!   same grid suits RGB and HS. Each candidate `λ` is run warm-started from
//!   the k-means solution and its shares; first a coarse grid, then
//!   golden-section refinement on the bracket around the best grid point
//!   (the entropy curve is jagged near its peak, so golden section alone
//!   can stop on a local best: see [`search_lambda`]). The best of every run
//!   is kept; ties go to the smaller `λ`.
//! - **The order of the bins.** Clustering leaves the centroids in the
//!   arbitrary order of their k-means++ seeding. Euclidean, Manhattan,
//!   Jeffrey and intersection distances do not care, but the Kolmogorov
//!   (Kolmogorov–Smirnov) distance Werner et al. also use compares
//!   *cumulative* histograms, so over these bins it would measure an
//!   accident of the seed. After training the centroids are therefore put
//!   in a fixed order along the perceptual axis that matters most in each
//!   space, so that neighbouring bins hold similar colours and mass moving
//!   between them costs little, as it does between a plain histogram's
//!   neighbouring bins: in **HS** by hue, the angle of `(S cos H, S sin H)`
//!   from 0 (red) up to 2π (hue being what the HS space was chosen to keep
//!   under changes of illumination), then by saturation (the radius); in
//!   **RGB** by luminance, the Rec. 601 luma `0.299 R + 0.587 G + 0.114 B`
//!   (the axis illumination changes move, and the one the eye ranks colours
//!   by first), then by R, G and B. Ties (equal keys) keep the training
//!   order, so the order is a deterministic function of the centroids. The
//!   hue circle is cut at red, so hues just below 360° and just above 0° end
//!   up at the two ends; a one-dimensional order of colours cannot avoid
//!   some such cut. Reordering changes which centroid wins an exact tie in
//!   the binning cost (the lower index in the new order).
//! - **Histograms**: an image's pixel goes to the cluster minimising the same
//!   cost `d_e` with the trained `λ` and shares, so images are binned by the
//!   regions whose entropy was maximised. In HS the cluster of each of the
//!   65,536 quantised colours is tabulated once after training.
//!
//! # Speed
//! Each assignment pass runs over chunks of 8,192 points in parallel (rayon);
//! the chunks' partial sums are added in chunk order, so the result does not
//! depend on the number of threads. The nearest-centroid search has no
//! data-dependent branches (all costs, their minimum, the first centroid
//! reaching it), vectorises, and has an AVX2 twin, chosen at run time
//! (`kernels::ecvq`); without fused multiply-add both give the same bits.

use crate::colour;
use crate::kernels::{
    self,
    ecvq::{Partial, SearchTable},
};
use crate::observation::Ring;
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Borrow;
use std::f64::consts::TAU;

/// Points per parallel work item; partial sums are combined in chunk order,
/// so results do not depend on the number of threads.
const CHUNK: usize = 8192;

/// The colour space the pixels are clustered in (Werner et al., section II-A).
/// In TOML: `"rgb"` or `"hue_saturation"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EcvqColourSpace {
    /// The 3-D RGB cube, each channel in 0..=255.
    Rgb,
    /// The HS plane of HSI, as the point `(S cos H, S sin H)` with `S` in
    /// 0..=255 units and `H`, `S` quantised to 256 levels each.
    HueSaturation,
}

impl EcvqColourSpace {
    /// The dimension of the clustered points: 3 for RGB, 2 for HS.
    pub fn dimension(self) -> usize {
        match self {
            EcvqColourSpace::Rgb => 3,
            EcvqColourSpace::HueSaturation => 2,
        }
    }
}

/// How `λ` is chosen. In TOML: `lambda = { fixed = 200.0 }` or
/// `lambda = { search = { refinements = 8 } }` (a search's missing fields
/// take their defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LambdaChoice {
    /// A fixed `λ`, in squared colour units (channel values 0..=255).
    Fixed(f64),
    /// Searched to maximise the entropy of the clustering, as Werner et al. do.
    Search(LambdaSearch),
}

impl Default for LambdaChoice {
    fn default() -> Self {
        LambdaChoice::Search(LambdaSearch::default())
    }
}

/// The entropy-maximising search over `λ`: a grid in units of the k-means
/// distortion `D₀`, then golden-section refinement around the best point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LambdaSearch {
    /// Candidate `λ / D₀`, in increasing order, starting at 0.
    /// Default `[0, 1/32, 1/16, 1/8, 1/4, 1/2, 1, 2, 4]`.
    pub grid: Vec<f64>,
    /// Clustering runs of golden-section search on the bracket between the
    /// best grid point's neighbours: 0 (no refinement) or at least 2 (the
    /// first two place the bracket's two inner points; each further run
    /// shrinks it by the golden ratio φ ≈ 0.618). Default 6.
    pub refinements: usize,
}

impl Default for LambdaSearch {
    fn default() -> Self {
        Self {
            grid: vec![0.0, 1.0 / 32.0, 1.0 / 16.0, 0.125, 0.25, 0.5, 1.0, 2.0, 4.0],
            refinements: 6,
        }
    }
}

/// Parameters of entropy-constrained colour clustering.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EcvqParameters {
    /// Number of centroids `N` before any empty cluster is dropped. Werner et
    /// al. use 16, 24, 32 and 64. Default 16.
    pub clusters: usize,
    /// The colour space. Default [`EcvqColourSpace::HueSaturation`] (Werner's
    /// Figure 5).
    pub space: EcvqColourSpace,
    /// How `λ` is chosen. Default: searched ([`LambdaSearch::default`]).
    pub lambda: LambdaChoice,
    /// Iteration cap per clustering run. Default 100.
    pub max_iterations: usize,
    /// A run stops when at most this fraction of the pixel weight changed
    /// cluster in an iteration. Default 1e-4; 0 runs to a fixed point.
    pub tolerance: f64,
    /// Every `pixel_stride`-th pixel of each ring (row-major) is used for
    /// training. Default 1: all pixels.
    pub pixel_stride: usize,
    /// In RGB, pixels whose colours agree in their top `rgb_bits` bits per
    /// channel are merged into one weighted point at their mean colour, 1 to
    /// 8. Default 8: only equal colours merge, the paper's clustering of
    /// every pixel exactly. With camera noise nearly every pixel of a ring
    /// has its own colour, so RGB clustering works on millions of points; 6
    /// bits (cells of 4 codes a channel, 262,144 cells, against the 65,536
    /// keys HS is quantised to) makes it tens of times faster and moves a
    /// pixel's point by under 2 codes a channel. Not used in HS.
    pub rgb_bits: u32,
    /// Seed of the k-means++ initialisation. Default 0.
    pub seed: u64,
}

impl Default for EcvqParameters {
    fn default() -> Self {
        Self {
            clusters: 16,
            space: EcvqColourSpace::HueSaturation,
            lambda: LambdaChoice::default(),
            max_iterations: 100,
            tolerance: 1e-4,
            pixel_stride: 1,
            rgb_bits: 8,
            seed: 0,
        }
    }
}

/// What went wrong in entropy-constrained clustering.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EcvqError {
    /// A parameter was out of its range.
    #[error(
        "entropy-constrained clustering: parameter {parameter} = {value} is out of range ({expected})"
    )]
    BadParameter {
        /// The parameter's name.
        parameter: &'static str,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// There were no training pixels (or points).
    #[error("entropy-constrained clustering: no training points (from {source_name})")]
    NoPoints {
        /// Where the points were to come from.
        source_name: &'static str,
    },
    /// Fewer distinct points than centroids were asked for.
    #[error(
        "entropy-constrained clustering: {distinct} distinct points, fewer than the {clusters} centroids asked for"
    )]
    TooFewDistinctPoints {
        /// The number of distinct points.
        distinct: usize,
        /// The number of centroids asked for.
        clusters: usize,
    },
    /// Points of a dimension this implementation does not handle (1 to 4).
    #[error(
        "entropy-constrained clustering: points of dimension {dimension} are not supported (1 to 4)"
    )]
    UnsupportedDimension {
        /// The dimension given.
        dimension: usize,
    },
    /// Arrays of inconsistent lengths.
    #[error("entropy-constrained clustering: {what} has length {length}, expected {expected}")]
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Its length.
        length: usize,
        /// The length expected.
        expected: usize,
    },
    /// A coordinate, weight or probability that is not finite (or a negative weight).
    #[error("entropy-constrained clustering: {what} at index {index} is {value}")]
    BadValue {
        /// Which array.
        what: &'static str,
        /// The index of the offending value.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// Points with weights (pixel counts): the input of one clustering.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightedPoints {
    dimension: usize,
    coordinates: Vec<f64>,
    weights: Vec<f64>,
}

impl WeightedPoints {
    /// Points of `dimension` (1 to 4) coordinates each, stored flat, with one
    /// non-negative weight per point.
    pub fn new(
        dimension: usize,
        coordinates: Vec<f64>,
        weights: Vec<f64>,
    ) -> Result<Self, EcvqError> {
        if !(1..=4).contains(&dimension) {
            return Err(EcvqError::UnsupportedDimension { dimension });
        }
        if coordinates.len() != weights.len() * dimension {
            return Err(EcvqError::LengthMismatch {
                what: "coordinates",
                length: coordinates.len(),
                expected: weights.len() * dimension,
            });
        }
        if let Some((index, &value)) = coordinates.iter().enumerate().find(|(_, v)| !v.is_finite())
        {
            return Err(EcvqError::BadValue {
                what: "coordinates",
                index,
                value,
            });
        }
        if let Some((index, &value)) = weights
            .iter()
            .enumerate()
            .find(|(_, w)| !w.is_finite() || **w < 0.0)
        {
            return Err(EcvqError::BadValue {
                what: "weights",
                index,
                value,
            });
        }
        Ok(Self {
            dimension,
            coordinates,
            weights,
        })
    }

    /// Points of weight 1 each.
    pub fn unweighted(dimension: usize, coordinates: Vec<f64>) -> Result<Self, EcvqError> {
        let n = coordinates.len().checked_div(dimension).unwrap_or(0);
        Self::new(dimension, coordinates, vec![1.0; n])
    }

    /// The pixels of `rings` in `space`, every `stride`-th pixel of each ring
    /// (row-major), merged by quantised colour into weighted points (weight =
    /// pixel count), in increasing order of the colour's key.
    pub fn from_rings<R: Borrow<Ring> + Sync>(
        rings: &[R],
        space: EcvqColourSpace,
        stride: usize,
    ) -> Result<Self, EcvqError> {
        Self::from_rings_merged(rings, space, stride, 8)
    }

    /// As [`WeightedPoints::from_rings`], with RGB colours that agree in
    /// their top `rgb_bits` bits per channel (1 to 8) merged into one point
    /// at their pixels' mean colour ([`EcvqParameters::rgb_bits`]).
    pub fn from_rings_merged<R: Borrow<Ring> + Sync>(
        rings: &[R],
        space: EcvqColourSpace,
        stride: usize,
        rgb_bits: u32,
    ) -> Result<Self, EcvqError> {
        if !(1..=8).contains(&rgb_bits) {
            return Err(EcvqError::BadParameter {
                parameter: "rgb_bits",
                value: f64::from(rgb_bits),
                expected: "1 to 8",
            });
        }
        if stride == 0 {
            return Err(EcvqError::BadParameter {
                parameter: "pixel_stride",
                value: 0.0,
                expected: "at least 1",
            });
        }
        match space {
            EcvqColourSpace::HueSaturation => {
                // Count the 65,536 HS keys, per ring in parallel, summed in order.
                let counts = rings
                    .par_iter()
                    .map(|ring| {
                        let mut c = vec![0u32; 1 << 16];
                        for p in ring.borrow().pixels.iter().step_by(stride) {
                            c[hs_key(*p) as usize] += 1;
                        }
                        c
                    })
                    .reduce(
                        || vec![0u32; 1 << 16],
                        |mut a, b| {
                            a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
                            a
                        },
                    );
                let mut coordinates = Vec::new();
                let mut weights = Vec::new();
                for (key, &count) in counts.iter().enumerate() {
                    if count > 0 {
                        coordinates.extend_from_slice(&hs_point(key as u16));
                        weights.push(f64::from(count));
                    }
                }
                Self::new(2, coordinates, weights)
            }
            EcvqColourSpace::Rgb => {
                let mut keys: Vec<u32> = rings
                    .par_iter()
                    .flat_map_iter(|ring| {
                        ring.borrow()
                            .pixels
                            .iter()
                            .step_by(stride)
                            .map(|p| rgb_key(*p))
                            .collect::<Vec<u32>>()
                    })
                    .collect();
                keys.par_sort_unstable();
                let mut coordinates = Vec::new();
                let mut weights = Vec::new();
                if rgb_bits == 8 {
                    for run in keys.chunk_by(|a, b| a == b) {
                        let k = run[0];
                        coordinates.extend_from_slice(&[
                            f64::from(k >> 16),
                            f64::from((k >> 8) & 0xff),
                            f64::from(k & 0xff),
                        ]);
                        weights.push(run.len() as f64);
                    }
                } else {
                    // The cell of a colour: its top bits per channel. Keys
                    // sorted by colour are not sorted by cell, so cells are
                    // summed in a map ordered by cell.
                    let shift = 8 - rgb_bits;
                    let cell = |k: u32| {
                        ((k >> 16) >> shift) << 16
                            | (((k >> 8) & 0xff) >> shift) << 8
                            | ((k & 0xff) >> shift)
                    };
                    let mut cells: std::collections::BTreeMap<u32, [u64; 4]> = Default::default();
                    for run in keys.chunk_by(|a, b| a == b) {
                        let k = run[0];
                        let n = run.len() as u64;
                        let e = cells.entry(cell(k)).or_default();
                        e[0] += n * u64::from(k >> 16);
                        e[1] += n * u64::from((k >> 8) & 0xff);
                        e[2] += n * u64::from(k & 0xff);
                        e[3] += n;
                    }
                    for sums in cells.values() {
                        let n = sums[3] as f64;
                        coordinates.extend_from_slice(&[
                            sums[0] as f64 / n,
                            sums[1] as f64 / n,
                            sums[2] as f64 / n,
                        ]);
                        weights.push(n);
                    }
                }
                Self::new(3, coordinates, weights)
            }
        }
    }

    /// The dimension of each point.
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// The coordinates, flat, `dimension` per point.
    pub fn coordinates(&self) -> &[f64] {
        &self.coordinates
    }

    /// The weights, one per point.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The sum of the weights.
    pub fn total_weight(&self) -> f64 {
        self.weights.iter().sum()
    }
}

/// The outcome of one clustering run at one `λ`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EcvqRun {
    /// The dimension of the centroids.
    pub dimension: usize,
    /// The surviving centroids, flat, `dimension` per centroid.
    pub centroids: Vec<f64>,
    /// Each surviving cluster's share `p(c_j)` of the pixel weight.
    pub probabilities: Vec<f64>,
    /// The `λ` used, in squared colour units.
    pub lambda: f64,
    /// The entropy `I(C) = −Σ p ln p` of the final assignment, in nats (equation 1).
    pub entropy: f64,
    /// The weighted mean squared distance of the points to their centroids,
    /// in squared colour units.
    pub distortion: f64,
    /// Iterations run (assignment + update steps).
    pub iterations: usize,
    /// Whether the stopping tolerance was met before the iteration cap.
    pub converged: bool,
}

impl EcvqRun {
    /// The number of surviving centroids.
    pub fn centroid_count(&self) -> usize {
        self.probabilities.len()
    }
}

/// Seeded k-means++ initial centroids (Arthur & Vassilvitskii 2007), D²
/// sampling weighted by the points' weights; `k` distinct points, flat.
pub fn kmeans_plus_plus(
    points: &WeightedPoints,
    k: usize,
    seed: u64,
) -> Result<Vec<f64>, EcvqError> {
    let dim = points.dimension;
    let n = points.len();
    if k == 0 {
        return Err(EcvqError::BadParameter {
            parameter: "clusters",
            value: 0.0,
            expected: "at least 1",
        });
    }
    let distinct = points.weights.iter().filter(|&&w| w > 0.0).count();
    if distinct == 0 {
        return Err(EcvqError::NoPoints {
            source_name: "weighted points",
        });
    }
    if distinct < k {
        return Err(EcvqError::TooFewDistinctPoints {
            distinct,
            clusters: k,
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let point = |i: usize| &points.coordinates[i * dim..(i + 1) * dim];
    let sq =
        |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum() };
    let mut centroids = Vec::with_capacity(k * dim);
    // first: by weight
    let first = sample_index(&points.weights, &mut rng);
    centroids.extend_from_slice(point(first));
    let mut d2: Vec<f64> = (0..n).map(|i| sq(point(i), point(first))).collect();
    while centroids.len() < k * dim {
        let scores: Vec<f64> = d2.iter().zip(&points.weights).map(|(d, w)| d * w).collect();
        let next = sample_index(&scores, &mut rng);
        let c = point(next).to_vec();
        centroids.extend_from_slice(&c);
        for (i, d) in d2.iter_mut().enumerate() {
            let e = sq(point(i), &c);
            if e < *d {
                *d = e;
            }
        }
    }
    Ok(centroids)
}

/// An index drawn with probability proportional to `scores` (all ≥ 0, some > 0).
fn sample_index(scores: &[f64], rng: &mut impl Rng) -> usize {
    let total: f64 = scores.iter().sum();
    let target = rng.random_range(0.0..total);
    let mut acc = 0.0;
    let mut last_positive = 0;
    for (i, &s) in scores.iter().enumerate() {
        if s > 0.0 {
            acc += s;
            last_positive = i;
            if target < acc {
                return i;
            }
        }
    }
    last_positive
}

/// One assignment pass over all points, in parallel chunks combined in order.
fn assign_all(
    points: &WeightedPoints,
    labels: &mut [u32],
    centroids: &[f64],
    penalties: &[f64],
) -> Partial {
    let dim = points.dimension;
    let k = penalties.len();
    let table = SearchTable::new(centroids, penalties, dim);
    let parts: Vec<Partial> = points
        .coordinates
        .par_chunks(CHUNK * dim)
        .zip(points.weights.par_chunks(CHUNK))
        .zip(labels.par_chunks_mut(CHUNK))
        .map(|((c, w), l)| match dim {
            1 => kernels::ecvq::assign_chunk::<1>(c, w, l, &table, k),
            2 => kernels::ecvq::assign_chunk::<2>(c, w, l, &table, k),
            3 => kernels::ecvq::assign_chunk::<3>(c, w, l, &table, k),
            _ => kernels::ecvq::assign_chunk::<4>(c, w, l, &table, k),
        })
        .collect();
    let mut total = Partial {
        weight: vec![0.0; k],
        sums: vec![0.0; k * dim],
        distortion: 0.0,
        changed: 0.0,
    };
    for p in parts {
        total
            .weight
            .iter_mut()
            .zip(&p.weight)
            .for_each(|(a, b)| *a += b);
        total
            .sums
            .iter_mut()
            .zip(&p.sums)
            .for_each(|(a, b)| *a += b);
        total.distortion += p.distortion;
        total.changed += p.changed;
    }
    total
}

/// The entropy `−Σ p ln p` in nats, with `0 ln 0 = 0`.
pub fn entropy(probabilities: &[f64]) -> f64 {
    -probabilities
        .iter()
        .filter(|&&p| p > 0.0)
        .map(|&p| p * p.ln())
        .sum::<f64>()
}

/// One entropy-constrained clustering run (Werner et al., equations 1–4).
///
/// Starts from `initial` centroids (flat) with shares `initial_probabilities`
/// (`None`: `1/k` each, so the first assignment is the plain nearest
/// centroid), then alternates: assign each point to the centroid minimising
/// `|x − c_j|² − λ(−ln p_j)` (ties to the lowest index), re-estimate each
/// cluster's share `p_j` and mean, drop the clusters that emptied. Stops when
/// at most `tolerance` of the weight changed cluster, or after
/// `max_iterations`. With `lambda = 0` this is Lloyd's k-means.
pub fn ecvq(
    points: &WeightedPoints,
    initial: &[f64],
    initial_probabilities: Option<&[f64]>,
    lambda: f64,
    max_iterations: usize,
    tolerance: f64,
) -> Result<EcvqRun, EcvqError> {
    let dim = points.dimension;
    if !(lambda.is_finite() && lambda >= 0.0) {
        return Err(EcvqError::BadParameter {
            parameter: "lambda",
            value: lambda,
            expected: "finite and at least 0",
        });
    }
    if !(tolerance.is_finite() && (0.0..1.0).contains(&tolerance)) {
        return Err(EcvqError::BadParameter {
            parameter: "tolerance",
            value: tolerance,
            expected: "in [0, 1)",
        });
    }
    if max_iterations == 0 {
        return Err(EcvqError::BadParameter {
            parameter: "max_iterations",
            value: 0.0,
            expected: "at least 1",
        });
    }
    if initial.is_empty() || !initial.len().is_multiple_of(dim) {
        return Err(EcvqError::LengthMismatch {
            what: "initial centroids",
            length: initial.len(),
            expected: dim * (initial.len() / dim).max(1),
        });
    }
    let total_weight = points.total_weight();
    if points.is_empty() || total_weight <= 0.0 {
        return Err(EcvqError::NoPoints {
            source_name: "weighted points",
        });
    }
    let k0 = initial.len() / dim;
    let mut probabilities = match initial_probabilities {
        None => vec![1.0 / k0 as f64; k0],
        Some(p) => {
            if p.len() != k0 {
                return Err(EcvqError::LengthMismatch {
                    what: "initial probabilities",
                    length: p.len(),
                    expected: k0,
                });
            }
            if let Some((index, &value)) = p
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v > 0.0 && **v <= 1.0))
            {
                return Err(EcvqError::BadValue {
                    what: "initial probabilities",
                    index,
                    value,
                });
            }
            p.to_vec()
        }
    };
    let mut centroids = initial.to_vec();
    let mut labels = vec![u32::MAX; points.len()];
    let mut iterations = 0;
    let mut converged = false;
    let mut distortion = 0.0;
    while iterations < max_iterations {
        let penalties: Vec<f64> = probabilities.iter().map(|p| lambda * -p.ln()).collect();
        let pass = assign_all(points, &mut labels, &centroids, &penalties);
        iterations += 1;
        distortion = pass.distortion / total_weight;
        // update: shares and means; drop empty clusters (relabel survivors)
        let k = probabilities.len();
        let mut remap = vec![u32::MAX; k];
        let mut new_centroids = Vec::with_capacity(k * dim);
        let mut new_probabilities = Vec::with_capacity(k);
        for (j, slot) in remap.iter_mut().enumerate() {
            let w = pass.weight[j];
            if w > 0.0 {
                *slot = new_probabilities.len() as u32;
                new_probabilities.push(w / total_weight);
                for i in 0..dim {
                    new_centroids.push(pass.sums[j * dim + i] / w);
                }
            }
        }
        if new_probabilities.len() < k {
            labels.par_iter_mut().for_each(|l| *l = remap[*l as usize]);
        }
        centroids = new_centroids;
        probabilities = new_probabilities;
        if iterations > 1 && pass.changed <= tolerance * total_weight {
            converged = true;
            break;
        }
    }
    Ok(EcvqRun {
        dimension: dim,
        entropy: entropy(&probabilities),
        centroids,
        probabilities,
        lambda,
        distortion,
        iterations,
        converged,
    })
}

/// The outcome of a λ search: every run tried and the chosen one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LambdaSearchResult {
    /// The k-means distortion `D₀` the grid is scaled by, in squared colour units.
    pub kmeans_distortion: f64,
    /// `(λ, entropy in nats)` of every run, in the order run.
    pub tried: Vec<(f64, f64)>,
    /// The run with the highest entropy (the smallest `λ` among ties).
    pub best: EcvqRun,
}

/// Search `λ` to maximise the entropy of the clustering (Werner et al.,
/// section II-A: "λ ... whose value maximises the output entropy"; the paper
/// says no more of how it was found).
///
/// Runs k-means (`λ = 0`) from `initial`, then every grid point `g` as
/// `λ = g D₀` warm-started from the k-means solution, then `refinements`
/// golden-section runs on the bracket between the best grid point's
/// neighbours (`grid_then_golden_section`). The result is the run of
/// highest entropy among all of them (the smallest `λ` among ties), so it is
/// never below the best grid point. The entropy curve is jagged near its
/// peak (a small change of `λ` can move a cluster boundary across a dense
/// colour, and the shares jump): golden-section search on its own, over the
/// whole range, can stop on a local best; the grid first finds the right
/// neighbourhood (a test holds the two against a brute-force scan); inside
/// the bracket golden section assumes one peak and can still miss a spike
/// narrower than the bracket's spacing.
pub fn search_lambda(
    points: &WeightedPoints,
    initial: &[f64],
    search: &LambdaSearch,
    max_iterations: usize,
    tolerance: f64,
) -> Result<LambdaSearchResult, EcvqError> {
    if search.grid.is_empty()
        || search.grid[0] != 0.0
        || search.grid.windows(2).any(|w| w[1] <= w[0])
        || search.grid.iter().any(|g| !g.is_finite())
    {
        return Err(EcvqError::BadParameter {
            parameter: "lambda grid",
            value: search.grid.first().copied().unwrap_or(f64::NAN),
            expected: "finite, increasing, starting at 0",
        });
    }
    if search.refinements == 1 {
        return Err(EcvqError::BadParameter {
            parameter: "lambda refinements",
            value: 1.0,
            expected: "0 (no refinement) or at least 2 (golden section starts with two runs)",
        });
    }
    let kmeans = ecvq(points, initial, None, 0.0, max_iterations, tolerance)?;
    let d0 = kmeans.distortion;
    let refinements = if d0 > 0.0 { search.refinements } else { 0 };
    let runs = grid_then_golden_section(
        &search.grid,
        refinements,
        |run: &EcvqRun| run.entropy,
        |g| {
            if g == 0.0 {
                return Ok(kmeans.clone());
            }
            ecvq(
                points,
                &kmeans.centroids,
                Some(&kmeans.probabilities),
                g * d0,
                max_iterations,
                tolerance,
            )
        },
    )?;
    let tried = runs.iter().map(|r| (r.lambda, r.entropy)).collect();
    let mut best = &runs[0];
    for r in &runs[1..] {
        if r.entropy > best.entropy || (r.entropy == best.entropy && r.lambda < best.lambda) {
            best = r;
        }
    }
    Ok(LambdaSearchResult {
        kmeans_distortion: d0,
        tried,
        best: best.clone(),
    })
}

/// The λ search's strategy, on any curve: evaluate `at` on every point of
/// `grid` (increasing), then spend `refinements` evaluations on golden-section
/// search ([`golden_section`]) between the neighbours of the first grid point
/// of highest `value`. Returns every evaluation in the order made.
/// `refinements` is 0 or at least 2; with one grid point there is nothing to
/// refine.
pub(crate) fn grid_then_golden_section<R, E>(
    grid: &[f64],
    refinements: usize,
    value: impl Fn(&R) -> f64,
    mut at: impl FnMut(f64) -> Result<R, E>,
) -> Result<Vec<R>, E> {
    let mut runs = Vec::with_capacity(grid.len() + refinements);
    let mut best_g = 0;
    for (gi, &g) in grid.iter().enumerate() {
        let run = at(g)?;
        if gi > 0 && value(&run) > value(&runs[best_g]) {
            best_g = gi;
        }
        runs.push(run);
    }
    if refinements > 0 && grid.len() > 1 {
        let lo = grid[best_g.saturating_sub(1)];
        let hi = grid[(best_g + 1).min(grid.len() - 1)];
        runs.extend(golden_section(lo, hi, refinements, value, at)?);
    }
    Ok(runs)
}

/// Golden-section search for a maximum of `at`'s `value` on `[lo, hi]` with
/// `evaluations` evaluations (0, or at least 2: the first two place the
/// bracket's inner points `hi − φ(hi − lo)` and `lo + φ(hi − lo)`, φ = (√5 −
/// 1)/2; each further one shrinks the bracket by φ towards the better inner
/// point, ties to the lower). Finds the maximum of a unimodal curve; on a
/// jagged one it can stop on a local best. Returns every evaluation in the
/// order made.
pub(crate) fn golden_section<R, E>(
    mut lo: f64,
    mut hi: f64,
    evaluations: usize,
    value: impl Fn(&R) -> f64,
    mut at: impl FnMut(f64) -> Result<R, E>,
) -> Result<Vec<R>, E> {
    let mut runs = Vec::with_capacity(evaluations);
    if evaluations == 0 {
        return Ok(runs);
    }
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut a = hi - phi * (hi - lo);
    let mut b = lo + phi * (hi - lo);
    // Indices into `runs` of the inner points' evaluations.
    runs.push(at(a)?);
    runs.push(at(b)?);
    let (mut ia, mut ib) = (0, 1);
    for _ in 2..evaluations {
        if value(&runs[ia]) >= value(&runs[ib]) {
            hi = b;
            b = a;
            ib = ia;
            a = hi - phi * (hi - lo);
            runs.push(at(a)?);
            ia = runs.len() - 1;
        } else {
            lo = a;
            a = b;
            ia = ib;
            b = lo + phi * (hi - lo);
            runs.push(at(b)?);
            ib = runs.len() - 1;
        }
    }
    Ok(runs)
}

/// A trained entropy-constrained colour clustering: centroids in RGB or HS,
/// and the penalties `λ e_j` that bin an image's pixels (Werner et al., II-A).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EntropyConstrainedClustering {
    space: EcvqColourSpace,
    run: EcvqRun,
    penalties: Vec<f64>,
    /// For HS: the cluster of each of the 65,536 quantised (H, S) keys.
    #[serde(skip)]
    lookup: Vec<u16>,
    search: Option<Vec<(f64, f64)>>,
}

impl EntropyConstrainedClustering {
    /// Train on the pixels of `rings` (Werner et al., II-A): merge them by
    /// quantised colour, seed k-means++ with `parameters.seed`, then choose
    /// `λ` as `parameters.lambda` says.
    pub fn train<R: Borrow<Ring> + Sync>(
        rings: &[R],
        parameters: &EcvqParameters,
    ) -> Result<Self, EcvqError> {
        if rings.is_empty() {
            return Err(EcvqError::NoPoints {
                source_name: "rings",
            });
        }
        let points = WeightedPoints::from_rings_merged(
            rings,
            parameters.space,
            parameters.pixel_stride,
            parameters.rgb_bits,
        )?;
        Self::train_points(&points, parameters)
    }

    /// Train on points already in `parameters.space`'s coordinates (RGB:
    /// channel values; HS: the `(S cos H, S sin H)` disc in 0..=255 units).
    pub fn train_points(
        points: &WeightedPoints,
        parameters: &EcvqParameters,
    ) -> Result<Self, EcvqError> {
        if points.dimension() != parameters.space.dimension() {
            return Err(EcvqError::UnsupportedDimension {
                dimension: points.dimension(),
            });
        }
        if parameters.clusters == 0 || parameters.clusters > usize::from(u16::MAX) {
            return Err(EcvqError::BadParameter {
                parameter: "clusters",
                value: parameters.clusters as f64,
                expected: "1 to 65535",
            });
        }
        let initial = kmeans_plus_plus(points, parameters.clusters, parameters.seed)?;
        let (run, search) = match &parameters.lambda {
            LambdaChoice::Fixed(lambda) => (
                ecvq(
                    points,
                    &initial,
                    None,
                    *lambda,
                    parameters.max_iterations,
                    parameters.tolerance,
                )?,
                None,
            ),
            LambdaChoice::Search(search) => {
                let r = search_lambda(
                    points,
                    &initial,
                    search,
                    parameters.max_iterations,
                    parameters.tolerance,
                )?;
                (r.best, Some(r.tried))
            }
        };
        Ok(Self::from_run(parameters.space, run, search))
    }

    fn from_run(space: EcvqColourSpace, mut run: EcvqRun, search: Option<Vec<(f64, f64)>>) -> Self {
        let order = bin_order(space, &run.centroids);
        let dim = run.dimension;
        run.centroids = order
            .iter()
            .flat_map(|&j| run.centroids[j * dim..(j + 1) * dim].to_vec())
            .collect();
        run.probabilities = order.iter().map(|&j| run.probabilities[j]).collect();
        let penalties: Vec<f64> = run
            .probabilities
            .iter()
            .map(|p| run.lambda * -p.ln())
            .collect();
        let mut me = Self {
            space,
            run,
            penalties,
            lookup: Vec::new(),
            search,
        };
        me.build_lookup();
        me
    }

    fn build_lookup(&mut self) {
        if self.space == EcvqColourSpace::HueSaturation {
            let lookup = (0..=u16::MAX)
                .into_par_iter()
                .map(|key| self.nearest(&hs_point(key)) as u16)
                .collect();
            self.lookup = lookup;
        }
    }

    /// The cluster minimising `|x − c_j|² − λ e_j` (ties to the lowest index).
    fn nearest(&self, x: &[f64]) -> usize {
        let dim = self.run.dimension;
        let mut best = 0;
        let mut best_cost = f64::INFINITY;
        for (j, (c, pen)) in self
            .run
            .centroids
            .chunks_exact(dim)
            .zip(&self.penalties)
            .enumerate()
        {
            let d: f64 = x.iter().zip(c).map(|(a, b)| (a - b) * (a - b)).sum();
            let cost = d - pen;
            if cost < best_cost {
                best_cost = cost;
                best = j;
            }
        }
        best
    }

    /// The colour space.
    pub fn space(&self) -> EcvqColourSpace {
        self.space
    }

    /// The number of centroids (clusters that emptied were dropped).
    pub fn centroid_count(&self) -> usize {
        self.run.centroid_count()
    }

    /// The centroids, flat, [`EcvqColourSpace::dimension`] per centroid.
    pub fn centroids(&self) -> &[f64] {
        &self.run.centroids
    }

    /// The chosen `λ`, in squared colour units.
    pub fn lambda(&self) -> f64 {
        self.run.lambda
    }

    /// The entropy of the training clustering, in nats.
    pub fn entropy(&self) -> f64 {
        self.run.entropy
    }

    /// The run that produced the centroids.
    pub fn run(&self) -> &EcvqRun {
        &self.run
    }

    /// `(λ, entropy)` of every run of the λ search, when `λ` was searched.
    pub fn search_trace(&self) -> Option<&[(f64, f64)]> {
        self.search.as_deref()
    }

    /// The cluster a pixel falls in.
    pub fn cluster_of(&self, pixel: [u8; 3]) -> usize {
        match self.space {
            EcvqColourSpace::HueSaturation => {
                let key = hs_key(pixel) as usize;
                if self.lookup.len() == 1 << 16 {
                    usize::from(self.lookup[key])
                } else {
                    self.nearest(&hs_point(key as u16))
                }
            }
            EcvqColourSpace::Rgb => self.nearest(&[
                f64::from(pixel[0]),
                f64::from(pixel[1]),
                f64::from(pixel[2]),
            ]),
        }
    }

    /// An image's feature: the normalised histogram of its pixels over the
    /// centroids (Werner et al., II-A). An empty ring gives all zeros.
    pub fn histogram(&self, ring: &Ring) -> EcvqHistogram {
        let mut counts = vec![0u32; self.centroid_count()];
        if self.space == EcvqColourSpace::HueSaturation && self.lookup.len() != 1 << 16 {
            // deserialised: the table was skipped
            let mut me = self.clone();
            me.build_lookup();
            return me.histogram(ring);
        }
        for &p in &ring.pixels {
            counts[self.cluster_of(p)] += 1;
        }
        let n = ring.pixels.len().max(1) as f64;
        EcvqHistogram(counts.iter().map(|&c| f64::from(c) / n).collect())
    }
}

/// The order the bins of a trained clustering are put in (see the module
/// docs): the indices of `centroids` (flat, `space.dimension()` each) sorted
/// in HS by hue angle in [0, 2π) then saturation, in RGB by Rec. 601 luma
/// then R, G, B; ties keep their index order.
pub fn bin_order(space: EcvqColourSpace, centroids: &[f64]) -> Vec<usize> {
    let dim = space.dimension();
    let keys: Vec<[f64; 4]> = centroids
        .chunks_exact(dim)
        .map(|c| match space {
            EcvqColourSpace::HueSaturation => {
                let hue = c[1].atan2(c[0]);
                // + 0.0 turns the −0 of atan2(−0, x) into +0.
                let hue = if hue < 0.0 { hue + TAU } else { hue + 0.0 };
                [hue, c[0].hypot(c[1]), 0.0, 0.0]
            }
            EcvqColourSpace::Rgb => [0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2], c[0], c[1], c[2]],
        })
        .collect();
    let mut order: Vec<usize> = (0..keys.len()).collect();
    // A stable sort on a total order: equal keys keep their index order.
    order.sort_by(|&a, &b| {
        keys[a]
            .iter()
            .zip(&keys[b])
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    order
}

/// An image's entropy-constrained colour histogram: the share of its pixels
/// in each cluster, summing to 1 (Werner et al., II-A).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EcvqHistogram(pub Vec<f64>);

impl EcvqHistogram {
    /// The bins.
    pub fn bins(&self) -> &[f64] {
        &self.0
    }
}

/// The 16-bit key of a pixel's quantised (H, S): [`colour::rgb_to_hsi_hs_u8`]'s
/// hue level in the high byte, its saturation level in the low.
fn hs_key(p: [u8; 3]) -> u16 {
    let [h, s] = colour::rgb_to_hsi_hs_u8(p);
    (u16::from(h) << 8) | u16::from(s)
}

/// The point `(S cos H, S sin H)` of a quantised HS key, `S` in 0..=255 units.
fn hs_point(key: u16) -> [f64; 2] {
    let h = f64::from(key >> 8) * TAU / 256.0;
    let s = f64::from(key & 0xff);
    [s * h.cos(), s * h.sin()]
}

fn rgb_key(p: [u8; 3]) -> u32 {
    (u32::from(p[0]) << 16) | (u32::from(p[1]) << 8) | u32::from(p[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lloyd's k-means written out plainly: nearest centroid (ties to the
    /// lowest index), means, until no point moves. Returns centroids and
    /// the number of assignment passes.
    fn reference_lloyd(points: &[[f64; 2]], init: &[[f64; 2]]) -> (Vec<[f64; 2]>, usize) {
        let mut c = init.to_vec();
        let mut labels = vec![usize::MAX; points.len()];
        let mut passes = 0;
        loop {
            passes += 1;
            let mut moved = 0;
            for (p, l) in points.iter().zip(labels.iter_mut()) {
                let mut best = 0;
                let mut bd = f64::INFINITY;
                for (j, cj) in c.iter().enumerate() {
                    let d = (p[0] - cj[0]) * (p[0] - cj[0]) + (p[1] - cj[1]) * (p[1] - cj[1]);
                    if d < bd {
                        bd = d;
                        best = j;
                    }
                }
                if *l != best {
                    moved += 1;
                    *l = best;
                }
            }
            let mut sums = vec![[0.0, 0.0]; c.len()];
            let mut n = vec![0.0; c.len()];
            for (p, &l) in points.iter().zip(&labels) {
                sums[l][0] += 1.0 * p[0];
                sums[l][1] += 1.0 * p[1];
                n[l] += 1.0;
            }
            for j in 0..c.len() {
                assert!(n[j] > 0.0, "test data must not empty a cluster");
                c[j] = [sums[j][0] / n[j], sums[j][1] / n[j]];
            }
            if passes > 1 && moved == 0 {
                return (c, passes);
            }
        }
    }

    fn blobs(seed: u64, n: usize) -> Vec<[f64; 2]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let centres = [[10.0, 10.0], [60.0, 20.0], [30.0, 70.0], [80.0, 80.0]];
        (0..n)
            .map(|i| {
                let c = centres[i % 4];
                [
                    c[0] + rng.random_range(-15.0..15.0),
                    c[1] + rng.random_range(-15.0..15.0),
                ]
            })
            .collect()
    }

    #[test]
    fn rgb_colours_merge_by_their_top_bits_at_their_mean() {
        // Four pixels: (0, 0, 0) x2, (3, 2, 1), (4, 0, 0). With 6 bits the
        // cells are 4 codes wide: the first three share cell (0, 0, 0), mean
        // (1, 2/3, 1/3); (4, 0, 0) is alone. With 8 bits, three points.
        let mut ring = Ring::filled(4, 1, [0, 0, 0]);
        ring.pixels[2] = [3, 2, 1];
        ring.pixels[3] = [4, 0, 0];
        let exact = WeightedPoints::from_rings(&[&ring], EcvqColourSpace::Rgb, 1).unwrap();
        assert_eq!(exact.weights(), &[2.0, 1.0, 1.0]);
        let merged =
            WeightedPoints::from_rings_merged(&[&ring], EcvqColourSpace::Rgb, 1, 6).unwrap();
        assert_eq!(merged.weights(), &[3.0, 1.0]);
        let c = merged.coordinates();
        assert!((c[0] - 1.0).abs() < 1e-12 && (c[1] - 2.0 / 3.0).abs() < 1e-12);
        assert!((c[2] - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(&c[3..], &[4.0, 0.0, 0.0]);
        assert!(WeightedPoints::from_rings_merged(&[&ring], EcvqColourSpace::Rgb, 1, 0).is_err());
    }

    #[test]
    fn lambda_zero_is_lloyds_kmeans_bit_for_bit() {
        let pts = blobs(7, 400);
        let init: Vec<[f64; 2]> = pts[..6].to_vec();
        let (reference, passes) = reference_lloyd(&pts, &init);
        let wp = WeightedPoints::unweighted(2, pts.iter().flatten().copied().collect()).unwrap();
        let flat_init: Vec<f64> = init.iter().flatten().copied().collect();
        let run = ecvq(&wp, &flat_init, None, 0.0, 1000, 0.0).unwrap();
        assert!(run.converged);
        assert_eq!(run.iterations, passes);
        let got: Vec<f64> = run.centroids.clone();
        let want: Vec<f64> = reference.iter().flatten().copied().collect();
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            assert_eq!(g.to_bits(), w.to_bits(), "{got:?} vs {want:?}");
        }
    }

    #[test]
    fn kmeans_hand_example() {
        // 1-D points 0, 1, 9, 10 from centroids 0 and 1:
        // pass 1: 0→c0; 1, 9, 10→c1, so c0 = 0, c1 = 20/3;
        // pass 2: 1 is nearer 0 (1 < 5.67): c0 = 0.5, c1 = 9.5; pass 3: no move.
        // Shares 1/2 each: entropy ln 2; distortion 4 × 0.25 / 4 = 0.25.
        let wp = WeightedPoints::unweighted(1, vec![0.0, 1.0, 9.0, 10.0]).unwrap();
        let run = ecvq(&wp, &[0.0, 1.0], None, 0.0, 100, 0.0).unwrap();
        assert_eq!(run.centroids, vec![0.5, 9.5]);
        assert_eq!(run.iterations, 3);
        assert!((run.entropy - 2f64.ln()).abs() < 1e-15);
        assert!((run.distortion - 0.25).abs() < 1e-15);
    }

    #[test]
    fn penalty_sign_follows_werner() {
        // Points 0, 1, 4.5, 10; centroids 0 and 10 with shares 0.75 and 0.25; λ = 10.
        // x = 4.5: to c0 20.25 + 10 ln 0.75 = 17.373; to c1 30.25 + 10 ln 0.25 = 16.387
        // → c1 (plain nearest, or Chou's sign, would give c0).
        // 0 and 1 stay with c0. One pass: c0 = 0.5, c1 = 7.25, shares 0.5 / 0.5.
        let wp = WeightedPoints::unweighted(1, vec![0.0, 1.0, 4.5, 10.0]).unwrap();
        let run = ecvq(&wp, &[0.0, 10.0], Some(&[0.75, 0.25]), 10.0, 1, 0.0).unwrap();
        assert_eq!(run.centroids, vec![0.5, 7.25]);
        assert_eq!(run.probabilities, vec![0.5, 0.5]);
        assert!(!run.converged);
    }

    #[test]
    fn empty_cluster_is_dropped() {
        // A centroid far from all points (1000) wins nothing and is dropped.
        let wp = WeightedPoints::unweighted(1, vec![0.0, 1.0, 9.0, 10.0]).unwrap();
        let run = ecvq(&wp, &[0.0, 10.0, 1000.0], None, 0.0, 100, 0.0).unwrap();
        assert_eq!(run.centroid_count(), 2);
        assert_eq!(run.centroids, vec![0.5, 9.5]);
    }

    #[test]
    fn search_raises_entropy_on_skewed_data() {
        // 2-D: one dense blob with 90 % of the points, three sparse ones.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut coords = Vec::new();
        for i in 0..2000 {
            let (cx, cy, r) = if i % 10 < 9 {
                (50.0, 50.0, 20.0)
            } else {
                [(150.0, 50.0, 5.0), (50.0, 150.0, 5.0), (150.0, 150.0, 5.0)][i % 3]
            };
            coords.push(cx + rng.random_range(-r..r));
            coords.push(cy + rng.random_range(-r..r));
        }
        let wp = WeightedPoints::unweighted(2, coords).unwrap();
        let init = kmeans_plus_plus(&wp, 8, 1).unwrap();
        let result = search_lambda(&wp, &init, &LambdaSearch::default(), 200, 0.0).unwrap();
        let (l0, h0) = result.tried[0];
        assert_eq!(l0, 0.0);
        assert!(result.best.lambda > 0.0);
        assert!(result.best.entropy > h0 + 1e-3, "{result:?}");
        assert!(result.best.entropy <= 8f64.ln() + 1e-12);
    }

    /// A curve like the λ search's entropy near its peak, made by hand: a
    /// broad bump of height 1 at g = 2.5 and a narrow spike of height 1.3 at
    /// g = 0.2 (its maximum, 1.3 + e^(−5.29) ≈ 1.305, by hand).
    fn jagged(g: f64) -> f64 {
        (-((g - 2.5) / 1.0).powi(2)).exp() + 1.3 * (-((g - 0.2) / 0.08).powi(2)).exp()
    }

    fn best_of(runs: &[(f64, f64)]) -> (f64, f64) {
        runs.iter().copied().fold(
            (f64::NAN, f64::NEG_INFINITY),
            |b, r| if r.1 > b.1 { r } else { b },
        )
    }

    #[test]
    fn grid_first_finds_the_peak_golden_section_alone_stops_on_a_local_best() {
        let at = |g: f64| Ok::<_, ()>((g, jagged(g)));
        let value = |r: &(f64, f64)| r.1;
        // Brute force: 40,001 points over the default grid's range [0, 4].
        let brute = (0..=40_000)
            .map(|i| {
                let g = i as f64 * 1e-4;
                (g, jagged(g))
            })
            .collect::<Vec<_>>();
        let brute = best_of(&brute);
        assert!(
            (brute.0 - 0.2).abs() < 1e-3 && (brute.1 - 1.305).abs() < 1e-3,
            "{brute:?}"
        );
        // Golden section alone over the whole range, with more runs than the
        // search spends: its first inner points (1.53, 2.47) point it at the bump.
        let alone = golden_section(0.0, 4.0, 12, value, at).unwrap();
        assert_eq!(alone.len(), 12);
        let alone = best_of(&alone);
        assert!((alone.0 - 2.5).abs() < 0.05 && alone.1 < 1.01, "{alone:?}");
        // The search's strategy: the default grid, then its 6 refinement runs.
        let search = LambdaSearch::default();
        let runs = grid_then_golden_section(&search.grid, search.refinements, value, at).unwrap();
        assert_eq!(runs.len(), search.grid.len() + search.refinements);
        let found = best_of(&runs);
        assert!((found.0 - brute.0).abs() < 0.02, "{found:?} vs {brute:?}");
        assert!(brute.1 - found.1 < 0.1, "{found:?} vs {brute:?}");
    }

    #[test]
    fn golden_section_on_a_parabola_by_hand() {
        // −(g − 1)² on [0, 4]: inner points 4 − 0.618·4 = 1.528 and 2.472;
        // the first is better, so the bracket becomes [0, 2.472] and the
        // next run is at 2.472 − 0.618·2.472 = 0.944.
        let runs = golden_section(
            0.0,
            4.0,
            3,
            |r: &(f64, f64)| r.1,
            |g| Ok::<_, ()>((g, -(g - 1.0) * (g - 1.0))),
        )
        .unwrap();
        let phi = (5f64.sqrt() - 1.0) / 2.0;
        let b = 4.0 * phi;
        assert_eq!(
            runs.iter().map(|r| r.0).collect::<Vec<_>>(),
            vec![4.0 - b, b, b - phi * b]
        );
        assert!((runs[2].0 - 0.944).abs() < 1e-3);
        assert!(
            golden_section(0.0, 4.0, 0, |r: &(f64, f64)| r.1, |g| Ok::<_, ()>((g, g)))
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn one_refinement_run_is_refused() {
        let wp = WeightedPoints::unweighted(1, vec![0.0, 1.0, 9.0, 10.0]).unwrap();
        let search = LambdaSearch {
            refinements: 1,
            ..Default::default()
        };
        let err = search_lambda(&wp, &[0.0, 10.0], &search, 100, 0.0).unwrap_err();
        assert!(err.to_string().contains("refinements = 1"), "{err}");
    }

    #[test]
    fn hue_saturation_points_wrap_around_the_hue_circle() {
        // Pure red: hue 0°, S = 1 → levels (0, 255) → point (255, 0).
        // Pure green: hue 120° → level floor(120·256/360) = 85 → angle 85·2π/256.
        assert_eq!(hs_point(hs_key([255, 0, 0])), [255.0, 0.0]);
        let g = hs_point(hs_key([0, 255, 0]));
        let angle = 85.0 * TAU / 256.0;
        assert!((g[0] - 255.0 * angle.cos()).abs() < 1e-9);
        assert!((g[1] - 255.0 * angle.sin()).abs() < 1e-9);
        // Every grey is the origin, whatever its intensity.
        assert_eq!(hs_point(hs_key([90, 90, 90])), [0.0, 0.0]);
        assert_eq!(hs_point(hs_key([200, 200, 200])), [0.0, 0.0]);
        // Hue level 255 sits next to level 0: chord 2·S·sin(π/256).
        let a = hs_point((255 << 8) | 200);
        let b = hs_point(200);
        let gap = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        assert!((gap - 2.0 * 200.0 * (TAU / 512.0).sin()).abs() < 1e-9);
    }

    #[test]
    fn histogram_of_two_colour_rings() {
        // Training rings of pure red and pure blue, 2 clusters: each ring's
        // histogram is all in one bin, and a half-red half-blue ring is 1/2, 1/2.
        let red = Ring::filled(8, 2, [255, 0, 0]);
        let blue = Ring::filled(8, 2, [0, 0, 255]);
        let mut mixed = Ring::filled(8, 2, [255, 0, 0]);
        for p in mixed.pixels.iter_mut().take(8) {
            *p = [0, 0, 255];
        }
        for space in [EcvqColourSpace::Rgb, EcvqColourSpace::HueSaturation] {
            let params = EcvqParameters {
                clusters: 2,
                space,
                ..Default::default()
            };
            let c = EntropyConstrainedClustering::train(&[&red, &blue], &params).unwrap();
            let hr = c.histogram(&red);
            let hb = c.histogram(&blue);
            assert_eq!(hr.bins().iter().sum::<f64>(), 1.0);
            assert!(hr.bins().contains(&1.0) && hb.bins().contains(&1.0));
            assert_ne!(hr, hb);
            assert_eq!(c.histogram(&mixed).bins(), &[0.5, 0.5]);
        }
    }

    #[test]
    fn training_is_deterministic_and_errors_are_clear() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let rings: Vec<Ring> = (0..4)
            .map(|_| {
                let mut r = Ring::filled(36, 4, [0, 0, 0]);
                for p in r.pixels.iter_mut() {
                    *p = [rng.random(), rng.random(), rng.random()];
                }
                r
            })
            .collect();
        let params = EcvqParameters {
            clusters: 8,
            ..Default::default()
        };
        let a = EntropyConstrainedClustering::train(&rings, &params).unwrap();
        let b = EntropyConstrainedClustering::train(&rings, &params).unwrap();
        assert_eq!(a, b);
        let bits = |c: &EntropyConstrainedClustering| -> Vec<u64> {
            c.centroids().iter().map(|v| v.to_bits()).collect()
        };
        assert_eq!(bits(&a), bits(&b));
        let none: [Ring; 0] = [];
        assert_eq!(
            EntropyConstrainedClustering::train(&none, &params),
            Err(EcvqError::NoPoints {
                source_name: "rings"
            })
        );
        let one = [Ring::filled(4, 1, [1, 2, 3])];
        assert_eq!(
            EntropyConstrainedClustering::train(&one, &params),
            Err(EcvqError::TooFewDistinctPoints {
                distinct: 1,
                clusters: 8
            })
        );
        assert!(matches!(
            WeightedPoints::new(2, vec![0.0, f64::NAN], vec![1.0]),
            Err(EcvqError::BadValue { index: 1, .. })
        ));
    }

    /// A ring of `n` pixels of each colour, one row.
    fn ring_of(colours: &[[u8; 3]], n: usize) -> Ring {
        let pixels: Vec<[u8; 3]> = colours
            .iter()
            .flat_map(|&c| std::iter::repeat_n(c, n))
            .collect();
        Ring {
            width: pixels.len(),
            height: 1,
            pixels,
        }
    }

    #[test]
    fn bins_are_ordered_by_luminance_in_rgb_and_by_hue_in_hs_whatever_the_seed() {
        // RGB: shades of red (luma about 57), white (about 247) and black
        // (about 7), listed so that no seed's order is the rule's by chance
        // for all seeds.
        let red = [[200, 0, 0], [190, 5, 5], [210, 0, 0]];
        let white = [[250, 250, 250], [245, 245, 245], [240, 240, 240]];
        let black = [[10, 10, 10], [5, 5, 5], [0, 0, 0]];
        let all: Vec<[u8; 3]> = [red, white, black].concat();
        let rings = [ring_of(&all, 20)];
        let mixed = ring_of(
            &[[200, 0, 0], [250, 250, 250], [250, 250, 250], [0, 0, 0]],
            5,
        );
        let mut seeds_orders = std::collections::BTreeSet::new();
        let mut histograms = Vec::new();
        for seed in 0..8 {
            let params = EcvqParameters {
                clusters: 3,
                space: EcvqColourSpace::Rgb,
                lambda: LambdaChoice::Fixed(0.0),
                seed,
                ..Default::default()
            };
            let points = WeightedPoints::from_rings(&rings, EcvqColourSpace::Rgb, 1).unwrap();
            // The seeding's own order (the first centroid k-means++ picks).
            let initial = kmeans_plus_plus(&points, 3, seed).unwrap();
            seeds_orders.insert(initial[..3].iter().map(|v| *v as i64).collect::<Vec<_>>());
            let c = EntropyConstrainedClustering::train(&rings, &params).unwrap();
            let lumas: Vec<f64> = c
                .centroids()
                .chunks_exact(3)
                .map(|c| 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2])
                .collect();
            // Black (luma 5), red (about 117 x 0.299 = 59.8), white (245).
            assert!(
                lumas[0] < 10.0 && (50.0..70.0).contains(&lumas[1]) && lumas[2] > 240.0,
                "{lumas:?}"
            );
            // A red pixel falls in bin 1.
            assert_eq!(c.cluster_of([200, 0, 0]), 1);
            histograms.push(c.histogram(&mixed).0);
        }
        assert!(
            seeds_orders.len() > 1,
            "the seeds should start in different orders"
        );
        // The same bins, so the same Kolmogorov distances, for every seed:
        // black 1/4, red 1/4, white 1/2.
        for h in &histograms {
            assert_eq!(h, &vec![0.25, 0.25, 0.5]);
        }
        let ks = |a: &[f64], b: &[f64]| crate::colour::dissimilarity::kolmogorov_smirnov(a, b);
        let only_red = [0.0, 1.0, 0.0];
        // Cumulative (0.25, 0.5, 1) against (0, 1, 1): max |0.25|, |0.5|: 0.5.
        assert!((ks(&histograms[0], &only_red) - 0.5).abs() < 1e-12);

        // HS: saturated blue (hue 240 deg), green (120), yellow (60) and
        // red (0): bins in hue order red, yellow, green, blue.
        let colours = [
            [0, 0, 255],
            [10, 10, 250],
            [0, 255, 0],
            [10, 250, 10],
            [255, 255, 0],
            [250, 250, 10],
            [255, 0, 0],
            [250, 10, 10],
        ];
        let rings = [ring_of(&colours, 20)];
        for seed in 0..8 {
            let params = EcvqParameters {
                clusters: 4,
                space: EcvqColourSpace::HueSaturation,
                lambda: LambdaChoice::Fixed(0.0),
                seed,
                ..Default::default()
            };
            let c = EntropyConstrainedClustering::train(&rings, &params).unwrap();
            let hues: Vec<f64> = c
                .centroids()
                .chunks_exact(2)
                .map(|c| c[1].atan2(c[0]).rem_euclid(TAU).to_degrees())
                .collect();
            for (h, want) in hues.iter().zip([0.0, 60.0, 120.0, 240.0]) {
                // Within 3 degrees (hue levels are 360/256 degrees apart, and the
                // shades pull the means a little).
                let off = (h - want + 180.0).rem_euclid(360.0) - 180.0;
                assert!(off.abs() < 3.0, "seed {seed}: {hues:?}");
            }
            assert_eq!(c.cluster_of([255, 255, 0]), 1);
            assert_eq!(c.cluster_of([0, 0, 255]), 3);
        }
        // The rule itself, by hand: hue 350 deg sorts after hue 10 deg; equal
        // hues by saturation; a grey at the origin has hue 0.
        let at = |deg: f64, s: f64| {
            let r = deg.to_radians();
            [s * r.cos(), s * r.sin()]
        };
        let centroids: Vec<f64> = [
            at(350.0, 100.0),
            at(10.0, 200.0),
            at(10.0, 50.0),
            [0.0, -0.0],
        ]
        .concat();
        assert_eq!(
            bin_order(EcvqColourSpace::HueSaturation, &centroids),
            vec![3, 2, 1, 0]
        );
        // RGB: luma, then R: (0, 0, 255) has luma 29.07, (0, 50, 0) 29.35,
        // (97, 0, 0) 29.003, and (97, 0, 0) ties (97, 0, 0) by index.
        let centroids = [
            0.0, 0.0, 255.0, 0.0, 50.0, 0.0, 97.0, 0.0, 0.0, 97.0, 0.0, 0.0,
        ];
        assert_eq!(
            bin_order(EcvqColourSpace::Rgb, &centroids),
            vec![2, 3, 0, 1]
        );
    }
}
