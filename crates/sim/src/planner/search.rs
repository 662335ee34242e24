//! The roadmap query: A* over (stage, node) with edges checked lazily against
//! the query's allowed regions and obstacles, then shortcutting.
//!
//! A query is a sequence of stages, each with its own allowed regions; a
//! node inside the stage's `enter_next` box may move on to the next stage.
//! One stage is a plain point-to-point (or point-to-region) query; a route
//! `r0 -> r1 -> r2` is two stages (`r0 ∪ r1`, then `r1 ∪ r2`) with the switch
//! inside `r1`, so the path visits the regions in order and never goes back.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::roadmap::Roadmap;
use crate::geometry::{distance, segment_hits_any, segment_is_free, PlaneBox, Point, UnionTolerance};

pub(crate) struct Stage {
    pub allowed: Vec<PlaneBox>,
    /// Nodes inside this box may continue in the next stage.
    pub enter_next: Option<PlaneBox>,
}

pub(crate) enum Target {
    Point(Point),
    /// Any point inside `inside` and clear of `outside` (grown by eps): the
    /// base has left the region it came from.
    Region {
        inside: PlaneBox,
        outside: Option<PlaneBox>,
    },
}

pub(crate) struct Problem<'a> {
    pub roadmap: &'a Roadmap,
    pub stages: Vec<Stage>,
    /// Every obstacle of the query, the roadmap's static ones included
    /// (straight links from the start, to the goal and shortcuts are new
    /// segments that were never checked against them).
    pub obstacles: &'a [PlaneBox],
    pub start: Point,
    pub target: Target,
    pub tol: UnionTolerance,
    /// The obstacles the roadmap was not built with (a tail of
    /// `obstacles`): roadmap edges are checked against these only, and
    /// points `clearance` off their corners join the search graph.
    pub new_obstacles: &'a [PlaneBox],
    /// The roadmap's free regions (edge supports index them).
    pub regions: &'a [PlaneBox],
    pub clearance: f64,
    pub neighbors: usize,
    pub smooth: bool,
}

#[derive(Clone, Copy, PartialEq)]
struct Entry {
    f: f64,
    g: f64,
    state: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    // Reversed, so that the max-heap pops the smallest f; ties go to the
    // smaller state index, which keeps the search order input-determined.
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.total_cmp(&self.f).then(other.state.cmp(&self.state))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

const UNKNOWN: u8 = 0;
const FREE: u8 = 1;
const BLOCKED: u8 = 2;

/// Index of the start among the virtual nodes, and of the goal point (a
/// region target has no goal node; the slot is then never usable).
const START: usize = 0;
const GOAL: usize = 1;

/// Per-stage data; edge states are filled lazily, as the search meets them.
struct StageData {
    /// Whether each node (roadmap, then virtual) may be used at all.
    node_ok: Vec<bool>,
    /// Whether each roadmap region lies inside one allowed box, so that
    /// edges supported by allowed regions need no union test.
    region_ok: Vec<bool>,
    /// Per roadmap edge: unchecked, free or blocked.
    edge_state: Vec<u8>,
    /// Per virtual node: its links to roadmap nodes.
    vlinks: Vec<Vec<(u32, f64)>>,
    /// Per roadmap node: the virtual nodes linked to it.
    rev: Vec<Vec<(u32, f64)>>,
    /// Per pair of virtual nodes (row-major): unchecked, free or blocked.
    vv_state: Vec<u8>,
}

/// The search graph: the roadmap nodes `0..n`, then virtual nodes that
/// exist for this query only: the start, the goal point, and points just
/// off the corners of the query's own obstacles. The roadmap never saw those
/// obstacles, so without the corner points a gap an obstacle leaves in a
/// region would be found only if random samples happened to fall into it.
struct Search<'a> {
    p: &'a Problem<'a>,
    n: usize,
    virt: Vec<Point>,
    stages: Vec<StageData>,
}

impl<'a> Search<'a> {
    fn new(p: &'a Problem<'a>) -> Search<'a> {
        let n = p.roadmap.nodes.len();
        let goal = match p.target {
            Target::Point(g) => g,
            Target::Region { inside, .. } => inside.center(),
        };
        let mut virt = vec![p.start, goal];
        for o in p.new_obstacles {
            let c = o.inflate(p.clearance);
            virt.extend([c.min, [c.max[0], c.min[1]], c.max, [c.min[0], c.max[1]]]);
        }
        let mut s = Search { p, n, virt, stages: Vec::new() };
        s.stages = (0..p.stages.len()).map(|i| s.prepare(i)).collect();
        s
    }

    fn point(&self, v: usize) -> Point {
        if v < self.n {
            self.p.roadmap.nodes[v]
        } else {
            self.virt[v - self.n]
        }
    }

    fn free(&self, stage: usize, a: Point, b: Point) -> bool {
        segment_is_free(a, b, &self.p.stages[stage].allowed, self.p.obstacles, self.p.tol)
    }

    fn point_ok(&self, stage: usize, q: Point) -> bool {
        let eps = self.p.tol.eps;
        self.p.stages[stage].allowed.iter().any(|a| a.contains_eps(q, eps))
            && !self.p.obstacles.iter().any(|o| o.contains(q))
    }

    fn data(&mut self, stage: usize) -> &mut StageData {
        &mut self.stages[stage]
    }

    fn prepare(&self, stage: usize) -> StageData {
        let total = self.n + self.virt.len();
        let mut node_ok: Vec<bool> = (0..total).map(|v| self.point_ok(stage, self.point(v))).collect();
        if matches!(self.p.target, Target::Region { .. }) {
            node_ok[self.n + GOAL] = false;
        }
        let mut vlinks = vec![Vec::new(); self.virt.len()];
        let mut rev = vec![Vec::new(); self.n];
        for (i, links) in vlinks.iter_mut().enumerate() {
            if node_ok[self.n + i] {
                *links = self.links(stage, self.virt[i], &node_ok);
                for &(v, len) in links.iter() {
                    rev[v as usize].push((i as u32, len));
                }
            }
        }
        let eps = self.p.tol.eps;
        let allowed = &self.p.stages[stage].allowed;
        let region_ok = self.p.regions.iter().map(|r| allowed.iter().any(|a| a.contains_box(r, eps))).collect();
        StageData {
            node_ok,
            region_ok,
            edge_state: vec![UNKNOWN; self.p.roadmap.edges.len()],
            vlinks,
            rev,
            vv_state: vec![UNKNOWN; self.virt.len() * self.virt.len()],
        }
    }

    /// Straight links from a point to up to `neighbors` of the nearest usable
    /// roadmap nodes, trying nodes in order of distance until enough links
    /// are free (a start boxed in by obstacles may need to look past its
    /// neighbours).
    fn links(&self, stage: usize, from: Point, node_ok: &[bool]) -> Vec<(u32, f64)> {
        let mut cand: Vec<(f64, u32)> = (0..self.n as u32)
            .filter(|&v| node_ok[v as usize])
            .map(|v| (distance(from, self.p.roadmap.nodes[v as usize]), v))
            .collect();
        cand.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut out = Vec::new();
        for (d, v) in cand {
            if out.len() >= self.p.neighbors {
                break;
            }
            if self.free(stage, from, self.p.roadmap.nodes[v as usize]) {
                out.push((v, d));
            }
        }
        out
    }

    fn edge_free(&mut self, stage: usize, e: usize) -> bool {
        let known = self.data(stage).edge_state[e];
        if known != UNKNOWN {
            return known == FREE;
        }
        let (a, b, _) = self.p.roadmap.edges[e];
        let (pa, pb) = (self.p.roadmap.nodes[a as usize], self.p.roadmap.nodes[b as usize]);
        let (r, s) = self.p.roadmap.support[e];
        let d = &self.stages[stage];
        // The roadmap's own obstacles were checked when the edge was made.
        let ok = if d.region_ok[r as usize] && d.region_ok[s as usize] {
            !segment_hits_any(pa, pb, self.p.new_obstacles)
        } else {
            segment_is_free(pa, pb, &self.p.stages[stage].allowed, self.p.new_obstacles, self.p.tol)
        };
        self.data(stage).edge_state[e] = if ok { FREE } else { BLOCKED };
        ok
    }

    fn virtual_free(&mut self, stage: usize, i: usize, j: usize) -> bool {
        let m = self.virt.len();
        let known = self.data(stage).vv_state[i * m + j];
        if known != UNKNOWN {
            return known == FREE;
        }
        let ok = self.free(stage, self.virt[i], self.virt[j]);
        let d = self.data(stage);
        d.vv_state[i * m + j] = if ok { FREE } else { BLOCKED };
        d.vv_state[j * m + i] = d.vv_state[i * m + j];
        ok
    }

    fn heuristic(&self, q: Point) -> f64 {
        match &self.p.target {
            Target::Point(g) => distance(q, *g),
            Target::Region { inside, .. } => inside.distance_to(q),
        }
    }

    fn is_goal(&self, stage: usize, v: usize) -> bool {
        if stage + 1 != self.p.stages.len() {
            return false;
        }
        match &self.p.target {
            Target::Point(_) => v == self.n + GOAL,
            Target::Region { inside, outside } => {
                let q = self.point(v);
                v != self.n + GOAL
                    && inside.contains_eps(q, self.p.tol.eps)
                    && outside.is_none_or(|o| !o.contains_eps(q, self.p.tol.eps))
            }
        }
    }

    /// The successors of node `v` in `stage`, with edge lengths.
    fn successors(&mut self, stage: usize, v: usize, out: &mut Vec<(usize, usize, f64)>) {
        out.clear();
        let n = self.n;
        if v < n {
            for i in 0..self.p.roadmap.adj[v].len() {
                let (w, e) = self.p.roadmap.adj[v][i];
                if self.data(stage).node_ok[w as usize] && self.edge_free(stage, e as usize) {
                    out.push((stage, w as usize, self.p.roadmap.edges[e as usize].2));
                }
            }
            for &(i, len) in &self.data(stage).rev[v] {
                out.push((stage, n + i as usize, len));
            }
        } else {
            let i = v - n;
            for &(w, len) in &self.data(stage).vlinks[i] {
                out.push((stage, w as usize, len));
            }
            for j in 0..self.virt.len() {
                if j != i && self.data(stage).node_ok[n + j] && self.virtual_free(stage, i, j) {
                    out.push((stage, n + j, distance(self.virt[i], self.virt[j])));
                }
            }
        }
        if stage + 1 < self.p.stages.len() {
            let q = self.point(v);
            let can_switch = self.p.stages[stage].enter_next.is_some_and(|b| well_inside(&b).contains(q));
            if can_switch && self.data(stage + 1).node_ok[v] {
                out.push((stage + 1, v, 0.0));
            }
        }
    }

    /// The cheapest path as points with the stage each was reached in.
    fn run(&mut self) -> Option<Vec<(usize, Point)>> {
        let width = self.n + self.virt.len();
        let total = self.p.stages.len() * width;
        let mut g = vec![f64::INFINITY; total];
        let mut parent = vec![usize::MAX; total];
        let mut heap = BinaryHeap::new();
        let start_state = self.n + START;
        g[start_state] = 0.0;
        heap.push(Entry { f: self.heuristic(self.p.start), g: 0.0, state: start_state });
        let mut next = Vec::new();
        while let Some(Entry { g: gv, state, .. }) = heap.pop() {
            if gv > g[state] {
                continue;
            }
            let (stage, v) = (state / width, state % width);
            if self.is_goal(stage, v) {
                return Some(self.reconstruct(&parent, state, width));
            }
            // The goal point is a terminal: never expanded past.
            if v == self.n + GOAL {
                continue;
            }
            self.successors(stage, v, &mut next);
            for &(s2, w, len) in &next {
                let st2 = s2 * width + w;
                let g2 = gv + len;
                if g2 < g[st2] {
                    g[st2] = g2;
                    parent[st2] = state;
                    heap.push(Entry { f: g2 + self.heuristic(self.point(w)), g: g2, state: st2 });
                }
            }
        }
        None
    }

    fn reconstruct(&self, parent: &[usize], goal: usize, width: usize) -> Vec<(usize, Point)> {
        let mut out = Vec::new();
        let mut s = goal;
        while s != usize::MAX {
            out.push((s / width, self.point(s % width)));
            s = parent[s];
        }
        out.reverse();
        out
    }
}

/// Where a route may switch to its next region: a quarter of the region's
/// smaller side inside it. A switch on the region's edge lets the path
/// touch the region at a corner and go on into the one after it, so that
/// the base skips the region between readings (and crosses a cell it
/// was not routed through): the monitor then sees a step the skill does
/// not allow.
fn well_inside(b: &PlaneBox) -> PlaneBox {
    let m = 0.25 * b.width().min(b.height());
    PlaneBox { min: [b.min[0] + m, b.min[1] + m], max: [b.max[0] - m, b.max[1] - m] }
}

/// Solves the query: the points of the path, or `None` when the roadmap has
/// no path.
pub(crate) fn solve(p: &Problem) -> Option<Vec<Point>> {
    if p.stages.is_empty() {
        return None;
    }
    let mut search = Search::new(p);
    let raw = search.run()?;
    // Split into legs at stage switches; the switch point ends one leg and
    // starts the next, so shortcuts never skip a region of the route.
    let mut legs: Vec<(usize, Vec<Point>)> = Vec::new();
    for (stage, q) in raw {
        match legs.last_mut() {
            Some((s, pts)) if *s == stage => pts.push(q),
            _ => {
                let mut pts = Vec::new();
                if let Some((_, prev)) = legs.last() {
                    if let Some(&end) = prev.last() {
                        pts.push(end);
                    }
                }
                if pts.last() != Some(&q) {
                    pts.push(q);
                }
                legs.push((stage, pts));
            }
        }
    }
    let mut out: Vec<Point> = Vec::new();
    for (stage, pts) in legs {
        let pts = if p.smooth { shortcut(&pts, |a, b| search.free(stage, a, b)) } else { pts };
        for q in pts {
            if out.last() != Some(&q) {
                out.push(q);
            }
        }
    }
    Some(out)
}

/// Greedy shortcutting: from each kept point jump to the farthest later
/// point it sees directly. Consecutive points always see each other (they
/// were an edge of the search), so this only ever removes corners.
pub(crate) fn shortcut(pts: &[Point], free: impl Fn(Point, Point) -> bool) -> Vec<Point> {
    if pts.len() <= 2 {
        return pts.to_vec();
    }
    let mut out = vec![pts[0]];
    let mut i = 0;
    while i + 1 < pts.len() {
        let mut j = pts.len() - 1;
        while j > i + 1 && !free(pts[i], pts[j]) {
            j -= 1;
        }
        out.push(pts[j]);
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortcut_removes_corners_it_can_see_past() {
        let pts = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]];
        assert_eq!(shortcut(&pts, |_, _| true), vec![[0.0, 0.0], [3.0, 1.0]]);
        // Nothing but the original edges is free: nothing changes.
        let orig = |a: Point, b: Point| distance(a, b) < 1.5;
        assert_eq!(shortcut(&pts, orig), pts.to_vec());
    }

    #[test]
    fn heap_pops_the_smallest_f_then_the_smallest_state() {
        let mut h = BinaryHeap::new();
        h.push(Entry { f: 2.0, g: 0.0, state: 1 });
        h.push(Entry { f: 1.0, g: 0.0, state: 5 });
        h.push(Entry { f: 1.0, g: 0.0, state: 3 });
        let order: Vec<usize> = std::iter::from_fn(|| h.pop().map(|e| e.state)).collect();
        assert_eq!(order, vec![3, 5, 1]);
    }
}
