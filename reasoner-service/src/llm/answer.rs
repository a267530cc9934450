//! Reading an answer: strip `<think>` blocks, find the JSON object in whatever prose or code
//! fence surrounds it, and check a path against the graph it is for.
//!
//! Servers do not always honour the schema (several fall back to unconstrained output), so
//! nothing here trusts it: every id, every hop and the target are checked again.

use crate::error::LlmError;
use crate::heuristic::shortest_paths;
use fare_protocol::GlobalGraphMsg;
use fare_protocol::validate::MAX_PATH_NODES;
use serde_json::Value;
use std::collections::{HashMap, HashSet};

/// `content` without reasoning: every `<think>…</think>` span removed, everything up to a
/// dangling `</think>` dropped (the template opened the block), and an unclosed `<think>`
/// dropped with all that follows it.
pub fn strip_think(content: &str) -> String {
    let mut s = content.to_string();
    while let Some(start) = s.find("<think>") {
        match s[start..].find("</think>") {
            Some(len) => s.replace_range(start..start + len + "</think>".len(), ""),
            None => s.truncate(start),
        }
    }
    if let Some(end) = s.rfind("</think>") {
        s.replace_range(..end + "</think>".len(), "");
    }
    s.trim().to_string()
}

/// The first balanced top-level JSON object in `text`, parsed.
///
/// # Errors
/// [`LlmError::Empty`] for blank text, [`LlmError::NoJson`] when no object parses.
pub fn extract_json(text: &str) -> Result<Value, LlmError> {
    let text = strip_think(text);
    if text.is_empty() {
        return Err(LlmError::Empty);
    }
    let bytes = text.as_bytes();
    let mut from = 0;
    while let Some(off) = text[from..].find('{') {
        let start = from + off;
        let (mut depth, mut in_str, mut esc) = (0usize, false, false);
        let mut end = None;
        for (i, &b) in bytes.iter().enumerate().skip(start) {
            if in_str {
                match (esc, b) {
                    (true, _) => esc = false,
                    (false, b'\\') => esc = true,
                    (false, b'"') => in_str = false,
                    _ => {}
                }
                continue;
            }
            match b {
                b'"' => in_str = true,
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = Some(i);
                        break;
                    }
                }
                _ => {}
            }
        }
        match end {
            Some(end) => match serde_json::from_str(&text[start..=end]) {
                Ok(v) => return Ok(v),
                Err(_) => from = start + 1,
            },
            None => break,
        }
    }
    let mut head: String = text.chars().take(80).collect();
    if head.len() < text.len() {
        head.push('…');
    }
    Err(LlmError::NoJson(head))
}

/// The node ids of a `{"path": [...]}` answer (integers, or strings of digits).
///
/// # Errors
/// [`LlmError::Schema`] when there is no `path` array; [`LlmError::UnknownId`] for an entry
/// that is no node id at all.
pub fn path_ids(v: &Value) -> Result<Vec<i64>, LlmError> {
    let arr = v
        .get("path")
        .and_then(Value::as_array)
        .ok_or_else(|| LlmError::Schema("expected {\"path\": [node ids]}".into()))?;
    arr.iter()
        .map(|x| match x {
            Value::Number(n) => n.as_i64().ok_or(LlmError::UnknownId { id: -1 }),
            Value::String(s) => s.trim().parse::<i64>().map_err(|_| LlmError::UnknownId { id: -1 }),
            _ => Err(LlmError::Schema(format!("path entries must be node ids, got {x}"))),
        })
        .collect()
}

/// A checked path and how it was made to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedPath {
    /// Node ids from the robot's node to an unexplored node, each adjacent to the next.
    pub nodes: Vec<u32>,
    /// Hops that were not edges and were joined by the shortest path.
    pub joined_hops: usize,
}

/// Checks `ids` as a path on `g`: ids exist, the first is the robot's node, consecutive nodes
/// are adjacent (or, with `join_hops`, joined by the shortest path between them; a repeated
/// id is dropped), the last is unexplored, and the result fits a path message.
///
/// # Errors
/// The first rule broken.
pub fn check_path(
    ids: &[i64],
    g: &GlobalGraphMsg,
    join_hops: bool,
) -> Result<CheckedPath, LlmError> {
    let nodes: HashMap<u32, bool> = g.nodes.iter().map(|n| (n.id, n.explored)).collect();
    let mut path = Vec::with_capacity(ids.len());
    for &id in ids {
        match u32::try_from(id) {
            Ok(u) if nodes.contains_key(&u) => path.push(u),
            _ => return Err(LlmError::UnknownId { id }),
        }
    }
    let first = *path.first().ok_or_else(|| LlmError::Schema("the path is empty".into()))?;
    if first != g.robot_node {
        return Err(LlmError::WrongStart { first, robot_node: g.robot_node });
    }
    let edges: HashSet<(u32, u32)> = g.edges.iter().map(|e| (e.a.min(e.b), e.a.max(e.b))).collect();
    let mut out = vec![first];
    let mut joined_hops = 0;
    for &to in &path[1..] {
        let from = *out.last().unwrap_or(&first);
        if from == to {
            continue;
        }
        if edges.contains(&(from.min(to), from.max(to))) {
            out.push(to);
        } else if join_hops {
            let tree = shortest_paths(g, from);
            if !tree.contains_key(&to) {
                return Err(LlmError::Unreachable { from, to });
            }
            let mut leg = vec![to];
            let mut cur = to;
            while cur != from {
                cur = tree[&cur].1;
                leg.push(cur);
            }
            leg.pop();
            leg.reverse();
            out.extend(leg);
            joined_hops += 1;
        } else {
            return Err(LlmError::NotAdjacent { from, to });
        }
        if out.len() > MAX_PATH_NODES {
            return Err(LlmError::TooLong { len: out.len(), max: MAX_PATH_NODES });
        }
    }
    let last = *out.last().unwrap_or(&first);
    if nodes.get(&last).copied().unwrap_or(true) {
        return Err(LlmError::ExploredTarget { id: last });
    }
    Ok(CheckedPath { nodes: out, joined_hops })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_protocol::{GraphEdge, GraphNode, Header};
    use serde_json::json;

    /// 0 – 1 – 2 – 3, robot at 0, 0 and 1 explored; 9 unconnected and unexplored.
    fn line() -> GlobalGraphMsg {
        let node = |id: u32, explored| GraphNode {
            id,
            x: id as f64,
            y: 0.0,
            utility: if explored { 0 } else { 4 },
            explored,
            members: 1,
        };
        GlobalGraphMsg {
            header: Header::new("r", 3, 0),
            robot_node: 0,
            nodes: vec![
                node(0, true),
                node(1, true),
                node(2, false),
                node(3, false),
                node(9, false),
            ],
            edges: (0..3).map(|i| GraphEdge { a: i, b: i + 1, cost_m: 1.0 }).collect(),
        }
    }

    #[test]
    fn think_blocks_prose_and_fences_are_removed() {
        let v = extract_json(
            "<think>the path {is} long</think>Sure! ```json\n{\"path\": [0, 1]}\n``` done",
        )
        .unwrap();
        assert_eq!(v, json!({"path": [0, 1]}));
        assert_eq!(strip_think("x</think> {\"a\":1}"), "{\"a\":1}");
        assert_eq!(strip_think("{\"a\":1}<think>never closed"), "{\"a\":1}");
        assert_eq!(extract_json("{\"s\": \"a } b\", \"path\": []}").unwrap()["s"], "a } b");
        assert!(matches!(extract_json("<think>only thoughts</think>"), Err(LlmError::Empty)));
        assert!(matches!(extract_json("no json {here"), Err(LlmError::NoJson(_))));
    }

    #[test]
    fn ids_must_exist_start_at_the_robot_and_end_unexplored() {
        let g = line();
        assert_eq!(check_path(&[0, 1, 2], &g, false).unwrap().nodes, vec![0, 1, 2]);
        assert_eq!(check_path(&[0, 7], &g, true), Err(LlmError::UnknownId { id: 7 }));
        assert_eq!(check_path(&[0, -3], &g, true), Err(LlmError::UnknownId { id: -3 }));
        assert_eq!(
            check_path(&[1, 2], &g, true),
            Err(LlmError::WrongStart { first: 1, robot_node: 0 })
        );
        assert_eq!(check_path(&[0, 1], &g, true), Err(LlmError::ExploredTarget { id: 1 }));
        assert_eq!(check_path(&[0], &g, true), Err(LlmError::ExploredTarget { id: 0 }));
    }

    #[test]
    fn hops_are_joined_by_the_shortest_path_or_refused() {
        let g = line();
        assert_eq!(check_path(&[0, 2], &g, false), Err(LlmError::NotAdjacent { from: 0, to: 2 }));
        let p = check_path(&[0, 0, 3], &g, true).unwrap();
        assert_eq!((p.nodes, p.joined_hops), (vec![0, 1, 2, 3], 1));
        assert_eq!(check_path(&[0, 9], &g, true), Err(LlmError::Unreachable { from: 0, to: 9 }));
    }

    #[test]
    fn path_ids_reads_numbers_and_digit_strings_only() {
        assert_eq!(path_ids(&json!({"path": [0, "2"]})).unwrap(), vec![0, 2]);
        assert!(matches!(path_ids(&json!({"route": [0]})), Err(LlmError::Schema(_))));
        assert!(matches!(path_ids(&json!({"path": ["n0"]})), Err(LlmError::UnknownId { .. })));
        assert!(matches!(path_ids(&json!({"path": [[0]]})), Err(LlmError::Schema(_))));
    }
}
