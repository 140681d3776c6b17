//! The panoramic colour camera (Ulrich & Nourbakhsh's and Werner, Sitte &
//! Maire's omnicams): the unwarped ring and the catadioptric donut.

use serde::{Deserialize, Serialize};

/// The panoramic camera, imitating the omnidirectional camera on Ulrich &
/// Nourbakhsh's robot (a camera looking up at a convex mirror, its image
/// unwarped to a ring of azimuth by elevation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CameraConfig {
    /// Azimuth columns of the ring (default 360: one per degree).
    #[schemars(range(min = 1, max = 4096))]
    pub width: usize,
    /// Elevation rows of the ring (default 40).
    #[schemars(range(min = 1, max = 1024))]
    pub height: usize,
    /// Elevation of the top edge of the ring, in degrees above the horizon
    /// (default 20: a little ceiling in a 2.5 m room seen from 1 m).
    #[schemars(range(min = -89.0, max = 89.0))]
    pub elevation_top_deg: f64,
    /// Elevation of the bottom edge of the ring, in degrees (default -40: the
    /// floor from about 1.2 m out).
    #[schemars(range(min = -89.0, max = 89.0))]
    pub elevation_bottom_deg: f64,
    /// Height of the mirror's viewpoint above the floor, in metres (default
    /// 1.0, on top of a Nomad 200-like body).
    #[schemars(range(min = 0.01, max = 3.0))]
    pub mount_height: f64,
    /// Exposure: a gain applied to the linear light reaching the sensor
    /// (default 1.0).
    #[schemars(range(min = 0.0, max = 100.0))]
    pub exposure: f64,
    /// Standard deviation of the sensor's additive noise, per pixel and
    /// channel, in linear light (0..1 of full scale) (default 0.01; 0
    /// switches it off). A Gaussian quantised to 4,096 equally likely levels,
    /// independent per channel (see `pixel_noise` in this module's source).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub noise_sigma: f64,
    /// The donut image a catadioptric camera gives, or `None` for none
    /// (default a 256 x 256 donut).
    pub donut: Option<DonutConfig>,
    /// Automatic exposure, or `None` for a fixed gain (default `None`; see
    /// [`AutoExposure`] for why).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub auto_exposure: Option<AutoExposure>,
    /// Automatic white balance, or `None` for fixed colour gains (default
    /// `None`; see [`AutoWhiteBalance`] for why).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub auto_white_balance: Option<AutoWhiteBalance>,
}

/// The camera's automatic exposure: a gain on top of
/// [`CameraConfig::exposure`] that brings the ring's mean luminance to a
/// target, following the scene with a time constant.
///
/// The papers' cameras: Ulrich & Nourbakhsh (section 6) used "a Hitachi
/// KPD-50 color CCD camera with an Omnicam lens system" through a framegrabber;
/// Werner, Sitte & Maire (section III) used a data set recorded with a
/// panoramic camera at Örebro. Neither says how exposure or white balance
/// were set. A CCD camera of that kind has an automatic gain control that
/// can be switched off, and the only hint of which the authors used is
/// Ulrich & Nourbakhsh's section 7: their system "is very sensitive to
/// changes in illumination", and they would place "a reference chart into
/// the camera's visual field" for colour constancy (a chart only helps a
/// camera whose response does not drift with the scene). So the default is
/// off, the fixed gain every result so far was measured with, and a
/// scenario can switch either control on (the built-in
/// `ulrich-apartment-factors` runs its lighting factors both ways).
///
/// The model (one frame at a time, in the order the frames are taken):
/// 1. Metering: the mean linear colour `m = (m_r, m_g, m_b)` of every pixel
///    of the ring at the fixed gain, before noise and clipping (average
///    metering over the whole panorama; a real meter reads the sensor's
///    linear signal too). Its luminance is `Y(m) = 0.2126 m_r + 0.7152 m_g
///    + 0.0722 m_b` (the sRGB primaries' luminance weights, IEC 61966-2-1).
/// 2. The settled gain `a* = target / Y(w ⊙ m)`, `w` the white-balance gains
///    then in force (1 with the white balance off), clamped to
///    `1 / max_gain ..= max_gain`.
/// 3. The gain follows `a*` as a first-order low-pass filter of its
///    logarithm, in time: `ln a_n = ln a_{n-1} + (1 - exp(-Δt / τ)) (ln a* -
///    ln a_{n-1})`, `Δt` the seconds since the last frame and `τ` the time
///    constant (so after a step change of the light, the gain has made up
///    63 % of the step, in stops, after `τ` seconds). The camera is taken to
///    have looked at each frame's scene since the last frame (between frames
///    it sees what the robot drives past, which the run does not render).
///    The first frame of a run is settled: the camera was on before the run.
/// 4. Each pixel's value is `exposure * a * w_c * linear_c + noise`, then
///    clipped and encoded as with the controls off.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct AutoExposure {
    /// The mean linear luminance the control brings the ring to, 0..1 of
    /// full scale (default 0.18: middle grey, what reflected-light meters
    /// are calibrated to; about sRGB code 118).
    #[schemars(range(min = 0.01, max = 0.9))]
    pub target: f64,
    /// The time constant `τ` of the control, in seconds (default 0.5: video
    /// cameras' exposure controls settle in about a second; the papers give
    /// no figure. 0 settles every frame).
    #[schemars(range(min = 0.0, max = 600.0))]
    pub time_constant_s: f64,
    /// The largest gain the control gives, and the inverse of the smallest
    /// (default 16: four stops either way, what gain and shutter together
    /// give a camera of the kind).
    #[schemars(range(min = 1.0, max = 1000.0))]
    pub max_gain: f64,
}

impl Default for AutoExposure {
    fn default() -> Self {
        Self {
            target: 0.18,
            time_constant_s: 0.5,
            max_gain: 16.0,
        }
    }
}

/// The camera's automatic white balance: gains on the red and blue channels
/// that make the ring's mean colour grey (the grey-world assumption,
/// Buchsbaum 1980: a scene's average reflectance is neutral), following the
/// scene with a time constant. Off by default, for the reasons
/// [`AutoExposure`] gives.
///
/// The model: from the same metering as [`AutoExposure`]'s (the mean linear
/// colour `m` at the fixed gain), the settled gains are `w* = (m_g / m_r, 1,
/// m_g / m_b)` (green held, as cameras do), each clamped to `1 / max_gain
/// ..= max_gain` (1 where a channel's mean is 0 and green's too); each gain
/// follows its settled value with the same first-order low-pass filter of
/// its logarithm in time, with this control's own time constant; the first
/// frame is settled. The white balance is updated before the exposure, which
/// meters the balanced colour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct AutoWhiteBalance {
    /// The time constant `τ` of the control, in seconds (default 2: white
    /// balance follows the scene more slowly than exposure, so that one
    /// coloured wall does not swing it; the papers give no figure. 0
    /// settles every frame).
    #[schemars(range(min = 0.0, max = 600.0))]
    pub time_constant_s: f64,
    /// The largest gain on red or blue, and the inverse of the smallest
    /// (default 4: two stops either way, enough for tungsten to daylight).
    #[schemars(range(min = 1.0, max = 100.0))]
    pub max_gain: f64,
}

impl Default for AutoWhiteBalance {
    fn default() -> Self {
        Self {
            time_constant_s: 2.0,
            max_gain: 4.0,
        }
    }
}

/// The state of a camera's automatic controls over a run: the gains in
/// force and when they were last set (see [`AutoExposure`] and
/// [`AutoWhiteBalance`] for the model).
#[derive(Clone, Debug, PartialEq)]
pub struct CameraControls {
    exposure: Option<AutoExposure>,
    white_balance: Option<AutoWhiteBalance>,
    /// `ln` of the exposure gain and of the red, green and blue
    /// white-balance gains, and the time they were set at; `None` before
    /// the first frame.
    state: Option<(f64, [f64; 3], f64)>,
}

/// Rec. 709 / sRGB luminance weights of linear red, green and blue.
pub const LUMINANCE: [f64; 3] = [0.2126, 0.7152, 0.0722];

impl CameraControls {
    /// The controls `config` switches on, before the first frame; `None`
    /// when both are off.
    pub fn new(config: &CameraConfig) -> Option<Self> {
        if config.auto_exposure.is_none() && config.auto_white_balance.is_none() {
            return None;
        }
        Some(Self {
            exposure: config.auto_exposure.clone(),
            white_balance: config.auto_white_balance.clone(),
            state: None,
        })
    }

    /// The gains (red, green, blue, on top of the fixed exposure) for a
    /// frame taken at `time` seconds whose ring meters `mean` (its mean
    /// linear colour at the fixed gain), the controls updated to it.
    pub fn gains(&mut self, time: f64, mean: [f64; 3]) -> [f64; 3] {
        let step = |tau: f64, last: Option<f64>| -> f64 {
            match last {
                // The first frame settles.
                None => 1.0,
                Some(t0) => {
                    let dt = (time - t0).max(0.0);
                    if tau > 0.0 {
                        1.0 - (-dt / tau).exp()
                    } else {
                        1.0
                    }
                }
            }
        };
        let last_time = self.state.map(|s| s.2);
        let (mut log_a, mut log_w) = self.state.map_or((0.0, [0.0; 3]), |s| (s.0, s.1));
        if let Some(wb) = &self.white_balance {
            let k = step(wb.time_constant_s, last_time);
            let limit = wb.max_gain.ln();
            for c in [0, 2] {
                let ratio = mean[1] / mean[c];
                let settled = if ratio.is_nan() { 0.0 } else { ratio.ln() };
                let settled = settled.clamp(-limit, limit);
                log_w[c] += k * (settled - log_w[c]);
            }
        }
        let w = log_w.map(f64::exp);
        if let Some(ae) = &self.exposure {
            let k = step(ae.time_constant_s, last_time);
            let limit = ae.max_gain.ln();
            let y: f64 = (0..3).map(|c| LUMINANCE[c] * w[c] * mean[c]).sum();
            let settled = (ae.target / y).ln();
            let settled = if settled.is_nan() { 0.0 } else { settled };
            let settled = settled.clamp(-limit, limit);
            log_a += k * (settled - log_a);
        }
        self.state = Some((log_a, log_w, time));
        let a = log_a.exp();
        w.map(|wc| a * wc)
    }
}

/// A ring before exposure: each pixel's linear colour as the scene gives
/// it, for [`CameraControls`] to meter and the suite to develop
/// ([`crate::SensorSuite::develop`]). What [`crate::SensorSuite::sense`]
/// returns beside the frame when the camera's automatic controls are on.
#[derive(Clone, Debug, PartialEq)]
pub struct RawRing {
    /// Azimuth columns.
    pub width: usize,
    /// Elevation rows.
    pub height: usize,
    /// `width * height` linear colours, row-major like [`Ring::pixels`],
    /// before the fixed exposure, the controls' gains and noise.
    pub linear: Vec<[f64; 3]>,
    /// The frame's camera key: the noise the ring is developed with.
    pub key: u64,
}

impl RawRing {
    /// The mean linear colour of the ring times `exposure`: what the
    /// controls meter.
    pub fn mean(&self, exposure: f64) -> [f64; 3] {
        let mut sum = [0.0f64; 3];
        for p in &self.linear {
            for c in 0..3 {
                sum[c] += p[c];
            }
        }
        let n = self.linear.len().max(1) as f64;
        sum.map(|s| exposure * s / n)
    }
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            width: 360,
            height: 40,
            elevation_top_deg: 20.0,
            elevation_bottom_deg: -40.0,
            mount_height: 1.0,
            exposure: 1.0,
            noise_sigma: 0.01,
            donut: Some(DonutConfig::default()),
            auto_exposure: None,
            auto_white_balance: None,
        }
    }
}

/// The donut (the raw catadioptric image) of the panoramic camera.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DonutConfig {
    /// Side of the square image, in pixels (default 256).
    #[schemars(range(min = 1, max = 2048))]
    pub size: usize,
    /// Radius of the inner edge of the donut (the lowest elevation), as a
    /// fraction of half the image side (default 0.25).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub inner_radius: f64,
    /// Radius of the outer edge (the highest elevation), as a fraction of
    /// half the image side (default 0.98).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub outer_radius: f64,
}

impl Default for DonutConfig {
    fn default() -> Self {
        Self {
            size: 256,
            inner_radius: 0.25,
            outer_radius: 0.98,
        }
    }
}

/// The donut image: square, `size` x `size`, row-major sRGB pixels, with a
/// mask that is `true` where the mirror images the world (between the inner
/// and outer radii) and `false` elsewhere (those pixels are black).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Donut {
    /// Side of the image, in pixels.
    pub size: usize,
    /// `size * size` pixels, row-major, `[r, g, b]`.
    pub pixels: Vec<[u8; 3]>,
    /// `size * size` flags, row-major: `true` inside the donut.
    pub mask: Vec<bool>,
}

use super::SensorSuite;
use super::shading::{PlaneTerm, ROW_BLOCK, WallTerm, mix64};
use crate::WorldState;
use crate::geometry::{Hit, Owner, View};
use observations::{Pose2, Ring};

/// What the camera precomputes from its configuration: each column's
/// direction relative to the heading, each row's elevation slope, and the
/// donut's pixel map.
#[derive(Clone, Debug)]
pub(crate) struct CameraTables {
    /// `(cos, sin)` of each column's azimuth from the heading.
    columns: Vec<[f64; 2]>,
    /// `tan` of each row's elevation, row 0 highest.
    slopes: Vec<f64>,
    /// The first row whose slope is not above 0 (below the rows that may
    /// see the ceiling).
    horizon: usize,
    /// For each donut pixel, the ring pixel it shows, or `u32::MAX` outside the mask.
    donut: Option<(usize, Vec<u32>)>,
}

impl CameraTables {
    /// The tables for `config`.
    ///
    /// Column `c` looks along azimuth `c * 360 / width` degrees,
    /// counter-clockwise from the heading (as [`observations::Ring`] says); row
    /// `r` along elevation `top - (r + 0.5) * (top - bottom) / height`: the
    /// band from `elevation_bottom_deg` to `elevation_top_deg` is divided into
    /// `height` equal rows, each sampled at its centre.
    pub(crate) fn new(config: &CameraConfig) -> Self {
        let columns = (0..config.width)
            .map(|c| {
                let a = c as f64 * std::f64::consts::TAU / config.width as f64;
                [a.cos(), a.sin()]
            })
            .collect();
        let step = (config.elevation_top_deg - config.elevation_bottom_deg) / config.height as f64;
        let slopes: Vec<f64> = (0..config.height)
            .map(|r| {
                (config.elevation_top_deg - (r as f64 + 0.5) * step)
                    .to_radians()
                    .tan()
            })
            .collect();
        let donut = config
            .donut
            .as_ref()
            .map(|d| (d.size, donut_map(config, d)));
        Self {
            columns,
            horizon: slopes.partition_point(|&t| t > 0.0),
            slopes,
            donut,
        }
    }

    /// Whether the rows' slopes fall strictly down the ring, as the ring's
    /// renderer assumes (see `rows_meeting`): true unless rows are too close
    /// for their elevations to differ in floating point.
    pub(crate) fn slopes_fall(&self) -> bool {
        self.slopes.windows(2).all(|w| w[0] > w[1])
    }

    /// The donut image of `ring`, if the donut is on.
    pub(crate) fn donut(&self, ring: &Ring) -> Option<Donut> {
        let (size, map) = self.donut.as_ref()?;
        let mut pixels = Vec::with_capacity(map.len());
        let mut mask = Vec::with_capacity(map.len());
        for &i in map {
            if i == u32::MAX {
                pixels.push([0, 0, 0]);
                mask.push(false);
            } else {
                pixels.push(ring.pixels[i as usize]);
                mask.push(true);
            }
        }
        Some(Donut {
            size: *size,
            pixels,
            mask,
        })
    }
}

/// The donut's pixel map: the image of an equiangular catadioptric camera
/// seen from above, the heading to the right (+x of the image) and azimuth
/// counter-clockwise (so the robot's left is up). The radius from the image
/// centre, between `inner_radius` and `outer_radius` of half the side, maps
/// linearly to elevation, from the ring's lowest (inner) to its highest
/// (outer). Each donut pixel shows the ring pixel nearest its centre's
/// azimuth and elevation (the donut is resampled from the ring, not traced
/// separately). A real camera under its mirror sees this image mirrored.
fn donut_map(camera: &CameraConfig, donut: &DonutConfig) -> Vec<u32> {
    let s = donut.size;
    let half = s as f64 / 2.0;
    let (w, h) = (camera.width, camera.height);
    let mut map = Vec::with_capacity(s * s);
    for py in 0..s {
        for px in 0..s {
            let dx = px as f64 + 0.5 - half;
            let dy = half - (py as f64 + 0.5);
            let r = dx.hypot(dy) / half;
            if r < donut.inner_radius || r > donut.outer_radius {
                map.push(u32::MAX);
                continue;
            }
            // Fraction of the way from the lowest elevation (inner) to the highest (outer).
            let f = (r - donut.inner_radius) / (donut.outer_radius - donut.inner_radius);
            let row = (((1.0 - f) * h as f64).floor() as usize).min(h - 1);
            let azimuth = dy.atan2(dx).rem_euclid(std::f64::consts::TAU);
            let column = ((azimuth / std::f64::consts::TAU * w as f64).round() as usize) % w;
            map.push((row * w + column) as u32);
        }
    }
    map
}

/// What a run of rows of a ring column shows, for lighting rows in runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shows {
    /// Hit `k` of the column's hits, a vertical surface (row height in `a`).
    Surface(u32),
    /// The floor (`true`) or ceiling of a room (plan point in `a`, `b`).
    Plane(bool, u32),
    /// The top (`true`) or bottom of the solid whose face is hit `k`, met
    /// from inside, in a room (`u32::MAX` for none; plan point in `a`, `b`).
    Cap(u32, bool, u32),
}

/// Row `r` showing `what` into `runs` (`(first row, one past the last, what
/// they show)`): the last run grown by it if that ends at `r` showing the
/// same, else a new run.
#[inline(always)]
fn extend_runs(runs: &mut Vec<(usize, usize, Shows)>, r: usize, what: Shows) {
    match runs.last_mut() {
        Some((_, r1, last)) if *r1 == r && *last == what => *r1 = r + 1,
        _ => runs.push((r, r + 1, what)),
    }
}

/// For each row slope of `slopes`, from a camera `cam_h` metres up under a
/// ceiling at `ceiling` metres: the horizontal distance at which the row's
/// ray meets the floor or the ceiling (infinity for neither), and whether
/// it is the floor.
fn floor_and_ceiling(slopes: &[f64], cam_h: f64, ceiling: f64) -> Vec<(f64, bool)> {
    slopes
        .iter()
        .map(|&t| {
            let d_floor = if t < 0.0 { cam_h / -t } else { f64::INFINITY };
            let d_ceiling = if t > 0.0 {
                (ceiling - cam_h).max(0.0) / t
            } else {
                f64::INFINITY
            };
            (d_floor.min(d_ceiling), d_floor <= d_ceiling)
        })
        .collect()
}

/// The rows `lo..hi` of a column whose rays meet `hit` before the floor or
/// ceiling (at `planes[r].0`) and within its heights: the ray of row `r`, of
/// slope `slopes[r]` from the camera at height `cam_h`, is at the height
/// `cam_h + distance * slope` there. `horizon` is the first row whose slope
/// is not above 0.
///
/// They are a run: slopes fall down the column (and so do those heights), the
/// ceiling's distance grows down to the horizon, and the floor's shrinks
/// below it (each is a monotone function of the slope, in floating point as
/// in exact arithmetic). So each bound is found by bisection, with the very
/// comparisons a row-by-row test would make (negated where the bisection
/// needs the other side, so a NaN falls where that test puts it).
#[allow(clippy::neg_cmp_op_on_partial_ord)]
#[inline(always)]
fn rows_meeting(
    hit: &Hit,
    cam_h: f64,
    slopes: &[f64],
    planes: &[(f64, bool)],
    horizon: usize,
) -> (usize, usize) {
    let d = hit.distance;
    let lo = planes[..horizon].partition_point(|&(d_plane, _)| !(d < d_plane));
    let hi = horizon + planes[horizon..].partition_point(|&(d_plane, _)| d < d_plane);
    if lo >= hi {
        return (lo, hi);
    }
    // Within those rows, the heights' bounds: often the first row is not
    // above the top and the last not below the bottom, and then (heights
    // falling) none is, without a search.
    let below_top = |t: f64| cam_h + d * t <= hit.z_max;
    let above_bottom = |t: f64| cam_h + d * t >= hit.z_min;
    let lo = if below_top(slopes[lo]) {
        lo
    } else {
        lo + slopes[lo..hi].partition_point(|&t| !below_top(t))
    };
    if lo >= hi {
        return (lo, hi);
    }
    let hi = if above_bottom(slopes[hi - 1]) {
        hi
    } else {
        lo + slopes[lo..hi].partition_point(|&t| above_bottom(t))
    };
    (lo, hi)
}

/// Scratch rows of one column: two coordinates per row and the irradiance
/// of a run of rows, channel by channel (so the lighting loops over rows
/// with every light's arithmetic unchanged, several rows at once). Each is
/// [`ROW_BLOCK`] rows longer than the column, so that a run starting at any
/// row has whole blocks to be lit in (the rows past its end are padding).
struct RowBuffers {
    a: Vec<f64>,
    b: Vec<f64>,
    e: [Vec<f64>; 3],
    reflectance: Vec<[f64; 3]>,
}

impl RowBuffers {
    fn new(h: usize) -> Self {
        let n = h + ROW_BLOCK;
        Self {
            a: vec![0.0; n],
            b: vec![0.0; n],
            e: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            reflectance: vec![[0.0; 3]; h],
        }
    }

    /// Rows `r0..r1` of `a` and irradiance buffers for them, both padded to
    /// whole blocks of [`ROW_BLOCK`].
    fn run(&mut self, r0: usize, r1: usize) -> (&[f64], [&mut [f64]; 3]) {
        let n = (r1 - r0).next_multiple_of(ROW_BLOCK);
        let [r, g, b] = &mut self.e;
        (&self.a[r0..r0 + n], [&mut r[..n], &mut g[..n], &mut b[..n]])
    }

    /// Rows `r0..r1` of `a` and `b` and irradiance buffers for them, padded
    /// to whole blocks.
    fn run_xy(&mut self, r0: usize, r1: usize) -> (&[f64], &[f64], [&mut [f64]; 3]) {
        let n = (r1 - r0).next_multiple_of(ROW_BLOCK);
        let [r, g, b] = &mut self.e;
        (
            &self.a[r0..r0 + n],
            &self.b[r0..r0 + n],
            [&mut r[..n], &mut g[..n], &mut b[..n]],
        )
    }

    /// The irradiance of row `i` of the last run.
    #[inline]
    fn irradiance(&self, i: usize) -> [f64; 3] {
        [self.e[0][i], self.e[1][i], self.e[2][i]]
    }
}

/// Three independent deviates of mean 0 and variance 1, one per channel of
/// pixel `index` of a frame keyed `key`: one 64-bit hash of the key and the
/// pixel, whose bits `0..12`, `21..33` and `42..54` each pick one of the
/// [`NOISE_LEVELS`] entries of [`gaussian_table`].
///
/// The distribution is a Gaussian quantised to its `NOISE_LEVELS` equally
/// likely mid-quantiles `Φ⁻¹((i + ½) / NOISE_LEVELS)`, rescaled so that its
/// variance is exactly 1 (the mid-quantiles alone have variance about
/// 0.9985); it is symmetric, so its mean is exactly 0, and its tails reach
/// about 3.7 standard deviations (the earlier four-uniform Irwin–Hall sum
/// stopped at 3.46). One hash per pixel instead of one per channel.
///
/// `index` enters as `index * NOISE_STRIDE` (wrapping), which a caller may
/// pass directly to [`noise_of_product`] (sums of such products are the
/// products of sums, so a row of pixels needs additions only).
#[cfg(test)]
fn pixel_noise(table: &GaussianTable, key: u64, index: u64) -> [f64; 3] {
    noise_of_product(table, key, index.wrapping_mul(NOISE_STRIDE))
}

/// The multiplier of the pixel index in [`pixel_noise`].
const NOISE_STRIDE: u64 = 0xd1b5_4a32_d192_ed03;

/// The number of levels of the quantised Gaussian of [`pixel_noise`].
pub(crate) const NOISE_LEVELS: usize = 4096;

/// The levels of the quantised Gaussian of [`pixel_noise`], in increasing order.
pub(crate) type GaussianTable = [f32; NOISE_LEVELS];

/// [`pixel_noise`] of the pixel whose index times [`NOISE_STRIDE`] is `product`.
#[cfg(test)]
fn noise_of_product(table: &GaussianTable, key: u64, product: u64) -> [f64; 3] {
    noise_of_hash(table, mix64(key ^ product)).map(f64::from)
}

/// The three deviates of [`pixel_noise`] from its hash `h`.
#[inline(always)]
fn noise_of_hash(table: &GaussianTable, h: u64) -> [f32; 3] {
    let mask = NOISE_LEVELS as u64 - 1;
    [
        table[(h & mask) as usize],
        table[((h >> 21) & mask) as usize],
        table[((h >> 42) & mask) as usize],
    ]
}

/// The standard normal quantile function `Φ⁻¹(p)` for `0 < p < 1`, by
/// Acklam's rational approximation (relative error below 1.2e-9, ample for
/// noise levels stored as `f32`). Written here rather than taken from a
/// statistics crate: the table of [`gaussian_table`] is its only use.
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    const P_LOW: f64 = 0.02425;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < P_LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - P_LOW {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The levels of the quantised Gaussian of [`pixel_noise`]: the
/// mid-quantiles of the standard normal, mirrored so the table is exactly
/// symmetric, scaled to variance 1 (computed once, in `f64`).
pub(crate) fn gaussian_table() -> &'static GaussianTable {
    static TABLE: std::sync::LazyLock<Box<GaussianTable>> = std::sync::LazyLock::new(|| {
        let half = NOISE_LEVELS / 2;
        // The upper half, `Φ⁻¹((half + i + ½) / NOISE_LEVELS)`.
        let upper: Vec<f64> = (0..half)
            .map(|i| {
                normal_quantile((half + i) as f64 / NOISE_LEVELS as f64 + 0.5 / NOISE_LEVELS as f64)
            })
            .collect();
        let variance = upper.iter().map(|z| z * z).sum::<f64>() / half as f64;
        let scale = variance.sqrt().recip();
        Box::new(std::array::from_fn(|i| {
            if i < half {
                -(upper[half - 1 - i] * scale) as f32
            } else {
                (upper[i - half] * scale) as f32
            }
        }))
    });
    &TABLE
}

impl SensorSuite {
    /// Render the unwarped ring at `pose` in `state`.
    ///
    /// For each column one 2-D ray is cast from the camera's plan position,
    /// collecting every surface up to the first that spans floor to ceiling.
    /// Each row's 3-D ray (its elevation's slope `tan e`) is then at height
    /// `mount_height + d tan e` at horizontal distance `d`: it shows the first
    /// surface whose height range contains that height, unless it meets the
    /// floor (at `d = mount_height / tan(-e)`) or the ceiling of the camera's
    /// room (at `d = (ceiling - mount_height) / tan e`) first. Floors and
    /// ceilings take the material of the room containing the point (the
    /// camera's room if none); rays that meet nothing are black. A row ray
    /// that meets a solid's far face from inside has passed in through its top
    /// (or bottom): it shows the top (bottom) at the height `z_max` (`z_min`),
    /// lit as a horizontal surface.
    ///
    /// A point's linear colour is `exposure * reflectance * irradiance` (see
    /// [`super::shading::Lighting::irradiance`]), plus sensor noise of
    /// `noise_sigma` per channel, clamped to 0..1 and encoded to sRGB. The
    /// irradiance of walls, floors, ceilings and the tops and bottoms of
    /// solids is computed for runs of rows that show the same surface at
    /// once, to a relative error below 1e-6
    /// ([`super::shading::Lighting::wall_irradiance_rows`]; about two channels
    /// in a million land one code away from the `f64` sum).
    ///
    /// With `raw`, the camera's automatic controls are on: the linear
    /// colours (before exposure and noise) go there instead, row-major, for
    /// [`SensorSuite::develop_ring`], and the ring returned is black.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn render_ring(
        &self,
        config: &CameraConfig,
        tables: &CameraTables,
        view: &View<'_>,
        state: &WorldState,
        pose: Pose2,
        key: u64,
        mut raw: Option<&mut Vec<[f64; 3]>>,
    ) -> Ring {
        let (w, h) = (config.width, config.height);
        if let Some(raw) = raw.as_deref_mut() {
            raw.clear();
            raw.resize(w * h, [0.0; 3]);
        }
        let mut pixels = vec![[0u8; 3]; w * h];
        let origin = [pose.x, pose.y];
        let cam_h = config.mount_height;
        let cam_room = self.rooms.room_at(origin);
        let ceiling = cam_room.map_or(self.plan.max_height(), |r| self.room_surfaces[r].2);
        let (sin_h, cos_h) = pose.heading.sin_cos();
        let mut hits: Vec<Hit> = Vec::with_capacity(16);
        // Lighting terms that do not change within a frame (floor and
        // ceiling of each room) or within a column (the wall a run of rows
        // shows): the same sums as `Lighting::irradiance`, fewer operations.
        let plane_terms = |z: f64, up: bool| -> Vec<Vec<PlaneTerm>> {
            self.lighting
                .room_lights
                .iter()
                .map(|lights| {
                    let mut out = Vec::new();
                    self.lighting
                        .plane_terms(z, up, lights, &state.light_levels, origin, &mut out);
                    out
                })
                .collect()
        };
        // Each room's ambient light (its lamps' and windows' indirect
        // light; empty without it: the world's ambient everywhere).
        let mut room_ambient = Vec::new();
        self.lighting
            .room_ambients(&state.light_levels, &mut room_ambient);
        let ambient_of = |room: Option<usize>| match room.or(cam_room) {
            Some(r) if !room_ambient.is_empty() => room_ambient[r],
            _ => self.lighting.ambient,
        };
        let floor_terms = plane_terms(0.0, true);
        let ceiling_terms = plane_terms(ceiling, false);
        let mut wall_terms: Vec<WallTerm> = Vec::with_capacity(self.lighting.lights.len());
        let mut cap_terms: Vec<PlaneTerm> = Vec::with_capacity(self.lighting.lights.len());
        // Per row, fixed for the frame: where the row's ray meets the floor
        // or the ceiling (infinity for neither), and which it is.
        let planes = floor_and_ceiling(&tables.slopes, cam_h, ceiling);
        // Of the current column: its runs of rows showing one surface each,
        // and per row the coordinates the lighting needs and its linear
        // colour.
        let mut runs: Vec<(usize, usize, Shows)> = Vec::with_capacity(h);
        let (mut open, mut still_open) = (Vec::with_capacity(h), Vec::with_capacity(h));
        let mut rows = RowBuffers::new(h);
        let mut linear = vec![[0.0f64; 3]; h];
        let mut values = vec![[0.0f64; 3]; h];
        let mut codes = vec![[0u8; 3]; h];
        let mut deviates = vec![[0f32; 3]; h];
        let table = gaussian_table();
        for (c, rel) in tables.columns.iter().enumerate() {
            let dir = [
                cos_h * rel[0] - sin_h * rel[1],
                sin_h * rel[0] + cos_h * rel[1],
            ];
            view.cast_all(origin, dir, self.reach, ceiling, &mut hits);
            // Paint each run of rows with the nearest hit its rays meet
            // before the floor or ceiling (`open` holds the rows no hit has
            // yet taken), then the rows left with their floor or ceiling.
            runs.clear();
            open.clear();
            open.push((0, h));
            for (k, hit) in hits.iter().enumerate() {
                if open.is_empty() {
                    break;
                }
                let (lo, hi) = rows_meeting(hit, cam_h, &tables.slopes, &planes, tables.horizon);
                if lo >= hi {
                    continue;
                }
                still_open.clear();
                for &(a, b) in &open {
                    let (x, y) = (a.max(lo), b.min(hi));
                    if x >= y {
                        still_open.push((a, b));
                        continue;
                    }
                    if a < x {
                        still_open.push((a, x));
                    }
                    if y < b {
                        still_open.push((y, b));
                    }
                    if hit.exiting {
                        // Met from inside: a row's ray came in through the
                        // solid's top (looking down) or bottom (looking up),
                        // unless it is level.
                        for (r, &t) in tables.slopes.iter().enumerate().take(y).skip(x) {
                            if t == 0.0 {
                                rows.a[r] = cam_h + hit.distance * t;
                                runs.push((r, r + 1, Shows::Surface(k as u32)));
                                continue;
                            }
                            let z = if t < 0.0 { hit.z_max } else { hit.z_min };
                            let d = ((z - cam_h) / t).clamp(0.0, hit.distance);
                            let p = [origin[0] + dir[0] * d, origin[1] + dir[1] * d];
                            rows.a[r] = p[0];
                            rows.b[r] = p[1];
                            let room = self.rooms.room_at(p).map_or(u32::MAX, |r| r as u32);
                            let what = Shows::Cap(k as u32, t < 0.0, room);
                            extend_runs(&mut runs, r, what);
                        }
                    } else {
                        for (a, &t) in rows.a[x..y].iter_mut().zip(&tables.slopes[x..y]) {
                            *a = cam_h + hit.distance * t;
                        }
                        runs.push((x, y, Shows::Surface(k as u32)));
                    }
                }
                std::mem::swap(&mut open, &mut still_open);
            }
            for &(a, b) in &open {
                for r in a..b {
                    let (d_plane, floor) = planes[r];
                    let room = if d_plane.is_finite() {
                        let p = [origin[0] + dir[0] * d_plane, origin[1] + dir[1] * d_plane];
                        rows.a[r] = p[0];
                        rows.b[r] = p[1];
                        self.rooms.room_at(p).or(cam_room)
                    } else {
                        None
                    };
                    let Some(room) = room else {
                        linear[r] = [0.0; 3];
                        continue;
                    };
                    let what = Shows::Plane(floor, room as u32);
                    extend_runs(&mut runs, r, what);
                }
            }
            // Light each run of rows showing the same surface together.
            // `wall_terms` belong to hit `wall_hit` of this column's `hits`.
            let mut wall_hit = usize::MAX;
            for &(r0, r1, what) in &runs {
                match what {
                    Shows::Surface(k) => {
                        let hit = &hits[k as usize];
                        if wall_hit != k as usize {
                            self.lighting.wall_terms(
                                hit.point,
                                hit.normal,
                                self.surface_lights(hit),
                                &state.light_levels,
                                &mut wall_terms,
                            );
                            wall_hit = k as usize;
                        }
                        // The room the surface is seen in: the point 1 cm
                        // back along the ray.
                        let ambient = if room_ambient.is_empty() {
                            self.lighting.ambient
                        } else {
                            let p = [hit.point[0] - 0.01 * dir[0], hit.point[1] - 0.01 * dir[1]];
                            ambient_of(self.rooms.room_at(p))
                        };
                        let (z, e) = rows.run(r0, r1);
                        self.lighting
                            .wall_irradiance_rows(&wall_terms, ambient, z, e);
                        self.appearances[hit.material].reflectance_column(
                            hit.u,
                            &rows.a[r0..r1],
                            &mut rows.reflectance,
                        );
                        for (i, lin) in linear[r0..r1].iter_mut().enumerate() {
                            let reflectance = rows.reflectance[i];
                            let e = rows.irradiance(i);
                            *lin = [
                                reflectance[0] * e[0],
                                reflectance[1] * e[1],
                                reflectance[2] * e[2],
                            ];
                        }
                        // A window's glass adds the daylight it lets in.
                        let patches = hit
                            .segment_index()
                            .and_then(|s| self.lighting.segment_windows.get(s));
                        for patch in patches.into_iter().flatten() {
                            if !(hit.u >= patch.u[0] && hit.u <= patch.u[1]) {
                                continue;
                            }
                            let heights = &rows.a[r0..r1];
                            for (lin, &z) in linear[r0..r1].iter_mut().zip(heights) {
                                if z >= patch.z[0] && z <= patch.z[1] {
                                    for (l, g) in lin.iter_mut().zip(patch.radiance) {
                                        *l += g;
                                    }
                                }
                            }
                        }
                    }
                    Shows::Plane(floor, room) => {
                        let room = room as usize;
                        let (floor_m, ceiling_m, _) = self.room_surfaces[room];
                        let (material, terms) = if floor {
                            (floor_m, &floor_terms[room])
                        } else {
                            (ceiling_m, &ceiling_terms[room])
                        };
                        let (x, y, e) = rows.run_xy(r0, r1);
                        self.lighting
                            .plane_irradiance_rows(terms, ambient_of(Some(room)), x, y, e);
                        self.reflect_plane(material, &rows, r0, r1, &mut linear);
                    }
                    Shows::Cap(k, top, room) => {
                        // Lit as a floor or ceiling at the solid's top or
                        // bottom, by the lights of its room.
                        let hit = &hits[k as usize];
                        let lights: &[u16] = match self.lighting.room_lights.get(room as usize) {
                            Some(lights) => lights,
                            None => &self.lighting.all_lights,
                        };
                        let z = if top { hit.z_max } else { hit.z_min };
                        self.lighting.plane_terms(
                            z,
                            top,
                            lights,
                            &state.light_levels,
                            origin,
                            &mut cap_terms,
                        );
                        let (x, y, e) = rows.run_xy(r0, r1);
                        let ambient = ambient_of((room != u32::MAX).then_some(room as usize));
                        self.lighting
                            .plane_irradiance_rows(&cap_terms, ambient, x, y, e);
                        self.reflect_plane(hit.material, &rows, r0, r1, &mut linear);
                    }
                }
            }
            // With the automatic controls on, the linear values wait for
            // the gains (`SensorSuite::develop`).
            if let Some(raw) = raw.as_deref_mut() {
                for (r, lin) in linear.iter().enumerate() {
                    raw[r * w + c] = *lin;
                }
                continue;
            }
            // The column's linear values after exposure and noise, then their codes.
            let exposure = config.exposure;
            if config.noise_sigma > 0.0 {
                // Pixel `(r, c)` is draw `r * w + c`.
                let sigma = config.noise_sigma;
                let m = NOISE_STRIDE;
                // `(r * w + c) * m`, row by row.
                let step = (w as u64).wrapping_mul(m);
                let mut product = (c as u64).wrapping_mul(m);
                // The hashes and look-ups (scalar: the compiler would
                // vectorise the hashes alone, emulating 64-bit products at
                // three times the cost), then the arithmetic on flat arrays
                // (which vectorises).
                for n in deviates.iter_mut() {
                    *n = noise_of_hash(table, mix64(key ^ product));
                    product = product.wrapping_add(step);
                }
                let flat = values.as_flattened_mut().iter_mut();
                for ((v, &lin), &n) in flat.zip(linear.as_flattened()).zip(deviates.as_flattened())
                {
                    *v = exposure * lin + sigma * f64::from(n);
                }
            } else {
                let flat = values.as_flattened_mut().iter_mut();
                for (v, &lin) in flat.zip(linear.as_flattened()) {
                    *v = exposure * lin;
                }
            }
            self.encoder
                .encode_all(values.as_flattened(), codes.as_flattened_mut());
            for (r, &code) in codes.iter().enumerate() {
                pixels[r * w + c] = code;
            }
        }
        Ring {
            width: w,
            height: h,
            pixels,
        }
    }

    /// The ring of `raw` with the automatic controls' `gains` (red, green,
    /// blue) on top of the fixed exposure: each pixel's value is
    /// `(exposure * linear_c) * gain_c + noise_sigma * deviate_c`, the deviates those
    /// [`SensorSuite::render_ring`] would draw for the pixel, then encoded.
    /// With gains of exactly 1 this is the ring rendered with the controls
    /// off, bit for bit.
    pub(crate) fn develop_ring(
        &self,
        config: &CameraConfig,
        raw: &RawRing,
        gains: [f64; 3],
    ) -> Ring {
        let (w, h) = (raw.width, raw.height);
        let table = gaussian_table();
        let exposure = config.exposure;
        let sigma = config.noise_sigma;
        let mut values = vec![[0.0f64; 3]; w * h];
        for (i, (v, lin)) in values.iter_mut().zip(&raw.linear).enumerate() {
            let n = if sigma > 0.0 {
                let product = (i as u64).wrapping_mul(NOISE_STRIDE);
                noise_of_hash(table, mix64(raw.key ^ product))
            } else {
                [0.0; 3]
            };
            for ch in 0..3 {
                let exposed = (exposure * lin[ch]) * gains[ch];
                v[ch] = if sigma > 0.0 {
                    exposed + sigma * f64::from(n[ch])
                } else {
                    exposed
                };
            }
        }
        let mut pixels = vec![[0u8; 3]; w * h];
        self.encoder
            .encode_all(values.as_flattened(), pixels.as_flattened_mut());
        Ring {
            width: w,
            height: h,
            pixels,
        }
    }

    /// The lights that may reach a wall, door, furniture or person hit.
    fn surface_lights(&self, hit: &Hit) -> &[u16] {
        let lighting = &self.lighting;
        match (hit.owner, hit.segment_index(), hit.circle_index()) {
            (Owner::Person(_), _, _) => match self.rooms.room_at(hit.point) {
                Some(room) => &lighting.room_lights[room],
                None => &lighting.all_lights,
            },
            (_, Some(s), _) => &lighting.segment_lights[s],
            (_, _, Some(c)) => &lighting.circle_lights[c],
            _ => &lighting.all_lights,
        }
    }

    /// The linear colour of rows `r0..r1` of a run on a horizontal surface
    /// of `material`, from their plan points and irradiance in `rows`.
    #[inline(always)]
    fn reflect_plane(
        &self,
        material: usize,
        rows: &RowBuffers,
        r0: usize,
        r1: usize,
        linear: &mut [[f64; 3]],
    ) {
        let appearance = &self.appearances[material];
        for (i, lin) in linear[r0..r1].iter_mut().enumerate() {
            let r = r0 + i;
            let reflectance = appearance.reflectance(rows.a[r], rows.b[r]);
            let e = rows.irradiance(i);
            *lin = [
                reflectance[0] * e[0],
                reflectance[1] * e[1],
                reflectance[2] * e[2],
            ];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_meeting_a_hit_are_those_a_row_by_row_test_finds() {
        // The rows whose rays meet a surface at distance `d` spanning
        // `z_min..=z_max` before the floor or ceiling, found by bisection,
        // against each row tested alone, over random surfaces, camera
        // heights and ceilings (some below the camera), and bands with a
        // level row.
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for (top, bottom, height) in [(20.0, -40.0, 40), (10.0, -10.0, 5), (5.0, -80.0, 64)] {
            let config = CameraConfig {
                elevation_top_deg: top,
                elevation_bottom_deg: bottom,
                height,
                ..CameraConfig::default()
            };
            let tables = CameraTables::new(&config);
            assert!(tables.slopes_fall());
            // The band of 5 has a level row, whose ray meets no floor or
            // ceiling.
            assert!(height != 5 || tables.slopes[2] == 0.0);
            let slopes = &tables.slopes;
            let horizon = tables.horizon;
            for _ in 0..2_000 {
                let cam_h: f64 = rng.random_range(0.1..2.0);
                let ceiling: f64 = rng.random_range(0.0..3.5);
                let planes = floor_and_ceiling(slopes, cam_h, ceiling);
                let z_min: f64 = rng.random_range(-0.5..2.0);
                let hit = Hit {
                    distance: rng.random_range(0.0..12.0),
                    point: [0.0; 2],
                    normal: [1.0, 0.0],
                    z_min,
                    z_max: z_min + rng.random_range(0.0..2.5),
                    material: 0,
                    u: 0.0,
                    owner: crate::geometry::Owner::Furniture(0),
                    primitive: 0,
                    exiting: false,
                };
                let (lo, hi) = rows_meeting(&hit, cam_h, slopes, &planes, horizon);
                for (r, (&t, &(d_plane, _))) in slopes.iter().zip(&planes).enumerate() {
                    let z = cam_h + hit.distance * t;
                    let meets = hit.distance < d_plane && z >= hit.z_min && z <= hit.z_max;
                    assert_eq!(meets, (lo..hi).contains(&r), "row {r} of {height}: {hit:?}");
                }
            }
        }
    }

    #[test]
    fn normal_quantile_matches_tabulated_values() {
        // Standard normal table values: Φ(1.959964) = 0.975,
        // Φ(-3.090232) = 0.001, Φ(1) = 0.8413447, Φ(0) = 0.5.
        for (p, z) in [
            (0.975, 1.959_964),
            (0.001, -3.090_232),
            (0.841_344_7, 1.0),
            (0.5, 0.0),
            (1.0 - 0.001, 3.090_232),
        ] {
            let q = normal_quantile(p);
            assert!((q - z).abs() < 2e-6, "Φ⁻¹({p}) = {q}, not {z}");
        }
    }

    #[test]
    fn gaussian_table_is_symmetric_with_unit_variance() {
        let t = gaussian_table();
        assert!(t.windows(2).all(|w| w[0] < w[1]));
        for i in 0..NOISE_LEVELS {
            assert_eq!(t[i], -t[NOISE_LEVELS - 1 - i]);
        }
        let var = t.iter().map(|&z| f64::from(z).powi(2)).sum::<f64>() / NOISE_LEVELS as f64;
        // Exactly 1 up to the f32 rounding of the levels (relative 6e-8 each).
        assert!((var - 1.0).abs() < 1e-6, "{var}");
        // The top level is Φ⁻¹(1 - 0.5 / 4096) = Φ⁻¹(0.99987793) ≈ 3.668, a
        // little larger after rescaling (the unscaled variance is below 1).
        let top = f64::from(t[NOISE_LEVELS - 1]);
        assert!(top > 3.668 && top < 3.68, "{top}");
    }

    #[test]
    fn pixel_noise_has_the_configured_sigma_and_rows_add_up() {
        // With the default sigma 0.01, 100,000 pixels give 100,000 draws
        // per channel. The sample mean's standard error is
        // sigma / sqrt(1e5) = 3.2e-5: allow 2e-4 (over 6 standard errors).
        // The sample variance's relative standard error is sqrt(2 / 1e5) =
        // 0.45 %, so the standard deviation's is 0.22 % of sigma: allow 2 %.
        let sigma = CameraConfig::default().noise_sigma;
        assert_eq!(sigma, 0.01);
        let table = gaussian_table();
        let n = 100_000u64;
        let draws: Vec<[f64; 3]> = (0..n)
            .map(|i| pixel_noise(table, 42, i).map(|d| sigma * d))
            .collect();
        for ch in 0..3 {
            let mean = draws.iter().map(|d| d[ch]).sum::<f64>() / n as f64;
            let var = draws.iter().map(|d| (d[ch] - mean).powi(2)).sum::<f64>() / n as f64;
            assert!(mean.abs() < 2e-4, "channel {ch}: mean {mean}");
            let sd = var.sqrt();
            assert!((sd - sigma).abs() < 0.02 * sigma, "channel {ch}: sd {sd}");
            // Beyond the old Irwin-Hall bound of 3.46 sigma: about
            // 2 x 0.00027 of draws, i.e. some tens of the 1e5.
            let far = draws.iter().filter(|d| d[ch].abs() > 3.47 * sigma).count();
            assert!(far > 10, "channel {ch}: {far} draws beyond 3.47 sigma");
        }
        // Channels of a pixel are uncorrelated: the correlation's standard
        // error is 1 / sqrt(1e5) = 0.0032; allow 0.02.
        for (a, b) in [(0, 1), (1, 2), (0, 2)] {
            let corr = draws.iter().map(|d| d[a] * d[b]).sum::<f64>() / n as f64 / (sigma * sigma);
            assert!(corr.abs() < 0.02, "channels {a}, {b}: correlation {corr}");
        }
        // The incremental products are the direct ones.
        let (w, c, r) = (360u64, 17u64, 23u64);
        let step = w.wrapping_mul(NOISE_STRIDE);
        let product = c
            .wrapping_mul(NOISE_STRIDE)
            .wrapping_add(step.wrapping_mul(r));
        assert_eq!(
            noise_of_product(table, 9, product),
            pixel_noise(table, 9, r * w + c)
        );
    }
}
