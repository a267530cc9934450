//! Guidance rules: a reasoner path steers only while the reasoner is alive, the path is
//! valid for the graph it answers, fresh, and its target unexplored; otherwise fallback in
//! the same decision. No invalid path is ever accepted.

use crate::util::episode;
use fare_agent::episode::Episode;
use fare_agent::guidance::EventKind;
use fare_agent::guidance::{Guidance, GuidanceConfig, Mode};
use fare_agent::link::graph_msg::to_msg;
use fare_agent::planner::PlannerKind;
use fare_protocol::GlobalPathMsg;
use fare_reasoner::heuristic::HeuristicWeights;
use fare_reasoner::reply::answer;
use fare_sim::generate::{WorldKind, WorldSize};
use std::time::Duration;

/// The robot's clock in the tests that are not about time.
const T0: Duration = Duration::ZERO;

/// An episode a little way in, with the graph message it would publish and a valid answer.
fn setup() -> (Episode, fare_protocol::GlobalGraphMsg, GlobalPathMsg) {
    let mut ep = episode(WorldKind::Indoor, WorldSize::Small, 1, PlannerKind::Guided);
    for _ in 0..40 {
        ep.step().unwrap();
    }
    let g = ep.agent.model.global.current().unwrap();
    let msg = to_msg(g, "robot", 7, 0);
    let path = answer(&msg, &Default::default(), &HeuristicWeights::default(), "test", 1, 0)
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
    gd.offer_path(path.clone(), T0);
    assert_eq!(gd.counters.paths_received, 1);
    let target = gd.target(ep.agent.model.global.current(), T0);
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
    gd.offer_path(path.clone(), T0);
    // Answers the published graph but names a node that does not exist.
    gd.record_published(msg.clone());
    let mut bad = path.clone();
    bad.nodes.push(9999);
    bad.waypoints.push(fare_protocol::Point::new(0.0, 0.0));
    gd.offer_path(bad, T0);
    // Does not start at the robot's node.
    let mut bad = path.clone();
    if msg.nodes.len() > 1 {
        let other = msg.nodes.iter().find(|n| n.id != msg.robot_node).unwrap();
        bad.nodes[0] = other.id;
        bad.waypoints[0] = fare_protocol::Point::new(other.x, other.y);
        gd.offer_path(bad, T0);
    }
    assert_eq!(gd.counters.paths_received, 0);
    assert!(gd.counters.paths_rejected >= 2);
    assert_eq!(gd.target(ep.agent.model.global.current(), T0), None);
    assert_eq!(gd.mode(), Mode::Fallback);
    assert!(
        gd.events.iter().filter(|e| e.event == EventKind::PathRejected).count() as u64
            == gd.counters.paths_rejected
    );
}

#[test]
fn losing_the_reasoner_falls_back_in_the_same_decision() {
    let (ep, msg, path) = setup();
    let mut gd = guidance();
    gd.record_published(msg);
    gd.set_reasoner_alive(true);
    gd.offer_path(path, T0);
    assert!(gd.target(ep.agent.model.global.current(), T0).is_some());
    gd.end_decision(true);
    gd.set_reasoner_alive(false);
    assert_eq!(gd.target(ep.agent.model.global.current(), T0), None);
    assert_eq!(gd.mode(), Mode::Fallback);
    let lost = gd.events.iter().find(|e| e.event == EventKind::ReasonerLost).unwrap().decision;
    let fell = gd.events.iter().find(|e| e.event == EventKind::SwitchToFallback).unwrap().decision;
    assert_eq!(lost, fell);
}

#[test]
fn stale_paths_stop_guiding() {
    let (ep, msg, path) = setup();
    let mut gd = guidance();
    gd.record_published(msg);
    gd.set_reasoner_alive(true);
    gd.offer_path(path, T0);
    for _ in 0..3 {
        assert!(gd.target(ep.agent.model.global.current(), T0).is_some());
        gd.end_decision(true);
    }
    assert!(
        gd.target(ep.agent.model.global.current(), T0).is_some(),
        "3 decisions old is still fresh"
    );
    gd.end_decision(true);
    assert_eq!(gd.target(ep.agent.model.global.current(), T0), None);
    let why = &gd.events.last().unwrap().reason;
    assert!(why.contains("decisions old"), "{why}");
    assert_eq!(gd.counters.guided_steps, 4);
}

/// Time is passed in, not read: a path's age is the difference of the times given, so the
/// same calls give the same verdict on any machine, and the clock the caller passes decides.
#[test]
fn paths_go_stale_on_the_clock_passed_in() {
    let (ep, msg, path) = setup();
    let mut gd = Guidance::new(GuidanceConfig { stale_ms: 100, stale_decisions: 60 });
    gd.record_published(msg);
    gd.set_reasoner_alive(true);
    let arrived = Duration::from_secs(7);
    gd.offer_path(path, arrived);
    let global = ep.agent.model.global.current();
    assert!(gd.target(global, arrived).is_some(), "just arrived");
    std::thread::sleep(Duration::from_millis(150));
    assert!(gd.target(global, arrived + Duration::from_millis(100)).is_some(), "100 ms is fresh");
    let steer = gd.steer(global, arrived + Duration::from_millis(101));
    assert_eq!(steer, fare_agent::world_model::Steer::LOCAL);
    let why = &gd.events.last().unwrap().reason;
    assert!(why.contains("101 ms old"), "{why}");
}
