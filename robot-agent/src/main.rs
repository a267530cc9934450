//! `robot-agent`: parse, dispatch, print the error chain on failure.
//!
//! Exit status: 0 on success, 1 on an error (the message on stderr), 3 when `explore` ran
//! but hit the decision cap before the map was complete (its outputs are written).

use clap::Parser;
use fare_lab::cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    fare_lab::cli::init_logging(&cli.log_filter());
    match run(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", fare_agent_cli::one_line(e.chain()));
            ExitCode::FAILURE
        }
    }
}

/// Exit status of an `explore` that ended at the decision cap.
const EXIT_STEP_CAP: u8 = 3;

fn run(command: Command) -> anyhow::Result<ExitCode> {
    match command {
        Command::Explore(args) => {
            let s = fare_lab::commands::explore::run(&args)?;
            println!(
                "{} seed {} {}: {} at {:.1}% coverage, {:.1} m, {:.1} s, {} steps, decision {:.2} ms mean / {:.2} ms p95 -> {}",
                s.world,
                s.seed,
                s.planner,
                s.done_reason.name(),
                s.coverage * 100.0,
                s.distance_m,
                s.time_s,
                s.steps,
                s.decision_ms_mean,
                s.decision_ms_p95,
                args.out.display()
            );
            if s.done_reason == fare_agent::episode::DoneReason::StepCap {
                return Ok(ExitCode::from(EXIT_STEP_CAP));
            }
        }
        Command::Graph(args) => {
            let g = fare_lab::commands::graph::run(&args)?;
            let bytes = g.message_bytes.map_or("unencodable".into(), |b| b.to_string());
            println!(
                "{} seed {} after {} steps: {} viewpoints, {} edges, {} communities (Q = {:.4}), {} global nodes, {} global edges, {} bytes on the wire -> {}",
                g.world,
                g.seed,
                g.steps,
                g.nodes.len(),
                g.edges.len(),
                g.communities.len(),
                g.modularity,
                g.global_graph.nodes.len(),
                g.global_graph.edges.len(),
                bytes,
                args.out.display()
            );
        }
        Command::Bench(args) => {
            let runs = fare_lab::commands::bench::run(&args)?;
            println!("{} episodes -> {}", runs.len(), args.out.join("table.md").display());
            print!("{}", std::fs::read_to_string(args.out.join("table.md")).unwrap_or_default());
        }
        Command::Run(args) => {
            let r = fare_agent_cli::run_command(&args)?;
            println!("{}", fare_agent_cli::summary(&r));
        }
        Command::Train(args) => {
            let logs = fare_lab::commands::train::run(&args)?;
            println!(
                "{} -> {}",
                fare_lab::train::summary(&logs),
                args.out.join("policy.fpm").display()
            );
        }
        Command::TrainGoal(args) => {
            for r in fare_lab::commands::train_goal::run(&args)? {
                let ratios: Vec<String> =
                    r.ratios.iter().map(|(k, x)| format!("{k} {x:.3}")).collect();
                println!(
                    "round {}: {} decisions, agreement greedy {:.3} / fitted {:.3}, rl / greedy {}{}",
                    r.round,
                    r.decisions,
                    r.agreement.0,
                    r.agreement.1,
                    ratios.join(", "),
                    if r.complete { "" } else { " (not every run complete)" }
                );
            }
            println!("-> {}", args.out.join("policy.fpm").display());
        }
        Command::Communities(args) => {
            let c = fare_lab::commands::communities::run(&args)?;
            println!(
                "{} nodes, {} edges: {} communities, Q = {:.6}, Louvain {:.3} ms (mean of {}) -> {}",
                c.size.0,
                c.size.1,
                c.communities.len(),
                c.modularity,
                c.louvain_ms_mean,
                c.repeat,
                args.out.display()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
