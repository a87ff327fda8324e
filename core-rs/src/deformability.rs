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

/// Shortest distance from every vertex to the nearest pinned one along mesh edges (Dijkstra over
/// the edge graph with 3D edge lengths), `f32::INFINITY` where no pinned vertex is reachable.
pub fn geodesic_distance(positions: &[glam::Vec3], indices: &[u32], pinned: &[bool]) -> Vec<f32> {
    let n = positions.len();
    let mut adjacency: Vec<Vec<(u32, f32)>> = vec![Vec::new(); n];
    for tri in indices.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let len = positions[a as usize].distance(positions[b as usize]);
            adjacency[a as usize].push((b, len));
            adjacency[b as usize].push((a, len));
        }
    }
    let mut dist = vec![f32::INFINITY; n];
    let mut heap = BinaryHeap::new();
    for (v, &p) in pinned.iter().enumerate() {
        if p {
            dist[v] = 0.0;
            heap.push(Item {
                distance: 0.0,
                vertex: v as u32,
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
        for &(w, len) in &adjacency[v as usize] {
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
    dist
}

/// k_v = smoothstep(dist_v / R_pin): 0 on pinned vertices, rising smoothly (zero slope at both
/// ends) to 1 at distance `pin_radius`. With no pinned vertex at all every vertex moves freely.
pub fn deformability(distance: &[f32], pinned: &[bool], pin_radius: f32) -> Vec<f32> {
    distance
        .iter()
        .zip(pinned)
        .map(|(&d, &p)| {
            if p {
                0.0
            } else if pin_radius <= 0.0 || !d.is_finite() {
                1.0
            } else {
                let x = (d / pin_radius).clamp(0.0, 1.0);
                x * x * (3.0 - 2.0 * x)
            }
        })
        .collect()
}
