//! The edge/cloud link: encoded message sizes on each world, and the round trip graph → path
//! through a reasoner service on another Zenoh session over loopback TCP.
//!
//! `cargo bench -p fare-agent --features embedded-reasoner --bench link`

use criterion::{Criterion, criterion_group, criterion_main};
use fare_agent::config::AgentConfig;
use fare_agent::episode::Episode;
use fare_agent::link::graph_msg::to_msg;
use fare_agent::planner::PlannerKind;
use fare_protocol::{GlobalGraphMsg, GlobalPathMsg, decode, encode, keys};
use fare_reasoner::service::{ServiceConfig, serve};
use fare_sim::generate::{WorldKind, WorldSize, generate};
use std::time::Duration;
use zenoh::Wait;

/// The global graph after 300 greedy decisions on a medium world.
fn graph_of(kind: WorldKind) -> GlobalGraphMsg {
    let cfg = AgentConfig::embedded(kind.into()).expect("config");
    let mut ep = Episode::new(
        generate(kind, WorldSize::Medium, 1).expect("world"),
        &cfg,
        PlannerKind::Greedy.build().unwrap(),
    );
    for _ in 0..300 {
        if ep.step().expect("step").is_some() {
            break;
        }
    }
    to_msg(ep.agent.model.global.current().expect("global graph"), "bench", 1, 0)
}

fn session(json5: &str) -> zenoh::Session {
    zenoh::open(zenoh::Config::from_json5(json5).expect("config")).wait().expect("session")
}

fn link(c: &mut Criterion) {
    let mut graphs = Vec::new();
    for kind in WorldKind::ALL {
        let g = graph_of(kind);
        let w = fare_reasoner::heuristic::HeuristicWeights::default();
        let path = fare_reasoner::reply::answer(&g, &Default::default(), &w, "bench", 1, 0)
            .expect("a path");
        eprintln!(
            "{kind}: graph {} nodes / {} edges = {} bytes encoded; path of {} nodes = {} bytes",
            g.nodes.len(),
            g.edges.len(),
            encode(&g).expect("encode").len(),
            path.nodes.len(),
            encode(&path).expect("encode").len()
        );
        graphs.push(g);
    }

    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .expect("port")
        .local_addr()
        .expect("addr")
        .port();
    let robot = session(&format!(
        r#"{{mode:"peer",listen:{{endpoints:["tcp/127.0.0.1:{port}"]}},scouting:{{multicast:{{enabled:false}}}}}}"#
    ));
    let cloud = session(&format!(
        r#"{{mode:"peer",connect:{{endpoints:["tcp/127.0.0.1:{port}"]}},listen:{{endpoints:[]}},scouting:{{multicast:{{enabled:false}}}}}}"#
    ));
    let (stop, rx) = tokio::sync::watch::channel(false);
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .expect("runtime");
    let server = rt.spawn(serve(cloud.clone(), ServiceConfig::default(), rx));
    let paths = robot.declare_subscriber(keys::path("bench")).wait().expect("subscriber");
    std::thread::sleep(Duration::from_millis(500));

    let mut seq = 1;
    let mut g = graphs[0].clone();
    c.bench_function("link/graph_to_path_round_trip_loopback", |b| {
        b.iter(|| {
            seq += 1;
            g.header.seq = seq;
            robot.put(keys::graph("bench"), encode(&g).expect("encode")).wait().expect("put");
            loop {
                let s = paths
                    .recv_timeout(Duration::from_secs(5))
                    .expect("recv")
                    .expect("a path within 5 s");
                let p: GlobalPathMsg = decode(&s.payload().to_bytes()).expect("decode");
                if p.graph_seq == seq {
                    break p;
                }
            }
        })
    });
    let _ = stop.send(true);
    let _ = rt.block_on(server);
}

criterion_group!(benches, link);
criterion_main!(benches);
