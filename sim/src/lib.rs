//! The SODA robot's world, as a pure, deterministic library (paper §4.1).
//!
//! A [`Map`] (native TOML or a ROS map_server occupancy grid, both turned into wall
//! segments) and a [`World`] of `S` independent robots in it: differential drive with the
//! paper's motor noise (Eq. 6), a 180-beam laser with two-stage sensor noise, stall on
//! collision, an eight-point compass, goal regions and resets. Same seed, same trials:
//! bit-identical scans. The per-tick path ([`World::step`]) allocates nothing, but for the
//! laser's index on a SLAM grid (`sectors.rs`), which builds a cell's lists the first time a
//! scan is cast from it.
//!
//! Geometry lives in [`geom`] (one home per query); the laser's segment sweep in [`laser`];
//! the drive in [`motion`]; occupancy grids from laser logs in [`import`].

pub mod error;
pub mod geom;
pub mod import;
mod index;
pub mod laser;
pub mod map;
pub mod motion;
pub mod normal;
pub(crate) mod sectors;
pub mod world;

pub use error::{At, MapError, SimError};
pub use geom::Pose2;
pub use map::{Map, Placement, Region};
pub use world::World;
