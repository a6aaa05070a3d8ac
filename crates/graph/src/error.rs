use thiserror::Error;

/// Why a topology or a map file was refused.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    #[error("the graph has no task nodes")]
    Empty,
    #[error("node id {id:?} appears twice (positions {first} and {second})")]
    DuplicateId {
        id: String,
        first: usize,
        second: usize,
    },
    #[error("node {id:?} has a non-finite coordinate ({}, {})", number(*.x), number(*.y))]
    NonFiniteCoordinate { id: String, x: f64, y: f64 },
    #[error("edge {index} refers to node index {node}, but there are only {count} nodes")]
    UnknownNode {
        index: usize,
        node: usize,
        count: usize,
    },
    #[error("edge {index} joins node {id:?} to itself")]
    SelfLoop { index: usize, id: String },
    #[error("edge {index} between {a:?} and {b:?} is listed twice")]
    DuplicateEdge { index: usize, a: String, b: String },
    #[error(
        "edge {index} between {a:?} and {b:?} has length {}; it must be finite and > 0",
        number(*.length)
    )]
    BadLength {
        index: usize,
        a: String,
        b: String,
        length: f64,
    },
    #[error("the graph is not connected: node {unreachable:?} cannot be reached from {from:?}")]
    NotConnected { from: String, unreachable: String },
    #[error("segment length {} must be finite and > 0", number(*.0))]
    BadSegmentLength(f64),
    #[error(
        "segment length {} m cuts the graph into {total} nodes, too many",
        number(*.segment_length)
    )]
    TooManySegments { segment_length: f64, total: u64 },
    #[error("{path}: {message}")]
    MapFile { path: String, message: String },
}

/// A number for a message: as written when short, in scientific notation when large or
/// tiny (`1e300`, not three hundred digits; `1e-6`, not `0.000001`).
pub fn number(v: f64) -> String {
    let plain = v.to_string();
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || ((1e-4..1e9).contains(&a) && plain.len() <= 17) {
        plain
    } else {
        // Shortest round-trip digits in scientific notation: 1e300, 1.2345e-20.
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::number;

    #[test]
    fn long_numbers_are_shortened() {
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-1e308), "-1e308");
        assert_eq!(number(5e-324), "5e-324");
        assert_eq!(number(40.0), "40");
        assert_eq!(number(-76.5), "-76.5");
        assert_eq!(number(f64::INFINITY), "inf");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(123456.789), "123456.789");
        assert_eq!(number(1e12), "1e12");
        assert_eq!(number(1e-6), "1e-6");
        assert_eq!(number(0.0), "0");
    }
}
