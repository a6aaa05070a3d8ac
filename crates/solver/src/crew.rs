//! A crew of threads kept for a whole colony run, so that an iteration costs no fork-join.
//!
//! A colony iteration is Z independent ants (about 10 µs each on a Table 1 run) between
//! two short sequential parts. A rayon fork-join per iteration gave 1.3-1.5x on two
//! threads where 8 + 7 ants allow about 1.85x (a split, a steal and a latch per
//! iteration, the ants' buffers moving between cores). Here the workers start once per
//! run and wait between rounds by spinning briefly, then yielding, then parking, so a
//! busy run never sleeps between rounds and an oversubscribed machine does not lose a
//! core to them.
//!
//! Nobody waits for a participant that has not started: the tasks of a round are cut
//! into one chunk per participant, each claimed from its own counter, first by its owner
//! and then by anybody who has finished their own (so a slot's buffers mostly stay in one
//! core's cache from round to round); the lead (the calling thread) claims as well, and
//! it waits only for tasks already claimed, whose claimers are running them. A worker
//! that never gets a thread (a busy pool, a nested parallel loop) just leaves its chunk
//! to the others.
//! That is why the workers may be rayon jobs of the current pool (no threads spawned, the
//! pool's size respected), which a barrier of all participants could not be: rayon does
//! not promise that spawned jobs run at the same time.
//!
//! Which thread runs which task never changes a result: each task owns its data and its
//! random stream, and the lead reduces in task order.

use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};
use std::thread::{self, Thread};
use std::time::{Duration, Instant};

/// How long a waiting thread spins before it yields: longer than the sequential part
/// of an iteration and the imbalance of one ant on a Table 1 run (about 15 µs), so that a
/// busy run never sleeps between rounds.
const SPIN_FOR: Duration = Duration::from_micros(50);
/// How long it then yields the processor before it parks: a loaded machine runs other
/// work meanwhile, and a quiet one answers a yield at once.
const YIELD_UNTIL: Duration = Duration::from_micros(250);

/// One participant's share of a round's tasks, `begin..end`, on a cache line of its own.
#[derive(Debug)]
#[repr(align(128))]
struct Chunk {
    begin: usize,
    end: usize,
    /// The next task to claim; `end` or more when none is left (claims that fail push it
    /// further, and opening a round sets it to `begin`).
    next: AtomicUsize,
}

impl Chunk {
    fn open(&self) -> bool {
        self.next.load(Ordering::Acquire) < self.end
    }

    fn claim(&self) -> Option<usize> {
        // A load first, so that waiting and late participants do not write the counter.
        if !self.open() {
            return None;
        }
        let z = self.next.fetch_add(1, Ordering::AcqRel);
        (z < self.end).then_some(z)
    }
}

/// What the lead and the workers share.
struct Shared {
    tasks: usize,
    /// Participant `i`'s chunk is `chunks[i]` (the lead's is 0, and the largest).
    chunks: Vec<Chunk>,
    /// Tasks finished over all rounds.
    done: AtomicUsize,
    stop: AtomicBool,
    /// A worker's task panicked: the lead stops waiting for it.
    failed: AtomicBool,
    lead: Thread,
    /// Workers that may be parked, registered before they first look for work.
    workers: Mutex<Vec<Thread>>,
}

impl Shared {
    /// A task for participant `i`: from its own chunk, then from the others'.
    fn claim(&self, i: usize) -> Option<usize> {
        let n = self.chunks.len();
        (0..n).find_map(|k| self.chunks[(i + k) % n].claim())
    }

    /// Runs tasks until none is left to claim.
    fn run_tasks(&self, i: usize, work: impl Fn(usize)) {
        while let Some(z) = self.claim(i) {
            work(z);
            self.done.fetch_add(1, Ordering::AcqRel);
        }
    }

    fn wake_workers(&self) {
        for w in self
            .workers
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .iter()
        {
            // Costs one atomic swap unless the worker is parked.
            w.unpark();
        }
    }
}

/// Waits until `ready`: spins, then yields, then parks (the thread that makes `ready`
/// true unparks this one afterwards).
fn wait_until(ready: impl Fn() -> bool) {
    let start = Instant::now();
    let mut spins = 0u32;
    while !ready() {
        spins = spins.wrapping_add(1);
        // The clock is read once every 64 checks.
        if !spins.is_multiple_of(64) {
            std::hint::spin_loop();
            continue;
        }
        let waited = start.elapsed();
        if waited < SPIN_FOR {
            std::hint::spin_loop();
        } else if waited < YIELD_UNTIL {
            thread::yield_now();
        } else {
            thread::park();
        }
    }
}

/// The lead's handle: [`Rounds::run`] runs every task once.
pub(crate) struct Rounds<'a, W> {
    shared: &'a Shared,
    work: &'a W,
    rounds: usize,
}

impl<W> std::fmt::Debug for Rounds<'_, W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Rounds")
            .field("tasks", &self.shared.tasks)
            .field("rounds", &self.rounds)
            .finish_non_exhaustive()
    }
}

impl<W: Fn(usize) + Sync> Rounds<'_, W> {
    /// Runs `work(0..tasks)` on the crew, the calling thread included; returns when all
    /// are done, so that what they wrote can be read.
    pub(crate) fn run(&mut self) {
        let s = self.shared;
        self.rounds += 1;
        let target = self.rounds * s.tasks;
        for c in &s.chunks {
            c.next.store(c.begin, Ordering::Release);
        }
        s.wake_workers();
        s.run_tasks(0, self.work);
        wait_until(|| s.done.load(Ordering::Acquire) >= target || s.failed.load(Ordering::Acquire));
        assert!(
            !s.failed.load(Ordering::Acquire),
            "a task of the crew panicked on a worker"
        );
    }
}

/// Stops the workers however the lead leaves (a panic included), so that the scope's
/// end, which waits for them, returns.
struct StopOnDrop<'a>(&'a Shared);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.stop.store(true, Ordering::Release);
        self.0.wake_workers();
    }
}

fn worker<W: Fn(usize) + Sync>(shared: &Shared, i: usize, work: &W) {
    shared
        .workers
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .push(thread::current());
    loop {
        // Every chunk is opened before the lead works: its own tells that a round began.
        wait_until(|| shared.stop.load(Ordering::Acquire) || shared.chunks[i].open());
        if shared.stop.load(Ordering::Acquire) {
            return;
        }
        shared.run_tasks(i, |z| {
            if let Err(panic) = catch_unwind(AssertUnwindSafe(|| work(z))) {
                shared.failed.store(true, Ordering::Release);
                shared.lead.unpark();
                resume_unwind(panic);
            }
        });
        // Every task this worker claimed is done: the lead may be parked waiting for them.
        shared.lead.unpark();
    }
}

/// Runs `lead` on the calling thread with a crew of `threads` (the caller and
/// `threads - 1` jobs of the current rayon pool) that runs `work(0..tasks)` at each
/// [`Rounds::run`]. With one thread nothing is spawned: the caller runs every task.
pub(crate) fn with_crew<W, R>(
    threads: usize,
    tasks: usize,
    work: W,
    lead: impl FnOnce(&mut Rounds<'_, W>) -> R,
) -> R
where
    W: Fn(usize) + Sync,
{
    let threads = threads.clamp(1, tasks.max(1));
    // Participant i gets tasks ceil(i n / t)..ceil((i + 1) n / t): the lead the most.
    let bound = |i: usize| (i * tasks).div_ceil(threads);
    let shared = Shared {
        tasks,
        chunks: (0..threads)
            .map(|i| Chunk {
                begin: bound(i),
                end: bound(i + 1),
                next: AtomicUsize::new(bound(i + 1)),
            })
            .collect(),
        done: AtomicUsize::new(0),
        stop: AtomicBool::new(false),
        failed: AtomicBool::new(false),
        lead: thread::current(),
        workers: Mutex::new(Vec::new()),
    };
    let mut rounds = Rounds {
        shared: &shared,
        work: &work,
        rounds: 0,
    };
    if threads == 1 {
        return lead(&mut rounds);
    }
    rayon::in_place_scope(|scope| {
        let _stop = StopOnDrop(&shared);
        for i in 1..threads {
            let (shared, work) = (&shared, &work);
            scope.spawn(move |_| worker(shared, i, work));
        }
        lead(&mut rounds)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU64;

    /// Every task of every round runs exactly once, and the lead reads all of a round's
    /// results after `run`.
    fn check(threads: usize, tasks: usize, rounds: usize) {
        let cells: Vec<AtomicU64> = (0..tasks).map(|_| AtomicU64::new(0)).collect();
        let round = AtomicU64::new(0);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let work = |z: usize| {
            // A task writes the round it ran in; running twice or in the wrong round shows.
            let r = round.load(Ordering::Acquire);
            let old = cells[z].swap(r, Ordering::AcqRel);
            assert_eq!(old + 1, r, "task {z} ran twice or skipped a round");
        };
        pool.install(|| {
            with_crew(threads, tasks, work, |crew| {
                for r in 1..=rounds as u64 {
                    round.store(r, Ordering::Release);
                    crew.run();
                    for (z, c) in cells.iter().enumerate() {
                        assert_eq!(c.load(Ordering::Acquire), r, "task {z} in round {r}");
                    }
                }
            })
        });
    }

    #[test]
    fn every_task_once_per_round() {
        for (threads, tasks) in [(1, 5), (2, 1), (2, 2), (2, 15), (3, 15), (4, 3)] {
            check(threads, tasks, 300);
        }
    }

    #[test]
    fn a_pool_whose_other_threads_are_busy_still_finishes() {
        // One thread of the pool is taken by other work until the crew is done and the
        // other is the lead: the crew's worker job cannot start, and a crew that waited
        // for it would hang; the lead must run every task itself.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let (release, blocked) = std::sync::mpsc::channel::<()>();
        let (started, ready) = std::sync::mpsc::channel::<()>();
        pool.spawn(move || {
            started.send(()).unwrap();
            blocked.recv().unwrap();
        });
        ready.recv().unwrap();
        let (finished, watch) = std::sync::mpsc::channel();
        let count = AtomicUsize::new(0);
        std::thread::scope(|s| {
            s.spawn(|| {
                pool.install(|| {
                    assert_eq!(rayon::current_num_threads(), 2);
                    with_crew(
                        2,
                        15,
                        |_| _ = count.fetch_add(1, Ordering::Relaxed),
                        |crew| {
                            for _ in 0..50 {
                                crew.run();
                            }
                        },
                    )
                });
                finished.send(()).unwrap();
            });
            let waited = watch.recv_timeout(Duration::from_secs(60));
            release.send(()).unwrap();
            assert!(
                waited.is_ok(),
                "the crew waited for a worker that could not start"
            );
        });
        assert_eq!(count.load(Ordering::Relaxed), 15 * 50);
    }

    #[test]
    fn a_panicking_task_reaches_the_caller() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let caught = catch_unwind(AssertUnwindSafe(|| {
            pool.install(|| with_crew(2, 8, |z| assert!(z != 5, "task 5 fails"), |crew| crew.run()))
        }));
        assert!(caught.is_err());
    }
}
