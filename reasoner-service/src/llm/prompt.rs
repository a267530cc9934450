//! The prompts and their JSON schemas.
//!
//! Graph reasoning keeps a stable prefix (the system message: the task, the rules and the
//! strategy) so that servers with prefix caching skip re-reading it, and puts what changes —
//! graph and memory — last, in the compact "incident" encoding (each node then its
//! neighbours with costs). The prompt is bounded however large the map grows: the robot
//! sends a global graph pruned to its top-k communities, and [`path_prompt`] lists at most
//! [`MAX_PROMPT_NODES`] nodes (the nearest by path cost, a set closed under shortest-path
//! prefixes), the last [`MAX_VISITED`] visited nodes and the remembered paths. It ends with
//! the heuristic's plan for the same graph — the order in which it would finish the
//! unexplored nodes ([`plan_tour`]) and its path to the first — as a hint the LLM may
//! override; its answer is checked exactly as any other.

use crate::heuristic::{HeuristicWeights, Memory, plan_tour, shortest_paths};
use crate::strategy::weights::weights_for;
use crate::strategy::{Characterisation, Strategy};
use fare_protocol::GlobalGraphMsg;
use serde_json::{Value, json};
use std::collections::{BTreeSet, HashSet};
use std::fmt::Write;

/// Most graph nodes a path prompt lists.
pub const MAX_PROMPT_NODES: usize = 48;
/// Most visited nodes a path prompt lists.
pub const MAX_VISITED: usize = 24;
/// Most stops of the heuristic's tour a path prompt lists.
pub const MAX_HINT_STOPS: usize = 16;

/// A prompt: (role, content) messages and the schema the answer must follow.
#[derive(Debug, Clone, PartialEq)]
pub struct Prompt {
    /// `system` then `user` messages.
    pub messages: Vec<(String, String)>,
    /// JSON schema of the answer.
    pub schema: Value,
    /// Name of the schema (for `json_schema.name`).
    pub name: &'static str,
    /// Node ids the answer may use (empty for non-path prompts).
    pub ids: Vec<u32>,
}

impl Prompt {
    /// Total bytes of the messages.
    pub fn bytes(&self) -> usize {
        self.messages.iter().map(|(_, c)| c.len()).sum()
    }

    /// The same prompt with the previous answer and the reason it was refused appended, for
    /// the one retry.
    pub fn with_correction(&self, answer: &str, error: &str) -> Prompt {
        let mut p = self.clone();
        let answer: String = answer.chars().take(400).collect();
        p.messages.push(("assistant".into(), answer));
        p.messages.push((
            "user".into(),
            format!(
                "That answer was rejected: {error}. Answer again with valid JSON only. /no_think"
            ),
        ));
        p
    }
}

/// The prompt asking for a global path on `g`, with the tour the heuristic would take under
/// `strategy`'s weights (the default weights without one) as a hint.
pub fn path_prompt(g: &GlobalGraphMsg, memory: &Memory, strategy: Option<&Strategy>) -> Prompt {
    let dist = shortest_paths(g, g.robot_node);
    let mut near: Vec<(f64, u32)> = dist.iter().map(|(&id, &(d, _))| (d, id)).collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    near.truncate(MAX_PROMPT_NODES);
    let kept: BTreeSet<u32> = near.iter().map(|&(_, id)| id).collect();

    let mut system = String::from(
        "You guide a robot exploring an unknown environment. You see a graph of the known \
         area: each node is a region with its position in metres, its utility (how much is \
         still unseen there) and whether it is explored. Choose where the robot goes next: a \
         path of node ids that starts at the robot's node, moves only between adjacent nodes \
         and ends at an unexplored node. Prefer high utility reached at low cost; avoid \
         going back and forth between targets; finish an area before leaving it. A suggested \
         order of the unexplored nodes (a tour by path cost under the strategy) is given; \
         follow it unless you see a better one.\n",
    );
    if let Some(s) = strategy {
        system.push_str("Exploration strategy:\n");
        system.push_str(&s.prompt_lines());
    }
    system.push_str("Answer with JSON only: {\"path\": [node ids]}.");

    let mut user = format!("Robot at node {}.\nNodes (id: x,y | utility | state):\n", g.robot_node);
    for n in g.nodes.iter().filter(|n| kept.contains(&n.id)) {
        let state = if n.explored { "explored" } else { "unexplored" };
        let _ = writeln!(user, "{}: {:.1},{:.1} | {} | {state}", n.id, n.x, n.y, n.utility);
    }
    user.push_str("Adjacency (id: neighbour(cost m)):\n");
    for id in &kept {
        let nbrs: Vec<String> = g
            .edges
            .iter()
            .filter_map(|e| match (e.a == *id, e.b == *id) {
                (true, _) if kept.contains(&e.b) => Some((e.b, e.cost_m)),
                (_, true) if kept.contains(&e.a) => Some((e.a, e.cost_m)),
                _ => None,
            })
            .map(|(o, c)| format!("{o}({c:.0})"))
            .collect();
        let _ = writeln!(user, "{id}: {}", nbrs.join(", "));
    }
    let present: HashSet<u32> = g.nodes.iter().map(|n| n.id).collect();
    let visited: Vec<String> = memory
        .visited
        .iter()
        .rev()
        .filter(|v| present.contains(v))
        .take(MAX_VISITED)
        .map(u32::to_string)
        .collect();
    let _ = writeln!(user, "Visited nodes: [{}]", visited.join(", "));
    for p in &memory.recent_paths {
        let ids: Vec<String> = p.iter().take(16).map(u32::to_string).collect();
        let _ = writeln!(user, "Earlier path: [{}]", ids.join(", "));
    }
    let weights = strategy.map_or_else(HeuristicWeights::default, weights_for);
    if let Some(plan) = plan_tour(g, memory, &weights) {
        let ids = |v: &[u32]| v.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
        let stops: Vec<u32> = plan.tour.iter().copied().take(MAX_HINT_STOPS).collect();
        let path: Vec<u32> = plan.path.iter().copied().take(16).collect();
        let _ = writeln!(user, "Suggested order: [{}]", ids(&stops));
        let _ = writeln!(user, "Suggested path: [{}]", ids(&path));
    }
    let _ = write!(user, "Give the path from node {}. /no_think", g.robot_node);

    let ids: Vec<u32> = kept.into_iter().collect();
    let schema = json!({
        "type": "object",
        "properties": {
            "path": {
                "type": "array",
                "items": {"type": "integer", "enum": ids},
                "minItems": 1,
                "maxItems": 16
            }
        },
        "required": ["path"],
        "additionalProperties": false
    });
    Prompt {
        messages: vec![("system".into(), system), ("user".into(), user)],
        schema,
        name: "global_path",
        ids,
    }
}

/// The prompt asking for the characterisation of `description`.
pub fn characterisation_prompt(description: &str) -> Prompt {
    let system = "You characterise environments for a robot that must explore them. Fill \
                  every field of the JSON schema with one of its allowed values. Answer with \
                  JSON only."
        .to_string();
    let user = format!("Environment: {description}\nCharacterise it. /no_think");
    Prompt {
        messages: vec![("system".into(), system), ("user".into(), user)],
        schema: Characterisation::schema(),
        name: "environment_characterisation",
        ids: Vec::new(),
    }
}

/// The prompt asking for a strategy for `description`, characterised as `c`.
pub fn strategy_prompt(description: &str, c: &Characterisation) -> Prompt {
    let system = "You choose exploration strategies for a robot. Low connectivity calls for \
                  more backtrack tolerance and escape-route awareness; dense or irregular \
                  obstacles for conservative motion and clearance; high navigation difficulty \
                  for reliability over speed. Fill every field of the JSON schema with one of \
                  its allowed values. Answer with JSON only."
        .to_string();
    let user = format!(
        "Environment: {description}\nCharacteristics: {}\nChoose the strategy. /no_think",
        serde_json::to_string(c).unwrap_or_default()
    );
    Prompt {
        messages: vec![("system".into(), system), ("user".into(), user)],
        schema: Strategy::schema(),
        name: "exploration_strategy",
        ids: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_protocol::{GraphEdge, GraphNode, Header};

    fn chain(n: u32) -> GlobalGraphMsg {
        GlobalGraphMsg {
            header: Header::new("r", 1, 0),
            robot_node: 0,
            nodes: (0..n)
                .map(|id| GraphNode {
                    id,
                    x: id as f64 * 3.0,
                    y: 1.0,
                    utility: id % 5,
                    explored: id % 5 == 0,
                    members: 3,
                })
                .collect(),
            edges: (1..n).map(|i| GraphEdge { a: i - 1, b: i, cost_m: 3.0 }).collect(),
        }
    }

    #[test]
    fn the_prompt_holds_graph_memory_strategy_and_an_id_enum() {
        let g = chain(5);
        let mut m = Memory::default();
        m.record(0, &[0, 1, 2]);
        let s = crate::strategy::rules::balanced();
        let p = path_prompt(&g, &m, Some(&s));
        let user = &p.messages[1].1;
        assert!(user.contains("Robot at node 0."));
        assert!(user.contains("2: 6.0,1.0 | 2 | unexplored"), "{user}");
        assert!(user.contains("1: 0(3), 2(3)"), "{user}");
        assert!(user.contains("Visited nodes: [0]") && user.contains("Earlier path: [0, 1, 2]"));
        assert!(p.messages[0].1.contains("backtrack_tolerance=moderate"));
        // Unexplored 1..=4 on a chain from 0: the heuristic's tour walks it out in order.
        assert!(user.contains("Suggested order: [1, 2, 3, 4]"), "{user}");
        assert!(user.contains("Suggested path: [0, 1]"), "{user}");
        assert_eq!(p.schema["properties"]["path"]["items"]["enum"], json!([0, 1, 2, 3, 4]));
    }

    #[test]
    fn the_prompt_is_bounded_however_large_the_graph() {
        let small = path_prompt(&chain(40), &Memory::default(), None).bytes();
        let huge = path_prompt(&chain(1000), &Memory::default(), None);
        assert_eq!(huge.ids.len(), MAX_PROMPT_NODES);
        assert!(huge.bytes() < 4096, "{} bytes", huge.bytes());
        assert!(huge.bytes() < small * 2);
        // The nearest nodes are kept: the robot's and its neighbours.
        assert_eq!(&huge.ids[..3], &[0, 1, 2]);
    }
}
