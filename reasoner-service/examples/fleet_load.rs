//! Robots that come and go, by the hundred: measures what a reasoner keeps of robots that left.
//! Each round declares `--robots` new robot ids (liveliness token
//! `fare/<id>/alive/agent`), publishes a graph of `--nodes` nodes for each, waits until the
//! reasoner serves them all (its `fare/<id>/alive/reasoner` tokens), then drops the tokens and
//! waits until it has forgotten them all (each wait at most `--wait-s`, default 60); it prints
//! the reasoner's VmRSS (read from `/proc/<pid>/status`) at both points of every round. With
//! `--reuse-ids` the same ids come back every round.
//!
//! The reasoner keeps a robot whose token went for its grace period (`robot_idle_s`) before
//! it forgets it, so give it a short one for this:
//!
//! ```sh
//! printf 'max_robots = 600\nrobot_idle_s = 1.0\n' > many.toml   # max_robots >= --robots
//! reasoner-service --zenoh-config client.json5 --config many.toml &
//! cargo run -p fare-reasoner-service --example fleet_load -- \
//!     --connect tcp/127.0.0.1:7447 --pid $! --robots 500 --rounds 8
//! ```
//! `scripts/fleet-figures.sh` runs it after its fleet.

use fare_protocol::codec::encode;
use fare_protocol::{GlobalGraphMsg, GraphEdge, GraphNode, Header, keys};
use std::time::{Duration, Instant};
use zenoh::qos::CongestionControl;

struct Args {
    connect: String,
    pid: u32,
    robots: usize,
    rounds: usize,
    nodes: u32,
    reuse_ids: bool,
    wait: Duration,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        connect: String::new(),
        pid: 0,
        robots: 500,
        rounds: 3,
        nodes: 200,
        reuse_ids: false,
        wait: Duration::from_secs(60),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        if flag == "--reuse-ids" {
            a.reuse_ids = true;
            continue;
        }
        let v = it.next().ok_or(format!("{flag} needs a value"))?;
        let num = |v: &str| v.parse::<usize>().map_err(|e| format!("{flag} {v}: {e}"));
        match flag.as_str() {
            "--connect" => a.connect = v,
            "--pid" => a.pid = num(&v)? as u32,
            "--robots" => a.robots = num(&v)?,
            "--rounds" => a.rounds = num(&v)?,
            "--nodes" => a.nodes = num(&v)?.clamp(2, 1024) as u32,
            "--wait-s" => a.wait = Duration::from_secs(num(&v)?.max(1) as u64),
            _ => return Err(format!("unknown flag {flag}")),
        }
    }
    if a.connect.is_empty() || a.pid == 0 {
        return Err(
            "usage: fleet_load --connect ENDPOINT --pid PID [--robots N] [--rounds N] [--nodes N] [--wait-s S] [--reuse-ids]"
                .into(),
        );
    }
    Ok(a)
}

/// A corridor of `n` regions, the robot in the first, the second half unexplored.
fn graph(robot: &str, n: u32) -> GlobalGraphMsg {
    let nodes = (0..n)
        .map(|id| GraphNode {
            id,
            x: f64::from(id) * 5.0,
            y: 0.0,
            utility: if id < n / 2 { 0 } else { 10 },
            explored: id < n / 2,
            members: 4,
        })
        .collect();
    let edges = (1..n).map(|b| GraphEdge { a: b - 1, b, cost_m: 5.0 }).collect();
    GlobalGraphMsg { header: Header::new(robot, 1, 0), robot_node: 0, nodes, edges }
}

fn rss_mib(pid: u32) -> f64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

/// The reasoner's tokens for robots of this round.
async fn served(s: &zenoh::Session, prefix: &str) -> usize {
    let Ok(replies) = s.liveliness().get("fare/*/alive/reasoner").await else { return 0 };
    let mut n = 0;
    while let Ok(r) = replies.recv_async().await {
        if r.result().is_ok_and(|s| s.key_expr().as_str().starts_with(prefix)) {
            n += 1;
        }
    }
    n
}

async fn wait_served(
    s: &zenoh::Session,
    prefix: &str,
    want: usize,
    limit: Duration,
) -> Result<(), String> {
    let t0 = Instant::now();
    loop {
        let n = served(s, prefix).await;
        if n == want {
            return Ok(());
        }
        if t0.elapsed() > limit {
            return Err(format!("the reasoner serves {n} robots of {prefix}*, not {want}"));
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

#[tokio::main]
async fn main() -> Result<(), String> {
    let a = args()?;
    let mut c = zenoh::Config::default();
    for (k, v) in [
        ("mode", r#""client""#.to_string()),
        ("scouting/multicast/enabled", "false".into()),
        ("connect/endpoints", format!("[{:?}]", a.connect)),
    ] {
        c.insert_json5(k, &v).map_err(|e| format!("zenoh config {k}: {e}"))?;
    }
    let s = zenoh::open(c).await.map_err(|e| format!("opening zenoh: {e}"))?;
    println!("reasoner VmRSS {:.1} MiB before any round", rss_mib(a.pid));
    for round in 1..=a.rounds {
        // New ids every round, or (--reuse-ids) the same ones coming back.
        let tag = if a.reuse_ids { 0 } else { round };
        let prefix = format!("fare/load{tag}-");
        let mut tokens = Vec::with_capacity(a.robots);
        for i in 0..a.robots {
            let id = format!("load{tag}-{i}");
            let t = s.liveliness().declare_token(keys::agent_alive(&id)).await;
            tokens.push(t.map_err(|e| format!("declaring {id}'s token: {e}"))?);
            let g = encode(&graph(&id, a.nodes)).map_err(|e| format!("encoding: {e}"))?;
            // Blocking, not dropping, when the link is congested: every robot's graph arrives.
            s.put(keys::graph(&id), g)
                .congestion_control(CongestionControl::Block)
                .await
                .map_err(|e| format!("publishing: {e}"))?;
        }
        wait_served(&s, &prefix, a.robots, a.wait).await?;
        let served_rss = rss_mib(a.pid);
        drop(tokens);
        wait_served(&s, &prefix, 0, a.wait).await?;
        tokio::time::sleep(Duration::from_millis(500)).await;
        println!(
            "round {round}: {} robots served, reasoner VmRSS {served_rss:.1} MiB; all left and forgotten, VmRSS {:.1} MiB",
            a.robots,
            rss_mib(a.pid)
        );
    }
    s.close().await.map_err(|e| format!("closing zenoh: {e}"))?;
    Ok(())
}
