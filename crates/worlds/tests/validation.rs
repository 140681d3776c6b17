//! One test per validation error: each feeds a bad world (TOML text, a
//! small edit of a valid one) and checks that the message names the entity
//! and the offending value. Then syntax errors (file, line, column), JSON,
//! and that every error is reported, not only the first.

use worlds::{ValidationError, World, WorldError};

/// A valid world: a 10 x 4 m flat split by a partition at x = 5 with a
/// 1.6 m doorway, a table in the west room, a lamp, a visitor, a
/// wall-following lap and a waypoint tour through the doorway.
const BASE: &str = r##"
name = "flat"

[[materials]]
name = "paint"
colour = "#c8c8b4"

[[materials]]
name = "wood"
colour = "#8b5a2b"

[[walls]] # wall 0: the outside
points = [[0, 0], [10, 0], [10, 4], [0, 4]]
closed = true
thickness = 0.1
material = "paint"

[[walls]] # wall 1: the partition
points = [[5, 0], [5, 4]]
material = "paint"

[[doors]]
name = "west-east"
centre = [5, 2]
width = 1.6
open = true
material = "wood"

[[furniture]]
name = "table"
shape = { kind = "box", centre = [2, 2], size = [1, 0.6] }
height = 0.75
material = "wood"

[[rooms]]
name = "west"
polygon = [[0, 0], [5, 0], [5, 4], [0, 4]]
floor = "wood"
ceiling = "paint"

[[rooms]]
name = "east"
polygon = [[5, 0], [10, 0], [10, 4], [5, 4]]
floor = "wood"
ceiling = "paint"

[[lights]]
name = "lamp"
position = [2.5, 2, 2.4]

[[people]]
name = "visitor"
path = [[6, 1], [9, 1]]
speed = 1.0
clothing = "#3050a0"

[[routes]]
kind = "wall_follow"
name = "lap"
start = { position = [7, 0.5], heading_deg = 0 }
side = "right"
distance = 0.45

[[routes]]
kind = "waypoints"
name = "tour"
points = [[1, 1], [4, 1], [6, 2], [9, 3]]

[grid]
origin = [0, 0]
cell_size = 6
"##;

/// BASE with `from` replaced by `to` (which must occur exactly once).
fn edit(from: &str, to: &str) -> String {
    assert_eq!(
        BASE.matches(from).count(),
        1,
        "{from:?} must occur once in BASE"
    );
    BASE.replacen(from, to, 1)
}

/// Parse `text` (it must parse) and return its validation errors.
fn errors(text: &str) -> Vec<ValidationError> {
    let world = World::from_toml_str(text, "test.toml").expect("the test world parses");
    world.validation_errors()
}

/// The one error `text` has; fails if it has none or several.
fn only_error(text: &str) -> String {
    let errors = errors(text);
    assert_eq!(errors.len(), 1, "expected one error, got {errors:#?}");
    errors[0].to_string()
}

/// The message of the one error of `text` that mentions all of `parts`
/// (others may follow from the same edit).
fn error_mentioning(text: &str, parts: &[&str]) -> String {
    let messages: Vec<String> = errors(text).iter().map(|e| e.to_string()).collect();
    let found: Vec<&String> = messages
        .iter()
        .filter(|m| parts.iter().all(|p| m.contains(p)))
        .collect();
    assert_eq!(found.len(), 1, "{parts:?} in {messages:#?}");
    found[0].clone()
}

fn assert_mentions(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            message.contains(part),
            "{message:?} does not mention {part:?}"
        );
    }
}

#[test]
fn the_base_world_is_valid() {
    let world = World::from_toml_str(BASE, "base.toml").unwrap();
    assert_eq!(world.validation_errors(), vec![]);
    assert!(world.validate().is_ok());
}

#[test]
fn unknown_material() {
    let message = only_error(&edit(
        "points = [[5, 0], [5, 4]]\nmaterial = \"paint\"",
        "points = [[5, 0], [5, 4]]\nmaterial = \"paitn\"",
    ));
    assert_mentions(&message, &["wall 1", "\"paitn\"", "paint, wood"]);
    let message = only_error(&edit(
        "name = \"east\"\npolygon = [[5, 0], [10, 0], [10, 4], [5, 4]]\nfloor = \"wood\"",
        "name = \"east\"\npolygon = [[5, 0], [10, 0], [10, 4], [5, 4]]\nfloor = \"lino\"",
    ));
    assert_mentions(&message, &["room \"east\"", "floor", "\"lino\""]);
}

#[test]
fn unknown_room() {
    let world = World::from_toml_str(BASE, "base.toml").unwrap();
    assert_eq!(world.room("east").unwrap().name, "east");
    let error = world.room("kitchen").unwrap_err();
    assert!(matches!(error, WorldError::UnknownRoom { .. }));
    assert_mentions(&error.to_string(), &["\"kitchen\"", "west, east"]);
    let error = world.route("grand-tour").unwrap_err();
    assert_mentions(&error.to_string(), &["\"grand-tour\"", "lap, tour"]);
}

#[test]
fn duplicate_names() {
    let message = only_error(&edit("name = \"tour\"", "name = \"lap\""));
    assert_mentions(&message, &["route \"lap\"", "twice", "routes", "0 and 1"]);
}

#[test]
fn door_not_on_a_wall() {
    let message = only_error(&edit("centre = [5, 2]", "centre = [5.5, 2]"));
    // 0.5 m from the partition's centre line; allowed 0.05 + 0.01.
    assert_mentions(
        &message,
        &[
            "door \"west-east\"",
            "[5.500, 2.000]",
            "0.500 m",
            "wall 1",
            "0.060 m",
        ],
    );
}

#[test]
fn door_running_past_the_end_of_its_wall() {
    // Centred 3.5 m up a 4 m partition, a 1.6 m door would reach 4.3 m.
    // (The tour's legs then cross the partition below the doorway, too.)
    error_mentioning(
        &edit("centre = [5, 2]", "centre = [5, 3.5]"),
        &[
            "door \"west-east\"",
            "1.600 m wide",
            "3.500 m along",
            "wall 1",
        ],
    );
}

#[test]
fn overlapping_rooms() {
    // East starts at x = 4.5: 0.5 x 4 m inside the west room.
    let text = edit(
        "polygon = [[5, 0], [10, 0], [10, 4], [5, 4]]",
        "polygon = [[4.5, 0], [10, 0], [10, 4], [4.5, 4]]",
    );
    let message = only_error(&text);
    assert_mentions(&message, &["room \"west\"", "room \"east\"", "2.000 m²"]);
}

#[test]
fn rooms_sharing_an_edge_do_not_overlap() {
    // The base world's rooms share x = 5; written clockwise, still fine.
    let text = edit(
        "polygon = [[5, 0], [10, 0], [10, 4], [5, 4]]",
        "polygon = [[5, 4], [10, 4], [10, 0], [5, 0]]",
    );
    assert_eq!(errors(&text), vec![]);
}

#[test]
fn self_crossing_room() {
    let text = edit(
        "polygon = [[0, 0], [5, 0], [5, 4], [0, 4]]",
        "polygon = [[0, 0], [5, 4], [5, 0], [0, 4]]",
    );
    let all = errors(&text);
    let message = all[0].to_string();
    assert_mentions(&message, &["room \"west\"", "crosses itself"]);
}

#[test]
fn route_start_inside_a_wall() {
    // 2 cm from the outside wall's centre line, inside its 5 cm half thickness.
    let message = only_error(&edit(
        "start = { position = [7, 0.5], heading_deg = 0 }",
        "start = { position = [7, 0.02], heading_deg = 0 }",
    ));
    assert_mentions(
        &message,
        &["route \"lap\"", "start", "[7.000, 0.020]", "wall 0"],
    );
}

#[test]
fn route_start_inside_furniture() {
    // (The legs to and from (2, 2) then cross the table's edges, too.)
    let text = edit(
        "points = [[1, 1], [4, 1], [6, 2], [9, 3]]",
        "points = [[2, 2], [4, 1], [6, 2], [9, 3]]",
    );
    error_mentioning(
        &text,
        &[
            "route \"tour\"",
            "waypoint 0 [2.000, 2.000]",
            "furniture \"table\"",
        ],
    );
    error_mentioning(&text, &["route \"tour\"", "leg 0", "furniture \"table\""]);
}

#[test]
fn wall_following_with_no_wall_on_that_side() {
    // Facing east at (7, 2), the nearest surface on the right is the south
    // wall's face, 2 - 0.05 = 1.95 m away; the reach is 0.45 + 0.5 = 0.95 m.
    let message = only_error(&edit(
        "start = { position = [7, 0.5], heading_deg = 0 }",
        "start = { position = [7, 2], heading_deg = 0 }",
    ));
    assert_mentions(
        &message,
        &[
            "route \"lap\"",
            "right",
            "0.950 m",
            "[7.000, 2.000]",
            "1.950 m away",
        ],
    );
}

#[test]
fn wall_following_that_cannot_be_traced() {
    // A following distance of 1.2 m from the south face (y = 0.05), but a
    // bench (x 6.5 .. 7.5, y 1.5 .. 1.9) stands over the start (7, 0.5):
    // the gap between them is 1.45 m, less than 2 x 1.2 m, so no point
    // near the start keeps the distance from both.
    let text = edit("distance = 0.45", "distance = 1.2")
        + "\n[[furniture]]\nname = \"bench\"\nheight = 1\nmaterial = \"wood\"\n\
           shape = { kind = \"box\", centre = [7, 1.7], size = [1, 0.4] }\n";
    let message = only_error(&text);
    assert_mentions(&message, &["route \"lap\"", "cannot be followed", "1.2 m"]);
}

#[test]
fn waypoint_leg_through_a_wall() {
    // (4, 1) to (6, 1) crosses the partition at y = 1, below the doorway
    // (y 1.2 .. 2.8).
    let message = only_error(&edit(
        "points = [[1, 1], [4, 1], [6, 2], [9, 3]]",
        "points = [[1, 1], [4, 1], [6, 1], [9, 3]]",
    ));
    assert_mentions(
        &message,
        &[
            "route \"tour\"",
            "leg 1",
            "[4.000, 1.000]",
            "[6.000, 1.000]",
            "wall 1",
        ],
    );
}

#[test]
fn waypoint_leg_through_a_closed_door() {
    // Closed, the door blocks legs 1 and 3 (both cross at y 1.5 .. 2); the
    // wall-following lap then stays in the east room, which is fine.
    let all = errors(&edit("open = true", "open = false"));
    let messages: Vec<String> = all.iter().map(|e| e.to_string()).collect();
    assert_eq!(messages.len(), 2, "{messages:#?}");
    assert_mentions(
        &messages[0],
        &["route \"tour\"", "leg 1", "door \"west-east\""],
    );
    assert_mentions(
        &messages[1],
        &["route \"tour\"", "leg 3", "door \"west-east\""],
    );
}

#[test]
fn non_finite_negative_and_zero_sizes() {
    let text = edit("thickness = 0.1", "thickness = nan")
        .replacen("width = 1.6", "width = -1.6", 1)
        .replacen("height = 0.75", "height = inf", 1)
        .replacen("speed = 1.0", "speed = 0", 1)
        .replacen("distance = 0.45", "distance = -0.45", 1)
        .replacen("cell_size = 6", "cell_size = 0", 1)
        + "\n[[furniture]]\nname = \"pillar\"\nheight = 2\nmaterial = \"wood\"\n\
           shape = { kind = \"cylinder\", centre = [8, 3], radius = 0.0 }\n";
    let messages: Vec<String> = errors(&text).iter().map(|e| e.to_string()).collect();
    let expect = [
        ("wall 0", "thickness is NaN"),
        ("door \"west-east\"", "width is -1.6"),
        ("furniture \"table\"", "height is inf"),
        ("furniture \"pillar\"", "shape.radius is 0"),
        ("person \"visitor\"", "speed is 0"),
        ("route \"lap\"", "distance is -0.45"),
        ("location grid", "cell_size is 0"),
    ];
    for (entity, value) in expect {
        assert!(
            messages
                .iter()
                .any(|m| m.contains(entity) && m.contains(value)),
            "no error naming {entity} and {value:?} in {messages:#?}"
        );
    }
}

#[test]
fn coordinates_must_be_finite_and_in_range() {
    let message = only_error(&edit(
        "position = [2.5, 2, 2.4]",
        "position = [2.5, 2, 1e9]",
    ));
    assert_mentions(&message, &["light \"lamp\"", "position.z", "1000000000"]);
}

#[test]
fn light_outside_every_room() {
    let message = only_error(&edit("position = [2.5, 2, 2.4]", "position = [12, 2, 2.4]"));
    assert_mentions(
        &message,
        &["light \"lamp\"", "[12.000, 2.000]", "outside every room"],
    );
}

#[test]
fn person_outside_every_room() {
    let all = errors(&edit("path = [[6, 1], [9, 1]]", "path = [[6, 1], [12, 1]]"));
    let messages: Vec<String> = all.iter().map(|e| e.to_string()).collect();
    assert!(
        messages
            .iter()
            .any(|m| m.contains("person \"visitor\"") && m.contains("path[1] [12.000, 1.000]")),
        "{messages:#?}"
    );
    // Walking from (6, 1) to (12, 1) also goes through the outside wall.
    assert!(messages.iter().any(|m| m.contains("passes through wall 0")));
}

#[test]
fn a_world_without_rooms() {
    let start = BASE.find("[[rooms]]").unwrap();
    let end = BASE.find("[[lights]]").unwrap();
    let text = format!("{}{}", &BASE[..start], &BASE[end..]);
    let all = errors(&text);
    assert_eq!(all, vec![ValidationError::NoRooms], "{all:#?}");
    assert_mentions(&all[0].to_string(), &["no rooms"]);
}

#[test]
fn polygons_and_polylines_with_too_few_points() {
    let text = edit(
        "polygon = [[0, 0], [5, 0], [5, 4], [0, 4]]",
        "polygon = [[0, 0], [5, 0]]",
    );
    let all = errors(&text);
    let message = all[0].to_string();
    assert_mentions(
        &message,
        &["room \"west\"", "polygon has 2 point(s)", "at least 3"],
    );
    let message = only_error(&edit("path = [[6, 1], [9, 1]]", "path = [[6, 1]]"));
    assert_mentions(
        &message,
        &["person \"visitor\"", "path has 1 point(s)", "at least 2"],
    );
}

#[test]
fn repeated_points_and_schedules_out_of_order() {
    let text = edit("path = [[6, 1], [9, 1]]", "path = [[6, 1], [6, 1], [9, 1]]").replacen(
        "open = true",
        "open = true\nschedule = [{ time = 10, open = false }, { time = 5, open = true }]",
        1,
    );
    let messages: Vec<String> = errors(&text).iter().map(|e| e.to_string()).collect();
    assert_eq!(messages.len(), 2, "{messages:#?}");
    assert_mentions(
        &messages[0],
        &["door \"west-east\"", "schedule[1] at 5 s", "10 s"],
    );
    assert_mentions(
        &messages[1],
        &["person \"visitor\"", "path[1]", "[6.000, 1.000]"],
    );
}

#[test]
fn every_error_is_reported_not_only_the_first() {
    let text = edit(
        "material = \"paint\"\n\n[[walls]] # wall 1",
        "material = \"x\"\n\n[[walls]] # wall 1",
    )
    .replacen("position = [2.5, 2, 2.4]", "position = [-3, 2, 2.4]", 1)
    .replacen("name = \"tour\"", "name = \"lap\"", 1);
    let world = World::from_toml_str(&text, "three.toml").unwrap();
    let error = world.validate().unwrap_err();
    assert_eq!(error.errors.len(), 3, "{error}");
    let message = error.to_string();
    assert_mentions(
        &message,
        &[
            "world \"flat\"",
            "3 errors",
            "wall 0",
            "light \"lamp\"",
            "route \"lap\"",
        ],
    );
}

#[test]
fn toml_syntax_errors_name_file_line_and_column() {
    // Line 3 is missing its closing bracket: the parser finds out at the
    // start of line 4, where a comma or `]` should be.
    let text = "name = \"x\"\n[[walls]]\npoints = [[0, 0], [1, 0]\nmaterial = \"m\"\n";
    let error = World::from_toml_str(text, "broken.toml").unwrap_err();
    match &error {
        WorldError::Syntax {
            file, line, column, ..
        } => {
            assert_eq!(file, "broken.toml");
            assert_eq!((*line, *column), (4, 1), "{error}");
        }
        other => panic!("{other:?}"),
    }
    assert!(
        error.to_string().starts_with("broken.toml:4:1: TOML error"),
        "{error}"
    );
}

#[test]
fn toml_type_errors_and_unknown_fields_name_the_line() {
    // A string where a number belongs, on line 8 column 9.
    let text = edit("width = 1.6", "width = \"wide\"");
    let line = text.lines().position(|l| l == "width = \"wide\"").unwrap() + 1;
    let error = World::from_toml_str(&text, "typed.toml")
        .unwrap_err()
        .to_string();
    assert!(
        error.starts_with(&format!("typed.toml:{line}:9:")),
        "{error}"
    );
    // A misspelt key: deny_unknown_fields names it and where it is.
    let text = edit("thickness = 0.1", "thicknes = 0.1");
    let line = text.lines().position(|l| l == "thicknes = 0.1").unwrap() + 1;
    let error = World::from_toml_str(&text, "typo.toml")
        .unwrap_err()
        .to_string();
    assert!(error.starts_with(&format!("typo.toml:{line}:")), "{error}");
    assert!(error.contains("thicknes"), "{error}");
    // A bad colour.
    let error = World::from_toml_str(&edit("#3050a0", "blue"), "c.toml")
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("\"blue\"") && error.contains("#rrggbb"),
        "{error}"
    );
}

#[test]
fn json_syntax_errors_name_line_and_column() {
    let text = "{\n  \"name\": \"x\",\n  \"walls\": [1,]\n}";
    let error = World::from_json_str(text, "broken.json").unwrap_err();
    match &error {
        WorldError::Syntax {
            line,
            column,
            format,
            ..
        } => {
            assert_eq!((*line, *format), (3, "JSON"), "{error}");
            assert!(*column > 1);
        }
        other => panic!("{other:?}"),
    }
    assert!(error.to_string().starts_with("broken.json:3:"), "{error}");
}

#[test]
fn json_is_accepted_and_round_trips() {
    let world = World::from_toml_str(BASE, "base.toml").unwrap();
    let json = world.to_json_string().unwrap();
    let again = World::from_json_str(&json, "base.json").unwrap();
    assert_eq!(again, world);
    assert!(again.validate().is_ok());
    let toml = world.to_toml_string().unwrap();
    assert_eq!(World::from_toml_str(&toml, "again.toml").unwrap(), world);
}

#[test]
fn files_load_by_extension_and_open_validates() {
    let dir = std::env::temp_dir().join(format!("worlds-validation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("flat.toml");
    std::fs::write(&good, BASE).unwrap();
    assert_eq!(World::open(&good).unwrap().name, "flat");
    let json = dir.join("flat.JSON");
    let world = World::load(&good).unwrap();
    std::fs::write(&json, world.to_json_string().unwrap()).unwrap();
    assert_eq!(World::open(&json).unwrap(), world);
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, edit("speed = 1.0", "speed = -2")).unwrap();
    let error = World::open(&bad).unwrap_err().to_string();
    assert!(
        error.contains("bad.toml") && error.contains("speed is -2"),
        "{error}"
    );
    let missing = World::load(dir.join("missing.toml")).unwrap_err();
    assert!(matches!(missing, WorldError::Io { .. }), "{missing}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// BASE with a material of every texture kind and schedules on the door
/// and the lamp: every number the format has appears at least once.
fn every_number_world() -> World {
    let text = BASE.replacen(
        "open = true",
        "open = true\nschedule = [{ time = 5, open = false }, { time = 10, open = true }]",
        1,
    ) + r##"
[[materials]]
name = "striped"
colour = "#808080"
texture = { kind = "stripes", period = 0.5, width = 0.1, colour = "#202020" }

[[materials]]
name = "checked"
colour = "#808080"
texture = { kind = "checks", size = 0.3, colour = "#202020" }
acoustic = { specular = false, critical_angle_deg = 40 }

[[materials]]
name = "noisy"
colour = "#808080"
texture = { kind = "noise", scale = 0.2, amplitude = 0.1, seed = 3 }

[[materials]]
name = "postered"
colour = "#808080"
texture = { kind = "poster", offset = 1, elevation = 1, width = 0.6, height = 0.9, colour = "#202020" }

[[furniture]]
name = "pillar"
shape = { kind = "cylinder", centre = [8, 3], radius = 0.2 }
height = 2
material = "wood"
"##;
    let text = text.replacen(
        "position = [2.5, 2, 2.4]",
        "position = [2.5, 2, 2.4]\nintensity = 2\nschedule = [{ time = 3, level = 0.5 }]",
        1,
    );
    let world = World::from_toml_str(&text, "every-number.toml").unwrap();
    assert_eq!(world.validation_errors(), vec![], "the test world is valid");
    world
}

/// The schema node describing `value` at `node`, `$ref`s followed.
fn resolve<'s>(
    schema: &'s serde_json::Value,
    mut node: &'s serde_json::Value,
) -> &'s serde_json::Value {
    while let Some(reference) = node["$ref"].as_str() {
        let name = reference.trim_start_matches("#/$defs/");
        node = &schema["$defs"][name];
    }
    node
}

/// Every numeric leaf of `value` described by `node`: its path (a list of
/// keys and indices) and its schema node.
fn leaves<'s>(
    schema: &'s serde_json::Value,
    node: &'s serde_json::Value,
    value: &serde_json::Value,
    path: Vec<serde_json::Value>,
    out: &mut Vec<(Vec<serde_json::Value>, &'s serde_json::Value)>,
) {
    use serde_json::Value;
    let node = resolve(schema, node);
    // Tagged enums (`oneOf`, by the `kind` const) and options (`anyOf` with null).
    let variants = node["oneOf"].as_array().or(node["anyOf"].as_array());
    if let Some(variants) = variants {
        let chosen = variants
            .iter()
            .map(|v| resolve(schema, v))
            .find(|v| match value {
                Value::Object(map) => {
                    v["properties"]["kind"]["const"] == map["kind"]
                        || map.get("kind").is_none() && v["type"] == "object"
                }
                Value::Null => v["type"] == "null",
                _ => v["type"] != "null",
            });
        if let Some(chosen) = chosen {
            leaves(schema, chosen, value, path, out);
        }
        return;
    }
    match value {
        Value::Number(_) => out.push((path, node)),
        Value::Object(map) => {
            for (key, v) in map {
                let mut p = path.clone();
                p.push(Value::String(key.clone()));
                leaves(schema, &node["properties"][key], v, p, out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                let item = match node["prefixItems"].get(i) {
                    Some(prefix) => prefix,
                    None => &node["items"],
                };
                let mut p = path.clone();
                p.push(Value::from(i));
                leaves(schema, item, v, p, out);
            }
        }
        _ => {}
    }
}

fn set(value: &mut serde_json::Value, path: &[serde_json::Value], to: serde_json::Value) {
    let mut at = value;
    for key in path {
        at = match key {
            serde_json::Value::String(k) => &mut at[k.as_str()],
            serde_json::Value::Number(i) => &mut at[i.as_u64().unwrap() as usize],
            _ => unreachable!(),
        };
    }
    *at = to;
}

#[test]
fn every_number_out_of_its_schema_range_is_refused_with_the_range() {
    use worlds::ranges::Num;
    let schema: serde_json::Value =
        serde_json::from_str(&worlds::schema::world_schema_json()).unwrap();
    let world = every_number_world();
    let value = serde_json::to_value(&world).unwrap();
    let mut found = Vec::new();
    leaves(&schema, &schema, &value, Vec::new(), &mut found);
    assert!(found.len() > 60, "only {} numbers", found.len());
    let mut refused = 0;
    for (path, node) in found {
        let (min, max) = (
            node["minimum"].as_f64().unwrap(),
            node["maximum"].as_f64().unwrap(),
        );
        let where_ = serde_json::to_string(&path).unwrap();
        let range_text = format!("{} ..= {}", Num(min), Num(max));
        let span = (max - min).max(1.0);
        let mut bad = vec![min - span, max + span, 1e308, -1e308];
        if min > 0.0 {
            bad.push(1e-320);
        }
        for v in bad.into_iter().filter(|v| *v < min || *v > max) {
            let mut edited = value.clone();
            set(&mut edited, &path, serde_json::json!(v));
            // Integers (laps, seeds) that do not fit their type do not parse:
            // refused before validation.
            let Ok(edited) = serde_json::from_value::<World>(edited) else {
                continue;
            };
            let messages: Vec<String> = edited
                .validation_errors()
                .iter()
                .map(|e| e.to_string())
                .collect();
            assert!(
                messages
                    .iter()
                    .any(|m| m.contains(&range_text) && m.contains(&Num(v).to_string())),
                "{where_} = {v}: no error giving the value and the range {range_text} in {messages:#?}"
            );
            assert!(
                messages.iter().all(|m| m.len() < 400),
                "{where_} = {v}: a long message in {messages:#?}"
            );
            refused += 1;
        }
        for v in [min, max] {
            let mut edited = value.clone();
            set(&mut edited, &path, serde_json::json!(v));
            let Ok(edited) = serde_json::from_value::<World>(edited) else {
                continue;
            };
            let messages: Vec<String> = edited
                .validation_errors()
                .iter()
                .map(|e| e.to_string())
                .collect();
            assert!(
                !messages.iter().any(|m| m.contains("allowed")),
                "{where_} = {v} is within {range_text} but refused: {messages:#?}"
            );
        }
    }
    assert!(refused > 200, "only {refused} refusals checked");
}

#[test]
fn absurd_values_from_the_field_report_are_refused() {
    // The values that passed validation before ranges (issue 14).
    for (from, to, parts) in [
        (
            "height = 0.75",
            "height = 1e-320",
            &["furniture \"table\"", "1e-320", "0.02 ..= 10 m"][..],
        ),
        (
            "width = 1.6",
            "width = 1e308",
            &["door \"west-east\"", "1e308", "0.3 ..= 20 m"],
        ),
        (
            "speed = 1.0",
            "speed = 1e308",
            &["person \"visitor\"", "speed is 1e308", "m/s"],
        ),
        (
            "cell_size = 6",
            "cell_size = 1e-9",
            &["location grid", "cell_size is 1e-9", "0.5 ..= 1000 m"],
        ),
        (
            "distance = 0.45",
            "distance = 0.01",
            &["route \"lap\"", "distance is 0.01", "0.4 ..= 1.2 m"],
        ),
        (
            "distance = 0.45",
            "distance = 1.4",
            &["route \"lap\"", "distance is 1.4", "0.4 ..= 1.2 m"],
        ),
    ] {
        let message = error_mentioning(&edit(from, to), parts);
        assert!(message.len() < 200, "{message}");
    }
    let laps = edit("name = \"tour\"", "name = \"tour\"\nlaps = 4294967295");
    error_mentioning(
        &laps,
        &["route \"tour\"", "laps is 4294967295", "1 ..= 100"],
    );
    let wall = edit("thickness = 0.1", "thickness = 0.1\nheight = 1e-320");
    error_mentioning(&wall, &["wall 0", "height is 1e-320", "0.3 ..= 20 m"]);
    let light = edit(
        "position = [2.5, 2, 2.4]",
        "position = [2.5, 2, 2.4]\nintensity = 1e308",
    );
    error_mentioning(
        &light,
        &["light \"lamp\"", "intensity is 1e308", "0 ..= 1000"],
    );
}

#[test]
fn a_world_without_routes() {
    let start = BASE.find("[[routes]]").unwrap();
    let end = BASE.find("[grid]").unwrap();
    let text = format!("{}{}", &BASE[..start], &BASE[end..]);
    let all = errors(&text);
    assert_eq!(all, vec![ValidationError::NoRoutes], "{all:#?}");
    assert_mentions(&all[0].to_string(), &["no routes", "[[routes]]"]);
}

#[test]
fn a_persons_schedule_out_of_order_or_out_of_range_is_refused_naming_them() {
    let schedule = "path = [[6, 1], [9, 1]]\nschedule = [{ time = 30, activity = \"stand\" }, \
                    { time = 20, activity = \"walk\" }, { time = -5, activity = \"away\" }]";
    let messages: Vec<String> = errors(&edit("path = [[6, 1], [9, 1]]", schedule))
        .iter()
        .map(|e| e.to_string())
        .collect();
    assert!(
        messages.iter().any(|m| m.contains("person \"visitor\"")
            && m.contains("schedule[1] at 20 s")
            && m.contains("30 s")),
        "{messages:#?}"
    );
    assert!(
        messages
            .iter()
            .any(|m| m.contains("person \"visitor\"") && m.contains("schedule[2].time")),
        "{messages:#?}"
    );
    // In order and in range: valid.
    let good = "path = [[6, 1], [9, 1]]\nschedule = [{ time = 0, activity = \"away\" }, \
                { time = 20, activity = \"walk\" }, { time = 40, activity = \"stand\" }]";
    let world: worlds::World = toml::from_str(&edit("path = [[6, 1], [9, 1]]", good)).unwrap();
    assert!(world.validate().is_ok());
}

#[test]
fn a_window_or_daylight_out_of_range_is_refused_naming_it() {
    let text = format!(
        "{}\n[[windows]]\nname = \"w\"\ncentre = [2, 0.05]\nfacing_deg = 90\nwidth = 50\nheight = 1\n[daylight]\nhour = 25\n",
        edit("path = [[6, 1], [9, 1]]", "path = [[6, 1], [9, 1]]")
    );
    let messages: Vec<String> = errors(&text).iter().map(|e| e.to_string()).collect();
    assert!(
        messages
            .iter()
            .any(|m| m.contains("window \"w\"") && m.contains("width") && m.contains("50")),
        "{messages:#?}"
    );
    assert!(
        messages
            .iter()
            .any(|m| m.contains("daylight") && m.contains("hour") && m.contains("25")),
        "{messages:#?}"
    );
}

#[test]
fn a_window_must_lie_in_a_wall_and_the_error_names_it_and_the_value() {
    let with = |window: &str| format!("{BASE}\n[[windows]]\nname = \"w\"\n{window}\n");
    // On the south wall's inner face (centre line y = 0, 0.1 m thick),
    // facing north into the room, 2 m of glass in a 5 m stretch: valid.
    let good = with("centre = [2, 0.05]\nfacing_deg = 90\nwidth = 2\nheight = 1.2");
    assert!(errors(&good).is_empty(), "{:#?}", errors(&good));
    // In the middle of the room: 0.95 m from the nearest wall face.
    let message = only_error(&with(
        "centre = [2, 1]\nfacing_deg = 90\nwidth = 1\nheight = 1",
    ));
    assert!(
        message.contains("window \"w\"")
            && message.contains("[2.000, 1.000]")
            && message.contains("0.950 m")
            && message.contains("must lie in a wall"),
        "{message}"
    );
    // Facing along the wall, not out of it.
    let message = only_error(&with(
        "centre = [2, 0.05]\nfacing_deg = 0\nwidth = 1\nheight = 1",
    ));
    assert!(
        message.contains("window \"w\"")
            && message.contains("facing_deg, degrees off square, 90.000"),
        "{message}"
    );
    // Running past the wall's corner at x = 0: 1.5 m centred 0.5 m from it.
    let message = only_error(&with(
        "centre = [0.5, 0.05]\nfacing_deg = 90\nwidth = 1.5\nheight = 1",
    ));
    assert!(
        message.contains("window \"w\"") && message.contains("width 1.500"),
        "{message}"
    );
    // Taller than the wall (2.5 m): sill 0.9 m + 2 m.
    let message = only_error(&with(
        "centre = [2, 0.05]\nfacing_deg = 90\nwidth = 1\nheight = 2",
    ));
    assert!(
        message.contains("sill + height 2.900") && message.contains("2.500"),
        "{message}"
    );
}
