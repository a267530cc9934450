//! The Zenoh session config of every process (robot agent, reasoner service, simulated robot):
//! a JSON5 (or YAML) file read as every file a user names is, capped at
//! [`MAX_ZENOH_CONFIG_BYTES`], or — without one — a peer that listens nowhere and does not
//! scout, with a command line's `--mode`, `--connect` and `--listen` on top. Cargo feature
//! `zenoh`.

use crate::input::{InputError, MIB, read_text};
use std::path::Path;

/// Largest Zenoh session config file, bytes.
pub const MAX_ZENOH_CONFIG_BYTES: u64 = MIB;

/// What a command line sets on top of the file (empty: nothing).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SessionOverrides {
    /// `--mode`: `peer`, `client` or `router`.
    pub mode: Option<String>,
    /// `--connect` endpoints.
    pub connect: Vec<String>,
    /// `--listen` endpoints.
    pub listen: Vec<String>,
}

/// Why a Zenoh config could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SessionConfigError {
    /// The file could not be read (missing, not a regular file, too large, not UTF-8).
    #[error("zenoh config")]
    Input(#[source] InputError),
    /// Zenoh refused the file, or a setting.
    #[error("zenoh config {what}")]
    Zenoh {
        /// The file, or the key or flag being set.
        what: String,
        /// Zenoh's reason.
        #[source]
        source: zenoh::Error,
    },
    /// An endpoint this build cannot use.
    #[error("{flag} {endpoint:?} {problem}")]
    Endpoint {
        /// `--connect` or `--listen`.
        flag: &'static str,
        /// The endpoint given.
        endpoint: String,
        /// What is wrong with it.
        problem: String,
    },
}

/// A Zenoh config: the file if given (else a peer that listens nowhere, multicast scouting
/// off: everything in one process, or a process told where to connect by `over`), then
/// `over` on top.
///
/// # Errors
/// [`SessionConfigError`] naming the file, the key or the flag.
pub fn zenoh_config(
    file: Option<&Path>,
    over: &SessionOverrides,
) -> Result<zenoh::Config, SessionConfigError> {
    let fail = |what: String| move |source| SessionConfigError::Zenoh { what, source };
    let mut c = match file {
        Some(p) => {
            let text = read_text(p, MAX_ZENOH_CONFIG_BYTES).map_err(SessionConfigError::Input)?;
            let yaml = p.extension().is_some_and(|e| e == "yaml" || e == "yml");
            // Zenoh reads YAML only from a path; the check above has vetted that path.
            let parsed =
                if yaml { zenoh::Config::from_file(p) } else { zenoh::Config::from_json5(&text) };
            parsed.map_err(fail(p.display().to_string()))?
        }
        None => {
            let mut c = zenoh::Config::default();
            for (k, v) in [
                ("mode", r#""peer""#),
                ("scouting/multicast/enabled", "false"),
                ("listen/endpoints", "[]"),
            ] {
                c.insert_json5(k, v).map_err(fail(k.to_string()))?;
            }
            c
        }
    };
    for (flag, list) in [("--connect", &over.connect), ("--listen", &over.listen)] {
        for e in list {
            check_endpoint(e).map_err(|problem| SessionConfigError::Endpoint {
                flag,
                endpoint: e.clone(),
                problem,
            })?;
        }
    }
    let json_list = |v: &[String]| {
        let quoted: Vec<String> = v.iter().map(|e| format!("{e:?}")).collect();
        format!("[{}]", quoted.join(","))
    };
    if let Some(m) = &over.mode {
        c.insert_json5("mode", &format!("{m:?}")).map_err(fail(format!("--mode {m}")))?;
    }
    if !over.connect.is_empty() {
        c.insert_json5("connect/endpoints", &json_list(&over.connect))
            .map_err(fail("--connect".into()))?;
    }
    if !over.listen.is_empty() {
        c.insert_json5("listen/endpoints", &json_list(&over.listen))
            .map_err(fail("--listen".into()))?;
    }
    Ok(c)
}

/// An endpoint this build can use: `tcp/<host>:<port>` or `tls/<host>:<port>` (zenoh's
/// syntax, with optional `#`/`?` parts), else why not.
fn check_endpoint(e: &str) -> Result<(), String> {
    let parsed: zenoh::config::EndPoint =
        e.parse().map_err(|err| format!("is not a Zenoh endpoint: {err}"))?;
    let proto = parsed.protocol();
    let proto = proto.as_str();
    if !matches!(proto, "tcp" | "tls") {
        return Err(format!("uses {proto}/, this build speaks tcp/ and tls/ only"));
    }
    let address = parsed.address();
    let port = address.as_str().rsplit_once(':').map(|(host, port)| (host, port.parse::<u16>()));
    match port {
        Some((host, Ok(_))) if !host.is_empty() => Ok(()),
        _ => Err("must be <protocol>/<host>:<port>, e.g. tcp/127.0.0.1:7447".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(e: &dyn std::error::Error) -> String {
        let mut s = e.to_string();
        let mut cur = e.source();
        while let Some(c) = cur {
            s += &format!(": {c}");
            cur = c.source();
        }
        s
    }

    #[test]
    fn every_shipped_zenoh_config_parses() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/zenoh");
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "json5") {
                zenoh_config(Some(&p), &SessionOverrides::default())
                    .unwrap_or_else(|e| panic!("{}: {}", p.display(), chain(&e)));
                n += 1;
            }
        }
        assert!(n >= 6, "only {n} configs found");
        let none = SessionOverrides::default();
        assert!(zenoh_config(Some(Path::new("/nonexistent.json5")), &none).is_err());
        // A device is refused before it is opened, not read forever.
        let e = zenoh_config(Some(Path::new("/dev/zero")), &none).unwrap_err();
        assert!(chain(&e).contains("/dev/zero: not a regular file"), "{}", chain(&e));
    }

    #[test]
    fn unusable_endpoints_are_refused_naming_the_flag() {
        let connect = |e: &str| SessionOverrides { connect: vec![e.into()], ..Default::default() };
        for (e, want) in [
            ("127.0.0.1:7447", "is not a Zenoh endpoint"),
            ("udp/127.0.0.1:7447", "uses udp/"),
            ("tcp/127.0.0.1", "must be <protocol>/<host>:<port>"),
            ("tcp/127.0.0.1:99999", "must be <protocol>/<host>:<port>"),
            ("tcp/:7447", "must be <protocol>/<host>:<port>"),
        ] {
            let c = chain(&zenoh_config(None, &connect(e)).unwrap_err());
            assert!(c.contains(want) && c.contains("--connect") && c.contains(e), "{e}: {c}");
        }
        let listen = SessionOverrides { listen: vec!["tls/x".into()], ..Default::default() };
        assert!(chain(&zenoh_config(None, &listen).unwrap_err()).contains("--listen"));
        for ok in ["tcp/127.0.0.1:7447", "tcp/[::1]:7447", "tls/router.local:7447"] {
            let c = zenoh_config(None, &connect(ok)).unwrap();
            assert!(c.get_json("connect/endpoints").unwrap().contains(ok));
        }
        let peer = SessionOverrides { mode: Some("client".into()), ..Default::default() };
        assert_eq!(zenoh_config(None, &peer).unwrap().get_json("mode").unwrap(), "\"client\"");
    }
}
