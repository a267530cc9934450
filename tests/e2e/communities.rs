//! Community detection checked against networkx (installed by `scripts/test.sh` into
//! `.venv`): graphs exported by `robot-agent graph` from all three worlds, and random
//! geometric graphs through `robot-agent communities`.

use fare_e2e::{binary, python, robot_agent};

#[test]
fn louvain_and_modularity_agree_with_networkx() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    // Early graphs (a few hundred viewpoints) are where a single Louvain run falls short of
    // networkx's best; late ones are large.
    for (world, steps) in [
        ("indoor", "250"),
        ("forest", "250"),
        ("warehouse", "250"),
        ("indoor", "30"),
        ("forest", "30"),
        ("warehouse", "40"),
    ] {
        let out = dir.path().join(format!("{world}-{steps}"));
        let run = robot_agent(
            &[
                "graph",
                "--world",
                world,
                "--seed",
                "2",
                "--steps",
                steps,
                "--out",
                out.to_str().unwrap(),
            ],
            dir.path(),
        );
        assert!(run.ok(), "{}", run.stderr());
        assert!(out.join("communities.png").exists());
        let g: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("graph.json")).unwrap())
                .unwrap();
        for key in
            ["nodes", "edges", "communities", "modularity", "community_q", "kept", "global_graph"]
        {
            assert!(g.get(key).is_some(), "graph.json lacks {key}");
        }
        assert!(g["global_graph"]["nodes"].as_array().unwrap().len() >= 2);
        files.push(out.join("graph.json").to_str().unwrap().to_string());
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/nx_check.py");
    let mut args = vec![script, "check"];
    args.extend(files.iter().map(String::as_str));
    let run = python(&args);
    assert!(run.ok(), "networkx check failed:\n{}\n{}", run.stdout(), run.stderr());
    let bin = binary("robot-agent");
    let run = python(&[script, "rgg", bin.to_str().unwrap(), "5"]);
    assert!(run.ok(), "networkx check failed:\n{}\n{}", run.stdout(), run.stderr());
    assert_eq!(run.stdout().lines().count(), 5, "{}", run.stdout());
}

#[test]
fn the_networkx_check_itself_catches_a_wrong_modularity() {
    // Guard against a checker that always passes: corrupt one value and expect a failure.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("g");
    let run = robot_agent(
        &[
            "graph",
            "--world",
            "indoor",
            "--size",
            "small",
            "--steps",
            "60",
            "--out",
            out.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert!(run.ok(), "{}", run.stderr());
    let path = out.join("graph.json");
    let mut g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let q = g["modularity"].as_f64().unwrap();
    g["modularity"] = serde_json::json!(q + 1e-6);
    std::fs::write(&path, g.to_string()).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/nx_check.py");
    let run = python(&[script, "check", path.to_str().unwrap()]);
    assert!(!run.ok(), "a modularity off by 1e-6 passed:\n{}", run.stdout());
    assert!(run.stderr().contains("networkx Q"), "{}", run.stderr());
}
