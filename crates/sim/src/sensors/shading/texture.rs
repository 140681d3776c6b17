//! Materials and textures in linear light: a surface's reflectance at any
//! point of it ([`Appearance`]), plain, striped, checked, value noise or
//! with a poster.

use super::srgb::linear;
use worlds::{Srgb, StripeDirection, Texture};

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

impl Appearance {
    /// The appearance of a valid world's material (validation checked its
    /// texture's numbers: every length within
    /// [`worlds::ranges::TEXTURE_LENGTH`], so positive, and the noise
    /// amplitude in 0..1).
    pub fn of(material: &worlds::Material) -> Self {
        let pattern = match &material.texture {
            Texture::Plain => Pattern::Plain,
            Texture::Stripes {
                period,
                width,
                colour,
                direction,
            } => Pattern::Stripes(
                *period,
                *width,
                linear(*colour),
                *direction == StripeDirection::Vertical,
            ),
            Texture::Checks { size, colour } => Pattern::Checks(*size, linear(*colour)),
            Texture::Noise {
                scale,
                amplitude,
                seed,
            } => Pattern::Noise(*scale, *amplitude, *seed),
            Texture::Poster {
                offset,
                elevation,
                width,
                height,
                colour,
            } => Pattern::Poster(*offset, *elevation, *width, *height, linear(*colour)),
        };
        let inverse_scale = match pattern {
            Pattern::Noise(scale, ..) => 1.0 / scale,
            _ => 1.0,
        };
        Self {
            base: linear(material.colour),
            pattern,
            lattice: None,
            inverse_scale,
        }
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
#[cfg(test)]
mod tests {
    use super::*;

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
            let plain = Appearance::of(&material);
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
}
