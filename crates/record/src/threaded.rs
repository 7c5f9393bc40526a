//! A recorder on a thread of its own: the run hands each call over a bounded channel and goes
//! on with its next tick, while the thread encodes and writes (the MCAP chunks' compression,
//! rerun's logging). On a machine with a second core the recording then costs the run little
//! more than building its samples.
//!
//! What the inner recorder does is unchanged: the same calls, in the same order, so the same
//! files. Two things differ from calling it directly:
//!
//! - **Errors arrive late.** A call returns as soon as it is queued. The first error the inner
//!   recorder returns is kept and returned by a later call (every call checks), at the latest
//!   by [`Recorder::finish`], which waits for the thread to have done everything. Nothing is dropped on an error: the inner recorder gets every call, as a
//!   run gives them, and decides itself what it can still write.
//! - **Back-pressure, not loss.** Calls go over in batches of [`BATCH`], and the channel holds
//!   [`QUEUE`] batches; a run that produces samples faster than the thread writes them waits
//!   for room.
//!
//! Dropping it without [`Recorder::finish`] closes the channel and joins the thread, which
//! drops the inner recorder after its last call (its own `Drop` closes its files).

use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;

use crate::{EventRecord, RecordError, Recorder, RunHeader, RunSummary, TickSample};

/// How many batches of calls may wait for the thread.
pub const QUEUE: usize = 64;
/// Calls sent to the thread together: waking it costs a system call, which once per logged
/// tick was most of what recording left on the run's thread.
pub const BATCH: usize = 16;

/// One call of the [`Recorder`] interface, moved to the thread.
enum Call {
    Begin(Box<RunHeader>),
    Event(Box<EventRecord>),
    Tick(Box<TickSample>),
    Finish(Box<RunSummary>, SyncSender<Result<(), RecordError>>),
}

/// A [`Recorder`] that runs another on its own thread (see the module's documentation).
pub struct Threaded {
    calls: Option<SyncSender<Vec<Call>>>,
    /// Calls not yet sent.
    batch: Vec<Call>,
    worker: Option<JoinHandle<()>>,
    /// The inner recorder's first error not yet returned by a call.
    error: Arc<Mutex<Option<RecordError>>>,
}

impl std::fmt::Debug for Threaded {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Threaded")
            .field("running", &self.calls.is_some())
            .finish_non_exhaustive()
    }
}

impl Threaded {
    /// Starts the thread `recorder` runs on.
    pub fn spawn(recorder: impl Recorder + Send + 'static) -> Result<Threaded, RecordError> {
        let (calls, queue) = sync_channel(QUEUE);
        let error = Arc::new(Mutex::new(None));
        let kept = Arc::clone(&error);
        let worker = std::thread::Builder::new()
            .name("taskgram-recorder".into())
            .spawn(move || serve(recorder, &queue, &kept))
            .map_err(|e| stopped(format!("cannot start the recording thread: {e}")))?;
        Ok(Threaded {
            calls: Some(calls),
            batch: Vec::with_capacity(BATCH),
            worker: Some(worker),
            error,
        })
    }

    /// Queues `call`, sending the batch when it is full or `now`; returns the inner
    /// recorder's first error not yet returned, if any.
    fn send(&mut self, call: Call, now: bool) -> Result<(), RecordError> {
        let Some(calls) = &self.calls else {
            return Err(stopped("the recording is already finished".into()));
        };
        self.batch.push(call);
        if (now || self.batch.len() >= BATCH)
            && calls
                .send(std::mem::replace(
                    &mut self.batch,
                    Vec::with_capacity(BATCH),
                ))
                .is_err()
        {
            return Err(self
                .take_error()
                .unwrap_or_else(|| stopped("the recording thread stopped (it panicked)".into())));
        }
        self.take_error().map_or(Ok(()), Err)
    }

    fn take_error(&self) -> Option<RecordError> {
        self.error
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
    }

    /// Sends what is left, closes the channel and waits for the thread.
    fn join(&mut self) {
        if let Some(calls) = self.calls.take()
            && !self.batch.is_empty()
        {
            let _ = calls.send(std::mem::take(&mut self.batch));
        }
        if let Some(worker) = self.worker.take() {
            let _ = worker.join();
        }
    }
}

/// The thread: every call on `recorder`, in order, until the channel closes or the run
/// finishes; the first error kept in `error`.
fn serve(
    mut recorder: impl Recorder,
    queue: &Receiver<Vec<Call>>,
    error: &Mutex<Option<RecordError>>,
) {
    let keep = |r: Result<(), RecordError>| {
        if let Err(e) = r {
            error
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .get_or_insert(e);
        }
    };
    while let Ok(batch) = queue.recv() {
        for call in batch {
            match call {
                Call::Begin(header) => keep(recorder.begin(&header)),
                Call::Event(event) => keep(recorder.event(&event)),
                Call::Tick(sample) => keep(recorder.tick_owned(*sample)),
                Call::Finish(summary, reply) => {
                    let finished = recorder.finish(&summary);
                    // An earlier error comes first: it is the one the run has not seen.
                    let earlier = error.lock().unwrap_or_else(PoisonError::into_inner).take();
                    let _ = reply.send(earlier.map_or(finished, Err));
                    return;
                }
            }
        }
    }
}

fn stopped(message: String) -> RecordError {
    RecordError::Write {
        path: "(recording thread)".into(),
        message,
    }
}

impl Recorder for Threaded {
    fn begin(&mut self, header: &RunHeader) -> Result<(), RecordError> {
        self.send(Call::Begin(Box::new(header.clone())), false)
    }

    fn event(&mut self, event: &EventRecord) -> Result<(), RecordError> {
        self.send(Call::Event(Box::new(event.clone())), false)
    }

    fn tick(&mut self, sample: &TickSample) -> Result<(), RecordError> {
        self.tick_owned(sample.clone())
    }

    fn tick_owned(&mut self, sample: TickSample) -> Result<(), RecordError> {
        self.send(Call::Tick(Box::new(sample)), false)
    }

    /// Waits for the thread to have made every call and finished the inner recorder. A
    /// second call does nothing, as the sinks' own.
    fn finish(&mut self, summary: &RunSummary) -> Result<(), RecordError> {
        if self.calls.is_none() {
            return Ok(());
        }
        let (reply, answer) = sync_channel(1);
        let sent = self.send(Call::Finish(Box::new(summary.clone()), reply), true);
        let finished = answer.recv().unwrap_or_else(|_| {
            Err(self.take_error().unwrap_or_else(|| {
                stopped("the recording thread stopped before finishing (it panicked)".into())
            }))
        });
        self.join();
        // An error the queueing returned was the inner recorder's, and came first.
        sent.and(finished)
    }
}

impl Drop for Threaded {
    fn drop(&mut self) {
        self.join();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic;

    /// Remembers every call, in order, and fails the calls it is told to.
    #[derive(Default)]
    struct Log {
        calls: Arc<Mutex<Vec<String>>>,
        fail_tick: Option<u64>,
        fail_finish: bool,
        /// Names the recorder in its errors.
        name: &'static str,
    }

    impl Recorder for Log {
        fn begin(&mut self, _: &RunHeader) -> Result<(), RecordError> {
            self.calls.lock().unwrap().push("begin".into());
            Ok(())
        }
        fn event(&mut self, e: &EventRecord) -> Result<(), RecordError> {
            self.calls
                .lock()
                .unwrap()
                .push(format!("event {}", e.label));
            Ok(())
        }
        fn tick(&mut self, s: &TickSample) -> Result<(), RecordError> {
            self.calls.lock().unwrap().push(format!("tick {}", s.tick));
            if self.fail_tick == Some(s.tick) {
                return Err(stopped(format!("tick {} failed", s.tick)));
            }
            Ok(())
        }
        fn finish(&mut self, s: &RunSummary) -> Result<(), RecordError> {
            self.calls
                .lock()
                .unwrap()
                .push(format!("finish {}", s.outcome));
            if self.fail_finish {
                return Err(stopped(format!("{} finish failed", self.name)));
            }
            Ok(())
        }
    }

    const DT: f64 = 0.001;

    /// A whole synthetic run, every tick logged: each call's result.
    fn run(recorder: &mut dyn Recorder, ticks: u64) -> Vec<Result<(), RecordError>> {
        let mut results = vec![recorder.begin(&synthetic::header(DT))];
        for tick in 0..ticks {
            for e in synthetic::events(tick, DT) {
                results.push(recorder.event(&e));
            }
            results.push(recorder.tick_owned(synthetic::sample(tick, DT)));
        }
        results.push(recorder.finish(&synthetic::summary(ticks, DT)));
        results
    }

    #[test]
    fn the_inner_recorder_gets_every_call_in_order() {
        let direct = Log::default();
        let direct_calls = Arc::clone(&direct.calls);
        let mut direct = direct;
        run(&mut direct, 50);
        let inner = Log::default();
        let calls = Arc::clone(&inner.calls);
        let mut threaded = Threaded::spawn(inner).unwrap();
        let results = run(&mut threaded, 50);
        assert!(results.iter().all(Result::is_ok));
        assert_eq!(*calls.lock().unwrap(), *direct_calls.lock().unwrap());
        assert!(calls.lock().unwrap().last().unwrap().starts_with("finish"));
    }

    #[test]
    fn an_error_reaches_a_later_call_or_finish_and_nothing_is_dropped() {
        let inner = Log {
            fail_tick: Some(10),
            ..Log::default()
        };
        let calls = Arc::clone(&inner.calls);
        let mut threaded = Threaded::spawn(inner).unwrap();
        let results = run(&mut threaded, 30);
        let errors: Vec<String> = results
            .iter()
            .filter_map(|r| r.as_ref().err().map(ToString::to_string))
            .collect();
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(errors[0].contains("tick 10 failed"), "{errors:?}");
        // Every tick after the failing one still reached the recorder, and it finished.
        let calls = calls.lock().unwrap();
        assert_eq!(calls.iter().filter(|c| c.starts_with("tick")).count(), 30);
        assert!(calls.last().unwrap().starts_with("finish"));
    }

    #[test]
    fn finish_returns_the_inner_finish_error() {
        let inner = Log {
            fail_finish: true,
            ..Log::default()
        };
        let mut threaded = Threaded::spawn(inner).unwrap();
        let results = run(&mut threaded, 5);
        let last = results.last().unwrap().as_ref().unwrap_err().to_string();
        assert!(last.contains("finish failed"), "{last}");
        // After finish the recording is closed: a tick is refused, a second finish is a no-op.
        assert!(threaded.tick_owned(synthetic::sample(5, DT)).is_err());
        assert!(threaded.finish(&synthetic::summary(5, DT)).is_ok());
    }

    #[test]
    fn a_fanout_finishes_every_sink_and_returns_the_first_error_in_sink_order() {
        let failing = Log {
            fail_finish: true,
            name: "first",
            ..Log::default()
        };
        let (first, second) = (Arc::clone(&failing.calls), Arc::new(Mutex::new(Vec::new())));
        let good = Log {
            calls: Arc::clone(&second),
            ..Log::default()
        };
        let also_failing = Log {
            fail_finish: true,
            name: "third",
            ..Log::default()
        };
        let mut fan = crate::Fanout::default();
        fan.sinks.push(Box::new(failing));
        fan.sinks.push(Box::new(good));
        fan.sinks.push(Box::new(also_failing));
        let err = fan.finish(&synthetic::summary(1, DT)).unwrap_err();
        assert!(err.to_string().contains("first finish failed"), "{err}");
        for calls in [first, second] {
            assert_eq!(*calls.lock().unwrap(), ["finish failure"]);
        }
    }

    #[test]
    fn dropping_it_unfinished_lets_the_inner_recorder_see_every_call() {
        let inner = Log::default();
        let calls = Arc::clone(&inner.calls);
        let mut threaded = Threaded::spawn(inner).unwrap();
        for tick in 0..20 {
            threaded.tick_owned(synthetic::sample(tick, DT)).unwrap();
        }
        drop(threaded);
        assert_eq!(calls.lock().unwrap().len(), 20);
    }
}
