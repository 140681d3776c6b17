//! The sonar ring of Duckett & Nehmzow's Nomad 200.

use super::echoes::{self, EchoModel, Target, TargetKind};
use super::{Acoustics, gaussian, uniform};
use crate::geometry::{Plan, View, cross, dot, sub};
use observations::{Pose2, SonarReading, SonarScan};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// The sonar, imitating Duckett & Nehmzow's Nomad 200 (AAAI 2000, section
/// "Experiments"): 16 Polaroid transducers on a compass-stabilised turret;
/// at each stop the turret turns to give 144 readings, nine sets of 16,
/// 2.5 degrees apart.
///
/// Three models of how surfaces echo, by the switches below: the default
/// hears mirrored echoes near normal incidence, rough surfaces' diffuse
/// echoes, corners and edges, against a detection threshold
/// (`sensors::echoes`); [`SonarConfig::purely_specular`] only the mirrored
/// echoes (every surface a mirror beyond its critical angle, as in earlier
/// versions); [`SonarConfig::ideal`] every surface at any incidence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SonarConfig {
    /// Transducers round the turret, evenly spaced (default 16).
    #[schemars(range(min = 1, max = 64))]
    pub transducers: usize,
    /// Turret positions per stop (default 9).
    #[schemars(range(min = 1, max = 64))]
    pub sets: usize,
    /// Turret step between sets, in degrees (default 2.5).
    #[schemars(range(min = 0.0, max = 360.0))]
    pub set_step_deg: f64,
    /// Full width of a transducer's beam cone, in degrees (default 25).
    #[schemars(range(min = 0.0, max = 179.0))]
    pub beam_width_deg: f64,
    /// Rays traced across the cone, evenly from edge to edge (default 5; 1
    /// traces the axis only).
    #[schemars(range(min = 1, max = 256))]
    pub rays_per_beam: usize,
    /// Height of the transducers above the floor, in metres (default 0.7).
    #[schemars(range(min = 0.0, max = 3.0))]
    pub mount_height: f64,
    /// Nearest echo the transducer can hear, in metres (default 0.15); a
    /// nearer echo reads as this range.
    #[schemars(range(min = 0.0, max = 10.0))]
    pub min_range: f64,
    /// Farthest echo, in metres (default 6.5); beyond it, no echo.
    #[schemars(range(min = 0.1, max = 50.0))]
    pub max_range: f64,
    /// Whether specular reflection is simulated (default true): a ray striking
    /// a specular surface beyond its critical angle bounces instead of echoing.
    pub specular: bool,
    /// Most bounces traced for one ray (default 3).
    #[schemars(range(min = 0, max = 16))]
    pub max_bounces: usize,
    /// Probability that a reading is another transducer's echo (cross-talk)
    /// (default 0.05; 0 switches it off).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub crosstalk_probability: f64,
    /// Standard deviation of Gaussian range noise, in metres (default 0.02; 0
    /// switches it off).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub range_noise_sigma: f64,
    /// Radius round the transducer within which a ray that bounced back
    /// towards it is heard, in metres (default 0.1; 0 hears only echoes that
    /// return along their outgoing path).
    #[schemars(range(min = 0.0, max = 5.0))]
    pub receive_radius: f64,
    /// Whether rough surfaces echo diffusely (default true): a surface with
    /// relief (`worlds::Surface`) scatters part of the sound back at any
    /// incidence and mirrors less of it (`sensors::echoes`, "Rough
    /// surfaces"). Off, every surface is a mirror.
    pub diffuse: bool,
    /// Whether concave right-angle corners echo as retro-reflectors, from
    /// their apex (default true; `sensors::echoes`, "Corners").
    pub corners: bool,
    /// Whether convex corners echo as diffracting edges (default true;
    /// `sensors::echoes`, "Edges").
    pub edges: bool,
    /// Frequency of the pulse, in hertz (default 49,400: the Polaroid
    /// 600-series transducer of the Nomad 200; 20 kHz to 250 kHz, the
    /// span of airborne ultrasonic rangers).
    #[schemars(range(min = 20_000.0, max = 250_000.0))]
    pub frequency: f64,
    /// Speed of sound, in metres per second (default 343.2: dry air at 20
    /// degrees C; 300 to 400 m/s, air from -50 to +120 degrees C).
    #[schemars(range(min = 300.0, max = 400.0))]
    pub speed_of_sound: f64,
    /// Air absorption one way, in decibels per metre (default 1.64: ISO
    /// 9613-1 at 49.4 kHz, 20 degrees C, 50 % relative humidity; 0 to 20,
    /// beyond the absorption of 250 kHz in humid air).
    #[schemars(range(min = 0.0, max = 20.0))]
    pub absorption_db_per_m: f64,
    /// Range out to which the echo of a smooth wall square on is heard, in
    /// metres (default 10.7: the rated maximum range of the Polaroid 6500
    /// ranging module); sets the detection threshold (`sensors::echoes`,
    /// "Detection"). Readings beyond `max_range` are dropped all the same.
    /// 0.1 m to 100 m.
    #[schemars(range(min = 0.1, max = 100.0))]
    pub detection_range: f64,
}

impl Default for SonarConfig {
    fn default() -> Self {
        Self {
            transducers: 16,
            sets: 9,
            set_step_deg: 2.5,
            beam_width_deg: 25.0,
            rays_per_beam: 5,
            mount_height: 0.7,
            min_range: 0.15,
            max_range: 6.5,
            specular: true,
            max_bounces: 3,
            crosstalk_probability: 0.05,
            range_noise_sigma: 0.02,
            receive_radius: 0.1,
            diffuse: true,
            corners: true,
            edges: true,
            frequency: 49_400.0,
            speed_of_sound: 343.2,
            absorption_db_per_m: 1.64,
            detection_range: 10.7,
        }
    }
}

impl SonarConfig {
    /// The purely specular model of earlier versions: every surface a
    /// mirror, no corner or edge echoes (this configuration with `diffuse`,
    /// `corners` and `edges` off).
    pub fn purely_specular(self) -> Self {
        Self {
            diffuse: false,
            corners: false,
            edges: false,
            ..self
        }
    }

    /// The ideal sonar: every surface echoes at any incidence, and nothing
    /// else (the purely specular model with `specular` off too).
    pub fn ideal(self) -> Self {
        Self {
            specular: false,
            ..self.purely_specular()
        }
    }
}

/// One scan at `pose`: every transducer of every turret set, each reading
/// the first echo within its cone, then the faults.
///
/// Reading `k` of set `s` and transducer `t` has the nominal world bearing
/// `t * 360 / transducers + s * set_step_deg` (transducer 0 of set 0 points
/// along the world x axis; readings are returned in increasing bearing, in
/// 0..2 pi). The turret is aligned by the compass, so it really points
/// `compass_error` radians clockwise of nominal.
///
/// A reading is made in order:
/// 1. the ideal echo: the nearest heard echo of `rays_per_beam` rays spread
///    evenly across the cone (edge to edge; one ray: the axis), each traced by
///    [`trace`], and of the corners and edges in the cone
///    ([`super::echoes`]), ranges measured from the turret's axis (the
///    robot's centre);
/// 2. cross-talk: with probability `crosstalk_probability` the reading is
///    instead the ideal echo of a neighbouring transducer (either side, equally
///    likely) of the same set;
/// 3. noise: plus a Gaussian of `range_noise_sigma` metres;
/// 4. range limits: nearer than `min_range` reads `min_range`; beyond
///    `max_range`, no echo.
///
/// The random draws (a uniform for cross-talk, a uniform for the neighbour,
/// a Gaussian for noise) are made for every reading whatever the
/// probabilities, so a fault set to zero leaves the others' draws unchanged
/// and the reading exactly ideal.
#[inline(always)]
pub(crate) fn scan(
    config: &SonarConfig,
    rays: &SonarRays,
    view: &View<'_>,
    acoustics: &[Acoustics],
    pose: Pose2,
    compass_error: f64,
    rng: &mut impl Rng,
) -> SonarScan {
    let n_t = config.transducers;
    let n_s = config.sets;
    let n_r = config.rays_per_beam;
    let origin = [pose.x, pose.y];
    let tan_half = (config.beam_width_deg.to_radians() / 2.0).tan();
    let model = &rays.model;
    // The turret turned `compass_error` clockwise: each nominal direction
    // rotated by it (the same as the cosine and sine of the difference of
    // the angles, to an ulp or so; exactly them for no error).
    let turn = compass_error.sin_cos();
    let turned = |d: [f64; 2]| clockwise(d, turn);
    let paths: Vec<RayPath> = rays
        .directions
        .iter()
        .map(|&d| trace(config, model, view, acoustics, origin, turned(d), tan_half))
        .collect();
    let targets = visible_targets(config, rays, view, origin, tan_half);
    let ray_of = &rays.ray_of;
    let cos_half = (config.beam_width_deg.to_radians() / 2.0).cos();
    let mut ideal = Vec::with_capacity(n_t * n_s);
    for t in 0..n_t {
        for s in 0..n_s {
            let axis = turned(rays.axes[t * n_s + s]);
            let first = (t * n_s + s) * n_r;
            let mut nearest = (first..first + n_r)
                .filter_map(|k| {
                    let pattern = rays.offset_pattern_db[k - first];
                    paths[ray_of[k] as usize].echo(axis, cos_half, model, pattern)
                })
                .min_by(|a, b| a.total_cmp(b));
            for target in &targets {
                let cos_psi = dot(target.dir, axis);
                if cos_psi < cos_half || nearest.is_some_and(|r| r <= target.range) {
                    continue;
                }
                let sin_psi = (1.0 - cos_psi * cos_psi).max(0.0).sqrt();
                if model.heard(target.level + model.pattern_db(sin_psi), target.range) {
                    nearest = Some(target.range);
                }
            }
            ideal.push(nearest);
        }
    }
    let readings: Vec<SonarReading> = (0..n_t * n_s)
        .map(|k| {
            let (t, s) = (k / n_s, k % n_s);
            let u_cross = uniform(rng);
            let u_pick = uniform(rng);
            let g = gaussian(rng);
            let mut range = ideal[k];
            if u_cross < config.crosstalk_probability && n_t > 1 {
                let other = if u_pick < 0.5 {
                    (t + n_t - 1) % n_t
                } else {
                    (t + 1) % n_t
                };
                range = ideal[other * n_s + s];
            }
            let range = range.and_then(|r| {
                let r = if config.range_noise_sigma > 0.0 {
                    r + config.range_noise_sigma * g
                } else {
                    r
                };
                if r > config.max_range {
                    None
                } else {
                    Some(r.max(config.min_range))
                }
            });
            SonarReading {
                bearing: rays.nominal[k],
                range,
            }
        })
        .collect();
    SonarScan {
        readings: rays.order.iter().map(|&k| readings[k as usize]).collect(),
        max_range: config.max_range,
    }
}

/// The unit vector `d` turned clockwise by the angle whose sine and cosine
/// are `(sin, cos)`.
fn clockwise([c, s]: [f64; 2], (sin, cos): (f64, f64)) -> [f64; 2] {
    [c * cos + s * sin, s * cos - c * sin]
}

/// What [`scan`] needs of its configuration's geometry, worked out once: the
/// distinct ray directions and which ray each beam's rays are, and each
/// reading's nominal bearing and place in the scan.
#[derive(Clone, Debug)]
pub(crate) struct SonarRays {
    /// Degrees between transducers, and between turret sets.
    steps_deg: (f64, f64),
    /// The distinct nominal ray angles, in degrees (each traced once a scan).
    angles_deg: Vec<f64>,
    /// The unit vector of each of `angles_deg`.
    directions: Vec<[f64; 2]>,
    /// The unit vector of the nominal axis of reading `t * sets + s`.
    axes: Vec<[f64; 2]>,
    /// For ray `j` of transducer `t` in set `s`, at `(t * sets + s) * rays +
    /// j`: its index in `angles_deg`.
    ray_of: Vec<u32>,
    /// The nominal bearing of reading `t * sets + s`, radians in 0..2 pi.
    nominal: Vec<f64>,
    /// The readings in increasing nominal bearing (a stable order).
    order: Vec<u32>,
    /// The two-way beam pattern at each ray's offset from its beam's axis,
    /// in dB, for ray `j` of a beam at `j`.
    offset_pattern_db: Vec<f64>,
    /// How loud echoes are and which are heard.
    model: EchoModel,
    /// The plan's corners and edges.
    targets: Vec<Target>,
}

/// A corner or edge in line of sight at a scan: where it is and how loud.
#[derive(Clone, Copy, Debug)]
struct Visible {
    /// Unit vector from the transducer towards it.
    dir: [f64; 2],
    /// Its range, in metres.
    range: f64,
    /// Its level on the beam's axis, in dB.
    level: f64,
}

/// The corners and edges of `rays.targets` that can echo to a transducer at
/// `origin` in `view`: present with the doors as they are, switched on,
/// within `max_range`, facing the transducer, loud enough on a beam's axis,
/// within the vertical cone at their range (half-angle whose tangent is
/// `tan_half`), and in line of sight (no face in the way, the target's own
/// within 0.1 mm of it aside).
fn visible_targets(
    config: &SonarConfig,
    rays: &SonarRays,
    view: &View<'_>,
    origin: [f64; 2],
    tan_half: f64,
) -> Vec<Visible> {
    let mut out = Vec::new();
    if !(config.corners || config.edges) {
        return out;
    }
    let height = config.mount_height;
    for target in &rays.targets {
        let on = match target.kind {
            TargetKind::Corner { .. } => config.corners,
            TargetKind::Edge { .. } => config.edges,
        };
        if !on || !target.present(view.doors_open()) {
            continue;
        }
        let w = sub(origin, target.point);
        let range = w[0].hypot(w[1]);
        if !(range > 1e-6 && range <= config.max_range) {
            continue;
        }
        let v = [w[0] / range, w[1] / range];
        if !target.faces(v) {
            continue;
        }
        let spread = range * tan_half;
        if !(target.z.0 <= height + spread && target.z.1 >= height - spread) {
            continue;
        }
        let level = match target.kind {
            TargetKind::Corner { lengths: [a, b] } => {
                let (cos_beta, sin_beta) =
                    (dot(v, target.start).max(0.0), dot(v, target.end).max(0.0));
                let aperture = 2.0 * (a * sin_beta).min(b * cos_beta);
                rays.model.corner_level(aperture, range)
            }
            TargetKind::Edge { level_at_1m } => level_at_1m - 10.0 * range.log10(),
        };
        if !rays.model.heard(level, range) {
            continue;
        }
        let dir = [-v[0], -v[1]];
        let blocked = view
            .cast_first(origin, dir, range - 1e-4, |h| {
                let spread = h.distance * tan_half;
                h.z_min <= height + spread && h.z_max >= height - spread
            })
            .is_some();
        if !blocked {
            out.push(Visible { dir, range, level });
        }
    }
    out
}

impl SonarRays {
    /// The rays of `config`, and the corners and edges of `plan` (with
    /// `doors` doors).
    ///
    /// Nominal angles are in degrees: with the default geometry (22.5, 2.5
    /// and 6.25 degree steps) every sum is exact, so rays of different beams
    /// that point the same way have the same bits, and each such ray is
    /// traced once (about 290 distinct rays of 720 by default).
    pub(crate) fn new(config: &SonarConfig, plan: &Plan, doors: usize) -> Self {
        let (n_t, n_s, n_r) = (config.transducers, config.sets, config.rays_per_beam);
        let model = EchoModel::new(config);
        let offset_deg = |j: usize| {
            if n_r == 1 {
                0.0
            } else {
                (j as f64 / (n_r - 1) as f64 - 0.5) * config.beam_width_deg
            }
        };
        let targets = if config.corners || config.edges {
            echoes::targets(plan, doors, &model)
        } else {
            Vec::new()
        };
        let mut rays = Self {
            steps_deg: (360.0 / n_t as f64, config.set_step_deg),
            angles_deg: Vec::new(),
            directions: Vec::new(),
            axes: Vec::with_capacity(n_t * n_s),
            ray_of: vec![0; n_t * n_s * n_r],
            nominal: Vec::with_capacity(n_t * n_s),
            order: Vec::new(),
            offset_pattern_db: (0..n_r)
                .map(|j| model.pattern_db(offset_deg(j).to_radians().sin()))
                .collect(),
            model,
            targets,
        };
        let mut keys: Vec<(u64, usize)> = Vec::with_capacity(n_t * n_s * n_r);
        for t in 0..n_t {
            for s in 0..n_s {
                for j in 0..n_r {
                    let a = rays.axis_deg(t, s) + offset_deg(j);
                    keys.push(((a + 0.0).to_bits(), keys.len()));
                }
            }
        }
        keys.sort_unstable();
        let mut last = None;
        for &(bits, k) in &keys {
            if last != Some(bits) {
                rays.angles_deg.push(f64::from_bits(bits));
                last = Some(bits);
            }
            rays.ray_of[k] = (rays.angles_deg.len() - 1) as u32;
        }
        let unit = |radians: f64| {
            let (s, c) = radians.sin_cos();
            [c, s]
        };
        rays.directions = rays
            .angles_deg
            .iter()
            .map(|a| unit(a.to_radians()))
            .collect();
        for t in 0..n_t {
            for s in 0..n_s {
                let bearing = rays.axis_deg(t, s).to_radians();
                rays.axes.push(unit(bearing));
                rays.nominal.push(bearing.rem_euclid(std::f64::consts::TAU));
            }
        }
        let mut order: Vec<u32> = (0..(n_t * n_s) as u32).collect();
        order.sort_by(|&a, &b| rays.nominal[a as usize].total_cmp(&rays.nominal[b as usize]));
        rays.order = order;
        rays
    }

    /// The nominal axis of transducer `t` in set `s`, in degrees.
    fn axis_deg(&self, t: usize, s: usize) -> f64 {
        t as f64 * self.steps_deg.0 + s as f64 * self.steps_deg.1
    }
}

/// The path of one sonar ray, whatever beam it belongs to: the points where
/// it passes the transducer after a bounce (each heard only by a beam whose
/// axis it arrives within half the beam width of), then its echo, and the
/// diffuse echoes of the rough surfaces it bounced off.
#[derive(Clone, Debug)]
pub(crate) struct RayPath {
    /// Direction of travel when passing the transducer, the range heard
    /// then, and the loss of the rough bounces before, in dB (0 or less).
    passes: Vec<([f64; 2], Option<f64>, f64)>,
    /// The range if no pass is heard.
    echo: Option<f64>,
    /// The loss of the rough bounces before the echo, in dB (0 or less).
    echo_loss: f64,
    /// Range and level (in dB, before the beam pattern) of the diffuse echo
    /// of each rough surface the ray bounced off.
    diffuse: Vec<(f64, f64)>,
}

impl RayPath {
    /// The range this ray gives a beam whose axis is the unit vector `axis`,
    /// when the ray is `pattern_db` off that beam's axis in the two-way
    /// pattern: the nearest heard of
    /// - that of the first pass arriving within the cone (`-d . axis >=
    ///   cos_half`), else the echo, heard if no rough bounce weakened it
    ///   or if `model` hears what is left;
    /// - the diffuse echoes `model` hears at their level plus `pattern_db`.
    pub(crate) fn echo(
        &self,
        axis: [f64; 2],
        cos_half: f64,
        model: &EchoModel,
        pattern_db: f64,
    ) -> Option<f64> {
        let mut chosen = (self.echo, self.echo_loss);
        for &(d, range, loss) in &self.passes {
            let arriving = -(d[0] * axis[0] + d[1] * axis[1]);
            if arriving >= cos_half {
                chosen = (range, loss);
                break;
            }
        }
        let (range, loss) = chosen;
        let mut nearest = range.filter(|&r| loss == 0.0 || model.heard(loss, r));
        for &(r, level) in &self.diffuse {
            if nearest.is_none_or(|n| r < n) && model.heard(level + pattern_db, r) {
                nearest = Some(r);
            }
        }
        nearest
    }
}

/// The path of one sonar ray from `origin` along unit `dir` (`tan_half`:
/// the tangent of half the beam width); its
/// [`RayPath::echo`] for a transducer's axis is the echo range that
/// transducer hears from it, in metres, or `None`.
///
/// The ray meets the first surface that its vertical cone (half the beam
/// width either side of the transducer's height, widening with the path
/// travelled) overlaps. If the surface is specular (`worlds::Acoustic`) and
/// the angle of incidence from its normal exceeds its critical angle (and
/// `specular` is on), the ray reflects (angle of reflection = angle of
/// incidence) and is traced on, up to `max_bounces` times; otherwise the
/// surface echoes and the sound returns along its outgoing path, so the range
/// is the one-way path length. A reflected ray that passes within
/// `receive_radius` of the transducer, arriving within half the beam width of
/// its axis, is heard there: the range is half the whole path. A range is
/// reported only up to `max_range`; a ray that bounces more than
/// `max_bounces` times or meets nothing gives no echo.
///
/// With `diffuse` on, a surface with relief that the ray bounces off also
/// echoes diffusely, back along the ray's path (range: the path length so
/// far), at [`EchoModel::diffuse_level`] less the losses of the bounces
/// before; and what it mirrors on loses [`EchoModel::coherent_loss`].
pub(crate) fn trace(
    config: &SonarConfig,
    model: &EchoModel,
    view: &View<'_>,
    acoustics: &[Acoustics],
    origin: [f64; 2],
    dir: [f64; 2],
    tan_half: f64,
) -> RayPath {
    let height = config.mount_height;
    let mut pos = origin;
    let mut d = dir;
    let mut travelled = 0.0;
    let mut loss = 0.0;
    let mut passes = Vec::new();
    let mut diffuse = Vec::new();
    let echo = 'trace: {
        for bounce in 0..=config.max_bounces {
            let remaining = 2.0 * config.max_range - travelled;
            if remaining <= 0.0 {
                break 'trace None;
            }
            let hit = view.cast_first(pos, d, remaining, |h| {
                let spread = (travelled + h.distance) * tan_half;
                h.z_min <= height + spread && h.z_max >= height - spread
            });
            if bounce > 0 && config.receive_radius > 0.0 {
                let w = sub(origin, pos);
                let along = dot(w, d);
                if along > 0.0
                    && hit.is_none_or(|h| along < h.distance)
                    && cross(d, w).abs() <= config.receive_radius
                {
                    let range = (travelled + along) / 2.0;
                    passes.push((d, (range <= config.max_range).then_some(range), loss));
                }
            }
            let Some(h) = hit else {
                break 'trace None;
            };
            let total = travelled + h.distance;
            let cos_incidence = -dot(d, h.normal);
            let surface = acoustics.get(h.material).copied().unwrap_or(Acoustics {
                specular: false,
                cos_critical: 0.0,
                relief: 0.0,
            });
            if config.specular && surface.specular && cos_incidence < surface.cos_critical {
                if config.diffuse && surface.relief > 0.0 {
                    if total <= config.max_range {
                        let level = model.diffuse_level(surface.relief, cos_incidence) + loss;
                        diffuse.push((total, level));
                    }
                    loss += model.coherent_loss(surface.relief, cos_incidence);
                }
                let k = 2.0 * dot(d, h.normal);
                d = [d[0] - k * h.normal[0], d[1] - k * h.normal[1]];
                pos = h.point;
                travelled = total;
                continue;
            }
            break 'trace (total <= config.max_range).then_some(total);
        }
        None
    };
    RayPath {
        passes,
        echo,
        echo_loss: loss,
        diffuse,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_point_along_their_angles_and_turn_clockwise() {
        let config = SonarConfig::default();
        let world = worlds::builtin::get("duckett-a").unwrap();
        let plan = Plan::new(&world.valid_plan().unwrap());
        let rays = SonarRays::new(&config, &plan, world.doors.len());
        // Transducer 4 of set 0 points at 4 * 22.5 = 90 degrees: (0, 1) to
        // an ulp; set 2 of transducer 0 at 2 * 2.5 = 5 degrees.
        let axis = rays.axes[4 * config.sets];
        assert!(axis[0].abs() < 1e-16 && axis[1] == 1.0, "{axis:?}");
        let axis = rays.axes[2];
        let (s5, c5) = (0.087_155_742_747_658_17, 0.996_194_698_091_745_5);
        assert!((axis[0] - c5).abs() < 1e-16 && (axis[1] - s5).abs() < 1e-16);
        for (&deg, d) in rays.angles_deg.iter().zip(&rays.directions) {
            let a = deg.to_radians();
            assert_eq!(*d, [a.cos(), a.sin()], "at {deg} degrees");
        }
        // Turning (1, 0) clockwise by 90 degrees gives (0, -1); by 30, (cos
        // 30, -sin 30); by nothing, the same bits.
        let turned = clockwise([1.0, 0.0], (1.0, 0.0));
        assert_eq!(turned, [0.0, -1.0]);
        let t = clockwise([1.0, 0.0], (0.5, 0.75f64.sqrt()));
        assert!((t[0] - 0.866_025_403_784_438_6).abs() < 1e-16 && t[1] == -0.5);
        for d in &rays.directions {
            assert_eq!(clockwise(*d, (0.0, 1.0)), *d);
        }
        // Against the angles' difference, to a few ulps.
        let e = 0.0123_f64;
        for (&deg, d) in rays.angles_deg.iter().zip(&rays.directions) {
            let a = deg.to_radians() - e;
            let t = clockwise(*d, e.sin_cos());
            assert!((t[0] - a.cos()).abs() < 1e-15 && (t[1] - a.sin()).abs() < 1e-15);
        }
    }
}
