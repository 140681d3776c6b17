//! The panoramic colour camera (Ulrich & Nourbakhsh's and Werner, Sitte &
//! Maire's omnicams): the unwarped ring and the catadioptric donut.

use serde::{Deserialize, Serialize};

/// The panoramic camera, imitating the omnidirectional camera on Ulrich &
/// Nourbakhsh's robot (a camera looking up at a convex mirror, its image
/// unwarped to a ring of azimuth by elevation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraConfig {
    /// Azimuth columns of the ring (default 360: one per degree).
    pub width: usize,
    /// Elevation rows of the ring (default 40).
    pub height: usize,
    /// Elevation of the top edge of the ring, in degrees above the horizon
    /// (default 20: a little ceiling in a 2.5 m room seen from 1 m).
    pub elevation_top_deg: f64,
    /// Elevation of the bottom edge of the ring, in degrees (default -40: the
    /// floor from about 1.2 m out).
    pub elevation_bottom_deg: f64,
    /// Height of the mirror's viewpoint above the floor, in metres (default
    /// 1.0, on top of a Nomad 200-like body).
    pub mount_height: f64,
    /// Exposure: a gain applied to the linear light reaching the sensor
    /// (default 1.0).
    pub exposure: f64,
    /// Standard deviation of the sensor's additive noise, per pixel and
    /// channel, in linear light (0..1 of full scale) (default 0.01; 0
    /// switches it off).
    pub noise_sigma: f64,
    /// The donut image a catadioptric camera gives, or `None` for none
    /// (default a 256 x 256 donut).
    pub donut: Option<DonutConfig>,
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
        }
    }
}

/// The donut (the raw catadioptric image) of the panoramic camera.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DonutConfig {
    /// Side of the square image, in pixels (default 256).
    pub size: usize,
    /// Radius of the inner edge of the donut (the lowest elevation), as a
    /// fraction of half the image side (default 0.25).
    pub inner_radius: f64,
    /// Radius of the outer edge (the highest elevation), as a fraction of
    /// half the image side (default 0.98).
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
use super::shading::{PlaneTerm, WallTerm, mix64};
use crate::WorldState;
use crate::geometry::{Hit, Owner, View};
use perception::{Pose2, Ring};

/// What the camera precomputes from its configuration: each column's
/// direction relative to the heading, each row's elevation slope, and the
/// donut's pixel map.
#[derive(Clone, Debug)]
pub(crate) struct CameraTables {
    /// `(cos, sin)` of each column's azimuth from the heading.
    columns: Vec<[f64; 2]>,
    /// `tan` of each row's elevation, row 0 highest.
    slopes: Vec<f64>,
    /// For each donut pixel, the ring pixel it shows, or `u32::MAX` outside the mask.
    donut: Option<(usize, Vec<u32>)>,
}

impl CameraTables {
    /// The tables for `config`.
    ///
    /// Column `c` looks along azimuth `c * 360 / width` degrees,
    /// counter-clockwise from the heading (as [`perception::Ring`] says); row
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
        let slopes = (0..config.height)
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
            slopes,
            donut,
        }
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

/// What one row of a ring column shows, for lighting rows in runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shows {
    /// Its colour is already known (nothing, a cap of a solid, no room).
    Done,
    /// Hit `k` of the column's hits, a vertical surface (row height in `a`).
    Surface(u32),
    /// The floor (`true`) or ceiling of a room (plan point in `a`, `b`).
    Plane(bool, u32),
}

/// Scratch rows of one column: two coordinates per row and the irradiance
/// of a run of rows, channel by channel (so the lighting loops over rows
/// with every light's arithmetic unchanged, several rows at once).
struct RowBuffers {
    a: Vec<f64>,
    b: Vec<f64>,
    e: [Vec<f64>; 3],
    reflectance: Vec<[f64; 3]>,
}

impl RowBuffers {
    fn new(h: usize) -> Self {
        Self {
            a: vec![0.0; h],
            b: vec![0.0; h],
            e: [vec![0.0; h], vec![0.0; h], vec![0.0; h]],
            reflectance: vec![[0.0; 3]; h],
        }
    }

    /// Rows `r0..r1` of `a`, and irradiance buffers for them.
    fn run(&mut self, r0: usize, r1: usize) -> (&[f64], [&mut [f64]; 3]) {
        let n = r1 - r0;
        let [r, g, b] = &mut self.e;
        (&self.a[r0..r1], [&mut r[..n], &mut g[..n], &mut b[..n]])
    }

    /// Rows `r0..r1` of `a` and `b`, and irradiance buffers for them.
    fn run_xy(&mut self, r0: usize, r1: usize) -> (&[f64], &[f64], [&mut [f64]; 3]) {
        let n = r1 - r0;
        let [r, g, b] = &mut self.e;
        (
            &self.a[r0..r1],
            &self.b[r0..r1],
            [&mut r[..n], &mut g[..n], &mut b[..n]],
        )
    }

    /// The irradiance of row `i` of the last run.
    #[inline]
    fn irradiance(&self, i: usize) -> [f64; 3] {
        [self.e[0][i], self.e[1][i], self.e[2][i]]
    }
}

/// A deviate of mean 0 and variance 1 for pixel channel `index` of a frame
/// keyed `key`: the Irwin–Hall sum of four 16-bit uniforms from one 64-bit
/// hash, centred and scaled (a close, bounded approximation to a Gaussian at
/// about a fifth of the cost of Box–Muller; a frame draws 43,200 of them).
///
/// `index` enters as `index * NOISE_STRIDE` (wrapping), which a caller may
/// pass directly to [`noise_of_product`] (sums of such products are the
/// products of sums, so a row of pixels needs additions only).
#[cfg(test)]
fn pixel_noise(key: u64, index: u64) -> f64 {
    noise_of_product(key, index.wrapping_mul(NOISE_STRIDE))
}

/// The multiplier of the pixel index in [`pixel_noise`].
const NOISE_STRIDE: u64 = 0xd1b5_4a32_d192_ed03;

/// [`pixel_noise`] of the index whose product with [`NOISE_STRIDE`] is `product`.
#[inline]
fn noise_of_product(key: u64, product: u64) -> f64 {
    let h = mix64(key ^ product);
    let sum = (h & 0xffff) + ((h >> 16) & 0xffff) + ((h >> 32) & 0xffff) + (h >> 48);
    // `sum < 2^18`: through `u32` the conversion is exact and cheaper.
    (f64::from(sum as u32) / 65536.0 - 2.0) * 3f64.sqrt()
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
    /// irradiance of walls, floors and ceilings is computed for runs of rows
    /// that show the same surface at once, to a relative error below 1e-6
    /// ([`super::shading::Lighting::wall_irradiance_rows`]; about two channels
    /// in a million land one code away from the `f64` sum); caps of solids
    /// take the `f64` sum.
    #[inline(always)]
    pub(crate) fn render_ring(
        &self,
        config: &CameraConfig,
        tables: &CameraTables,
        view: &View<'_>,
        state: &WorldState,
        pose: Pose2,
        key: u64,
    ) -> Ring {
        let (w, h) = (config.width, config.height);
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
                        .plane_terms(z, up, lights, &state.light_levels, &mut out);
                    out
                })
                .collect()
        };
        let floor_terms = plane_terms(0.0, true);
        let ceiling_terms = plane_terms(ceiling, false);
        let mut wall_terms: Vec<WallTerm> = Vec::with_capacity(self.lighting.lights.len());
        // Per row, fixed for the frame: where the row's ray meets the floor
        // or the ceiling (infinity for neither), and which it is.
        let planes: Vec<(f64, bool)> = tables
            .slopes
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
            .collect();
        // Per row of the current column: what it shows, the coordinates the
        // lighting needs, and its linear colour.
        let mut shows = vec![Shows::Done; h];
        let mut rows = RowBuffers::new(h);
        let mut linear = vec![[0.0f64; 3]; h];
        let mut noise = vec![[0.0f64; 3]; h];
        for (c, rel) in tables.columns.iter().enumerate() {
            let dir = [
                cos_h * rel[0] - sin_h * rel[1],
                sin_h * rel[0] + cos_h * rel[1],
            ];
            view.cast_all(origin, dir, self.reach, ceiling, &mut hits);
            // `wall_terms` belong to hit `wall_hit` of this column's `hits`.
            let mut wall_hit = usize::MAX;
            for (r, (&t, &(d_plane, floor))) in tables.slopes.iter().zip(&planes).enumerate() {
                let surface = hits
                    .iter()
                    .enumerate()
                    .take_while(|(_, hit)| hit.distance < d_plane)
                    .find(|(_, hit)| {
                        let z = cam_h + hit.distance * t;
                        z >= hit.z_min && z <= hit.z_max
                    });
                shows[r] = match surface {
                    // Met from inside: the ray came in through the solid's top
                    // (looking down) or bottom (looking up).
                    Some((_, hit)) if hit.exiting && t != 0.0 => {
                        let z = if t < 0.0 { hit.z_max } else { hit.z_min };
                        let d = ((z - cam_h) / t).clamp(0.0, hit.distance);
                        let p = [origin[0] + dir[0] * d, origin[1] + dir[1] * d];
                        linear[r] = self.shade_cap(hit, p, z, t < 0.0, state);
                        Shows::Done
                    }
                    Some((k, hit)) => {
                        rows.a[r] = cam_h + hit.distance * t;
                        Shows::Surface(k as u32)
                    }
                    None if d_plane.is_finite() => {
                        let p = [origin[0] + dir[0] * d_plane, origin[1] + dir[1] * d_plane];
                        match self.rooms.room_at(p).or(cam_room) {
                            Some(room) => {
                                rows.a[r] = p[0];
                                rows.b[r] = p[1];
                                Shows::Plane(floor, room as u32)
                            }
                            None => {
                                linear[r] = [0.0; 3];
                                Shows::Done
                            }
                        }
                    }
                    None => {
                        linear[r] = [0.0; 3];
                        Shows::Done
                    }
                };
            }
            // Light each run of rows showing the same surface together.
            let mut r0 = 0;
            while r0 < h {
                let what = shows[r0];
                let mut r1 = r0 + 1;
                while r1 < h && shows[r1] == what {
                    r1 += 1;
                }
                match what {
                    Shows::Done => {}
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
                        let (z, e) = rows.run(r0, r1);
                        self.lighting.wall_irradiance_rows(&wall_terms, z, e);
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
                    }
                    Shows::Plane(floor, room) => {
                        let room = room as usize;
                        let (floor_m, ceiling_m, _) = self.room_surfaces[room];
                        let (material, z, terms) = if floor {
                            (floor_m, 0.0, &floor_terms[room])
                        } else {
                            (ceiling_m, ceiling, &ceiling_terms[room])
                        };
                        let (x, y, e) = rows.run_xy(r0, r1);
                        self.lighting.plane_irradiance_rows(terms, x, y, z, e);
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
                r0 = r1;
            }
            if config.noise_sigma > 0.0 {
                // The column's noise first, in one tight loop (channel `ch`
                // of row `r` is draw `(r * w + c) * 3 + ch`).
                let sigma = config.noise_sigma;
                let m = NOISE_STRIDE;
                // `(r * w + c) * 3 * m`, row by row.
                let step = ((3 * w) as u64).wrapping_mul(m);
                let mut first = ((3 * c) as u64).wrapping_mul(m);
                for n in noise.iter_mut() {
                    *n = [
                        sigma * noise_of_product(key, first),
                        sigma * noise_of_product(key, first.wrapping_add(m)),
                        sigma * noise_of_product(key, first.wrapping_add(m.wrapping_mul(2))),
                    ];
                    first = first.wrapping_add(step);
                }
            }
            let exposure = config.exposure;
            let encode = |v: f64, n: f64| {
                // With the noise off, `n` is zero and not added.
                let v = exposure * v;
                self.encoder
                    .encode(if config.noise_sigma > 0.0 { v + n } else { v })
            };
            for (r, (lin, n)) in linear.iter().zip(&noise).enumerate() {
                pixels[r * w + c] = [
                    encode(lin[0], n[0]),
                    encode(lin[1], n[1]),
                    encode(lin[2], n[2]),
                ];
            }
        }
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

    /// Linear radiance of the horizontal top (`top` true) or bottom of a
    /// solid at plan point `p`, height `z`: its material, textured by plan
    /// position, lit by the lights of the room the point is in.
    #[inline]
    fn shade_cap(&self, hit: &Hit, p: [f64; 2], z: f64, top: bool, state: &WorldState) -> [f64; 3] {
        let reflectance = self.appearances[hit.material].reflectance(p[0], p[1]);
        let lights: &[u16] = match self.rooms.room_at(p) {
            Some(room) => &self.lighting.room_lights[room],
            None => &self.lighting.all_lights,
        };
        let normal = if top {
            [0.0, 0.0, 1.0]
        } else {
            [0.0, 0.0, -1.0]
        };
        let e = self
            .lighting
            .irradiance([p[0], p[1], z], normal, lights, &state.light_levels);
        [
            reflectance[0] * e[0],
            reflectance[1] * e[1],
            reflectance[2] * e[2],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_noise_has_unit_variance_and_rows_add_up() {
        // Irwin-Hall of four uniforms on 0..1 has mean 2 and variance 4/12,
        // so centred and times sqrt(3) it has mean 0 and variance 1.
        let n = 200_000;
        let draws: Vec<f64> = (0..n).map(|i| pixel_noise(42, i)).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let var = draws.iter().map(|d| (d - mean) * (d - mean)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
        // Bounded by 2 sqrt(3).
        assert!(draws.iter().all(|d| d.abs() <= 2.0 * 3f64.sqrt()));
        // The incremental products are the direct ones.
        let (w, c, r) = (360u64, 17u64, 23u64);
        let step = (3 * w).wrapping_mul(NOISE_STRIDE);
        let first = (3 * c)
            .wrapping_mul(NOISE_STRIDE)
            .wrapping_add(step.wrapping_mul(r));
        let ch2 = first.wrapping_add(NOISE_STRIDE.wrapping_mul(2));
        assert_eq!(
            noise_of_product(9, ch2),
            pixel_noise(9, (r * w + c) * 3 + 2)
        );
    }
}
