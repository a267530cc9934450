//! Independent work spread over threads: every item of a list goes to the next free thread,
//! and the results come back in the list's order (the benchmark's episodes, the training's
//! held-out evaluation).

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Threads to use when none are asked for: one per core (1 when that cannot be read).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `f(item)` for every item on `threads` threads (at least one), each thread taking the next
/// item when it finishes one; the results in item order. A panic in `f` propagates.
pub fn map_in_order<T, R, F>(items: &[T], threads: usize, f: F) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(&T) -> R + Sync,
{
    let next = AtomicUsize::new(0);
    let done = Mutex::new(Vec::with_capacity(items.len()));
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, items.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(i) else { break };
                    let r = f(item);
                    if let Ok(mut d) = done.lock() {
                        d.push((i, r));
                    }
                }
            });
        }
    });
    // A panicking thread re-panics when the scope ends, so the lock is never poisoned here.
    let mut done = done.into_inner().unwrap_or_default();
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_item_order_whatever_the_threads() {
        let items: Vec<u64> = (0..50).collect();
        for threads in [0, 1, 3, 64] {
            let out = map_in_order(&items, threads, |&x| {
                // Uneven work, so the threads finish out of order.
                std::thread::sleep(std::time::Duration::from_micros((50 - x) * 20));
                x * x
            });
            assert_eq!(out, items.iter().map(|x| x * x).collect::<Vec<_>>(), "{threads} threads");
        }
        assert!(map_in_order(&Vec::<u8>::new(), 2, |&x| x).is_empty());
    }
}
