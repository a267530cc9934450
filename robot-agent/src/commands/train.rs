//! `robot-agent train`: loads the training config (or the embedded default) and trains.

use crate::cli::TrainArgs;
use crate::error::Result;
use crate::train::{EpisodeLog, TrainConfig, TrainOptions, train};

/// The training config shipped with the binary (`configs/train.toml`).
pub const EMBEDDED_CONFIG: &str = include_str!("../../../configs/train.toml");

/// Runs `robot-agent train`.
pub fn run(args: &TrainArgs) -> Result<Vec<EpisodeLog>> {
    let (cfg, name) = match &args.config {
        Some(p) => (TrainConfig::load(p)?, p.display().to_string()),
        None => (
            TrainConfig::parse(EMBEDDED_CONFIG, "<embedded configs/train.toml>")?,
            "configs/train.toml".to_string(),
        ),
    };
    let opts = TrainOptions {
        out: args.out.clone(),
        maps: args.maps.clone(),
        max_episodes: args.max_episodes,
        quiet: args.quiet,
        config_name: name,
    };
    train(&cfg, &opts)
}
