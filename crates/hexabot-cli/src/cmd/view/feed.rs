//! The live view's feed: the latest frame, published by the engine's thread and read by
//! each stream's connection thread.
//!
//! A one-slot broadcast. Publishing swaps the frame under a lock held for the swap only
//! and never waits on a reader, so a client that never reads (or reads slowly) cannot
//! slow the engine or another client: a slow reader skips to the latest frame. At most
//! [`MAX_STREAMS`] readers at once; the next are refused.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// Streams open at once (a page opens one; a few tabs and a test's extra clients fit).
pub const MAX_STREAMS: usize = 8;

/// The latest frame and its number (0: none yet).
pub struct Feed {
    latest: Mutex<(u64, Arc<str>)>,
    changed: Condvar,
    readers: AtomicUsize,
}

impl Feed {
    /// An empty feed.
    pub fn new() -> Arc<Self> {
        Arc::new(Feed {
            latest: Mutex::new((0, Arc::from(""))),
            changed: Condvar::new(),
            readers: AtomicUsize::new(0),
        })
    }

    /// Replace the frame and wake the readers.
    pub fn publish(&self, frame: String) {
        {
            let mut latest = self.latest.lock().unwrap_or_else(|e| e.into_inner());
            latest.0 += 1;
            latest.1 = Arc::from(frame);
        }
        self.changed.notify_all();
    }

    /// A reader, or `None` when [`MAX_STREAMS`] are open.
    pub fn subscribe(self: &Arc<Self>) -> Option<Subscription> {
        if self.readers.fetch_add(1, Ordering::SeqCst) >= MAX_STREAMS {
            self.readers.fetch_sub(1, Ordering::SeqCst);
            return None;
        }
        Some(Subscription {
            feed: self.clone(),
            seen: 0,
        })
    }
}

/// One reader of the feed; its place is given back when dropped.
pub struct Subscription {
    feed: Arc<Feed>,
    seen: u64,
}

impl std::fmt::Debug for Subscription {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Subscription(seen {})", self.seen)
    }
}

impl Subscription {
    /// The next frame not yet read (the latest one), waiting at most `wait`; `None` when
    /// none came.
    pub fn next(&mut self, wait: Duration) -> Option<Arc<str>> {
        let guard = self.feed.latest.lock().unwrap_or_else(|e| e.into_inner());
        let seen = self.seen;
        let (latest, _) = self
            .feed
            .changed
            .wait_timeout_while(guard, wait, |l| l.0 == seen)
            .unwrap_or_else(|e| e.into_inner());
        if latest.0 == seen {
            return None;
        }
        self.seen = latest.0;
        Some(latest.1.clone())
    }
}

impl Drop for Subscription {
    fn drop(&mut self) {
        self.feed.readers.fetch_sub(1, Ordering::SeqCst);
    }
}

#[cfg(test)]
mod tests {
    use super::{Feed, MAX_STREAMS};
    use std::time::Duration;

    #[test]
    fn a_reader_gets_the_latest_frame_and_readers_are_capped() {
        let feed = Feed::new();
        let mut a = feed.subscribe().unwrap();
        assert!(a.next(Duration::from_millis(1)).is_none());
        feed.publish("1".into());
        feed.publish("2".into());
        assert_eq!(&*a.next(Duration::from_millis(1)).unwrap(), "2"); // skipped to the latest
        assert!(a.next(Duration::from_millis(1)).is_none());
        let more: Vec<_> = (1..MAX_STREAMS).map(|_| feed.subscribe().unwrap()).collect();
        assert!(feed.subscribe().is_none());
        drop(more);
        assert!(feed.subscribe().is_some());
    }
}
