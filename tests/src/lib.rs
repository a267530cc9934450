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

/// A child process that is killed when dropped (so a failing test leaves nothing running).
#[derive(Debug)]
pub struct Proc {
    /// The child.
    pub child: std::process::Child,
    /// What it is, for messages.
    pub name: String,
}

impl Proc {
    /// Starts `program` with `args`, stdout and stderr to files in `log_dir`.
    pub fn start(name: &str, program: &Path, args: &[&str], log_dir: &Path) -> Proc {
        Self::start_with_env(name, program, args, &[], log_dir)
    }

    /// As [`start`](Self::start), with `env` added to the environment.
    pub fn start_with_env(
        name: &str,
        program: &Path,
        args: &[&str],
        env: &[(&str, &str)],
        log_dir: &Path,
    ) -> Proc {
        let out = std::fs::File::create(log_dir.join(format!("{name}.out"))).expect("log file");
        let err = std::fs::File::create(log_dir.join(format!("{name}.err"))).expect("log file");
        let child = Command::new(program)
            .args(args)
            .env("FARE_LOG", "info")
            .envs(env.iter().copied())
            .stdout(out)
            .stderr(err)
            .spawn()
            .unwrap_or_else(|e| panic!("spawn {}: {e}", program.display()));
        Proc { child, name: name.into() }
    }

    /// Waits until the process's stderr log (in `log_dir`) contains `text`.
    pub fn wait_for_log(&self, log_dir: &Path, text: &str, limit: std::time::Duration) {
        let path = log_dir.join(format!("{}.err", self.name));
        let t0 = std::time::Instant::now();
        while !std::fs::read_to_string(&path).unwrap_or_default().contains(text) {
            assert!(t0.elapsed() < limit, "{} did not log {text:?} within {limit:?}", self.name);
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    }

    /// Sends SIGKILL (a crash: no goodbye on the link).
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// Sends SIGTERM and waits for a clean exit; returns whether it exited with status 0.
    pub fn terminate(&mut self) -> bool {
        let _ = Command::new("kill").args(["-TERM", &self.child.id().to_string()]).status();
        self.wait_for(std::time::Duration::from_secs(10)).is_some_and(|s| s.success())
    }

    /// Waits up to `limit` for the process to exit.
    pub fn wait_for(&mut self, limit: std::time::Duration) -> Option<std::process::ExitStatus> {
        let t0 = std::time::Instant::now();
        while t0.elapsed() < limit {
            if let Ok(Some(s)) = self.child.try_wait() {
                return Some(s);
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        None
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            self.kill();
        }
    }
}

/// A TCP port on 127.0.0.1 that was free a moment ago.
pub fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    l.local_addr().expect("addr").port()
}

/// The `zenohd` router: `$FARE_ZENOHD`, else `~/.cache/fare-tools/bin/zenohd` (where
/// `scripts/test.sh` installs it), else `zenohd` on the PATH.
pub fn zenohd_path() -> PathBuf {
    if let Some(p) = std::env::var_os("FARE_ZENOHD") {
        return PathBuf::from(p);
    }
    let cached =
        std::env::var_os("HOME").map(|h| Path::new(&h).join(".cache/fare-tools/bin/zenohd"));
    match cached {
        Some(p) if p.exists() => p,
        _ => PathBuf::from("zenohd"),
    }
}

/// Starts a loopback-only zenohd on `port`.
pub fn start_zenohd(port: u16, log_dir: &Path, name: &str) -> Proc {
    let listen = format!("tcp/127.0.0.1:{port}");
    let p = Proc::start(name, &zenohd_path(), &["--no-multicast-scouting", "-l", &listen], log_dir);
    wait_for_port(port, "zenohd");
    p
}

/// Starts zenohd with the config file `config`, which listens on `port` of 127.0.0.1 (over
/// tcp/ or tls/: the wait is for the TCP socket).
pub fn start_zenohd_config(config: &Path, port: u16, log_dir: &Path, name: &str) -> Proc {
    let p = Proc::start(name, &zenohd_path(), &["-c", &config.to_string_lossy()], log_dir);
    wait_for_port(port, "zenohd");
    p
}

/// Waits until something accepts TCP connections on `port` of 127.0.0.1.
fn wait_for_port(port: u16, what: &str) {
    let t0 = std::time::Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            t0.elapsed().as_secs() < 20,
            "{what} did not start on {port} (is it installed? run ./scripts/test.sh)"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// Writes a client-mode zenoh config connecting to `port` on loopback; returns its path.
pub fn client_config(dir: &Path, port: u16) -> PathBuf {
    let path = dir.join(format!("client-{port}.json5"));
    let text = format!(
        r#"{{ mode: "client", connect: {{ endpoints: ["tcp/127.0.0.1:{port}"] }}, scouting: {{ multicast: {{ enabled: false }} }}, transport: {{ link: {{ tx: {{ lease: 1000, keep_alive: 4 }} }} }} }}"#
    );
    std::fs::write(&path, text).expect("write zenoh config");
    path
}

/// Starts `robot-agent explore --reasoner remote` as robot `id` on the generated `world`,
/// paced at `hz` decisions per second, through the zenoh client config `cfg`; `extra` adds
/// arguments (e.g. `--size small --seed 2`). Its results go to `dir/<id>/`.
pub fn remote_explorer(
    dir: &Path,
    cfg: &Path,
    id: &str,
    world: &str,
    hz: &str,
    extra: &[&str],
) -> Proc {
    let out = dir.join(id);
    let mut args = vec![
        "explore",
        "--quiet",
        "--world",
        world,
        "--reasoner",
        "remote",
        "--zenoh-config",
        cfg.to_str().expect("a UTF-8 path"),
        "--robot-id",
        id,
        "--decision-hz",
        hz,
        "--out",
        out.to_str().expect("a UTF-8 path"),
    ];
    args.extend_from_slice(extra);
    Proc::start(id, &binary("robot-agent"), &args, dir)
}

/// Starts `reasoner-service` through the zenoh config `cfg` (logs in `dir/<name>.*`) and waits
/// until it serves.
pub fn start_reasoner(dir: &Path, cfg: &Path, name: &str) -> Proc {
    start_reasoner_with(dir, name, &["--zenoh-config", cfg.to_str().expect("a UTF-8 path")], &[])
}

/// Starts `reasoner-service` with `args` and `env` (logs in `dir/<name>.*`) and waits until it
/// serves.
pub fn start_reasoner_with(dir: &Path, name: &str, args: &[&str], env: &[(&str, &str)]) -> Proc {
    let p = Proc::start_with_env(name, &binary("reasoner-service"), args, env, dir);
    p.wait_for_log(dir, "reasoner serving", std::time::Duration::from_secs(20));
    p
}

/// One field of `reasoner-service`'s stop summary in `dir/<name>.out` ("N graphs, N paths,
/// N rejected, N robots, N dropped, …"), by the words it ends in (`"graphs"`, `"robot errors"`).
pub fn reasoner_summary(dir: &Path, name: &str, field: &str) -> u64 {
    let out = std::fs::read_to_string(dir.join(format!("{name}.out"))).unwrap_or_default();
    out.lines()
        .find_map(|l| l.strip_prefix("reasoner-service: "))
        .and_then(|l| l.split(", ").find(|s| s.ends_with(field)))
        .and_then(|s| s.split(' ').next()?.parse().ok())
        .unwrap_or_else(|| panic!("no {field:?} in {name}.out:\n{out}"))
}

/// The base URL (`http://ADDR`) of the `/metrics` and `/healthz` endpoint `reasoner-service
/// --metrics-listen` logged in `dir/<name>.err`.
pub fn metrics_url(dir: &Path, name: &str) -> String {
    let log = std::fs::read_to_string(dir.join(format!("{name}.err"))).unwrap_or_default();
    log.split("metrics and health on ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .unwrap_or_else(|| panic!("no metrics address in {name}.err:\n{log}"))
        .to_string()
}

/// `GET url` (plain `http://host:port/path`) over a fresh connection: the status code and
/// the body.
pub fn http_get(url: &str) -> (u16, String) {
    use std::io::{Read, Write};
    let rest = url.strip_prefix("http://").expect("an http:// URL");
    let (host, path) =
        rest.split_once('/').map_or((rest, "/".to_string()), |(h, p)| (h, format!("/{p}")));
    let mut s =
        std::net::TcpStream::connect(host).unwrap_or_else(|e| panic!("connect {host}: {e}"));
    s.set_read_timeout(Some(std::time::Duration::from_secs(10))).expect("timeout");
    write!(s, "GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n").expect("send");
    let mut raw = String::new();
    s.read_to_string(&mut raw).expect("read the response");
    let (head, body) = raw.split_once("\r\n\r\n").expect("an HTTP response");
    let status = head.split(' ').nth(1).and_then(|c| c.parse().ok()).expect("a status code");
    (status, body.to_string())
}

/// The decisions at which `metrics.json`'s `guidance_events` of kind `kind` happened
/// (`switch_to_fallback`, `switch_to_guided`, `reasoner_lost`, …), in order.
pub fn guidance_events(metrics: &serde_json::Value, kind: &str) -> Vec<u64> {
    metrics["guidance_events"]
        .as_array()
        .expect("guidance_events in metrics.json")
        .iter()
        .filter(|e| e["event"] == kind)
        .map(|e| e["decision"].as_u64().expect("an event's decision"))
        .collect()
}
