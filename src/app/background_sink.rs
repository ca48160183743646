//! A [`SampleSink`] on a thread of its own, so that writing `trajectory.csv` (formatting 60
//! numbers a sample for a six-joint arm) runs beside the simulation instead of after each
//! step.
//!
//! The samples are copied into batches that go to the writer's thread and come back empty to
//! be refilled (a new batch is made only when none has come back yet), so a run allocates a
//! few batches, not nine vectors a sample. The inner sink sees
//! the same samples in the same order as it would on the simulation's thread, so its output is
//! the same byte for byte. An error of the inner sink stops its thread; the next
//! [`SampleSink::record`] or [`BackgroundSink::finish`] returns that error.

use crate::sim::{Sample, SampleSink};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// Samples per batch: few channel operations per run, little latency at the end.
const BATCH: usize = 64;
/// Full batches in flight before the simulation waits for the writer.
const IN_FLIGHT: usize = 8;

/// Samples filled in order; `used` of them are this batch's.
#[derive(Default)]
struct Batch {
    samples: Vec<Sample>,
    used: usize,
}

/// A sink running `S` on a thread of its own (see the module documentation).
pub struct BackgroundSink<S: SampleSink + Send + 'static> {
    filling: Batch,
    to_writer: Option<SyncSender<Batch>>,
    emptied: Receiver<Batch>,
    writer: Option<JoinHandle<std::io::Result<S>>>,
}

impl<S: SampleSink + Send + 'static> BackgroundSink<S> {
    /// Starts the writer's thread with `inner`.
    ///
    /// # Errors
    /// If the thread cannot be started.
    pub fn new(mut inner: S) -> std::io::Result<Self> {
        let (to_writer, full) = sync_channel::<Batch>(IN_FLIGHT);
        let (to_refill, emptied) = sync_channel::<Batch>(IN_FLIGHT + 2);
        let writer = std::thread::Builder::new()
            .name("trajectory writer".into())
            .spawn(move || {
                for mut batch in full {
                    for x in &batch.samples[..batch.used] {
                        inner.record(x)?;
                    }
                    batch.used = 0;
                    // The simulation may have finished and stopped taking batches back.
                    let _ = to_refill.try_send(batch);
                }
                Ok(inner)
            })?;
        Ok(Self {
            filling: Batch::default(),
            to_writer: Some(to_writer),
            emptied,
            writer: Some(writer),
        })
    }

    /// Hands the batch being filled to the writer and takes an emptied one (or a new one).
    fn send_batch(&mut self) -> std::io::Result<()> {
        // An emptied batch if the writer has one back, else a new one.
        let next = self.emptied.try_recv().unwrap_or_default();
        let full = std::mem::replace(&mut self.filling, next);
        let sent = self.to_writer.as_ref().map(|w| w.send(full));
        match sent {
            Some(Ok(())) => Ok(()),
            // The writer stopped: its error says why.
            _ => Err(self.stop().err().unwrap_or_else(|| {
                std::io::Error::other("the trajectory writer stopped without an error")
            })),
        }
    }

    /// Closes the channel and waits for the writer: the inner sink, or its error.
    fn stop(&mut self) -> std::io::Result<S> {
        self.to_writer = None;
        match self.writer.take() {
            Some(w) => w.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
            None => Err(std::io::Error::other("the trajectory writer has stopped")),
        }
    }

    /// Hands over the last samples, waits for the writer and returns the inner sink (to be
    /// finished by the caller).
    ///
    /// # Errors
    /// The inner sink's error, if it failed on any sample.
    pub fn finish(mut self) -> std::io::Result<S> {
        if self.filling.used > 0 {
            self.send_batch()?;
        }
        self.stop()
    }
}

impl<S: SampleSink + Send + 'static> SampleSink for BackgroundSink<S> {
    fn record(&mut self, x: &Sample) -> std::io::Result<()> {
        let slot = self.filling.used;
        match self.filling.samples.get_mut(slot) {
            Some(copy) => copy.clone_from(x),
            None => self.filling.samples.push(x.clone()),
        }
        self.filling.used += 1;
        if self.filling.used == BATCH {
            self.send_batch()?;
        }
        Ok(())
    }
}

impl<S: SampleSink + Send + 'static> Drop for BackgroundSink<S> {
    /// A sink dropped unfinished (a run that failed) still ends its thread.
    fn drop(&mut self) {
        self.to_writer = None;
        if let Some(w) = self.writer.take() {
            let _ = w.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: usize) -> Sample {
        let x = k as f64;
        Sample::with_offsets(x, 2.0 * x, |o| vec![x + o, -x - o])
    }

    /// Keeps what it is given; fails on the sample at `fail_at`.
    struct Keep {
        kept: Vec<Sample>,
        fail_at: Option<usize>,
    }

    impl SampleSink for Keep {
        fn record(&mut self, x: &Sample) -> std::io::Result<()> {
            if Some(self.kept.len()) == self.fail_at {
                return Err(std::io::Error::new(std::io::ErrorKind::StorageFull, "full"));
            }
            self.kept.push(x.clone());
            Ok(())
        }
    }

    /// Every sample arrives, in order and equal to what was recorded, for counts on both
    /// sides of the batch size and of the batches in flight.
    #[test]
    fn the_inner_sink_gets_every_sample_in_order() {
        for count in [
            0,
            1,
            BATCH - 1,
            BATCH,
            BATCH + 1,
            BATCH * (IN_FLIGHT + 3) + 5,
        ] {
            let mut sink = BackgroundSink::new(Keep {
                kept: Vec::new(),
                fail_at: None,
            })
            .unwrap();
            for k in 0..count {
                sink.record(&sample(k)).unwrap();
            }
            let kept = sink.finish().unwrap().kept;
            assert_eq!(kept.len(), count);
            assert!(
                kept.iter().enumerate().all(|(k, x)| *x == sample(k)),
                "{count}"
            );
        }
    }

    /// A reused copy takes every field of the sample copied into it.
    #[test]
    fn clone_from_copies_every_field() {
        let mut copy = sample(3);
        copy.clone_from(&sample(8));
        assert_eq!(copy, sample(8));
        assert_eq!(sample(5).clone(), sample(5));
    }

    /// The inner sink's error comes back, from a later `record` or from `finish`, with its
    /// kind and message; nothing after it is written.
    #[test]
    fn the_inner_sinks_error_is_returned() {
        for (fail_at, count) in [(0, 3), (5, BATCH * (IN_FLIGHT + 4)), (BATCH, BATCH + 2)] {
            let mut sink = BackgroundSink::new(Keep {
                kept: Vec::new(),
                fail_at: Some(fail_at),
            })
            .unwrap();
            let mut error = None;
            for k in 0..count {
                if let Err(e) = sink.record(&sample(k)) {
                    error = Some(e);
                    break;
                }
            }
            let e = match error {
                Some(e) => e,
                None => sink.finish().err().expect("the error at finish"),
            };
            assert_eq!(e.kind(), std::io::ErrorKind::StorageFull, "{fail_at}");
            assert_eq!(e.to_string(), "full");
        }
    }
}
