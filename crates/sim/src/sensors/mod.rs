//! Every sensor of the simulated robot and its faults.
//!
//! | sensor | imitates | module |
//! |---|---|---|
//! | panoramic camera (ring + donut) | Ulrich & Nourbakhsh's omnicam | [`camera`] |
//! | sonar, 144 readings per stop | Duckett & Nehmzow's Nomad 200 | [`sonar`] |
//! | planar laser | Werner, Sitte & Maire's data set | [`laser`] |
//! | odometry with drift | the Nomad 200's synchro drive | [`odometry`] |
//! | flux-gate compass | Duckett & Nehmzow's turret stabiliser | [`compass`] |
//!
//! Every fault is a parameter of the sensor's `*Config`; set to zero (or
//! `false`) it is off and the reading is the ideal one exactly.
//!
//! Use:
//! - `SensorSuite::of_world(&world, &config)` (or `new` with a drive's
//!   validated plan) once per run (builds the plan index,
//!   room raster and light lists: a few ms), then `capture(&state, true_pose,
//!   frame_seed)` per frame; `&self` only, Send + Sync, parallel-safe.
//! - `Captured.compass` is the noisy compass heading (rad, CCW from world x);
//!   the sonar turret is turned by the same compass error.
//! - `OdometryModel::new(&config.odometry, start, seed)`, `.step(from, to)`
//!   per motion, `.pose()` for the current odometry pose.
//! - Sonar bearings are world-frame (compass-aligned turret), in 0..2π rad,
//!   increasing; ranges (m) from the robot's centre.
//! - `CameraConfig::donut` defaults to `Some(256)`; `None` skips it.
//! - `SensorSuite::plan()` exposes the plan index (`geometry::Plan`), whose
//!   `view(&state).cast_first(..)` a controller may use for range readings;
//!   `Plan::view_with_doors` and `View::doors_open` for a given door state.
//! - [`background::BackgroundSensing`] is what `simulate` senses stops with
//!   while it drives.
//! - The sonar's acoustics are `SonarConfig::{diffuse, corners, edges,
//!   frequency, speed_of_sound, absorption_db_per_m, detection_range}`;
//!   `SonarConfig::purely_specular` and `::ideal` give the earlier models;
//!   the echo model is in `echoes`.
//! - The camera's automatic controls: `SensorSuite::sense` (the frame with
//!   its ring undeveloped when the controls are on) and
//!   `SensorSuite::develop` (in frame order, with the run's
//!   [`CameraControls`]); `capture` alone develops with settled controls.
//!   `WorldState::people_present` (people away by their schedule).

pub mod background;
pub mod camera;
pub mod compass;
pub(crate) mod echoes;
pub mod laser;
pub mod odometry;
pub mod shading;
pub mod sonar;

pub use camera::{
    AutoExposure, AutoWhiteBalance, CameraConfig, CameraControls, Donut, DonutConfig, RawRing,
};
pub use compass::CompassConfig;
pub use laser::LaserConfig;
pub use odometry::{OdometryConfig, OdometryModel};
pub use sonar::SonarConfig;

use crate::geometry::{Plan, RoomIndex};
use crate::{SimError, WorldState};
use observations::{LaserScan, Pose2, Ring, SonarScan};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use shading::{Appearance, Lighting, SrgbEncoder};

/// Which sensors the robot carries and how each behaves. `Default` is the
/// papers' robots: the omnicam, Duckett & Nehmzow's sonar, a laser, odometry
/// and compass. `None` switches a sensor off.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// The panoramic camera (default on).
    pub camera: Option<CameraConfig>,
    /// The sonar ring (default on).
    pub sonar: Option<SonarConfig>,
    /// The planar laser (default on).
    pub laser: Option<LaserConfig>,
    /// Odometry.
    pub odometry: OdometryConfig,
    /// The compass.
    pub compass: CompassConfig,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            camera: Some(CameraConfig::default()),
            sonar: Some(SonarConfig::default()),
            laser: Some(LaserConfig::default()),
            odometry: OdometryConfig::default(),
            compass: CompassConfig::default(),
        }
    }
}

/// Everything sensed at one pose: the output of [`SensorSuite::capture`].
#[derive(Clone, Debug, PartialEq)]
pub struct Captured {
    /// The unwarped panoramic ring, when the camera is on.
    pub ring: Option<Ring>,
    /// The catadioptric donut image, when the camera and its donut are on.
    pub donut: Option<Donut>,
    /// The sonar scan, when the sonar is on.
    pub sonar: Option<SonarScan>,
    /// The laser scan, when the laser is on.
    pub laser: Option<LaserScan>,
    /// The compass heading, in radians counter-clockwise from the world x axis, with noise.
    pub compass: f64,
}

/// The robot's sensors, built for one world: holds the plan index and the
/// precomputed tables, and senses any [`WorldState`] at any pose.
///
/// Every call to [`SensorSuite::capture`] is independent: it reads `&self`
/// only and draws all its noise from the frame's seed, split into one stream
/// per sensor (camera, sonar, laser, compass) in that order whatever is
/// switched on, so switching one sensor off does not change another's noise.
#[derive(Clone, Debug)]
pub struct SensorSuite {
    config: SensorConfig,
    plan: Plan,
    rooms: RoomIndex,
    /// Floor and ceiling material index and ceiling height of each room.
    room_surfaces: Vec<(usize, usize, f64)>,
    appearances: Vec<Appearance>,
    acoustics: Vec<Acoustics>,
    lighting: Lighting,
    encoder: SrgbEncoder,
    camera: Option<camera::CameraTables>,
    sonar_rays: Option<sonar::SonarRays>,
    /// Longest horizontal distance a camera ray needs, in metres.
    reach: f64,
}

/// How a surface reflects sound, ready for the sonar model.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Acoustics {
    /// Whether it reflects specularly.
    pub specular: bool,
    /// Cosine of the critical angle of incidence.
    pub cos_critical: f64,
    /// Root-mean-square height of the surface's relief, in metres.
    pub relief: f64,
}

impl SensorSuite {
    /// The sensors `config` describes, in the world `valid` is the plan of
    /// (its geometry, materials, rooms and lights were checked by
    /// validation, so nothing of the world is checked again here). Fails
    /// only on a configuration value out of range.
    pub fn new(valid: &worlds::ValidPlan<'_>, config: &SensorConfig) -> Result<Self, SimError> {
        validate(config)?;
        let world = valid.world();
        let plan = Plan::new(valid);
        let rooms = RoomIndex::new(world);
        let materials = valid.materials();
        let room_surfaces = (world.rooms.iter().enumerate())
            .map(|(r, room)| {
                (
                    materials.floors[r],
                    materials.ceilings[r],
                    room.ceiling_height,
                )
            })
            .collect();
        let mut appearances: Vec<Appearance> = world.materials.iter().map(Appearance::of).collect();
        let mut acoustics: Vec<Acoustics> = (world.materials.iter())
            .map(|m| Acoustics {
                specular: m.acoustic.specular,
                cos_critical: m.acoustic.critical_angle_deg.to_radians().cos(),
                relief: m.acoustic.relief(),
            })
            .collect();
        for p in &world.people {
            appearances.push(Appearance::plain(p.clothing));
            // Clothing scatters sound: people echo at any incidence.
            acoustics.push(Acoustics {
                specular: false,
                cos_critical: 0.0,
                relief: 0.0,
            });
        }
        // Every surface coordinate the camera can see lies in one box: plan
        // x and y (floors, caps), distance along a wall and height (walls).
        let (mut lo, mut hi) = (0.0f64, plan.max_height());
        for s in plan.segments() {
            let len = (s.b[0] - s.a[0]).hypot(s.b[1] - s.a[1]);
            for v in [s.a[0], s.a[1], s.b[0], s.b[1], s.u0, s.u0 + len] {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        for c in plan.circles() {
            for v in [
                c.centre[0] - c.radius,
                c.centre[1] - c.radius,
                c.centre[0] + c.radius,
                c.centre[1] + c.radius,
                std::f64::consts::TAU * c.radius,
            ] {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        for room in &world.rooms {
            for p in &room.polygon {
                lo = lo.min(p[0]).min(p[1]);
                hi = hi.max(p[0]).max(p[1]);
            }
        }
        for a in &mut appearances {
            a.tabulate_noise(lo - 1.0, hi + 1.0);
        }
        let lighting = Lighting::new(world, &plan.empty_view(), &plan, &rooms);
        let camera = config.camera.as_ref().map(camera::CameraTables::new);
        if let (Some(c), Some(tables)) = (&config.camera, &camera)
            && !tables.slopes_fall()
        {
            // Only a band of rows narrower than rounding could do this.
            return Err(SimError::InvalidConfig {
                field: "camera.height",
                value: c.height as f64,
                expected: "rows whose elevations differ (a wider band or fewer rows)",
            });
        }
        let sonar_rays = config
            .sonar
            .as_ref()
            .map(|c| sonar::SonarRays::new(c, &plan, world.doors.len()));
        let reach = plan.diameter() + 1.0;
        Ok(Self {
            config: config.clone(),
            plan,
            rooms,
            room_surfaces,
            appearances,
            acoustics,
            lighting,
            encoder: SrgbEncoder::new(),
            camera,
            sonar_rays,
            reach,
        })
    }

    /// The sensors `config` describes, in `world`, validated here
    /// ([`worlds::World::valid_plan`]): [`SensorSuite::new`] for a world
    /// not yet checked. Fails on a world that does not validate
    /// ([`SimError::InvalidWorld`], every problem named) or a configuration
    /// value out of range.
    pub fn of_world(world: &worlds::World, config: &SensorConfig) -> Result<Self, SimError> {
        let valid = world
            .valid_plan()
            .map_err(|errors| SimError::InvalidWorld(Box::new(errors)))?;
        Self::new(&valid, config)
    }

    /// The configuration the suite was built with.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// The ambient irradiance the camera gives each room's surfaces in
    /// `state`, linear, per channel (fraction of full white), indexed like
    /// `world.rooms`: the world's ambient light plus, with
    /// `ambient.indirect`, the room's interreflected light from its lamps
    /// at their levels and its windows (`shading::indirect`).
    pub fn room_ambient(&self, state: &WorldState) -> Vec<[f64; 3]> {
        let mut out = Vec::new();
        self.lighting.room_ambients(&state.light_levels, &mut out);
        if out.is_empty() {
            out = vec![self.lighting.ambient; self.room_surfaces.len()];
        }
        out
    }

    /// The plan index the sensors cast their rays through.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Everything sensed at `pose` (the true pose, metres and radians) in
    /// `state`. All noise comes from `frame_seed` only, so frames can be
    /// rendered in parallel in any order with identical bits.
    ///
    /// On x86-64 processors with AVX2 the same code runs compiled for them
    /// (wider vectors, inline rounding); every operation is an IEEE 754
    /// basic operation or the same library call either way (no fused
    /// multiply-adds), so the bits are the same on every processor. The
    /// workspace's one switch, `PLACEBENCH_PORTABLE`
    /// ([`observations::dispatch::vector_paths`]), forces the baseline code.
    ///
    /// With the camera's automatic controls on, the ring is developed with
    /// gains settled on this frame alone (a camera that has looked at the
    /// scene for long); a run develops its frames in order instead, each
    /// with the controls as the frames before left them ([`SensorSuite::sense`],
    /// [`SensorSuite::develop`]).
    pub fn capture(&self, state: &WorldState, pose: Pose2, frame_seed: u64) -> Captured {
        let (mut captured, raw) = self.sense(state, pose, frame_seed);
        if let (Some(raw), Some(mut controls)) = (raw, self.camera_controls()) {
            self.develop(&mut captured, &raw, &mut controls, state.time);
        }
        captured
    }

    /// [`SensorSuite::capture`] but, with the camera's automatic controls
    /// on, the ring left undeveloped: the frame comes without its ring and
    /// donut, and the ring in linear light beside it, for
    /// [`SensorSuite::develop`]. With the controls off, the frame is
    /// [`SensorSuite::capture`]'s and there is no raw ring.
    pub fn sense(
        &self,
        state: &WorldState,
        pose: Pose2,
        frame_seed: u64,
    ) -> (Captured, Option<camera::RawRing>) {
        #[cfg(target_arch = "x86_64")]
        if observations::dispatch::vector_paths().avx2 {
            // SAFETY: `vector_paths().avx2` is true only when the processor
            // reports AVX2.
            return unsafe { self.capture_avx2(state, pose, frame_seed) };
        }
        self.capture_portable(state, pose, frame_seed)
    }

    /// The camera's automatic controls before a run's first frame, when
    /// the camera is on and has any.
    pub fn camera_controls(&self) -> Option<camera::CameraControls> {
        self.config
            .camera
            .as_ref()
            .and_then(camera::CameraControls::new)
    }

    /// Develop the raw ring of a frame `captured` at `time` seconds with
    /// the automatic `controls` (updated by it): its ring and donut. Frames
    /// of a run are developed in the order they were taken.
    pub fn develop(
        &self,
        captured: &mut Captured,
        raw: &camera::RawRing,
        controls: &mut camera::CameraControls,
        time: f64,
    ) {
        let (Some(config), Some(tables)) = (&self.config.camera, &self.camera) else {
            return;
        };
        let gains = controls.gains(time, raw.mean(config.exposure));
        let ring = self.develop_ring(config, raw, gains);
        captured.donut = tables.donut(&ring);
        captured.ring = Some(ring);
    }

    /// [`SensorSuite::sense`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn capture_avx2(
        &self,
        state: &WorldState,
        pose: Pose2,
        frame_seed: u64,
    ) -> (Captured, Option<camera::RawRing>) {
        self.capture_portable(state, pose, frame_seed)
    }

    /// [`SensorSuite::sense`] for any processor.
    #[inline(always)]
    pub(crate) fn capture_portable(
        &self,
        state: &WorldState,
        pose: Pose2,
        frame_seed: u64,
    ) -> (Captured, Option<camera::RawRing>) {
        let mut master = ChaCha8Rng::seed_from_u64(frame_seed);
        let camera_key = master.next_u64();
        let sonar_seed = master.next_u64();
        let laser_seed = master.next_u64();
        let compass_seed = master.next_u64();
        let view = self.plan.view(state);

        let compass_config = &self.config.compass;
        let mut compass_rng = ChaCha8Rng::seed_from_u64(compass_seed);
        let compass_error =
            compass_config.bias + compass_config.noise_sigma * gaussian(&mut compass_rng);
        let compass = wrap_angle(pose.heading + compass_error);

        let (ring, donut, raw) = match (&self.config.camera, &self.camera) {
            (Some(config), Some(tables))
                if config.auto_exposure.is_some() || config.auto_white_balance.is_some() =>
            {
                let mut linear = Vec::new();
                self.render_ring(
                    config,
                    tables,
                    &view,
                    state,
                    pose,
                    camera_key,
                    Some(&mut linear),
                );
                let raw = camera::RawRing {
                    width: config.width,
                    height: config.height,
                    linear,
                    key: camera_key,
                };
                (None, None, Some(raw))
            }
            (Some(config), Some(tables)) => {
                let ring = self.render_ring(config, tables, &view, state, pose, camera_key, None);
                let donut = tables.donut(&ring);
                (Some(ring), donut, None)
            }
            _ => (None, None, None),
        };
        // Not closures: a closure's body would not be built for the
        // processor `capture_avx2` is.
        let sonar = match (&self.config.sonar, &self.sonar_rays) {
            (Some(config), Some(rays)) => Some(sonar::scan(
                config,
                rays,
                &view,
                &self.acoustics,
                pose,
                compass_error,
                &mut ChaCha8Rng::seed_from_u64(sonar_seed),
            )),
            _ => None,
        };
        #[allow(clippy::manual_map)] // `map` would take a closure (above)
        let laser = match &self.config.laser {
            Some(config) => Some(laser::scan(
                config,
                &view,
                pose,
                &mut ChaCha8Rng::seed_from_u64(laser_seed),
            )),
            None => None,
        };
        let captured = Captured {
            ring,
            donut,
            sonar,
            laser,
            compass,
        };
        (captured, raw)
    }
}

/// A standard normal deviate (Box–Muller), two uniforms drawn every call.
pub(crate) fn gaussian(rng: &mut impl Rng) -> f64 {
    let u1 = ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A uniform deviate in `[0, 1)`, one draw.
pub(crate) fn uniform(rng: &mut impl Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// An angle wrapped to (-pi, pi], radians.
pub(crate) fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = a.rem_euclid(TAU);
    if w > PI { w - TAU } else { w }
}

fn validate(config: &SensorConfig) -> Result<(), SimError> {
    let check = |field: &'static str, value: f64, ok: bool, expected: &'static str| {
        if ok && value.is_finite() {
            Ok(())
        } else {
            Err(SimError::InvalidConfig {
                field,
                value,
                expected,
            })
        }
    };
    if let Some(c) = &config.camera {
        check(
            "camera.width",
            c.width as f64,
            c.width > 0 && c.width <= 1 << 16,
            "1..65536",
        )?;
        check(
            "camera.height",
            c.height as f64,
            c.height > 0 && c.height <= 1 << 16,
            "1..65536",
        )?;
        check(
            "camera.elevation_top_deg",
            c.elevation_top_deg,
            c.elevation_top_deg < 90.0 && c.elevation_top_deg > c.elevation_bottom_deg,
            "below 90 and above elevation_bottom_deg",
        )?;
        check(
            "camera.elevation_bottom_deg",
            c.elevation_bottom_deg,
            c.elevation_bottom_deg > -90.0,
            "above -90",
        )?;
        check(
            "camera.mount_height",
            c.mount_height,
            c.mount_height > 0.0,
            "> 0",
        )?;
        check("camera.exposure", c.exposure, c.exposure >= 0.0, ">= 0")?;
        check(
            "camera.noise_sigma",
            c.noise_sigma,
            c.noise_sigma >= 0.0,
            ">= 0",
        )?;
        if let Some(a) = &c.auto_exposure {
            check(
                "camera.auto_exposure.target",
                a.target,
                a.target > 0.0 && a.target <= 1.0,
                "in 0..1, above 0",
            )?;
            check(
                "camera.auto_exposure.time_constant_s",
                a.time_constant_s,
                a.time_constant_s >= 0.0,
                ">= 0",
            )?;
            check(
                "camera.auto_exposure.max_gain",
                a.max_gain,
                a.max_gain >= 1.0,
                ">= 1",
            )?;
        }
        if let Some(b) = &c.auto_white_balance {
            check(
                "camera.auto_white_balance.time_constant_s",
                b.time_constant_s,
                b.time_constant_s >= 0.0,
                ">= 0",
            )?;
            check(
                "camera.auto_white_balance.max_gain",
                b.max_gain,
                b.max_gain >= 1.0,
                ">= 1",
            )?;
        }
        if let Some(d) = &c.donut {
            check(
                "camera.donut.size",
                d.size as f64,
                d.size > 0 && d.size <= 1 << 14,
                "1..16384",
            )?;
            check(
                "camera.donut.inner_radius",
                d.inner_radius,
                d.inner_radius >= 0.0 && d.inner_radius < d.outer_radius,
                ">= 0 and below outer_radius",
            )?;
            check(
                "camera.donut.outer_radius",
                d.outer_radius,
                d.outer_radius <= 1.0,
                "<= 1",
            )?;
        }
    }
    if let Some(s) = &config.sonar {
        check(
            "sonar.transducers",
            s.transducers as f64,
            s.transducers > 0 && s.transducers <= 1024,
            "1..1024",
        )?;
        check(
            "sonar.sets",
            s.sets as f64,
            s.sets > 0 && s.sets <= 1024,
            "1..1024",
        )?;
        check(
            "sonar.set_step_deg",
            s.set_step_deg,
            s.set_step_deg >= 0.0,
            ">= 0",
        )?;
        check(
            "sonar.beam_width_deg",
            s.beam_width_deg,
            (0.0..180.0).contains(&s.beam_width_deg),
            "0..180",
        )?;
        check(
            "sonar.rays_per_beam",
            s.rays_per_beam as f64,
            s.rays_per_beam > 0 && s.rays_per_beam <= 1024,
            "1..1024",
        )?;
        check(
            "sonar.mount_height",
            s.mount_height,
            s.mount_height >= 0.0,
            ">= 0",
        )?;
        check("sonar.min_range", s.min_range, s.min_range >= 0.0, ">= 0")?;
        check(
            "sonar.max_range",
            s.max_range,
            s.max_range > s.min_range,
            "> min_range",
        )?;
        check(
            "sonar.max_bounces",
            s.max_bounces as f64,
            s.max_bounces <= 64,
            "0..64",
        )?;
        check(
            "sonar.crosstalk_probability",
            s.crosstalk_probability,
            (0.0..=1.0).contains(&s.crosstalk_probability),
            "0..1",
        )?;
        check(
            "sonar.range_noise_sigma",
            s.range_noise_sigma,
            s.range_noise_sigma >= 0.0,
            ">= 0",
        )?;
        check(
            "sonar.receive_radius",
            s.receive_radius,
            s.receive_radius >= 0.0,
            ">= 0",
        )?;
        check("sonar.frequency", s.frequency, s.frequency > 0.0, "> 0 Hz")?;
        check(
            "sonar.speed_of_sound",
            s.speed_of_sound,
            s.speed_of_sound > 0.0,
            "> 0 m/s",
        )?;
        check(
            "sonar.absorption_db_per_m",
            s.absorption_db_per_m,
            s.absorption_db_per_m >= 0.0,
            ">= 0 dB/m",
        )?;
        check(
            "sonar.detection_range",
            s.detection_range,
            s.detection_range > 0.0,
            "> 0 m",
        )?;
    }
    if let Some(l) = &config.laser {
        check(
            "laser.field_of_view_deg",
            l.field_of_view_deg,
            (0.0..=360.0).contains(&l.field_of_view_deg),
            "0..360",
        )?;
        check(
            "laser.resolution_deg",
            l.resolution_deg,
            l.resolution_deg > 0.0,
            "> 0",
        )?;
        check(
            "laser.beams",
            l.field_of_view_deg / l.resolution_deg,
            l.field_of_view_deg / l.resolution_deg <= 1e5,
            "at most 100000 beams",
        )?;
        check("laser.max_range", l.max_range, l.max_range > 0.0, "> 0")?;
        check(
            "laser.mount_height",
            l.mount_height,
            l.mount_height >= 0.0,
            ">= 0",
        )?;
        check(
            "laser.range_noise_sigma",
            l.range_noise_sigma,
            l.range_noise_sigma >= 0.0,
            ">= 0",
        )?;
    }
    let o = &config.odometry;
    for (field, v) in [
        ("odometry.distance_scale_error", o.distance_scale_error),
        ("odometry.turn_scale_error", o.turn_scale_error),
        ("odometry.heading_bias_per_metre", o.heading_bias_per_metre),
    ] {
        check(field, v, true, "a finite number")?;
    }
    check(
        "odometry.distance_noise",
        o.distance_noise,
        o.distance_noise >= 0.0,
        ">= 0",
    )?;
    check(
        "odometry.turn_noise",
        o.turn_noise,
        o.turn_noise >= 0.0,
        ">= 0",
    )?;
    check(
        "compass.noise_sigma",
        config.compass.noise_sigma,
        config.compass.noise_sigma >= 0.0,
        ">= 0",
    )?;
    check("compass.bias", config.compass.bias, true, "a finite number")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raw_ring_developed_at_unit_gains_is_the_ring_without_controls() {
        // With or without noise: the same deviates, the same arithmetic.
        let world = worlds::builtin::get("ulrich-apartment").expect("built in");
        for noise_sigma in [0.01, 0.0] {
            let off = SensorConfig {
                camera: Some(CameraConfig {
                    noise_sigma,
                    exposure: 1.3,
                    ..CameraConfig::default()
                }),
                ..SensorConfig::default()
            };
            let mut on = off.clone();
            if let Some(camera) = &mut on.camera {
                camera.auto_exposure = Some(AutoExposure::default());
            }
            let plain = SensorSuite::of_world(&world, &off).expect("builds");
            let auto = SensorSuite::of_world(&world, &on).expect("builds");
            let state = WorldState::at(&world, 5.0);
            let pose = Pose2::new(2.0, 7.0, 0.5);
            let want = plain.capture(&state, pose, 9);
            let (got, raw) = auto.sense(&state, pose, 9);
            let raw = raw.expect("the controls are on");
            assert!(got.ring.is_none() && got.donut.is_none());
            assert_eq!(got.sonar, want.sonar);
            let config = auto.config.camera.as_ref().unwrap();
            let ring = auto.develop_ring(config, &raw, [1.0; 3]);
            assert_eq!(Some(ring), want.ring, "noise {noise_sigma}");
        }
    }

    #[test]
    fn the_avx2_build_gives_the_portable_bits() {
        // `capture` takes the AVX2 build where the processor has it; the
        // portable build must agree bit for bit (no fused multiply-adds,
        // the same library calls).
        for name in ["duckett-c", "ulrich-apartment"] {
            let world = worlds::builtin::get(name).expect("built in");
            let suite = SensorSuite::of_world(&world, &SensorConfig::default()).expect("builds");
            let state = WorldState::at(&world, 5.0);
            for k in 0..3 {
                let pose = Pose2::new(1.0 + 0.5 * k as f64, 1.2, 0.7 * k as f64);
                let seed = 11 + k as u64;
                assert_eq!(
                    suite.sense(&state, pose, seed),
                    suite.capture_portable(&state, pose, seed),
                    "{name}, pose {k}"
                );
            }
        }
    }
}
