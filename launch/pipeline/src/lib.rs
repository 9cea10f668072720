//! The pipeline: one run's processes over iceoryx2 shared memory, kept in lockstep.
//!
//! - [`ipc`]: typed batch senders and receivers, events, the error classes of iceoryx2.
//! - [`clock`]: the clock service that grants ticks (headless, paced, paused, stepped).
//! - [`run`]: the launcher: starts three workers per pipeline, supervises, collects episodes.
//! - [`worker`]: the worker processes (`soda worker`), each one stage of `soda-runner` behind
//!   its ports, and what they share (arguments, logs, lockstep checks).
//! - [`registry`], [`cleanup`]: the live runs on this machine, and what dead ones left behind;
//!   [`progress`]: how far each has got.
//! - [`control`], [`observer`]: requests to a live run's clocks; watching one of its robots.
//! - [`trace`]: per-stage timings of a traced run; [`mod@bench`]: throughput against the floor.
//!
//! What runs in the processes is `soda-runner`'s business: the same libraries in the same
//! order, so a pipeline run and an in-process run give the same bytes (`ARCHITECTURE.md`).

pub mod bench;
pub mod cleanup;
pub mod clock;
pub mod control;
pub mod ipc;
pub mod observer;
pub mod progress;
pub mod registry;
pub mod run;
pub mod trace;
pub mod worker;
