//! Inference cost of the attention policy: the policy alone on observations of a large
//! (130 m × 100 m) indoor world half explored, and the whole decision cycle with `fare`
//! steering (inline reasoner) against `greedy` on the same state.

use criterion::{Criterion, criterion_group, criterion_main};
use fare_agent::config::{AgentConfig, ConfigBase};
use fare_agent::episode::Episode;
use fare_agent::guidance::guideposts::{Follow, guideposts};
use fare_agent::link::InlineReasoner;
use fare_agent::planner::PlannerKind;
use fare_agent::policy::{Policy, observe};
use fare_agent::world_model::Steer;
use fare_sim::generate::{WorldKind, WorldSize, generate};

fn half_explored(planner: PlannerKind) -> (Episode, InlineReasoner) {
    let world = generate(WorldKind::Indoor, WorldSize::Large, 1).unwrap();
    let cfg = AgentConfig::embedded(ConfigBase::Indoor).unwrap();
    let mut ep = Episode::new(world, &cfg, planner.build().unwrap());
    let mut inline = InlineReasoner::for_environment(None);
    while ep.sim.coverage() < 0.5 {
        if ep.step_linked(&mut inline).unwrap().is_some() {
            break;
        }
    }
    (ep, inline)
}

fn bench(c: &mut Criterion) {
    let policy = Policy::shipped().unwrap();
    let (ep, _) = half_explored(PlannerKind::Fare);
    let view = ep.agent.model.view(Steer::LOCAL);
    let gp = guideposts(&view, Follow::Local);
    let obs = observe(&view, &gp.path, policy.meta().window_m).unwrap();
    c.bench_function("policy_forward_130x100", |b| b.iter(|| policy.probabilities(&obs)));
    c.bench_function("observation_130x100", |b| {
        b.iter(|| observe(&view, &gp.path, policy.meta().window_m))
    });
    for planner in [PlannerKind::Fare, PlannerKind::Greedy] {
        let (ep, inline) = half_explored(planner);
        c.bench_function(&format!("decision_cycle_130x100_{planner}"), |b| {
            b.iter_batched(
                || (ep.clone(), inline.clone()),
                |(mut e, mut i)| e.step_linked(&mut i).unwrap(),
                criterion::BatchSize::LargeInput,
            )
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
