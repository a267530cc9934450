//! The robot's build: `fare-agent` (the brain and its edges) depends on none of the lab's
//! crates, and its thin binary `fare-agent` runs a robot on its own. The compiler keeps the lab
//! out: these are the dependency lists cargo resolves, not a review's.

use std::path::Path;
use std::process::Command;

/// The packages `cargo tree -p PACKAGE -e normal` lists (features as a plain build of it).
fn normal_dependencies(package: &str) -> Vec<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = Command::new(cargo)
        .args(["tree", "-p", package, "-e", "normal", "--prefix", "none", "--format", "{p}"])
        .current_dir(&root)
        .output()
        .expect("cargo tree runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let mut names: Vec<String> =
        text.lines().filter_map(|l| l.split_whitespace().next()).map(String::from).collect();
    names.sort();
    names.dedup();
    names
}

/// What only the lab needs: charts, progress bars, the command-line parser, the LLM client,
/// burn's training, and the lab itself.
const LAB_ONLY: [&str; 7] =
    ["plotters", "indicatif", "clap", "reqwest", "burn-autodiff", "burn-optim", "fare-robot-agent"];

#[test]
fn the_robots_crate_depends_on_nothing_of_the_lab() {
    let deps = normal_dependencies("fare-agent");
    assert!(deps.iter().any(|d| d == "zenoh") && deps.iter().any(|d| d == "burn"), "{deps:?}");
    for lab in LAB_ONLY {
        assert!(!deps.iter().any(|d| d == lab), "fare-agent depends on {lab}: {deps:?}");
    }
}

#[test]
fn the_robots_binary_adds_only_its_command_line() {
    let agent = normal_dependencies("fare-agent");
    let cli = normal_dependencies("fare-agent-cli");
    let added: Vec<&String> = cli.iter().filter(|d| !agent.contains(d)).collect();
    assert!(added.iter().any(|d| *d == "clap"), "{added:?}");
    for lab in
        ["plotters", "indicatif", "reqwest", "burn-autodiff", "burn-optim", "fare-robot-agent"]
    {
        assert!(!cli.iter().any(|d| d == lab), "fare-agent-cli depends on {lab}");
    }
    // The lab is built on the robot's crate, not beside it.
    assert!(normal_dependencies("fare-robot-agent").iter().any(|d| d == "fare-agent"));
}
