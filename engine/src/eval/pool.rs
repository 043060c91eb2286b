//! One queue over scoped worker threads: each worker takes the next item until none are
//! left; the results come back in item order, whoever ran them and whenever.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// Runs `job` on every item over `workers` threads (at least one) taking items from one
/// queue in order; returns the results in item order.
pub(crate) fn run_queued<I, R>(items: &[I], workers: usize, job: impl Fn(&I) -> R + Sync) -> Vec<R>
where
    I: Sync,
    R: Send,
{
    let next = AtomicUsize::new(0);
    let done = Mutex::new(Vec::<(usize, R)>::with_capacity(items.len()));
    std::thread::scope(|scope| {
        for _ in 0..workers.max(1) {
            scope.spawn(|| loop {
                let index = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = items.get(index) else {
                    break;
                };
                let result = job(item);
                lock(&done).push((index, result));
            });
        }
    });
    let mut done = done.into_inner().unwrap_or_else(PoisonError::into_inner);
    done.sort_by_key(|(index, _)| *index);
    done.into_iter().map(|(_, result)| result).collect()
}

/// A mutex's contents, poisoned or not (a panicking worker loses only its own item).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_item_order_on_any_thread_count() {
        let items: Vec<u64> = (0..50).collect();
        for workers in [0, 1, 3, 8] {
            let squares = run_queued(&items, workers, |i| i * i);
            assert_eq!(squares, items.iter().map(|i| i * i).collect::<Vec<_>>());
        }
        assert!(run_queued(&[] as &[u64], 4, |i| *i).is_empty());
    }
}
