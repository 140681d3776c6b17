//! What a placebench world is: the building, its materials, lights, people
//! and routes; the file format, validation, topology and route traces.
//!
//! Key types:
//! - [`World`]: a floor plan ([`Wall`]s, [`Door`]s, [`Furniture`]), surface
//!   [`Material`]s with textures and acoustic properties, named [`Room`]s
//!   (the places), [`Light`]s and [`Person`]s with schedules, the
//!   [`Route`]s a robot drives and the [`LocationGrid`] used for scoring.
//!   Read from TOML or JSON ([`World::from_toml_str`], [`World::load`],
//!   [`World::open`]) and checked by [`World::validate`], which lists every
//!   [`ValidationError`] at once.
//! - [`topology::Adjacency`]: which rooms connect, computed from doors and
//!   openings ([`topology::adjacency`]).
//! - [`route::RouteTrace`]: one lap of a route traced in the plan
//!   ([`route::trace`]), with its length.
//! - [`builtin`]: the shipped worlds; [`render`]: floor-plan pictures;
//!   [`geometry`]: the 2-D helpers all of it uses.
//!
//! ```
//! use worlds::{World, route, topology};
//!
//! let world = World::from_toml_str(r##"
//!     name = "two rooms"
//!     [[materials]]
//!     name = "paint"
//!     colour = "#c8c8b4"
//!     [[walls]]
//!     points = [[0, 0], [8, 0], [8, 3], [0, 3]]
//!     closed = true
//!     material = "paint"
//!     [[walls]]
//!     points = [[4, 0], [4, 3]]
//!     material = "paint"
//!     [[doors]]
//!     name = "west-east"
//!     centre = [4, 1.5]
//!     width = 1.4
//!     material = "paint"
//!     [[rooms]]
//!     name = "west"
//!     polygon = [[0, 0], [4, 0], [4, 3], [0, 3]]
//!     floor = "paint"
//!     ceiling = "paint"
//!     [[rooms]]
//!     name = "east"
//!     polygon = [[4, 0], [8, 0], [8, 3], [4, 3]]
//!     floor = "paint"
//!     ceiling = "paint"
//!     [[routes]]
//!     kind = "wall_follow"
//!     name = "lap"
//!     start = { position = [2, 0.45], heading_deg = 0 }
//!     side = "right"
//!     distance = 0.4
//! "##, "two-rooms.toml")?;
//! world.validate()?;
//! let links = topology::adjacency(&world);
//! assert!(links.are_adjacent(0, 1)); // through the door
//! let lap = route::trace(&world, &world.routes[0])?;
//! // The lap goes through the doorway into the east room and back.
//! assert_eq!(topology::rooms_along(&world, &lap.path), vec![0, 1]);
//! // By hand: 0.45 m off the walls' faces is a 7.1 x 2.1 m rectangle
//! // (18.4 m), plus, for each of the partition's two stubs (0.8 m long),
//! // 2 x (0.8 - 0.45) m up and down and a half circle of 0.45 m round its
//! // end, less the 0.9 m they cut: 18.4 + 2 x 1.2137 = 20.83 m.
//! assert!((lap.lap_length - 20.83).abs() < 0.01, "{}", lap.lap_length);
//! assert_eq!(world.grid.cell_of([7.0, 1.0]), (1, 0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![forbid(unsafe_code)]

pub mod builtin;
pub mod error;
pub mod generate;
pub mod geometry;
mod load;
pub mod model;
pub mod plan;
pub mod ranges;
pub mod render;
pub mod route;
pub mod schema;
pub mod topology;
mod validate;

pub use error::{Entity, TraceError, ValidationError, ValidationErrors, WorldError};
pub use model::{
    Acoustic, Activity, Ambient, Daylight, Door, DoorEvent, Furniture, Indirect, Light, LightEvent,
    LocationGrid, Material, Person, PersonEvent, Point, Room, Route, Shape, Side, Srgb, StartPose,
    StripeDirection, Texture, Wall, Window, World,
};
pub use plan::{MaterialIndices, ValidPlan};
pub use validate::{FOLLOW_MARGIN, MAX_COORDINATE, OVERLAP_TOLERANCE};
// Acoustics, building features and doors that lead somewhere.
pub use error::ValidationWarning;
/// Parsing TOML and JSON with errors that give the line and column, shared
/// by the world and scenario formats.
pub use load::{SyntaxError, line_column, parse_json, parse_toml};
pub use model::{DoorFrame, Skirting, Surface};
pub use validate::MAX_RELIEF;
