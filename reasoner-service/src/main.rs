//! `reasoner-service`: serves global paths to every robot on the Zenoh network until SIGINT
//! or SIGTERM; `reasoner-service characterize "<description>"` prints a characterisation and
//! strategy as JSON.

use clap::{Parser, Subcommand};
use fare_reasoner::config::{LlmOverrides, load_config_with_llm, zenoh_config};
use fare_reasoner::llm::{Dialect, LlmClient, generate};
use fare_reasoner::strategy::weights::weights_for;
use std::path::PathBuf;
use std::process::ExitCode;

/// FARE reasoner service: subscribes to `fare/*/graph` and `fare/*/env`, publishes
/// `fare/<robot>/path` and `fare/<robot>/status/reasoner`.
#[derive(Debug, Parser)]
#[command(name = "reasoner-service", version, about)]
struct Cli {
    /// Without a subcommand: serve.
    #[command(subcommand)]
    command: Option<Cmd>,
    /// Zenoh session config (JSON5), e.g. configs/zenoh/reasoner-client.json5.
    #[arg(long)]
    zenoh_config: Option<PathBuf>,
    /// Service config (TOML): strategy name, heuristic weights, [llm] endpoint.
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    /// Zenoh mode override: peer or client.
    #[arg(long)]
    mode: Option<String>,
    /// Endpoints to connect to (override), e.g. tcp/127.0.0.1:7447 (tcp/ or tls/,
    /// host:port). One that cannot be reached is reported every 10 s while zenoh retries it.
    #[arg(long)]
    connect: Vec<String>,
    /// Endpoints to listen on (override).
    #[arg(long)]
    listen: Vec<String>,
    /// Base URL of an OpenAI-compatible LLM server (enables the LLM reasoner), e.g.
    /// http://127.0.0.1:8000.
    #[arg(long, global = true)]
    llm_url: Option<String>,
    /// Model name as the LLM server knows it, e.g. Qwen/Qwen3-14B or qwen3:14b.
    #[arg(long, global = true)]
    model: Option<String>,
    /// Server dialect: openai (vLLM, SGLang, llama-server, Ollama /v1), llama-cpp-python, or
    /// ollama (native /api/chat).
    #[arg(long, global = true, value_enum)]
    dialect: Option<Dialect>,
    /// Total timeout of one LLM request, seconds (more than 0, less than 86400; the whole
    /// exchange is also bounded by llm.deadline_s).
    #[arg(long, global = true)]
    llm_timeout_s: Option<f64>,
    /// max_tokens of a path answer.
    #[arg(long, global = true)]
    max_tokens: Option<u32>,
    /// LLM requests in flight at once, over all robots.
    #[arg(long, global = true)]
    llm_concurrency: Option<usize>,
    /// Log filter (tracing env-filter syntax).
    #[arg(long, default_value = "info", env = "FARE_LOG", global = true)]
    log: String,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Print the characterisation and strategy of a description as JSON (from the LLM when
    /// --llm-url is given, else from keywords and the rule table; the JSON says which).
    Characterize {
        /// The environment description, e.g. "indoor warehouse with narrow aisles".
        description: String,
    },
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
            eprintln!("error: {}", one_line(&e));
            ExitCode::FAILURE
        }
    }
}

/// `e` and its causes, `: `-separated, leaving out a cause whose text the line already holds
/// (an error that prints its source as well as returning it).
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for text in e.chain().map(ToString::to_string) {
        if !line.contains(&text) {
            line += &if line.is_empty() { text } else { format!(": {text}") };
        }
    }
    line
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let over = LlmOverrides {
        url: cli.llm_url.clone(),
        model: cli.model.clone(),
        dialect: cli.dialect,
        timeout_s: cli.llm_timeout_s,
        max_tokens: cli.max_tokens,
        max_concurrent: cli.llm_concurrency,
    };
    let cfg = load_config_with_llm(cli.config.as_deref(), &over)?;
    let rt = tokio::runtime::Runtime::new()?;
    if let Some(Cmd::Characterize { description }) = &cli.command {
        if description.len() > fare_protocol::validate::MAX_DESCRIPTION_BYTES {
            anyhow::bail!(
                "the description has {} bytes, more than {}",
                description.len(),
                fare_protocol::validate::MAX_DESCRIPTION_BYTES
            );
        }
        let client = cfg.llm.clone().map(LlmClient::new).transpose()?;
        let (g, errors) = rt.block_on(generate(client.as_ref(), description));
        for e in &errors {
            tracing::warn!(reason = e.reason(), "LLM answer refused, rules used instead: {e}");
        }
        let mut out = serde_json::to_value(&g)?;
        out["weights"] = serde_json::to_value(weights_for(&g.strategy).to_json())?;
        out["llm_errors"] = errors.iter().map(|e| e.to_string()).collect();
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let zcfg =
        zenoh_config(cli.zenoh_config.as_deref(), cli.mode.as_deref(), &cli.connect, &cli.listen)?;
    let connect = connect_endpoints(&zcfg);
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
        if !connect.is_empty() {
            tokio::spawn(report_connectivity(session.clone(), connect));
        }
        let stats = fare_reasoner::service::serve(session.clone(), cfg, rx).await?;
        session.close().await.map_err(|e| anyhow::anyhow!("closing zenoh session: {e}"))?;
        println!(
            "reasoner-service: {} graphs, {} paths, {} rejected, {} robots, {} dropped, {} refused, {} at most at once, {} answers dropped",
            stats.graphs,
            stats.paths,
            stats.rejected,
            stats.robots,
            stats.robots_dropped,
            stats.robots_refused,
            stats.robots_peak,
            stats.answers_dropped
        );
        let l = &stats.heuristic_latency;
        println!(
            "reasoner-service heuristic latency: {} answers, p50 {:.2} ms, p95 {:.2} ms, max {:.2} ms",
            l.count,
            l.percentile_ms(50.0),
            l.percentile_ms(95.0),
            l.percentile_ms(100.0)
        );
        println!("reasoner-service telemetry: {}", serde_json::to_string(&stats.llm)?);
        anyhow::Ok(())
    })
}

/// The endpoints `cfg` connects to (from the file or `--connect`), as written; empty when
/// it connects nowhere.
fn connect_endpoints(cfg: &zenoh::Config) -> String {
    let json = cfg.get_json("connect/endpoints").unwrap_or_default();
    match json.trim() {
        "" | "[]" | "{}" | "null" => String::new(),
        _ => json,
    }
}

/// Says on stderr when no router or peer is reachable at `endpoints` — after 3 s, then every
/// 10 s while it lasts (zenoh keeps retrying them) — and when a connection is made.
async fn report_connectivity(session: zenoh::Session, endpoints: String) {
    let mut connected = true;
    let mut wait = std::time::Duration::from_secs(3);
    loop {
        tokio::time::sleep(wait).await;
        if session.is_closed() {
            return;
        }
        let info = session.info();
        let now =
            info.routers_zid().await.next().is_some() || info.peers_zid().await.next().is_some();
        match (connected, now) {
            (_, false) => {
                tracing::warn!("no router or peer reachable at {endpoints}: still retrying")
            }
            (false, true) => tracing::info!("connected to {endpoints}"),
            (true, true) => {}
        }
        connected = now;
        wait = std::time::Duration::from_secs(if now { 3 } else { 10 });
    }
}
