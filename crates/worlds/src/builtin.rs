//! The built-in world library: world files shipped under `worlds/` at the
//! repository root and embedded in the binary with `include_str!`.
//!
//! Every embedded file is tested to parse, validate and round-trip
//! (`tests/builtins.rs`), so [`get`] returning `None` for a listed name would
//! be a bug in the library, not in the caller's input.
//!
//! ```
//! let names = worlds::builtin::names();
//! assert!(names.contains(&"duckett-a"));
//! let world = worlds::builtin::get("duckett-a").unwrap();
//! assert_eq!(world.name, "duckett-a");
//! assert!(worlds::builtin::get("no-such-world").is_none());
//! ```

use crate::model::World;

/// One built-in world: its name, a one-line description and its TOML source.
struct Entry {
    name: &'static str,
    description: &'static str,
    source: &'static str,
}

/// The library, in the order `world list` shows it.
const LIBRARY: &[Entry] = &[
    Entry {
        name: "duckett-a",
        description: "Duckett & Nehmzow environment A: a T-shaped hallway, 16 x 13 m, 54 m of wall following",
        source: include_str!("../../../worlds/duckett-a.toml"),
    },
    Entry {
        name: "duckett-b",
        description: "Duckett & Nehmzow environment B: a conference room, 16 x 11 m, 49 m of wall following",
        source: include_str!("../../../worlds/duckett-b.toml"),
    },
    Entry {
        name: "duckett-c",
        description: "Duckett & Nehmzow environment C: an L-shaped corridor, 34 x 33 m, 147 m of wall following",
        source: include_str!("../../../worlds/duckett-c.toml"),
    },
    Entry {
        name: "duckett-d",
        description: "Duckett & Nehmzow environment D: a long featureless corridor, 53 x 3 m, 111 m of wall following",
        source: include_str!("../../../worlds/duckett-d.toml"),
    },
    Entry {
        name: "ulrich-apartment",
        description: "Ulrich & Nourbakhsh tests 1-2: an apartment of eight rooms, 14 x 10 m, paints and floors repeated between rooms, windows and daylight",
        source: include_str!("../../../worlds/ulrich-apartment.toml"),
    },
    Entry {
        name: "ulrich-office",
        description: "Ulrich & Nourbakhsh tests 3-6: a floor of Smith Hall, corridors with offices and labs, 36 x 22 m",
        source: include_str!("../../../worlds/ulrich-office.toml"),
    },
    Entry {
        name: "werner-building",
        description: "Werner et al.: a ring of corridors with rooms around and inside it, 36 x 30 m, two rooms sharing a green floor",
        source: include_str!("../../../worlds/werner-building.toml"),
    },
];

/// The names of all built-in worlds, in listing order.
const NAMES: &[&str] = &[
    "duckett-a",
    "duckett-b",
    "duckett-c",
    "duckett-d",
    "ulrich-apartment",
    "ulrich-office",
    "werner-building",
];

/// The names of all built-in worlds, in listing order.
pub fn names() -> &'static [&'static str] {
    NAMES
}

fn entry(name: &str) -> Option<&'static Entry> {
    LIBRARY.iter().find(|entry| entry.name == name)
}

/// A one-line description of the built-in world `name` (the same text as the
/// file's `description`), or `None` if there is no such built-in.
pub fn describe(name: &str) -> Option<&'static str> {
    entry(name).map(|entry| entry.description)
}

/// The TOML source of the built-in world `name`, exactly as shipped in
/// `worlds/NAME.toml`, or `None` if there is no such built-in.
pub fn source(name: &str) -> Option<&'static str> {
    entry(name).map(|entry| entry.source)
}

/// The built-in world `name`, parsed, or `None` if there is no such built-in.
///
/// The embedded files are tested to parse and validate, so for every name in
/// [`names`] this returns `Some`.
pub fn get(name: &str) -> Option<World> {
    toml::from_str(source(name)?).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_library_agree() {
        let library: Vec<&str> = LIBRARY.iter().map(|entry| entry.name).collect();
        assert_eq!(library, NAMES);
    }

    #[test]
    fn every_builtin_parses_and_describes_itself() {
        for name in names() {
            let world = get(name).unwrap_or_else(|| panic!("built-in {name} does not parse"));
            assert_eq!(world.name, *name);
            assert_eq!(Some(world.description.as_str()), describe(name));
        }
    }
}
