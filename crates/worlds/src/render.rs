//! Floor-plan pictures of a world, drawn with tiny-skia.
//!
//! [`render_plan`] draws, bottom to top: the room floors in their floor
//! materials' base colours, the location grid (dashed, each cell labelled
//! `column,row`), the walls at their thickness with their material's colour
//! and pattern shown along the middle (posters as coloured bars, stripes and
//! checks as dashes), doors (a closed door as a filled leaf across the gap, an
//! open door as a gap with its leaf swung open and a dashed arc), furniture in
//! its material's colour, lights (a yellow sun symbol), each route with arrows
//! giving its direction and a triangle at its start, the optional overlays of
//! [`RenderOptions`] (a driven path and stop positions), room names, the world's
//! name as a title and a scale bar.
//!
//! Text uses Noto Sans, embedded in the binary through the `notosans` crate,
//! so rendering needs no system fonts.
//!
//! ```
//! let world = worlds::builtin::get("duckett-a").unwrap();
//! let pixmap = worlds::render::render_plan(&world, &worlds::render::RenderOptions::default()).unwrap();
//! assert!(pixmap.width() >= 1000);
//! let png = worlds::render::encode_png(&pixmap).unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use thiserror::Error;
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, Path, PathBuilder, Pixmap, PremultipliedColorU8,
    Stroke, StrokeDash, Transform,
};

use crate::model::{Point, Route, Shape, Srgb, Texture, World};
use crate::plan::Plan;

/// Picture width the automatic scale aims for, in pixels (the plan itself,
/// without margins).
const TARGET_PLAN_PIXELS: f64 = 1200.0;
/// Smallest automatic scale, in pixels per metre (a cap for huge worlds).
const MIN_AUTO_SCALE: f64 = 4.0;
/// Largest automatic scale, in pixels per metre (a small world is not blown up further).
const MAX_AUTO_SCALE: f64 = 100.0;
/// Largest picture side accepted, in pixels.
const MAX_PIXELS: u32 = 8192;
/// Blank border around the plan, in pixels.
const MARGIN: f32 = 40.0;
/// Room for the title above the plan, in pixels.
const TITLE_HEIGHT: f32 = 64.0;
/// Room for the scale bar and legend below the plan, in pixels.
const FOOTER_HEIGHT: f32 = 56.0;
/// Spacing of direction arrows along a route, in pixels.
const ARROW_SPACING: f32 = 90.0;

/// How to draw a plan.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderOptions {
    /// Scale in pixels per metre. `None` (the default) picks one so the plan
    /// is about 1200 pixels across its longer side (the picture, with
    /// margins, about 1000–1600 pixels wide), never more than 100 and never
    /// less than 4 pixels per metre.
    pub pixels_per_metre: Option<f64>,
    /// A driven path to draw over the plan, `[x, y]` in metres (e.g. a
    /// simulated run's ground truth). Empty by default.
    pub path: Vec<[f64; 2]>,
    /// Stop positions to mark over the plan, `[x, y]` in metres (e.g. where
    /// the robot stopped to scan). Empty by default.
    pub stops: Vec<[f64; 2]>,
}

/// Why a plan could not be drawn.
#[derive(Debug, Error, PartialEq)]
pub enum RenderError {
    /// The world has nothing with a position to draw.
    #[error("world {world:?} has no walls, rooms or furniture to draw")]
    Empty {
        /// The world's name.
        world: String,
    },
    /// A coordinate or size is NaN or infinite.
    #[error("{entity} has a non-finite coordinate or size ({value})")]
    NonFinite {
        /// The entity, e.g. `wall 3` or `room "kitchen"`.
        entity: String,
        /// The offending value.
        value: f64,
    },
    /// The scale asked for is not a positive finite number.
    #[error("pixels per metre must be positive and finite, not {0}")]
    BadScale(f64),
    /// The picture would be too large.
    #[error(
        "the picture would be {width} x {height} pixels, more than {MAX_PIXELS} on a side; lower pixels_per_metre (now {pixels_per_metre})"
    )]
    TooLarge {
        /// Width asked for, in pixels.
        width: u64,
        /// Height asked for, in pixels.
        height: u64,
        /// The scale that gave that size, in pixels per metre.
        pixels_per_metre: f64,
    },
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Encode(String),
}

/// Encode a drawn plan as PNG bytes.
pub fn encode_png(pixmap: &Pixmap) -> Result<Vec<u8>, RenderError> {
    pixmap
        .encode_png()
        .map_err(|error| RenderError::Encode(error.to_string()))
}

/// Draw `world` and encode the picture as PNG bytes.
pub fn render_png(world: &World, options: &RenderOptions) -> Result<Vec<u8>, RenderError> {
    encode_png(&render_plan(world, options)?)
}

/// The mapping from plan metres to picture pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanTransform {
    /// Scale, in pixels per metre.
    pub pixels_per_metre: f64,
    /// The plan point drawn at the plan area's top-left corner, `[x, y]` in metres.
    pub top_left: Point,
    /// Pixel position of the plan area's top-left corner.
    pub offset: [f32; 2],
}

impl PlanTransform {
    /// The pixel position (x right, y down) of a plan point in metres.
    pub fn to_pixel(&self, p: Point) -> (f32, f32) {
        (
            self.offset[0] + ((p[0] - self.top_left[0]) * self.pixels_per_metre) as f32,
            self.offset[1] + ((self.top_left[1] - p[1]) * self.pixels_per_metre) as f32,
        )
    }
}

/// The transform [`render_plan`] uses for `world` with `options`, and the
/// picture's size in pixels.
pub fn plan_transform(
    world: &World,
    options: &RenderOptions,
) -> Result<(PlanTransform, u32, u32), RenderError> {
    let (min, max) = bounds(world, options)?;
    let extent = [(max[0] - min[0]).max(1.0), (max[1] - min[1]).max(1.0)];
    let ppm = match options.pixels_per_metre {
        Some(ppm) if ppm.is_finite() && ppm > 0.0 => ppm,
        Some(ppm) => return Err(RenderError::BadScale(ppm)),
        None => {
            (TARGET_PLAN_PIXELS / extent[0].max(extent[1])).clamp(MIN_AUTO_SCALE, MAX_AUTO_SCALE)
        }
    };
    let plan_w = extent[0] * ppm;
    let plan_h = extent[1] * ppm;
    // A very long thin world still gets a picture wide enough for its title.
    let width = (plan_w + 2.0 * MARGIN as f64).max(640.0).ceil();
    let height = (plan_h + (TITLE_HEIGHT + FOOTER_HEIGHT + MARGIN) as f64).ceil();
    if width > MAX_PIXELS as f64 || height > MAX_PIXELS as f64 {
        return Err(RenderError::TooLarge {
            width: width as u64,
            height: height as u64,
            pixels_per_metre: ppm,
        });
    }
    let left = ((width - plan_w) / 2.0) as f32;
    let transform = PlanTransform {
        pixels_per_metre: ppm,
        top_left: [min[0], max[1]],
        offset: [left, TITLE_HEIGHT],
    };
    Ok((transform, width as u32, height as u32))
}

/// Draw the floor plan of `world`.
///
/// The world need not be validated: unknown material names are drawn in a
/// neutral grey, but NaN or infinite coordinates are an error.
pub fn render_plan(world: &World, options: &RenderOptions) -> Result<Pixmap, RenderError> {
    let (transform, width, height) = plan_transform(world, options)?;
    let mut pixmap = Pixmap::new(width, height).ok_or(RenderError::TooLarge {
        width: width as u64,
        height: height as u64,
        pixels_per_metre: transform.pixels_per_metre,
    })?;
    pixmap.fill(Color::WHITE);
    let text = Text::new();
    let mut canvas = Canvas {
        pixmap: &mut pixmap,
        t: transform,
        world,
        plan: Plan::lenient(world),
        text,
    };
    canvas.floors();
    canvas.grid();
    canvas.walls();
    canvas.doors();
    canvas.furniture();
    canvas.lights();
    canvas.people();
    canvas.routes();
    canvas.overlays(options);
    canvas.grid_labels();
    canvas.room_labels();
    canvas.title_and_scale();
    Ok(pixmap)
}

/// A point inside `polygon` suitable for a label: the area centroid if it
/// lies inside, else the middle of the widest horizontal chord through the
/// polygon's vertical middle. `None` for a degenerate polygon.
pub fn interior_point(polygon: &[Point]) -> Option<Point> {
    if polygon.len() < 3 {
        return None;
    }
    let mut area = 0.0;
    let mut cx = 0.0;
    let mut cy = 0.0;
    for i in 0..polygon.len() {
        let a = polygon[i];
        let b = polygon[(i + 1) % polygon.len()];
        let cross = a[0] * b[1] - b[0] * a[1];
        area += cross;
        cx += (a[0] + b[0]) * cross;
        cy += (a[1] + b[1]) * cross;
    }
    if area.abs() < 1e-12 {
        return None;
    }
    let centroid = [cx / (3.0 * area), cy / (3.0 * area)];
    if inside(centroid, polygon) {
        return Some(centroid);
    }
    // Scan a few horizontal lines and take the middle of the widest inside span.
    let (lo, hi) = polygon
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[1]), hi.max(p[1]))
        });
    let mut best: Option<(f64, Point)> = None;
    for k in 1..16 {
        let y = lo + (hi - lo) * k as f64 / 16.0;
        let mut xs: Vec<f64> = Vec::new();
        for i in 0..polygon.len() {
            let a = polygon[i];
            let b = polygon[(i + 1) % polygon.len()];
            if (a[1] <= y) != (b[1] <= y) {
                xs.push(a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]));
            }
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            let span = pair[1] - pair[0];
            if best.is_none_or(|(w, _)| span > w) {
                best = Some((span, [(pair[0] + pair[1]) / 2.0, y]));
            }
        }
    }
    best.map(|(_, p)| p)
}

fn inside(p: Point, polygon: &[Point]) -> bool {
    let mut inside = false;
    let n = polygon.len();
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[j]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

fn check_finite(entity: impl Fn() -> String, values: &[f64]) -> Result<(), RenderError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(RenderError::NonFinite {
            entity: entity(),
            value,
        }),
        None => Ok(()),
    }
}

/// The plan's extent: every wall, room, piece of furniture, light and
/// overlay point, as `(min, max)` corners in metres.
fn bounds(world: &World, options: &RenderOptions) -> Result<(Point, Point), RenderError> {
    let mut min = [f64::INFINITY; 2];
    let mut max = [f64::NEG_INFINITY; 2];
    let mut add = |p: Point, pad: f64| {
        min = [min[0].min(p[0] - pad), min[1].min(p[1] - pad)];
        max = [max[0].max(p[0] + pad), max[1].max(p[1] + pad)];
    };
    for (i, wall) in world.walls.iter().enumerate() {
        check_finite(|| format!("wall {i}"), &[wall.thickness])?;
        for p in &wall.points {
            check_finite(|| format!("wall {i}"), p)?;
            add(*p, wall.thickness / 2.0);
        }
    }
    for room in &world.rooms {
        for p in &room.polygon {
            check_finite(|| format!("room {:?}", room.name), p)?;
            add(*p, 0.0);
        }
    }
    for item in &world.furniture {
        let entity = || format!("furniture {:?}", item.name);
        match &item.shape {
            Shape::Box {
                centre,
                size,
                rotation_deg,
            } => {
                check_finite(
                    entity,
                    &[centre[0], centre[1], size[0], size[1], *rotation_deg],
                )?;
                for corner in box_corners(*centre, *size, *rotation_deg) {
                    add(corner, 0.0);
                }
            }
            Shape::Cylinder { centre, radius } => {
                check_finite(entity, &[centre[0], centre[1], *radius])?;
                add(*centre, *radius);
            }
        }
    }
    for door in &world.doors {
        check_finite(
            || format!("door {:?}", door.name),
            &[door.centre[0], door.centre[1], door.width],
        )?;
    }
    for light in &world.lights {
        check_finite(|| format!("light {:?}", light.name), &light.position)?;
    }
    for person in &world.people {
        for p in &person.path {
            check_finite(|| format!("person {:?}", person.name), p)?;
        }
    }
    for route in &world.routes {
        let points: Vec<Point> = match route {
            Route::WallFollow { start, .. } => vec![start.position],
            Route::Waypoints { points, .. } => points.clone(),
        };
        for p in points {
            check_finite(|| format!("route {:?}", route.name()), &p)?;
        }
    }
    for p in options.path.iter().chain(&options.stops) {
        check_finite(|| "render overlay point".to_string(), p)?;
        add(*p, 0.0);
    }
    if !(min[0].is_finite() && max[0].is_finite()) {
        return Err(RenderError::Empty {
            world: world.name.clone(),
        });
    }
    Ok((min, max))
}

/// Colours the plan uses for its own marks.
mod palette {
    pub const WALL: [u8; 3] = [0x33, 0x33, 0x38];
    pub const GRID: [u8; 3] = [0x55, 0x66, 0x88];
    pub const ROUTE: [u8; 3] = [0xd0, 0x1c, 0x5b];
    /// Colours of the second and later routes, in turn.
    pub const MORE_ROUTES: [[u8; 3]; 3] =
        [[0xe0, 0x7b, 0x00], [0x00, 0x8c, 0x7a], [0x5b, 0x3f, 0xc4]];
    pub const PATH: [u8; 3] = [0x1f, 0x5f, 0xd6];
    pub const STOP: [u8; 3] = [0x7a, 0x1f, 0xa2];
    pub const LIGHT: [u8; 3] = [0xff, 0xc8, 0x1a];
    pub const LIGHT_EDGE: [u8; 3] = [0x8a, 0x66, 0x00];
    pub const TEXT: [u8; 3] = [0x1a, 0x1a, 0x1a];
    pub const UNKNOWN: [u8; 3] = [0xaa, 0xaa, 0xaa];
    pub const PERSON: [u8; 3] = [0x22, 0x22, 0x22];
}

struct Canvas<'a> {
    pixmap: &'a mut Pixmap,
    t: PlanTransform,
    world: &'a World,
    /// The walls cut for their doors by the one rule ([`Plan::lenient`]:
    /// doors that cannot be placed are drawn nowhere).
    plan: Plan,
    text: Text,
}

fn paint(rgb: [u8; 3], alpha: u8) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color_rgba8(rgb[0], rgb[1], rgb[2], alpha);
    paint.anti_alias = true;
    paint
}

fn stroke(width: f32) -> Stroke {
    Stroke {
        width,
        line_cap: LineCap::Butt,
        line_join: LineJoin::Miter,
        ..Stroke::default()
    }
}

fn dashed(width: f32, on: f32, off: f32) -> Stroke {
    Stroke {
        dash: StrokeDash::new(vec![on, off], 0.0),
        ..stroke(width)
    }
}

fn darken(rgb: [u8; 3], factor: f32) -> [u8; 3] {
    rgb.map(|c| (c as f32 * factor) as u8)
}

impl Canvas<'_> {
    fn px(&self, p: Point) -> (f32, f32) {
        self.t.to_pixel(p)
    }

    fn metres(&self, m: f64) -> f32 {
        (m * self.t.pixels_per_metre) as f32
    }

    /// The plan area drawn, `(x_min, x_max, y_min, y_max)` in metres.
    fn plan_extent(&self) -> (f64, f64, f64, f64) {
        let (w, h) = (self.pixmap.width() as f32, self.pixmap.height() as f32);
        let top_left = self.t.top_left;
        let plan_w = (w - 2.0 * self.t.offset[0]) as f64 / self.t.pixels_per_metre;
        let plan_h = (h - TITLE_HEIGHT - FOOTER_HEIGHT - MARGIN) as f64 / self.t.pixels_per_metre;
        (
            top_left[0],
            top_left[0] + plan_w,
            top_left[1] - plan_h,
            top_left[1],
        )
    }

    fn material(&self, name: &str) -> Option<&crate::model::Material> {
        self.world.materials.iter().find(|m| m.name == name)
    }

    fn colour(&self, name: &str) -> [u8; 3] {
        self.material(name).map_or(palette::UNKNOWN, |m| m.colour.0)
    }

    fn polyline(&self, points: &[Point], closed: bool) -> Option<Path> {
        let mut builder = PathBuilder::new();
        for (i, p) in points.iter().enumerate() {
            let (x, y) = self.px(*p);
            if i == 0 {
                builder.move_to(x, y);
            } else {
                builder.line_to(x, y);
            }
        }
        if closed {
            builder.close();
        }
        builder.finish()
    }

    fn fill(&mut self, path: &Path, rgb: [u8; 3], alpha: u8) {
        self.pixmap.fill_path(
            path,
            &paint(rgb, alpha),
            FillRule::EvenOdd,
            Transform::identity(),
            None,
        );
    }

    fn stroke(&mut self, path: &Path, rgb: [u8; 3], alpha: u8, stroke: &Stroke) {
        self.pixmap.stroke_path(
            path,
            &paint(rgb, alpha),
            stroke,
            Transform::identity(),
            None,
        );
    }

    fn circle(&mut self, centre: (f32, f32), radius: f32, rgb: [u8; 3], edge: Option<[u8; 3]>) {
        if let Some(path) = PathBuilder::from_circle(centre.0, centre.1, radius) {
            self.fill(&path, rgb, 255);
            if let Some(edge) = edge {
                self.stroke(&path, edge, 255, &stroke(1.5));
            }
        }
    }

    fn floors(&mut self) {
        for room in &self.world.rooms {
            let colour = self.colour(&room.floor);
            if let Some(path) = self.polyline(&room.polygon, true) {
                self.fill(&path, colour, 255);
            }
        }
    }

    /// The plan's extent `(x0, x1, y0, y1)` and the location grid's
    /// columns and rows over it `(first_col, last_col, first_row,
    /// last_row)`, or `None` when the grid's cell is not a positive number
    /// or too fine to draw usefully (over 40,000 cells).
    #[allow(clippy::type_complexity)]
    fn grid_span(&self) -> Option<((f64, f64, f64, f64), (i64, i64, i64, i64))> {
        let grid = self.world.grid;
        if !(grid.cell_size.is_finite() && grid.cell_size > 0.0) {
            return None;
        }
        let (x0, x1, y0, y1) = self.plan_extent();
        let first_col = ((x0 - grid.origin[0]) / grid.cell_size).floor() as i64;
        let last_col = ((x1 - grid.origin[0]) / grid.cell_size).ceil() as i64;
        let first_row = ((y0 - grid.origin[1]) / grid.cell_size).floor() as i64;
        let last_row = ((y1 - grid.origin[1]) / grid.cell_size).ceil() as i64;
        // In f64: with a cell of 1e-9 m the counts overflow an i64 product.
        if (last_col - first_col) as f64 * (last_row - first_row) as f64 > 40_000.0 {
            return None;
        }
        Some(((x0, x1, y0, y1), (first_col, last_col, first_row, last_row)))
    }

    fn grid(&mut self) {
        let grid = self.world.grid;
        let Some(((x0, x1, y0, y1), (first_col, last_col, first_row, last_row))) = self.grid_span()
        else {
            return;
        };
        let line = dashed(1.0, 6.0, 5.0);
        let cx = |c: i64| grid.origin[0] + c as f64 * grid.cell_size;
        let cy = |r: i64| grid.origin[1] + r as f64 * grid.cell_size;
        // Dashes over a faint white line, so the grid shows on dark floors too.
        let under = dashed(3.0, 6.0, 5.0);
        let mut lines: Vec<[Point; 2]> = Vec::new();
        for c in first_col..=last_col {
            let x = cx(c).clamp(x0, x1);
            lines.push([[x, y0], [x, y1]]);
        }
        for r in first_row..=last_row {
            let y = cy(r).clamp(y0, y1);
            lines.push([[x0, y], [x1, y]]);
        }
        for ends in lines {
            if let Some(path) = self.polyline(&ends, false) {
                self.stroke(&path, [255, 255, 255], 110, &under);
                self.stroke(&path, palette::GRID, 190, &line);
            }
        }
    }

    /// Each location cell's `column,row` label in its top-left corner.
    fn grid_labels(&mut self) {
        let grid = self.world.grid;
        let Some(((x0, x1, y0, y1), (first_col, last_col, first_row, last_row))) = self.grid_span()
        else {
            return;
        };
        let cx = |c: i64| grid.origin[0] + c as f64 * grid.cell_size;
        let cy = |r: i64| grid.origin[1] + r as f64 * grid.cell_size;
        let cell_px = self.metres(grid.cell_size);
        if cell_px < 28.0 {
            return;
        }
        let size = (cell_px * 0.16).clamp(9.0, 13.0);
        for c in first_col..last_col {
            for r in first_row..last_row {
                // The cell's top-left corner, kept inside the drawn area.
                // Only cells of which enough shows to hold a label.
                let corner = [cx(c).max(x0), cy(r + 1).min(y1)];
                let shown_w = self.metres(cx(c + 1).min(x1) - corner[0]);
                let shown_h = self.metres(corner[1] - cy(r).max(y0));
                if shown_w < 40.0 || shown_h < 22.0 {
                    continue;
                }
                let (x, y) = self.px(corner);
                let label = format!("{c},{r}");
                self.text.draw(
                    self.pixmap,
                    &label,
                    x + 5.0,
                    y + size + 5.0,
                    size,
                    palette::GRID,
                    Anchor::Left,
                    true,
                );
            }
        }
    }

    /// The intervals along segment `segment` of wall `wall` (as fractions
    /// 0..1) taken by doorways, in order.
    fn door_gaps(&self, wall: usize, segment: usize) -> Vec<(f64, f64)> {
        let Some(piece) = self.plan.pieces_of(wall).find(|p| p.segment == segment) else {
            return Vec::new();
        };
        piece
            .doors
            .iter()
            .filter_map(|&d| self.plan.doorway(d))
            .map(|site| (site.start / piece.length, site.end / piece.length))
            .collect()
    }

    /// A wall's pieces between doorways, each a polyline, with whether each
    /// end is a wall end (true) or a doorway edge (false).
    fn wall_runs(
        &self,
        wall: usize,
        points: &[Point],
        closed: bool,
    ) -> Vec<(Vec<Point>, bool, bool)> {
        let mut segments: Vec<(Point, Point)> = points.windows(2).map(|w| (w[0], w[1])).collect();
        if closed && points.len() > 2 {
            segments.push((points[points.len() - 1], points[0]));
        }
        let lerp =
            |a: Point, b: Point, t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
        let mut runs: Vec<(Vec<Point>, bool, bool)> = Vec::new();
        let mut current: Vec<Point> = Vec::new();
        let mut current_starts_at_wall_end = true;
        for (k, (a, b)) in segments.into_iter().enumerate() {
            let mut t = 0.0;
            if current.is_empty() {
                current.push(a);
            }
            for (g0, g1) in self.door_gaps(wall, k) {
                if g0 > t {
                    current.push(lerp(a, b, g0));
                    runs.push((
                        std::mem::take(&mut current),
                        current_starts_at_wall_end,
                        false,
                    ));
                } else if current.len() > 1 {
                    runs.push((
                        std::mem::take(&mut current),
                        current_starts_at_wall_end,
                        false,
                    ));
                } else {
                    current.clear();
                }
                t = t.max(g1);
                current.push(lerp(a, b, t));
                current_starts_at_wall_end = false;
            }
            if t < 1.0 {
                current.push(b);
            } else {
                current.clear();
                current.push(b);
                current_starts_at_wall_end = false;
            }
        }
        if current.len() > 1 {
            runs.push((current, current_starts_at_wall_end, true));
        }
        // A closed wall whose first run starts at the start vertex and whose
        // last run ends there: join them so the corner is mitred.
        if closed && runs.len() > 1 && runs[0].1 && runs[runs.len() - 1].2 {
            let (last, from_wall_end, _) = runs.pop().unwrap_or_default();
            let first = &mut runs[0];
            let mut joined = last;
            joined.extend_from_slice(&first.0[1..]);
            first.0 = joined;
            first.1 = from_wall_end;
        }
        runs
    }

    fn walls(&mut self) {
        let world = self.world;
        for (w, wall) in world.walls.iter().enumerate() {
            if wall.points.len() < 2 {
                continue;
            }
            let width = self.metres(wall.thickness).max(2.0);
            let runs = self.wall_runs(w, &wall.points, wall.closed);
            let whole = runs.len() == 1 && wall.closed && runs[0].1 && runs[0].2;
            for (run, start_is_end, end_is_end) in &runs {
                let Some(path) = self.polyline(run, whole) else {
                    continue;
                };
                self.stroke(&path, palette::WALL, 255, &stroke(width));
                // Square off wall ends so separately drawn walls meet cleanly.
                for (is_end, p, q) in [
                    (*start_is_end && !whole, run[0], run[1]),
                    (
                        *end_is_end && !whole,
                        run[run.len() - 1],
                        run[run.len() - 2],
                    ),
                ] {
                    if is_end {
                        self.square_cap(p, q, wall.thickness);
                    }
                }
                self.wall_pattern(&path, run, &wall.material, width);
            }
        }
    }

    /// A square of side `thickness` centred at wall end `p`, aligned with the segment `p`–`q`.
    fn square_cap(&mut self, p: Point, q: Point, thickness: f64) {
        let d = [q[0] - p[0], q[1] - p[1]];
        let len = d[0].hypot(d[1]);
        if len < 1e-9 {
            return;
        }
        let h = thickness / 2.0;
        let u = [d[0] / len * h, d[1] / len * h];
        let n = [-u[1], u[0]];
        let corners = [
            [p[0] - u[0] - n[0], p[1] - u[1] - n[1]],
            [p[0] + u[0] - n[0], p[1] + u[1] - n[1]],
            [p[0] + u[0] + n[0], p[1] + u[1] + n[1]],
            [p[0] - u[0] + n[0], p[1] - u[1] + n[1]],
        ];
        if let Some(path) = self.polyline(&corners, true) {
            self.fill(&path, palette::WALL, 255);
        }
    }

    /// The wall material's colour along the wall's middle, and its pattern.
    fn wall_pattern(&mut self, path: &Path, run: &[Point], material: &str, width: f32) {
        let Some(material) = self.material(material).cloned() else {
            return;
        };
        let inner = (width * 0.45).max(1.0);
        self.stroke(path, material.colour.0, 255, &stroke(inner));
        match material.texture {
            Texture::Plain | Texture::Noise { .. } => {}
            Texture::Stripes {
                period,
                width: w,
                colour,
                ..
            } => {
                let (on, off) = (self.metres(w).max(1.0), self.metres(period - w).max(1.0));
                self.stroke(path, colour.0, 255, &dashed(inner, on, off));
            }
            Texture::Checks { size, colour } => {
                let s = self.metres(size).max(1.0);
                self.stroke(path, colour.0, 255, &dashed(inner, s, s));
            }
            Texture::Poster {
                offset,
                width: w,
                colour,
                ..
            } => {
                // The poster's stretch of the run, measured along it from its start.
                let piece = sub_polyline(run, offset, offset + w);
                if let Some(poster) = piece.and_then(|p| self.polyline(&p, false)) {
                    self.stroke(&poster, colour.0, 255, &stroke(width.max(4.0)));
                }
            }
        }
    }

    fn doors(&mut self) {
        let world = self.world;
        for (d, door) in world.doors.iter().enumerate() {
            let Some(site) = self.plan.doorway(d) else {
                continue;
            };
            let (dir, thickness) = (site.direction, 2.0 * site.half_thickness);
            let colour = self.colour(&door.material);
            let half = door.width / 2.0;
            let a = [
                door.centre[0] - dir[0] * half,
                door.centre[1] - dir[1] * half,
            ];
            let b = [
                door.centre[0] + dir[0] * half,
                door.centre[1] + dir[1] * half,
            ];
            if door.open {
                // The leaf swung open 90 degrees about hinge `a`, and the arc it sweeps.
                let n = [-dir[1], dir[0]];
                let tip = [a[0] + n[0] * door.width, a[1] + n[1] * door.width];
                if let Some(leaf) = self.polyline(&[a, tip], false) {
                    self.stroke(&leaf, darken(colour, 0.7), 255, &stroke(3.0));
                }
                let arc: Vec<Point> = (0..=12)
                    .map(|k| {
                        let angle = std::f64::consts::FRAC_PI_2 * k as f64 / 12.0;
                        let (s, c) = angle.sin_cos();
                        [
                            a[0] + door.width * (dir[0] * c + n[0] * s),
                            a[1] + door.width * (dir[1] * c + n[1] * s),
                        ]
                    })
                    .collect();
                if let Some(arc) = self.polyline(&arc, false) {
                    self.stroke(&arc, darken(colour, 0.7), 200, &dashed(1.2, 4.0, 3.0));
                }
            } else {
                // A leaf wider than the wall, outlined, so it stands out from posters.
                let w = self.metres(thickness).max(3.0) * 1.7;
                if let Some(leaf) = self.polyline(&[a, b], false) {
                    self.stroke(&leaf, palette::WALL, 255, &stroke(w + 3.0));
                    self.stroke(&leaf, colour, 255, &stroke(w));
                }
            }
        }
    }

    fn furniture(&mut self) {
        let world = self.world;
        for item in &world.furniture {
            let colour = self.colour(&item.material);
            let path = match &item.shape {
                Shape::Box {
                    centre,
                    size,
                    rotation_deg,
                } => {
                    let corners = box_corners(*centre, *size, *rotation_deg);
                    self.polyline(&corners, true)
                }
                Shape::Cylinder { centre, radius } => {
                    let (x, y) = self.px(*centre);
                    PathBuilder::from_circle(x, y, self.metres(*radius).max(1.0))
                }
            };
            if let Some(path) = path {
                self.fill(&path, colour, 255);
                self.stroke(&path, darken(colour, 0.55), 255, &stroke(1.5));
            }
        }
    }

    fn lights(&mut self) {
        let world = self.world;
        let r = (self.metres(0.18)).clamp(4.0, 8.0);
        for light in &world.lights {
            let (x, y) = self.px([light.position[0], light.position[1]]);
            let mut rays = PathBuilder::new();
            for k in 0..8 {
                let angle = k as f32 * std::f32::consts::FRAC_PI_4;
                let (s, c) = angle.sin_cos();
                rays.move_to(x + c * r * 1.3, y + s * r * 1.3);
                rays.line_to(x + c * r * 1.9, y + s * r * 1.9);
            }
            if let Some(rays) = rays.finish() {
                self.stroke(&rays, palette::LIGHT_EDGE, 255, &stroke(1.5));
            }
            self.circle((x, y), r, palette::LIGHT, Some(palette::LIGHT_EDGE));
        }
    }

    fn people(&mut self) {
        let world = self.world;
        for person in &world.people {
            if let Some(path) = self.polyline(&person.path, person.looped) {
                self.stroke(&path, palette::PERSON, 160, &dashed(1.5, 2.0, 4.0));
            }
            if let Some(first) = person.path.first() {
                let r = self.metres(person.radius).max(3.0);
                let p = self.px(*first);
                self.circle(p, r, person.clothing.0, Some(palette::PERSON));
            }
        }
    }

    fn routes(&mut self) {
        let world = self.world;
        for (index, route) in world.routes.iter().enumerate() {
            let colour = match index {
                0 => palette::ROUTE,
                i => palette::MORE_ROUTES[(i - 1) % palette::MORE_ROUTES.len()],
            };
            match route {
                Route::Waypoints { points, .. } => {
                    let mut closed = points.clone();
                    if let Some(first) = points.first() {
                        closed.push(*first);
                    }
                    self.arrowed_line(&closed, colour, 2.5);
                    if points.len() >= 2 {
                        self.start_marker(points[0], points[1], route.name(), colour, index);
                    }
                }
                Route::WallFollow { start, .. } => {
                    let trace = route_trace(world, route);
                    if trace.len() >= 2 {
                        self.arrowed_line(&trace, colour, 2.5);
                    }
                    let heading = start.heading_deg.to_radians();
                    let ahead = [
                        start.position[0] + heading.cos(),
                        start.position[1] + heading.sin(),
                    ];
                    self.start_marker(start.position, ahead, route.name(), colour, index);
                }
            }
        }
    }

    /// A triangle at `at` pointing towards `towards`, labelled with the route's name.
    fn start_marker(&mut self, at: Point, towards: Point, name: &str, rgb: [u8; 3], index: usize) {
        let (x, y) = self.px(at);
        let (tx, ty) = self.px(towards);
        let (dx, dy) = (tx - x, ty - y);
        let len = dx.hypot(dy);
        if len < 1e-6 {
            return;
        }
        let (ux, uy) = (dx / len, dy / len);
        let s = 11.0;
        let mut tri = PathBuilder::new();
        tri.move_to(x + ux * s * 1.4, y + uy * s * 1.4);
        tri.line_to(
            x - ux * s * 0.6 - uy * s * 0.8,
            y - uy * s * 0.6 + ux * s * 0.8,
        );
        tri.line_to(
            x - ux * s * 0.6 + uy * s * 0.8,
            y - uy * s * 0.6 - ux * s * 0.8,
        );
        tri.close();
        if let Some(tri) = tri.finish() {
            self.fill(&tri, rgb, 255);
            self.stroke(&tri, [255, 255, 255], 255, &stroke(1.5));
        }
        let label = format!("start: {name}");
        self.text.draw(
            self.pixmap,
            &label,
            x + 10.0,
            y + 22.0 + 15.0 * index as f32,
            13.0,
            rgb,
            Anchor::Left,
            true,
        );
    }

    /// A polyline with arrowheads along it every [`ARROW_SPACING`] pixels.
    fn arrowed_line(&mut self, points: &[Point], rgb: [u8; 3], width: f32) {
        let Some(path) = self.polyline(points, false) else {
            return;
        };
        self.stroke(&path, rgb, 230, &stroke(width));
        let pixels: Vec<(f32, f32)> = points.iter().map(|p| self.px(*p)).collect();
        let mut travelled = ARROW_SPACING / 2.0;
        let mut heads = PathBuilder::new();
        for w in pixels.windows(2) {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            let len = (x1 - x0).hypot(y1 - y0);
            if len < 1e-6 {
                continue;
            }
            let (ux, uy) = ((x1 - x0) / len, (y1 - y0) / len);
            let mut at = travelled;
            while at < len {
                let (x, y) = (x0 + ux * at, y0 + uy * at);
                let s = 7.0;
                heads.move_to(x + ux * s, y + uy * s);
                heads.line_to(x - ux * s - uy * s * 0.7, y - uy * s + ux * s * 0.7);
                heads.line_to(x - ux * s + uy * s * 0.7, y - uy * s - ux * s * 0.7);
                heads.close();
                at += ARROW_SPACING;
            }
            travelled = at - len;
        }
        if let Some(heads) = heads.finish() {
            self.fill(&heads, rgb, 255);
        }
    }

    fn overlays(&mut self, options: &RenderOptions) {
        if let Some(path) = self.polyline(&options.path, false)
            && options.path.len() >= 2
        {
            self.stroke(&path, palette::PATH, 220, &stroke(2.0));
        }
        for stop in &options.stops {
            let p = self.px(*stop);
            self.circle(p, 4.5, palette::STOP, Some([255, 255, 255]));
        }
    }

    fn room_labels(&mut self) {
        let world = self.world;
        for room in &world.rooms {
            let Some(at) = interior_point(&room.polygon) else {
                continue;
            };
            let (x, y) = self.px(at);
            // Above the label point, so the point itself keeps the floor colour.
            self.text.draw(
                self.pixmap,
                &room.name,
                x,
                y - 6.0,
                15.0,
                palette::TEXT,
                Anchor::Centre,
                true,
            );
        }
    }

    fn title_and_scale(&mut self) {
        let world = self.world;
        let x = MARGIN;
        self.text.draw(
            self.pixmap,
            &world.name,
            x,
            32.0,
            24.0,
            palette::TEXT,
            Anchor::Left,
            false,
        );
        if !world.description.is_empty() {
            self.text.draw(
                self.pixmap,
                &world.description,
                x,
                52.0,
                13.0,
                [0x55, 0x55, 0x55],
                Anchor::Left,
                false,
            );
        }
        // Scale bar: the largest of 1, 2, 5 x 10^k metres not longer than 200 px.
        let ppm = self.t.pixels_per_metre;
        let mut metres = 1.0e-2;
        for exponent in -2..6 {
            for step in [1.0, 2.0, 5.0] {
                let m = step * 10f64.powi(exponent);
                if m * ppm <= 200.0 {
                    metres = m;
                }
            }
        }
        let length = (metres * ppm) as f32;
        let y = self.pixmap.height() as f32 - 24.0;
        let mut bar = PathBuilder::new();
        bar.move_to(x, y - 6.0);
        bar.line_to(x, y);
        bar.line_to(x + length, y);
        bar.line_to(x + length, y - 6.0);
        if let Some(bar) = bar.finish() {
            self.stroke(&bar, palette::TEXT, 255, &stroke(2.0));
        }
        let label = if metres >= 1.0 {
            format!("{metres} m")
        } else {
            format!("{} cm", (metres * 100.0).round())
        };
        self.text.draw(
            self.pixmap,
            &label,
            x + length + 8.0,
            y + 4.0,
            13.0,
            palette::TEXT,
            Anchor::Left,
            false,
        );
        let cells = format!("grid: {} m cells", world.grid.cell_size);
        self.text.draw(
            self.pixmap,
            &cells,
            x + length + 70.0,
            y + 4.0,
            13.0,
            palette::GRID,
            Anchor::Left,
            false,
        );
    }
}

/// The corners of a box footprint, anticlockwise, in metres.
fn box_corners(centre: Point, size: [f64; 2], rotation_deg: f64) -> [Point; 4] {
    let (s, c) = rotation_deg.to_radians().sin_cos();
    [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]].map(|[u, v]| {
        let (x, y) = (u * size[0] / 2.0, v * size[1] / 2.0);
        [centre[0] + c * x - s * y, centre[1] + s * x + c * y]
    })
}

/// The part of a polyline between distances `from` and `to` along it, in metres.
fn sub_polyline(points: &[Point], from: f64, to: f64) -> Option<Vec<Point>> {
    let mut out = Vec::new();
    let mut start = 0.0;
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let end = start + len;
        if len > 1e-12 && end > from && start < to {
            let t0 = ((from - start) / len).clamp(0.0, 1.0);
            let t1 = ((to - start) / len).clamp(0.0, 1.0);
            let at = |t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
            if out.is_empty() {
                out.push(at(t0));
            }
            out.push(at(t1));
        }
        start = end;
    }
    (out.len() >= 2).then_some(out)
}

/// The path a wall-following route takes (one lap, from
/// [`crate::route::trace`]), for drawing, in metres; empty when it cannot be
/// traced (the plan then shows only the start pose).
fn route_trace(world: &World, route: &Route) -> Vec<Point> {
    crate::route::trace(world, route)
        .map(|trace| trace.path)
        .unwrap_or_default()
}

/// Where a text's anchor point is.
#[derive(Clone, Copy)]
enum Anchor {
    Left,
    Centre,
}

/// Text drawing with the embedded Noto Sans.
struct Text {
    font: Option<FontRef<'static>>,
}

impl Text {
    fn new() -> Self {
        Self {
            font: FontRef::try_from_slice(notosans::REGULAR_TTF).ok(),
        }
    }

    /// Draw `text` with its baseline at `y`; with `halo`, a white outline
    /// first so it reads over floors and lines.
    #[allow(clippy::too_many_arguments)]
    fn draw(
        &self,
        pixmap: &mut Pixmap,
        text: &str,
        x: f32,
        y: f32,
        size: f32,
        rgb: [u8; 3],
        anchor: Anchor,
        halo: bool,
    ) {
        let Some(font) = &self.font else {
            return;
        };
        let scaled = font.as_scaled(PxScale::from(size));
        let mut width = 0.0;
        let mut previous = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = previous {
                width += scaled.kern(p, id);
            }
            width += scaled.h_advance(id);
            previous = Some(id);
        }
        let x = match anchor {
            Anchor::Left => x,
            Anchor::Centre => x - width / 2.0,
        };
        let offsets: &[(f32, f32)] = if halo {
            &[
                (-1.0, 0.0),
                (1.0, 0.0),
                (0.0, -1.0),
                (0.0, 1.0),
                (-1.0, -1.0),
                (1.0, 1.0),
                (-1.0, 1.0),
                (1.0, -1.0),
            ]
        } else {
            &[]
        };
        for &(dx, dy) in offsets {
            self.glyphs(pixmap, font, text, x + dx, y + dy, size, [255, 255, 255]);
        }
        self.glyphs(pixmap, font, text, x, y, size, rgb);
    }

    #[allow(clippy::too_many_arguments)]
    fn glyphs(
        &self,
        pixmap: &mut Pixmap,
        font: &FontRef<'static>,
        text: &str,
        x: f32,
        y: f32,
        size: f32,
        rgb: [u8; 3],
    ) {
        let scaled = font.as_scaled(PxScale::from(size));
        let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
        let mut caret = x;
        let mut previous = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = previous {
                caret += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(PxScale::from(size), point(caret, y));
            caret += scaled.h_advance(id);
            previous = Some(id);
            let Some(outlined) = font.outline_glyph(glyph) else {
                continue;
            };
            let bounds = outlined.px_bounds();
            let pixels = pixmap.pixels_mut();
            outlined.draw(|gx, gy, coverage| {
                let px = bounds.min.x as i32 + gx as i32;
                let py = bounds.min.y as i32 + gy as i32;
                if px < 0 || py < 0 || px >= w || py >= h {
                    return;
                }
                let a = coverage.clamp(0.0, 1.0);
                let pixel = &mut pixels[(py * w + px) as usize];
                let blend =
                    |src: u8, dst: u8| (src as f32 * a + dst as f32 * (1.0 - a)).round() as u8;
                let alpha = blend(255, pixel.alpha());
                // The pixmap is premultiplied; the text colour is opaque, so
                // blending premultiplied channels is plain source-over.
                let out = PremultipliedColorU8::from_rgba(
                    blend(rgb[0], pixel.red()).min(alpha),
                    blend(rgb[1], pixel.green()).min(alpha),
                    blend(rgb[2], pixel.blue()).min(alpha),
                    alpha,
                );
                if let Some(out) = out {
                    *pixel = out;
                }
            });
        }
    }
}

/// The sRGB colour of the pixel at plan point `p` in a picture drawn with `transform`.
pub fn pixel_at(pixmap: &Pixmap, transform: &PlanTransform, p: Point) -> Option<Srgb> {
    let (x, y) = transform.to_pixel(p);
    let pixel = pixmap
        .pixel(x.floor() as u32, y.floor() as u32)?
        .demultiply();
    Some(Srgb::new(pixel.red(), pixel.green(), pixel.blue()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 x 3 m room with walls of 0.2 m, a door in the south wall at
    /// x = 2 m (1 m wide), a box and a light.
    fn room(door_open: bool) -> World {
        toml::from_str(&format!(
            r##"
            name = "box"
            [[materials]]
            name = "paint"
            colour = "#c8c8b4"
            [[materials]]
            name = "floor"
            colour = "#204080"
            [[materials]]
            name = "leaf"
            colour = "#a05010"
            [[walls]]
            points = [[0, 0], [4, 0], [4, 3], [0, 3]]
            closed = true
            thickness = 0.2
            material = "paint"
            [[doors]]
            name = "box-outside"
            centre = [2, 0]
            width = 1.0
            open = {door_open}
            material = "leaf"
            [[rooms]]
            name = "room"
            polygon = [[0, 0], [4, 0], [4, 3], [0, 3]]
            floor = "floor"
            ceiling = "paint"
            "##
        ))
        .unwrap()
    }

    fn at(world: &World, p: Point) -> Option<Srgb> {
        let options = RenderOptions {
            pixels_per_metre: Some(50.0),
            ..Default::default()
        };
        let pixmap = render_plan(world, &options).unwrap();
        let (transform, _, _) = plan_transform(world, &options).unwrap();
        pixel_at(&pixmap, &transform, p)
    }

    #[test]
    fn picture_size_follows_the_scale() {
        // 4.2 x 3.2 m (walls' half thickness each side) at 50 px/m: the plan
        // is 210 x 160 px; the width is at least 640 px for the title; the
        // height adds title 64, footer 56 and margin 40 = 160 px.
        let (_, width, height) = plan_transform(
            &room(true),
            &RenderOptions {
                pixels_per_metre: Some(50.0),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!((width, height), (640, 320));
        // Automatic: 1200 px over the longer 4.2 m side would be 286 px/m,
        // capped at 100: plan 420 x 320 px.
        let (t, width, height) = plan_transform(&room(true), &RenderOptions::default()).unwrap();
        assert_eq!(t.pixels_per_metre, 100.0);
        assert_eq!((width, height), (640, 480));
    }

    #[test]
    fn walls_floors_and_doorways_are_where_the_plan_says() {
        let open = room(true);
        let wall = Srgb(palette::WALL);
        // Floor in the middle; wall (its dark edge) on the wall's outer part.
        assert_eq!(at(&open, [1.0, 1.5]), Some(Srgb::new(0x20, 0x40, 0x80)));
        assert_eq!(at(&open, [1.0, 2.93]), Some(wall));
        // The open doorway is cut out of the wall: at the door's centre on the
        // wall's line, neither wall nor leaf colour.
        let gap = at(&open, [2.3, -0.07]);
        assert_ne!(gap, Some(wall));
        assert_ne!(gap, Some(Srgb::new(0xa0, 0x50, 0x10)));
        // Closed, the leaf fills the gap in the door's colour.
        assert_eq!(
            at(&room(false), [2.3, 0.0]),
            Some(Srgb::new(0xa0, 0x50, 0x10))
        );
    }

    #[test]
    fn bad_input_is_an_error_naming_it() {
        let mut world = room(true);
        assert_eq!(
            render_plan(
                &world,
                &RenderOptions {
                    pixels_per_metre: Some(0.0),
                    ..Default::default()
                }
            )
            .unwrap_err(),
            RenderError::BadScale(0.0)
        );
        assert!(matches!(
            render_plan(
                &world,
                &RenderOptions {
                    pixels_per_metre: Some(5000.0),
                    ..Default::default()
                }
            ),
            Err(RenderError::TooLarge { width: 21080, .. })
        ));
        world.walls[0].points[1][0] = f64::NAN;
        let error = render_plan(&world, &RenderOptions::default()).unwrap_err();
        assert_eq!(
            error.to_string().split(" (").next(),
            Some("wall 0 has a non-finite coordinate or size")
        );
        let empty = World {
            walls: Vec::new(),
            rooms: Vec::new(),
            doors: Vec::new(),
            ..room(true)
        };
        assert_eq!(
            render_plan(&empty, &RenderOptions::default()).unwrap_err(),
            RenderError::Empty {
                world: "box".into()
            }
        );
    }

    #[test]
    fn interior_point_lies_inside_even_for_an_l() {
        // A square's centroid is its centre.
        assert_eq!(
            interior_point(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]),
            Some([1.0, 1.0])
        );
        // A thin L whose centroid falls outside it: the point found is inside.
        let l = [
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 1.0],
            [1.0, 1.0],
            [1.0, 10.0],
            [0.0, 10.0],
        ];
        let p = interior_point(&l).unwrap();
        assert!(inside(p, &l), "{p:?}");
        assert_eq!(interior_point(&[[0.0, 0.0], [1.0, 1.0]]), None);
    }

    #[test]
    fn sub_polyline_measures_along_the_corners() {
        // 3 m east then 4 m north; 2 m to 5 m along is [2,0] -> [3,0] -> [3,2].
        let piece = sub_polyline(&[[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]], 2.0, 5.0).unwrap();
        assert_eq!(piece, vec![[2.0, 0.0], [3.0, 0.0], [3.0, 2.0]]);
        assert_eq!(sub_polyline(&[[0.0, 0.0], [3.0, 0.0]], 4.0, 5.0), None);
    }
}
