//! The replay buffer: a FIFO of transitions, sampled uniformly.

use fare_agent::policy::Observation;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use std::sync::Arc;

/// One decision and what followed it.
#[derive(Debug, Clone)]
pub struct Transition {
    /// What the policy saw.
    pub obs: Arc<Observation>,
    /// The slot taken.
    pub action: usize,
    /// The guidepost slot (imitation target), if any.
    pub teacher: Option<usize>,
    /// Reward of the step.
    pub reward: f32,
    /// The next observation (equal to `obs` when `done`).
    pub next: Arc<Observation>,
    /// The critics' ground-truth features of `obs` (empty without a privileged critic).
    pub privileged: Arc<[f32]>,
    /// The same for `next`.
    pub next_privileged: Arc<[f32]>,
    /// Whether the episode ended with this step.
    pub done: bool,
}

/// A bounded FIFO of transitions.
#[derive(Debug, Clone)]
pub struct Replay {
    items: VecDeque<Transition>,
    capacity: usize,
}

impl Replay {
    /// An empty buffer holding at most `capacity` transitions.
    pub fn new(capacity: usize) -> Self {
        Self { items: VecDeque::with_capacity(capacity.min(1 << 16)), capacity: capacity.max(1) }
    }

    /// Transitions held.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether the buffer is empty.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Adds `t`, dropping the oldest transition when full.
    pub fn push(&mut self, t: Transition) {
        if self.items.len() == self.capacity {
            self.items.pop_front();
        }
        self.items.push_back(t);
    }

    /// `n` transitions drawn uniformly with replacement.
    pub fn sample(&self, n: usize, rng: &mut ChaCha8Rng) -> Vec<&Transition> {
        if self.items.is_empty() {
            return Vec::new();
        }
        (0..n).map(|_| &self.items[rng.random_range(0..self.items.len())]).collect()
    }
}
