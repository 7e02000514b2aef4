//! Waiting for the next message of a lockstep without spinning. A node takes from its
//! subscription until it is empty, then blocks on the subscription's readiness (the
//! DataReader is a mio event source) until a message arrives or the wait is over.
//! A hop of the lockstep then costs the wake-up, not half a fixed sleep, and a waiting
//! node takes no CPU from the two cores the loop's four processes share: measured,
//! fixed sleeps of 20 us (spinning) and of 1 ms both made the main job's revolutions
//! slower than 500 us did; blocking is faster than all three (README, "Speed").

use ros2_client::dds::rustdds::mio1::{event::Source, Events, Interest, Poll, Token};
use std::time::Duration;

/// Blocks until a subscription may have data: wait only after a `take` came back
/// empty (readiness is signalled per arrival, not held).
pub struct Wakeup {
    poll: Option<Poll>,
    events: Events,
}

impl Wakeup {
    /// Wake-ups for `source`. Where the poller cannot be made, `wait` falls back to a
    /// 500 us sleep.
    pub fn new<S: Source + ?Sized>(source: &mut S) -> Wakeup {
        let poll = Poll::new().ok().and_then(|p| {
            p.registry()
                .register(source, Token(0), Interest::READABLE)
                .ok()
                .map(|()| p)
        });
        Wakeup {
            poll,
            events: Events::with_capacity(4),
        }
    }

    /// Block until the source signals data or `timeout` passes.
    pub fn wait(&mut self, timeout: Duration) {
        match &mut self.poll {
            Some(p) => {
                if p.poll(&mut self.events, Some(timeout)).is_err() {
                    std::thread::sleep(timeout.min(Duration::from_micros(500)));
                }
            }
            None => std::thread::sleep(timeout.min(Duration::from_micros(500))),
        }
    }
}
