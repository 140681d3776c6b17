//! Light in linear light: the ambient term and point lights, which lights
//! reach which surfaces, and the irradiance of a point or of a run of rows
//! of the ring at once ([`Lighting`]).

use super::srgb::linear;
use crate::geometry::{RoomIndex, View};
use worlds::World;

#[derive(Clone, Copy, Debug)]
pub struct PointLight {
    /// Position `[x, y, z]`, metres.
    pub position: [f64; 3],
    /// Colour times intensity, linear, per channel.
    pub power: [f64; 3],
}

/// The world's lighting: ambient, point lights, and which lights reach which
/// surfaces.
///
/// Shadows are approximated, once, in the plan: a wall face (or box face,
/// cylinder) is lit by a light when the light is in front of it and a
/// straight line from some point of the face (its ends, middle and
/// quarter-points, 1 cm out) to the light's plan position crosses no
/// full-height wall; a floor or ceiling point by the lights of its room
/// (those inside the room, or seen past no wall from one of the room's
/// corners pulled 10 cm inwards or its centroid). Doors, furniture and people
/// cast no shadows.
#[derive(Clone, Debug)]
pub struct Lighting {
    /// Ambient colour times intensity, linear.
    pub ambient: [f64; 3],
    /// The point lights, indexed like `world.lights`.
    pub lights: Vec<PointLight>,
    /// Lights reaching each static segment (by index in the plan).
    pub segment_lights: Vec<Vec<u16>>,
    /// Lights reaching each static circle.
    pub circle_lights: Vec<Vec<u16>>,
    /// Lights reaching each room's floor and ceiling.
    pub room_lights: Vec<Vec<u16>>,
    /// Every light (for points in no room, and people).
    pub all_lights: Vec<u16>,
    /// Each room's indirect light at level 1, light by light (see
    /// [`super::indirect`]); empty when the world has no
    /// `ambient.indirect`: then every room's ambient is [`Lighting::ambient`].
    pub room_indirect: Vec<Vec<(u16, [f64; 3])>>,
    /// The windows' glass on each static segment (by index in the plan),
    /// as the camera sees it; empty when the world has no daylight or no
    /// windows.
    pub segment_windows: Vec<Vec<WindowPatch>>,
}

/// A window's glass on a wall face: where it is and what it shows (added
/// to the wall's own colour there; [`super::daylight::glass_radiance`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowPatch {
    /// The glass's extent in the face's texture coordinate (`u` of a hit,
    /// metres along the wall), from and to.
    pub u: [f64; 2],
    /// The glass's extent in height above the floor, metres, from and to.
    pub z: [f64; 2],
    /// What it adds, linear, per channel.
    pub radiance: [f64; 3],
}

impl Lighting {
    /// The lighting of `world` over `plan` (seen with every door open).
    pub fn new(
        world: &World,
        view: &View<'_>,
        plan: &crate::geometry::Plan,
        rooms: &RoomIndex,
    ) -> Self {
        let _ = rooms;
        let ambient = linear(world.ambient.colour).map(|c| c * world.ambient.intensity);
        let mut lights: Vec<PointLight> = world
            .lights
            .iter()
            .map(|l| PointLight {
                position: l.position,
                power: linear(l.colour).map(|c| c * l.intensity),
            })
            .collect();
        // Each window a point light after the lamps (at level 1: the
        // lamps' schedules do not reach them), by the daylight model.
        if let Some(daylight) = &world.daylight {
            lights.extend(
                world
                    .windows
                    .iter()
                    .map(|w| super::daylight::window_light(w, daylight)),
            );
        }
        let lamps = world.lights.len();
        let all_lights: Vec<u16> = (0..lights.len() as u16).collect();
        let visible_from = |samples: &[[f64; 2]], l: &PointLight| {
            samples
                .iter()
                .any(|&s| view.wall_free(s, [l.position[0], l.position[1]]))
        };
        let segment_lights = plan
            .segments()
            .iter()
            .map(|s| {
                let samples: Vec<[f64; 2]> = [0.0, 0.25, 0.5, 0.75, 1.0]
                    .iter()
                    .map(|&f| {
                        [
                            s.a[0] + f * (s.b[0] - s.a[0]) + 0.01 * s.normal[0],
                            s.a[1] + f * (s.b[1] - s.a[1]) + 0.01 * s.normal[1],
                        ]
                    })
                    .collect();
                (0..lights.len())
                    .filter(|&i| {
                        let l = &lights[i];
                        let front = (l.position[0] - s.a[0]) * s.normal[0]
                            + (l.position[1] - s.a[1]) * s.normal[1];
                        // A window's light stands 5 cm in front of its own
                        // wall; the glass's light grazes that wall (at 90
                        // degrees from its normal) and lights it not at all.
                        let own_wall = i >= lamps && front < 0.1;
                        front > 0.0 && !own_wall && visible_from(&samples, l)
                    })
                    .map(|i| i as u16)
                    .collect()
            })
            .collect();
        let circle_lights = plan
            .circles()
            .iter()
            .map(|c| {
                let samples: Vec<[f64; 2]> = (0..8)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::TAU / 8.0;
                        [
                            c.centre[0] + (c.radius + 0.01) * a.cos(),
                            c.centre[1] + (c.radius + 0.01) * a.sin(),
                        ]
                    })
                    .collect();
                (0..lights.len())
                    .filter(|&i| visible_from(&samples, &lights[i]))
                    .map(|i| i as u16)
                    .collect()
            })
            .collect();
        let room_lights = world
            .rooms
            .iter()
            .map(|room| {
                let n = room.polygon.len().max(1) as f64;
                let centroid = room
                    .polygon
                    .iter()
                    .fold([0.0, 0.0], |acc, p| [acc[0] + p[0] / n, acc[1] + p[1] / n]);
                let mut samples = vec![centroid];
                for p in &room.polygon {
                    let d = [centroid[0] - p[0], centroid[1] - p[1]];
                    let len = d[0].hypot(d[1]);
                    if len > 0.0 {
                        samples.push([p[0] + 0.1 * d[0] / len, p[1] + 0.1 * d[1] / len]);
                    }
                }
                (0..lights.len())
                    .filter(|&i| {
                        let l = &lights[i];
                        let p = [l.position[0], l.position[1]];
                        crate::geometry::point_in_polygon(p, &room.polygon)
                            || visible_from(&samples, l)
                    })
                    .map(|i| i as u16)
                    .collect()
            })
            .collect();
        let room_indirect = match world.ambient.indirect {
            Some(indirect) => {
                super::indirect::room_terms(world, indirect.reflectance, &lights, lamps)
            }
            None => Vec::new(),
        };
        let segment_windows = match &world.daylight {
            Some(daylight) if !world.windows.is_empty() => plan
                .segments()
                .iter()
                .map(|s| window_patches(world, daylight, s))
                .collect(),
            _ => Vec::new(),
        };
        Self {
            ambient,
            lights,
            segment_lights,
            circle_lights,
            room_lights,
            all_lights,
            room_indirect,
            segment_windows,
        }
    }

    /// Whether rooms differ in their ambient light (the world has
    /// `ambient.indirect`).
    #[inline]
    pub fn has_indirect(&self) -> bool {
        !self.room_indirect.is_empty()
    }

    /// Each room's ambient irradiance with the lights at `levels`, into
    /// `out` (cleared first; left empty without indirect light): the
    /// world's ambient plus the sum, light by light in index order, of
    /// each light's level times its indirect share
    /// ([`super::indirect`]).
    pub fn room_ambients(&self, levels: &[f64], out: &mut Vec<[f64; 3]>) {
        out.clear();
        for terms in &self.room_indirect {
            let mut e = self.ambient;
            for &(i, share) in terms {
                let level = levels.get(i as usize).copied().unwrap_or(1.0);
                for (ec, sc) in e.iter_mut().zip(share) {
                    *ec += level * sc;
                }
            }
            out.push(e);
        }
    }

    /// Irradiance (fraction of full white, linear, per channel) at `point`
    /// with unit `normal`, from the ambient light and the listed lights at
    /// their `levels`: `ambient + sum level * power * max(0, n . l) / d^2`,
    /// `l` the unit vector to the light and `d` its distance.
    #[inline]
    pub fn irradiance(
        &self,
        point: [f64; 3],
        normal: [f64; 3],
        lights: &[u16],
        levels: &[f64],
    ) -> [f64; 3] {
        let mut e = self.ambient;
        for &i in lights {
            let l = &self.lights[i as usize];
            let level = levels.get(i as usize).copied().unwrap_or(1.0);
            if level <= 0.0 {
                continue;
            }
            let d = [
                l.position[0] - point[0],
                l.position[1] - point[1],
                l.position[2] - point[2],
            ];
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let cos_d = d[0] * normal[0] + d[1] * normal[1] + d[2] * normal[2];
            if cos_d <= 0.0 || d2 <= 1e-12 {
                continue;
            }
            // cos / d^2 = (n . d) / |d|^3.
            let k = level * cos_d / (d2 * d2.sqrt());
            for (ec, pc) in e.iter_mut().zip(l.power) {
                *ec += k * pc;
            }
        }
        e
    }
}

/// One light's share of the irradiance of a vertical surface at a fixed plan
/// point, for any height: what [`Lighting::irradiance`] computes per light
/// that does not depend on the height, with lights that are off or behind
/// the surface dropped, in `f32` for [`Lighting::wall_irradiance_rows`].
#[derive(Clone, Copy, Debug)]
pub struct WallTerm {
    /// The light's height, metres, split in two (see [`split`]).
    z: [f32; 2],
    /// Squared horizontal distance to the light, metres².
    h2: f32,
    /// Level times the horizontal `n . d` (metres), then the light's power.
    weight_power: [f32; 4],
}

/// One light's share of the irradiance of a horizontal surface at a fixed
/// height: as [`WallTerm`], for any plan point, for
/// [`Lighting::plane_irradiance_rows`].
#[derive(Clone, Copy, Debug)]
pub struct PlaneTerm {
    /// The plan point the positions are relative to, metres.
    origin: [f64; 2],
    /// The light's plan position less `origin`, metres, `x` and `y` each
    /// split in two (see [`split`]).
    xy: [[f32; 2]; 2],
    /// The light's squared height above or below the surface, metres².
    dz2: f32,
    /// Level times `n . d` (the light's height above or below the surface,
    /// metres), then the light's power.
    weight_power: [f32; 4],
}

/// A light's weight and power as the row kernels take them.
fn weight_power(weight: f64, power: [f64; 3]) -> [f32; 4] {
    [
        weight as f32,
        power[0] as f32,
        power[1] as f32,
        power[2] as f32,
    ]
}

impl Lighting {
    /// The height-independent terms of [`Lighting::irradiance`] at plan
    /// `point` with horizontal unit `normal`, into `out` (cleared first).
    pub fn wall_terms(
        &self,
        point: [f64; 2],
        normal: [f64; 2],
        lights: &[u16],
        levels: &[f64],
        out: &mut Vec<WallTerm>,
    ) {
        out.clear();
        for &i in lights {
            let l = &self.lights[i as usize];
            let level = levels.get(i as usize).copied().unwrap_or(1.0);
            if level <= 0.0 {
                continue;
            }
            let d = [l.position[0] - point[0], l.position[1] - point[1]];
            // `+ dz * 0.0` in the full dot product adds a zero: same value.
            let cos_d = d[0] * normal[0] + d[1] * normal[1];
            if cos_d <= 0.0 {
                continue;
            }
            out.push(WallTerm {
                z: split(l.position[2]),
                h2: (d[0] * d[0] + d[1] * d[1]) as f32,
                weight_power: weight_power(level * cos_d, l.power),
            });
        }
    }

    /// [`Lighting::irradiance`] of the wall point the `terms` were made for
    /// at each height of `z`, into `e` (one slice per channel), to a
    /// relative error below 1e-6, several heights at a time: `z` and each
    /// slice of `e` are as long as a whole number of blocks of
    /// [`ROW_BLOCK`] (pad the rows past the last with any finite height;
    /// their irradiance is computed and is meaningless).
    ///
    /// Each light's share is computed in `f32`: the height difference as the
    /// difference of the two heights split into an `f32` and its `f32`
    /// remainder (so it keeps its precision whatever the heights), the
    /// squared distance from it and the light's squared horizontal distance,
    /// and the share from there by `falloff` (relative error below 2e-7).
    /// The shares are summed in `f32` and the sum added to the ambient light
    /// in `f64`, so with no light in `terms` the result is the ambient
    /// exactly. Shares near a light (squared distance at most 1e-12 m²) are
    /// left out, as in [`Lighting::irradiance`].
    #[inline(always)]
    pub fn wall_irradiance_rows(
        &self,
        terms: &[WallTerm],
        ambient: [f64; 3],
        z: &[f64],
        e: [&mut [f64]; 3],
    ) {
        assert!(z.len().is_multiple_of(ROW_BLOCK), "rows in whole blocks");
        let wide = z.len() - z.len() % LANES;
        let (z, z_tail) = z.split_at(wide);
        let [er, eg, eb] = e;
        let ((er, er_tail), (eg, eg_tail), (eb, eb_tail)) = (
            er.split_at_mut(wide),
            eg.split_at_mut(wide),
            eb.split_at_mut(wide),
        );
        let blocks = z
            .chunks_exact(LANES)
            .zip(er.chunks_exact_mut(LANES))
            .zip(eg.chunks_exact_mut(LANES).zip(eb.chunks_exact_mut(LANES)));
        for ((z, er), (eg, eb)) in blocks {
            Self::wall_block::<LANES>(terms, ambient, z, [er, eg, eb]);
        }
        if !z_tail.is_empty() {
            Self::wall_block::<ROW_BLOCK>(terms, ambient, z_tail, [er_tail, eg_tail, eb_tail]);
        }
    }

    /// [`Lighting::wall_irradiance_rows`] of one block of `N` rows.
    #[inline(always)]
    fn wall_block<const N: usize>(
        terms: &[WallTerm],
        ambient: [f64; 3],
        z: &[f64],
        e: [&mut [f64]; 3],
    ) {
        let [zh, zl] = split_block::<N>(z.try_into().expect("a whole block"), 0.0);
        let mut sums = [[0f32; N]; 3];
        for t in terms {
            let ([th, tl], h2, [w, pr, pg, pb]) = (t.z, t.h2, t.weight_power);
            for i in 0..N {
                let dz = (th - zh[i]) + (tl - zl[i]);
                let k = falloff(w, h2 + dz * dz);
                sums[0][i] += k * pr;
                sums[1][i] += k * pg;
                sums[2][i] += k * pb;
            }
        }
        add_to_ambient(ambient, &sums, e);
    }

    /// [`Lighting::irradiance`] at the plan points `(x[i], y[i])` of the
    /// plane the `terms` were made for, into `e` (one slice per
    /// channel), to a relative error below 1e-6, several points at a time,
    /// as [`Lighting::wall_irradiance_rows`] (the slices as long as a whole
    /// number of blocks of [`ROW_BLOCK`]): each plan difference to a light is the
    /// difference of the two positions, taken relative to the terms' origin
    /// in `f64` and split into an `f32` and its `f32` remainder.
    #[inline(always)]
    pub fn plane_irradiance_rows(
        &self,
        terms: &[PlaneTerm],
        ambient: [f64; 3],
        x: &[f64],
        y: &[f64],
        e: [&mut [f64]; 3],
    ) {
        assert!(x.len().is_multiple_of(ROW_BLOCK), "points in whole blocks");
        let wide = x.len() - x.len() % LANES;
        let ((x, x_tail), (y, y_tail)) = (x.split_at(wide), y.split_at(wide));
        let [er, eg, eb] = e;
        let ((er, er_tail), (eg, eg_tail), (eb, eb_tail)) = (
            er.split_at_mut(wide),
            eg.split_at_mut(wide),
            eb.split_at_mut(wide),
        );
        let blocks = x
            .chunks_exact(LANES)
            .zip(y.chunks_exact(LANES))
            .zip(er.chunks_exact_mut(LANES))
            .zip(eg.chunks_exact_mut(LANES).zip(eb.chunks_exact_mut(LANES)));
        for (((x, y), er), (eg, eb)) in blocks {
            Self::plane_block::<LANES>(terms, ambient, x, y, [er, eg, eb]);
        }
        if !x_tail.is_empty() {
            Self::plane_block::<ROW_BLOCK>(
                terms,
                ambient,
                x_tail,
                y_tail,
                [er_tail, eg_tail, eb_tail],
            );
        }
    }

    /// [`Lighting::plane_irradiance_rows`] of one block of `N` points.
    #[inline(always)]
    fn plane_block<const N: usize>(
        terms: &[PlaneTerm],
        ambient: [f64; 3],
        x: &[f64],
        y: &[f64],
        e: [&mut [f64]; 3],
    ) {
        let origin = terms.first().map_or([0.0; 2], |t| t.origin);
        let [xh, xl] = split_block::<N>(x.try_into().expect("a whole block"), origin[0]);
        let [yh, yl] = split_block::<N>(y.try_into().expect("a whole block"), origin[1]);
        let mut sums = [[0f32; N]; 3];
        for t in terms {
            let ([[lxh, lxl], [lyh, lyl]], dz2) = (t.xy, t.dz2);
            let [w, pr, pg, pb] = t.weight_power;
            for i in 0..N {
                let dx = (lxh - xh[i]) + (lxl - xl[i]);
                let dy = (lyh - yh[i]) + (lyl - yl[i]);
                let k = falloff(w, dx * dx + dy * dy + dz2);
                sums[0][i] += k * pr;
                sums[1][i] += k * pg;
                sums[2][i] += k * pb;
            }
        }
        add_to_ambient(ambient, &sums, e);
    }

    /// The point-independent terms of [`Lighting::irradiance`] on the
    /// horizontal plane at height `z` facing up (`up`) or down, into `out`
    /// (cleared first); the row kernel takes plan positions relative to
    /// `origin` (any point; the camera's is a good one).
    pub fn plane_terms(
        &self,
        z: f64,
        up: bool,
        lights: &[u16],
        levels: &[f64],
        origin: [f64; 2],
        out: &mut Vec<PlaneTerm>,
    ) {
        out.clear();
        for &i in lights {
            let l = &self.lights[i as usize];
            let level = levels.get(i as usize).copied().unwrap_or(1.0);
            if level <= 0.0 {
                continue;
            }
            // The full dot product with (0, 0, ±1) adds zeros to ±dz: same value.
            let dz = l.position[2] - z;
            let cos_d = if up { dz } else { -dz };
            if cos_d <= 0.0 {
                continue;
            }
            let dz_f32 = dz as f32;
            out.push(PlaneTerm {
                origin,
                xy: [
                    split(l.position[0] - origin[0]),
                    split(l.position[1] - origin[1]),
                ],
                dz2: dz_f32 * dz_f32,
                weight_power: weight_power(level * cos_d, l.power),
            });
        }
    }
}

/// The glass of the windows of `world` that lie on static segment `s`
/// (a wall face facing the way the window does, within 2 cm of its
/// centre), as the camera sees it under `daylight`.
fn window_patches(
    world: &World,
    daylight: &worlds::Daylight,
    s: &crate::geometry::Segment,
) -> Vec<WindowPatch> {
    let d = [s.b[0] - s.a[0], s.b[1] - s.a[1]];
    let length = d[0].hypot(d[1]);
    if !matches!(s.owner, crate::geometry::Owner::Wall(_)) || length <= 0.0 {
        return Vec::new();
    }
    let u = [d[0] / length, d[1] / length];
    world
        .windows
        .iter()
        .filter_map(|w| {
            let facing = w.facing_deg.to_radians();
            let square = facing.cos() * s.normal[0] + facing.sin() * s.normal[1];
            let rel = [w.centre[0] - s.a[0], w.centre[1] - s.a[1]];
            let off = (rel[0] * s.normal[0] + rel[1] * s.normal[1]).abs();
            let along = rel[0] * u[0] + rel[1] * u[1];
            let half = w.width / 2.0;
            let overlaps = along + half > 0.0 && along - half < length;
            (square > 0.99 && off < 0.02 && overlaps).then(|| WindowPatch {
                u: [s.u0 + along - half, s.u0 + along + half],
                z: [w.sill, w.sill + w.height],
                radiance: super::daylight::glass_radiance(w, daylight),
            })
        })
        .collect()
}

/// Rows the row kernels light at once where they can, one `f32` lane each.
const LANES: usize = 8;

/// The row kernels' ([`Lighting::wall_irradiance_rows`],
/// [`Lighting::plane_irradiance_rows`]) inputs and outputs are whole blocks
/// of this many rows: they light `LANES` rows at once, then the last
/// block of this many if one is left (a run of 9 to 12 rows costs a block
/// and a half, not two).
pub const ROW_BLOCK: usize = LANES / 2;

/// `v` as an `f32` and the `f32` of what that leaves (their sum is `v` to
/// about 2^-48 of it).
#[inline(always)]
fn split(v: f64) -> [f32; 2] {
    let high = v as f32;
    [high, (v - f64::from(high)) as f32]
}

/// [`split`] of each of `v` less `origin`, as two blocks.
#[inline(always)]
fn split_block<const N: usize>(v: &[f64; N], origin: f64) -> [[f32; N]; 2] {
    let mut out = [[0f32; N]; 2];
    for i in 0..N {
        [out[0][i], out[1][i]] = split(v[i] - origin);
    }
    out
}

/// A point light's share at squared distance `d2` (square metres) for the
/// weight `w` of [`Lighting::wall_irradiance_rows`] and
/// [`Lighting::plane_irradiance_rows`]: `w / d^3`, zero at the light itself.
#[inline(always)]
fn falloff(w: f32, d2: f32) -> f32 {
    let k = w / (d2 * d2.sqrt());
    if d2 > 1e-12 { k } else { 0.0 }
}

/// `e[ch][i] = ambient[ch] + sums[ch][i]` for each channel, the `f32` light
/// sums widened onto the `f64` ambient.
#[inline(always)]
fn add_to_ambient<const N: usize>(ambient: [f64; 3], sums: &[[f32; N]; 3], e: [&mut [f64]; 3]) {
    for ((e, sum), a) in e.into_iter().zip(sums).zip(ambient) {
        let e: &mut [f64; N] = e.try_into().expect("a whole block");
        for (e, &v) in e.iter_mut().zip(sum) {
            *e = a + f64::from(v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn falloff_is_the_inverse_cube_of_the_distance_to_2e_7() {
        // Every f32 of 1..4 (both parities of the exponent; the square root
        // and the division scale exactly by powers of 4), against the f64
        // value of d2^-1.5.
        let mut worst = 0f64;
        for bits in 1f32.to_bits()..4f32.to_bits() {
            let d2 = f32::from_bits(bits);
            let exact = f64::from(d2).powf(-1.5);
            worst = worst.max(((f64::from(falloff(1.0, d2)) - exact) / exact).abs());
        }
        assert!(worst < 2e-7, "worst relative error {worst:e}");
        // By hand: 2 m away (d2 = 4) the share is w / 8; at the light, none.
        assert_eq!(falloff(3.0, 4.0), 0.375);
        assert_eq!(falloff(1.0, 1e-12), 0.0);
    }

    fn lighting() -> Lighting {
        Lighting {
            ambient: [0.1, 0.2, 0.05],
            lights: vec![
                PointLight {
                    position: [1.0, 0.0, 2.5],
                    power: [1.0, 0.9, 0.8],
                },
                PointLight {
                    position: [4.0, 3.0, 2.0],
                    power: [0.5, 0.5, 0.7],
                },
                PointLight {
                    position: [0.0, 0.0, 1.0],
                    power: [2.0, 2.0, 2.0],
                },
            ],
            segment_lights: Vec::new(),
            circle_lights: Vec::new(),
            room_lights: Vec::new(),
            all_lights: vec![0, 1, 2],
            room_indirect: Vec::new(),
            segment_windows: Vec::new(),
        }
    }

    /// `v` padded with its last value to whole blocks of [`ROW_BLOCK`].
    fn padded(v: &[f64]) -> Vec<f64> {
        let mut out = v.to_vec();
        let last = v.last().copied().unwrap_or(0.0);
        out.resize(v.len().next_multiple_of(ROW_BLOCK), last);
        out
    }

    /// Irradiance buffers for `n` rows, padded to whole blocks.
    fn buffers(n: usize) -> [Vec<f64>; 3] {
        let n = n.next_multiple_of(ROW_BLOCK);
        [vec![0.0; n], vec![0.0; n], vec![0.0; n]]
    }

    fn close(got: [f64; 3], want: [f64; 3]) -> bool {
        (0..3).all(|c| (got[c] - want[c]).abs() <= 1e-6 * want[c])
    }

    /// The row kernels of a wall at `point` facing `normal` at heights `z`,
    /// each checked against the `f64` point lighting to 1e-6.
    fn check_wall(l: &Lighting, levels: &[f64], point: [f64; 2], normal: [f64; 2], z: &[f64]) {
        let mut terms = Vec::new();
        l.wall_terms(point, normal, &l.all_lights, levels, &mut terms);
        let [mut r, mut g, mut b] = buffers(z.len());
        l.wall_irradiance_rows(&terms, l.ambient, &padded(z), [&mut r, &mut g, &mut b]);
        for (i, &zi) in z.iter().enumerate() {
            let n = [normal[0], normal[1], 0.0];
            let want = l.irradiance([point[0], point[1], zi], n, &l.all_lights, levels);
            assert!(
                close([r[i], g[i], b[i]], want),
                "z = {zi}: {:?}, not {want:?}",
                [r[i], g[i], b[i]]
            );
        }
    }

    /// As [`check_wall`], for points `(x[i], y[i])` of the plane at height `z`.
    fn check_plane(l: &Lighting, levels: &[f64], up: bool, z: f64, x: &[f64], y: &[f64]) {
        let mut terms = Vec::new();
        l.plane_terms(z, up, &l.all_lights, levels, [x[0], y[0]], &mut terms);
        let [mut r, mut g, mut b] = buffers(x.len());
        l.plane_irradiance_rows(
            &terms,
            l.ambient,
            &padded(x),
            &padded(y),
            [&mut r, &mut g, &mut b],
        );
        let n = [0.0, 0.0, if up { 1.0 } else { -1.0 }];
        for i in 0..x.len() {
            let want = l.irradiance([x[i], y[i], z], n, &l.all_lights, levels);
            let got = [r[i], g[i], b[i]];
            assert!(
                close(got, want),
                "({}, {}): {got:?}, not {want:?}",
                x[i],
                y[i]
            );
        }
    }

    #[test]
    fn row_lighting_is_the_point_lighting_to_1e_6() {
        let l = lighting();
        let levels = [1.0, 0.5, 0.0];
        // A wall at the origin facing +x: light 0 is 1 m in front and 2.5 m
        // up; at z = 2.5 its irradiance is 0.1 + 1 * 1 / 1^3 = 1.1 in red,
        // plus light 1's (4 m in front, 3 m aside, 0.5 m down, at level 0.5).
        let z = [0.0, 0.7, 1.3, 2.5, 3.1];
        check_wall(&l, &levels, [0.0, 0.0], [1.0, 0.0], &z);
        // Runs that end in a short block (8 + 4 rows) or are one (3 rows).
        let many: Vec<f64> = (0..11).map(|i| 0.29 * i as f64).collect();
        check_wall(&l, &levels, [0.0, 0.0], [1.0, 0.0], &many);
        check_wall(&l, &levels, [0.3, -0.2], [1.0, 0.0], &many[4..7]);
        let (xs, ys): (Vec<f64>, Vec<f64>) = many.iter().map(|&v| (v - 1.0, 0.5 * v)).unzip();
        check_plane(&l, &levels, true, 0.0, &xs, &ys);
        check_plane(&l, &levels, false, 2.6, &xs, &ys);
        let mut terms = Vec::new();
        l.wall_terms([0.0, 0.0], [1.0, 0.0], &l.all_lights, &levels, &mut terms);
        let [mut r, mut g, mut b] = buffers(z.len());
        l.wall_irradiance_rows(&terms, l.ambient, &padded(&z), [&mut r, &mut g, &mut b]);
        let light_1 = 0.5 * 4.0 * 0.5 / (25.0f64 + 0.25).powf(1.5);
        assert!((r[3] - (0.1 + 1.0 + light_1)).abs() < 1e-6, "{}", r[3]);

        // The floor: light 0 straight above (1, 0) at 2.5 m gives
        // 0.1 + 2.5 / 2.5^3 = 0.26 in red, plus light 1's share.
        let (x, y) = ([1.0, 2.0, -3.0], [0.0, 1.5, 0.25]);
        check_plane(&l, &levels, true, 0.0, &x, &y);
        let mut terms = Vec::new();
        l.plane_terms(0.0, true, &l.all_lights, &levels, [0.0, 0.0], &mut terms);
        let [mut r, mut g, mut b] = buffers(x.len());
        l.plane_irradiance_rows(
            &terms,
            l.ambient,
            &padded(&x),
            &padded(&y),
            [&mut r, &mut g, &mut b],
        );
        let light_1 = 0.5 * 0.5 * 2.0 / (9.0f64 + 9.0 + 4.0).powf(1.5);
        assert!((r[0] - (0.26 + light_1)).abs() < 1e-6, "{}", r[0]);

        // No lights: the ambient light exactly.
        let [mut a, mut b, mut c] = buffers(z.len());
        l.wall_irradiance_rows(&[], l.ambient, &padded(&z), [&mut a, &mut b, &mut c]);
        assert!(a.iter().all(|&v| v == 0.1) && c.iter().all(|&v| v == 0.05));
    }

    #[test]
    fn row_lighting_keeps_its_precision_near_lights_and_far_away() {
        let levels = [1.0, 1.0, 1.0];
        let mut l = lighting();
        // A lamp 5 cm from a wall at 2.43 m, and rows a centimetre apart
        // around it: `f32` heights alone (7e-8 m of rounding at 2.4 m) would
        // be off by over 1e-6 here.
        l.lights[2] = PointLight {
            position: [0.05, 0.0, 2.43],
            power: [0.2, 0.2, 0.2],
        };
        let z: Vec<f64> = (0..20).map(|i| 2.33 + 0.01 * i as f64).collect();
        check_wall(&l, &levels, [0.0, 0.0], [1.0, 0.0], &z);
        // The same wall 10 km from the origin.
        let mut far = l.clone();
        for light in &mut far.lights {
            light.position[0] += 1e4;
            light.position[1] -= 1e4;
        }
        check_wall(&far, &levels, [1e4, -1e4], [1.0, 0.0], &z);
        // A ceiling at 2.5 m seen along a row of points out to 120 m, with a
        // lamp 10 cm below it near the far end: positions taken relative to
        // the first point in `f32` alone would be off by 3e-5 there.
        l.lights[2] = PointLight {
            position: [100.35, 0.02, 2.4],
            power: [0.2, 0.2, 0.2],
        };
        let x: Vec<f64> = (0..24)
            .map(|i| 0.7 + 5.0 * i as f64 + 0.013 * (i % 7) as f64)
            .collect();
        let mut x = x;
        x.extend([100.3, 100.31, 100.4, 100.33]);
        let y: Vec<f64> = x.iter().map(|&xi| 0.001 * xi).collect();
        check_plane(&l, &levels, false, 2.5, &x, &y);
        // And 10 km from the origin.
        let mut far = l.clone();
        for light in &mut far.lights {
            light.position[0] += 1e4;
            light.position[1] -= 1e4;
        }
        let xf: Vec<f64> = x.iter().map(|v| v + 1e4).collect();
        let yf: Vec<f64> = y.iter().map(|v| v - 1e4).collect();
        check_plane(&far, &levels, false, 2.5, &xf, &yf);
    }
}
