//! Building the roadmap: seeded samples in every free region, extra samples
//! where regions meet, and edges to the nearest samples of the same and of
//! the adjacent regions, each checked exactly.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geometry::{lerp, segment_hits_any, segment_within_union, Contact, PlaneBox, Point, UnionTolerance};

/// The roadmap graph. Everything is in vectors filled in a fixed order, so
/// the same inputs and seed give the same graph bit for bit.
#[derive(Clone, Debug)]
pub(crate) struct Roadmap {
    pub nodes: Vec<Point>,
    /// `(neighbour, edge index)` per node, in edge order.
    pub adj: Vec<Vec<(u32, u32)>>,
    /// `(a, b, length)` with `a < b`, sorted.
    pub edges: Vec<(u32, u32, f64)>,
    /// Per edge, two regions `(r, s)` (`r == s` for one) whose union holds
    /// it: a query allowed both needs no geometric recheck.
    pub support: Vec<(u32, u32)>,
}

/// What the builder needs to know, already validated by the caller.
pub(crate) struct BuildInput<'a> {
    pub regions: &'a [PlaneBox],
    pub obstacles: &'a [PlaneBox],
    pub seed: u64,
    pub samples: usize,
    pub min_samples_per_region: usize,
    pub face_samples: usize,
    pub neighbors: usize,
    /// How far off each obstacle's corners to put a sample.
    pub clearance: f64,
    pub tol: UnionTolerance,
}

pub(crate) fn build(input: &BuildInput) -> Roadmap {
    let nodes = sample(input);
    let eps = input.tol.eps;
    let members: Vec<Vec<u32>> = input
        .regions
        .iter()
        .map(|r| (0..nodes.len() as u32).filter(|&i| r.contains_eps(nodes[i as usize], eps)).collect())
        .collect();

    // Edges go to the nearest samples of the node's own region and of each
    // adjacent region, not to the nearest samples overall: a query allowed
    // only two of the regions then still finds a well-connected graph inside
    // them, instead of edges that mostly cut through regions it may not use.
    let mut pairs: Vec<Candidate> = Vec::new();
    let k = input.neighbors;
    for (r, m) in members.iter().enumerate() {
        connect(&nodes, m, m, (r as u32, r as u32), k, &mut pairs);
    }
    for (i, j) in adjacent_pairs(input.regions, eps) {
        let support = (i as u32, j as u32);
        connect(&nodes, &members[i], &members[j], support, k, &mut pairs);
        connect(&nodes, &members[j], &members[i], support, k, &mut pairs);
    }
    // A pair found from several regions keeps its smallest support, so the
    // choice depends on the input only.
    pairs.sort_unstable();
    pairs.dedup_by_key(|c| (c.0, c.1));

    let mut edges = Vec::with_capacity(pairs.len());
    let mut supports = Vec::with_capacity(pairs.len());
    for (a, b, r, s) in pairs {
        let (pa, pb) = (nodes[a as usize], nodes[b as usize]);
        // Both ends lie in region r when r == s, and a box is convex: only
        // the obstacles need checking. Otherwise just the two regions are
        // needed, whatever the other regions are.
        let inside = r == s || {
            let two = [input.regions[r as usize], input.regions[s as usize]];
            segment_within_union(pa, pb, &two, input.tol)
        };
        if inside && !segment_hits_any(pa, pb, input.obstacles) {
            edges.push((a, b, crate::geometry::distance(pa, pb)));
            supports.push((r, s));
        }
    }
    let mut adj = vec![Vec::new(); nodes.len()];
    for (e, &(a, b, _)) in edges.iter().enumerate() {
        adj[a as usize].push((b, e as u32));
        adj[b as usize].push((a, e as u32));
    }
    Roadmap { nodes, adj, edges, support: supports }
}

/// Index pairs `i < j` of regions that share a face or overlap.
pub(crate) fn adjacent_pairs(regions: &[PlaneBox], eps: f64) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for i in 0..regions.len() {
        for j in i + 1..regions.len() {
            if matches!(regions[i].contact(&regions[j], eps), Contact::Face(_) | Contact::Overlap(_)) {
                out.push((i, j));
            }
        }
    }
    out
}

fn uniform(rng: &mut ChaCha8Rng, r: &PlaneBox) -> Point {
    let x = r.min[0] + rng.gen::<f64>() * r.width();
    let y = r.min[1] + rng.gen::<f64>() * r.height();
    [x, y]
}

/// The samples: each region's center and a share of `samples` proportional
/// to its area (at least `min_samples_per_region`, so a thin corridor is not
/// starved), then evenly spaced points on every shared face and samples in
/// every overlap, where a purely random sampler would need luck to put a
/// node in a narrow passage between regions, and points just off every
/// obstacle's corners, where the shortest ways around it bend. Samples
/// inside an obstacle or outside every region are dropped.
fn sample(input: &BuildInput) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(input.seed);
    let total: f64 = input.regions.iter().map(PlaneBox::area).sum();
    let mut pts = Vec::new();
    for r in input.regions {
        pts.push(r.center());
        let share = if total > 0.0 { (input.samples as f64 * r.area() / total).round() as usize } else { 0 };
        for _ in 0..share.max(input.min_samples_per_region) {
            pts.push(uniform(&mut rng, r));
        }
    }
    let m = input.face_samples;
    for i in 0..input.regions.len() {
        for j in i + 1..input.regions.len() {
            match input.regions[i].contact(&input.regions[j], input.tol.eps) {
                Contact::Face(f) => {
                    // A face box has zero extent across the face, so the
                    // diagonal from min to max runs along it.
                    for s in 0..m {
                        pts.push(lerp(f.min, f.max, (s as f64 + 0.5) / m as f64));
                    }
                }
                Contact::Overlap(o) => {
                    pts.push(o.center());
                    for _ in 0..m {
                        pts.push(uniform(&mut rng, &o));
                    }
                }
                Contact::Corner | Contact::Disjoint => {}
            }
        }
    }
    for o in input.obstacles {
        let c = o.inflate(input.clearance);
        pts.extend([c.min, [c.max[0], c.min[1]], c.max, [c.min[0], c.max[1]]]);
    }
    let eps = input.tol.eps;
    pts.retain(|p| {
        !input.obstacles.iter().any(|o| o.contains(*p)) && input.regions.iter().any(|r| r.contains_eps(*p, eps))
    });
    pts
}

/// A candidate edge `(a, b, r, s)`: nodes `a < b`, found between regions
/// `r <= s`.
type Candidate = (u32, u32, u32, u32);

/// Adds pairs from each node of `from` to its `k` nearest nodes of `to`.
fn connect(nodes: &[Point], from: &[u32], to: &[u32], support: (u32, u32), k: usize, pairs: &mut Vec<Candidate>) {
    let mut cand: Vec<(f64, u32)> = Vec::with_capacity(to.len());
    for &u in from {
        cand.clear();
        let pu = nodes[u as usize];
        for &v in to {
            if v != u {
                let pv = nodes[v as usize];
                let dx = pu[0] - pv[0];
                let dy = pu[1] - pv[1];
                cand.push((dx * dx + dy * dy, v));
            }
        }
        nearest(&mut cand, k);
        for &(_, v) in cand.iter() {
            pairs.push((u.min(v), u.max(v), support.0, support.1));
        }
    }
}

/// Keeps the `k` smallest entries (ties by index, so the choice never
/// depends on anything but the input), in no particular order.
pub(crate) fn nearest(cand: &mut Vec<(f64, u32)>, k: usize) {
    if cand.len() > k {
        if k == 0 {
            cand.clear();
            return;
        }
        cand.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        cand.truncate(k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bx(x0: f64, y0: f64, x1: f64, y1: f64) -> PlaneBox {
        PlaneBox::new([x0, y0], [x1, y1]).unwrap()
    }

    fn input<'a>(regions: &'a [PlaneBox], obstacles: &'a [PlaneBox], seed: u64) -> BuildInput<'a> {
        BuildInput {
            regions,
            obstacles,
            seed,
            samples: 100,
            min_samples_per_region: 10,
            face_samples: 5,
            neighbors: 6,
            clearance: 1e-3,
            tol: UnionTolerance { eps: 1e-9, margin: 1e-6 },
        }
    }

    #[test]
    fn faces_get_evenly_spaced_samples() {
        let regions = [bx(0.0, 0.0, 1.0, 1.0), bx(1.0, 0.4, 2.0, 0.6)];
        let rm = build(&input(&regions, &[], 1));
        let on_face: Vec<Point> = rm.nodes.iter().copied().filter(|p| p[0] == 1.0).collect();
        assert_eq!(on_face.len(), 5, "{on_face:?}");
        assert!(on_face.iter().all(|p| p[1] > 0.4 && p[1] < 0.6));
    }

    #[test]
    fn samples_and_edges_avoid_obstacles() {
        let regions = [bx(0.0, 0.0, 4.0, 4.0)];
        let obstacles = [bx(1.0, 1.0, 3.0, 3.0)];
        let rm = build(&input(&regions, &obstacles, 7));
        assert!(rm.nodes.iter().all(|p| !obstacles[0].contains(*p)));
        assert!(!rm.edges.is_empty());
        for &(a, b, len) in &rm.edges {
            let (pa, pb) = (rm.nodes[a as usize], rm.nodes[b as usize]);
            assert!(!obstacles[0].touches_segment(pa, pb));
            assert_eq!(len, crate::geometry::distance(pa, pb));
        }
    }

    #[test]
    fn same_seed_same_roadmap_other_seed_other_samples() {
        let regions = [bx(0.0, 0.0, 2.0, 1.0), bx(2.0, 0.0, 3.0, 3.0)];
        let a = build(&input(&regions, &[], 42));
        let b = build(&input(&regions, &[], 42));
        let c = build(&input(&regions, &[], 43));
        assert_eq!(a.nodes, b.nodes);
        assert_eq!(a.edges, b.edges);
        assert_ne!(a.nodes, c.nodes);
    }

    #[test]
    fn nearest_keeps_the_k_smallest() {
        let mut c = vec![(5.0, 0), (1.0, 1), (3.0, 2), (1.0, 3), (0.5, 4)];
        nearest(&mut c, 3);
        c.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        assert_eq!(c, vec![(0.5, 4), (1.0, 1), (1.0, 3)]);
        nearest(&mut c, 0);
        assert!(c.is_empty());
    }

    #[test]
    fn adjacency_ignores_corners() {
        let regions = [bx(0.0, 0.0, 1.0, 1.0), bx(1.0, 1.0, 2.0, 2.0), bx(1.0, 0.0, 2.0, 1.0)];
        assert_eq!(adjacent_pairs(&regions, 1e-9), vec![(0, 2), (1, 2)]);
    }
}
