//! Fan-out over scoped threads for the stages that share work among the
//! cores (training the cluster HMMs, scoring phones, culling the head): the
//! results come back in worker order, so they do not depend on the thread
//! count's scheduling, and a worker's panic is re-raised in the caller with
//! its own message instead of being lost (a dropped worker's share would
//! otherwise vanish from the result without a word).

/// Worker threads for `tasks` independent tasks: the available cores, at
/// most `max` and at most `tasks`, at least 1.
pub fn workers(tasks: usize, max: usize) -> usize {
    std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(max)
        .min(tasks)
        .max(1)
}

/// Runs `work(k)` for every k in `0..workers` on its own scoped thread and
/// returns the results in order of k. A panic in any worker is re-raised
/// here once all have stopped.
pub fn fan_out<T, F>(workers: usize, work: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync,
{
    let work = &work;
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers).map(|k| scope.spawn(move || work(k))).collect();
        let joined: Vec<_> = handles.into_iter().map(|h| h.join()).collect();
        joined
            .into_iter()
            .map(|r| r.unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_worker_order() {
        assert_eq!(fan_out(4, |k| k * 10), [0, 10, 20, 30]);
        assert!(fan_out(0, |k| k).is_empty());
        assert!((1..=3).contains(&workers(3, 8)));
        assert_eq!(workers(0, 8), 1);
    }

    #[test]
    fn a_worker_panic_reaches_the_caller_with_its_message() {
        let caught = std::panic::catch_unwind(|| {
            fan_out(3, |k| {
                if k == 1 {
                    panic!("worker {k} failed");
                }
                k
            })
        });
        let payload = caught.expect_err("the panic is re-raised");
        let message = payload
            .downcast_ref::<String>()
            .cloned()
            .unwrap_or_default();
        assert_eq!(message, "worker 1 failed");
    }
}
