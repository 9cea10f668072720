//! The transport: iceoryx2 services of one pipeline, opened the same way by every process.
//!
//! Each data service carries one sample per tick: a [`BatchHeader`] user header and a slice of
//! S records. Each is paired with an event service for wake-ups. Receivers wait adaptively:
//! they spin on `has_samples` (yielding) for a bounded time, then block on the listener, so a
//! fast chain runs at spin latency and an idle or paused one costs no CPU.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenOrCreateError;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;
use soda_shared::msg::BatchHeader;
use soda_shared::names::PipelineNames;
use std::fmt::Debug;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

pub type Ipc = ipc::Service;

/// The event ids of the paired event services.
pub mod event {
    use iceoryx2::prelude::EventId;
    /// A sample was published.
    pub const DATA: EventId = EventId::new(0);
    /// No more samples will follow: the run is over (sent downstream by the sim and
    /// perception; by the agent to the sim when every slot is done).
    pub const STOP: EventId = EventId::new(1);
    /// The run was stopped before it finished (a signal or `soda ctl stop`): no more samples,
    /// and nothing is to be saved as if the run were complete.
    pub const ABORT: EventId = EventId::new(2);
}

/// Most observers that can attach to one pipeline at a time.
pub const MAX_OBSERVERS: usize = 8;
/// Buffer of each episodes subscriber, in samples (one sample holds a tick's finished episodes).
const EPISODE_BUFFER: usize = 256;

/// Something went wrong with a service; says which and why.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    #[error(
        "service `{service}` was created with a different message layout ({what}): a process built from another version of soda is running, or one of its binaries is stale; rebuild all with `cargo build` and run again"
    )]
    Layout { service: String, what: String },
    #[error("service `{service}`: {what}")]
    Service { service: String, what: String },
    #[error("iceoryx2 node `{node}`: {what}")]
    Node { node: String, what: String },
    #[error("port on `{service}`: {what}")]
    Port { service: String, what: String },
    #[error("{stage}: the peer stopped without sending tick {tick}")]
    Stopped { stage: &'static str, tick: u64 },
    #[error("{stage}: interrupted by a termination signal")]
    Terminated { stage: &'static str },
}

impl IpcError {
    /// A port of `service` that failed at `what` (creating a subscriber, receiving…), with
    /// iceoryx2's reason.
    pub(crate) fn port(service: &str, what: &str, e: impl std::fmt::Debug) -> Self {
        Self::Port { service: service.to_owned(), what: format!("{what}: {e:?}") }
    }
}

/// The iceoryx2 config of one pipeline's domain.
pub(crate) fn domain_config(names: &PipelineNames) -> Config {
    // The built-in defaults, not a config file: every process of a run must agree.
    let mut c = Config::default();
    c.global.prefix = FileName::new(names.domain_prefix().as_bytes()).expect("domain prefixes are valid file names");
    c
}

/// Creates a node in a pipeline's domain. Signals are ours to handle ([`signals`]).
pub fn node(names: &PipelineNames, name: &str) -> Result<Node<Ipc>, IpcError> {
    let err = |what: String| IpcError::Node { node: name.to_owned(), what };
    NodeBuilder::new()
        .name(&NodeName::new(name).map_err(|e| err(format!("{e:?}")))?)
        .config(&domain_config(names))
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
        .map_err(|e| err(format!("{e:?}")))
}

fn service_name(name: &str) -> Result<ServiceName, IpcError> {
    ServiceName::new(name).map_err(|e| IpcError::Service { service: name.to_owned(), what: format!("bad name: {e:?}") })
}

fn open_error(service: &str, e: PublishSubscribeOpenOrCreateError) -> IpcError {
    use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError as Open;
    match e {
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(Open::IncompatibleTypes) => IpcError::Layout {
            service: service.to_owned(),
            what: "payload or header type name, size or alignment differ".into(),
        },
        other => IpcError::Service { service: service.to_owned(), what: format!("{other:?}") },
    }
}

/// A per-tick batch service (`[T]` with a [`BatchHeader`]): scans, features, commands, poses.
/// Safe overflow is on, so observers with small buffers can never block the publisher; the
/// chain itself never overflows, since lockstep keeps at most one sample in flight.
pub fn batch_service<T: Debug + ZeroCopySend + 'static>(
    node: &Node<Ipc>,
    name: &str,
) -> Result<PubSubFactory<Ipc, [T], BatchHeader>, IpcError> {
    node.service_builder(&service_name(name)?)
        .publish_subscribe::<[T]>()
        .user_header::<BatchHeader>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(2)
        .max_publishers(1)
        .max_subscribers(2 + MAX_OBSERVERS)
        .max_nodes(4 + MAX_OBSERVERS)
        .history_size(0)
        .open_or_create()
        .map_err(|e| open_error(name, e))
}

/// The finished-episode service: no record may ever be lost, so overflow is off and a full
/// subscriber buffer makes the agent wait (only the launcher subscribes).
pub(crate) fn episode_service<T: Debug + ZeroCopySend + 'static>(
    node: &Node<Ipc>,
    name: &str,
) -> Result<PubSubFactory<Ipc, [T], BatchHeader>, IpcError> {
    node.service_builder(&service_name(name)?)
        .publish_subscribe::<[T]>()
        .user_header::<BatchHeader>()
        .enable_safe_overflow(false)
        .subscriber_max_buffer_size(EPISODE_BUFFER)
        .max_publishers(1)
        .max_subscribers(1)
        .max_nodes(4)
        .history_size(0)
        .open_or_create()
        .map_err(|e| open_error(name, e))
}

/// A single-value service (clock state, clock control): newest wins, nobody ever waits.
pub(crate) fn value_service<T: Debug + ZeroCopySend + 'static>(
    node: &Node<Ipc>,
    name: &str,
    publishers: usize,
) -> Result<PubSubFactory<Ipc, T, ()>, IpcError> {
    node.service_builder(&service_name(name)?)
        .publish_subscribe::<T>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(16)
        .history_size(1)
        .max_publishers(publishers)
        .max_subscribers(4 + MAX_OBSERVERS)
        .max_nodes(6 + MAX_OBSERVERS)
        .open_or_create()
        .map_err(|e| open_error(name, e))
}

/// The event service paired with data service `data`.
pub(crate) fn event_service(
    node: &Node<Ipc>,
    data: &str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<Ipc>, IpcError> {
    let name = PipelineNames::event_of(data);
    node.service_builder(&service_name(&name)?)
        .event()
        .max_notifiers(8)
        .max_listeners(4 + MAX_OBSERVERS)
        .max_nodes(8 + MAX_OBSERVERS)
        .event_id_max_value(8)
        .open_or_create()
        .map_err(|e| IpcError::Service { service: name, what: format!("{e:?}") })
}

/// The sending end of a batch stream: a publisher and its notifier.
pub struct Sender<T: Debug + ZeroCopySend + 'static> {
    pub service: String,
    pub publisher: Publisher<Ipc, [T], BatchHeader>,
    pub notifier: Notifier<Ipc>,
}

impl<T: Debug + ZeroCopySend + Copy + Default + 'static> Sender<T> {
    /// Opens the sending end of the batch service `name` for slices of up to `slots` records.
    pub fn batch(node: &Node<Ipc>, name: &str, slots: usize) -> Result<Self, IpcError> {
        let svc = batch_service::<T>(node, name)?;
        Self::from_factory(node, name, &svc, slots)
    }

    /// Opens the sending end of the episode service.
    pub fn episodes(node: &Node<Ipc>, name: &str, slots: usize) -> Result<Self, IpcError> {
        let svc = episode_service::<T>(node, name)?;
        Self::from_factory(node, name, &svc, slots)
    }

    fn from_factory(
        node: &Node<Ipc>,
        name: &str,
        svc: &PubSubFactory<Ipc, [T], BatchHeader>,
        slots: usize,
    ) -> Result<Self, IpcError> {
        let port = |what: String| IpcError::Port { service: name.to_owned(), what };
        let publisher = svc
            .publisher_builder()
            .initial_max_slice_len(slots)
            .allocation_strategy(AllocationStrategy::Static)
            .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
            .create()
            .map_err(|e| port(format!("{e:?}")))?;
        let notifier = event_service(node, name)?.notifier_builder().create().map_err(|e| port(format!("{e:?}")))?;
        Ok(Self { service: name.to_owned(), publisher, notifier })
    }

    /// Publishes one batch: `fill` writes the `n` records in place, then the sample is sent and
    /// listeners are woken.
    pub(crate) fn send_with(&self, header: BatchHeader, n: usize, fill: impl FnOnce(&mut [T])) -> Result<(), IpcError> {
        let port = |what: String| IpcError::Port { service: self.service.clone(), what };
        let mut sample = self.publisher.loan_slice(n).map_err(|e| port(format!("loan: {e:?}")))?;
        *sample.user_header_mut() = header;
        fill(sample.payload_mut());
        sample.send().map_err(|e| port(format!("send: {e:?}")))?;
        self.notify(event::DATA)
    }

    /// Wakes listeners with `id`.
    pub(crate) fn notify(&self, id: EventId) -> Result<(), IpcError> {
        self.notifier
            .notify_with_custom_event_id(id)
            .map(|_| ())
            .map_err(|e| IpcError::Port { service: self.service.clone(), what: format!("notify: {e:?}") })
    }
}

/// What a wait ended with.
pub enum Received<S> {
    Sample(S),
    /// The upstream said no more samples will come; `complete` unless the run was aborted.
    Stop {
        complete: bool,
    },
}

/// How long receivers spin before they block: long enough to cover a fast peer's turn, short
/// enough that a slow or idle peer costs little.
pub const DEFAULT_SPIN: Duration = Duration::from_micros(50);
/// How often a blocked receiver wakes to check for a termination signal.
const BLOCK_SLICE: Duration = Duration::from_millis(50);

/// The receiving end of a batch stream: a subscriber and its listener, with adaptive waiting.
pub struct Receiver<T: Debug + ZeroCopySend + 'static> {
    pub service: String,
    pub subscriber: Subscriber<Ipc, [T], BatchHeader>,
    pub listener: Listener<Ipc>,
    spin: Duration,
    stopped: bool,
    aborted: bool,
}

impl<T: Debug + ZeroCopySend + 'static> Receiver<T> {
    /// Opens the receiving end of the batch service `name`.
    pub fn batch(node: &Node<Ipc>, name: &str, buffer: usize) -> Result<Self, IpcError> {
        let svc = batch_service::<T>(node, name)?;
        Self::from_factory(node, name, &svc, buffer)
    }

    /// Opens the receiving end of the episode service.
    pub fn episodes(node: &Node<Ipc>, name: &str) -> Result<Self, IpcError> {
        let svc = episode_service::<T>(node, name)?;
        Self::from_factory(node, name, &svc, EPISODE_BUFFER)
    }

    fn from_factory(
        node: &Node<Ipc>,
        name: &str,
        svc: &PubSubFactory<Ipc, [T], BatchHeader>,
        buffer: usize,
    ) -> Result<Self, IpcError> {
        let port = |what: String| IpcError::Port { service: name.to_owned(), what };
        let subscriber = svc.subscriber_builder().buffer_size(buffer).create().map_err(|e| port(format!("{e:?}")))?;
        let listener = event_service(node, name)?.listener_builder().create().map_err(|e| port(format!("{e:?}")))?;
        Ok(Self { service: name.to_owned(), subscriber, listener, spin: DEFAULT_SPIN, stopped: false, aborted: false })
    }

    /// Sets how long [`Self::wait`] spins before blocking (0: always block at once).
    pub fn with_spin(mut self, spin: Duration) -> Self {
        self.spin = spin;
        self
    }

    /// Takes a sample if one is there.
    pub(crate) fn try_receive(&self) -> Result<Option<Sample<Ipc, [T], BatchHeader>>, IpcError> {
        self.subscriber
            .receive()
            .map_err(|e| IpcError::Port { service: self.service.clone(), what: format!("receive: {e:?}") })
    }

    fn drain_events(&mut self, blocking: Option<Duration>) -> Result<(), IpcError> {
        let (mut stop, mut abort) = (false, false);
        let cb = |a: EventActivation| {
            stop |= a.id == event::STOP;
            abort |= a.id == event::ABORT;
        };
        let r = match blocking {
            None => self.listener.try_wait(cb),
            Some(t) => self.listener.timed_wait(cb, t),
        };
        r.map_err(|e| IpcError::Port { service: self.service.clone(), what: format!("wait: {e:?}") })?;
        self.stopped |= stop | abort;
        self.aborted |= abort;
        Ok(())
    }

    /// Waits for the next sample, or for the upstream's stop. Spins (yielding) for the spin
    /// time, then blocks on the listener; returns `Terminated` once `quit` is set.
    pub fn wait(
        &mut self,
        stage: &'static str,
        quit: &AtomicBool,
    ) -> Result<Received<Sample<Ipc, [T], BatchHeader>>, IpcError> {
        let start = Instant::now();
        loop {
            if let Some(s) = self.try_receive()? {
                return Ok(Received::Sample(s));
            }
            if self.stopped {
                return Ok(Received::Stop { complete: !self.aborted });
            }
            if quit.load(Ordering::Relaxed) {
                return Err(IpcError::Terminated { stage });
            }
            if start.elapsed() < self.spin {
                std::thread::yield_now();
                continue;
            }
            // Events that arrived while spinning would wake the wait at once: consume them first.
            self.drain_events(None)?;
            if let Some(s) = self.try_receive()? {
                return Ok(Received::Sample(s));
            }
            if self.stopped {
                return Ok(Received::Stop { complete: !self.aborted });
            }
            self.drain_events(Some(BLOCK_SLICE))?;
        }
    }

    /// True once the upstream sent STOP (seen by an earlier wait).
    pub fn stopped(&self) -> bool {
        self.stopped
    }
}

/// Termination signals (SIGINT, SIGTERM) as a flag the loops poll: workers finish their tick,
/// drop their ports cleanly (so no shared memory is left behind) and exit.
pub mod signals {
    use std::sync::atomic::{AtomicBool, Ordering};

    pub static QUIT: AtomicBool = AtomicBool::new(false);

    extern "C" fn on_signal(_: libc::c_int) {
        QUIT.store(true, Ordering::Relaxed);
    }

    /// Installs the handler for SIGINT and SIGTERM and returns the flag it sets.
    pub fn install() -> &'static AtomicBool {
        // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
        unsafe {
            let mut sa: libc::sigaction = std::mem::zeroed();
            sa.sa_sigaction = on_signal as *const () as usize;
            libc::sigemptyset(&mut sa.sa_mask);
            sa.sa_flags = 0;
            libc::sigaction(libc::SIGINT, &sa, std::ptr::null_mut());
            libc::sigaction(libc::SIGTERM, &sa, std::ptr::null_mut());
        }
        &QUIT
    }

    pub fn requested() -> bool {
        QUIT.load(Ordering::Relaxed)
    }
}

/// Checks a received batch header against this run and the tick expected next.
pub(crate) fn check_header(
    stage: &'static str,
    h: &BatchHeader,
    run_id: u64,
    tick: u64,
    slots: usize,
) -> Result<(), soda_shared::LockstepError> {
    use soda_shared::LockstepError;
    LockstepError::check_run(stage, run_id, h.run_id)?;
    LockstepError::check_tick(stage, tick, h.tick)?;
    if h.slots as usize != slots {
        return Err(LockstepError::Slots { stage, expected: slots as u32, got: h.slots });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_shared::names::RunId;

    #[test]
    fn header_checks_name_the_fault() {
        let h = BatchHeader { run_id: 5, tick: 3, pipeline: 0, slots: 4 };
        check_header("agent", &h, 5, 3, 4).unwrap();
        assert!(check_header("agent", &h, 6, 3, 4).unwrap_err().to_string().contains("foreign"));
        assert!(check_header("agent", &h, 5, 4, 4).unwrap_err().to_string().contains("duplicated"));
        assert!(check_header("agent", &h, 5, 2, 4).unwrap_err().to_string().contains("missing"));
        assert!(check_header("agent", &h, 5, 3, 8).unwrap_err().to_string().contains("--slots"));
    }

    #[test]
    fn domain_prefix_reaches_the_config() {
        let names = PipelineNames::new(RunId(0x1234), 1);
        let c = domain_config(&names);
        assert_eq!(c.global.prefix.to_string(), names.domain_prefix());
    }
}
