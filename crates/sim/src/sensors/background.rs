//! Sensing frames on a background thread while the robot is still driving.
//!
//! Driving is sequential (each physics step depends on the last) and keeps
//! one core busy; sensing a stop depends only on the world, the stop's time
//! and pose and its frame seed. So each stop is queued as soon as the robot
//! reaches it and sensed by one background thread on another core; when the
//! drive ends, whatever is still queued is sensed on every core. Which
//! thread senses a frame never changes its bits ([`SensorSuite::capture`]
//! reads `&self` only and draws its noise from the frame seed).

use super::{Captured, SensorSuite, camera::RawRing};
use crate::WorldState;
use observations::Pose2;
use rayon::prelude::*;
use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;

/// How many frames [`BackgroundSensing::finish_each`] senses at once (on
/// every core) before handing them on: 32 frames of the default sensors
/// are about 10 MB.
pub const FINISH_CHUNK: usize = 32;

/// What sensing a stop gives: the frame, and with the camera's automatic
/// controls on its ring undeveloped ([`SensorSuite::sense`]), for the run to
/// develop in order ([`SensorSuite::develop`]).
pub type Sensed = (Captured, Option<RawRing>);

/// One stop to sense.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Job {
    /// The frame's index in the recording.
    pub index: usize,
    /// Simulated time of the stop, in seconds (the world's state then is sensed).
    pub time: f64,
    /// The true pose (metres, radians).
    pub pose: Pose2,
    /// The frame's seed.
    pub seed: u64,
}

#[derive(Default)]
struct Queue {
    pending: VecDeque<Job>,
    done: Vec<(usize, Sensed)>,
    closed: bool,
}

struct Shared {
    queue: Mutex<Queue>,
    ready: Condvar,
    /// Signalled whenever a frame is sensed.
    sensed: Condvar,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, Queue> {
        // A panic while holding the lock leaves the queue consistent (every
        // change is one push or pop): carry on with it.
        self.queue.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The background sensing of one run: [`BackgroundSensing::push`] each stop
/// as it is reached, then [`BackgroundSensing::finish`] for every frame in
/// order.
pub struct BackgroundSensing {
    shared: Arc<Shared>,
    suite: Arc<SensorSuite>,
    world: Arc<worlds::World>,
    worker: Option<JoinHandle<()>>,
}

fn sense(suite: &SensorSuite, world: &worlds::World, job: &Job) -> Sensed {
    let state = WorldState::at(world, job.time);
    suite.sense(&state, job.pose, job.seed)
}

impl BackgroundSensing {
    /// Start the background thread for `suite` in `world`. If no thread can
    /// be started, every frame is sensed by [`BackgroundSensing::finish`].
    pub fn start(suite: Arc<SensorSuite>, world: Arc<worlds::World>) -> Self {
        let shared = Arc::new(Shared {
            queue: Mutex::new(Queue::default()),
            ready: Condvar::new(),
            sensed: Condvar::new(),
        });
        let worker = {
            let (shared, suite, world) = (shared.clone(), suite.clone(), world.clone());
            std::thread::Builder::new()
                .name("placebench-sensing".into())
                .spawn(move || {
                    loop {
                        let job = {
                            let mut queue = shared.lock();
                            loop {
                                if let Some(job) = queue.pending.pop_front() {
                                    break job;
                                }
                                if queue.closed {
                                    return;
                                }
                                queue = shared
                                    .ready
                                    .wait(queue)
                                    .unwrap_or_else(PoisonError::into_inner);
                            }
                        };
                        let captured = sense(&suite, &world, &job);
                        shared.lock().done.push((job.index, captured));
                        shared.sensed.notify_all();
                    }
                })
                .ok()
        };
        Self {
            shared,
            suite,
            world,
            worker,
        }
    }

    /// Queue a stop.
    pub fn push(&self, job: Job) {
        self.shared.lock().pending.push_back(job);
        self.shared.ready.notify_one();
    }

    /// The frames the background thread has sensed and nobody has taken
    /// yet, in index order (it takes jobs first in, first out), so a run can
    /// write them while it drives instead of holding them.
    pub fn take_sensed(&self) -> Vec<(usize, Sensed)> {
        std::mem::take(&mut self.shared.lock().done)
    }

    /// Wait until at least one queued frame is sensed, then take every one
    /// sensed ([`BackgroundSensing::take_sensed`]): how a run holds the
    /// robot back while the sensing catches up, so at most a few frames are
    /// ever waiting. Without a background thread, the oldest queued stop is
    /// sensed here. Empty when nothing is queued or the thread has ended.
    pub fn wait_sensed(&self) -> Vec<(usize, Sensed)> {
        let Some(worker) = &self.worker else {
            let job = self.shared.lock().pending.pop_front();
            return job
                .map(|job| vec![(job.index, sense(&self.suite, &self.world, &job))])
                .unwrap_or_default();
        };
        let mut queue = self.shared.lock();
        while queue.done.is_empty() && !worker.is_finished() {
            queue = self
                .shared
                .sensed
                .wait_timeout(queue, std::time::Duration::from_millis(50))
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
        std::mem::take(&mut queue.done)
    }

    /// Every queued frame not yet taken by [`BackgroundSensing::take_sensed`],
    /// sensed and handed to `each` in index order, a chunk at a time: first
    /// what the background thread sensed, then the rest, sensed on every
    /// core in chunks of [`FINISH_CHUNK`] (so that many frames at most are
    /// held at once, whatever the length of the run).
    /// `progress(done)` follows each chunk with the number of frames sensed
    /// so far by this call. Stops at the first error `each` returns.
    pub fn finish_each<E>(
        mut self,
        mut each: impl FnMut(Vec<(usize, Sensed)>) -> Result<(), E>,
        progress: impl Fn(usize),
    ) -> Result<(), E> {
        let left: Vec<Job> = {
            let mut queue = self.shared.lock();
            queue.closed = true;
            queue.pending.drain(..).collect()
        };
        self.shared.ready.notify_all();
        // The job the thread is on comes before every one left in the queue.
        if let Some(worker) = self.worker.take()
            && let Err(panic) = worker.join()
        {
            std::panic::resume_unwind(panic);
        }
        let background = std::mem::take(&mut self.shared.lock().done);
        let mut done = background.len();
        if !background.is_empty() {
            each(background)?;
            progress(done);
        }
        for chunk in left.chunks(FINISH_CHUNK) {
            let part: Vec<(usize, Sensed)> = chunk
                .par_iter()
                .map(|job| (job.index, sense(&self.suite, &self.world, job)))
                .collect();
            done += part.len();
            each(part)?;
            progress(done);
        }
        Ok(())
    }

    /// Every queued frame, sensed, in index order (indices `0..n` must each
    /// have been pushed once). What the background thread has not started is
    /// sensed here on every core, in chunks of 256, calling `progress(done)`
    /// after each chunk with the number of frames sensed so far.
    pub fn finish(mut self, progress: impl Fn(usize)) -> Vec<Sensed> {
        let left: Vec<Job> = {
            let mut queue = self.shared.lock();
            queue.closed = true;
            queue.pending.drain(..).collect()
        };
        self.shared.ready.notify_all();
        let mut done: Vec<(usize, Sensed)> = Vec::with_capacity(left.len());
        let background = self.shared.lock().done.len();
        for chunk in left.chunks(256) {
            let part: Vec<(usize, Sensed)> = chunk
                .par_iter()
                .map(|job| (job.index, sense(&self.suite, &self.world, job)))
                .collect();
            done.extend(part);
            progress(background + done.len());
        }
        if let Some(worker) = self.worker.take()
            && let Err(panic) = worker.join()
        {
            std::panic::resume_unwind(panic);
        }
        done.append(&mut self.shared.lock().done);
        done.sort_by_key(|(index, _)| *index);
        progress(done.len());
        done.into_iter().map(|(_, captured)| captured).collect()
    }
}

impl Drop for BackgroundSensing {
    /// A run abandoned before [`BackgroundSensing::finish`] (the drive
    /// failed): drop what is queued and let the thread end.
    fn drop(&mut self) {
        {
            let mut queue = self.shared.lock();
            queue.closed = true;
            queue.pending.clear();
        }
        self.shared.ready.notify_all();
        if let Some(worker) = self.worker.take() {
            let _ = worker.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::SensorConfig;

    #[test]
    fn background_frames_are_the_direct_frames_in_order() {
        let world = worlds::builtin::get("duckett-a").expect("built in");
        let suite =
            Arc::new(SensorSuite::of_world(&world, &SensorConfig::default()).expect("builds"));
        let world = Arc::new(world);
        let jobs: Vec<Job> = (0..6)
            .map(|i| Job {
                index: i,
                time: i as f64 * 3.0,
                pose: Pose2::new(1.0 + 0.4 * i as f64, 1.2, 0.3 * i as f64),
                seed: 100 + i as u64,
            })
            .collect();
        let sensing = BackgroundSensing::start(suite.clone(), world.clone());
        for job in &jobs[..4] {
            sensing.push(*job);
        }
        // Let the background thread take some, then queue the rest.
        std::thread::sleep(std::time::Duration::from_millis(20));
        for job in &jobs[4..] {
            sensing.push(*job);
        }
        let reports = Mutex::new(Vec::new());
        let got = sensing.finish(|n| reports.lock().unwrap().push(n));
        assert_eq!(got.len(), 6);
        for (job, captured) in jobs.iter().zip(&got) {
            assert_eq!(*captured, sense(&suite, &world, job), "frame {}", job.index);
        }
        assert_eq!(reports.lock().unwrap().last(), Some(&6));
    }

    #[test]
    fn an_abandoned_run_ends_its_thread() {
        let world = worlds::builtin::get("duckett-a").expect("built in");
        let suite =
            Arc::new(SensorSuite::of_world(&world, &SensorConfig::default()).expect("builds"));
        let sensing = BackgroundSensing::start(suite, Arc::new(world));
        for i in 0..3 {
            sensing.push(Job {
                index: i,
                time: 0.0,
                pose: Pose2::new(1.0, 1.2, 0.0),
                seed: i as u64,
            });
        }
        // Dropping joins the thread: this returns instead of hanging.
        drop(sensing);
    }
}
