//! The SODA robot's world, as a pure, deterministic library (DESIGN §4).
