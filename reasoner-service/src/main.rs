//! `reasoner-service`: serves global paths to every robot on the Zenoh network until SIGINT
//! or SIGTERM (with `--metrics-listen`, `/healthz` and `/metrics` over HTTP; under systemd,
//! readiness and watchdog notifications); `reasoner-service characterize "<description>"`
//! prints a characterisation and strategy as JSON.

use clap::{Parser, Subcommand};
use fare_reasoner::config::{LlmOverrides, load_config_with_llm, zenoh_config};
use fare_reasoner::llm::{Dialect, LlmClient, generate};
use fare_reasoner::service::Monitor;
use fare_reasoner::strategy::weights::weights_for;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;

// Heap profiling build (`--features dhat-heap`): every allocation goes through dhat.
#[cfg(feature = "dhat-heap")]
#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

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
    /// Serve GET /healthz and GET /metrics (Prometheus text) over HTTP on this address, e.g.
    /// 127.0.0.1:9464 (port 0: any free port, logged). Off by default; no authentication, so
    /// keep it on loopback or a management network.
    #[arg(long, value_name = "ADDR")]
    metrics_listen: Option<SocketAddr>,
    /// Fault injection for tests: every path published to this robot fails as a Zenoh error
    /// would.
    #[arg(long, value_name = "ROBOT", hide = true)]
    inject_publish_fault: Option<String>,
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
            eprintln!("error: {}", fare_protocol::error::one_line(e.chain()));
            ExitCode::FAILURE
        }
    }
}

/// `e` and its causes, `: `-separated, leaving out a cause whose text the line already holds
/// (an error that prints its source as well as returning it).
fn run(cli: Cli) -> anyhow::Result<()> {
    let over = LlmOverrides {
        url: cli.llm_url.clone(),
        model: cli.model.clone(),
        dialect: cli.dialect,
        timeout_s: cli.llm_timeout_s,
        max_tokens: cli.max_tokens,
        max_concurrent: cli.llm_concurrency,
    };
    let mut cfg = load_config_with_llm(cli.config.as_deref(), &over)?;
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
    if let Some(robot) = cli.inject_publish_fault {
        tracing::warn!(%robot, "fault injection: every path published to this robot fails");
        cfg.fault_robot = Some(robot);
    }
    #[cfg(feature = "dhat-heap")]
    let profiler = dhat::Profiler::new_heap();
    rt.block_on(async move {
        let monitor = Monitor::default();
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
        // The endpoint is bound before the session opens: a taken port fails at once.
        if let Some(addr) = cli.metrics_listen {
            let listener = tokio::net::TcpListener::bind(addr)
                .await
                .map_err(|e| anyhow::anyhow!("--metrics-listen {addr}: {e}"))?;
            let local = listener.local_addr()?;
            tracing::info!("metrics and health on http://{local} (/metrics, /healthz)");
            let (metrics, health) = (monitor.metrics.clone(), monitor.health.clone());
            // It answers until the process ends (503 while stopping), hence a stop never sent.
            let (keep, never) = tokio::sync::watch::channel(false);
            tokio::spawn(async move {
                let _keep = keep;
                if let Err(e) = fare_reasoner::http::serve_http(listener, metrics, health, never).await {
                    tracing::error!("metrics listener on {local} failed: {e}");
                }
            });
        }
        let session =
            zenoh::open(zcfg).await.map_err(|e| anyhow::anyhow!("opening zenoh session: {e}"))?;
        if !connect.is_empty() {
            tokio::spawn(report_connectivity(session.clone(), connect));
        }
        let notifier = tokio::spawn(fare_reasoner::notify::notify_systemd(monitor.health.clone()));
        #[cfg(feature = "dhat-heap")]
        let heap_log = tokio::spawn(log_heap());
        let served = fare_reasoner::service::serve_with(session.clone(), cfg, rx, monitor).await;
        notifier.abort();
        fare_reasoner::notify::stopping();
        let stats = served?;
        #[cfg(feature = "dhat-heap")]
        {
            // The profile is of what is live while the session is still open (closing it
            // releases Zenoh's state): dhat writes dhat-heap.json here.
            heap_log.abort();
            let _ = heap_log.await;
            drop(profiler);
        }
        session.close().await.map_err(|e| anyhow::anyhow!("closing zenoh session: {e}"))?;
        println!(
            "reasoner-service: {} graphs, {} paths, {} rejected, {} robots, {} dropped, {} refused, {} at most at once, {} answers dropped, {} resumed, {} robot errors",
            stats.graphs,
            stats.paths,
            stats.rejected,
            stats.robots,
            stats.robots_dropped,
            stats.robots_refused,
            stats.robots_peak,
            stats.answers_dropped,
            stats.robots_resumed,
            stats.robot_errors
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

/// Logs the live heap every 5 s (the `dhat-heap` build), to set beside VmRSS.
#[cfg(feature = "dhat-heap")]
async fn log_heap() {
    let mut tick = tokio::time::interval(std::time::Duration::from_secs(5));
    loop {
        tick.tick().await;
        let h = dhat::HeapStats::get();
        tracing::info!(
            live_bytes = h.curr_bytes,
            live_blocks = h.curr_blocks,
            peak_bytes = h.max_bytes,
            "heap (dhat)"
        );
    }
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
