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
    #[error("node {id:?} has a non-finite coordinate ({x}, {y})")]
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
    #[error("edge {index} between {a:?} and {b:?} has length {length}; it must be finite and > 0")]
    BadLength {
        index: usize,
        a: String,
        b: String,
        length: f64,
    },
    #[error("the graph is not connected: node {unreachable:?} cannot be reached from {from:?}")]
    NotConnected { from: String, unreachable: String },
    #[error("segment length {0} must be finite and > 0")]
    BadSegmentLength(f64),
    #[error("segment length {segment_length} m cuts the graph into {total} nodes, too many")]
    TooManySegments { segment_length: f64, total: u64 },
    #[error("{path}: {message}")]
    MapFile { path: String, message: String },
}
