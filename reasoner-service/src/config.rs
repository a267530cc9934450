//! Configuration of the reasoner service: a TOML file (heuristic weights, strategy name) and
//! a Zenoh JSON5 file, with command-line overrides applied on top.

use crate::heuristic::HeuristicWeights;
use crate::service::ServiceConfig;
use serde::Deserialize;
use std::path::Path;

/// The TOML file as written; every key optional.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    strategy: Option<String>,
    #[serde(default)]
    weights: Weights,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Weights {
    utility: Option<f64>,
    distance: Option<f64>,
    periphery: Option<f64>,
    switch_margin: Option<f64>,
}

/// Reads the service configuration; `None` gives the defaults.
pub fn load_service_config(path: Option<&Path>) -> Result<ServiceConfig, String> {
    let mut cfg = ServiceConfig::default();
    let Some(path) = path else { return Ok(cfg) };
    let name = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| format!("config {name}: {e}"))?;
    let f: File = toml::from_str(&text).map_err(|e| format!("config {name}: {}", e.message()))?;
    let w = HeuristicWeights::default();
    let pick = |v: Option<f64>, d: f64, key: &str| match v {
        Some(v) if v.is_finite() && v >= 0.0 => Ok(v),
        Some(v) => {
            Err(format!("config {name}: weights.{key} must be a finite number >= 0, got {v}"))
        }
        None => Ok(d),
    };
    cfg.weights = HeuristicWeights {
        utility: pick(f.weights.utility, w.utility, "utility")?,
        distance: pick(f.weights.distance, w.distance, "distance")?,
        periphery: pick(f.weights.periphery, w.periphery, "periphery")?,
        switch_margin: pick(f.weights.switch_margin, w.switch_margin, "switch_margin")?,
    };
    if let Some(s) = f.strategy {
        cfg.strategy = s;
    }
    Ok(cfg)
}

/// A Zenoh config: the JSON5 file if given (else zenoh's defaults with multicast scouting
/// off), then `--mode`, `--connect` and `--listen` on top.
pub fn zenoh_config(
    file: Option<&Path>,
    mode: Option<&str>,
    connect: &[String],
    listen: &[String],
) -> Result<zenoh::Config, String> {
    let mut c = match file {
        Some(p) => {
            zenoh::Config::from_file(p).map_err(|e| format!("zenoh config {}: {e}", p.display()))?
        }
        None => {
            let mut c = zenoh::Config::default();
            c.insert_json5("scouting/multicast/enabled", "false").map_err(|e| e.to_string())?;
            c
        }
    };
    let json_list = |v: &[String]| serde_json::to_string(v).unwrap_or_else(|_| "[]".into());
    if let Some(m) = mode {
        c.insert_json5("mode", &format!("{m:?}")).map_err(|e| format!("--mode {m}: {e}"))?;
    }
    if !connect.is_empty() {
        c.insert_json5("connect/endpoints", &json_list(connect))
            .map_err(|e| format!("--connect: {e}"))?;
    }
    if !listen.is_empty() {
        c.insert_json5("listen/endpoints", &json_list(listen))
            .map_err(|e| format!("--listen: {e}"))?;
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_config_is_the_default_and_bad_values_are_named() {
        let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/reasoner.toml");
        assert_eq!(
            load_service_config(Some(Path::new(shipped))).unwrap(),
            ServiceConfig::default()
        );
        let dir = std::env::temp_dir().join(format!("fare-reasoner-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("r.toml");
        for (text, want) in [
            ("[weights]\ndistance = -1.0\n", "weights.distance must be"),
            ("[weights]\nspeed = 1.0\n", "unknown field `speed`"),
            ("strategy = 3\n", "invalid type"),
        ] {
            std::fs::write(&p, text).unwrap();
            let e = load_service_config(Some(&p)).unwrap_err();
            assert!(e.contains(want) && e.contains("r.toml"), "{e}");
        }
        assert!(
            load_service_config(Some(&dir.join("missing.toml")))
                .unwrap_err()
                .contains("missing.toml")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
