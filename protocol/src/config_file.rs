//! A configuration in TOML read into its typed form, naming the key at fault: every config of
//! the workspace (the planner's, the ROS 2 face's, the training's, the reasoner's) goes
//! through [`from_toml`], so a value of the wrong type says which dotted key it was
//! (`graph.node_resolution_m is not valid: invalid type: ...`), which `toml`'s own error does
//! not.
//!
//! ```
//! #[derive(serde::Deserialize)]
//! struct Graph { node_resolution_m: f64 }
//! #[derive(serde::Deserialize)]
//! struct File { graph: Graph }
//! let e = fare_protocol::config_file::from_toml::<File>("[graph]\nnode_resolution_m = \"x\"\n")
//!     .err().unwrap();
//! assert!(matches!(&e, fare_protocol::config_file::TomlError::Value { key, .. } if key == "graph.node_resolution_m"));
//! ```

use serde::de::DeserializeOwned;

/// Why TOML did not give the typed value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TomlError {
    /// Not TOML at all, or of the wrong shape at the top (the reader's message says where).
    #[error("not a valid config")]
    Syntax(#[source] toml::de::Error),
    /// A value of the wrong type (or an unknown key, when the type refuses those).
    #[error("{key} is not valid: {message}")]
    Value {
        /// The dotted key (`graph.node_resolution_m`).
        key: String,
        /// What the reader refused, without its position.
        message: String,
    },
    /// A user's file sets a key the defaults do not have (a typo), in [`overlay`].
    #[error("unknown key {key}")]
    UnknownKey {
        /// The dotted key.
        key: String,
    },
    /// A user's file sets a value where the defaults have a table, in [`overlay`].
    #[error("{key} must be a table")]
    NotATable {
        /// The dotted key.
        key: String,
    },
}

/// Sets every key of `over` in `base`, tables merged key by key, refusing a key `base` does
/// not have: a user's file changes the defaults and cannot add to them. Keys are named
/// `prefix` + their dotted path in errors.
///
/// # Errors
/// [`TomlError::UnknownKey`] or [`TomlError::NotATable`] naming the first key at fault
/// (`base` may then hold the keys before it).
pub fn overlay(base: &mut toml::Table, over: toml::Table, prefix: &str) -> Result<(), TomlError> {
    for (k, v) in over {
        let key = format!("{prefix}{k}");
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                overlay(b, o, &format!("{key}."))?
            }
            (Some(toml::Value::Table(_)), _) => return Err(TomlError::NotATable { key }),
            (Some(slot), v) => *slot = v,
            (None, _) => return Err(TomlError::UnknownKey { key }),
        }
    }
    Ok(())
}

/// `T` from TOML `text`.
///
/// # Errors
/// [`TomlError::Syntax`] for text that is not TOML, [`TomlError::Value`] naming the key of a
/// value `T` refuses.
pub fn from_toml<T: DeserializeOwned>(text: &str) -> Result<T, TomlError> {
    named(toml::Deserializer::new(text))
}

/// `T` from an already parsed TOML table (e.g. defaults with a user's keys merged on top).
///
/// # Errors
/// As [`from_toml`].
pub fn from_table<T: DeserializeOwned>(table: toml::Table) -> Result<T, TomlError> {
    named(toml::Value::Table(table))
}

fn named<'de, T, D>(de: D) -> Result<T, TomlError>
where
    T: DeserializeOwned,
    D: serde::Deserializer<'de, Error = toml::de::Error>,
{
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let source = e.into_inner();
        if key.is_empty() || key == "." {
            TomlError::Syntax(source)
        } else {
            TomlError::Value { key, message: source.message().to_string() }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Sensor {
        range_m: f64,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct File {
        sensor: Sensor,
    }

    #[test]
    fn the_key_at_fault_is_named_and_syntax_errors_keep_their_position() {
        match from_toml::<File>("[sensor]\nrange_m = true\n") {
            Err(TomlError::Value { key, message }) => {
                assert_eq!(key, "sensor.range_m");
                assert!(message.contains("invalid type"), "{message}");
            }
            other => panic!("{other:?}"),
        }
        match from_toml::<File>("[sensor]\nrange = 1.0\n") {
            Err(TomlError::Value { key, message }) => {
                assert_eq!(key, "sensor.range");
                assert!(message.contains("unknown field"), "{message}");
            }
            other => panic!("{other:?}"),
        }
        let e = from_toml::<File>("[sensor\n").unwrap_err();
        let TomlError::Syntax(source) = &e else { panic!("{e:?}") };
        assert!(source.to_string().contains("line 1"), "{source}");
        assert_eq!(from_toml::<File>("[sensor]\nrange_m = 8.0\n").unwrap().sensor.range_m, 8.0);
        let t: toml::Table = "[sensor]\nrange_m = 2.0\n".parse().unwrap();
        assert_eq!(from_table::<File>(t).unwrap().sensor.range_m, 2.0);
    }

    #[test]
    fn an_overlay_changes_defaults_and_refuses_new_keys_by_name() {
        let table = |t: &str| t.parse::<toml::Table>().unwrap();
        let mut base = table("[sensor]\nrange_m = 8.0\nstep = 1.0\n");
        overlay(&mut base, table("[sensor]\nrange_m = 4.0\n"), "").unwrap();
        assert_eq!(
            from_table::<toml::Table>(base.clone()).unwrap()["sensor"]["range_m"].as_float(),
            Some(4.0)
        );
        assert_eq!(base["sensor"]["step"].as_float(), Some(1.0), "untouched keys stay");
        let e = overlay(&mut base, table("[sensor]\nrange = 4.0\n"), "ros2.").unwrap_err();
        assert_eq!(e.to_string(), "unknown key ros2.sensor.range");
        let e = overlay(&mut base, table("sensor = 4.0\n"), "").unwrap_err();
        assert_eq!(e.to_string(), "sensor must be a table");
    }
}
