//! Test helpers: the Python interpreter with the oracles, and running its scripts.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The crate's directory.
pub fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The Python with rosbags, the ROS 2 wheels, eclipse-zenoh and mcap: `$FARE_PYTHON`, else
/// the workspace's `.venv` made by `scripts/test.sh`.
pub fn python() -> PathBuf {
    let p = std::env::var_os("FARE_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| crate_dir().join("../../.venv/bin/python"));
    assert!(
        p.exists(),
        "{} not found: run ./scripts/test.sh (it sets up .venv with rosbags, the ROS 2 wheels, eclipse-zenoh and mcap) or set FARE_PYTHON",
        p.display()
    );
    p
}

/// A script of `tests/python/`.
pub fn script(name: &str) -> PathBuf {
    crate_dir().join("tests/python").join(name)
}

/// Runs `ros2_oracle.py <args>` and asserts it passed, printing its output either way.
pub fn oracle(args: &[&Path]) -> Output {
    let out = Command::new(python())
        .arg(script("ros2_oracle.py"))
        .args(args)
        .output()
        .expect("spawn python");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "oracle {args:?} failed:\n{stderr}\n{stdout}");
    eprintln!("{stderr}");
    out
}

/// Lower-case hex.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Bytes of lower-case hex.
pub fn unhex(s: &str) -> Vec<u8> {
    (0..s.len()).step_by(2).map(|i| u8::from_str_radix(&s[i..i + 2], 16).expect("hex")).collect()
}
