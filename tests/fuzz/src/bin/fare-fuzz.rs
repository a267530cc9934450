//! The AFL++ target: `fare-fuzz TARGET` runs one target of [`fare_fuzz::TARGETS`] on the
//! inputs AFL++ feeds it (persistent mode; a panic aborts, which AFL++ records as a crash);
//! `fare-fuzz --list` names the targets. Built by `cargo afl build --features afl`
//! (scripts/fuzz.sh); run under a plain build it reads one input from stdin.

fn main() {
    let name = std::env::args().nth(1).unwrap_or_default();
    let Some(t) = fare_fuzz::target(&name) else {
        let list: String =
            fare_fuzz::TARGETS.iter().map(|t| format!("  {:<26} {}\n", t.name, t.about)).collect();
        if name == "--list" {
            print!("{list}");
            return;
        }
        eprint!("fare-fuzz: unknown target {name:?}; the targets are:\n{list}");
        std::process::exit(2);
    };
    fare_fuzz::prepare();
    let run = t.run;
    afl::fuzz(true, |data| run(data));
}
