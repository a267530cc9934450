//! bad input never panics, hangs or lies. Each case runs a release or debug binary
//! as a careless user (or an attacker) would, and asserts a non-zero exit within a few
//! seconds, a one-line message naming the flag, file or key, and no panic.

use fare_e2e::{Proc, binary, free_port, metrics, robot_agent};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// How long a refused command may take (they are refused before any work starts).
const LIMIT: Duration = Duration::from_secs(20);

/// Runs `program` with `args` in `dir`; asserts it fails within [`LIMIT`], with `want` in
/// its stderr and no panic; returns the exit code.
fn refused(program: &str, args: &[&str], dir: &Path, want: &str) -> i32 {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let name = format!("run{}", RUNS.fetch_add(1, Ordering::Relaxed));
    let mut p = Proc::start(&name, &binary(program), args, dir);
    let status = p.wait_for(LIMIT);
    let err = std::fs::read_to_string(dir.join(format!("{name}.err"))).unwrap_or_default();
    let status =
        status.unwrap_or_else(|| panic!("{program} {args:?} still running after {LIMIT:?}: {err}"));
    assert!(!status.success(), "{program} {args:?} should fail:\n{err}");
    assert!(err.contains(want), "{program} {args:?}: expected {want:?} in stderr:\n{err}");
    for bad in ["panicked", "RUST_BACKTRACE", "cannot convert float"] {
        assert!(!err.contains(bad), "{program} {args:?} panicked:\n{err}");
    }
    let error_lines = err.lines().filter(|l| l.starts_with("error")).count();
    assert!(error_lines <= 1, "{program} {args:?}: one error line wanted:\n{err}");
    status.code().unwrap_or(-1)
}

/// A FIFO in `dir` (no writer: opening it for reading would block forever).
fn fifo(dir: &Path, name: &str) -> String {
    let p = dir.join(name);
    let made = std::process::Command::new("mkfifo").arg(&p).status().expect("mkfifo");
    assert!(made.success(), "mkfifo {}", p.display());
    p.to_str().unwrap().to_string()
}

#[test]
fn robot_agent_refuses_bad_numbers_and_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("beams.toml"), "[sensor]\nangle_step_deg = 0.0001\n").unwrap();
    std::fs::write(d.join("type.toml"), "[episode]\nmax_steps = \"many\"\n").unwrap();
    std::fs::write(d.join("huge.json"), r#"{"nodes": 4000000000, "edges": []}"#).unwrap();
    let long = "x".repeat(9000);
    let (beams, types, huge) = (d.join("beams.toml"), d.join("type.toml"), d.join("huge.json"));
    let (beams, types, huge) =
        (beams.to_str().unwrap(), types.to_str().unwrap(), huge.to_str().unwrap());
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["explore", "--decision-hz", "1e-20"], "must be between 0.001 and 1000 Hz"),
        (vec!["explore", "--decision-hz", "NaN"], "--decision-hz"),
        (vec!["explore", "--decision-hz", "inf"], "--decision-hz"),
        (vec!["explore", "--max-steps", "0"], "--max-steps"),
        (vec!["explore", "--config", beams], "sensor.angle_step_deg must be between 0.1"),
        (vec!["explore", "--config", types], "episode.max_steps is not valid"),
        (vec!["explore", "--planner", "greedy", "--model", "m.fpm"], "--model: applies to"),
        (
            vec!["explore", "--reasoner", "embedded", "--robot-id", "bad id!"],
            "bad robot id \"bad id!\"",
        ),
        (vec!["explore", "--reasoner", "embedded", "--env-description", &long], "more than 8192"),
        (vec!["run", "--timeout-s", "-1"], "must be between 0.1 and 86400 seconds, got -1"),
        (vec!["run", "--timeout-s", "NaN"], "--timeout-s"),
        (vec!["run", "--timeout-s", "1e300"], "must be between 0.1 and 86400 seconds"),
        (vec!["communities", "--graph", huge], "more than the limit of 1000000"),
        (vec!["communities", "--graph", huge, "--repeat", "0"], "--repeat"),
        (vec!["bench", "--runs", "0"], "--runs: must be at least 1"),
        (vec!["bench", "--planners", "greedy,greedy"], "--planners: lists greedy twice"),
        (vec!["bench", "--seed-base", "18446744073709551615", "--runs", "2"], "largest seed"),
    ];
    for (mut args, want) in cases {
        let out = d.join("out");
        if args[0] != "communities" && args[0] != "run" {
            args.extend(["--quiet", "--out", out.to_str().unwrap()]);
        }
        refused("robot-agent", &args, d, want);
        assert!(!out.exists(), "{args:?} left outputs");
    }
}

#[test]
fn sim_refuses_bad_timeouts_and_describes_itself() {
    let dir = tempfile::tempdir().unwrap();
    for t in ["-1", "NaN", "1e300", "inf"] {
        refused("sim", &["--timeout-s", t], dir.path(), "--timeout-s");
    }
    let help = std::process::Command::new(binary("sim")).arg("--help").output().unwrap();
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(text.contains("simulated robot") && text.contains("Exit status"), "{text}");
    assert!(!text.contains("FARE robot agent"), "{text}");
}

/// Files that never end or never open: refused before they are opened for reading.
#[cfg(unix)]
#[test]
fn devices_and_fifos_are_refused_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let pipe = fifo(d, "pipe.json5");
    let out = d.join("out");
    let out = out.to_str().unwrap();
    for file in ["/dev/zero", pipe.as_str()] {
        let cases: Vec<(&str, Vec<&str>)> = vec![
            ("robot-agent", vec!["explore", "--quiet", "--out", out, "--config", file]),
            (
                "robot-agent",
                vec!["explore", "--quiet", "--out", out, "--planner", "rl", "--model", file],
            ),
            (
                "robot-agent",
                vec![
                    "explore",
                    "--quiet",
                    "--out",
                    out,
                    "--reasoner",
                    "remote",
                    "--zenoh-config",
                    file,
                ],
            ),
            ("robot-agent", vec!["train", "--quiet", "--out", out, "--config", file]),
            ("robot-agent", vec!["communities", "--graph", file, "--out", out]),
            ("sim", vec!["--zenoh-config", file]),
            ("reasoner-service", vec!["--config", file]),
            ("reasoner-service", vec!["--zenoh-config", file]),
        ];
        for (program, args) in cases {
            refused(program, &args, d, "not a regular file");
            assert!(!Path::new(out).exists(), "{args:?} left outputs");
        }
    }
}

#[test]
fn reasoner_refuses_bad_endpoints_urls_and_strategies() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let long = d.join("long.toml");
    std::fs::write(&long, format!("strategy = \"{}\"\n", "s".repeat(9000))).unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--connect", "127.0.0.1:7447"],
            "--connect \"127.0.0.1:7447\" is not a Zenoh endpoint",
        ),
        (vec!["--connect", "tcp/localhost"], "must be <protocol>/<host>:<port>"),
        (vec!["--listen", "udp/0.0.0.0:7447"], "uses udp/"),
        (vec!["--config", long.to_str().unwrap()], "strategy must have 1 to 8186 bytes"),
        (
            vec!["--llm-url", "http://", "--model", "m", "characterize", "x"],
            "llm.url must be a URL with a host",
        ),
        (
            vec!["--llm-timeout-s", "NaN", "--llm-url", "http://h:1", "--model", "m"],
            "llm.timeout_s",
        ),
    ];
    for (args, want) in cases {
        refused("reasoner-service", &args, d, want);
    }
}

/// An endpoint that cannot be reached is reported while zenoh retries it (it used to run
/// silently forever).
#[test]
fn an_unreachable_connect_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut p = Proc::start(
        "reasoner",
        &binary("reasoner-service"),
        &["--connect", &endpoint, "--listen", &format!("tcp/127.0.0.1:{}", free_port())],
        dir.path(),
    );
    p.wait_for_log(dir.path(), "no router or peer reachable at", Duration::from_secs(15));
    let err = std::fs::read_to_string(dir.path().join("reasoner.err")).unwrap();
    assert!(err.contains(&endpoint), "{err}");
    assert!(p.terminate(), "the reasoner stops cleanly on SIGTERM");
}

/// The decision cap is a failure scripts can see: exit status 3, outputs still written.
#[test]
fn a_step_cap_exits_with_status_3() {
    let dir = tempfile::tempdir().unwrap();
    let run = robot_agent(
        &["explore", "--quiet", "--world", "indoor", "--max-steps", "5", "--out", "out"],
        dir.path(),
    );
    assert_eq!(run.output.status.code(), Some(3), "{}", run.stderr());
    let m = metrics(&dir.path().join("out"));
    assert_eq!((m["done_reason"].as_str(), m["steps"].as_u64()), (Some("step_cap"), Some(5)));
    assert!(m["coverage"].as_f64().unwrap() < 0.99, "{m}");
    assert!(run.stdout().contains("step_cap"), "{}", run.stdout());
}
