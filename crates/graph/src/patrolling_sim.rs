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
    if !(scale.is_finite() && scale > 0.0) {
        return Err(Error::MapFile {
            path: name.to_string(),
            message: format!("scale {scale} must be finite and > 0"),
        });
    }
    // The line of the last token read, for every message after it.
    let line = std::cell::Cell::new(1);
    let fail = |message: String| Error::MapFile {
        path: format!("{name}:{}", line.get()),
        message,
    };
    // A byte-order mark (some Windows editors write one) is no part of the first number.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut tokens = text
        .lines()
        .enumerate()
        .flat_map(|(i, l)| l.split_whitespace().map(move |t| (i + 1, t)));
    let mut next = |what: &str| -> Result<&str, Error> {
        let (at, t) = tokens
            .next()
            .ok_or_else(|| fail(format!("file ends early, expected {what}")))?;
        line.set(at);
        Ok(t)
    };
    let num = |tok: &str, what: &str| -> Result<f64, Error> {
        tok.parse()
            .map_err(|_| fail(format!("expected {what}, found {tok:?}")))
    };
    let int = |tok: &str, what: &str| -> Result<usize, Error> {
        tok.parse()
            .map_err(|_| fail(format!("expected {what}, found {tok:?}")))
    };
    let n = int(next("vertex count")?, "vertex count")?;
    let _w = num(next("image width")?, "image width")?;
    let _h = num(next("image height")?, "image height")?;
    let res = num(next("resolution")?, "resolution")?;
    let ox = num(next("x offset")?, "x offset")?;
    let oy = num(next("y offset")?, "y offset")?;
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
        let id = int(next("vertex id")?, "vertex id")?;
        if id != expect {
            return Err(fail(format!("vertex {expect} is numbered {id}")));
        }
        let x = num(next("x")?, "x in pixels")?;
        let y = num(next("y")?, "y in pixels")?;
        let k = int(next("neighbour count")?, "neighbour count")?;
        if k > 64 {
            return Err(fail(format!("vertex {id} has {k} neighbours")));
        }
        // Neighbours of this vertex so far, with their costs.
        let mut mine: Vec<(usize, f64)> = Vec::with_capacity(k);
        for _ in 0..k {
            let to = int(next("neighbour id")?, "neighbour id")?;
            let to_line = line.get();
            let _dir = next("direction")?;
            let cost = num(next("cost")?, "edge cost")?;
            if to >= n {
                return Err(fail(format!(
                    "vertex {id} names neighbour {to}; only {n} vertices"
                )));
            }
            // A self-loop would be a move that stays, which no patrol can fly ((6) in
            // `model.md`), and no map of the format has one: refused as a typo.
            if to == id {
                line.set(to_line);
                return Err(fail(format!(
                    "vertex {id} lists itself as a neighbour (a self-loop); an edge joins two \
                     vertices"
                )));
            }
            if !(cost.is_finite() && cost > 0.0) {
                return Err(fail(format!(
                    "vertex {id}: the edge to vertex {to} has cost {}; a cost must be finite \
                     and > 0",
                    crate::number(cost)
                )));
            }
            // The format's own example.graph lists one neighbour twice from one end with
            // the same cost (vertex 8, directions W and E): the same edge said twice, read
            // once. Two costs for one edge from one end cannot both hold: refused.
            if let Some(&(_, first)) = mine.iter().find(|(t, _)| *t == to) {
                if first == cost {
                    continue;
                }
                line.set(to_line);
                return Err(fail(format!(
                    "vertex {id} lists neighbour {to} twice, with costs {} and {}; give one",
                    crate::number(first),
                    crate::number(cost)
                )));
            }
            mine.push((to, cost));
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
    Topology::new(nodes, &edges).map_err(|e| Error::MapFile {
        path: name.to_string(),
        message: e.to_string(),
    })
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
    fn self_loops_and_neighbours_listed_twice_with_two_costs_are_refused_at_their_line() {
        // Vertex 1's second neighbour (line 23 of TINY) made 1 itself, then 0 again.
        let looped = TINY.replacen("2\nS\n20", "1\nS\n20", 1);
        let e = parse(&looped, "tiny", 1.0).unwrap_err().to_string();
        assert!(e.starts_with("tiny:23: "), "{e}");
        assert!(e.contains("vertex 1 lists itself"), "{e}");
        // Twice with another cost: refused; with the same cost: read once.
        let twice = TINY.replacen("2\nS\n20", "0\nS\n20", 1);
        let e = parse(&twice, "tiny", 1.0).unwrap_err().to_string();
        assert!(e.starts_with("tiny:23: "), "{e}");
        assert!(
            e.contains("lists neighbour 0 twice, with costs 10 and 20"),
            "{e}"
        );
        let same = TINY.replacen("2\nS\n20", "0\nS\n10", 1);
        let t = parse(&same, "tiny", 1.0).unwrap();
        assert_eq!(t.edges().len(), 2);
        assert_eq!(t.edges()[0].length, 5.0);
        assert_eq!(t.edges()[1].length, 15.0); // from vertex 2's side only
        // A bad number is located too.
        let e = parse(&TINY.replacen("\n10\n\n1", "\nten\n\n1", 1), "tiny", 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("tiny:14: ") && e.contains("\"ten\""), "{e}");
    }

    #[test]
    fn truncated_file_is_an_error_not_a_panic() {
        let err = parse(&TINY[..20], "tiny", 1.0).unwrap_err();
        assert!(err.to_string().contains("tiny"), "{err}");
        assert!(parse("x", "t", 1.0).is_err());
        assert!(parse(TINY, "t", 0.0).is_err());
    }
}
