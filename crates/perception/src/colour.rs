//! Colour spaces of the two colour papers: HLS (Ulrich & Nourbakhsh, section
//! 4), HSI and its HS projection (Werner et al., section II-A), and
//! normalised rgb (Ulrich & Nourbakhsh, section 4).
//!
//! Two kinds of conversion are offered:
//! - exact ones in `f64` ([`rgb_to_hls`], [`rgb_to_hsi`], [`normalised_rgb`]),
//!   the textbook formulas;
//! - 8-bit ones that give the band value (0..=255) a 256-bin histogram
//!   counts ([`rgb_to_hls_full_u8`], [`rgb_to_hsi_hs_u8`],
//!   [`normalised_rgb_u8`]). [`rgb_to_hls_full_u8`] reproduces OpenCV 5.1's
//!   `cvtColor(…, COLOR_RGB2HLS_FULL)` bit for bit on x86_64 (tested on every
//!   one of the 2²⁴ colours against [`rgb_to_hls_full_u8_opencv`], a
//!   step-by-step port of OpenCV's single-precision algorithm), so histograms
//!   match the peer script's counts exactly.

use std::sync::OnceLock;

/// A colour in HLS (hue, lightness, saturation), the double hexcone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hls {
    /// Hue in degrees, in [0, 360); 0 for greys (where it is undefined).
    pub hue: f64,
    /// Lightness `(max + min) / 2`, in [0, 1].
    pub lightness: f64,
    /// Saturation, in [0, 1]: `(max − min) / (max + min)` when the lightness is
    /// below 1/2, else `(max − min) / (2 − max − min)`; 0 for greys.
    pub saturation: f64,
}

/// A colour in HSI (hue, saturation, intensity), after Gonzalez & Woods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hsi {
    /// Hue in degrees, in [0, 360): the angle
    /// `θ = arccos(((R − G) + (R − B)) / (2 sqrt((R − G)² + (R − B)(G − B))))`,
    /// or `360 − θ` when `B > G`; 0 for greys (where it is undefined).
    pub hue: f64,
    /// Saturation `1 − min(R, G, B) / I`, in [0, 1]; 0 for black.
    pub saturation: f64,
    /// Intensity `(R + G + B) / 3`, in [0, 1].
    pub intensity: f64,
}

fn unit(rgb: [u8; 3]) -> [f64; 3] {
    [
        f64::from(rgb[0]) / 255.0,
        f64::from(rgb[1]) / 255.0,
        f64::from(rgb[2]) / 255.0,
    ]
}

/// RGB (8 bits per channel) to HLS, exactly, in `f64`.
///
/// The hue is the hexagonal hue: with `M` and `m` the largest and smallest
/// channel and `D = M − m`, `60 (G − B) / D` when red is largest (plus 360 if
/// negative), `60 (B − R) / D + 120` when green is, `60 (R − G) / D + 240`
/// when blue is; ties go to red, then green, as in OpenCV.
pub fn rgb_to_hls(rgb: [u8; 3]) -> Hls {
    let [r, g, b] = unit(rgb);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    let lightness = 0.5 * (max + min);
    if d <= 0.0 {
        return Hls {
            hue: 0.0,
            lightness,
            saturation: 0.0,
        };
    }
    let saturation = if lightness < 0.5 {
        d / (max + min)
    } else {
        d / (2.0 - max - min)
    };
    let mut hue = if max == r {
        60.0 * (g - b) / d
    } else if max == g {
        60.0 * (b - r) / d + 120.0
    } else {
        60.0 * (r - g) / d + 240.0
    };
    if hue < 0.0 {
        hue += 360.0;
    }
    Hls {
        hue,
        lightness,
        saturation,
    }
}

/// Round half to even for `|v| < 2²²` without SSE4.1's `roundss`: adding and
/// subtracting 1.5 · 2²³ leaves the nearest integer (IEEE default rounding).
#[inline(always)]
fn round_even_f32(v: f32) -> f32 {
    const MAGIC: f32 = 12_582_912.0;
    (v + MAGIC) - MAGIC
}

/// `saturate_cast<uchar>(float)`: round half to even, clamp to 0..=255.
#[inline(always)]
fn saturate_u8(v: f32) -> u8 {
    round_even_f32(v).clamp(0.0, 255.0) as u8
}

/// The single-precision reciprocal approximation OpenCV's 8-bit HLS uses:
/// `rcpss` on x86 (about 12 bits; its exact values depend on the CPU maker,
/// as OpenCV's output does), the exact reciprocal elsewhere.
fn approximate_reciprocal(x: f32) -> f32 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_cvtss_f32, _mm_rcp_ss, _mm_set_ss};
        // SAFETY: these SSE intrinsics need only `sse`, which every x86_64
        // CPU has (it is part of the target's baseline).
        unsafe { _mm_cvtss_f32(_mm_rcp_ss(_mm_set_ss(x))) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        1.0 / x
    }
}

/// Reciprocals of 0..=510 as [`approximate_reciprocal`] gives them (index 0
/// unused): the only divisors of the 8-bit HLS conversion.
fn reciprocals() -> &'static [f32; 511] {
    static TABLE: OnceLock<[f32; 511]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = [0.0f32; 511];
        for (i, v) in t.iter_mut().enumerate().skip(1) {
            *v = approximate_reciprocal(i as f32);
        }
        t
    })
}

/// A fingerprint (FNV-1a over the bits) of the approximate reciprocals of
/// 1..=510 this CPU gives, on which OpenCV's 8-bit HLS and this port depend.
/// [`RECIPROCAL_FINGERPRINT_AMD_ZEN`] on the AMD Zen machine the peer
/// script's reference counts were made on; CPUs of another maker may round
/// some H, L, S values differently, as OpenCV does on them.
pub fn reciprocal_fingerprint() -> u64 {
    let mut h: u64 = 1_469_598_103_934_665_603;
    for &r in &reciprocals()[1..] {
        h ^= u64::from(r.to_bits());
        h = h.wrapping_mul(1_099_511_628_211);
    }
    h
}

/// [`reciprocal_fingerprint`] on AMD Zen (EPYC), where the peer reference
/// values of `hist_build.py` were printed.
pub const RECIPROCAL_FINGERPRINT_AMD_ZEN: u64 = 17_104_791_239_344_110_283;

/// OpenCV's hue scale for `COLOR_RGB2HLS_FULL` on 8 bits: 255/360 (so 360
/// degrees would be 255, not 256), as OpenCV 5.1 computes it.
const HUE_SCALE_FULL: f32 = 255.0 / 360.0;

/// RGB to 8-bit HLS as OpenCV 5.1's `cvtColor(…, COLOR_RGB2HLS_FULL)`
/// computes it, step by step (the reference the fast [`rgb_to_hls_full_u8`]
/// is tested against, on all 2²⁴ colours).
///
/// Found by matching OpenCV 5.1.0 (opencv-python-headless, AVX2 build) on all
/// 2²⁴ colours, with no mismatch: with `M`, `m` the largest and smallest
/// channel, `D = M − m` and `Σ = M + m`, all in 0..=255 single precision,
/// - `L = round(Σ / 2)`;
/// - `S = round(255 · D · rcp(Σ < 255 ? Σ : 510 − Σ))`, 0 for greys;
/// - `H = round((y · (60 · rcp(D)) + o) · 255/360)`, 0 for greys, where
///   `(y, o)` is `(G − B, 0)` when red is largest (`o = 360` if `G < B`),
///   `(B − R, 120)` when green is, `(R − G, 240)` when blue is (ties to red,
///   then green);
///
/// rounding half to even and saturating to 0..=255; `rcp` is the CPU's
/// approximate reciprocal (`rcpss`, about 12 bits). Because of `rcp`, OpenCV's
/// own output depends on the CPU maker; so does this port, which uses the
/// same instruction (on non-x86 targets it divides exactly and may differ from
/// OpenCV by one step near rounding boundaries). These values are not the
/// textbook ones of [`rgb_to_hls`] scaled: hue uses 255/360 and saturation
/// can be one step low.
pub fn rgb_to_hls_full_u8_opencv(rgb: [u8; 3]) -> [u8; 3] {
    let rcp = reciprocals();
    let (r, g, b) = (i32::from(rgb[0]), i32::from(rgb[1]), i32::from(rgb[2]));
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    let sum = max + min;
    let l = saturate_u8(sum as f32 * 0.5);
    if d == 0 {
        return [0, l, 0];
    }
    let den = if sum < 255 { sum } else { 510 - sum };
    let s = saturate_u8(255.0 * (d as f32 * rcp[den as usize]));
    let (y, o) = if max == r {
        (g - b, if g < b { 360.0f32 } else { 0.0 })
    } else if max == g {
        (b - r, 120.0)
    } else {
        (r - g, 240.0)
    };
    let inv = 60.0 * rcp[d as usize];
    let h = saturate_u8((y as f32 * inv + o) * HUE_SCALE_FULL);
    [h, l, s]
}

/// Lookup tables for the fast 8-bit HLS conversion.
struct HlsTables {
    /// Indexed by `max << 8 | min`: lightness in the low byte, saturation in
    /// the high byte (they depend only on the largest and smallest channel).
    lightness_saturation: Box<[u16]>,
    /// `60 · rcp(D)` for `D = max − min` in 1..=255 (index 0: 0).
    hue_step: [f32; 256],
}

fn hls_tables() -> &'static HlsTables {
    static TABLES: OnceLock<HlsTables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let mut ls = vec![0u16; 1 << 16].into_boxed_slice();
        for max in 0..=255u8 {
            for min in 0..=max {
                // The colour (max, min, min) has this largest and smallest channel.
                let [_, l, s] = rgb_to_hls_full_u8_opencv([max, min, min]);
                ls[(usize::from(max) << 8) | usize::from(min)] = u16::from(l) | u16::from(s) << 8;
            }
        }
        let rcp = reciprocals();
        let mut hue_step = [0.0f32; 256];
        for (d, step) in hue_step.iter_mut().enumerate().skip(1) {
            *step = 60.0 * rcp[d];
        }
        HlsTables {
            lightness_saturation: ls,
            hue_step,
        }
    })
}

/// The 8-bit H, L, S of one pixel, with the tables already fetched.
/// Branch-free (noise makes the largest channel unpredictable).
#[inline(always)]
fn hls_u8_with(t: &HlsTables, rgb: [u8; 3]) -> [u8; 3] {
    let (r, g, b) = (i32::from(rgb[0]), i32::from(rgb[1]), i32::from(rgb[2]));
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = (max - min) as usize;
    let ls = t.lightness_saturation[((max as usize) << 8) | min as usize];
    // Masks (all ones or zero) for the sector: red largest, else green, else blue.
    let mr = -i32::from(max == r);
    let mg = !mr & -i32::from(max == g);
    let mb = !(mr | mg);
    let y = (mr & (g - b)) | (mg & (b - r)) | (mb & (r - g));
    let o = (mr & (-i32::from(g < b) & 360)) | (mg & 120) | (mb & 240);
    // Greys: d = 0 gives step 0, y = 0 and o = 0 (red counts as largest), so h = 0.
    let h = (y as f32 * t.hue_step[d] + o as f32) * HUE_SCALE_FULL;
    [saturate_u8(h), ls as u8, (ls >> 8) as u8]
}

/// RGB to 8-bit HLS with all three bands spanning 0..=255, identical to
/// OpenCV 5.1's `COLOR_RGB2HLS_FULL` (see [`rgb_to_hls_full_u8_opencv`] for
/// the formulas) but faster: lightness and saturation from a 128 KiB table
/// indexed by the largest and smallest channel, the hue from one
/// multiply-add by a per-difference step.
pub fn rgb_to_hls_full_u8(rgb: [u8; 3]) -> [u8; 3] {
    hls_u8_with(hls_tables(), rgb)
}

/// Converts many pixels to 8-bit HLS (as [`rgb_to_hls_full_u8`]).
pub fn rgb_to_hls_full_u8_slice(pixels: &[[u8; 3]], out: &mut Vec<[u8; 3]>) {
    let t = hls_tables();
    out.clear();
    out.extend(pixels.iter().map(|&p| hls_u8_with(t, p)));
}

/// Sixteen pixels' six band values, as the histogram counts them: twelve
/// 64-bit words of eight bytes each, words `0, 2` holding H, `1, 3` S, `4, 5`
/// L and `6, 7`, `8, 9`, `10, 11` the pixels' own R, G, B. A band's sixteen
/// bytes are its sixteen pixels' values in an order fixed by the vector
/// code ([`BLOCK_PIXEL_BYTE`]); a histogram does not need the order.
pub(crate) type BandBlock = [u64; 12];

/// The band of each word of a [`BandBlock`].
pub(crate) const BLOCK_WORD_BAND: [usize; 12] = [0, 2, 0, 2, 1, 1, 3, 3, 4, 4, 5, 5];

/// Where pixel `j` of a block sits among its band's sixteen bytes, for H and S
/// (the order of the vector code's packing steps; L, R, G, B are in pixel
/// order). Byte `i` of a band is byte `i % 8` of the band's word `i / 8`.
#[cfg(test)]
pub(crate) const BLOCK_PIXEL_BYTE: [usize; 16] =
    [0, 1, 2, 3, 8, 9, 10, 11, 4, 5, 6, 7, 12, 13, 14, 15];

/// The 16 bytes of band `band` (0..6) of a block, in the block's order.
#[cfg(test)]
pub(crate) fn block_band_bytes(block: &BandBlock, band: usize) -> [u8; 16] {
    let mut out = [0u8; 16];
    let words: Vec<u64> = BLOCK_WORD_BAND
        .iter()
        .zip(block)
        .filter(|(b, _)| **b == band)
        .map(|(_, w)| *w)
        .collect();
    for (i, o) in out.iter_mut().enumerate() {
        *o = (words[i / 8] >> (8 * (i % 8))) as u8;
    }
    out
}

/// The scalar twin of [`hls_block16_avx2`]: the same words from
/// [`rgb_to_hls_full_u8`]'s tables, H and S placed as the vector code places
/// them, so both paths give the same block.
#[inline(always)]
fn hls_block16_scalar(t: &HlsTables, p: &[[u8; 3]; 16], out: &mut BandBlock) {
    // Byte position of pixel j's H (and, 8 bytes on, S) in words 0..4.
    const HS_BYTE: [usize; 16] = [0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23];
    let mut hs = [0u8; 32];
    let mut rest = [0u8; 64];
    for (j, &px) in p.iter().enumerate() {
        let [h, l, s] = hls_u8_with(t, px);
        hs[HS_BYTE[j]] = h;
        hs[HS_BYTE[j] + 8] = s;
        rest[j] = l;
        rest[16 + j] = px[0];
        rest[32 + j] = px[1];
        rest[48 + j] = px[2];
    }
    for (w, bytes) in out
        .iter_mut()
        .zip(hs.chunks_exact(8).chain(rest.chunks_exact(8)))
    {
        let mut b8 = [0u8; 8];
        b8.copy_from_slice(bytes);
        *w = u64::from_le_bytes(b8);
    }
}

/// Fills `out` with the band values of sixteen pixels ([`BandBlock`]), with
/// AVX2 when `avx2` (the caller checked the CPU has it) or else by the scalar
/// tables; both give the same words.
#[inline(always)]
pub(crate) fn hls_block16(avx2: bool, p: &[[u8; 3]; 16], out: &mut BandBlock) {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is true only when the CPU reports AVX2.
        unsafe { hls_block16_avx2(p, out) };
        return;
    }
    let _ = avx2;
    hls_block16_scalar(hls_tables(), p, out);
}

/// The tables of the scalar conversion, fetched once ([`hls_block16`] with
/// `avx2 = false` fetches them per call).
#[inline]
pub(crate) fn hls_block16_fn() -> impl Fn(&[[u8; 3]; 16], &mut BandBlock) {
    let t = hls_tables();
    move |p, out| hls_block16_scalar(t, p, out)
}

/// Eight pixels' 8-bit H, L and S (as [`rgb_to_hls_full_u8`]), pixel by
/// pixel, from the vector kernel [`hls_block16_avx2`] (the eight pixels and
/// eight copies of the last). Returns `None` when the CPU lacks AVX2 (or off
/// x86_64), so callers fall back to the scalar path.
#[cfg(test)]
fn hls_u8_block8(pixels: &[[u8; 3]; 8]) -> Option<[[i32; 8]; 3]> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        let mut p16 = [pixels[7]; 16];
        p16[..8].copy_from_slice(pixels);
        let mut block = [0u64; 12];
        // SAFETY: AVX2 was just detected.
        unsafe { hls_block16_avx2(&p16, &mut block) };
        let (h, l, s) = (
            block_band_bytes(&block, 0),
            block_band_bytes(&block, 1),
            block_band_bytes(&block, 2),
        );
        let mut out = [[0i32; 8]; 3];
        for j in 0..8 {
            out[0][j] = i32::from(h[BLOCK_PIXEL_BYTE[j]]);
            out[1][j] = i32::from(l[j]);
            out[2][j] = i32::from(s[BLOCK_PIXEL_BYTE[j]]);
        }
        return Some(out);
    }
    let _ = pixels;
    None
}

/// `pshufb` masks that gather channel `c` of sixteen interleaved pixels from
/// the 16-byte vector `v` of their 48 bytes: byte `3j + c − 16v` for pixel
/// `j` where it falls in that vector, −1 (zero) elsewhere.
const DEINTERLEAVE: [[[i8; 16]; 3]; 3] = {
    let mut m = [[[-1i8; 16]; 3]; 3];
    let mut c = 0;
    while c < 3 {
        let mut v = 0;
        while v < 3 {
            let mut j = 0;
            while j < 16 {
                let at = 3 * j + c;
                if at >= 16 * v && at < 16 * (v + 1) {
                    m[c][v][j] = (at - 16 * v) as i8;
                }
                j += 1;
            }
            v += 1;
        }
        c += 1;
    }
    m
};

/// Sixteen pixels' band values ([`BandBlock`]) with AVX2: OpenCV's
/// single-precision steps of [`rgb_to_hls_full_u8_opencv`] on eight lanes at
/// a time (`rcpps` for `rcpss`, the same rounding), everything that is
/// integer in 8-bit lanes:
/// - `M`, `m`, `D = M − m` and the divisor `min(Σ, 510 − Σ)` of S, computed
///   as `min(M +sat m, (255 − M) +sat (255 − m))` (saturating adds), in bytes;
/// - `L = round_half_even(Σ / 2)` = `avg(M, m) − ((M ^ m) & avg & 1)` (`avg`
///   rounds halves up; the correction takes it down when `Σ` is odd and the
///   rounded-up value odd);
/// - the sector: the hue numerator `y = a − c` with `(a, c)` = `(G, B)`,
///   `(B, R)` or `(R, G)` (red, green, blue largest; ties to red, then
///   green) and the offset `o` = 360 (red, `G < B`), 0, 120 or 240, chosen in
///   bytes and widened;
/// - greys need no special case: `D = 0` gives `0 · rcp(0) = NaN`, which
///   converts to `i32::MIN` and saturates to 0, OpenCV's H = S = 0; the
///   saturating packs to bytes are OpenCV's `saturate_cast<uchar>`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn hls_block16_avx2(p: &[[u8; 3]; 16], out: &mut BandBlock) {
    hls_block16_avx2_between(p, out, |_| ());
}

/// [`hls_block16_avx2`], calling `between(0)` … `between(5)` at six points
/// of the computation, in order. The histogram counts the previous block's
/// values there (in `asm!` blocks), so that the instruction stream alternates
/// between the conversion (vector work, latency-bound) and the counting (one
/// store per value): each step's live values pass through an empty `asm!`
/// before and after `between`, which the compiler may not move across the
/// counting's `asm!`, so it cannot regroup them. Grouped, the two would take
/// turns on this kind of CPU (a queue full of one stalls the other) instead
/// of overlapping.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn hls_block16_avx2_between(
    p: &[[u8; 3]; 16],
    out: &mut BandBlock,
    mut between: impl FnMut(usize),
) {
    use std::arch::x86_64::{
        __m128i, __m256, _mm_adds_epu8, _mm_and_si128, _mm_andnot_si128, _mm_avg_epu8,
        _mm_blendv_epi8, _mm_cmpeq_epi8, _mm_loadu_si128, _mm_max_epu8, _mm_min_epu8, _mm_or_si128,
        _mm_set1_epi8, _mm_shuffle_epi8, _mm_srli_si128, _mm_storeu_si128, _mm_sub_epi8,
        _mm_xor_si128, _mm256_add_ps, _mm256_castps_si256, _mm256_castsi256_ps,
        _mm256_castsi256_si128, _mm256_cvtepi16_epi32, _mm256_cvtepi32_ps, _mm256_cvtepu8_epi16,
        _mm256_cvtepu8_epi32, _mm256_cvtps_epi32, _mm256_extracti128_si256, _mm256_mul_ps,
        _mm256_packs_epi32, _mm256_packus_epi16, _mm256_rcp_ps, _mm256_set1_ps,
        _mm256_storeu_si256, _mm256_sub_epi16,
    };
    let bytes = p.as_ptr().cast::<__m128i>();
    // SAFETY: `p` is 48 contiguous bytes: three unaligned 16-byte loads.
    let (v0, v1, v2) = unsafe {
        (
            _mm_loadu_si128(bytes),
            _mm_loadu_si128(bytes.add(1)),
            _mm_loadu_si128(bytes.add(2)),
        )
    };
    // Deinterleave: channel c of pixel j is byte 3j + c of the 48; each
    // channel gathers its bytes from the three vectors ([`DEINTERLEAVE`]).
    let mask = |c: usize, v: usize| {
        // SAFETY: each mask is 16 bytes.
        unsafe { _mm_loadu_si128(DEINTERLEAVE[c][v].as_ptr().cast()) }
    };
    let gather = |c: usize| {
        _mm_or_si128(
            _mm_or_si128(
                _mm_shuffle_epi8(v0, mask(c, 0)),
                _mm_shuffle_epi8(v1, mask(c, 1)),
            ),
            _mm_shuffle_epi8(v2, mask(c, 2)),
        )
    };
    let (mut r, mut g, mut b) = (gather(0), gather(1), gather(2));
    let ones = _mm_set1_epi8(-1);
    let mut max = _mm_max_epu8(_mm_max_epu8(r, g), b);
    let mut min = _mm_min_epu8(_mm_min_epu8(r, g), b);
    pin_xmm(&mut [&mut r, &mut g, &mut b, &mut max, &mut min]);
    between(0);
    pin_xmm(&mut [&mut r, &mut g, &mut b, &mut max, &mut min]);
    let d = _mm_sub_epi8(max, min);
    let den = _mm_min_epu8(
        _mm_adds_epu8(max, min),
        _mm_adds_epu8(_mm_xor_si128(max, ones), _mm_xor_si128(min, ones)),
    );
    let avg = _mm_avg_epu8(max, min);
    let l = _mm_sub_epi8(
        avg,
        _mm_and_si128(
            _mm_and_si128(_mm_xor_si128(max, min), avg),
            _mm_set1_epi8(1),
        ),
    );
    let mr = _mm_cmpeq_epi8(max, r);
    let mg = _mm_andnot_si128(mr, _mm_cmpeq_epi8(max, g));
    // blendv(x, y, m) takes y where m is set.
    let a = _mm_blendv_epi8(_mm_blendv_epi8(r, b, mg), g, mr);
    let c = _mm_blendv_epi8(_mm_blendv_epi8(g, r, mg), b, mr);
    // Offsets halved to fit a byte: 360 → 180 (red, a < c), 0, 120 → 60, 240 → 120.
    let below = _mm_xor_si128(_mm_cmpeq_epi8(_mm_max_epu8(a, c), a), ones);
    let o2 = _mm_blendv_epi8(
        _mm_blendv_epi8(_mm_set1_epi8(120), _mm_set1_epi8(60), mg),
        _mm_and_si128(below, _mm_set1_epi8(-76)), // 180 as a byte
        mr,
    );
    let dst = out.as_mut_ptr();
    // SAFETY: `out` is twelve u64 (96 bytes): 16-byte stores at words 4..12
    // here, one 32-byte store at words 0..4 below, all unaligned.
    unsafe {
        _mm_storeu_si128(dst.add(4).cast(), l);
        _mm_storeu_si128(dst.add(6).cast(), r);
        _mm_storeu_si128(dst.add(8).cast(), g);
        _mm_storeu_si128(dst.add(10).cast(), b);
    }
    let (mut d, mut den, mut a, mut c, mut o2) = (d, den, a, c, o2);
    pin_xmm(&mut [&mut d, &mut den, &mut a, &mut c, &mut o2]);
    between(1);
    pin_xmm(&mut [&mut d, &mut den, &mut a, &mut c, &mut o2]);
    let y = _mm256_sub_epi16(_mm256_cvtepu8_epi16(a), _mm256_cvtepu8_epi16(c));
    // Bytes to eight f32 lanes: pixels 0..8, then 8..16.
    let f8 = |v: __m128i| -> (__m256, __m256) {
        (
            _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v)),
            _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_srli_si128::<8>(v))),
        )
    };
    let (mut d0, mut d1) = f8(d);
    let (mut n0, mut n1) = f8(den);
    let (mut o0, mut o1) = f8(o2);
    let mut y0 = _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(_mm256_castsi256_si128(y)));
    let mut y1 = _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(_mm256_extracti128_si256::<1>(y)));
    let mut all = [
        &mut d0, &mut d1, &mut n0, &mut n1, &mut o0, &mut o1, &mut y0, &mut y1,
    ];
    pin_ymm(&mut all);
    between(2);
    pin_ymm(&mut all);
    let k = _mm256_set1_ps(HUE_SCALE_FULL);
    let sixty = _mm256_set1_ps(60.0);
    let two = _mm256_set1_ps(2.0);
    let full = _mm256_set1_ps(255.0);
    // S = round(255 · (D · rcp(den))); H = round((y · (60 · rcp(D)) + o) · 255/360).
    let s_of = |d: __m256, n: __m256| {
        _mm256_cvtps_epi32(_mm256_mul_ps(full, _mm256_mul_ps(d, _mm256_rcp_ps(n))))
    };
    let h_of = |d: __m256, y: __m256, o: __m256| {
        let inv = _mm256_mul_ps(sixty, _mm256_rcp_ps(d));
        _mm256_cvtps_epi32(_mm256_mul_ps(
            _mm256_add_ps(_mm256_mul_ps(y, inv), _mm256_mul_ps(o, two)),
            k,
        ))
    };
    let mut s16 = _mm256_castsi256_ps(_mm256_packs_epi32(s_of(d0, n0), s_of(d1, n1)));
    let mut rest = [
        &mut s16, &mut d0, &mut d1, &mut o0, &mut o1, &mut y0, &mut y1,
    ];
    pin_ymm(&mut rest);
    between(3);
    pin_ymm(&mut rest);
    let mut h16 = _mm256_castsi256_ps(_mm256_packs_epi32(h_of(d0, y0, o0), h_of(d1, y1, o1)));
    pin_ymm(&mut [&mut h16, &mut s16]);
    between(4);
    pin_ymm(&mut [&mut h16, &mut s16]);
    let hs = _mm256_packus_epi16(_mm256_castps_si256(h16), _mm256_castps_si256(s16));
    // SAFETY: see above (words 0..4).
    unsafe { _mm256_storeu_si256(dst.cast(), hs) };
    between(5);
}

/// Makes vectors opaque to the compiler at this point: an empty `asm!` that
/// takes and gives them back (no instruction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn pin_xmm(v: &mut [&mut std::arch::x86_64::__m128i; 5]) {
    let [a, b, c, d, e] = v;
    // SAFETY: an empty template: nothing runs.
    unsafe {
        std::arch::asm!(
            "/* {0} {1} {2} {3} {4} */",
            inout(xmm_reg) * *a,
            inout(xmm_reg) * *b,
            inout(xmm_reg) * *c,
            inout(xmm_reg) * *d,
            inout(xmm_reg) * *e,
            options(nomem, nostack, preserves_flags)
        )
    };
}

/// [`pin_xmm`] for up to eight 256-bit vectors.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn pin_ymm<const N: usize>(v: &mut [&mut std::arch::x86_64::__m256; N]) {
    for pair in v.chunks_mut(4) {
        let mut four = [std::arch::x86_64::_mm256_setzero_ps(); 4];
        for (f, p) in four.iter_mut().zip(pair.iter()) {
            *f = **p;
        }
        let [a, b, c, d] = &mut four;
        // SAFETY: an empty template: nothing runs.
        unsafe {
            std::arch::asm!(
                "/* {0} {1} {2} {3} */",
                inout(ymm_reg) * a,
                inout(ymm_reg) * b,
                inout(ymm_reg) * c,
                inout(ymm_reg) * d,
                options(nomem, nostack, preserves_flags)
            )
        };
        for (f, p) in four.iter().zip(pair.iter_mut()) {
            **p = *f;
        }
    }
}

/// A converter from RGB to 8-bit HLS (as [`rgb_to_hls_full_u8`]) with its
/// tables already fetched.
#[inline]
pub(crate) fn hls_u8_fn() -> impl Fn([u8; 3]) -> [u8; 3] {
    let t = hls_tables();
    move |p| hls_u8_with(t, p)
}

/// RGB to HSI, exactly, in `f64` (Gonzalez & Woods' formulas; Werner et al.,
/// section II-A, use its HS projection).
pub fn rgb_to_hsi(rgb: [u8; 3]) -> Hsi {
    let [r, g, b] = unit(rgb);
    let intensity = (r + g + b) / 3.0;
    let min = r.min(g).min(b);
    let saturation = if intensity > 0.0 {
        1.0 - min / intensity
    } else {
        0.0
    };
    let num = 0.5 * ((r - g) + (r - b));
    let den = ((r - g) * (r - g) + (r - b) * (g - b)).sqrt();
    let hue = if den > 0.0 {
        let theta = (num / den).clamp(-1.0, 1.0).acos().to_degrees();
        if b > g { 360.0 - theta } else { theta }
    } else {
        0.0
    };
    Hsi {
        hue: if hue >= 360.0 { 0.0 } else { hue },
        saturation: saturation.clamp(0.0, 1.0),
        intensity,
    }
}

/// The HS projection of HSI (Werner et al., section II-A): the intensity is
/// dropped and the pixel becomes the point `(H / 360, S)` of the unit square,
/// both in [0, 1). Hue is an angle, so 0 and 1 are the same hue; Werner et al.
/// treat the (H, S) plane as a square of 256 × 256 values, and so does this
/// projection (no wrap-around in distances).
pub fn hs_projection(rgb: [u8; 3]) -> [f64; 2] {
    let hsi = rgb_to_hsi(rgb);
    [hsi.hue / 360.0, hsi.saturation]
}

/// The HS projection on Werner et al.'s 8-bit grid: `H = floor(hue · 256/360)`
/// and `S = min(255, floor(saturation · 256))`, both in 0..=255 (the 256 × 256
/// plane of section II-A).
pub fn rgb_to_hsi_hs_u8(rgb: [u8; 3]) -> [u8; 2] {
    let hsi = rgb_to_hsi(rgb);
    let h = ((hsi.hue * 256.0 / 360.0) as u32).min(255) as u8;
    let s = ((hsi.saturation * 256.0) as u32).min(255) as u8;
    [h, s]
}

/// Normalised rgb (chromaticity): each channel over the sum, `r = R / (R + G + B)`;
/// black, whose chromaticity is undefined, maps to the grey point (1/3, 1/3, 1/3).
pub fn normalised_rgb(rgb: [u8; 3]) -> [f64; 3] {
    let [r, g, b] = rgb.map(f64::from);
    let s = r + g + b;
    if s > 0.0 {
        [r / s, g / s, b / s]
    } else {
        [1.0 / 3.0; 3]
    }
}

/// Reciprocals `1 / (2 S)` for channel sums `S` in 1..=765 (index 0 unused).
fn half_reciprocals() -> &'static [f64; 766] {
    static TABLE: OnceLock<[f64; 766]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = [0.0; 766];
        for (s, v) in t.iter_mut().enumerate().skip(1) {
            *v = 1.0 / (2.0 * s as f64);
        }
        t
    })
}

#[inline(always)]
fn normalised_u8_with(t: &[f64; 766], rgb: [u8; 3]) -> [u8; 3] {
    let [r, g, b] = rgb.map(u32::from);
    let s = r + g + b;
    if s == 0 {
        return [85; 3];
    }
    let inv = t[s as usize];
    // floor((510 c + S) / (2 S)), i.e. 255 c / S rounded half up. The exact
    // quotient is an integer or at least 1/(2S) ≥ 1/1530 from one, so a bias of
    // 1e-9 absorbs the reciprocal's rounding (tested exhaustively).
    let q = |c: u32| (f64::from(510 * c + s) * inv + 1e-9) as u8;
    [q(r), q(g), q(b)]
}

/// Normalised rgb on 8 bits: `round(255 · c / (R + G + B))` per channel,
/// rounded half up, in 0..=255; black maps to 85 (= 255/3, the grey point).
pub fn normalised_rgb_u8(rgb: [u8; 3]) -> [u8; 3] {
    normalised_u8_with(half_reciprocals(), rgb)
}

/// A converter from RGB to 8-bit normalised rgb (as [`normalised_rgb_u8`])
/// with its table already fetched.
#[inline]
pub(crate) fn normalised_u8_fn() -> impl Fn([u8; 3]) -> [u8; 3] {
    let t = half_reciprocals();
    move |p| normalised_u8_with(t, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(x: f64, y: f64) {
        assert!((x - y).abs() < 1e-12, "{x} != {y}");
    }

    fn hls(rgb: [u8; 3]) -> (f64, f64, f64) {
        let c = rgb_to_hls(rgb);
        (c.hue, c.lightness, c.saturation)
    }

    #[test]
    fn hls_of_primaries_secondaries_and_greys() {
        // Primaries and secondaries are fully saturated at lightness 1/2.
        for (rgb, hue) in [
            ([255, 0, 0], 0.0),
            ([255, 255, 0], 60.0),
            ([0, 255, 0], 120.0),
            ([0, 255, 255], 180.0),
            ([0, 0, 255], 240.0),
            ([255, 0, 255], 300.0),
        ] {
            let (h, l, s) = hls(rgb);
            close(h, hue);
            close(l, 0.5);
            close(s, 1.0);
        }
        // Greys: no hue, no saturation, lightness = value.
        for v in [0u8, 1, 128, 255] {
            let (h, l, s) = hls([v, v, v]);
            close(h, 0.0);
            close(l, f64::from(v) / 255.0);
            close(s, 0.0);
        }
        // (255, 128, 0): max 1, min 0, D = 1, hue = 60·(128/255) = 30.1176…
        let (h, l, s) = hls([255, 128, 0]);
        close(h, 60.0 * 128.0 / 255.0);
        close(l, 0.5);
        close(s, 1.0);
        // (51, 102, 153) = (0.2, 0.4, 0.6): blue largest, hue = 60·(0.2 − 0.4)/0.4 + 240 = 210;
        // l = 0.4 < 0.5 → s = 0.4 / 0.8 = 0.5.
        let (h, l, s) = hls([51, 102, 153]);
        close(h, 210.0);
        close(l, 0.4);
        close(s, 0.5);
        // (204, 153, 102) = (0.8, 0.6, 0.4): l = 0.6 ≥ 0.5 → s = 0.4 / (2 − 1.2) = 0.5; hue 30.
        let (h, l, s) = hls([204, 153, 102]);
        close(h, 30.0);
        close(l, 0.6);
        close(s, 0.5);
        // (255, 0, 128): red largest, G − B < 0, hue = 60·(−128/255) + 360.
        close(hls([255, 0, 128]).0, 360.0 - 60.0 * 128.0 / 255.0);
    }

    #[test]
    fn hls_u8_by_hand_and_as_opencv_gives_them() {
        // Hue scale 255/360: 120° → 85; 240° → 170; 60° → 42.5 → 42 (half to even;
        // OpenCV 5.1 gives 42 too). Lightness Σ/2 = 255/2 = 127.5 → 128 (half to even).
        assert_eq!(rgb_to_hls_full_u8([255, 0, 0]), [0, 128, 255]);
        assert_eq!(rgb_to_hls_full_u8([0, 255, 0]), [85, 128, 255]);
        assert_eq!(rgb_to_hls_full_u8([0, 0, 255]), [170, 128, 255]);
        assert_eq!(rgb_to_hls_full_u8([255, 255, 0]), [42, 128, 255]);
        // Greys: H = S = 0, L = the value.
        assert_eq!(rgb_to_hls_full_u8([7, 7, 7]), [0, 7, 0]);
        assert_eq!(rgb_to_hls_full_u8([255, 255, 255]), [0, 255, 0]);
        // Values printed by OpenCV 5.1.0's cvtColor(COLOR_RGB2HLS_FULL) on this kind of
        // machine (AMD Zen, x86_64):
        //   (255, 0, 2) → (255, 128, 255): 359.53° · 255/360 = 254.67 → 255;
        //   (10, 5, 0) → (21, 5, 255): 30° → 21.25 → 21;
        //   (100, 50, 50) → (0, 75, 85): S = 255 · 50/150 = 85;
        //   (51, 102, 153) → (149, 102, 127): S = 255 · 102/204 = 127.5 exactly, but
        //     255 · 102 · rcp(204) falls just below it → 127;
        //   (0, 1, 1) → (127, 0, 255): 180° → 127.5 exactly; the approximate
        //     reciprocal puts it just below → 127.
        assert_eq!(rgb_to_hls_full_u8([255, 0, 2]), [255, 128, 255]);
        assert_eq!(rgb_to_hls_full_u8([10, 5, 0]), [21, 5, 255]);
        assert_eq!(rgb_to_hls_full_u8([100, 50, 50]), [0, 75, 85]);
        if reciprocal_fingerprint() == RECIPROCAL_FINGERPRINT_AMD_ZEN {
            assert_eq!(rgb_to_hls_full_u8([51, 102, 153]), [149, 102, 127]);
            assert_eq!(rgb_to_hls_full_u8([0, 1, 1]), [127, 0, 255]);
        }
    }

    #[test]
    fn fast_hls_u8_equals_the_opencv_port_on_every_colour() {
        let t = hls_tables();
        for r in 0..=255u8 {
            for g in 0..=255u8 {
                for b in 0..=255u8 {
                    let p = [r, g, b];
                    assert_eq!(hls_u8_with(t, p), rgb_to_hls_full_u8_opencv(p), "{p:?}");
                }
            }
        }
    }

    #[test]
    fn block_hls_u8_equals_the_opencv_port_on_every_colour() {
        let mut block = [[0u8; 3]; 8];
        let mut n = 0;
        for r in 0..=255u8 {
            for g in 0..=255u8 {
                for b in (0..=255u8).step_by(8) {
                    for (j, p) in block.iter_mut().enumerate() {
                        *p = [r, g, b + j as u8];
                    }
                    let Some([h, l, s]) = hls_u8_block8(&block) else {
                        return; // no AVX2 here: the scalar path is the one used
                    };
                    for (j, p) in block.iter().enumerate() {
                        let o = [h[j], l[j], s[j]].map(|v| v as u8);
                        assert_eq!(o, rgb_to_hls_full_u8_opencv(*p), "{p:?}");
                        n += 1;
                    }
                }
            }
        }
        assert_eq!(n, 1 << 24);
    }

    #[test]
    fn both_block_paths_equal_the_opencv_port_on_every_colour_and_lane() {
        // Sixteen consecutive blues per block, so every colour passes through
        // every lane of the vector code and of the scalar twin's layout.
        let avx2 = {
            #[cfg(target_arch = "x86_64")]
            {
                std::arch::is_x86_feature_detected!("avx2")
            }
            #[cfg(not(target_arch = "x86_64"))]
            {
                false
            }
        };
        let scalar = hls_block16_fn();
        let mut block = [[0u8; 3]; 16];
        let (mut fast, mut slow) = ([0u64; 12], [0u64; 12]);
        let mut n = 0;
        for r in 0..=255u8 {
            for g in 0..=255u8 {
                for b in (0..=255u8).step_by(16) {
                    let shift = usize::from(g) % 16; // rotate which lane gets which blue
                    for (j, p) in block.iter_mut().enumerate() {
                        *p = [r, g, b + ((j + shift) % 16) as u8];
                    }
                    scalar(&block, &mut slow);
                    if avx2 {
                        hls_block16(true, &block, &mut fast);
                        assert_eq!(fast, slow, "{:?}", block[0]);
                    }
                    let bands: Vec<[u8; 16]> = (0..6).map(|k| block_band_bytes(&slow, k)).collect();
                    for (j, p) in block.iter().enumerate() {
                        let want = rgb_to_hls_full_u8_opencv(*p);
                        let at = BLOCK_PIXEL_BYTE[j];
                        assert_eq!([bands[0][at], bands[1][j], bands[2][at]], want, "{p:?}");
                        assert_eq!([bands[3][j], bands[4][j], bands[5][j]], *p);
                        n += 1;
                    }
                }
            }
        }
        assert_eq!(n, 1 << 24);
    }

    #[test]
    fn hsi_by_hand() {
        // Red: θ = arccos(1) = 0; green: num = −1/2·… → 120°; blue: 240°.
        for (rgb, hue) in [
            ([255, 0, 0], 0.0),
            ([0, 255, 0], 120.0),
            ([0, 0, 255], 240.0),
        ] {
            let c = rgb_to_hsi(rgb);
            assert!((c.hue - hue).abs() < 1e-9, "{rgb:?} {}", c.hue);
            close(c.saturation, 1.0);
            close(c.intensity, 1.0 / 3.0);
        }
        // Yellow (1, 1, 0): I = 2/3, S = 1 − 0 = 1, θ = arccos((0 + 1)/(2·sqrt(0 + 1·1)))
        // = arccos(1/2) = 60°.
        let y = rgb_to_hsi([255, 255, 0]);
        assert!((y.hue - 60.0).abs() < 1e-9);
        close(y.saturation, 1.0);
        close(y.intensity, 2.0 / 3.0);
        // Grey: no hue, no saturation.
        let g = rgb_to_hsi([100, 100, 100]);
        assert_eq!((g.hue, g.saturation), (0.0, 0.0));
        close(g.intensity, 100.0 / 255.0);
        // (0.2, 0.4, 0.6): I = 0.4, S = 1 − 0.2/0.4 = 0.5; num = ½(−0.2 − 0.4) = −0.3,
        // den = sqrt(0.04 + (−0.4)(−0.2)) = sqrt(0.12); θ = arccos(−0.3/0.34641) = 150°;
        // B > G → 210°.
        let c = rgb_to_hsi([51, 102, 153]);
        assert!((c.hue - 210.0).abs() < 1e-9, "{}", c.hue);
        close(c.saturation, 0.5);
        // HS projection and its 8-bit grid: 210/360 = 0.58333; 210·256/360 = 149.33 → 149;
        // 0.5·256 = 128.
        let hs = hs_projection([51, 102, 153]);
        assert!((hs[0] - 210.0 / 360.0).abs() < 1e-9);
        close(hs[1], 0.5);
        assert_eq!(rgb_to_hsi_hs_u8([51, 102, 153]), [149, 128]);
        assert_eq!(rgb_to_hsi_hs_u8([255, 0, 0]), [0, 255]);
    }

    #[test]
    fn normalised_rgb_by_hand() {
        let n = normalised_rgb([100, 50, 50]);
        close(n[0], 0.5);
        close(n[1], 0.25);
        close(n[2], 0.25);
        assert_eq!(normalised_rgb([0, 0, 0]), [1.0 / 3.0; 3]);
        // 255·0.5 = 127.5 → 128 (half up); 255·0.25 = 63.75 → 64.
        assert_eq!(normalised_rgb_u8([100, 50, 50]), [128, 64, 64]);
        assert_eq!(normalised_rgb_u8([0, 0, 0]), [85, 85, 85]);
        assert_eq!(normalised_rgb_u8([9, 0, 0]), [255, 0, 0]);
        // 255/3 = 85 for any grey.
        assert_eq!(normalised_rgb_u8([40, 40, 40]), [85, 85, 85]);
    }

    #[test]
    fn normalised_u8_equals_integer_rounding_for_every_channel_and_sum() {
        let t = half_reciprocals();
        // Every (c, S) with c ≤ S ≤ 765 occurs as the first channel of some colour.
        for s in 1..=765u32 {
            for c in s.saturating_sub(510)..=s.min(255) {
                let rest = s - c;
                let g = rest.min(255);
                let b = rest - g;
                let got = normalised_u8_with(t, [c as u8, g as u8, b as u8])[0];
                let want = ((510 * c + s) / (2 * s)) as u8;
                assert_eq!(got, want, "c = {c}, S = {s}");
            }
        }
    }
}
