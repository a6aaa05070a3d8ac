//! # omaco-cli
//!
//! The `omaco` command (`src/main.rs`, user guide `docs/cli.md`) and the pieces of it that
//! other programs and the tests use without running it:
//!
//! - [`geo`]: local metres to latitude/longitude around an origin (equirectangular), with
//!   its error bound;
//! - [`export`]: the waypoints of a plan (task nodes and corners) and the GeoJSON, QGC WPL
//!   and CSV exports;
//! - [`wpl`]: the QGroundControl `QGC WPL 110` writer and reader;
//! - [`mission`]: flyable missions (takeoff, timed speeds, RTL/land/loop, per-UAV
//!   altitude layers and homes), their report, and the QGroundControl `.plan` JSON;
//! - [`viewer`]: the self-contained HTML page of `omaco view`;
//! - [`stats`]: the summary table of `omaco compare`, on `omaco-repro`'s `Summary` and
//!   `Table`.
//!
//! The library does no I/O and has no global state; the binary reads, writes and maps
//! errors to messages and exit codes (the only place that uses `anyhow`).

pub mod export;
pub mod geo;
pub mod mission;
pub mod stats;
pub mod viewer;
pub mod wpl;
