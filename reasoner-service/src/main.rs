//! `reasoner-service`: not available in this release (it arrives with the Zenoh link).

use std::process::ExitCode;

fn main() -> ExitCode {
    eprintln!(
        "reasoner-service (protocol v{}): the service is not implemented in this release; \
         run `robot-agent explore` for local exploration",
        fare_reasoner::protocol_version()
    );
    ExitCode::from(2)
}
