//! Colour histograms of panoramic rings.
//!
//! - [`band_histograms`]: Ulrich & Nourbakhsh's six one-dimensional band
//!   histograms (section 4): H, L, S from HLS and either R, G, B or
//!   normalised r, g, b ([`BandSet`]); one histogram per band, 256 bins by
//!   default, normalised to sum 1, then low-pass filtered with an average
//!   filter (5 bins wide by default).
//! - [`plain_rgb_histogram`] and [`plain_hs_histogram`]: Werner et al.'s
//!   baseline histograms (section III, figure 4): N bins per band (100 by
//!   default) for R, G, B (3N values) and for H, S of HSI (2N values).
//!
//! Every band is first reduced to 8-bit values (0..=255: HLS as OpenCV's
//! `COLOR_RGB2HLS_FULL`, see [`crate::colour`]); with `bins` bins, value `v`
//! falls in bin `floor(v · bins / 256)`.

use crate::colour;
use crate::observation::Ring;
use serde::{Deserialize, Serialize};

/// The number of bands of [`BandHistograms`].
pub const BANDS: usize = 6;

/// The second triple of Ulrich & Nourbakhsh's six bands (section 4: "either
/// the RGB or the normalized RGB color bands", whichever performs better in
/// the environment).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BandSet {
    /// Bands 3, 4, 5 are R, G, B.
    #[default]
    Rgb,
    /// Bands 3, 4, 5 are normalised r, g, b (`c / (R + G + B)`, on 8 bits by
    /// [`colour::normalised_rgb_u8`]).
    NormalisedRgb,
}

impl BandSet {
    /// The six bands' names, in order.
    pub fn band_names(self) -> [&'static str; BANDS] {
        match self {
            BandSet::Rgb => ["H", "L", "S", "R", "G", "B"],
            BandSet::NormalisedRgb => ["H", "L", "S", "r", "g", "b"],
        }
    }
}

/// Parameters of Ulrich & Nourbakhsh's band histograms (section 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BandHistogramParameters {
    /// Bins per band, 1..=256. Default 256 (one per 8-bit value; the paper's
    /// histograms of 1 kilobyte for six bands suggest fewer, but it does not
    /// say how many, and the peer script uses 256).
    pub bins: usize,
    /// Width of the average (box) filter, in bins: odd, at least 1 (1 turns
    /// the filter off). Default 5. The paper gives no width; 5 is the peer
    /// script's. The filter pads with zeros at both ends (also for the
    /// circular hue band), so a filtered histogram with mass near its ends sums
    /// to a little less than 1.
    pub filter_width: usize,
    /// Which second triple of bands to use. Default [`BandSet::Rgb`].
    pub band_set: BandSet,
}

impl Default for BandHistogramParameters {
    fn default() -> Self {
        Self {
            bins: 256,
            filter_width: 5,
            band_set: BandSet::Rgb,
        }
    }
}

/// What is wrong with a histogram's input or parameters.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum HistogramError {
    /// The number of bins is outside 1..=256.
    #[error("histogram bins = {bins} is out of range (1..=256)")]
    BadBins {
        /// The offending number of bins.
        bins: usize,
    },
    /// The filter width is even or zero.
    #[error("filter width = {width} bins must be odd and at least 1")]
    BadFilterWidth {
        /// The offending width.
        width: usize,
    },
    /// The ring has no pixels.
    #[error("ring of {width} x {height} pixels has no pixels to count")]
    EmptyRing {
        /// The ring's width.
        width: usize,
        /// The ring's height.
        height: usize,
    },
    /// The ring's pixel buffer does not match its size.
    #[error("ring of {width} x {height} pixels holds {pixels} pixels")]
    RingSizeMismatch {
        /// The ring's width.
        width: usize,
        /// The ring's height.
        height: usize,
        /// The number of pixels it holds.
        pixels: usize,
    },
    /// The ring has more pixels than the 32-bit counters hold.
    #[error("ring of {pixels} pixels is too large to count (at most 4,294,967,295)")]
    TooManyPixels {
        /// The number of pixels.
        pixels: usize,
    },
    /// Values given to [`BandHistograms::from_values`] do not fill six bands.
    #[error("{len} values do not make {BANDS} bands of {bins} bins")]
    BadLength {
        /// The number of values.
        len: usize,
        /// The bins per band asked for.
        bins: usize,
    },
}

/// Six band histograms of one image, band after band in one contiguous buffer
/// (`6 × bins` values, band `b`'s bin `i` at `b · bins + i`).
///
/// Stored as `f64`: the dissimilarities take `f64` slices, Jeffrey divergence
/// takes logarithms of small bins, and six 256-bin bands are only 12 KiB per
/// image. The matcher that must be fast (Ulrich's classifier) keeps its own
/// `f32` copy of the references for its screening pass (see
/// [`crate::ulrich::JeffreyIndex`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BandHistograms {
    bins: usize,
    values: Vec<f64>,
}

impl BandHistograms {
    /// Wraps `6 × bins` values, band after band.
    pub fn from_values(bins: usize, values: Vec<f64>) -> Result<Self, HistogramError> {
        if bins == 0 || values.len() != BANDS * bins {
            return Err(HistogramError::BadLength {
                len: values.len(),
                bins,
            });
        }
        Ok(Self { bins, values })
    }

    /// Bins per band.
    pub fn bins(&self) -> usize {
        self.bins
    }

    /// Band `band` (0..6: H, L, S, then R, G, B or r, g, b).
    ///
    /// # Panics
    /// If `band >= 6`.
    pub fn band(&self, band: usize) -> &[f64] {
        &self.values[band * self.bins..(band + 1) * self.bins]
    }

    /// All values, band after band.
    pub fn as_slice(&self) -> &[f64] {
        &self.values
    }
}

fn check_ring(ring: &Ring) -> Result<(), HistogramError> {
    if ring.pixels.len() != ring.width * ring.height {
        return Err(HistogramError::RingSizeMismatch {
            width: ring.width,
            height: ring.height,
            pixels: ring.pixels.len(),
        });
    }
    if ring.pixels.is_empty() {
        return Err(HistogramError::EmptyRing {
            width: ring.width,
            height: ring.height,
        });
    }
    Ok(())
}

/// Raw counts of the six 8-bit bands (H, L, S, then R, G, B or r, g, b) of
/// `pixels`: `counts[b][v]` is the number of pixels whose band `b` has value
/// `v`. The counters are 32-bit: beyond `u32::MAX` pixels they wrap
/// ([`band_histograms`] refuses such rings).
///
/// Sixteen pixels at a time: their six band values are computed together
/// (with AVX2 when the CPU has it, chosen at run time; the scalar tables
/// otherwise, same values), then counted into four sets of counters, so that
/// runs of equal values (uniform walls) do not serialise on one counter, and
/// the sets summed at the end.
pub fn band_counts(pixels: &[[u8; 3]], band_set: BandSet) -> [[u32; 256]; BANDS] {
    count_bands(pixels, band_set, simd_available())
}

/// Whether the AVX2 counting path can run on this CPU.
fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

type Counts = [[u32; 256]; BANDS];

/// [`band_counts`] on the AVX2 path (`avx2`, which the caller has checked) or
/// the scalar one.
fn count_bands(pixels: &[[u8; 3]], band_set: BandSet, avx2: bool) -> Counts {
    let normalised = band_set == BandSet::NormalisedRgb;
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is true only when the CPU reports AVX2.
        return unsafe {
            if normalised {
                counts_avx2::<true>(pixels)
            } else {
                counts_avx2::<false>(pixels)
            }
        };
    }
    let _ = avx2;
    if normalised {
        counts_blocks::<true, false>(pixels)
    } else {
        counts_blocks::<false, false>(pixels)
    }
}

/// The counting loop compiled for AVX2 ([`colour::hls_block16_avx2`] inlined).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn counts_avx2<const NORMALISED: bool>(pixels: &[[u8; 3]]) -> Counts {
    counts_blocks::<NORMALISED, true>(pixels)
}

/// Sets of counters: byte `k` of a block's word goes to set `k % 4`, so a run
/// of equal values (a uniform wall) spreads over four counters instead of
/// waiting on one.
const SETS: usize = 4;
/// Distance between two bands' counters in a set, in counters: 256 and 16
/// spare, so that no two bands (nor sets) lie a multiple of 4 KiB apart, where
/// the CPU would mistake a store for one a later load depends on (4K
/// aliasing; it doubles the time on uniform rings).
const BAND_STRIDE: usize = 272;
/// Distance between two sets, in counters (six bands and 16 spare; see
/// [`BAND_STRIDE`]).
const SET_STRIDE: usize = BANDS * BAND_STRIDE + 16;

/// Four sets of 32-bit counters (26 KiB, in L1 cache beside the block).
struct SubCounts {
    c: [u32; SETS * SET_STRIDE],
}

impl SubCounts {
    /// Adds a block's 96 band values. Written out word by word so that each
    /// band's offset is a constant of the addressing (one `add` to memory per
    /// value).
    #[inline(always)]
    fn add(&mut self, block: &colour::BandBlock) {
        const B: [usize; 12] = colour::BLOCK_WORD_BAND;
        self.add_word::<{ B[0] }>(block[0]);
        self.add_word::<{ B[1] }>(block[1]);
        self.add_word::<{ B[2] }>(block[2]);
        self.add_word::<{ B[3] }>(block[3]);
        self.add_word::<{ B[4] }>(block[4]);
        self.add_word::<{ B[5] }>(block[5]);
        self.add_word::<{ B[6] }>(block[6]);
        self.add_word::<{ B[7] }>(block[7]);
        self.add_word::<{ B[8] }>(block[8]);
        self.add_word::<{ B[9] }>(block[9]);
        self.add_word::<{ B[10] }>(block[10]);
        self.add_word::<{ B[11] }>(block[11]);
    }

    /// Adds a word's eight values, low byte first; byte `k` goes to set
    /// `k % 4`.
    #[inline(always)]
    fn add_word<const BAND: usize>(&mut self, w: u64) {
        for k in 0..8 {
            let v = usize::from((w >> (8 * k)) as u8);
            self.c[(k % SETS) * SET_STRIDE + BAND * BAND_STRIDE + v] += 1;
        }
    }

    /// The sets summed (wrapping beyond `u32::MAX`, as documented).
    #[inline(always)]
    fn totals(&self) -> Counts {
        let mut totals = [[0u32; 256]; BANDS];
        for (b, total) in totals.iter_mut().enumerate() {
            for (v, t) in total.iter_mut().enumerate() {
                let i = b * BAND_STRIDE + v;
                *t = self.c[i]
                    .wrapping_add(self.c[SET_STRIDE + i])
                    .wrapping_add(self.c[2 * SET_STRIDE + i])
                    .wrapping_add(self.c[3 * SET_STRIDE + i]);
            }
        }
        totals
    }
}

/// Replaces a block's R, G, B words by normalised r, g, b (pixel `j` at byte
/// `j` of its band's two words).
#[inline(always)]
fn normalise_block(
    norm: &impl Fn([u8; 3]) -> [u8; 3],
    pixels: &[[u8; 3]; 16],
    block: &mut colour::BandBlock,
) {
    let mut bytes = [[0u8; 16]; 3];
    for (j, &p) in pixels.iter().enumerate() {
        let n = norm(p);
        for c in 0..3 {
            bytes[c][j] = n[c];
        }
    }
    for c in 0..3 {
        for half in 0..2 {
            let mut w = [0u8; 8];
            w.copy_from_slice(&bytes[c][8 * half..8 * half + 8]);
            block[6 + 2 * c + half] = u64::from_le_bytes(w);
        }
    }
}

/// Counts words `2 · part` and `2 · part + 1` of a block (`part` in 0..6) into
/// the sets at `base` (a [`SubCounts`]'s counters), in `asm!`: per pair of
/// bytes, `movzx` of the low and the high byte of the word's register, one
/// `inc` to memory each, one shift; byte `k` to set `k % 4`, as
/// [`SubCounts::add`]. Written in `asm!` so that the compiler keeps it where
/// [`colour::hls_block16_avx2_between`] calls it.
///
/// # Safety
/// `base` must point to a [`SubCounts`]'s `SETS * SET_STRIDE` counters; every
/// address written is `base + set · SET_STRIDE + band · BAND_STRIDE + v` with
/// `v ≤ 255`, inside them.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn count_words_asm(base: *mut u32, block: &colour::BandBlock, part: usize) {
    macro_rules! word {
        ($w:expr, $band:expr) => {
            // SAFETY: see the function's contract; the offsets are constants
            // below `SETS * SET_STRIDE - 255`.
            unsafe {
                std::arch::asm!(
                    "movzx {t:e}, {w:l}",
                    "inc dword ptr [{c} + {t}*4 + {o0}]",
                    "movzx {t:e}, {w:h}",
                    "inc dword ptr [{c} + {t}*4 + {o1}]",
                    "shr {w}, 16",
                    "movzx {t:e}, {w:l}",
                    "inc dword ptr [{c} + {t}*4 + {o2}]",
                    "movzx {t:e}, {w:h}",
                    "inc dword ptr [{c} + {t}*4 + {o3}]",
                    "shr {w}, 16",
                    "movzx {t:e}, {w:l}",
                    "inc dword ptr [{c} + {t}*4 + {o0}]",
                    "movzx {t:e}, {w:h}",
                    "inc dword ptr [{c} + {t}*4 + {o1}]",
                    "shr {w}, 16",
                    "movzx {t:e}, {w:l}",
                    "inc dword ptr [{c} + {t}*4 + {o2}]",
                    "movzx {t:e}, {w:h}",
                    "inc dword ptr [{c} + {t}*4 + {o3}]",
                    w = inout(reg_abcd) $w => _,
                    t = out(reg_abcd) _,
                    c = in(reg) base,
                    o0 = const 4 * ($band * BAND_STRIDE),
                    o1 = const 4 * (SET_STRIDE + $band * BAND_STRIDE),
                    o2 = const 4 * (2 * SET_STRIDE + $band * BAND_STRIDE),
                    o3 = const 4 * (3 * SET_STRIDE + $band * BAND_STRIDE),
                    options(nostack)
                )
            }
        };
    }
    const B: [usize; 12] = colour::BLOCK_WORD_BAND;
    match part {
        0 => {
            word!(block[0], B[0]);
            word!(block[1], B[1]);
        }
        1 => {
            word!(block[2], B[2]);
            word!(block[3], B[3]);
        }
        2 => {
            word!(block[4], B[4]);
            word!(block[5], B[5]);
        }
        3 => {
            word!(block[6], B[6]);
            word!(block[7], B[7]);
        }
        4 => {
            word!(block[8], B[8]);
            word!(block[9], B[9]);
        }
        _ => {
            word!(block[10], B[10]);
            word!(block[11], B[11]);
        }
    }
}

/// The counting loop, software-pipelined: block `i + 1`'s band values are
/// computed before block `i`'s are counted, so the conversion's latency hides
/// behind the counting (which is bound by one store per value).
#[inline(always)]
fn counts_blocks<const NORMALISED: bool, const AVX2: bool>(pixels: &[[u8; 3]]) -> Counts {
    let mut sets = SubCounts {
        c: [0; SETS * SET_STRIDE],
    };
    let norm = colour::normalised_u8_fn();
    let scalar = colour::hls_block16_fn();
    let convert = |px: &[[u8; 3]]| {
        // The callers pass chunks of exactly sixteen pixels.
        let px: &[[u8; 3]; 16] = px.try_into().unwrap_or(&[[0; 3]; 16]);
        let mut block = [0u64; 12];
        if AVX2 {
            colour::hls_block16(true, px, &mut block);
        } else {
            scalar(px, &mut block);
        }
        if NORMALISED {
            normalise_block(&norm, px, &mut block);
        }
        block
    };
    let mut blocks = pixels.chunks_exact(16);
    let rest = blocks.remainder();
    if let Some(first) = blocks.next() {
        let mut current = convert(first);
        for px in blocks {
            #[cfg(target_arch = "x86_64")]
            if AVX2 && !NORMALISED {
                let px: &[[u8; 3]; 16] = px.try_into().unwrap_or(&[[0; 3]; 16]);
                let mut next = [0u64; 12];
                let base = sets.c.as_mut_ptr();
                // SAFETY: this instantiation runs only on CPUs with AVX2; the
                // counting writes only inside `sets.c` (see `count_words_asm`).
                unsafe {
                    colour::hls_block16_avx2_between(px, &mut next, |part| {
                        count_words_asm(base, &current, part)
                    })
                };
                current = next;
                continue;
            }
            let next = convert(px);
            sets.add(&current);
            current = next;
        }
        sets.add(&current);
    }
    let mut totals = sets.totals();
    let hls = colour::hls_u8_fn();
    for &p in rest {
        let [h, l, s] = hls(p);
        let second = if NORMALISED { norm(p) } else { p };
        for (band, v) in [h, l, s].into_iter().chain(second).enumerate() {
            totals[band][usize::from(v)] = totals[band][usize::from(v)].wrapping_add(1);
        }
    }
    totals
}

/// Folds 256 counts of 8-bit values into `bins` bins (`v` → `v · bins / 256`),
/// adding to `out`.
fn fold(counts: &[u32; 256], out: &mut [f64]) {
    let bins = out.len();
    if bins == 256 {
        for (o, &c) in out.iter_mut().zip(counts) {
            *o += f64::from(c);
        }
    } else {
        for (v, &c) in counts.iter().enumerate() {
            out[v * bins / 256] += f64::from(c);
        }
    }
}

/// The average (box) filter of odd `width` over `input`, centred, with zeros
/// beyond both ends: `out[i] = (1/width) Σ_{|j − i| ≤ width/2} input[j]`
/// (`numpy.convolve(input, ones(width)/width, "same")`, OpenCV's `blur` with
/// `BORDER_CONSTANT`). `out` must be as long as `input`.
pub fn average_filter(input: &[f64], width: usize, out: &mut [f64]) {
    let n = input.len().min(out.len());
    let half = width / 2;
    let scale = 1.0 / width as f64;
    for (i, o) in out.iter_mut().enumerate().take(n) {
        let lo = i.saturating_sub(half);
        let hi = (i + half + 1).min(n);
        *o = input[lo..hi].iter().sum::<f64>() * scale;
    }
}

/// Checks a bins count for a histogram.
fn check_bins(bins: usize) -> Result<(), HistogramError> {
    if bins == 0 || bins > 256 {
        return Err(HistogramError::BadBins { bins });
    }
    Ok(())
}

/// Ulrich & Nourbakhsh's six band histograms of a ring (section 4): per
/// band, the pixel counts in `bins` bins divided by the number of pixels
/// (normalised to sum 1), then the average filter of
/// [`BandHistogramParameters::filter_width`] bins with zero padding (the order
/// of the peer script `hist_build.py`; normalising after filtering would only
/// rescale by the mass the padding lost).
///
/// Both steps are linear, so they are done at once on the integer counts:
/// bin `i` is `W_i · (1 / (n · w))`, where `W_i` is the exact integer sum of
/// the counts in the filter's window (from prefix sums), `n` the number of
/// pixels and `w` the filter width; one rounding of the factor and one of the
/// product, so each value is within one unit in the last place of
/// `W_i / (n · w)` (and exact when `n · w` is a power of two).
pub fn band_histograms(
    ring: &Ring,
    parameters: &BandHistogramParameters,
) -> Result<BandHistograms, HistogramError> {
    band_histograms_with(ring, parameters, simd_available())
}

fn band_histograms_with(
    ring: &Ring,
    parameters: &BandHistogramParameters,
    avx2: bool,
) -> Result<BandHistograms, HistogramError> {
    check_ring(ring)?;
    check_bins(parameters.bins)?;
    let width = parameters.filter_width;
    if width.is_multiple_of(2) {
        return Err(HistogramError::BadFilterWidth { width });
    }
    let pixels = ring.pixels.len();
    if u32::try_from(pixels).is_err() {
        return Err(HistogramError::TooManyPixels { pixels });
    }
    let bins = parameters.bins;
    let counts = count_bands(&ring.pixels, parameters.band_set, avx2);
    let scale = 1.0 / (pixels as f64 * width as f64);
    let mut values = vec![0.0; BANDS * bins];
    let mut folded = [0u32; 256];
    let mut prefix = [0u32; 257];
    for (band, out) in counts.iter().zip(values.chunks_exact_mut(bins)) {
        let c: &[u32] = if bins == 256 {
            band
        } else {
            folded.fill(0);
            for (v, &n) in band.iter().enumerate() {
                folded[v * bins / 256] += n;
            }
            &folded[..bins]
        };
        // prefix[j] = c[0] + … + c[j − 1]; the window of bin i is
        // [i − w/2, i + w/2] clipped to the bins, so W_i = prefix[hi] − prefix[lo].
        let mut run = 0u32;
        for (p, &n) in prefix[1..=bins].iter_mut().zip(c) {
            run += n;
            *p = run;
        }
        box_sums(&prefix[..=bins], width / 2, scale, out);
    }
    Ok(BandHistograms { bins, values })
}

/// `out[i] = (prefix[min(i + half + 1, n)] − prefix[max(i − half, 0)]) · scale`
/// for `n = out.len()` (`prefix` has `n + 1` entries): the window sums of a
/// box filter of width `2 · half + 1` with zero padding, scaled. The middle
/// bins, whose window is not clipped, in one loop the compiler vectorises.
fn box_sums(prefix: &[u32], half: usize, scale: f64, out: &mut [f64]) {
    let n = out.len();
    let window = |i: usize| {
        let hi = (i + half + 1).min(n);
        let lo = i.saturating_sub(half);
        f64::from(prefix[hi] - prefix[lo]) * scale
    };
    if n < 2 * half + 1 {
        for (i, o) in out.iter_mut().enumerate() {
            *o = window(i);
        }
        return;
    }
    let width = 2 * half + 1;
    for (i, o) in out.iter_mut().enumerate().take(half) {
        *o = window(i);
    }
    for ((o, &hi), &lo) in out[half..n - half]
        .iter_mut()
        .zip(&prefix[width..=n])
        .zip(&prefix[..=n - width])
    {
        *o = f64::from(hi - lo) * scale;
    }
    for (i, o) in out.iter_mut().enumerate().skip(n - half) {
        *o = window(i);
    }
}

/// Parameters of Werner et al.'s plain histograms (section III, figure 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlainHistogramParameters {
    /// Bins per band, 1..=256. Default 100 (Werner et al.: "100×3 and 100×2 bins").
    pub bins: usize,
}

impl Default for PlainHistogramParameters {
    fn default() -> Self {
        Self { bins: 100 }
    }
}

/// Werner et al.'s plain R, G, B histogram (section III, figure 4): `3 · bins`
/// values, R's bins then G's then B's, each band normalised to sum 1; no
/// filtering.
pub fn plain_rgb_histogram(
    ring: &Ring,
    parameters: &PlainHistogramParameters,
) -> Result<Vec<f64>, HistogramError> {
    check_ring(ring)?;
    check_bins(parameters.bins)?;
    let mut counts = [[0u32; 256]; 3];
    for p in &ring.pixels {
        for (c, &v) in counts.iter_mut().zip(p) {
            c[usize::from(v)] += 1;
        }
    }
    Ok(normalised_bands(
        &counts,
        parameters.bins,
        ring.pixels.len(),
    ))
}

/// Werner et al.'s plain H, S histogram of HSI (section III, figure 4):
/// `2 · bins` values, H's bins then S's, each band normalised to sum 1; the
/// 8-bit H and S of [`colour::rgb_to_hsi_hs_u8`].
pub fn plain_hs_histogram(
    ring: &Ring,
    parameters: &PlainHistogramParameters,
) -> Result<Vec<f64>, HistogramError> {
    check_ring(ring)?;
    check_bins(parameters.bins)?;
    let mut counts = [[0u32; 256]; 2];
    for &p in &ring.pixels {
        let hs = colour::rgb_to_hsi_hs_u8(p);
        counts[0][usize::from(hs[0])] += 1;
        counts[1][usize::from(hs[1])] += 1;
    }
    Ok(normalised_bands(
        &counts,
        parameters.bins,
        ring.pixels.len(),
    ))
}

fn normalised_bands(counts: &[[u32; 256]], bins: usize, pixels: usize) -> Vec<f64> {
    let mut out = vec![0.0; counts.len() * bins];
    for (band, c) in counts.iter().enumerate() {
        fold(c, &mut out[band * bins..(band + 1) * bins]);
    }
    let inv = 1.0 / pixels as f64;
    out.iter_mut().for_each(|v| *v *= inv);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pixels from a small LCG (Numerical Recipes constants); with `flat`,
    /// runs of equal pixels as on a uniform wall.
    fn lcg_pixels(seed: u32, n: usize, flat: bool) -> Vec<[u8; 3]> {
        let mut state = seed;
        let mut byte = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 24) as u8
        };
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            let p = [byte(), byte(), byte()];
            let run = if flat {
                1 + usize::from(byte() % 40)
            } else {
                1
            };
            for _ in 0..run.min(n - out.len()) {
                out.push(p);
            }
        }
        out
    }

    /// Counts pixel by pixel with the step-by-step OpenCV port: the reference
    /// the block paths are held to.
    fn reference_counts(pixels: &[[u8; 3]], band_set: BandSet) -> Counts {
        let mut c = [[0u32; 256]; BANDS];
        for &p in pixels {
            let hls = colour::rgb_to_hls_full_u8_opencv(p);
            let second = match band_set {
                BandSet::Rgb => p,
                BandSet::NormalisedRgb => colour::normalised_rgb_u8(p),
            };
            for (band, v) in hls.into_iter().chain(second).enumerate() {
                c[band][usize::from(v)] += 1;
            }
        }
        c
    }

    #[test]
    fn block_counts_equal_pixel_by_pixel_counts_on_both_paths() {
        // Lengths around the 16-pixel block: none, a remainder only, exact
        // blocks, blocks and a remainder; noise, and runs of equal pixels;
        // plus the extremes (black, white, greys, primaries) of `edge`.
        let mut edge: Vec<[u8; 3]> = vec![[0, 0, 0], [255, 255, 255], [7, 7, 7], [255, 0, 0]];
        edge.extend([
            [0, 255, 0],
            [0, 0, 255],
            [255, 0, 1],
            [1, 0, 255],
            [0, 1, 1],
        ]);
        edge.extend([
            [254, 255, 255],
            [128, 127, 127],
            [255, 254, 0],
            [0, 255, 254],
        ]);
        let mut cases = vec![edge.clone(), edge.repeat(5)];
        for (seed, n) in [(1, 0), (2, 5), (3, 16), (4, 48), (5, 1000), (6, 14_401)] {
            cases.push(lcg_pixels(seed, n, false));
            cases.push(lcg_pixels(seed + 100, n, true));
        }
        for pixels in &cases {
            for band_set in [BandSet::Rgb, BandSet::NormalisedRgb] {
                let want = reference_counts(pixels, band_set);
                let scalar = count_bands(pixels, band_set, false);
                assert_eq!(
                    scalar,
                    want,
                    "scalar, {} pixels, {band_set:?}",
                    pixels.len()
                );
                if simd_available() {
                    let simd = count_bands(pixels, band_set, true);
                    assert_eq!(simd, want, "AVX2, {} pixels, {band_set:?}", pixels.len());
                }
            }
        }
        // Every pixel counted once per band.
        let counts = band_counts(&cases[cases.len() - 1], BandSet::Rgb);
        for band in &counts {
            assert_eq!(band.iter().sum::<u32>(), 14_401);
        }
    }

    #[test]
    fn fused_filter_equals_normalise_then_average_filter() {
        // The fused pass (window sums of integer counts, one scale) against the
        // two steps done separately, for several bins and widths, including a
        // filter wider than the histogram.
        let pixels = lcg_pixels(9, 3_001, true);
        let ring = Ring {
            width: 3_001,
            height: 1,
            pixels,
        };
        let counts = band_counts(&ring.pixels, BandSet::Rgb);
        for bins in [256, 100, 7, 1] {
            for width in [1, 3, 5, 9, 301] {
                let p = BandHistogramParameters {
                    bins,
                    filter_width: width,
                    band_set: BandSet::Rgb,
                };
                let h = band_histograms(&ring, &p).expect("valid");
                for (b, band) in counts.iter().enumerate() {
                    let mut raw = vec![0.0; bins];
                    fold(band, &mut raw);
                    raw.iter_mut().for_each(|v| *v /= 3_001.0);
                    let mut want = vec![0.0; bins];
                    average_filter(&raw, width, &mut want);
                    for (i, (&got, &w)) in h.band(b).iter().zip(&want).enumerate() {
                        assert!(
                            (got - w).abs() <= 4.0 * f64::EPSILON * w.max(1e-300),
                            "bins {bins} width {width} band {b} bin {i}: {got} vs {w}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn both_paths_give_the_same_histogram_bits() {
        let ring = Ring {
            width: 37,
            height: 11,
            pixels: lcg_pixels(21, 37 * 11, false),
        };
        let p = BandHistogramParameters::default();
        let scalar = band_histograms_with(&ring, &p, false).expect("valid");
        if simd_available() {
            let simd = band_histograms_with(&ring, &p, true).expect("valid");
            let bits =
                |h: &BandHistograms| h.as_slice().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&scalar), bits(&simd));
        }
    }

    #[test]
    fn average_filter_by_hand() {
        // width 3 over (3, 0, 0, 6): out[0] = (0 + 3 + 0)/3 = 1 (zero padding),
        // out[1] = (3 + 0 + 0)/3 = 1, out[2] = (0 + 0 + 6)/3 = 2, out[3] = (0 + 6 + 0)/3 = 2.
        let mut out = [0.0; 4];
        average_filter(&[3.0, 0.0, 0.0, 6.0], 3, &mut out);
        assert_eq!(out, [1.0, 1.0, 2.0, 2.0]);
        // width 5 over a single 5 in the middle of seven bins: 1 in bins 1..=5.
        let mut out = [0.0; 7];
        average_filter(&[0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0], 5, &mut out);
        assert_eq!(out, [0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0]);
        // width 1 copies.
        let mut out = [0.0; 2];
        average_filter(&[0.25, 0.75], 1, &mut out);
        assert_eq!(out, [0.25, 0.75]);
    }

    #[test]
    fn band_histograms_of_a_two_colour_ring_by_hand() {
        // 4 × 1 ring: two pure red, two (0, 64, 128) pixels.
        // Red: H 0, L 0.5 · 255 = 127.5 → 128 (half to even), S 255, R 255, G 0, B 0.
        // (0, 64, 128): blue largest, D = 128: H = 60·(0 − 64)/128 + 240 = 210° → 149.33 → 149;
        // L = (128 + 0)/2 = 64; S = D/(max + min) = 1 → 255.
        let ring = Ring {
            width: 4,
            height: 1,
            pixels: vec![[255, 0, 0], [0, 64, 128], [255, 0, 0], [0, 64, 128]],
        };
        let p = BandHistogramParameters {
            filter_width: 1,
            ..Default::default()
        };
        let h = band_histograms(&ring, &p).expect("valid");
        let expect = [(0, 149), (128, 64), (255, 255), (255, 0), (0, 64), (0, 128)];
        for (b, (x, y)) in expect.into_iter().enumerate() {
            let band = h.band(b);
            if x == y {
                assert_eq!(band[x], 1.0, "band {b} bin {x}");
            } else {
                assert_eq!(band[x], 0.5, "band {b} bin {x}");
                assert_eq!(band[y], 0.5, "band {b} bin {y}");
            }
            assert_eq!(band.iter().sum::<f64>(), 1.0);
        }
        // 4 bins: v → v·4/256 = v / 64: red's R = 255 → bin 3, 0 → 0.
        let p4 = BandHistogramParameters {
            bins: 4,
            filter_width: 1,
            ..Default::default()
        };
        let h4 = band_histograms(&ring, &p4).expect("valid");
        assert_eq!(h4.band(3), &[0.5, 0.0, 0.0, 0.5]);
        // With the default 5-bin filter, 0.5 in bin 149 spreads 0.1 over bins 147..=151.
        let f = band_histograms(&ring, &BandHistogramParameters::default()).expect("valid");
        for bin in 147..=151 {
            assert!((f.band(0)[bin] - 0.1).abs() < 1e-15);
        }
        assert_eq!(f.band(0)[146], 0.0);
        // Bin 0 loses the mass padded off its left end: (0.5)/5 over bins 0..=2 only.
        assert!((f.band(0)[..5].iter().sum::<f64>() - 0.3).abs() < 1e-15);
    }

    #[test]
    fn normalised_band_set_by_hand() {
        // (100, 50, 50) → r, g, b = 128, 64, 64 (see colour's tests).
        let ring = Ring::filled(2, 2, [100, 50, 50]);
        let p = BandHistogramParameters {
            filter_width: 1,
            band_set: BandSet::NormalisedRgb,
            ..Default::default()
        };
        let h = band_histograms(&ring, &p).expect("valid");
        assert_eq!(h.band(3)[128], 1.0);
        assert_eq!(h.band(4)[64], 1.0);
        assert_eq!(h.band(5)[64], 1.0);
        assert_eq!(BandSet::NormalisedRgb.band_names()[3], "r");
    }

    #[test]
    fn plain_histograms_by_hand() {
        // R = 255 → bin 255·100/256 = 99; G = 128 → 50; B = 0 → 0.
        let ring = Ring::filled(3, 1, [255, 128, 0]);
        let h = plain_rgb_histogram(&ring, &PlainHistogramParameters::default()).expect("valid");
        assert_eq!(h.len(), 300);
        assert_eq!(h[99], 1.0);
        assert_eq!(h[100 + 50], 1.0);
        assert_eq!(h[200], 1.0);
        assert_eq!(h.iter().sum::<f64>(), 3.0);
        // (51, 102, 153): HS bytes (149, 128) → bins 149·100/256 = 58 and 128·100/256 = 50.
        let ring = Ring::filled(1, 1, [51, 102, 153]);
        let hs = plain_hs_histogram(&ring, &PlainHistogramParameters::default()).expect("valid");
        assert_eq!(hs.len(), 200);
        assert_eq!(hs[58], 1.0);
        assert_eq!(hs[100 + 50], 1.0);
    }

    #[test]
    fn bad_input_is_an_error() {
        let ring = Ring::filled(2, 2, [1, 2, 3]);
        let bad_bins = BandHistogramParameters {
            bins: 300,
            ..Default::default()
        };
        assert_eq!(
            band_histograms(&ring, &bad_bins),
            Err(HistogramError::BadBins { bins: 300 })
        );
        let bad_width = BandHistogramParameters {
            filter_width: 4,
            ..Default::default()
        };
        assert_eq!(
            band_histograms(&ring, &bad_width),
            Err(HistogramError::BadFilterWidth { width: 4 })
        );
        let empty = Ring::filled(0, 40, [0, 0, 0]);
        assert_eq!(
            band_histograms(&empty, &BandHistogramParameters::default()),
            Err(HistogramError::EmptyRing {
                width: 0,
                height: 40
            })
        );
        let broken = Ring {
            width: 3,
            height: 1,
            pixels: vec![[0, 0, 0]],
        };
        assert_eq!(
            plain_rgb_histogram(&broken, &PlainHistogramParameters::default()),
            Err(HistogramError::RingSizeMismatch {
                width: 3,
                height: 1,
                pixels: 1
            })
        );
        assert_eq!(
            BandHistograms::from_values(4, vec![0.0; 23]),
            Err(HistogramError::BadLength { len: 23, bins: 4 })
        );
    }
}
