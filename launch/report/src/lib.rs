//! What runs become for people to read: statistics, figures and map drawings.
//!
//! - [`stats`]: means, standard errors, learning curves, the separations the summaries quote.
//! - [`plot`]: the figures (learning curves, bar charts, polar prototypes, maps with routes),
//!   each written as an SVG and a PNG of the same picture.
//! - [`draw`]: a map drawn to scale into any plotters area, the one home of map drawing.
//!
//! Pure functions of their inputs: nothing here runs a robot or reads a results file.

pub mod draw;
pub mod plot;
pub mod stats;
