//! `fare-agent`: the robot agent on a robot — map and pose in over Zenoh (FARE's messages or
//! a ROS 2 node over rmw_zenoh), goals out, the reasoner's paths when they come — until no
//! utility is left, the robot goes silent, or SIGINT/SIGTERM.
//!
//! Exit status: 0 when the run ended (no utility left, robot silent, or a signal), 1 on an
//! error (the message on stderr).

use clap::Parser;
use fare_agent_cli::{LogArgs, RunArgs, init_logging, one_line, run_command, summary};
use std::process::ExitCode;

/// FARE robot agent: explores with a robot's SLAM map and navigation stack.
#[derive(Debug, Parser)]
#[command(name = "fare-agent", version, about)]
struct Cli {
    #[command(flatten)]
    log: LogArgs,
    #[command(flatten)]
    run: RunArgs,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    init_logging(&cli.log.filter("info"));
    match run_command(&cli.run) {
        Ok(r) => {
            println!("{}", summary(&r));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {}", one_line(e.chain()));
            ExitCode::FAILURE
        }
    }
}
