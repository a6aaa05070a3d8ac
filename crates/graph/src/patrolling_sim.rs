//! Reader of patrolling_sim `.graph` maps (format in `configs/maps/patrolling_sim/SOURCE.md`).
//!
//! Vertices become task nodes with ids "0".."N-1" and positions
//! `(px * resolution + offset) * scale` metres. Each undirected pair becomes one edge of
//! length `cost * resolution * scale`; a pair listed from both ends with different costs
//! (a few maps have such directed entries) takes the mean of the two.

use std::collections::BTreeMap;
use std::path::Path;

use crate::{EdgeInput, Error, Node, Topology};

/// Reads and validates a `.graph` file; `scale` multiplies every length (indoor maps are
/// small for UAVs).
pub fn read(path: &Path, scale: f64) -> Result<Topology, Error> {
    let text = crate::input::read_text(path, crate::input::MAX_TEXT_BYTES).map_err(|e| {
        Error::MapFile {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    })?;
    parse(&text, &path.display().to_string(), scale)
}

/// Parses the text of a `.graph` file; `name` is used in error messages.
pub fn parse(text: &str, name: &str, scale: f64) -> Result<Topology, Error> {
    let fail = |message: String| Error::MapFile {
        path: name.to_string(),
        message,
    };
    if !(scale.is_finite() && scale > 0.0) {
        return Err(fail(format!("scale {scale} must be finite and > 0")));
    }
    let mut tokens = text.split_whitespace().enumerate();
    let mut next = |what: &str| -> Result<&str, Error> {
        tokens
            .next()
            .map(|(_, t)| t)
            .ok_or_else(|| fail(format!("file ends early, expected {what}")))
    };
    fn num<T: std::str::FromStr>(tok: &str, what: &str, name: &str) -> Result<T, Error> {
        tok.parse().map_err(|_| Error::MapFile {
            path: name.to_string(),
            message: format!("expected {what}, found {tok:?}"),
        })
    }
    let n: usize = num(next("vertex count")?, "vertex count", name)?;
    let _w: f64 = num(next("image width")?, "image width", name)?;
    let _h: f64 = num(next("image height")?, "image height", name)?;
    let res: f64 = num(next("resolution")?, "resolution", name)?;
    let ox: f64 = num(next("x offset")?, "x offset", name)?;
    let oy: f64 = num(next("y offset")?, "y offset", name)?;
    if !(res.is_finite() && res > 0.0) {
        return Err(fail(format!("resolution {res} must be > 0")));
    }
    if n == 0 || n > 1_000_000 {
        return Err(fail(format!("vertex count {n} out of range")));
    }
    let mut nodes = Vec::with_capacity(n);
    // (min, max) -> (sum of costs, count)
    let mut costs: BTreeMap<(usize, usize), (f64, u32, ())> = BTreeMap::new();
    for expect in 0..n {
        let id: usize = num(next("vertex id")?, "vertex id", name)?;
        if id != expect {
            return Err(fail(format!("vertex {expect} is numbered {id}")));
        }
        let x: f64 = num(next("x")?, "x in pixels", name)?;
        let y: f64 = num(next("y")?, "y in pixels", name)?;
        let k: usize = num(next("neighbour count")?, "neighbour count", name)?;
        if k > 64 {
            return Err(fail(format!("vertex {id} has {k} neighbours")));
        }
        let mut mine = std::collections::HashSet::new();
        for _ in 0..k {
            let to: usize = num(next("neighbour id")?, "neighbour id", name)?;
            let _dir = next("direction")?;
            let cost: f64 = num(next("cost")?, "edge cost", name)?;
            if to >= n {
                return Err(fail(format!(
                    "vertex {id} names neighbour {to}; only {n} vertices"
                )));
            }
            if to == id || !mine.insert(to) {
                continue; // a loop or the same neighbour twice from one end: nothing new
            }
            if !(cost.is_finite() && cost > 0.0) {
                return Err(fail(format!(
                    "vertex {id}: the edge to vertex {to} has cost {}; a cost must be finite \
                     and > 0",
                    crate::number(cost)
                )));
            }
            let key = (id.min(to), id.max(to));
            let entry = costs.entry(key).or_insert((0.0, 0, ()));
            entry.0 += cost;
            entry.1 += 1;
        }
        nodes.push(Node {
            id: id.to_string(),
            x: (x * res + ox) * scale,
            y: (y * res + oy) * scale,
        });
    }
    let _ = &mut next;
    let edges: Vec<EdgeInput> = costs
        .into_iter()
        .map(|((a, b), (sum, count, _))| EdgeInput {
            a,
            b,
            length: Some(sum / count as f64 * res * scale),
        })
        .collect();
    Topology::new(nodes, &edges).map_err(|e| fail(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TINY: &str = "3\n10\n10\n0.5\n0\n0\n\n0\n0\n0\n1\n1\nE\n10\n\n1\n10\n0\n2\n0\nW\n10\n2\nS\n20\n\n2\n10\n20\n1\n1\nN\n30";

    #[test]
    fn reads_vertices_and_merges_both_ends() {
        let t = parse(TINY, "tiny", 2.0).unwrap();
        assert_eq!(t.node_count(), 3);
        assert_eq!(t.nodes()[1].x, 10.0);
        assert_eq!(t.edges().len(), 2);
        // 10 px * 0.5 m/px * 2
        assert_eq!(t.edges()[0].length, 10.0);
        // directed costs 20 and 30: mean 25 px
        assert_eq!(t.edges()[1].length, 25.0);
    }

    #[test]
    fn truncated_file_is_an_error_not_a_panic() {
        let err = parse(&TINY[..20], "tiny", 1.0).unwrap_err();
        assert!(err.to_string().contains("tiny"), "{err}");
        assert!(parse("x", "t", 1.0).is_err());
        assert!(parse(TINY, "t", 0.0).is_err());
    }
}
