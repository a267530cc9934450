//! Helpers for end-to-end tests: find the workspace's binaries and run them as a user would.
//!
//! The binaries are looked up next to the test executable (`target/<profile>/`). `cargo test
//! --workspace` builds them (the packages that own them have integration tests); when running
//! this package alone, `cargo build --workspace --bins` first.
#![deny(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Path of a workspace binary built in the same profile as the running test.
pub fn binary(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/e2e-<hash> → target/<profile>/<name>
    let dir = exe.parent().and_then(Path::parent).expect("target/<profile>");
    let path = dir.join(name);
    assert!(
        path.exists(),
        "{} not found: build it first with `cargo build --workspace --bins` (or run `cargo test --workspace`)",
        path.display()
    );
    path
}

/// The result of running a binary.
#[derive(Debug)]
pub struct Run {
    /// Exit status, stdout and stderr.
    pub output: Output,
}

impl Run {
    /// Whether the process exited with status 0.
    pub fn ok(&self) -> bool {
        self.output.status.success()
    }

    /// Standard output as text.
    pub fn stdout(&self) -> String {
        String::from_utf8_lossy(&self.output.stdout).into_owned()
    }

    /// Standard error as text.
    pub fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.output.stderr).into_owned()
    }
}

/// Runs `robot-agent` with `args` in `cwd`.
pub fn robot_agent(args: &[&str], cwd: &Path) -> Run {
    let output = Command::new(binary("robot-agent"))
        .args(args)
        .current_dir(cwd)
        .env("FARE_LOG", "warn")
        .output()
        .expect("spawn robot-agent");
    Run { output }
}

/// Reads and parses `dir/metrics.json`.
pub fn metrics(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("metrics.json")).expect("metrics.json written");
    serde_json::from_str(&text).expect("metrics.json is JSON")
}

/// The Python interpreter with the test requirements (networkx): `$FARE_PYTHON`, else the
/// workspace's `.venv` made by `scripts/test.sh`.
pub fn python_path() -> PathBuf {
    if let Some(p) = std::env::var_os("FARE_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    assert!(
        venv.exists(),
        "{} not found: run ./scripts/test.sh (it creates .venv with networkx) or set FARE_PYTHON",
        venv.display()
    );
    venv
}

/// Runs the test Python with `args`.
pub fn python(args: &[&str]) -> Run {
    let output = Command::new(python_path()).args(args).output().expect("spawn python");
    Run { output }
}
