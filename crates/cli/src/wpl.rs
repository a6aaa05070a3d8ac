//! The QGroundControl waypoint file, `QGC WPL 110`: a header line, then one mission item a
//! line, twelve tab-separated fields:
//!
//! ```text
//! index  current  frame  command  p1  p2  p3  p4  lat  lon  alt  autocontinue
//! ```
//!
//! Item 0 is the home position. The writer puts latitude and longitude with 8 decimals
//! (about 1 mm) and the altitude with 3; the reader takes any number of spaces or tabs
//! between fields, as QGroundControl does, and refuses anything else with its line number.

use std::fmt::{self, Write};

/// The first line of every file.
pub const HEADER: &str = "QGC WPL 110";
/// MAV_FRAME_GLOBAL: absolute altitude.
pub const FRAME_GLOBAL: u8 = 0;
/// MAV_FRAME_GLOBAL_RELATIVE_ALT: altitude relative to home.
pub const FRAME_GLOBAL_RELATIVE_ALT: u8 = 3;
/// MAV_CMD_NAV_WAYPOINT.
pub const NAV_WAYPOINT: u16 = 16;

/// One mission item.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WplItem {
    pub index: usize,
    pub current: bool,
    pub frame: u8,
    pub command: u16,
    /// p1..p4 (for NAV_WAYPOINT: hold time, acceptance radius, pass radius, yaw).
    pub params: [f64; 4],
    pub lat: f64,
    pub lon: f64,
    pub alt: f64,
    pub autocontinue: bool,
}

/// Why a WPL file was refused: 1-based line and message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WplError {
    pub line: usize,
    pub message: String,
}

impl fmt::Display for WplError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for WplError {}

/// The text of a WPL 110 file holding `items`.
pub fn write(items: &[WplItem]) -> String {
    let mut out = String::new();
    out.push_str(HEADER);
    out.push('\n');
    for it in items {
        let _ = writeln!(
            out,
            "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{:.8}\t{:.8}\t{:.3}\t{}",
            it.index,
            u8::from(it.current),
            it.frame,
            it.command,
            it.params[0],
            it.params[1],
            it.params[2],
            it.params[3],
            it.lat,
            it.lon,
            it.alt,
            u8::from(it.autocontinue),
        );
    }
    out
}

/// Parses a WPL 110 file. Blank lines are skipped; indices must count up from 0.
pub fn parse(text: &str) -> Result<Vec<WplItem>, WplError> {
    let mut lines = text.lines().enumerate();
    let bad = |line: usize, message: String| WplError {
        line: line + 1,
        message,
    };
    match lines.next() {
        Some((_, h)) if h.trim() == HEADER => {}
        Some((i, h)) => {
            return Err(bad(
                i,
                format!("expected the header {HEADER:?}, found {:?}", h.trim()),
            ));
        }
        None => return Err(bad(0, "empty file".into())),
    }
    let mut items = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 12 {
            return Err(bad(i, format!("{} fields, expected 12", f.len())));
        }
        fn num<T: std::str::FromStr>(s: &str, what: &str, line: usize) -> Result<T, WplError> {
            s.parse().map_err(|_| WplError {
                line: line + 1,
                message: format!("{what}: {s:?} is not a valid value"),
            })
        }
        let flag = |s: &str, what: &str| -> Result<bool, WplError> {
            match s {
                "0" => Ok(false),
                "1" => Ok(true),
                _ => Err(bad(i, format!("{what}: {s:?} must be 0 or 1"))),
            }
        };
        let index: usize = num(f[0], "index", i)?;
        if index != items.len() {
            return Err(bad(i, format!("index {index}, expected {}", items.len())));
        }
        let mut params = [0.0; 4];
        for (p, s) in params.iter_mut().zip(&f[4..8]) {
            *p = num(s, "param", i)?;
        }
        let item = WplItem {
            index,
            current: flag(f[1], "current")?,
            frame: num(f[2], "frame", i)?,
            command: num(f[3], "command", i)?,
            params,
            lat: num(f[8], "latitude", i)?,
            lon: num(f[9], "longitude", i)?,
            alt: num(f[10], "altitude", i)?,
            autocontinue: flag(f[11], "autocontinue")?,
        };
        if !(item.lat.is_finite() && item.lat.abs() <= 90.0) {
            return Err(bad(i, format!("latitude {} out of range", item.lat)));
        }
        if !(item.lon.is_finite() && item.lon.abs() <= 180.0) {
            return Err(bad(i, format!("longitude {} out of range", item.lon)));
        }
        items.push(item);
    }
    Ok(items)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn item(index: usize, lat: f64, lon: f64) -> WplItem {
        WplItem {
            index,
            current: index == 0,
            frame: if index == 0 { 0 } else { 3 },
            command: NAV_WAYPOINT,
            params: [0.0; 4],
            lat,
            lon,
            alt: if index == 0 { 0.0 } else { 30.0 },
            autocontinue: true,
        }
    }

    #[test]
    fn round_trip() {
        let items = vec![
            item(0, 47.1, 8.5),
            item(1, 47.1, 8.5),
            item(2, -3.25, 179.5),
        ];
        let text = write(&items);
        assert!(text.starts_with(
            "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.10000000\t8.50000000\t0.000\t1\n"
        ));
        assert_eq!(parse(&text).unwrap(), items);
    }

    #[test]
    fn refusals_name_the_line() {
        for (text, line, what) in [
            ("", 1, "empty"),
            ("QGC WPL 100\n", 1, "header"),
            ("QGC WPL 110\n0 1 0 16 0 0 0 0 1 2 3\n", 2, "fields"),
            ("QGC WPL 110\n1 1 0 16 0 0 0 0 1 2 3 1\n", 2, "index"),
            ("QGC WPL 110\n0 2 0 16 0 0 0 0 1 2 3 1\n", 2, "current"),
            ("QGC WPL 110\n0 1 0 16 0 0 0 0 x 2 3 1\n", 2, "latitude"),
            ("QGC WPL 110\n0 1 0 16 0 0 0 0 91 2 3 1\n", 2, "latitude"),
        ] {
            let e = parse(text).unwrap_err();
            assert_eq!(e.line, line, "{text:?}: {e}");
            assert!(e.message.contains(what), "{text:?}: {e}");
        }
    }
}
