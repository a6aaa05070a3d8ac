//! # omaco-repro
//!
//! The reproduction of the paper's figures and tables. [`figures`] holds the drawing code
//! shared with the `omaco plot` command: every figure is drawn once, generically over the
//! plotters backend, into an SVG and a PNG that show the same picture.

pub mod figures;
pub mod generate;
pub mod paper;
pub mod quality;
pub mod reproduce;
pub mod runs;
pub mod stats;
pub mod table;
