//! Pinning (docs/model.md §5): how freely each vertex may move, from 0 at the pinned shoulders to 1
//! at geodesic distance R_pin and beyond.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A vertex waiting in Dijkstra's queue at a tentative distance.
#[derive(PartialEq)]
struct Item {
    distance: f32,
    vertex: u32,
}
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Item {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on distance; ties by vertex so the order is fixed.
        other
            .distance
            .total_cmp(&self.distance)
            .then(other.vertex.cmp(&self.vertex))
    }
}

/// An undirected graph's neighbours in compressed rows: vertex v's, with the edges' lengths, in
/// the order its edges were given (one allocation, where a list per vertex costs 100k). The skin
/// binding (`skeleton::bind`) diffuses weights over it.
pub(crate) struct Adjacency {
    start: Vec<u32>,
    to: Vec<(u32, f32)>,
}

impl Adjacency {
    /// `edges(add)` calls `add(a, b, length)` for every edge; it is called twice (to count, then
    /// to fill) and must give the same edges both times.
    pub(crate) fn new(n: usize, edges: impl Fn(&mut dyn FnMut(u32, u32, f32))) -> Adjacency {
        let mut start = vec![0u32; n + 1];
        edges(&mut |a, b, _| {
            start[a as usize + 1] += 1;
            start[b as usize + 1] += 1;
        });
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut cursor = start.clone();
        let mut to = vec![(0u32, 0.0f32); start[n] as usize];
        edges(&mut |a, b, len| {
            to[cursor[a as usize] as usize] = (b, len);
            cursor[a as usize] += 1;
            to[cursor[b as usize] as usize] = (a, len);
            cursor[b as usize] += 1;
        });
        Adjacency { start, to }
    }

    /// Vertex v's neighbours, with the edges' lengths.
    pub(crate) fn of(&self, v: u32) -> &[(u32, f32)] {
        &self.to[self.start[v as usize] as usize..self.start[v as usize + 1] as usize]
    }
}

/// Shortest distance from every vertex to the nearest pinned one along mesh edges (Dijkstra over
/// the edge graph with 3D edge lengths), `f32::INFINITY` where no pinned vertex is reachable.
///
/// `welds` (each vertex's representative, or empty for none) sews the graph at UV seams: edges
/// are taken between representatives, so the distance crosses a seam as if it were not there,
/// and every vertex of a weld gets its representative's distance (equal to the bit).
pub fn geodesic_distance(
    positions: &[glam::Vec3],
    indices: &[u32],
    pinned: &[bool],
    welds: &[u32],
) -> Vec<f32> {
    let n = positions.len();
    let rep = |v: u32| {
        if welds.is_empty() {
            v
        } else {
            welds[v as usize]
        }
    };
    let adjacency = Adjacency::new(n, |edge| {
        for tri in indices.chunks_exact(3) {
            for k in 0..3 {
                let (a, b) = (rep(tri[k]), rep(tri[(k + 1) % 3]));
                edge(a, b, positions[a as usize].distance(positions[b as usize]));
            }
        }
    });
    let mut dist = vec![f32::INFINITY; n];
    let mut heap = BinaryHeap::new();
    for (v, &p) in pinned.iter().enumerate() {
        let r = rep(v as u32);
        if p && dist[r as usize] != 0.0 {
            dist[r as usize] = 0.0;
            heap.push(Item {
                distance: 0.0,
                vertex: r,
            });
        }
    }
    while let Some(Item {
        distance: d,
        vertex: v,
    }) = heap.pop()
    {
        if d > dist[v as usize] {
            continue;
        }
        for &(w, len) in adjacency.of(v) {
            let nd = d + len;
            if nd < dist[w as usize] {
                dist[w as usize] = nd;
                heap.push(Item {
                    distance: nd,
                    vertex: w,
                });
            }
        }
    }
    if !welds.is_empty() {
        for v in 0..n {
            dist[v] = dist[welds[v] as usize];
        }
    }
    dist
}

/// k_v = smoothstep(dist_v / R_pin) · response_v: 0 on pinned vertices, rising smoothly (zero
/// slope at both ends) to the painted response (1 unless painted) at distance `pin_radius`. With
/// no pinned vertex at all every vertex moves as freely as its response lets it.
pub fn deformability(
    distance: &[f32],
    pinned: &[bool],
    response: &[f32],
    pin_radius: f32,
) -> Vec<f32> {
    distance
        .iter()
        .zip(pinned)
        .zip(response)
        .map(|((&d, &p), &r)| {
            let k = if p {
                0.0
            } else if pin_radius <= 0.0 || !d.is_finite() {
                1.0
            } else {
                let x = (d / pin_radius).clamp(0.0, 1.0);
                x * x * (3.0 - 2.0 * x)
            };
            // An unpainted response is 1, and k · 1 is k to the bit: the default cape keeps its
            // deformability exactly.
            k * r
        })
        .collect()
}

/// Multi-source Dijkstra over `edges` (undirected, with lengths) from `sources`, out to `limit`:
/// per vertex, its distance to the nearest source and that source's index in `sources`
/// (`(f32::INFINITY, u32::MAX)` beyond the limit). Ties go to the lower source index.
pub(crate) fn nearest_source(
    n: usize,
    edges: &[(u32, u32, f32)],
    sources: &[u32],
    limit: f32,
) -> Vec<(f32, u32)> {
    let adjacency = Adjacency::new(n, |edge| {
        for &(a, b, len) in edges {
            edge(a, b, len);
        }
    });
    let mut best = vec![(f32::INFINITY, u32::MAX); n];
    let mut heap = BinaryHeap::new();
    for (k, &s) in sources.iter().enumerate() {
        if best[s as usize].0 != 0.0 {
            best[s as usize] = (0.0, k as u32);
            heap.push(Item {
                distance: 0.0,
                vertex: s,
            });
        }
    }
    while let Some(Item {
        distance: d,
        vertex: v,
    }) = heap.pop()
    {
        if d > best[v as usize].0 {
            continue;
        }
        let source = best[v as usize].1;
        for &(w, len) in adjacency.of(v) {
            let nd = d + len;
            if nd <= limit && nd < best[w as usize].0 {
                best[w as usize] = (nd, source);
                heap.push(Item {
                    distance: nd,
                    vertex: w,
                });
            }
        }
    }
    best
}
