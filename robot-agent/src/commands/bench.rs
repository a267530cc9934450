//! `robot-agent bench`: every planner on the same worlds and start poses, several seeds,
//! in parallel across cores; writes `results.csv` (one row per episode, failures included)
//! and `table.md` (mean ± std of distance and time per world and planner, success rate,
//! decision time and its per-stage split, and — when `oracle` is among the planners — each
//! planner's distance as a multiple of the oracle's on the same episodes, "× oracle"), `coverage_<world>.png` (explored fraction against
//! distance, mean and min–max band per planner) and one trajectory picture per world and
//! planner (first seed, or first map).
//!
//! With `--maps FOLDER` every map file is one episode per planner and the table has one row
//! per planner over all maps. On DungeonMaps PNGs the default [`Protocol`] is ARiADNE's test
//! rules, and distances are also given in pixels (1 px = 0.1 m, the map loader's scale), so
//! the figures sit beside ARiADNE's.

use super::create_out_dir;
use crate::cli::{BenchArgs, ProtocolChoice};
use crate::error::{Error, Result};
use crate::maps::map_files;
use crate::planners::LabPlanner;
use crate::report::chart::{Series, coverage_chart};
use crate::report::{RunSummary, draw_trajectory};
use fare_agent::config::AgentConfig;
use fare_agent::episode::DoneReason;
use fare_agent::scenario::{Scenario, ScenarioSpec, WorldSource};
use fare_sim::mapfile::dungeon::DungeonOptions;
use fare_sim::{Footprint, Point2, World};
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write as _;
use std::path::Path;

/// ARiADNE's sensor range, DungeonMaps pixels (`env.py`: `sensor_range = 80`).
pub const ARIADNE_SENSOR_PX: f64 = 80.0;
/// ARiADNE's beams per scan (720 rays at 0.5°).
pub const ARIADNE_BEAMS: u32 = 720;
/// ARiADNE's decision cap per test episode (`for i in range(128)`).
pub const ARIADNE_MAX_DECISIONS: u32 = 128;
/// ARiADNE's test done rule: at most this many free pixels still unknown.
pub const ARIADNE_DONE_UNKNOWN_PX: f64 = 250.0;
/// Viewpoint spacing under the ARiADNE protocol, pixels: the maps' 16 px room module, near
/// ARiADNE's 22 × 16.5 px lattice, so that one decision (an edge of the 5 × 5 lattice
/// neighbourhood, up to 45 px) reaches about as far as a move to one of ARiADNE's k = 20
/// nearest nodes; at the TOML's 8 px most maps cannot be finished in 128 decisions.
pub const ARIADNE_NODE_SPACING_PX: f64 = 16.0;

/// The rules an episode runs under.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Protocol {
    /// The planner TOML as it is: its sensor, decision cap and `complete_coverage`.
    Native,
    /// ARiADNE's test rules on DungeonMaps, in pixels at the loader's scale (1 px = 0.1 m):
    /// an 80 px (8 m) sensor with 720 beams, a 128-decision cap, and done when at most
    /// 250 free pixels of the reachable area are unknown (or no viewpoint has utility left,
    /// ARiADNE's other done rule); viewpoints every 16 px
    /// ([`ARIADNE_NODE_SPACING_PX`]).
    Ariadne,
}

impl Protocol {
    /// Resolves `--protocol` for the episodes' worlds: `auto` is `ariadne` when they are all
    /// DungeonMaps PNGs, `native` when none is.
    ///
    /// # Errors
    /// [`Error::AriadneNeedsDungeonMaps`] for `ariadne` on other worlds;
    /// [`Error::MixedMapFormats`] for `auto` on a `--maps` folder (`maps`) that mixes PNGs
    /// and YAMLs.
    pub fn resolve(
        choice: ProtocolChoice,
        worlds: &[WorldSource],
        maps: Option<&Path>,
    ) -> Result<Protocol> {
        let all_png = !worlds.is_empty() && worlds.iter().all(WorldSource::is_dungeon_png);
        let any_png = worlds.iter().any(WorldSource::is_dungeon_png);
        match choice {
            ProtocolChoice::Native => Ok(Protocol::Native),
            ProtocolChoice::Auto if all_png => Ok(Protocol::Ariadne),
            ProtocolChoice::Auto if any_png && maps.is_some() => {
                Err(Error::MixedMapFormats { path: maps.unwrap_or(Path::new(".")).into() })
            }
            ProtocolChoice::Auto => Ok(Protocol::Native),
            ProtocolChoice::Ariadne if all_png => Ok(Protocol::Ariadne),
            ProtocolChoice::Ariadne => Err(Error::AriadneNeedsDungeonMaps),
        }
    }

    /// Sets the protocol's rules on `cfg` for an episode on `world`.
    pub fn apply(self, cfg: &mut AgentConfig, world: &World) {
        if self == Protocol::Native {
            return;
        }
        let px = DungeonOptions::default().pixel_m;
        cfg.sim.body.lidar.range_m = ARIADNE_SENSOR_PX * px;
        cfg.sim.body.lidar.angle_step_deg = 360.0 / ARIADNE_BEAMS as f64;
        cfg.utility_range_m = cfg.utility_range_m.min(cfg.sim.body.lidar.range_m);
        cfg.max_steps = ARIADNE_MAX_DECISIONS;
        cfg.node_resolution_m = ARIADNE_NODE_SPACING_PX * px;
        // Coverage is of the observable area (what the simulator measures against).
        let (_, observable) = fare_sim::simulator::target_area(world, &cfg.sim);
        let observable_m2 =
            observable.iter().filter(|o| **o).count() as f64 * world.grid.spec.cell_area_m2();
        let done_m2 = ARIADNE_DONE_UNKNOWN_PX * px * px;
        cfg.complete_coverage = (1.0 - done_m2 / observable_m2.max(done_m2)).max(f64::EPSILON);
    }

    /// Whether an episode that ended for `done` counts as a success.
    pub fn succeeded(self, done: DoneReason) -> bool {
        match self {
            Protocol::Native => done == DoneReason::Complete,
            Protocol::Ariadne => done != DoneReason::StepCap,
        }
    }

    /// The name written to the table.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Native => "native",
            Protocol::Ariadne => "ariadne",
        }
    }
}

/// One episode to run.
#[derive(Debug, Clone)]
struct Job {
    world: WorldSource,
    /// The table row group: the world's name, or the maps folder's.
    group: String,
    /// The seed of a generated world; the start's number with `--starts`; 0 otherwise.
    seed: u64,
    /// A start drawn by `--starts`, overriding the map's own.
    start: Option<Point2>,
    planner: LabPlanner,
}

/// An exploration curve: (distance m, explored fraction) samples.
type Curve = Vec<(f64, f64)>;

/// What one episode gave: its summary and exploration curve, or the error that stopped it.
type Outcome = std::result::Result<(RunSummary, Curve), String>;

/// Refuses arguments that would make a table that lies: no runs, a planner or world listed
/// twice (two rows for one thing), seeds past `u64::MAX`, no threads, a `--model` no listed
/// planner reads.
fn check_args(args: &BenchArgs, planners: &[LabPlanner]) -> Result<()> {
    let bad = |flag, problem: String| Err(Error::Argument { flag, problem });
    if args.runs == 0 {
        return bad("--runs", "must be at least 1".into());
    }
    if args.jobs == Some(0) {
        return bad("--jobs", "must be at least 1".into());
    }
    if args.maps.is_none() && args.seed_base.checked_add(u64::from(args.runs) - 1).is_none() {
        return bad(
            "--seed-base",
            format!(
                "{} + {} runs goes past the largest seed, {}",
                args.seed_base,
                args.runs,
                u64::MAX
            ),
        );
    }
    if let Some(p) = first_repeat(planners) {
        return bad("--planners", format!("lists {p} twice"));
    }
    let names: Vec<&str> = args.worlds.iter().map(|w| w.trim()).collect();
    if let (None, Some(w)) = (&args.maps, first_repeat(&names)) {
        return bad("--worlds", format!("lists {w} twice"));
    }
    if args.model.is_some() && !planners.iter().any(|p| p.uses_model()) {
        return bad(
            "--model",
            "applies to the rl and fare planners, and none of them is listed".into(),
        );
    }
    Ok(())
}

/// The first item that `items` holds more than once.
fn first_repeat<T: PartialEq>(items: &[T]) -> Option<&T> {
    items.iter().enumerate().find_map(|(i, x)| items[..i].contains(x).then_some(x))
}

/// Runs the benchmark; returns the per-episode summaries in job order.
pub fn run(args: &BenchArgs) -> Result<Vec<RunSummary>> {
    let planners: Vec<LabPlanner> = args.planners.clone().unwrap_or_else(LabPlanner::default_set);
    check_args(args, &planners)?;
    let (worlds, jobs) = plan(args, &planners)?;
    let protocol = Protocol::resolve(args.protocol, &worlds, args.maps.as_deref())?;
    // Check every world once up front, so a bad name fails before hours of work.
    for w in &worlds {
        ScenarioSpec {
            max_steps: Some(1),
            config: args.config.clone(),
            ..ScenarioSpec::new(w.clone())
        }
        .build()?;
    }
    create_out_dir(&args.out)?;
    let results = run_jobs(args, protocol, &jobs, &worlds[0]);
    let (csv, summaries, curves) = results_csv(&jobs, results);
    write(&args.out.join("results.csv"), &csv)?;
    if args.starts.is_some() {
        write(&args.out.join("starts.csv"), &starts_csv(&jobs))?;
    }
    let mut text = table(&jobs, &summaries, &planners, protocol, args);
    if planners.contains(&LabPlanner::Oracle) {
        text += &gap_table(&jobs, &curves, &planners);
    }
    write(&args.out.join("table.md"), &text)?;
    charts(&jobs, &curves, &planners, &args.out)?;
    Ok(summaries.into_iter().map(|(_, s)| s).collect())
}

/// The worlds (generated kinds on the first seed, or the maps) and every episode: each world
/// × seed (or start) × planner, in that order.
fn plan(args: &BenchArgs, planners: &[LabPlanner]) -> Result<(Vec<WorldSource>, Vec<Job>)> {
    let seeds: Vec<u64> = if args.maps.is_some() {
        vec![0]
    } else {
        // `check_args` has made sure the last seed fits.
        (0..u64::from(args.runs)).map(|k| args.seed_base + k).collect()
    };
    let worlds: Vec<WorldSource> = match &args.maps {
        Some(dir) => map_files(dir)?.into_iter().map(WorldSource::MapFile).collect(),
        None => args
            .worlds
            .iter()
            .map(|w| WorldSource::parse(w.trim(), args.size, seeds[0]))
            .collect::<fare_agent::Result<_>>()?,
    };
    let group_of = |w: &WorldSource| match &args.maps {
        Some(dir) => format!(
            "{} ({} maps)",
            dir.file_name().and_then(|s| s.to_str()).unwrap_or("maps"),
            worlds.len()
        ),
        None => w.to_string(),
    };
    let mut jobs = Vec::new();
    for w in &worlds {
        let starts: Vec<(u64, Option<Point2>)> = match args.starts {
            Some(n) => random_starts(args, w, n)?
                .into_iter()
                .enumerate()
                .map(|(k, p)| (k as u64, Some(p)))
                .collect(),
            None => seeds.iter().map(|&s| (s, None)).collect(),
        };
        for &(seed, start) in &starts {
            let world = match w {
                WorldSource::Generated { kind, size, .. } => {
                    WorldSource::Generated { kind: *kind, size: *size, seed }
                }
                map => map.clone(),
            };
            for &planner in planners {
                jobs.push(Job { world: world.clone(), group: group_of(w), seed, start, planner });
            }
        }
    }
    Ok((worlds, jobs))
}

/// `n` starts on the map `world` ([`fare_sim::World::random_starts`] with the configured
/// body), drawn from `--seed-base`.
fn random_starts(args: &BenchArgs, world: &WorldSource, n: u32) -> Result<Vec<Point2>> {
    let spec = ScenarioSpec { config: args.config.clone(), ..ScenarioSpec::new(world.clone()) };
    let Scenario { world, config } = spec.build()?;
    let footprint = Footprint::new(config.sim.body.radius_m, world.grid.spec.resolution_m);
    Ok(world.random_starts(&footprint, n as usize, args.seed_base))
}

/// `starts.csv`: the start of every `--starts` episode, once per map and number.
fn starts_csv(jobs: &[Job]) -> String {
    let mut csv = String::from("world,seed,x_m,y_m\n");
    let mut seen = Vec::new();
    for j in jobs {
        if let Some(p) = j.start.filter(|_| !seen.contains(&(&j.world, j.seed))) {
            seen.push((&j.world, j.seed));
            let _ = writeln!(csv, "{},{},{:.3},{:.3}", j.world, j.seed, p.x, p.y);
        }
    }
    csv
}

/// Runs `jobs` on `--jobs` threads (one per core by default), with a progress bar; a result
/// per job, in job order.
fn run_jobs(
    args: &BenchArgs,
    protocol: Protocol,
    jobs: &[Job],
    first_world: &WorldSource,
) -> Vec<Outcome> {
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(jobs.len() as u64) };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} episodes  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let threads = args.jobs.unwrap_or_else(crate::parallel::cores);
    let results = crate::parallel::map_in_order(jobs, threads, |job| {
        let r =
            episode(args, protocol, job, first_world).map_err(|e| fare_agent_cli::error_line(&e));
        bar.inc(1);
        bar.set_message(format!("{} {} seed {}", job.world, job.planner, job.seed));
        r
    });
    bar.finish_and_clear();
    results
}

/// `results.csv` (one row per job, failures and errors kept), the summaries of the episodes
/// that ran, and a curve per job (`None` where it failed).
fn results_csv(
    jobs: &[Job],
    results: Vec<Outcome>,
) -> (String, Vec<(Job, RunSummary)>, Vec<Option<Curve>>) {
    let mut summaries = Vec::new();
    let mut curves = Vec::new();
    let mut csv = String::from(
        "world,seed,planner,distance_m,distance_px,retraced_m,retraced_share,time_s,steps,coverage,done_reason,decision_ms_mean,decision_ms_p95,fallback_share,error\n",
    );
    for (job, r) in jobs.iter().zip(results) {
        match r {
            Ok((s, curve)) => {
                curves.push(Some(curve));
                let decisions = (s.guidance.guided_steps + s.guidance.fallback_steps).max(1) as f64;
                let px = distance_px(&job.world, s.distance_m)
                    .map_or(String::new(), |d| format!("{d:.1}"));
                let _ = writeln!(
                    csv,
                    "{},{},{},{:.3},{},{:.3},{:.4},{:.3},{},{:.6},{},{:.4},{:.4},{:.4},",
                    job.world,
                    job.seed,
                    s.planner,
                    s.distance_m,
                    px,
                    s.retraced_m,
                    s.retraced_share,
                    s.time_s,
                    s.steps,
                    s.coverage,
                    s.done_reason.name(),
                    s.decision_ms_mean,
                    s.decision_ms_p95,
                    s.guidance.fallback_steps as f64 / decisions
                );
                summaries.push((job.clone(), s));
            }
            Err(e) => {
                curves.push(None);
                let _ = writeln!(
                    csv,
                    "{},{},{},,,,,,,,error,,,,\"{}\"",
                    job.world,
                    job.seed,
                    job.planner,
                    e.replace('"', "'")
                );
            }
        }
    }
    (csv, summaries, curves)
}

/// The distance in DungeonMaps pixels, for episodes on a PNG map.
fn distance_px(world: &WorldSource, distance_m: f64) -> Option<f64> {
    world.is_dungeon_png().then(|| distance_m / DungeonOptions::default().pixel_m)
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::write(path, e))
}

/// One episode: its summary and exploration curve; the first seed (or the first map) also
/// leaves its picture.
fn episode(
    args: &BenchArgs,
    protocol: Protocol,
    job: &Job,
    first_world: &WorldSource,
) -> Result<(RunSummary, Curve)> {
    let spec = ScenarioSpec {
        config: args.config.clone(),
        start: job.start,
        ..ScenarioSpec::new(job.world.clone())
    };
    let Scenario { world, config: mut cfg } = spec.build()?;
    protocol.apply(&mut cfg, &world);
    let mut ep = job.planner.episode(world, &cfg, args.model.as_deref())?;
    let done = ep.run_planned(job.planner.uses_strategy(), |_| {})?;
    let summary = RunSummary::from_episode(&ep, job.seed, done, cfg.node_resolution_m);
    let first = match first_world {
        WorldSource::MapFile(_) => job.world == *first_world && job.seed == 0,
        WorldSource::Generated { .. } => job.seed == args.seed_base,
    };
    if first {
        draw_trajectory(
            &ep,
            &args.out.join(format!("trajectory_{}_{}.png", summary.world, job.planner)),
        )?;
    }
    let curve = ep.sim.metrics().curve.iter().map(|s| (s.distance_m, s.coverage)).collect();
    Ok((summary, curve))
}

/// The coverage levels of the where-the-gap-lives table.
pub const GAP_LEVELS: [f64; 5] = [0.50, 0.75, 0.90, 0.95, 0.99];

/// The distance at which `curve` first reaches `level` of coverage, metres.
fn distance_to(curve: &Curve, level: f64) -> Option<f64> {
    curve.iter().find(|(_, c)| *c >= level - 1e-9).map(|(d, _)| *d)
}

/// Where the gap lives: for each coverage level of [`GAP_LEVELS`], the distance a planner
/// needed to reach it ÷ the oracle's on the same episodes (summed over the episodes where
/// both reached it); the oracle's row gives its own mean distance in metres.
fn gap_table(jobs: &[Job], curves: &[Option<Curve>], planners: &[LabPlanner]) -> String {
    let mut t = String::from(
        "\n## Where the gap lives\n\nDistance to reach each share of the observable area, ÷ the oracle's on the same episode (sums over the episodes where both reached it; the oracle's row: its mean distance, m).\n\n| world | planner |",
    );
    for l in GAP_LEVELS {
        let _ = write!(t, " {:.0} % |", l * 100.0);
    }
    t += "\n|---|---|";
    t += &"---|".repeat(GAP_LEVELS.len());
    t += "\n";
    let mut groups: Vec<&str> = jobs.iter().map(|j| j.group.as_str()).collect();
    groups.dedup();
    let curve_of = |world: &WorldSource, seed: u64, p: LabPlanner| {
        jobs.iter()
            .zip(curves)
            .find(|(j, _)| j.world == *world && j.seed == seed && j.planner == p)
            .and_then(|(_, c)| c.as_ref())
    };
    for g in groups {
        let episodes: Vec<&Job> =
            jobs.iter().filter(|j| j.group == g && j.planner == LabPlanner::Oracle).collect();
        for &p in planners {
            let _ = write!(t, "| {g} | {p} |");
            // The planner's and the oracle's curve of each episode where both ran.
            let pairs: Vec<(&Curve, &Curve)> = episodes
                .iter()
                .filter_map(|o| {
                    Some((
                        curve_of(&o.world, o.seed, p)?,
                        curve_of(&o.world, o.seed, LabPlanner::Oracle)?,
                    ))
                })
                .collect();
            for level in GAP_LEVELS {
                let (mut mine, mut theirs, mut n) = (0.0, 0.0, 0);
                for (c, o) in &pairs {
                    if let (Some(a), Some(b)) = (distance_to(c, level), distance_to(o, level)) {
                        (mine, theirs, n) = (mine + a, theirs + b, n + 1);
                    }
                }
                let cell = match (n, p) {
                    (0, _) => " — |".to_string(),
                    (_, LabPlanner::Oracle) => format!(" {:.0} m |", theirs / n as f64),
                    _ if theirs > 0.0 => format!(" {:.2} |", mine / theirs),
                    _ => " — |".to_string(),
                };
                t += &cell;
            }
            t += "\n";
        }
    }
    t
}

/// Chart colours, told apart at a glance (after the Okabe–Ito and Tableau palettes).
const PALETTE: [[u8; 3]; 11] = [
    [31, 100, 200],
    [230, 120, 20],
    [30, 150, 60],
    [200, 40, 40],
    [140, 70, 190],
    [120, 80, 40],
    [220, 80, 170],
    [90, 90, 90],
    [0, 160, 160],
    [160, 150, 0],
    [0, 0, 0],
];

/// Line colour of a planner: its position in [`LabPlanner::ALL`] picks a palette entry, so
/// a planner keeps its colour whichever planners a run compares.
fn planner_color(p: LabPlanner) -> [u8; 3] {
    let i = LabPlanner::ALL.iter().position(|&k| k == p).unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}

/// `coverage_<world>.png`: explored fraction against distance, one band per planner.
fn charts(
    jobs: &[Job],
    curves: &[Option<Curve>],
    planners: &[LabPlanner],
    out: &Path,
) -> Result<()> {
    let mut groups: Vec<&str> = jobs.iter().map(|j| j.group.as_str()).collect();
    groups.dedup();
    for g in groups {
        let series: Vec<Series> = planners
            .iter()
            .map(|&p| Series {
                name: p.name().to_string(),
                color: planner_color(p),
                runs: jobs
                    .iter()
                    .zip(curves)
                    .filter(|(j, _)| j.group == g && j.planner == p)
                    .filter_map(|(_, c)| c.clone())
                    .collect(),
            })
            .collect();
        let name = g.split(' ').next().unwrap_or(g);
        coverage_chart(
            &format!("{g}: explored fraction vs distance"),
            &series,
            &out.join(format!("coverage_{name}.png")),
        )?;
    }
    Ok(())
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    } else {
        0.0
    };
    (m, var.sqrt())
}

/// The paper-style table: one row per world (or maps folder) and planner, in the order
/// given; distance and time over successful runs, success over all runs; "× oracle" (only
/// when the oracle ran) from [`oracle_ratio`].
fn table(
    jobs: &[Job],
    runs: &[(Job, RunSummary)],
    planners: &[LabPlanner],
    protocol: Protocol,
    args: &BenchArgs,
) -> String {
    let pixels = jobs.iter().any(|j| j.world.is_dungeon_png());
    let mut groups: Vec<&str> = jobs.iter().map(|j| j.group.as_str()).collect();
    groups.dedup();
    let mut t = String::new();
    let _ = writeln!(t, "# Exploration benchmark\n");
    let planner_list: Vec<&str> = planners.iter().map(|p| p.name()).collect();
    let what = match &args.maps {
        Some(dir) => match args.starts {
            Some(n) => {
                format!("--maps {} --starts {n} --seed-base {}", dir.display(), args.seed_base)
            }
            None => format!("--maps {}", dir.display()),
        },
        None => format!(
            "--worlds {} --runs {} --seed-base {} --size {}",
            args.worlds.join(","),
            args.runs,
            args.seed_base,
            args.size
        ),
    };
    let _ = writeln!(
        t,
        "`robot-agent bench {what} --planners {} --protocol {}`\n",
        planner_list.join(","),
        protocol.name()
    );
    let success = match protocol {
        Protocol::Native => "runs that ended `complete` (≥ the TOML's coverage)",
        Protocol::Ariadne => {
            "runs that ended within 128 decisions with ≤ 250 unknown free px or no utility left (ARiADNE's done rules); 1 px = 0.1 m, sensor 80 px"
        }
    };
    let _ = writeln!(
        t,
        "Distance and time: mean ± std over successful runs: {success}. Retraced: mean distance travelled along edges the robot had already travelled (either way), and its mean share of the distance. Success: successful runs / runs (failures and errors count against it). Decision time per stage, mean ms: graph = viewpoint graph + utility + shortest paths; policy = the planner's choice.\n"
    );
    let oracle = planners.contains(&LabPlanner::Oracle);
    if oracle {
        let _ = writeln!(
            t,
            "× oracle: the planner's mean distance ÷ the oracle's on the same episodes (the worlds and seeds, or maps, where both succeeded; — where there are none). The oracle is no explorer: it is given the whole map in advance and drives a set cover of the observable area toured by path length, the limit the other rows are measured against.\n"
        );
    }
    let px_head = if pixels { " distance (px) |" } else { "" };
    let oracle_head = if oracle { " × oracle |" } else { "" };
    let _ = writeln!(
        t,
        "| world | planner | distance (m) |{px_head}{oracle_head} retraced (m, share) | time (s) | success | steps | decision ms | mapping | graph | communities | guidance | policy |"
    );
    let _ = writeln!(
        t,
        "|---|---|---|{}{}---|---|---|---|---|---|---|---|---|---|",
        if pixels { "---|" } else { "" },
        if oracle { "---|" } else { "" }
    );
    for g in groups {
        for &p in planners {
            let n = jobs.iter().filter(|j| j.group == g && j.planner == p).count();
            let rs: Vec<&RunSummary> = runs
                .iter()
                .filter(|(j, _)| j.group == g && j.planner == p)
                .map(|(_, s)| s)
                .collect();
            let ok: Vec<&&RunSummary> =
                rs.iter().filter(|r| protocol.succeeded(r.done_reason)).collect();
            let stat = |f: &dyn Fn(&RunSummary) -> f64| {
                mean_std(&ok.iter().map(|r| f(r)).collect::<Vec<_>>())
            };
            let (d, ds) = stat(&|r| r.distance_m);
            let (tm, ts) = stat(&|r| r.time_s);
            let (rt, _) = stat(&|r| r.retraced_m);
            let (rs_share, _) = stat(&|r| r.retraced_share);
            let (st, _) = stat(&|r| r.steps as f64);
            let all = |f: fn(&RunSummary) -> f64| {
                mean_std(&rs.iter().map(|r| f(r)).collect::<Vec<_>>()).0
            };
            let px = if pixels {
                let k = 1.0 / DungeonOptions::default().pixel_m;
                format!(" {:.0} ± {:.0} |", d * k, ds * k)
            } else {
                String::new()
            };
            let times_oracle = if oracle {
                match oracle_ratio(runs, g, p, protocol) {
                    Some(r) => format!(" {r:.2} |"),
                    None => " — |".to_string(),
                }
            } else {
                String::new()
            };
            let _ = writeln!(
                t,
                "| {g} | {p} | {d:.1} ± {ds:.1} |{px}{times_oracle} {rt:.1} ({:.0} %) | {tm:.1} ± {ts:.1} | {}/{n} | {st:.0} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
                rs_share * 100.0,
                ok.len(),
                all(|r| r.decision_ms_mean),
                all(|r| r.stage_ms_mean.mapping),
                all(|r| r.stage_ms_mean.graph + r.stage_ms_mean.utility + r.stage_ms_mean.paths),
                all(|r| r.stage_ms_mean.communities),
                all(|r| r.stage_ms_mean.guidance),
                all(|r| r.stage_ms_mean.planning),
            );
        }
    }
    t
}

/// Mean distance of `planner` ÷ mean distance of the oracle in group `g`, over the episodes
/// (world and seed, or map) where both succeeded; `None` where there are none.
fn oracle_ratio(
    runs: &[(Job, RunSummary)],
    g: &str,
    planner: LabPlanner,
    protocol: Protocol,
) -> Option<f64> {
    let ok = |p: LabPlanner| {
        runs.iter().filter(move |(j, s)| {
            j.group == g && j.planner == p && protocol.succeeded(s.done_reason)
        })
    };
    let (mut mine, mut theirs) = (0.0, 0.0);
    let mut n = 0;
    for (j, s) in ok(planner) {
        if let Some((_, o)) =
            ok(LabPlanner::Oracle).find(|(o, _)| o.world == j.world && o.seed == j.seed)
        {
            mine += s.distance_m;
            theirs += o.distance_m;
            n += 1;
        }
    }
    (n > 0 && theirs > 0.0).then(|| mine / theirs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Cli, Command};
    use clap::Parser;

    fn args(extra: &[&str]) -> BenchArgs {
        let argv = ["robot-agent", "bench"].iter().chain(extra).copied();
        match Cli::try_parse_from(argv).unwrap().command {
            Command::Bench(a) => a,
            _ => unreachable!(),
        }
    }

    /// arguments that would make the table lie are refused before anything runs.
    #[test]
    fn senseless_bench_arguments_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let out = out.to_str().unwrap();
        for (extra, want) in [
            (&["--runs", "0"][..], "--runs: must be at least 1"),
            (&["--jobs", "0"], "--jobs: must be at least 1"),
            (&["--seed-base", "18446744073709551615", "--runs", "2"], "past the largest seed"),
            (&["--planners", "greedy,nearest,greedy"], "--planners: lists greedy twice"),
            (&["--worlds", "indoor, indoor"], "--worlds: lists indoor twice"),
            (&["--planners", "greedy", "--model", "m.fpm"], "--model: applies to the rl and fare"),
        ] {
            let a = args(&[extra, &["--out", out]].concat());
            let e = run(&a).unwrap_err().to_string();
            assert!(e.contains(want), "{extra:?}: {e}");
        }
        assert!(!dir.path().join("out").exists(), "nothing written for refused arguments");
        // The last seed may be u64::MAX itself.
        let a = args(&["--seed-base", "18446744073709551615", "--runs", "1"]);
        let planners = LabPlanner::ALL.to_vec();
        check_args(&a, &planners).unwrap();
        assert_eq!(plan(&a, &planners).unwrap().1[0].seed, u64::MAX);
    }

    /// `--starts N` runs every map from N starts the footprint reaches, the same N for every
    /// planner, numbered by the seed column and listed in starts.csv; it needs `--maps`.
    #[test]
    fn random_starts_are_shared_by_the_planners_and_listed() {
        let dir = tempfile::tempdir().unwrap();
        let world = WorldSource::parse("indoor", fare_sim::generate::WorldSize::Small, 4)
            .unwrap()
            .build()
            .unwrap();
        let maps = dir.path().join("maps");
        std::fs::create_dir(&maps).unwrap();
        fare_sim::mapfile::ros::save(&world, &maps.join("indoor.yaml")).unwrap();
        let m = maps.to_str().unwrap();
        let a = args(&["--maps", m, "--starts", "3", "--planners", "greedy,nearest"]);
        let (_, jobs) = plan(&a, &LabPlanner::ALL[..2]).unwrap();
        assert_eq!(jobs.len(), 6);
        for k in 0..3u64 {
            let same: Vec<_> = jobs.iter().filter(|j| j.seed == k).collect();
            assert_eq!(same.len(), 2);
            assert!(same[0].start.is_some() && same[0].start == same[1].start, "{same:?}");
        }
        assert_ne!(jobs[0].start, jobs[2].start);
        let csv = starts_csv(&jobs);
        assert_eq!(csv.lines().count(), 4, "{csv}");
        // Every start is a valid start of that map.
        for j in &jobs {
            ScenarioSpec {
                start: j.start,
                max_steps: Some(1),
                ..ScenarioSpec::new(j.world.clone())
            }
            .build()
            .unwrap();
        }
        let argv = ["robot-agent", "bench", "--starts", "3"];
        assert!(Cli::try_parse_from(argv).is_err(), "--starts without --maps");
    }

    /// The gap table sums, per level, the distances at which each run first reached it,
    /// over the episodes where both the planner and the oracle did.
    #[test]
    fn the_gap_table_is_the_ratio_of_the_distances_to_each_level() {
        let world = |seed| WorldSource::Generated {
            kind: fare_sim::generate::WorldKind::Forest,
            size: fare_sim::generate::WorldSize::Small,
            seed,
        };
        let job = |seed, planner| Job {
            world: world(seed),
            group: "forest".into(),
            seed,
            start: None,
            planner,
        };
        let greedy = LabPlanner::ALL[1];
        let jobs = vec![
            job(1, greedy),
            job(1, LabPlanner::Oracle),
            job(2, greedy),
            job(2, LabPlanner::Oracle),
        ];
        let c = |pts: &[(f64, f64)]| Some(pts.to_vec());
        let curves = vec![
            c(&[(10.0, 0.5), (30.0, 0.8), (60.0, 0.99)]),
            c(&[(20.0, 0.6), (25.0, 0.99)]),
            c(&[(40.0, 0.5), (50.0, 0.9)]), // never reached 95 %
            None,                           // the oracle's second run failed
        ];
        assert_eq!(distance_to(curves[0].as_ref().unwrap(), 0.75), Some(30.0));
        assert_eq!(distance_to(curves[0].as_ref().unwrap(), 0.995), None);
        let t = gap_table(&jobs, &curves, &[greedy, LabPlanner::Oracle]);
        let cells = |p: &str| -> Vec<String> {
            let l = t.lines().find(|l| l.starts_with(&format!("| forest | {p} |"))).unwrap();
            l.split('|').skip(3).map(|c| c.trim().to_string()).filter(|c| !c.is_empty()).collect()
        };
        // Only seed 1 pairs: 10/20, 30/25, 60/25 at 90, 95 and 99 %.
        assert_eq!(cells("greedy"), ["0.50", "1.20", "2.40", "2.40", "2.40"]);
        assert_eq!(cells("oracle"), ["20 m", "25 m", "25 m", "25 m", "25 m"]);
    }

    /// "× oracle" is the ratio of the mean distances in results.csv (every run
    /// succeeds here, so the same episodes are the table's), and the oracle's own row is 1.
    #[test]
    fn times_oracle_is_the_ratio_of_the_csv_means() {
        let dir = tempfile::tempdir().unwrap();
        // Small forests, `runs` seeds of `planners`, into `out`.
        let forests = |runs: &str, planners: &str, out: &std::path::Path| {
            let out = out.to_str().unwrap();
            let a = ["--quiet", "--worlds", "forest", "--size", "small", "--runs", runs];
            args(&[&a[..], &["--planners", planners, "--jobs", "2", "--out", out]].concat())
        };
        let out = dir.path().join("b");
        run(&forests("2", "greedy,oracle", &out)).unwrap();
        let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
        let mean = |planner: &str| {
            let d: Vec<f64> = csv
                .lines()
                .skip(1)
                .map(|l| l.split(',').collect::<Vec<_>>())
                .filter(|f| f[2] == planner)
                .map(|f| {
                    assert_eq!(f[10], "complete", "{f:?}");
                    f[3].parse::<f64>().unwrap()
                })
                .collect();
            assert_eq!(d.len(), 2);
            d.iter().sum::<f64>() / 2.0
        };
        let (g, o) = (mean("greedy"), mean("oracle"));
        assert!(o < g, "oracle {o} m, greedy {g} m");
        let table = std::fs::read_to_string(out.join("table.md")).unwrap();
        let rows: Vec<Vec<&str>> = table
            .lines()
            .filter(|l| l.starts_with('|'))
            .map(|l| l.split('|').map(str::trim).collect())
            .collect();
        let col = rows[0].iter().position(|c| *c == "× oracle").expect("a × oracle column");
        let cell = |planner: &str| rows.iter().find(|r| r[2] == planner).unwrap()[col];
        assert_eq!(cell("greedy"), format!("{:.2}", g / o));
        assert_eq!(cell("oracle"), "1.00");
        // Where the gap lives: the oracle's row in metres, greedy's ratios at each level are
        // the ratio of the distances at which each run first reached it.
        let gap = &table[table.find("## Where the gap lives").expect("a gap table")..];
        let row = |planner: &str| -> Vec<String> {
            let line = gap.lines().find(|l| l.starts_with(&format!("| forest | {planner} |")));
            line.unwrap()
                .split('|')
                .skip(3)
                .map(|c| c.trim().to_string())
                .filter(|c| !c.is_empty())
                .collect()
        };
        let (gr, or) = (row("greedy"), row("oracle"));
        assert_eq!((gr.len(), or.len()), (GAP_LEVELS.len(), GAP_LEVELS.len()), "{gap}");
        assert!(or.iter().all(|c| c.ends_with(" m")), "{or:?}");
        for (k, level) in GAP_LEVELS.iter().enumerate() {
            let ratio: f64 = gr[k].parse().unwrap_or_else(|_| panic!("{level}: {}", gr[k]));
            assert!(ratio > 0.2 && ratio < 5.0, "{level}: {ratio}");
        }
        // Without the oracle there is no column.
        let out2 = dir.path().join("c");
        run(&forests("1", "greedy", &out2)).unwrap();
        assert!(!std::fs::read_to_string(out2.join("table.md")).unwrap().contains("oracle"));
    }
}
