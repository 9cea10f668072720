//! SODA's learning agents, as a pure, deterministic library (DESIGN §6).
