//! What the agent shows in RViz and Foxglove, as ROS 2 messages in the map frame: the global
//! belief graph as a `visualization_msgs/MarkerArray` (G_t's viewpoints coloured by the
//! community they belong to, the global nodes and edges, the reasoner's path), the planned
//! path to the current goal as a `nav_msgs/Path`, and a one-line JSON status. Used by the ROS 2
//! face and by `--record`.

use crate::decision::Agent;
use fare_ros2::geometry::planar_pose;
use fare_ros2::msg::{
    ColorRGBA, Header, MapMetaData, Marker, MarkerArray, OccupancyGrid, Path, Point, Pose,
    PoseStamped, StringMsg, Time, Vector3,
};
use fare_sim::GridSpec;

/// A colour per community id (the hues of the report pictures), never darker than 15 %.
pub fn community_colour(id: u32) -> ColorRGBA {
    let (r, g, b) = crate::communities::community_hue(id as usize);
    let c = |v: f64| (0.15 + 0.85 * v) as f32;
    ColorRGBA { r: c(r), g: c(g), b: c(b), a: 1.0 }
}

/// An occupancy grid of geometry `spec` with `cells` (−1, 0–100) in `frame`.
pub fn grid_message(spec: &GridSpec, cells: Vec<i8>, frame: &str, stamp: Time) -> OccupancyGrid {
    let mut info = MapMetaData {
        map_load_time: stamp,
        resolution: spec.resolution_m as f32,
        width: spec.width,
        height: spec.height,
        ..MapMetaData::default()
    };
    info.origin.position.x = spec.origin.x;
    info.origin.position.y = spec.origin.y;
    OccupancyGrid { header: Header::new(stamp, frame), info, data: cells }
}

fn point(x: f64, y: f64, z: f64) -> Point {
    Point { x, y, z }
}

fn marker(header: &Header, ns: &str, id: i32, kind: i32, size: f64, colour: ColorRGBA) -> Marker {
    Marker {
        header: header.clone(),
        ns: ns.into(),
        id,
        marker_type: kind,
        action: Marker::ADD,
        pose: Pose::default(),
        scale: Vector3 { x: size, y: size, z: size },
        color: colour,
        ..Marker::default()
    }
}

/// Marker namespaces, in the order of the array (after a `DELETEALL`).
pub const MARKER_NAMESPACES: [&str; 4] =
    ["fare/viewpoints", "fare/global_edges", "fare/global_nodes", "fare/reasoner_path"];

/// The global belief graph as markers in `frame`, stamped `stamp`. Starts with a `DELETEALL`
/// so markers of an older graph vanish.
pub fn graph_markers(agent: &Agent, frame: &str, stamp: Time) -> MarkerArray {
    let header = Header::new(stamp, frame);
    let white = ColorRGBA { r: 1.0, g: 1.0, b: 1.0, a: 0.8 };
    let mut out =
        vec![Marker { header: header.clone(), action: Marker::DELETEALL, ..Marker::default() }];
    let Some(g) = agent.model.global.current() else {
        return MarkerArray { markers: out };
    };
    let graph = &agent.model.graph;
    let mut views = marker(&header, MARKER_NAMESPACES[0], 0, Marker::SPHERE_LIST, 0.15, white);
    for n in &g.nodes {
        let c = community_colour(n.id.0);
        for &m in &n.members {
            let p = graph.node(m).pos;
            views.points.push(point(p.x, p.y, 0.05));
            views.colors.push(c);
        }
    }
    let mut edges = marker(&header, MARKER_NAMESPACES[1], 0, Marker::LINE_LIST, 0.05, white);
    for e in &g.edges {
        if let (Some(a), Some(b)) = (g.node(e.a), g.node(e.b)) {
            edges.points.push(point(a.pos.x, a.pos.y, 0.1));
            edges.points.push(point(b.pos.x, b.pos.y, 0.1));
        }
    }
    let mut nodes = marker(&header, MARKER_NAMESPACES[2], 0, Marker::SPHERE_LIST, 0.4, white);
    for n in &g.nodes {
        nodes.points.push(point(n.pos.x, n.pos.y, 0.1));
        let mut c = community_colour(n.id.0);
        if n.explored {
            c.a = 0.35;
        }
        nodes.colors.push(c);
    }
    out.extend([views, edges, nodes]);
    if let Some(path) = agent.guidance.latest_path() {
        let red = ColorRGBA { r: 1.0, g: 0.1, b: 0.1, a: 1.0 };
        let mut line = marker(&header, MARKER_NAMESPACES[3], 0, Marker::LINE_STRIP, 0.12, red);
        line.points = path.waypoints.iter().map(|w| point(w.x, w.y, 0.2)).collect();
        if line.points.len() >= 2 {
            out.push(line);
        }
    }
    MarkerArray { markers: out }
}

/// The planned path from the robot's node to the viewpoint nearest `goal`, over G_t's
/// shortest paths (just the robot's node when there is no goal or no path).
pub fn planned_path(agent: &Agent, frame: &str, stamp: Time, goal: Option<(f64, f64)>) -> Path {
    let header = Header::new(stamp, frame);
    let m = &agent.model;
    let target = goal.and_then(|(x, y)| {
        m.graph
            .nodes()
            .iter()
            .enumerate()
            .filter(|(_, n)| n.active)
            .map(|(i, n)| (i, n.pos.distance(fare_sim::Point2::new(x, y))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| crate::graph::NodeId(i as u32))
    });
    let nodes =
        target.and_then(|t| m.paths.path_to(&m.graph, t)).unwrap_or_else(|| vec![m.robot()]);
    let poses = nodes
        .iter()
        .map(|&n| {
            let p = m.graph.node(n).pos;
            PoseStamped { header: header.clone(), pose: planar_pose(p.x, p.y, 0.0) }
        })
        .collect();
    Path { header, poses }
}

/// A one-line JSON status: decision, mode, planner, graph size, and the face's `counts`
/// (e.g. goals sent, refused inputs).
pub fn status(agent: &Agent, counts: &[(&str, u64)]) -> StringMsg {
    let g = agent.model.global.current();
    let mut s = serde_json::json!({
        "decision": agent.guidance.decision(),
        "mode": format!("{:?}", agent.guidance.mode()).to_lowercase(),
        "planner": agent.planner_name(),
        "viewpoints": agent.model.graph.active_count(),
        "global_nodes": g.map_or(0, |g| g.nodes.len()),
    });
    for &(k, v) in counts {
        s[k] = v.into();
    }
    StringMsg { data: s.to_string() }
}
