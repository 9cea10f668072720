//! SODA's perception, as a pure, deterministic library (DESIGN §5).
