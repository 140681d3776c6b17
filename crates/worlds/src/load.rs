//! Reading and writing world files.
//!
//! TOML is the main format; JSON is accepted too (the same fields, as the
//! schema in `schema/world.schema.json` describes). Parsing only checks
//! syntax and types; [`World::validate`] checks meaning. [`World::open`] does
//! both.
//!
//! A syntax or type error names the file, line and column:
//!
//! ```
//! let error = worlds::World::from_toml_str("name = \"x\"\nwalls = 3\n", "bad.toml").unwrap_err();
//! assert!(error.to_string().starts_with("bad.toml:2:9: TOML error"), "{error}");
//! ```

use std::path::Path;

use crate::error::WorldError;
use crate::model::World;

/// Line and column (both from 1, column in characters) of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// Where a TOML or JSON text failed to parse or to match its format, and
/// why: the parts of a syntax error, shared by every text format of the
/// project (worlds here, scenarios in `scenarios`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SyntaxError {
    /// The file (or other source name) the text came from.
    pub file: String,
    /// `TOML` or `JSON`.
    pub format: &'static str,
    /// Line, counting from 1.
    pub line: usize,
    /// Column in characters, counting from 1.
    pub column: usize,
    /// What the parser said.
    pub message: String,
}

/// Parse TOML `text` (from `source`) into a `T`; a syntax or type error
/// gives the line and column.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    source: &str,
) -> Result<T, SyntaxError> {
    toml::from_str(text).map_err(|error: toml::de::Error| {
        let (line, column) = error
            .span()
            .map_or((1, 1), |span| line_column(text, span.start));
        SyntaxError {
            file: source.to_string(),
            format: "TOML",
            line,
            column,
            message: error.message().trim_end().to_string(),
        }
    })
}

/// Parse JSON `text` (from `source`) into a `T`; a syntax or type error
/// gives the line and column.
pub fn parse_json<T: serde::de::DeserializeOwned>(
    text: &str,
    source: &str,
) -> Result<T, SyntaxError> {
    serde_json::from_str(text).map_err(|error| {
        let message = error.to_string();
        // serde_json appends " at line L column C"; we give those apart.
        let message = match message.rfind(" at line ") {
            Some(i) => message[..i].to_string(),
            None => message,
        };
        SyntaxError {
            file: source.to_string(),
            format: "JSON",
            line: error.line().max(1),
            column: error.column().max(1),
            message,
        }
    })
}

impl From<SyntaxError> for WorldError {
    fn from(e: SyntaxError) -> Self {
        WorldError::Syntax {
            file: e.file,
            format: e.format,
            line: e.line,
            column: e.column,
            message: e.message,
        }
    }
}

impl World {
    /// Parse a world from TOML text. `source` names where the text came from
    /// (a file path, `built-in duckett-a`) for error messages.
    pub fn from_toml_str(text: &str, source: &str) -> Result<World, WorldError> {
        Ok(parse_toml(text, source)?)
    }

    /// Parse a world from JSON text. `source` names where the text came
    /// from, for error messages.
    pub fn from_json_str(text: &str, source: &str) -> Result<World, WorldError> {
        Ok(parse_json(text, source)?)
    }

    /// Read a world file, TOML or JSON by its extension (`.toml`, `.json`,
    /// either case). Checks syntax and types only; see [`World::open`].
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        let path = path.as_ref();
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let parse = match extension.as_deref() {
            Some("toml") => World::from_toml_str,
            Some("json") => World::from_json_str,
            _ => {
                return Err(WorldError::UnknownExtension {
                    path: path.to_path_buf(),
                });
            }
        };
        let text = std::fs::read_to_string(path).map_err(|error| WorldError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        parse(&text, &path.display().to_string())
    }

    /// Read a world file ([`World::load`]) and validate it
    /// ([`World::validate`]); validation errors come back as
    /// [`WorldError::Invalid`] naming the file.
    pub fn open(path: impl AsRef<Path>) -> Result<World, WorldError> {
        let path = path.as_ref();
        let world = World::load(path)?;
        world.validate().map_err(|mut errors| {
            errors.source = Some(path.display().to_string());
            WorldError::Invalid(errors)
        })?;
        Ok(world)
    }

    /// The world as TOML text that [`World::from_toml_str`] reads back to an
    /// equal world.
    pub fn to_toml_string(&self) -> Result<String, WorldError> {
        toml::to_string_pretty(self).map_err(|error| WorldError::Serialize {
            world: self.name.clone(),
            message: error.to_string(),
        })
    }

    /// The world as pretty-printed JSON text.
    pub fn to_json_string(&self) -> Result<String, WorldError> {
        serde_json::to_string_pretty(self).map_err(|error| WorldError::Serialize {
            world: self.name.clone(),
            message: error.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_of_offsets() {
        let text = "ab\ncdé\nf";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 3), (2, 1));
        // Bytes: a0 b1 \n2 c3 d4 é5-6 \n7 f8 ('é' takes two bytes).
        assert_eq!(line_column(text, 8), (3, 1));
        // An offset inside 'é' (byte 6) backs up to its start: column 3.
        assert_eq!(line_column(text, 6), (2, 3));
        assert_eq!(line_column(text, 1000), (3, 2));
    }

    #[test]
    fn unknown_extension_is_an_error() {
        let error = World::load("plan.yaml").unwrap_err();
        assert!(
            matches!(error, WorldError::UnknownExtension { .. }),
            "{error}"
        );
    }
}
