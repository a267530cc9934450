//! Guidance rules: a reasoner path steers only while the reasoner is alive, the path is
//! valid for the graph it answers, fresh, and its target unexplored; otherwise fallback in
//! the same decision. No invalid path is ever accepted.

use crate::util::episode;
use fare_agent::episode::Episode;
use fare_agent::guidance::{Guidance, GuidanceConfig, Mode};
use fare_agent::link::graph_msg::to_msg;
use fare_agent::planner::PlannerKind;
use fare_protocol::GlobalPathMsg;
use fare_reasoner::service::{ServiceConfig, answer};
use fare_sim::generate::{WorldKind, WorldSize};

/// An episode a little way in, with the graph message it would publish and a valid answer.
fn setup() -> (Episode, fare_protocol::GlobalGraphMsg, GlobalPathMsg) {
    let mut ep = episode(WorldKind::Indoor, WorldSize::Small, 1, PlannerKind::Guided);
    for _ in 0..40 {
        ep.step().unwrap();
    }
    let g = ep.agent.global.current().unwrap();
    let msg = to_msg(g, "robot", 7, 0);
    let path = answer(&msg, &Default::default(), &ServiceConfig::default(), 1)
        .expect("an unexplored node");
    (ep, msg, path)
}

fn guidance() -> Guidance {
    Guidance::new(GuidanceConfig { stale_ms: 60_000, stale_decisions: 3 })
}

#[test]
fn a_valid_path_from_a_live_reasoner_guides() {
    let (ep, msg, path) = setup();
    let mut gd = guidance();
    gd.record_published(msg);
    gd.set_reasoner_alive(true);
    gd.offer_path(path.clone());
    assert_eq!(gd.counters.paths_received, 1);
    let target = gd.target(ep.agent.global.current());
    assert_eq!(target.map(|t| t.0), path.nodes.last().copied());
    assert_eq!(gd.mode(), Mode::Guided);
    assert_eq!(gd.counters.mode_switches, 1);
}

#[test]
fn invalid_or_unanswerable_paths_are_rejected_and_change_nothing() {
    let (ep, msg, path) = setup();
    let mut gd = guidance();
    gd.set_reasoner_alive(true);
    // Answers a graph this robot never published.
    gd.offer_path(path.clone());
    // Answers the published graph but names a node that does not exist.
    gd.record_published(msg.clone());
    let mut bad = path.clone();
    bad.nodes.push(9999);
    bad.waypoints.push(fare_protocol::Point::new(0.0, 0.0));
    gd.offer_path(bad);
    // Does not start at the robot's node.
    let mut bad = path.clone();
    if msg.nodes.len() > 1 {
        let other = msg.nodes.iter().find(|n| n.id != msg.robot_node).unwrap();
        bad.nodes[0] = other.id;
        bad.waypoints[0] = fare_protocol::Point::new(other.x, other.y);
        gd.offer_path(bad);
    }
    assert_eq!(gd.counters.paths_received, 0);
    assert!(gd.counters.paths_rejected >= 2);
    assert_eq!(gd.target(ep.agent.global.current()), None);
    assert_eq!(gd.mode(), Mode::Fallback);
    assert!(
        gd.events.iter().filter(|e| e.event == "path_rejected").count() as u64
            == gd.counters.paths_rejected
    );
}

#[test]
fn losing_the_reasoner_falls_back_in_the_same_decision() {
    let (ep, msg, path) = setup();
    let mut gd = guidance();
    gd.record_published(msg);
    gd.set_reasoner_alive(true);
    gd.offer_path(path);
    assert!(gd.target(ep.agent.global.current()).is_some());
    gd.end_decision(true);
    gd.set_reasoner_alive(false);
    assert_eq!(gd.target(ep.agent.global.current()), None);
    assert_eq!(gd.mode(), Mode::Fallback);
    let lost = gd.events.iter().find(|e| e.event == "reasoner_lost").unwrap().decision;
    let fell = gd.events.iter().find(|e| e.event == "switch_to_fallback").unwrap().decision;
    assert_eq!(lost, fell);
}

#[test]
fn stale_paths_stop_guiding() {
    let (ep, msg, path) = setup();
    let mut gd = guidance();
    gd.record_published(msg);
    gd.set_reasoner_alive(true);
    gd.offer_path(path);
    for _ in 0..3 {
        assert!(gd.target(ep.agent.global.current()).is_some());
        gd.end_decision(true);
    }
    assert!(gd.target(ep.agent.global.current()).is_some(), "3 decisions old is still fresh");
    gd.end_decision(true);
    assert_eq!(gd.target(ep.agent.global.current()), None);
    let why = &gd.events.last().unwrap().reason;
    assert!(why.contains("decisions old"), "{why}");
    assert_eq!(gd.counters.guided_steps, 4);
}
