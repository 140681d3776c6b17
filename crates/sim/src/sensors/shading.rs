//! Surface appearance for the camera: materials and textures in linear
//! light, lights, and the sRGB transfer function.
//!
//! All shading is done in linear light: the world's sRGB colours are decoded
//! (IEC 61966-2-1) to linear reflectances and light colours, multiplied and
//! summed there, and the result is encoded back to sRGB 8-bit only at the end,
//! rounding to the nearest code.

use crate::SimError;
use crate::geometry::{RoomIndex, View};
use worlds::{Srgb, StripeDirection, Texture, World};

/// sRGB code (0..255) to linear light (0..1), exactly per IEC 61966-2-1.
pub fn srgb_to_linear(code: u8) -> f64 {
    let c = code as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light (0..1, clamped) to the nearest sRGB code.
pub fn linear_to_srgb(value: f64) -> u8 {
    let v = value.clamp(0.0, 1.0);
    let c = if v <= 0.0031308 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (c * 255.0).round() as u8
}

/// A fast, exact sRGB encoder: for each of `TABLE` even bins of linear
/// light, the code at its start and the threshold (in linear light) above
/// which the next code begins.
///
/// The code of a value is the number of thresholds at or below it. No bin
/// holds more than one threshold (bins are `1 / 4096` wide; the closest
/// thresholds, near black, are `1 / (255 * 12.92)`, about `1 / 3295`, apart;
/// [`SrgbEncoder::new`] checks it), so a value's code is its bin's code plus
/// one if it is at or above the next threshold: one look-up and one
/// comparison, no loop to mispredict.
#[derive(Clone, Debug)]
pub struct SrgbEncoder {
    /// The code of the start `i / TABLE` of each bin.
    coarse: Box<[u8; TABLE]>,
    /// The threshold above each code: the linear value at which it gives
    /// way to the next (above 1 for code 255, never reached). Indexed by
    /// code rather than by bin, so the tables take 6 KiB of the cache, not
    /// 36.
    upper: Box<[f64; 256]>,
}

const TABLE: usize = 4096;

impl SrgbEncoder {
    /// Build the tables.
    pub fn new() -> Self {
        let decode_continuous = |c: f64| {
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        let upper: Box<[f64; 256]> = Box::new(std::array::from_fn(|k| {
            decode_continuous((k as f64 + 0.5) / 255.0)
        }));
        let coarse: Box<[u8; TABLE]> = Box::new(std::array::from_fn(|i| {
            let start = i as f64 / TABLE as f64;
            let end = (i + 1) as f64 / TABLE as f64;
            let code = upper.partition_point(|&u| u <= start);
            // At most one threshold in the bin, as the look-up assumes.
            let inside = upper.partition_point(|&u| u < end) - code;
            assert!(inside <= 1, "sRGB bin {i} holds {inside} thresholds");
            code as u8
        }));
        Self { coarse, upper }
    }

    /// Same as [`linear_to_srgb`], faster (values exactly on a threshold
    /// between two codes, where rounding `powf` may differ in the last bit,
    /// take the upper code). NaN encodes as 0.
    #[inline]
    pub fn encode(&self, value: f64) -> u8 {
        // NaN encodes as 0 (`clamp` would keep it).
        let v = if value.is_nan() {
            0.0
        } else {
            value.clamp(0.0, 1.0)
        };
        // `v * TABLE` is exact (a power of two), so the bin starts at or below `v`.
        let bin = ((v * TABLE as f64) as u32).min(TABLE as u32 - 1);
        let code = self.coarse[bin as usize];
        code + u8::from(v >= self.upper[code as usize])
    }

    /// [`SrgbEncoder::encode`] of each of `values`, into `codes` (as long),
    /// bit for bit: the clamping and the bins of a block of values first, in
    /// a loop the compiler vectorises, then the look-ups.
    #[inline(always)]
    pub fn encode_all(&self, values: &[f64], codes: &mut [u8]) {
        const BLOCK: usize = 64;
        let codes = &mut codes[..values.len()];
        for (values, codes) in values.chunks(BLOCK).zip(codes.chunks_mut(BLOCK)) {
            let mut clamped = [0f64; BLOCK];
            let mut bins = [0u32; BLOCK];
            for ((c, b), &value) in clamped.iter_mut().zip(&mut bins).zip(values) {
                // `max` gives 0 for NaN, as `encode` does (`clamp` would keep
                // the NaN); otherwise this is `clamp(0, 1)`.
                #[allow(clippy::manual_clamp)]
                let v = value.max(0.0).min(1.0);
                *c = v;
                // SAFETY: `v` is in 0..=1, so `v * TABLE` is in 0..=TABLE,
                // representable as an `i32` (and not NaN).
                let bin = unsafe { (v * TABLE as f64).to_int_unchecked::<i32>() };
                *b = bin.min(TABLE as i32 - 1) as u32;
            }
            for ((code, &v), &bin) in codes.iter_mut().zip(&clamped).zip(&bins) {
                let c = self.coarse[bin as usize];
                *code = c + u8::from(v >= self.upper[c as usize]);
            }
        }
    }
}

impl Default for SrgbEncoder {
    fn default() -> Self {
        Self::new()
    }
}

/// A material's appearance in linear light.
#[derive(Clone, Debug)]
pub struct Appearance {
    /// Base reflectance per channel, linear.
    pub base: [f64; 3],
    /// The pattern.
    pub pattern: Pattern,
    /// For value noise, its lattice values precomputed over the box of
    /// surface coordinates the world can show (see [`Appearance::tabulate_noise`]);
    /// exactly the values [`value_noise`] hashes, looked up instead.
    lattice: Option<LatticeTable>,
    /// For value noise, `1 / scale`: surface coordinates are multiplied by
    /// it (a division per pixel was a tenth of the texturing).
    inverse_scale: f64,
}

/// The lattice values of one value-noise texture at the integer points
/// `ix0..ix0 + nx` by `iy0..iy0 + ny`, row-major by `iy`.
#[derive(Clone, Debug)]
struct LatticeTable {
    ix0: i64,
    iy0: i64,
    nx: usize,
    ny: usize,
    values: Vec<f64>,
}

/// Most lattice points a table may hold (32 MiB of `f64`).
const LATTICE_TABLE_MAX: usize = 1 << 22;

impl LatticeTable {
    /// The value noise at `(x, y)` in lattice units, bit-identical to
    /// [`value_noise`]: table look-ups inside the box, hashes outside it.
    #[inline(always)]
    fn noise(&self, x: f64, y: f64, seed: u64) -> f64 {
        let (fx, fy) = (x.floor(), y.floor());
        let (ix, iy) = (fx as i64, fy as i64);
        let (jx, jy) = (ix.wrapping_sub(self.ix0), iy.wrapping_sub(self.iy0));
        if !(jx >= 0 && jy >= 0 && (jx as usize) + 1 < self.nx && (jy as usize) + 1 < self.ny) {
            return value_noise(x, y, seed);
        }
        let k = jy as usize * self.nx + jx as usize;
        let (a, b) = (self.values[k], self.values[k + 1]);
        let (c, d) = (self.values[k + self.nx], self.values[k + self.nx + 1]);
        let (tx, ty) = (smoothstep(x - fx), smoothstep(y - fy));
        let top = a + (b - a) * tx;
        let bottom = c + (d - c) * tx;
        top + (bottom - top) * ty
    }

    /// [`LatticeTable::noise`] along the line `x` (in lattice units), for
    /// one `y` after another: what depends on `x` alone is computed once, and
    /// the two rows of the lattice a point lies between are kept for the
    /// next point between the same two.
    #[inline(always)]
    fn column(&self, x: f64, seed: u64) -> LatticeColumn<'_> {
        let fx = x.floor();
        let jx = (fx as i64).wrapping_sub(self.ix0);
        LatticeColumn {
            table: self,
            x,
            seed,
            inside: jx >= 0 && (jx as usize) + 1 < self.nx,
            jx: jx as usize,
            tx: smoothstep(x - fx),
            rows: (i64::MIN, 0.0, 0.0),
        }
    }
}

/// [`LatticeTable::column`]: the value noise up one line of constant `x`.
struct LatticeColumn<'a> {
    table: &'a LatticeTable,
    x: f64,
    seed: u64,
    /// Whether `x` is inside the table's box.
    inside: bool,
    /// The lattice column left of `x`, in the table.
    jx: usize,
    /// The smoothed fraction of `x`.
    tx: f64,
    /// The last lattice row used, and the values interpolated along `x` on
    /// it and on the next row.
    rows: (i64, f64, f64),
}

impl LatticeColumn<'_> {
    /// [`LatticeTable::noise`] at `(x, y)`, bit for bit.
    #[inline(always)]
    fn noise(&mut self, y: f64) -> f64 {
        let fy = y.floor();
        let jy = (fy as i64).wrapping_sub(self.table.iy0);
        if !(self.inside && jy >= 0 && (jy as usize) + 1 < self.table.ny) {
            return value_noise(self.x, y, self.seed);
        }
        if jy != self.rows.0 {
            let (values, nx) = (&self.table.values, self.table.nx);
            let k = jy as usize * nx + self.jx;
            let (a, b) = (values[k], values[k + 1]);
            let (c, d) = (values[k + nx], values[k + nx + 1]);
            let tx = self.tx;
            self.rows = (jy, a + (b - a) * tx, c + (d - c) * tx);
        }
        let (_, top, bottom) = self.rows;
        top + (bottom - top) * smoothstep(y - fy)
    }
}

/// A texture with its colours in linear light.
#[derive(Clone, Debug)]
pub enum Pattern {
    /// The base reflectance everywhere.
    Plain,
    /// Stripes: `(period, width, reflectance, vertical)`, metres.
    Stripes(f64, f64, [f64; 3], bool),
    /// Checks: `(size, reflectance)`, metres.
    Checks(f64, [f64; 3]),
    /// Value noise: `(scale, amplitude, seed)`.
    Noise(f64, f64, u64),
    /// Poster: `(offset, elevation, width, height, reflectance)`, metres.
    Poster(f64, f64, f64, f64, [f64; 3]),
}

/// Linear light of an sRGB colour.
pub fn linear(colour: Srgb) -> [f64; 3] {
    colour.0.map(srgb_to_linear)
}

impl Appearance {
    /// The appearance of a world material.
    pub fn of(material: &worlds::Material) -> Result<Self, SimError> {
        let entity = || format!("material {:?}", material.name);
        let check = |quantity: &'static str, value: f64, ok: bool, expected: &'static str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(SimError::InvalidGeometry {
                    entity: entity(),
                    quantity,
                    value,
                    expected,
                })
            }
        };
        let pattern = match &material.texture {
            Texture::Plain => Pattern::Plain,
            Texture::Stripes {
                period,
                width,
                colour,
                direction,
            } => {
                check(
                    "texture.period",
                    *period,
                    *period > 0.0,
                    "a finite number > 0",
                )?;
                check(
                    "texture.width",
                    *width,
                    *width >= 0.0,
                    "a finite number >= 0",
                )?;
                Pattern::Stripes(
                    *period,
                    *width,
                    linear(*colour),
                    *direction == StripeDirection::Vertical,
                )
            }
            Texture::Checks { size, colour } => {
                check("texture.size", *size, *size > 0.0, "a finite number > 0")?;
                Pattern::Checks(*size, linear(*colour))
            }
            Texture::Noise {
                scale,
                amplitude,
                seed,
            } => {
                check("texture.scale", *scale, *scale > 0.0, "a finite number > 0")?;
                check(
                    "texture.amplitude",
                    *amplitude,
                    (0.0..=1.0).contains(amplitude),
                    "a number in 0..1",
                )?;
                Pattern::Noise(*scale, *amplitude, *seed)
            }
            Texture::Poster {
                offset,
                elevation,
                width,
                height,
                colour,
            } => {
                for (q, v) in [
                    ("texture.offset", *offset),
                    ("texture.elevation", *elevation),
                    ("texture.width", *width),
                    ("texture.height", *height),
                ] {
                    check(q, v, true, "a finite number")?;
                }
                Pattern::Poster(*offset, *elevation, *width, *height, linear(*colour))
            }
        };
        let inverse_scale = match pattern {
            Pattern::Noise(scale, ..) => 1.0 / scale,
            _ => 1.0,
        };
        Ok(Self {
            base: linear(material.colour),
            pattern,
            lattice: None,
            inverse_scale,
        })
    }

    /// A plain appearance (people's clothing).
    pub fn plain(colour: Srgb) -> Self {
        Self {
            base: linear(colour),
            pattern: Pattern::Plain,
            lattice: None,
            inverse_scale: 1.0,
        }
    }

    /// For a value-noise texture, precompute its lattice values wherever
    /// both surface coordinates lie in `lo..hi` metres (a speed-up only:
    /// [`Appearance::reflectance`] gives the same bits with or without it).
    /// Does nothing for other patterns, or when the box would need more than
    /// 2^22 lattice points.
    pub fn tabulate_noise(&mut self, lo: f64, hi: f64) {
        let Pattern::Noise(scale, _, seed) = self.pattern else {
            return;
        };
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return;
        }
        let i0 = (lo / scale).floor() - 1.0;
        let i1 = (hi / scale).floor() + 2.0;
        let n = i1 - i0 + 1.0;
        if !(n >= 2.0 && n * n <= LATTICE_TABLE_MAX as f64) {
            return;
        }
        let (i0, n) = (i0 as i64, n as usize);
        let mut values = Vec::with_capacity(n * n);
        for jy in 0..n as i64 {
            for jx in 0..n as i64 {
                values.push(lattice(i0 + jx, i0 + jy, seed));
            }
        }
        self.lattice = Some(LatticeTable {
            ix0: i0,
            iy0: i0,
            nx: n,
            ny: n,
            values,
        });
    }

    /// The reflectance of value noise `n` (in 0..1) of `amplitude`: the
    /// base times `1 + amplitude * (2 n - 1)`.
    #[inline(always)]
    fn noise_shade(&self, amplitude: f64, n: f64) -> [f64; 3] {
        let k = 1.0 + amplitude * (2.0 * n - 1.0);
        self.base.map(|b| b * k)
    }

    /// [`Appearance::reflectance`] at `(u, v[i])` for each `i` (a run of
    /// heights up one vertical line of a wall), into `out`, bit for bit; the
    /// pattern is matched once and what depends on `u` alone is computed once.
    #[inline(always)]
    pub fn reflectance_column(&self, u: f64, v: &[f64], out: &mut [[f64; 3]]) {
        let out = &mut out[..v.len()];
        match &self.pattern {
            Pattern::Plain => out.fill(self.base),
            Pattern::Stripes(_, _, _, true) => out.fill(self.reflectance(u, 0.0)),
            Pattern::Noise(_, amplitude, seed) => {
                let inverse = self.inverse_scale;
                let x = u * inverse;
                let shade = |n: f64| self.noise_shade(*amplitude, n);
                match &self.lattice {
                    Some(table) => {
                        let mut column = table.column(x, *seed);
                        for (o, &vi) in out.iter_mut().zip(v) {
                            *o = shade(column.noise(vi * inverse));
                        }
                    }
                    None => {
                        for (o, &vi) in out.iter_mut().zip(v) {
                            *o = shade(value_noise(x, vi * inverse, *seed));
                        }
                    }
                }
            }
            _ => {
                for (o, &vi) in out.iter_mut().zip(v) {
                    *o = self.reflectance(u, vi);
                }
            }
        }
    }

    /// The reflectance at surface coordinates `(u, v)`, in metres: `u` along
    /// the surface, `v` up it (on floors and ceilings, plan `x` and `y`).
    ///
    /// - stripes: the stripe colour where `coord mod period < width`, `coord`
    ///   being `u` for vertical stripes and `v` for horizontal ones;
    /// - checks: the second colour where `floor(u / size) + floor(v / size)` is odd;
    /// - noise: the base times `1 + amplitude * (2 n - 1)`, `n` in 0..1 a
    ///   smoothly interpolated lattice value noise of period `scale` (of
    ///   `u / scale` and `v / scale`, computed as products with `1 / scale`);
    /// - poster: its colour inside `offset..offset + width` by
    ///   `elevation..elevation + height`.
    #[inline(always)]
    pub fn reflectance(&self, u: f64, v: f64) -> [f64; 3] {
        match &self.pattern {
            Pattern::Plain => self.base,
            Pattern::Stripes(period, width, colour, vertical) => {
                let c = if *vertical { u } else { v };
                if c.rem_euclid(*period) < *width {
                    *colour
                } else {
                    self.base
                }
            }
            Pattern::Checks(size, colour) => {
                let parity = ((u / size).floor() as i64 + (v / size).floor() as i64).rem_euclid(2);
                if parity == 1 { *colour } else { self.base }
            }
            Pattern::Noise(_, amplitude, seed) => {
                let (x, y) = (u * self.inverse_scale, v * self.inverse_scale);
                let n = match &self.lattice {
                    Some(table) => table.noise(x, y, *seed),
                    None => value_noise(x, y, *seed),
                };
                self.noise_shade(*amplitude, n)
            }
            Pattern::Poster(offset, elevation, width, height, colour) => {
                if u >= *offset && u <= offset + width && v >= *elevation && v <= elevation + height
                {
                    *colour
                } else {
                    self.base
                }
            }
        }
    }
}

/// A hash of 64 bits (splitmix64's finaliser).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

fn lattice(ix: i64, iy: i64, seed: u64) -> f64 {
    let h =
        mix64(seed ^ mix64((ix as u64).wrapping_mul(0x9e37_79b9) ^ (iy as u64).rotate_left(32)));
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// The smoothstep `3 t^2 - 2 t^3` of `t` in 0..1, as `t * t * (3 - 2 t)`.
#[inline(always)]
fn smoothstep(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

/// Value noise in 0..1: lattice values at integer points, smoothstep-interpolated.
pub fn value_noise(x: f64, y: f64, seed: u64) -> f64 {
    let (fx, fy) = (x.floor(), y.floor());
    let (ix, iy) = (fx as i64, fy as i64);
    let (tx, ty) = (smoothstep(x - fx), smoothstep(y - fy));
    let a = lattice(ix, iy, seed);
    let b = lattice(ix + 1, iy, seed);
    let c = lattice(ix, iy + 1, seed);
    let d = lattice(ix + 1, iy + 1, seed);
    let top = a + (b - a) * tx;
    let bottom = c + (d - c) * tx;
    top + (bottom - top) * ty
}

/// A point light in linear light.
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
        let lights: Vec<PointLight> = world
            .lights
            .iter()
            .map(|l| PointLight {
                position: l.position,
                power: linear(l.colour).map(|c| c * l.intensity),
            })
            .collect();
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
                        front > 0.0 && visible_from(&samples, l)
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
        Self {
            ambient,
            lights,
            segment_lights,
            circle_lights,
            room_lights,
            all_lights,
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
    /// and the share from there by [`falloff`] (relative error below 2e-7).
    /// The shares are summed in `f32` and the sum added to the ambient light
    /// in `f64`, so with no light in `terms` the result is the ambient
    /// exactly. Shares near a light (squared distance at most 1e-12 m²) are
    /// left out, as in [`Lighting::irradiance`].
    #[inline(always)]
    pub fn wall_irradiance_rows(&self, terms: &[WallTerm], z: &[f64], e: [&mut [f64]; 3]) {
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
            self.wall_block::<LANES>(terms, z, [er, eg, eb]);
        }
        if !z_tail.is_empty() {
            self.wall_block::<ROW_BLOCK>(terms, z_tail, [er_tail, eg_tail, eb_tail]);
        }
    }

    /// [`Lighting::wall_irradiance_rows`] of one block of `N` rows.
    #[inline(always)]
    fn wall_block<const N: usize>(&self, terms: &[WallTerm], z: &[f64], e: [&mut [f64]; 3]) {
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
        add_to_ambient(self.ambient, &sums, e);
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
            self.plane_block::<LANES>(terms, x, y, [er, eg, eb]);
        }
        if !x_tail.is_empty() {
            self.plane_block::<ROW_BLOCK>(terms, x_tail, y_tail, [er_tail, eg_tail, eb_tail]);
        }
    }

    /// [`Lighting::plane_irradiance_rows`] of one block of `N` points.
    #[inline(always)]
    fn plane_block<const N: usize>(
        &self,
        terms: &[PlaneTerm],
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
        add_to_ambient(self.ambient, &sums, e);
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

/// Rows the row kernels light at once where they can, one `f32` lane each.
const LANES: usize = 8;

/// The row kernels' ([`Lighting::wall_irradiance_rows`],
/// [`Lighting::plane_irradiance_rows`]) inputs and outputs are whole blocks
/// of this many rows: they light [`LANES`] rows at once, then the last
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
    fn encoder_matches_the_transfer_function() {
        let encoder = SrgbEncoder::new();
        // A dense sweep of linear light, each value checked against the
        // IEC 61966-2-1 formula (`linear_to_srgb`, computed with `powf`).
        for i in 0..=200_000 {
            let v = i as f64 / 200_000.0;
            assert_eq!(encoder.encode(v), linear_to_srgb(v), "at {v}");
        }
        // Hand values: 0.5 linear is sRGB 0.7354 -> 187.5 ... rounds to 188;
        // 0.0031308 linear is 0.0404 sRGB -> 10.31 -> 10.
        assert_eq!(encoder.encode(0.5), 188);
        assert_eq!(encoder.encode(0.003_130_8), 10);
        assert_eq!(encoder.encode(-1.0), 0);
        assert_eq!(encoder.encode(2.0), 255);
        assert_eq!(encoder.encode(f64::NAN), 0);
        // Either side of the threshold between codes 0 and 1: 0.5 / 255 sRGB
        // is 0.5 / 255 / 12.92 = 1.517_63e-4 linear.
        assert_eq!(encoder.encode(1.5176e-4), 0);
        assert_eq!(encoder.encode(1.5177e-4), 1);
        // The block encoder agrees with the single one everywhere, including
        // out of range, NaN and both zeros, over more than one block.
        let values: Vec<f64> = (0..=20_000)
            .map(|i| i as f64 / 20_000.0)
            .chain([
                -1.0,
                -0.0,
                0.0,
                1.0,
                2.0,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ])
            .collect();
        let mut codes = vec![0u8; values.len()];
        encoder.encode_all(&values, &mut codes);
        for (&v, &code) in values.iter().zip(&codes) {
            assert_eq!(code, encoder.encode(v), "at {v}");
        }
    }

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

    #[test]
    fn a_column_of_reflectances_is_the_reflectance_of_each_point() {
        // Every pattern, noise with and without its lattice table, heights
        // that go down, back up and jump across lattice rows, and points
        // outside the table's box on either axis: bit for bit.
        let textures = [
            r##"{ kind = "noise", scale = 0.3, amplitude = 0.1, seed = 5 }"##,
            r##"{ kind = "noise", scale = 1.0, amplitude = 0.5, seed = 9 }"##,
            r##"{ kind = "stripes", period = 2.0, width = 1.1, colour = "#8d949b" }"##,
            r##"{ kind = "stripes", period = 0.5, width = 0.2, colour = "#8d949b", direction = "horizontal" }"##,
            r##"{ kind = "checks", size = 0.15, colour = "#7aa6c2" }"##,
            r##"{ kind = "poster", offset = 0.5, elevation = 1.0, width = 2.0, height = 1.2, colour = "#b5542d" }"##,
            r##"{ kind = "plain" }"##,
        ];
        let v: Vec<f64> = (0..60)
            .map(|i| 2.6 - 0.047 * i as f64)
            .chain([0.4, 0.41, 1.9, -0.2, -7.5, 3.3, 14.0, 0.0])
            .collect();
        for texture in textures {
            let material: worlds::Material = toml::from_str(&format!(
                "name = \"m\"\ncolour = \"#d8d4c8\"\ntexture = {texture}"
            ))
            .expect("test material parses");
            let plain = Appearance::of(&material).unwrap();
            let mut tabled = plain.clone();
            tabled.tabulate_noise(-1.0, 5.0);
            assert_eq!(
                tabled.lattice.is_some(),
                texture.contains("noise"),
                "{texture}"
            );
            for appearance in [&plain, &tabled] {
                for u in [0.05, 0.77, 3.1, 4.9, -3.0, 12.5] {
                    let mut out = vec![[0.0; 3]; v.len()];
                    appearance.reflectance_column(u, &v, &mut out);
                    for (o, &vi) in out.iter().zip(&v) {
                        let want = appearance.reflectance(u, vi);
                        assert_eq!(
                            o.map(f64::to_bits),
                            want.map(f64::to_bits),
                            "{texture} at ({u}, {vi})"
                        );
                    }
                }
            }
        }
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
        l.wall_irradiance_rows(&terms, &padded(z), [&mut r, &mut g, &mut b]);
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
        l.plane_irradiance_rows(&terms, &padded(x), &padded(y), [&mut r, &mut g, &mut b]);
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
        l.wall_irradiance_rows(&terms, &padded(&z), [&mut r, &mut g, &mut b]);
        let light_1 = 0.5 * 4.0 * 0.5 / (25.0f64 + 0.25).powf(1.5);
        assert!((r[3] - (0.1 + 1.0 + light_1)).abs() < 1e-6, "{}", r[3]);

        // The floor: light 0 straight above (1, 0) at 2.5 m gives
        // 0.1 + 2.5 / 2.5^3 = 0.26 in red, plus light 1's share.
        let (x, y) = ([1.0, 2.0, -3.0], [0.0, 1.5, 0.25]);
        check_plane(&l, &levels, true, 0.0, &x, &y);
        let mut terms = Vec::new();
        l.plane_terms(0.0, true, &l.all_lights, &levels, [0.0, 0.0], &mut terms);
        let [mut r, mut g, mut b] = buffers(x.len());
        l.plane_irradiance_rows(&terms, &padded(&x), &padded(&y), [&mut r, &mut g, &mut b]);
        let light_1 = 0.5 * 0.5 * 2.0 / (9.0f64 + 9.0 + 4.0).powf(1.5);
        assert!((r[0] - (0.26 + light_1)).abs() < 1e-6, "{}", r[0]);

        // No lights: the ambient light exactly.
        let [mut a, mut b, mut c] = buffers(z.len());
        l.wall_irradiance_rows(&[], &padded(&z), [&mut a, &mut b, &mut c]);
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
