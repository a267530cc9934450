//! `robot-agent train`: loads the training config (or the embedded default) and trains.

use crate::cli::TrainArgs;
use crate::error::Result;
use crate::train::{EMBEDDED_CONFIG, EpisodeLog, TrainConfig, TrainOptions, train};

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
