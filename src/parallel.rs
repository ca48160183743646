//! Independent jobs on the machine's cores, their results in the order of the jobs: the
//! workspace search of the gain design (`design::bounds`) and the figures of a run
//! (`app::output`). Each job is deterministic and reads nothing another writes, so a result
//! does not depend on the number of threads (`design::bounds`'s
//! `search_is_the_same_on_any_number_of_threads`).

use std::sync::atomic::{AtomicUsize, Ordering};

/// The threads a search uses: the machine's available parallelism (1 if unknown).
pub(crate) fn available_threads() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

/// `job(0)`, …, `job(count − 1)` on at most `threads` threads (jobs taken in turn as threads
/// come free), the results in the order of the jobs. A panicking job panics the caller.
pub(crate) fn in_order<T: Send>(
    count: usize,
    threads: usize,
    job: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    let threads = threads.clamp(1, count.max(1));
    if threads == 1 {
        return (0..count).map(job).collect();
    }
    let next = AtomicUsize::new(0);
    let mut done: Vec<(usize, T)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= count {
                            break mine;
                        }
                        mine.push((i, job(i)));
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    done.sort_unstable_by_key(|&(i, _)| i);
    done.into_iter().map(|(_, t)| t).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every job once, the results in job order, whatever the number of threads; none for no
    /// jobs.
    #[test]
    fn every_job_runs_once_and_results_keep_their_order() {
        for threads in [1, 2, 3, 8] {
            let runs = AtomicUsize::new(0);
            let out = in_order(37, threads, |i| {
                runs.fetch_add(1, Ordering::Relaxed);
                i * i
            });
            assert_eq!(out, (0..37).map(|i| i * i).collect::<Vec<_>>(), "{threads}");
            assert_eq!(runs.load(Ordering::Relaxed), 37);
            assert!(in_order(0, threads, |i| i).is_empty());
        }
    }

    #[test]
    #[should_panic(expected = "job 5")]
    fn a_panicking_job_panics_the_caller() {
        in_order(8, 2, |i| assert!(i != 5, "job {i}"));
    }
}
