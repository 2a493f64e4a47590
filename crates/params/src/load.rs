//! Loading: presets embedded in the library, TOML files merged over a base preset, dotted
//! `section.key=value` overrides, and one validation at the end.

use crate::{ParamError, ValveParams};
use toml::{Table, Value};

/// A shipped parameter set, embedded at build time from `data/presets/`.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// Name used by `--preset`.
    pub name: &'static str,
    /// One line of what it is.
    pub summary: &'static str,
    /// The TOML text.
    pub text: &'static str,
}

const PRESETS: &[Preset] = &[
    Preset {
        name: "mark1",
        summary: "Mark-1 prototype, L_d = 0.7 L_f (reproduces the thesis's dynamic results); the default",
        text: include_str!("../../../data/presets/mark1.toml"),
    },
    Preset {
        name: "mark1-table3-1",
        summary: "Mark-1 with L_d = 6 mm as printed in Table 3-1 (reproduces Table 3-2)",
        text: include_str!("../../../data/presets/mark1-table3-1.toml"),
    },
    Preset {
        name: "mark2",
        summary: "Mark-2 prototype, L_b = 20 mm (section 5.4-5.6)",
        text: include_str!("../../../data/presets/mark2.toml"),
    },
];

/// The names of the shipped presets, default first.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().map(|p| p.name).collect()
}

/// The TOML text of a shipped preset.
pub fn preset_text(name: &str) -> Result<&'static str, ParamError> {
    PRESETS
        .iter()
        .find(|p| p.name == name)
        .map(|p| p.text)
        .ok_or_else(|| ParamError::UnknownPreset {
            name: name.to_string(),
            available: preset_names().join(", "),
        })
}

/// Where a parameter set comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// The embedded default (`mark1`).
    Default,
    /// A shipped preset by name.
    Preset(String),
    /// A TOML file. It is merged over a base preset: `mark1`, or the one named by a
    /// top-level `base = "NAME"` key, so a file may give only what differs.
    File(std::path::PathBuf),
}

impl Default for ValveParams {
    /// The `mark1` preset.
    fn default() -> Self {
        // The embedded preset is checked by the test suite; this cannot fail at runtime
        // unless the shipped file is edited into an invalid state.
        load(&Source::Default, &[]).unwrap_or_else(|e| panic!("embedded preset mark1: {e}"))
    }
}

fn parse_table(text: &str, origin: &str) -> Result<Table, ParamError> {
    text.parse::<Table>().map_err(|e| ParamError::Syntax {
        origin: origin.to_string(),
        message: e.to_string().trim().to_string(),
    })
}

/// Merge `over` into `base`, recursively for tables.
fn merge(base: &mut Table, over: Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Split `section.key=value` into a dotted path and a TOML value. The value is read as
/// TOML (numbers, booleans, quoted strings); a bare word is taken as a string.
pub fn parse_override(text: &str) -> Result<(Vec<String>, Value), ParamError> {
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| ParamError::BadOverride {
            text: text.to_string(),
        })?;
    let key = key.trim();
    let path: Vec<String> = key.split('.').map(|s| s.trim().to_string()).collect();
    if key.is_empty() || path.iter().any(|s| s.is_empty()) {
        return Err(ParamError::BadOverride {
            text: text.to_string(),
        });
    }
    let value = value.trim();
    let parsed = format!("v = {value}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(value.to_string()));
    Ok((path, parsed))
}

/// Sections whose every key has a default, which a preset may leave out (a `--set`
/// into one of them creates it).
const DEFAULTED_SECTIONS: &[&str] = &[
    "fem",
    "solver",
    "vortex",
    "rotary_vortex",
    "second_stage",
    "losses",
];

fn apply_override(table: &mut Table, path: &[String], value: Value) -> Result<(), ParamError> {
    let dotted = path.join(".");
    let (last, parents) = path.split_last().ok_or_else(|| ParamError::BadOverride {
        text: dotted.clone(),
    })?;
    let mut cur = table;
    // A section with defaults may be absent from a preset; an override creates it.
    if let Some(first) = parents.first()
        && DEFAULTED_SECTIONS.contains(&first.as_str())
        && !cur.contains_key(first)
    {
        cur.insert(first.clone(), Value::Table(Table::new()));
    }
    for (i, seg) in parents.iter().enumerate() {
        let allowed = cur.keys().cloned().collect::<Vec<_>>().join(", ");
        cur = match cur.get_mut(seg) {
            Some(Value::Table(t)) => t,
            Some(_) => {
                return Err(ParamError::BadValue {
                    key: path[..=i].join("."),
                    message: "is a value, not a section".into(),
                });
            }
            None => {
                return Err(ParamError::UnknownKey {
                    key: dotted,
                    allowed,
                });
            }
        };
    }
    cur.insert(last.clone(), value);
    Ok(())
}

/// Turn a serde error with its path into a [`ParamError`] naming the dotted key.
fn deser_error(err: serde_path_to_error::Error<toml::de::Error>) -> ParamError {
    let path = err.path().to_string();
    let msg = err.inner().message().to_string();
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        let (field, expected) = rest.split_once('`').unwrap_or((rest, ""));
        let key = if path == "." || path.is_empty() {
            field.to_string()
        } else if path.ends_with(field) {
            path.clone()
        } else {
            format!("{path}.{field}")
        };
        let allowed = expected
            .trim_start_matches(", expected one of ")
            .trim_start_matches(", expected ")
            .to_string();
        return ParamError::UnknownKey { key, allowed };
    }
    if let Some(rest) = msg.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        let key = if path == "." {
            field.to_string()
        } else {
            format!("{path}.{field}")
        };
        return ParamError::BadValue {
            key,
            message: "is missing".into(),
        };
    }
    ParamError::BadValue {
        key: path,
        message: msg,
    }
}

/// A section of the base that `over` gives as something other than a table (e.g.
/// `[[bimorph]]`, an array of tables, or `bimorph = 3`).
fn check_sections(base: &Table, over: &Table) -> Result<(), ParamError> {
    for (k, v) in over {
        if let (Some(Value::Table(_)), false) = (base.get(k), v.is_table()) {
            let found = match v {
                Value::Array(a) if a.iter().all(Value::is_table) => {
                    format!("an array of tables `[[{k}]]`")
                }
                other => {
                    let t = other.type_str();
                    let a = if t.starts_with(['a', 'e', 'i', 'o', 'u']) {
                        "an"
                    } else {
                        "a"
                    };
                    format!("{a} {t} (`{k} = {other}`)")
                }
            };
            return Err(ParamError::BadValue {
                key: k.clone(),
                message: format!("must be one section `[{k}]` with its keys, not {found}"),
            });
        }
    }
    Ok(())
}

/// Parse, merge over `base`, apply overrides, deserialize and validate.
fn resolve(mut table: Table, overrides: &[&str]) -> Result<ValveParams, ParamError> {
    if !overrides.is_empty() {
        let base = table.clone();
        for o in overrides {
            let (path, value) = parse_override(o)?;
            let value = with_unit(&path, value)?;
            apply_override(&mut table, &path, value)?;
        }
        check_sections(&base, &table)?;
    }
    // Integers are accepted where a float is expected (`layers_per_segment = 13`).
    ints_to_floats(&mut table);
    let params: ValveParams =
        serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(deser_error)?;
    params.validate()?;
    Ok(params)
}

/// A `--set` value written with a unit (`140bar`, `200um`, `10ms`) in the key's SI unit;
/// other values unchanged. A unit of another dimension than the key's, or on a key whose
/// unit is not a plain SI unit, is refused naming the key.
fn with_unit(path: &[String], value: Value) -> Result<Value, ParamError> {
    let Value::String(text) = &value else {
        return Ok(value);
    };
    let Some((_, suffix)) = crate::units::split(text) else {
        return Ok(value);
    };
    if crate::units::unit(suffix).is_none() {
        // Not a unit: a string value such as `bouc-wen` stays a string.
        return Ok(value);
    }
    let key = path.join(".");
    let ranges = ValveParams::default().ranges();
    let si = ranges.iter().find(|r| r.key == key).map(|r| r.unit.clone());
    let bad = |message: String| ParamError::BadValue {
        key: key.clone(),
        message,
    };
    let Some(si) = si else {
        return Err(bad(format!(
            "`{text}`: a unit suffix is read for the numeric keys of the parameter set; give this key as a plain number"
        )));
    };
    let Some(dim) = crate::units::si_dimension(&si) else {
        return Err(bad(format!(
            "`{text}`: this key is in {si}, which takes no unit suffix; give it as a plain number in {si}"
        )));
    };
    crate::units::parse(text, dim, crate::units::si_unit(&si))
        .map(Value::Float)
        .map_err(|e| bad(e.to_string()))
}

fn ints_to_floats(t: &mut Table) {
    for (_, v) in t.iter_mut() {
        match v {
            Value::Integer(i) => *v = Value::Float(*i as f64),
            Value::Table(inner) => ints_to_floats(inner),
            _ => {}
        }
    }
}

/// Load a validated parameter set from a source, with dotted `key=value` overrides. A
/// relative `flow_force.table` path in a file is made relative to the file's folder.
pub fn load(source: &Source, overrides: &[&str]) -> Result<ValveParams, ParamError> {
    let table = match source {
        Source::Default => parse_table(preset_text("mark1")?, "preset mark1")?,
        Source::Preset(name) => parse_table(preset_text(name)?, &format!("preset {name}"))?,
        Source::File(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| ParamError::Io {
                path: path.display().to_string(),
                cause: e,
            })?;
            let mut p = load_str(&text, &path.display().to_string(), overrides)?;
            // A relative table path in a parameter file is relative to that file.
            if let (Some(table), Some(dir)) = (&p.flow_force.table, path.parent()) {
                let t = std::path::Path::new(table);
                if t.is_relative() {
                    p.flow_force.table = Some(dir.join(t).display().to_string());
                }
            }
            return Ok(p);
        }
    };
    resolve(table, overrides)
}

/// Load from TOML text (a whole or partial parameter file) merged over its base preset.
pub fn load_str(text: &str, origin: &str, overrides: &[&str]) -> Result<ValveParams, ParamError> {
    let mut user = parse_table(text, origin)?;
    let base_name = match user.remove("base") {
        None => "mark1".to_string(),
        Some(Value::String(s)) => s,
        Some(other) => {
            return Err(ParamError::BadValue {
                key: "base".into(),
                message: format!("must be a preset name string, got {other}"),
            });
        }
    };
    let mut table = parse_table(preset_text(&base_name)?, &format!("preset {base_name}"))?;
    check_sections(&table, &user)?;
    merge(&mut table, user);
    resolve(table, overrides)
}
