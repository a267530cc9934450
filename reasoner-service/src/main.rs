//! `reasoner-service`: serves global paths to every robot on the Zenoh network until SIGINT
//! or SIGTERM.

use clap::Parser;
use fare_reasoner::config::{load_service_config, zenoh_config};
use std::path::PathBuf;
use std::process::ExitCode;

/// FARE reasoner service: subscribes to `fare/*/graph`, publishes `fare/<robot>/path`.
#[derive(Debug, Parser)]
#[command(name = "reasoner-service", version, about)]
struct Cli {
    /// Zenoh session config (JSON5), e.g. configs/zenoh/reasoner-client.json5.
    #[arg(long)]
    zenoh_config: Option<PathBuf>,
    /// Service config (TOML): strategy name and heuristic weights.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Zenoh mode override: peer or client.
    #[arg(long)]
    mode: Option<String>,
    /// Endpoints to connect to (override), e.g. tcp/127.0.0.1:7447.
    #[arg(long)]
    connect: Vec<String>,
    /// Endpoints to listen on (override).
    #[arg(long)]
    listen: Vec<String>,
    /// Log filter (tracing env-filter syntax).
    #[arg(long, default_value = "info", env = "FARE_LOG")]
    log: String,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_new(&cli.log).unwrap_or_else(|_| "info".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let cfg = load_service_config(cli.config.as_deref()).map_err(anyhow::Error::msg)?;
    let zcfg =
        zenoh_config(cli.zenoh_config.as_deref(), cli.mode.as_deref(), &cli.connect, &cli.listen)
            .map_err(anyhow::Error::msg)?;
    let rt = tokio::runtime::Runtime::new()?;
    rt.block_on(async move {
        // Watch the signals before anything else, so an early SIGTERM is a clean shutdown too.
        let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
        let (tx, rx) = tokio::sync::watch::channel(false);
        tokio::spawn(async move {
            tokio::select! {
                _ = tokio::signal::ctrl_c() => tracing::info!("SIGINT: shutting down"),
                _ = term.recv() => tracing::info!("SIGTERM: shutting down"),
            }
            let _ = tx.send(true);
        });
        let session =
            zenoh::open(zcfg).await.map_err(|e| anyhow::anyhow!("opening zenoh session: {e}"))?;
        let stats = fare_reasoner::service::serve(session.clone(), cfg, rx)
            .await
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        session.close().await.map_err(|e| anyhow::anyhow!("closing zenoh session: {e}"))?;
        println!(
            "reasoner-service: {} graphs, {} paths, {} rejected, {} robots",
            stats.graphs, stats.paths, stats.rejected, stats.robots
        );
        anyhow::Ok(())
    })
}
