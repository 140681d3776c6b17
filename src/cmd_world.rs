//! `placebench world ...`: list, show, check and describe worlds.
//!
//! A `NAME|FILE` argument is a built-in world's name if there is one by
//! that name, else a path to a `.toml` or `.json` file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Subcommand;
use worlds::error::WorldError;
use worlds::generate::GenerateError;
use worlds::geometry::{bounding_box, signed_area};
use worlds::route::trace;
use worlds::topology::{Connection, adjacency, cells_along, rooms_along};
use worlds::{Route, Side, World, builtin};

/// What to do with worlds.
#[derive(Subcommand, Debug)]
pub enum WorldCommand {
    /// One line per world: the built-ins and the generators.
    List,
    /// Size, rooms, adjacency, route lengths and location cells of a world.
    Show {
        /// A built-in world's name, or a world file (.toml or .json).
        world: String,
    },
    /// Validate a world file and drive every route of it (as `simulate`
    /// would, without sensing): exit 0 when valid, else list every error
    /// and exit non-zero.
    Check {
        /// A world file (.toml or .json), or a built-in world's name.
        world: String,
    },
    /// Print the JSON Schema of the world format (with --config: of the
    /// simulation configuration, `placebench simulate --config`).
    Schema {
        /// The simulation configuration's schema instead of the world's.
        #[arg(long)]
        config: bool,
    },
    /// Draw a (valid) world's floor plan to a PNG file.
    Render {
        /// A built-in world's name, or a world file (.toml or .json).
        world: String,
        /// The PNG file to write (its name ends in .png).
        #[arg(long)]
        out: PathBuf,
        /// Scale in pixels per metre (default: about 1200 pixels across).
        #[arg(long)]
        scale: Option<f64>,
        /// A recording folder (from `placebench simulate`) whose driven path
        /// and stops are drawn over the plan: a recording made in this world.
        #[arg(long)]
        recording: Option<PathBuf>,
    },
    /// Write a generated world to a file (.toml, or .json).
    Generate {
        /// Which generator.
        #[command(subcommand)]
        generator: GenerateCommand,
    },
}

/// The seeded world generators.
#[derive(Subcommand, Debug)]
pub enum GenerateCommand {
    /// A corridor of rooms with a dial for how alike they are.
    #[command(allow_negative_numbers = true)]
    Aliasing {
        /// How many rooms.
        #[arg(long)]
        rooms: usize,
        /// 0 = every room distinct, 1 = every room identical.
        #[arg(long)]
        alike: f64,
        /// Seed of every random choice.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The world file to write (.toml or .json).
        #[arg(long)]
        out: PathBuf,
    },
    /// A random office floor.
    #[command(allow_negative_numbers = true)]
    Office {
        /// Width of the floor, in metres.
        #[arg(long)]
        width: f64,
        /// Depth of the floor, in metres.
        #[arg(long)]
        depth: f64,
        /// Seed of every random choice.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The world file to write (.toml or .json).
        #[arg(long)]
        out: PathBuf,
    },
}

/// Run a `world` subcommand.
pub fn run(command: WorldCommand) -> Result<()> {
    match command {
        WorldCommand::List => list(),
        WorldCommand::Show { world } => show(&world),
        WorldCommand::Check { world } => check(&world),
        WorldCommand::Schema { config } => {
            if config {
                out!("{}", sim::config::schema_json())?;
            } else {
                out!("{}", worlds::schema::world_schema_json())?;
            }
            Ok(())
        }
        WorldCommand::Render {
            world,
            out,
            scale,
            recording,
        } => render(&world, &out, scale, recording.as_deref()),
        WorldCommand::Generate { generator } => generate(generator),
    }
}

/// A world read from a built-in name or a file, with where it came from.
pub struct Resolved {
    /// The world, parsed (not yet validated).
    pub world: World,
    /// `built-in NAME` or the file's path.
    pub source: String,
}

/// Read `NAME|FILE`: a built-in by that name first, else the file.
pub fn resolve(name_or_path: &str) -> Result<Resolved> {
    if let Some(world) = builtin::get(name_or_path) {
        return Ok(Resolved {
            world,
            source: format!("built-in {name_or_path}"),
        });
    }
    let path = Path::new(name_or_path);
    if !path.exists() && path.extension().is_none() {
        anyhow::bail!(
            "{name_or_path:?} is neither a built-in world ({}) nor a file",
            builtin::names().join(", ")
        );
    }
    let world = World::load(path)?;
    Ok(Resolved {
        world,
        source: path.display().to_string(),
    })
}

/// Read and validate `NAME|FILE`.
pub fn resolve_valid(name_or_path: &str) -> Result<Resolved> {
    let resolved = resolve(name_or_path)?;
    resolved.world.validate().map_err(|mut errors| {
        errors.source = Some(resolved.source.clone());
        WorldError::Invalid(errors)
    })?;
    Ok(resolved)
}

/// The seeded world generators (`world generate NAME ...`), with one line
/// each for `world list`.
pub const GENERATORS: &[(&str, &str)] = &[
    (
        "aliasing",
        "generator: a corridor of N rooms, --alike 0 (every room distinct) to 1 (every room identical), seeded",
    ),
    (
        "office",
        "generator: a random office floor of corridors and rooms of a given size, seeded",
    ),
];

/// `world list`: the built-ins, then the generators.
fn list() -> Result<()> {
    let width = builtin::names()
        .iter()
        .chain(GENERATORS.iter().map(|(name, _)| name))
        .map(|n| n.len())
        .max()
        .unwrap_or(0);
    for name in builtin::names() {
        let description = builtin::describe(name).unwrap_or_default();
        outln!("{name:width$}  {description}")?;
    }
    for (name, description) in GENERATORS {
        outln!("{name:width$}  {description}")?;
    }
    Ok(())
}

/// Drive every route of `world` as `placebench simulate` would with the
/// default configuration (its own laps, no sensing: the sensors never
/// change the path): what the robot would refuse or get stuck on, refused
/// here with the same message. One line per route.
pub fn drive_every_route(world: &World) -> std::result::Result<Vec<String>, String> {
    let mut lines = Vec::new();
    for route in &world.routes {
        let config = sim::SimConfig {
            route: Some(route.name().to_string()),
            ..sim::SimConfig::default()
        };
        let report = sim::drive(world, &config).map_err(|e| {
            let message = e.to_string();
            // Most reasons name the route already.
            if message.starts_with("route ") {
                message
            } else {
                format!("route {:?} cannot be driven: {message}", route.name())
            }
        })?;
        let laps: Vec<String> = report.laps.iter().map(|l| format!("{l:.1}")).collect();
        lines.push(format!(
            "route {:?}: {} lap(s) of {} m driven, {:.1} m planned a lap",
            route.name(),
            report.laps.len(),
            laps.join(", "),
            report.planned
        ));
    }
    Ok(lines)
}

/// `world check`: validate, then drive every route (the robot's laps with
/// the default configuration, no sensing), so a world `simulate` would
/// refuse or strand the robot in is refused here first, with the same
/// message.
fn check(name_or_path: &str) -> Result<()> {
    let resolved = resolve_valid(name_or_path)?;
    let lines = drive_every_route(&resolved.world).map_err(|e| {
        anyhow::anyhow!("world {:?} ({}): {e}", resolved.world.name, resolved.source)
    })?;
    outln!(
        "{}: world {:?} is valid",
        resolved.source,
        resolved.world.name
    )?;
    for line in lines {
        outln!("  {line}")?;
    }
    Ok(())
}

/// `world show`.
fn show(name_or_path: &str) -> Result<()> {
    let Resolved { world, source } = resolve_valid(name_or_path)?;
    outln!("{} ({source})", world.name)?;
    if !world.description.is_empty() {
        outln!("  {}", world.description)?;
    }
    let corners = world
        .walls
        .iter()
        .flat_map(|w| w.points.iter().copied())
        .chain(world.rooms.iter().flat_map(|r| r.polygon.iter().copied()));
    if let Some((lo, hi)) = bounding_box(corners) {
        outln!(
            "size: {:.2} x {:.2} m (x {:.2} .. {:.2}, y {:.2} .. {:.2})",
            hi[0] - lo[0],
            hi[1] - lo[1],
            lo[0],
            hi[0],
            lo[1],
            hi[1]
        )?;
    }
    outln!(
        "contents: {} walls, {} doors, {} furniture, {} materials, {} lights, {} people",
        world.walls.len(),
        world.doors.len(),
        world.furniture.len(),
        world.materials.len(),
        world.lights.len(),
        world.people.len()
    )?;

    let links = adjacency(&world);
    outln!("rooms ({}):", world.rooms.len())?;
    let width = world.rooms.iter().map(|r| r.name.len()).max().unwrap_or(0);
    for (i, room) in world.rooms.iter().enumerate() {
        let neighbours: Vec<&str> = links
            .neighbours(i)
            .into_iter()
            .map(|n| world.rooms[n].name.as_str())
            .collect();
        outln!(
            "  {:width$}  {:7.1} m²  floor {:<16} next to: {}",
            room.name,
            signed_area(&room.polygon).abs(),
            room.floor,
            if neighbours.is_empty() {
                "(none)".to_string()
            } else {
                neighbours.join(", ")
            }
        )?;
    }
    outln!("adjacency ({} links):", links.links.len())?;
    for link in &links.links {
        let via = match &link.via {
            Connection::Door(name) => format!("door {name:?}"),
            Connection::Opening(length) => format!("opening {length:.2} m"),
        };
        outln!(
            "  {} -- {}  via {via}",
            world.rooms[link.a].name,
            world.rooms[link.b].name
        )?;
    }

    outln!(
        "location grid: origin [{:.2}, {:.2}], cells of {} m",
        world.grid.origin[0],
        world.grid.origin[1],
        world.grid.cell_size
    )?;
    outln!("routes ({}):", world.routes.len())?;
    for route in &world.routes {
        let kind = match route {
            Route::WallFollow { side, distance, .. } => {
                let hand = match side {
                    Side::Left => "left",
                    Side::Right => "right",
                };
                format!("wall following, {hand} hand, {distance} m from the wall")
            }
            Route::Waypoints { points, .. } => format!("{} waypoints", points.len()),
        };
        let lap =
            trace(&world, route).with_context(|| format!("tracing route {:?}", route.name()))?;
        outln!(
            "  {}: {kind}; {:.1} m a lap, {} lap(s), {:.1} m in all",
            route.name(),
            lap.lap_length,
            lap.laps,
            lap.total_length()
        )?;
        let rooms: Vec<&str> = rooms_along(&world, &lap.path)
            .into_iter()
            .map(|r| world.rooms[r].name.as_str())
            .collect();
        outln!("    rooms passed ({}): {}", rooms.len(), rooms.join(", "))?;
        let cells = cells_along(&world.grid, &lap.path);
        let list: Vec<String> = cells.iter().map(|(c, r)| format!("({c},{r})")).collect();
        outln!("    location cells ({}): {}", cells.len(), list.join(" "))?;
    }
    Ok(())
}

/// `world render`: check the world, draw the plan and write the PNG
/// atomically. A recording's path is drawn only over the world it was made
/// in.
fn render(
    name_or_path: &str,
    out: &Path,
    scale: Option<f64>,
    recording: Option<&Path>,
) -> Result<()> {
    let is_png = out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png {
        anyhow::bail!(
            "--out {}: the plan is written as PNG, so the file name must end in .png",
            out.display()
        );
    }
    let Resolved { world, source } = resolve_valid(name_or_path)?;
    let stops = match recording {
        Some(dir) => {
            let recording = sim::Recording::load(dir)
                .with_context(|| format!("reading the recording {}", dir.display()))?;
            same_world(&world, &recording, dir)?;
            recording.stops()
        }
        None => Vec::new(),
    };
    let options = worlds::render::RenderOptions {
        pixels_per_metre: scale,
        path: stops.clone(),
        stops,
    };
    let png = worlds::render::render_png(&world, &options)
        .with_context(|| format!("drawing {source}"))?;
    write_atomically(out, &png)?;
    outln!(
        "{}: wrote the plan of {:?} to {}",
        source,
        world.name,
        out.display()
    )?;
    Ok(())
}

/// Refuse to draw `recording` over a world it was not made in: its own
/// world must be `world`; without one (a real robot's data), its poses must
/// lie within `world`'s walls and rooms.
fn same_world(world: &World, recording: &sim::Recording, dir: &Path) -> Result<()> {
    match &recording.world {
        Some(made_in) if made_in.name != world.name => anyhow::bail!(
            "the recording {} was made in world {:?}, not {:?}: its path is not drawn over another world",
            dir.display(),
            made_in.name,
            world.name
        ),
        Some(made_in) if made_in != world => anyhow::bail!(
            "the recording {} was made in another version of world {:?} (its world.toml differs): its path is not drawn over this one",
            dir.display(),
            world.name
        ),
        Some(_) => Ok(()),
        None => {
            let corners = world
                .walls
                .iter()
                .flat_map(|w| w.points.iter().copied())
                .chain(world.rooms.iter().flat_map(|r| r.polygon.iter().copied()));
            let Some((lo, hi)) = bounding_box(corners) else {
                return Ok(());
            };
            let margin = 1.0;
            let outside = recording.stops().into_iter().position(|p| {
                p[0] < lo[0] - margin
                    || p[0] > hi[0] + margin
                    || p[1] < lo[1] - margin
                    || p[1] > hi[1] + margin
            });
            match outside {
                Some(i) => anyhow::bail!(
                    "the recording {} has frame {i} at [{:.3}, {:.3}] m, outside world {:?} (x {:.2} ..= {:.2}, y {:.2} ..= {:.2} m): it was not made in this world",
                    dir.display(),
                    recording.frames[i].truth.pose.x,
                    recording.frames[i].truth.pose.y,
                    world.name,
                    lo[0],
                    hi[0],
                    lo[1],
                    hi[1]
                ),
                None => Ok(()),
            }
        }
    }
}

/// A generator's refusal with its parameter named as the flag that set it.
fn flagged(error: GenerateError, command: &str) -> anyhow::Error {
    let message = match &error {
        GenerateError::AlikeOutOfRange(v) => format!(
            "--alike {v} is outside 0 ..= 1 (0: every room distinct, 1: every room identical)"
        ),
        GenerateError::NoRooms => "--rooms 0: at least 1 room is needed".to_string(),
        GenerateError::TooManyRooms { rooms, max } => {
            format!("--rooms {rooms} is more than the {max} one corridor takes")
        }
        GenerateError::NotFinite { name, value } => {
            format!("--{name} {value} is not a finite number of metres")
        }
        GenerateError::FloorTooSmall { name, value, min } => {
            format!("--{name} {value} is too small for an office floor: at least {min} m")
        }
        GenerateError::FloorTooLarge { name, value, max } => {
            format!("--{name} {value} is too large for an office floor: at most {max} m")
        }
        other => other.to_string(),
    };
    anyhow::anyhow!("{command}: {message}")
}

/// `world generate ...`: build the world, check that every route drives
/// (another layout is tried where one does not), write it atomically.
fn generate(generator: GenerateCommand) -> Result<()> {
    // The robot must drive every route of the layout, as `world check` asks.
    let mut drives = |world: &World| drive_every_route(world).map(|_| ());
    let (world, out) = match generator {
        GenerateCommand::Aliasing {
            rooms,
            alike,
            seed,
            out,
        } => {
            let command =
                format!("world generate aliasing --rooms {rooms} --alike {alike} --seed {seed}");
            let world = worlds::generate::aliasing_checked(rooms, alike, seed, &mut drives)
                .map_err(|e| flagged(e, &command))?;
            (world, out)
        }
        GenerateCommand::Office {
            width,
            depth,
            seed,
            out,
        } => {
            let command =
                format!("world generate office --width {width} --depth {depth} --seed {seed}");
            let world = worlds::generate::office_checked(width, depth, seed, &mut drives)
                .map_err(|e| flagged(e, &command))?;
            (world, out)
        }
    };
    let text = match out.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("json") => world.to_json_string()?,
        Some(e) if e.eq_ignore_ascii_case("toml") => world.to_toml_string()?,
        _ => anyhow::bail!(
            "--out {}: a world file's name must end in .toml or .json",
            out.display()
        ),
    };
    write_atomically(&out, text.as_bytes())?;
    outln!("wrote {:?} to {}", world.name, out.display())?;
    Ok(())
}

/// Write `bytes` to `path` atomically (a temporary file beside it renamed
/// into place, under the name's lock; what killed writers left is removed:
/// `sim::dataset::write_file_atomically`), so a reader never sees half a
/// file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    sim::dataset::write_file_atomically(path, bytes)
        .with_context(|| format!("writing {}", path.display()))
}
