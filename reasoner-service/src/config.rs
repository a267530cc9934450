//! Configuration of the reasoner service: a TOML file (heuristic weights, strategy name, the
//! LLM endpoint) and a Zenoh JSON5 file, with command-line overrides applied on top.

use crate::error::{Error, Result};
use crate::heuristic::HeuristicWeights;
use crate::llm::{Dialect, LlmConfig};
use crate::service::ServiceConfig;
use fare_protocol::GuidepostWeights;
use fare_protocol::config_file::TomlError;
use fare_protocol::input::{MIB, read_text};
use fare_protocol::session::SessionOverrides;
use serde::Deserialize;
use std::path::Path;
use std::time::Duration;

/// Largest service config (TOML) or Zenoh config (JSON5) file, bytes.
pub const MAX_CONFIG_BYTES: u64 = MIB;

/// Longest `strategy` name, bytes: it is echoed in every path, as `llm (<name>)` in the LLM's,
/// within the path message's limit.
pub const MAX_STRATEGY_NAME_BYTES: usize =
    fare_protocol::validate::MAX_STRATEGY_BYTES - "llm ()".len();

/// The TOML file as written; every key optional.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    strategy: Option<String>,
    status_period_s: Option<f64>,
    max_robots: Option<usize>,
    robot_idle_s: Option<f64>,
    #[serde(default)]
    weights: Weights,
    #[serde(default)]
    guideposts: Guideposts,
    #[serde(default)]
    llm: LlmFile,
}

/// The `[guideposts]` table: the robot's side of the default strategy.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Guideposts {
    utility_exponent: Option<f32>,
    min_utility: Option<u32>,
    target_bonus: Option<f32>,
}

/// The `[llm]` table; the LLM is used when `url` is set (here or by `--llm-url`).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct LlmFile {
    url: Option<String>,
    model: Option<String>,
    dialect: Option<String>,
    api_key_env: Option<String>,
    connect_timeout_s: Option<f64>,
    timeout_s: Option<f64>,
    deadline_s: Option<f64>,
    max_tokens_path: Option<u32>,
    max_tokens_strategy: Option<u32>,
    temperature: Option<f64>,
    max_concurrent: Option<usize>,
    join_hops: Option<bool>,
    min_interval_s: Option<f64>,
}

/// Command-line settings of the LLM, applied over the file's `[llm]` table.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LlmOverrides {
    /// `--llm-url`.
    pub url: Option<String>,
    /// `--model`.
    pub model: Option<String>,
    /// `--dialect`.
    pub dialect: Option<Dialect>,
    /// `--llm-timeout-s`.
    pub timeout_s: Option<f64>,
    /// `--max-tokens` (graph reasoning).
    pub max_tokens: Option<u32>,
    /// `--llm-concurrency`.
    pub max_concurrent: Option<usize>,
}

/// Reads the service configuration and applies `over` on top; the LLM is enabled when a URL
/// is given by either.
///
/// # Errors
/// [`Error::ConfigInput`], [`Error::ConfigParse`], or a value error naming the file (or
/// `command line`) and the key at fault.
pub fn load_config_with_llm(path: Option<&Path>, over: &LlmOverrides) -> Result<ServiceConfig> {
    let (mut cfg, file) = read(path)?;
    let name = path.map_or("command line".to_string(), |p| format!("config {}", p.display()));
    let bad = |key: &str, problem: String| Error::ConfigValue {
        origin: name.clone(),
        key: format!("llm.{key}"),
        problem,
    };
    let f = file.llm;
    let d = LlmConfig::default();
    let secs = |v: Option<f64>, dflt: Duration, key: &str, zero_ok: bool| match v {
        Some(v) if v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0)) && v < 86_400.0 => {
            Ok(Duration::from_secs_f64(v))
        }
        Some(v) => Err(bad(key, format!("must be a positive number of seconds, got {v}"))),
        None => Ok(dflt),
    };
    let dialect = match (over.dialect, f.dialect.as_deref()) {
        (Some(d), _) => d,
        (None, Some(s)) => s.parse::<Dialect>().map_err(|e| bad("dialect", e))?,
        (None, None) => d.dialect,
    };
    let max_tokens_path = over.max_tokens.or(f.max_tokens_path).unwrap_or(d.max_tokens_path);
    let max_tokens_strategy = f.max_tokens_strategy.unwrap_or(d.max_tokens_strategy);
    for (key, v) in
        [("max_tokens_path", max_tokens_path), ("max_tokens_strategy", max_tokens_strategy)]
    {
        if !(16..=32_768).contains(&v) {
            return Err(bad(key, format!("must be in 16..=32768, got {v}")));
        }
    }
    let max_concurrent = over.max_concurrent.or(f.max_concurrent).unwrap_or(d.max_concurrent);
    if !(1..=256).contains(&max_concurrent) {
        return Err(bad("max_concurrent", format!("must be in 1..=256, got {max_concurrent}")));
    }
    let temperature = f.temperature.unwrap_or(d.temperature);
    if !(temperature.is_finite() && (0.0..=2.0).contains(&temperature)) {
        return Err(bad("temperature", format!("must be in 0..=2, got {temperature}")));
    }
    let llm = LlmConfig {
        url: over.url.clone().or(f.url).unwrap_or_default(),
        model: over.model.clone().or(f.model).unwrap_or_default(),
        dialect,
        api_key_env: f.api_key_env.unwrap_or(d.api_key_env),
        connect_timeout: secs(f.connect_timeout_s, d.connect_timeout, "connect_timeout_s", false)?,
        timeout: secs(over.timeout_s.or(f.timeout_s), d.timeout, "timeout_s", false)?,
        deadline: secs(f.deadline_s, d.deadline, "deadline_s", false)?,
        max_tokens_path,
        max_tokens_strategy,
        temperature,
        max_concurrent,
        join_hops: f.join_hops.unwrap_or(d.join_hops),
        min_interval: secs(f.min_interval_s, d.min_interval, "min_interval_s", true)?,
    };
    if !llm.url.is_empty() {
        llm.check(&name)?;
        cfg.llm = Some(llm);
    }
    Ok(cfg)
}

/// Reads the service configuration; `None` gives the defaults.
///
/// # Errors
/// As [`load_config_with_llm`].
pub fn load_service_config(path: Option<&Path>) -> Result<ServiceConfig> {
    load_config_with_llm(path, &LlmOverrides::default())
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Weights {
    utility: Option<f64>,
    distance: Option<f64>,
    periphery: Option<f64>,
    switch_margin: Option<f64>,
    dead_end: Option<f64>,
}

fn read(path: Option<&Path>) -> Result<(ServiceConfig, File)> {
    let mut cfg = ServiceConfig::default();
    let Some(path) = path else { return Ok((cfg, File::default())) };
    let text = read_text(path, MAX_CONFIG_BYTES).map_err(Error::ConfigInput)?;
    let origin = format!("config {}", path.display());
    // The dotted key of a value of the wrong type (toml's own message has only the line).
    let f: File = fare_protocol::config_file::from_toml(&text).map_err(|e| match e {
        TomlError::Syntax(source) => Error::ConfigParse { path: path.into(), source },
        TomlError::Value { key, message } => Error::ConfigValue {
            origin: origin.clone(),
            key,
            problem: format!("is not valid: {message}"),
        },
        other => Error::ConfigValue {
            origin: origin.clone(),
            key: String::new(),
            problem: other.to_string(),
        },
    })?;
    let bad = |key: &str, problem: String| Error::ConfigValue {
        origin: origin.clone(),
        key: key.to_string(),
        problem,
    };
    let w = HeuristicWeights::default();
    let pick = |v: Option<f64>, d: f64, key: &str| match v {
        Some(v) if v.is_finite() && v >= 0.0 => Ok(v),
        Some(v) => {
            Err(bad(&format!("weights.{key}"), format!("must be a finite number >= 0, got {v}")))
        }
        None => Ok(d),
    };
    cfg.weights = HeuristicWeights {
        utility: pick(f.weights.utility, w.utility, "utility")?,
        distance: pick(f.weights.distance, w.distance, "distance")?,
        periphery: pick(f.weights.periphery, w.periphery, "periphery")?,
        switch_margin: pick(f.weights.switch_margin, w.switch_margin, "switch_margin")?,
        dead_end: match f.weights.dead_end {
            Some(v) if v.is_finite() && (-0.9..=10.0).contains(&v) => v,
            Some(v) => {
                return Err(bad("weights.dead_end", format!("must be in -0.9..=10, got {v}")));
            }
            None => w.dead_end,
        },
        guideposts: GuidepostWeights {
            utility_exponent: f
                .guideposts
                .utility_exponent
                .unwrap_or(w.guideposts.utility_exponent),
            min_utility: f.guideposts.min_utility.unwrap_or(w.guideposts.min_utility),
            target_bonus: f.guideposts.target_bonus.unwrap_or(w.guideposts.target_bonus),
        },
    };
    cfg.weights
        .guideposts
        .check()
        .map_err(|source| Error::Guideposts { origin: origin.clone(), source })?;
    if let Some(s) = f.strategy.clone() {
        if s.is_empty() || s.len() > MAX_STRATEGY_NAME_BYTES {
            let problem = format!(
                "must have 1 to {MAX_STRATEGY_NAME_BYTES} bytes (it is echoed in every path), got {}",
                s.len()
            );
            return Err(bad("strategy", problem));
        }
        cfg.strategy = s;
    }
    if let Some(p) = f.status_period_s {
        if !(p.is_finite() && (0.05..=3600.0).contains(&p)) {
            return Err(bad("status_period_s", format!("must be in 0.05..=3600, got {p}")));
        }
        cfg.status_period = Duration::from_secs_f64(p);
    }
    if let Some(n) = f.max_robots {
        if !(1..=4096).contains(&n) {
            return Err(bad("max_robots", format!("must be in 1..=4096, got {n}")));
        }
        cfg.max_robots = n;
    }
    if let Some(s) = f.robot_idle_s {
        if !(s.is_finite() && (1.0..=3600.0).contains(&s)) {
            return Err(bad("robot_idle_s", format!("must be in 1..=3600, got {s}")));
        }
        cfg.robot_idle = Duration::from_secs_f64(s);
    }
    Ok((cfg, f))
}

/// A Zenoh config: the JSON5 file if given (else a peer that listens nowhere, multicast
/// scouting off), then `--mode`, `--connect` and `--listen` on top — the one loader of every
/// process ([`fare_protocol::session::zenoh_config`]).
///
/// # Errors
/// [`Error::Session`] naming the file or the flag.
pub fn zenoh_config(
    file: Option<&Path>,
    mode: Option<&str>,
    connect: &[String],
    listen: &[String],
) -> Result<zenoh::Config> {
    let over = SessionOverrides {
        mode: mode.map(String::from),
        connect: connect.to_vec(),
        listen: listen.to_vec(),
    };
    Ok(fare_protocol::session::zenoh_config(file, &over)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_protocol::error::error_line;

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
            ("strategy = 3\n", "strategy is not valid: invalid type"),
            // a name the path message cannot carry is refused at load
            (&format!("strategy = \"{}\"\n", "s".repeat(9000)), "strategy must have 1 to 8186"),
            ("strategy = \"\"\n", "strategy must have 1 to"),
            ("max_robots = 1.5\n", "max_robots is not valid: invalid type"),
            ("[llm]\nurl = \"http://\"\nmodel = \"m\"\n", "llm.url"),
            ("[llm]\nurl = \"http://:8000\"\nmodel = \"m\"\n", "llm.url"),
            ("[llm]\ndeadline_s = nan\n", "llm.deadline_s must be"),
            ("[llm]\ndeadline_s = 1e300\n", "llm.deadline_s must be"),
            ("[weights]\ndead_end = -2.0\n", "weights.dead_end must be"),
            ("max_robots = 0\n", "max_robots must be in 1..=4096"),
            ("robot_idle_s = 0.5\n", "robot_idle_s must be in 1..=3600"),
            ("[guideposts]\nutility_exponent = 9.0\n", "guideposts.utility_exponent is 9"),
            ("[guideposts]\ntarget_bonus = -1.0\n", "guideposts.target_bonus is -1"),
            ("[guideposts]\nmin_utility = -1\n", "invalid value"),
            ("[llm]\nurl = \"ftp://x\"\nmodel = \"m\"\n", "llm.url must start"),
            ("[llm]\nurl = \"http://x\"\n", "needs a model name"),
            ("[llm]\ndialect = \"vllm\"\n", "dialect must be"),
            ("[llm]\ntimeout_s = 0\n", "llm.timeout_s must be"),
            ("[llm]\nmax_concurrent = 0\n", "llm.max_concurrent must be"),
            ("[llm]\nmax_tokens_path = 1\n", "llm.max_tokens_path must be"),
            ("[llm]\ntemprature = 1\n", "unknown field `temprature`"),
        ] {
            std::fs::write(&p, text).unwrap();
            let e = error_line(&load_service_config(Some(&p)).unwrap_err());
            assert!(e.contains(want) && e.contains("r.toml"), "{e}");
        }
        let e = load_service_config(Some(&dir.join("missing.toml"))).unwrap_err();
        assert!(matches!(e, Error::ConfigInput(_)) && e.to_string().contains("missing.toml"));
        let e = load_service_config(Some(Path::new("/dev/zero"))).unwrap_err().to_string();
        assert!(e.contains("config /dev/zero: not a regular file"), "{e}");
        let e =
            error_line(&zenoh_config(Some(Path::new("/dev/zero")), None, &[], &[]).unwrap_err());
        assert!(e.contains("zenoh config: /dev/zero: not a regular file"), "{e}");
        std::fs::write(&p, "[llm]\ntimeout_s = 90\nmax_concurrent = 2\n").unwrap();
        assert_eq!(load_service_config(Some(&p)).unwrap().llm, None, "no url: no LLM");
        let over = LlmOverrides {
            url: Some("http://127.0.0.1:9/v1".into()),
            model: Some("qwen3".into()),
            dialect: Some(Dialect::Ollama),
            ..LlmOverrides::default()
        };
        let llm = load_config_with_llm(Some(&p), &over).unwrap().llm.unwrap();
        assert_eq!((llm.timeout, llm.max_concurrent), (Duration::from_secs(90), 2));
        assert_eq!((llm.dialect, llm.model.as_str()), (Dialect::Ollama, "qwen3"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
