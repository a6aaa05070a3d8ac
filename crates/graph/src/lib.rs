//! # omaco-graph
//!
//! The task graph of a persistent-monitoring scenario and its discretisation.
//!
//! - [`Topology`]: task nodes and undirected edges of G, validated once (unique ids,
//!   finite coordinates, positive lengths, connected). Built on petgraph, which stays
//!   internal.
//! - [`Discretised`]: the generalised graph V' = V ∪ U after cutting every edge into
//!   `max(1, round(d / δ))` equal segments, with a compact CSR [`Adjacency`] for hot loops
//!   and, for each task node, its task neighbours as [`Arc`]s.
//! - [`patrolling_sim`]: reader of patrolling_sim `.graph` maps.
//! - [`input`]: reading input files safely (regular files only, with a size limit).
//!
//! This crate knows nothing of UAVs, periods or time.

mod discretise;
mod error;
pub mod input;
pub mod patrolling_sim;
mod topology;

pub use discretise::{Adjacency, Arc, DiscreteEdge, Discretised, segment_count};
pub use error::{Error, number};
pub use topology::{Edge, EdgeInput, Node, Topology, euclid};
