//! `robot-agent bench`: every planner on the same worlds and start poses, several seeds,
//! in parallel across cores; writes `results.csv` (one row per episode, failures included)
//! and `table.md` (mean ± std of distance and time per world and planner, success rate,
//! decision time and its per-stage split), `coverage_<world>.png` (explored fraction against
//! distance, mean and min–max band per planner) and one trajectory picture per world and
//! planner (first seed).

use crate::cli::BenchArgs;
use crate::commands::world_and_config;
use crate::episode::{DoneReason, Episode};
use crate::error::{Error, Result};
use crate::planner::PlannerKind;
use crate::report::chart::{Series, coverage_chart};
use crate::report::{RunSummary, draw_trajectory};
use indicatif::{ProgressBar, ProgressStyle};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One episode to run.
#[derive(Debug, Clone)]
struct Job {
    world: String,
    seed: u64,
    planner: PlannerKind,
}

/// Runs the benchmark; returns the per-episode summaries in job order.
pub fn run(args: &BenchArgs) -> Result<Vec<RunSummary>> {
    let planners: Vec<PlannerKind> =
        args.planners.split(',').map(|p| p.trim().parse()).collect::<Result<_>>()?;
    let worlds: Vec<String> = match &args.maps {
        Some(dir) => map_files(dir)?,
        None => args.worlds.split(',').map(|w| w.trim().to_string()).collect(),
    };
    let seeds: Vec<u64> = if args.maps.is_some() {
        vec![0]
    } else {
        (0..args.runs.max(1) as u64).map(|k| args.seed_base + k).collect()
    };
    let mut jobs = Vec::new();
    for w in &worlds {
        for &seed in &seeds {
            for &planner in &planners {
                jobs.push(Job { world: w.clone(), seed, planner });
            }
        }
    }
    // Check every world once up front, so a bad name fails before hours of work.
    for w in &worlds {
        let mut wa = args.world_args(w, seeds[0]);
        wa.max_steps = Some(1);
        world_and_config(&wa)?;
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::Output { path: args.out.clone(), message: e.to_string() })?;

    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(jobs.len() as u64) };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} episodes  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let next = AtomicUsize::new(0);
    type Outcome = std::result::Result<(RunSummary, Vec<(f64, f64)>), String>;
    let results: Mutex<Vec<Option<Outcome>>> = Mutex::new(vec![None; jobs.len()]);
    let threads = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    let r = episode(args, job).map_err(|e| format!("{e:#}"));
                    bar.inc(1);
                    bar.set_message(format!("{} {} seed {}", job.world, job.planner, job.seed));
                    if let Ok(mut v) = results.lock() {
                        v[i] = Some(r);
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    let results = results.into_inner().map_err(|_| Error::Output {
        path: args.out.clone(),
        message: "a worker panicked".into(),
    })?;
    let mut summaries = Vec::new();
    let mut curves = Vec::new();
    let mut csv = String::from(
        "world,seed,planner,distance_m,time_s,steps,coverage,done_reason,decision_ms_mean,fallback_share,error\n",
    );
    for (job, r) in jobs.iter().zip(results) {
        match r {
            Some(Ok((s, curve))) => {
                curves.push(Some(curve));
                let decisions = (s.guided_steps + s.fallback_steps).max(1) as f64;
                let _ = writeln!(
                    csv,
                    "{},{},{},{:.3},{:.3},{},{:.6},{},{:.4},{:.4},",
                    job.world,
                    job.seed,
                    s.planner,
                    s.distance_m,
                    s.time_s,
                    s.steps,
                    s.coverage,
                    s.done_reason.name(),
                    s.decision_ms_mean,
                    s.fallback_steps as f64 / decisions
                );
                summaries.push(s);
            }
            Some(Err(e)) => {
                curves.push(None);
                let _ = writeln!(
                    csv,
                    "{},{},{},,,,,error,,,\"{}\"",
                    job.world,
                    job.seed,
                    job.planner,
                    e.replace('"', "'")
                );
            }
            None => {
                curves.push(None);
                let _ = writeln!(
                    csv,
                    "{},{},{},,,,,error,,,\"not run\"",
                    job.world, job.seed, job.planner
                );
            }
        }
    }
    write(&args.out.join("results.csv"), &csv)?;
    write(&args.out.join("table.md"), &table(&jobs, &summaries, args))?;
    charts(&jobs, &curves, &planners, &args.out)?;
    Ok(summaries)
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text)
        .map_err(|e| Error::Output { path: path.into(), message: e.to_string() })
}

/// Map files (`.png`, `.yaml`, `.yml`) in `dir`, sorted.
fn map_files(dir: &Path) -> Result<Vec<String>> {
    let err = |m: String| Error::Output { path: dir.into(), message: m };
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| err(e.to_string()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| matches!(e, "png" | "yaml" | "yml"))
        })
        .filter_map(|p| p.to_str().map(str::to_string))
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(err("no .png or .yaml maps in the folder".into()));
    }
    Ok(v)
}

/// One episode: its summary and exploration curve; the first seed also leaves its picture.
fn episode(args: &BenchArgs, job: &Job) -> Result<(RunSummary, Vec<(f64, f64)>)> {
    let (world, cfg) = world_and_config(&args.world_args(&job.world, job.seed))?;
    let mut ep = Episode::new(world, &cfg, job.planner.build_with(&cfg.planner));
    let done = ep.run(|_| {})?;
    let summary = RunSummary::from_episode(&ep, job.seed, done, cfg.node_resolution_m);
    if job.seed == args.seed_base || args.maps.is_some() {
        draw_trajectory(
            &ep,
            &args.out.join(format!("trajectory_{}_{}.png", summary.world, job.planner)),
        )?;
    }
    let curve = ep.sim.metrics().curve.iter().map(|s| (s.distance_m, s.coverage)).collect();
    Ok((summary, curve))
}

/// Line colour of a planner in the charts.
fn planner_color(p: PlannerKind) -> [u8; 3] {
    match p {
        PlannerKind::Nearest => [40, 90, 200],
        PlannerKind::Greedy => [230, 120, 20],
        PlannerKind::Guided => [30, 150, 60],
        PlannerKind::Tare => [170, 40, 160],
        PlannerKind::Dsvp => [200, 40, 40],
    }
}

/// `coverage_<world>.png`: explored fraction against distance, one band per planner.
fn charts(
    jobs: &[Job],
    curves: &[Option<Vec<(f64, f64)>>],
    planners: &[PlannerKind],
    out: &Path,
) -> Result<()> {
    let mut worlds: Vec<&str> = jobs.iter().map(|j| j.world.as_str()).collect();
    worlds.dedup();
    for w in worlds {
        let series: Vec<Series> = planners
            .iter()
            .map(|&p| Series {
                name: p.name().to_string(),
                color: planner_color(p),
                runs: jobs
                    .iter()
                    .zip(curves)
                    .filter(|(j, _)| j.world == w && j.planner == p)
                    .filter_map(|(_, c)| c.clone())
                    .collect(),
            })
            .collect();
        let name = Path::new(w).file_stem().and_then(|s| s.to_str()).unwrap_or(w);
        coverage_chart(
            &format!("{name}: explored fraction vs distance"),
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

/// The paper-style table: distance and time over successful runs, success rate over all.
fn table(jobs: &[Job], runs: &[RunSummary], args: &BenchArgs) -> String {
    let mut by: BTreeMap<(String, String), Vec<&RunSummary>> = BTreeMap::new();
    for r in runs {
        by.entry((r.world.clone(), r.planner.clone())).or_default().push(r);
    }
    let mut attempted: BTreeMap<(String, String), usize> = BTreeMap::new();
    for j in jobs {
        let world = Path::new(&j.world)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or(&j.world)
            .to_string();
        *attempted.entry((world, j.planner.name().to_string())).or_default() += 1;
    }
    let mut t = String::new();
    let _ = writeln!(t, "# Exploration benchmark\n");
    let _ = writeln!(
        t,
        "`robot-agent bench --worlds {} --planners {} --runs {} --seed-base {} --size {}`\n",
        args.worlds, args.planners, args.runs, args.seed_base, args.size
    );
    let _ = writeln!(
        t,
        "Distance and time: mean ± std over runs that ended `complete`. Success: complete runs / runs (failures and errors count against it).\n"
    );
    let _ = writeln!(
        t,
        "| world | planner | distance (m) | time (s) | success | steps | decision ms (mean) | mapping / graph / utility / paths / communities / guidance / planning ms |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
    for ((world, planner), n) in &attempted {
        let rs = by.get(&(world.clone(), planner.clone())).cloned().unwrap_or_default();
        let ok: Vec<&&RunSummary> =
            rs.iter().filter(|r| r.done_reason == DoneReason::Complete).collect();
        let (d, ds) = mean_std(&ok.iter().map(|r| r.distance_m).collect::<Vec<_>>());
        let (tm, ts) = mean_std(&ok.iter().map(|r| r.time_s).collect::<Vec<_>>());
        let (st, _) = mean_std(&ok.iter().map(|r| r.steps as f64).collect::<Vec<_>>());
        let (dm, _) = mean_std(&rs.iter().map(|r| r.decision_ms_mean).collect::<Vec<_>>());
        let stage =
            |f: fn(&RunSummary) -> f64| mean_std(&rs.iter().map(|r| f(r)).collect::<Vec<_>>()).0;
        let _ = writeln!(
            t,
            "| {world} | {planner} | {d:.1} ± {ds:.1} | {tm:.1} ± {ts:.1} | {}/{n} | {st:.0} | {dm:.2} | {:.2} / {:.2} / {:.2} / {:.2} / {:.2} / {:.2} / {:.2} |",
            ok.len(),
            stage(|r| r.stage_ms_mean.mapping),
            stage(|r| r.stage_ms_mean.graph),
            stage(|r| r.stage_ms_mean.utility),
            stage(|r| r.stage_ms_mean.paths),
            stage(|r| r.stage_ms_mean.communities),
            stage(|r| r.stage_ms_mean.guidance),
            stage(|r| r.stage_ms_mean.planning),
        );
    }
    t
}
