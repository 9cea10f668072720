//! The clock: the time authority of a pipeline.
//!
//! It decides when the sim may hand tick `t` to the chain. Headless it lets every tick go at
//! once; paced it lets one go every `100 ms / rtf`; paused it lets none go except the N of a
//! `step N`; stopped, none ever again. The data dependencies of the chain keep the workers in
//! lockstep; the clock only decides how far they may run.
//!
//! The clock lives beside the tick producer (the sim process of each pipeline hosts one), so a
//! pause takes effect exactly at a tick boundary and `step N` advances exactly N ticks with no
//! race between a remote clock and a running sim. It serves `ClockControl` requests from the
//! launcher and `soda ctl` and publishes `ClockState` for anyone.
//!
//! `ClockState::tick` counts the ticks handed to the chain so far (the next tick to publish),
//! so `sim_time_ns = tick × 100 ms` is the simulated time, and the tick advances by exactly N
//! over a `step N` and by N in no less than `N × 100 ms / rtf` when paced.
//!
//! Paced timing: after a mode or rate change at tick `a` (time `t_a`), tick `k ≥ a` may go at
//! `t_a + (k − a + 1) · Δ`, `Δ = tick_seconds / rtf`: each tick lasts one period, the first too.

use soda_shared::msg::{ClockControl, ClockMode, ClockOp, ClockState};
use std::time::{Duration, Instant};

/// What the sim may do with the tick it wants to publish next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Grant {
    /// Publish it now.
    Go,
    /// Wait until this instant (or a control request), then ask again.
    At(Instant),
    /// Wait for a control request (paused).
    Control,
    /// The run is stopped.
    Stop,
}

/// The clock's state machine (pure: time is passed in).
#[derive(Debug, Clone)]
pub struct Clock {
    run_id: u64,
    mode: ClockMode,
    /// Paced rate when not headless; `mode` Headless means rtf ≤ 0 was asked.
    rtf: f32,
    /// The mode `resume` returns to.
    running_mode: ClockMode,
    /// Ticks a `step N` still grants while paused.
    steps_left: u64,
    /// Ticks handed to the chain so far.
    tick: u64,
    tick_seconds: f64,
    /// Pacing anchor: tick `a` and the time it was set.
    anchor: Option<(u64, Instant)>,
}

impl Clock {
    /// A clock that starts paused; the launcher's first request sets the mode.
    pub fn new(run_id: u64, tick_seconds: f64) -> Self {
        Self {
            run_id,
            mode: ClockMode::Paused,
            rtf: 0.0,
            running_mode: ClockMode::Headless,
            steps_left: 0,
            tick: 0,
            tick_seconds,
            anchor: None,
        }
    }

    pub fn mode(&self) -> ClockMode {
        self.mode
    }

    fn set_running(&mut self, rtf: f32, now: Instant) {
        if rtf > 0.0 {
            self.rtf = rtf;
            self.running_mode = ClockMode::Paced;
        } else {
            self.running_mode = ClockMode::Headless;
        }
        if self.mode != ClockMode::Paused {
            self.mode = self.running_mode;
        }
        self.anchor = Some((self.tick, now));
    }

    /// Applies a request; requests for another run are ignored (returns false).
    pub fn apply(&mut self, c: &ClockControl, now: Instant) -> bool {
        if c.run_id != self.run_id || self.mode == ClockMode::Stopped {
            return false;
        }
        let Ok(op) = c.op() else {
            return false;
        };
        match op {
            ClockOp::Pause => {
                self.mode = ClockMode::Paused;
                self.steps_left = 0;
            }
            ClockOp::Resume => {
                self.mode = self.running_mode;
                self.steps_left = 0;
                self.anchor = Some((self.tick, now));
            }
            ClockOp::Step => {
                self.mode = ClockMode::Paused;
                self.steps_left = self.steps_left.saturating_add(c.arg);
            }
            ClockOp::Rtf => self.set_running(c.rtf, now),
            ClockOp::Stop => self.mode = ClockMode::Stopped,
        }
        true
    }

    /// May the next tick go?
    pub(crate) fn grant(&self, now: Instant) -> Grant {
        match self.mode {
            ClockMode::Headless => Grant::Go,
            ClockMode::Stopped => Grant::Stop,
            ClockMode::Paused if self.steps_left > 0 => Grant::Go,
            ClockMode::Paused => Grant::Control,
            ClockMode::Paced => {
                let (a, t_a) = self.anchor.unwrap_or((self.tick, now));
                let period = self.tick_seconds / self.rtf as f64;
                let due = t_a + Duration::from_secs_f64(period * (self.tick - a + 1) as f64);
                if now >= due { Grant::Go } else { Grant::At(due) }
            }
        }
    }

    /// Records that the next tick was handed to the chain.
    pub fn published(&mut self) {
        self.tick += 1;
        if self.mode == ClockMode::Paused {
            self.steps_left = self.steps_left.saturating_sub(1);
        }
    }

    /// Marks the run as over (it ended by itself).
    pub fn stop(&mut self) {
        self.mode = ClockMode::Stopped;
    }

    /// The state to publish.
    pub fn state(&self) -> ClockState {
        let granted = match self.mode {
            ClockMode::Headless => u64::MAX,
            ClockMode::Paused => self.tick + self.steps_left,
            ClockMode::Paced | ClockMode::Stopped => self.tick,
        };
        ClockState {
            run_id: self.run_id,
            granted,
            tick: self.tick,
            sim_time_ns: (self.tick as f64 * self.tick_seconds * 1e9).round() as u64,
            mode: self.mode as u8,
            _pad: [0; 3],
            rtf: if self.running_mode == ClockMode::Paced { self.rtf } else { 0.0 },
        }
    }
}

/// The clock's ports, hosted by the sim process of a pipeline: it reads `ClockControl`
/// requests and publishes `ClockState`.
pub struct ClockPort {
    pub clock: Clock,
    state: iceoryx2::port::publisher::Publisher<crate::ipc::Ipc, ClockState, ()>,
    control: iceoryx2::port::subscriber::Subscriber<crate::ipc::Ipc, ClockControl, ()>,
    wake: iceoryx2::port::listener::Listener<crate::ipc::Ipc>,
    last_published: Option<(Instant, u8)>,
}

/// The timeout to block on the control listener for a wait of `d`, or `None` to only look
/// (`try_wait`). iceoryx2 0.10 sets a timed wait as the socket's receive timeout in whole
/// microseconds, and a timeout of zero there means no timeout at all: a paced tick due in less
/// than a microsecond would block the clock until the next control request, and a request
/// waits for the clock's state first, so the run would hang.
fn listener_timeout(d: Duration) -> Option<Duration> {
    (d >= Duration::from_micros(1)).then_some(d)
}

/// How often a running clock republishes its state (observers read ticks from it).
const STATE_PERIOD: Duration = Duration::from_millis(50);

impl ClockPort {
    pub fn open(
        node: &iceoryx2::node::Node<crate::ipc::Ipc>,
        names: &soda_shared::names::PipelineNames,
        clock: Clock,
    ) -> Result<Self, crate::ipc::IpcError> {
        use crate::ipc::{IpcError, event_service, value_service};
        let port = |s: String, what: String| IpcError::Port { service: s, what };
        let state = value_service::<ClockState>(node, &names.clock(), 1)?
            .publisher_builder()
            .create()
            .map_err(|e| port(names.clock(), format!("{e:?}")))?;
        let control = value_service::<ClockControl>(node, &names.clock_control(), 8)?
            .subscriber_builder()
            .create()
            .map_err(|e| port(names.clock_control(), format!("{e:?}")))?;
        let wake = event_service(node, &names.clock_control())?
            .listener_builder()
            .create()
            .map_err(|e| port(names.clock_control(), format!("{e:?}")))?;
        let mut p = Self { clock, state, control, wake, last_published: None };
        p.publish(Instant::now())?;
        Ok(p)
    }

    /// Applies every pending request.
    fn poll_control(&mut self, now: Instant) -> Result<(), crate::ipc::IpcError> {
        while let Some(c) = self
            .control
            .receive()
            .map_err(|e| crate::ipc::IpcError::Port { service: "clock-control".into(), what: format!("{e:?}") })?
        {
            self.clock.apply(c.payload(), now);
        }
        Ok(())
    }

    /// Publishes the state if the mode changed or a period passed.
    fn publish_if_due(&mut self, now: Instant) -> Result<(), crate::ipc::IpcError> {
        match self.last_published {
            Some((t, m)) if m == self.clock.mode() as u8 && now.duration_since(t) < STATE_PERIOD => Ok(()),
            _ => self.publish(now),
        }
    }

    fn publish(&mut self, now: Instant) -> Result<(), crate::ipc::IpcError> {
        let s = self.clock.state();
        self.state
            .send_copy(s)
            .map_err(|e| crate::ipc::IpcError::Port { service: "clock".into(), what: format!("{e:?}") })?;
        self.last_published = Some((now, s.mode));
        Ok(())
    }

    /// Blocks until the next tick may go (true) or the run is stopped (false). A paused clock
    /// sleeps on its control listener: no CPU. `quit` (a termination signal) stops it too.
    pub(crate) fn wait_for_grant(
        &mut self,
        quit: &std::sync::atomic::AtomicBool,
    ) -> Result<bool, crate::ipc::IpcError> {
        loop {
            let now = Instant::now();
            // Cheap when nothing is pending: one look at the subscriber's queue.
            if self.control.has_samples().unwrap_or(true) {
                self.poll_control(now)?;
            }
            self.publish_if_due(now)?;
            if quit.load(std::sync::atomic::Ordering::Relaxed) {
                return Ok(false);
            }
            let timeout = match self.clock.grant(now) {
                Grant::Go => return Ok(true),
                Grant::Stop => return Ok(false),
                Grant::At(t) => t.saturating_duration_since(now).min(STATE_PERIOD),
                Grant::Control => STATE_PERIOD,
            };
            let waited = match listener_timeout(timeout) {
                Some(t) => self.wake.timed_wait(|_| (), t),
                None => self.wake.try_wait(|_| ()),
            };
            waited.map_err(|e| crate::ipc::IpcError::Port {
                service: "clock-control".into(),
                what: format!("wait: {e:?}"),
            })?;
        }
    }

    /// Records a published tick.
    pub fn published(&mut self) {
        self.clock.published();
    }

    /// Marks the run stopped and publishes it.
    pub fn finish(&mut self) -> Result<(), crate::ipc::IpcError> {
        self.clock.stop();
        self.publish(Instant::now())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn a_wait_shorter_than_a_microsecond_only_looks() {
        assert_eq!(listener_timeout(Duration::ZERO), None);
        assert_eq!(listener_timeout(Duration::from_nanos(999)), None);
        assert_eq!(listener_timeout(Duration::from_micros(1)), Some(Duration::from_micros(1)));
        assert_eq!(listener_timeout(STATE_PERIOD), Some(STATE_PERIOD));
    }

    #[test]
    fn starts_paused_and_step_grants_exactly_n() {
        let t0 = Instant::now();
        let mut c = Clock::new(9, 0.1);
        assert_eq!(c.grant(t0), Grant::Control);
        assert!(c.apply(&ClockControl::new(9, ClockOp::Step, 3, 0.0), t0));
        let mut went = 0;
        while c.grant(t0) == Grant::Go {
            c.published();
            went += 1;
        }
        assert_eq!(went, 3);
        assert_eq!(c.state().tick, 3);
        assert_eq!(c.state().granted, 3);
        assert_eq!(c.grant(t0), Grant::Control);
    }

    #[test]
    fn requests_of_another_run_are_ignored() {
        let t0 = Instant::now();
        let mut c = Clock::new(9, 0.1);
        assert!(!c.apply(&ClockControl::new(8, ClockOp::Resume, 0, 0.0), t0));
        assert_eq!(c.grant(t0), Grant::Control);
    }

    #[test]
    fn headless_goes_and_pause_holds() {
        let t0 = Instant::now();
        let mut c = Clock::new(1, 0.1);
        c.apply(&ClockControl::new(1, ClockOp::Resume, 0, 0.0), t0);
        assert_eq!(c.grant(t0), Grant::Go);
        assert_eq!(c.state().granted, u64::MAX);
        c.apply(&ClockControl::new(1, ClockOp::Pause, 0, 0.0), t0);
        assert_eq!(c.grant(t0), Grant::Control);
        c.apply(&ClockControl::new(1, ClockOp::Stop, 0, 0.0), t0);
        assert_eq!(c.grant(t0), Grant::Stop);
        // Nothing restarts a stopped clock.
        assert!(!c.apply(&ClockControl::new(1, ClockOp::Resume, 0, 0.0), t0));
    }

    #[test]
    fn paced_ticks_last_one_period_each() {
        let t0 = Instant::now();
        let mut c = Clock::new(1, 0.1);
        c.apply(&ClockControl::new(1, ClockOp::Rtf, 0, 2.0), t0);
        // Still paused: setting the rate does not start the run.
        assert_eq!(c.grant(t0), Grant::Control);
        c.apply(&ClockControl::new(1, ClockOp::Resume, 0, 0.0), t0);
        // rtf 2: a period of 50 ms, the first tick included.
        assert_eq!(c.grant(t0), Grant::At(t0 + ms(50)));
        assert_eq!(c.grant(t0 + ms(50)), Grant::Go);
        c.published();
        assert_eq!(c.grant(t0 + ms(60)), Grant::At(t0 + ms(100)));
        c.published();
        c.published();
        // Late ticks go at once: the chain catches up but never runs ahead of the pace.
        assert_eq!(c.grant(t0 + ms(500)), Grant::Go);
        assert_eq!(c.state().rtf, 2.0);
        assert_eq!(c.state().sim_time_ns, 300_000_000);
    }

    #[test]
    fn rtf_zero_means_headless() {
        let t0 = Instant::now();
        let mut c = Clock::new(1, 0.1);
        c.apply(&ClockControl::new(1, ClockOp::Resume, 0, 0.0), t0);
        c.apply(&ClockControl::new(1, ClockOp::Rtf, 0, 1.0), t0);
        assert_eq!(c.mode(), ClockMode::Paced);
        c.apply(&ClockControl::new(1, ClockOp::Rtf, 0, 0.0), t0);
        assert_eq!(c.mode(), ClockMode::Headless);
    }
}
