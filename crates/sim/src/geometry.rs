//! Plane geometry for the base: points, closed axis-aligned boxes, and the
//! exact segment tests the planner's edges are checked with.
//!
//! The base moves in the plane, so everything here is 2-D. Regions of the
//! abstraction may have 1 to 3 dimensions; [`PlaneBox::from_bounds`] projects
//! them: a 3-D region keeps its footprint (x, y), a 1-D region (an interval
//! along x) spans the whole workspace along y.
//!
//! All boxes are closed. A segment collides with an obstacle when it touches
//! it, even at a single boundary point; a segment is allowed when every point
//! of it lies in the union of the allowed boxes. Both tests are exact (slab
//! clipping, no sampling along the segment), up to a tolerance `eps` that
//! only ever widens the allowed boxes, so regions of a partition written with
//! a few decimals still meet.

use serde::{Deserialize, Serialize};

/// A position of the base in the plane.
pub type Point = [f64; 2];

/// A box or a point that is not usable as geometry.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A coordinate is `NaN` or infinite.
    #[error("{what}: coordinates must be finite numbers, got {value:?}")]
    NotFinite {
        /// What the coordinates belong to, for the message.
        what: String,
        /// The coordinates as given.
        value: Vec<f64>,
    },
    /// A box whose lower corner is above its upper corner on some axis.
    #[error("{what}: lower corner {min:?} is above upper corner {max:?}")]
    Inverted {
        /// The box, for the message.
        what: String,
        /// The lower corner as given.
        min: Point,
        /// The upper corner as given.
        max: Point,
    },
    /// Region bounds with no or more than three axes.
    #[error("{what}: a box has 1 to 3 dimensions, this one has {dims}")]
    Dimensions {
        /// The region, for the message.
        what: String,
        /// How many axes the bounds have.
        dims: usize,
    },
    /// A polyline without points.
    #[error("a path needs at least one point")]
    EmptyPath,
}

/// A closed axis-aligned box in the plane, `min <= max` componentwise.
///
/// Not [`mend_world::Aabb`]: that is a region of the abstraction, with 1 to
/// 3 axes of bounds; this is its footprint where the base drives, always
/// two axes, `Copy`, with the planner's exact segment tests
/// ([`PlaneBox::from_bounds`] projects one onto the other).
///
/// The fields are public so that other crates convert their boxes with a
/// struct literal; every planner entry point validates the boxes it is given
/// ([`PlaneBox::validate`]), so a hand-built box with `NaN` or `min > max` is
/// reported, not trusted.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlaneBox {
    /// The lower-left corner.
    pub min: Point,
    /// The upper-right corner.
    pub max: Point,
}

/// How two boxes meet, up to the tolerance they were compared with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Contact {
    /// They are apart.
    Disjoint,
    /// They share only a corner point: a base cannot pass between them.
    Corner,
    /// They share a piece of boundary of positive length (the returned box
    /// is that piece, with zero extent across it).
    Face(PlaneBox),
    /// Their interiors overlap (the returned box is the overlap).
    Overlap(PlaneBox),
}

impl PlaneBox {
    /// A box from two corners, or why it is not one.
    pub fn new(min: Point, max: Point) -> Result<PlaneBox, GeometryError> {
        let b = PlaneBox { min, max };
        b.validate("box")?;
        Ok(b)
    }

    /// Checks that the coordinates are finite and `min <= max`; `what` names
    /// the box in the error.
    pub fn validate(&self, what: &str) -> Result<(), GeometryError> {
        let coords = [self.min[0], self.min[1], self.max[0], self.max[1]];
        if coords.iter().any(|c| !c.is_finite()) {
            return Err(GeometryError::NotFinite { what: what.to_string(), value: coords.to_vec() });
        }
        if self.min[0] > self.max[0] || self.min[1] > self.max[1] {
            return Err(GeometryError::Inverted { what: what.to_string(), min: self.min, max: self.max });
        }
        Ok(())
    }

    /// Projects a box of 1 to 3 dimensions, given as `(lo, hi)` per dimension
    /// (the shape regions of the abstraction have), onto the plane the base
    /// drives in. A missing y extent is taken from `plane` (usually the
    /// workspace bounds); a z extent is dropped.
    pub fn from_bounds(bounds: &[(f64, f64)], plane: &PlaneBox) -> Result<PlaneBox, GeometryError> {
        let b = match bounds {
            [x] => PlaneBox { min: [x.0, plane.min[1]], max: [x.1, plane.max[1]] },
            [x, y] | [x, y, _] => PlaneBox { min: [x.0, y.0], max: [x.1, y.1] },
            _ => return Err(GeometryError::Dimensions { what: "region".to_string(), dims: bounds.len() }),
        };
        b.validate("region")?;
        Ok(b)
    }

    /// The extent along x.
    pub fn width(&self) -> f64 {
        self.max[0] - self.min[0]
    }

    /// The extent along y.
    pub fn height(&self) -> f64 {
        self.max[1] - self.min[1]
    }

    /// Width times height (zero for a segment or a point).
    pub fn area(&self) -> f64 {
        self.width() * self.height()
    }

    /// Length of the diagonal: the scale tolerances are taken relative to.
    pub fn diagonal(&self) -> f64 {
        self.width().hypot(self.height())
    }

    /// The midpoint of the box.
    pub fn center(&self) -> Point {
        [(self.min[0] + self.max[0]) / 2.0, (self.min[1] + self.max[1]) / 2.0]
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: Point) -> bool {
        self.contains_eps(p, 0.0)
    }

    /// Whether `p` lies in the box grown by `eps` on every side.
    pub fn contains_eps(&self, p: Point, eps: f64) -> bool {
        (0..2).all(|i| p[i] >= self.min[i] - eps && p[i] <= self.max[i] + eps)
    }

    /// Whether `other` lies inside this box (grown by `eps`).
    pub fn contains_box(&self, other: &PlaneBox, eps: f64) -> bool {
        self.contains_eps(other.min, eps) && self.contains_eps(other.max, eps)
    }

    /// The box grown by `r >= 0` on every side.
    pub fn inflate(&self, r: f64) -> PlaneBox {
        PlaneBox { min: [self.min[0] - r, self.min[1] - r], max: [self.max[0] + r, self.max[1] + r] }
    }

    /// Euclidean distance from `p` to the box (0 inside).
    pub fn distance_to(&self, p: Point) -> f64 {
        let dx = (self.min[0] - p[0]).max(p[0] - self.max[0]).max(0.0);
        let dy = (self.min[1] - p[1]).max(p[1] - self.max[1]).max(0.0);
        dx.hypot(dy)
    }

    /// The point of the box nearest to `p`.
    pub fn clamp(&self, p: Point) -> Point {
        [p[0].clamp(self.min[0], self.max[0]), p[1].clamp(self.min[1], self.max[1])]
    }

    /// The closed intersection, possibly of zero extent, if any.
    pub fn intersection(&self, other: &PlaneBox) -> Option<PlaneBox> {
        let min = [self.min[0].max(other.min[0]), self.min[1].max(other.min[1])];
        let max = [self.max[0].min(other.max[0]), self.max[1].min(other.max[1])];
        (min[0] <= max[0] && min[1] <= max[1]).then_some(PlaneBox { min, max })
    }

    /// How the two boxes meet when gaps and extents up to `eps` count as
    /// zero.
    pub fn contact(&self, other: &PlaneBox, eps: f64) -> Contact {
        let mut lo = [0.0; 2];
        let mut hi = [0.0; 2];
        let mut thin = [false; 2];
        for i in 0..2 {
            lo[i] = self.min[i].max(other.min[i]);
            hi[i] = self.max[i].min(other.max[i]);
            if hi[i] < lo[i] - eps {
                return Contact::Disjoint;
            }
            thin[i] = hi[i] - lo[i] <= eps;
            if thin[i] {
                // A gap below eps: the contact lies midway.
                let mid = (lo[i] + hi[i]) / 2.0;
                lo[i] = mid;
                hi[i] = mid;
            }
        }
        let b = PlaneBox { min: lo, max: hi };
        match thin {
            [true, true] => Contact::Corner,
            [false, false] => Contact::Overlap(b),
            _ => Contact::Face(b),
        }
    }

    /// The parameter interval `[t0, t1] ⊆ [0, 1]` of the points of segment
    /// `a + t (b - a)` inside the closed box, by the slab method: exact up to
    /// rounding, no sampling.
    pub fn clip_segment(&self, a: Point, b: Point) -> Option<(f64, f64)> {
        let mut t0: f64 = 0.0;
        let mut t1: f64 = 1.0;
        for i in 0..2 {
            let d = b[i] - a[i];
            if d == 0.0 {
                // Parallel to this slab: either always inside it or never.
                if a[i] < self.min[i] || a[i] > self.max[i] {
                    return None;
                }
                continue;
            }
            let (mut s0, mut s1) = ((self.min[i] - a[i]) / d, (self.max[i] - a[i]) / d);
            if s0 > s1 {
                std::mem::swap(&mut s0, &mut s1);
            }
            t0 = t0.max(s0);
            t1 = t1.min(s1);
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }

    /// Whether the segment touches the closed box.
    pub fn touches_segment(&self, a: Point, b: Point) -> bool {
        self.clip_segment(a, b).is_some()
    }
}

/// The Euclidean distance between two points.
pub fn distance(a: Point, b: Point) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// The point a fraction `t` of the way from `a` to `b` (`t` in `[0, 1]`
/// stays on the segment).
pub fn lerp(a: Point, b: Point, t: f64) -> Point {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// Checks that a point has finite coordinates; `what` names it in the error.
pub fn validate_point(p: Point, what: &str) -> Result<(), GeometryError> {
    if p.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(GeometryError::NotFinite { what: what.to_string(), value: p.to_vec() })
    }
}

/// Whether `target` is covered by the union of `boxes` (each grown by
/// `eps`): subtract the boxes one by one and see whether any piece of
/// positive area is left. Exact, and cheap for the handful of boxes a region
/// touches.
pub fn box_covered(target: &PlaneBox, boxes: &[PlaneBox], eps: f64) -> bool {
    let mut pieces = vec![*target];
    for b in boxes {
        let b = b.inflate(eps);
        let mut next = Vec::with_capacity(pieces.len());
        for p in pieces {
            subtract(&p, &b, &mut next);
        }
        pieces = next;
        if pieces.is_empty() {
            return true;
        }
    }
    false
}

/// Pushes closed pieces whose union is the closure of `p \ b`, each of
/// positive area (pieces of zero area are points the closed `b` covers, or
/// boundaries of pieces already pushed).
fn subtract(p: &PlaneBox, b: &PlaneBox, out: &mut Vec<PlaneBox>) {
    let overlaps = p.min[0] < b.max[0] && b.min[0] < p.max[0] && p.min[1] < b.max[1] && b.min[1] < p.max[1];
    if !overlaps {
        if p.width() > 0.0 && p.height() > 0.0 {
            out.push(*p);
        }
        return;
    }
    if p.min[0] < b.min[0] {
        out.push(PlaneBox { min: p.min, max: [b.min[0], p.max[1]] });
    }
    if p.max[0] > b.max[0] {
        out.push(PlaneBox { min: [b.max[0], p.min[1]], max: p.max });
    }
    let x0 = p.min[0].max(b.min[0]);
    let x1 = p.max[0].min(b.max[0]);
    if p.min[1] < b.min[1] {
        out.push(PlaneBox { min: [x0, p.min[1]], max: [x1, b.min[1]] });
    }
    if p.max[1] > b.max[1] {
        out.push(PlaneBox { min: [x0, b.max[1]], max: [x1, p.max[1]] });
    }
}

/// Tolerances of the union test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnionTolerance {
    /// Gaps and overshoots up to this distance are ignored (boxes are grown
    /// by it).
    pub eps: f64,
    /// Where the segment passes from one box into another, the square of
    /// this half-width around the crossing must lie in the union. This is
    /// what keeps an edge from slipping between two boxes that meet only at
    /// a corner (a point of both, so a plain coverage test would pass it),
    /// and from squeezing through a shared face shorter than twice this.
    pub margin: f64,
}

/// Whether the whole segment `a`-`b` lies in the union of `boxes`.
///
/// Each box is clipped against the segment; the covered parameter intervals
/// must cover `[0, 1]`. Coverage alone would accept a segment through the
/// common corner of two diagonal boxes, so where the segment changes boxes
/// and no single box holds it for `margin` either side of the crossing, the
/// neighbourhood of the crossing must be covered too.
pub fn segment_within_union(a: Point, b: Point, boxes: &[PlaneBox], tol: UnionTolerance) -> bool {
    let len = distance(a, b);
    if len == 0.0 {
        return boxes.iter().any(|bx| bx.contains_eps(a, tol.eps));
    }
    let spans: Vec<(f64, f64)> = boxes.iter().filter_map(|bx| bx.inflate(tol.eps).clip_segment(a, b)).collect();
    let gap_t = tol.eps / len;
    let junction_t = tol.margin / len;
    // Greedy interval cover: from what is covered so far, continue with the
    // span reaching farthest. Each switch between spans is a crossing into
    // another box; it is safe when some single box (convex) holds the
    // segment for `margin` on both sides of it, and otherwise needs its
    // neighbourhood covered.
    let mut reach: f64 = 0.0;
    loop {
        let best = spans.iter().filter(|s| s.0 <= reach + gap_t).map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
        if best <= reach + gap_t {
            return false;
        }
        if reach > 0.0 {
            let (lo, hi) = ((reach - junction_t).max(0.0), (reach + junction_t).min(1.0));
            let straddled = spans.iter().any(|s| s.0 <= lo + gap_t && s.1 >= hi - gap_t);
            if !straddled {
                let q = lerp(a, b, reach);
                let m = tol.margin;
                let around = PlaneBox { min: [q[0] - m, q[1] - m], max: [q[0] + m, q[1] + m] };
                if !box_covered(&around, boxes, tol.eps) {
                    return false;
                }
            }
        }
        reach = best;
        if reach >= 1.0 - gap_t {
            return true;
        }
    }
}

/// Whether the segment touches any of the (closed) obstacles.
pub fn segment_hits_any(a: Point, b: Point, obstacles: &[PlaneBox]) -> bool {
    obstacles.iter().any(|o| o.touches_segment(a, b))
}

/// The straight-edge test of the planner: inside the allowed union and
/// touching no obstacle.
pub fn segment_is_free(a: Point, b: Point, allowed: &[PlaneBox], obstacles: &[PlaneBox], tol: UnionTolerance) -> bool {
    !segment_hits_any(a, b, obstacles) && segment_within_union(a, b, allowed, tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bx(x0: f64, y0: f64, x1: f64, y1: f64) -> PlaneBox {
        PlaneBox::new([x0, y0], [x1, y1]).unwrap()
    }

    const TOL: UnionTolerance = UnionTolerance { eps: 1e-9, margin: 1e-6 };

    #[test]
    fn malformed_boxes_are_rejected() {
        assert!(matches!(PlaneBox::new([1.0, 0.0], [0.0, 1.0]), Err(GeometryError::Inverted { .. })));
        assert!(matches!(PlaneBox::new([0.0, f64::NAN], [1.0, 1.0]), Err(GeometryError::NotFinite { .. })));
        assert!(matches!(PlaneBox::new([0.0, 0.0], [f64::INFINITY, 1.0]), Err(GeometryError::NotFinite { .. })));
        assert!(PlaneBox::new([0.0, 0.0], [0.0, 1.0]).is_ok(), "zero width is a valid (degenerate) box");
    }

    #[test]
    fn projection_of_one_and_three_dimensional_regions() {
        let plane = bx(0.0, -1.0, 10.0, 4.0);
        assert_eq!(PlaneBox::from_bounds(&[(2.0, 3.0)], &plane).unwrap(), bx(2.0, -1.0, 3.0, 4.0));
        assert_eq!(
            PlaneBox::from_bounds(&[(2.0, 3.0), (0.0, 1.0), (0.5, 0.9)], &plane).unwrap(),
            bx(2.0, 0.0, 3.0, 1.0)
        );
        assert!(matches!(PlaneBox::from_bounds(&[], &plane), Err(GeometryError::Dimensions { dims: 0, .. })));
        assert!(PlaneBox::from_bounds(&[(3.0, 2.0), (0.0, 1.0)], &plane).is_err());
    }

    #[test]
    fn point_in_box_includes_the_boundary() {
        let b = bx(0.0, 0.0, 1.0, 2.0);
        assert!(b.contains([1.0, 2.0]));
        assert!(b.contains([0.5, 0.0]));
        assert!(!b.contains([1.0 + 1e-12, 1.0]));
        assert!(b.contains_eps([1.0 + 1e-12, 1.0], 1e-9));
        assert_eq!(b.distance_to([4.0, 6.0]), 5.0);
        assert_eq!(b.distance_to([0.5, 0.5]), 0.0);
        assert_eq!(b.clamp([4.0, -1.0]), [1.0, 0.0]);
        assert_eq!(b.intersection(&bx(0.5, 1.0, 3.0, 3.0)), Some(bx(0.5, 1.0, 1.0, 2.0)));
        assert_eq!(b.intersection(&bx(1.5, 0.0, 3.0, 3.0)), None);
    }

    #[test]
    fn slab_clipping_is_exact() {
        let b = bx(1.0, 1.0, 2.0, 2.0);
        assert_eq!(b.clip_segment([0.0, 1.5], [3.0, 1.5]), Some((1.0 / 3.0, 2.0 / 3.0)));
        assert_eq!(b.clip_segment([0.0, 0.0], [0.5, 3.0]), None);
        // Grazing a corner is touching.
        assert!(b.touches_segment([0.0, 2.0], [2.0, 0.0]));
        assert!(!b.touches_segment([0.0, 2.0 - 1e-9], [2.0 - 1e-9, 0.0]));
        // Running along an edge is touching; parallel just outside is not.
        assert!(b.touches_segment([0.0, 2.0], [3.0, 2.0]));
        assert!(!b.touches_segment([0.0, 2.000001], [3.0, 2.000001]));
        // A degenerate segment is a point test.
        assert_eq!(b.clip_segment([1.5, 1.5], [1.5, 1.5]), Some((0.0, 1.0)));
        assert_eq!(b.clip_segment([0.5, 1.5], [0.5, 1.5]), None);
        // Segments ending inside.
        assert_eq!(b.clip_segment([1.5, 1.5], [3.0, 1.5]), Some((0.0, 1.0 / 3.0)));
    }

    #[test]
    fn contact_classification() {
        let a = bx(0.0, 0.0, 1.0, 1.0);
        assert_eq!(a.contact(&bx(1.0, 0.5, 2.0, 3.0), 1e-9), Contact::Face(bx(1.0, 0.5, 1.0, 1.0)));
        assert_eq!(a.contact(&bx(1.0, 1.0, 2.0, 2.0), 1e-9), Contact::Corner);
        assert_eq!(a.contact(&bx(1.5, 0.0, 2.0, 1.0), 1e-9), Contact::Disjoint);
        assert_eq!(a.contact(&bx(0.5, 0.5, 2.0, 2.0), 1e-9), Contact::Overlap(bx(0.5, 0.5, 1.0, 1.0)));
        // A rounding gap between neighbours of a partition still is a face.
        assert!(matches!(a.contact(&bx(1.0 + 1e-12, 0.0, 2.0, 1.0), 1e-9), Contact::Face(_)));
    }

    #[test]
    fn covering_by_subtraction() {
        let target = bx(0.0, 0.0, 2.0, 2.0);
        let halves = [bx(0.0, 0.0, 1.0, 2.0), bx(1.0, 0.0, 2.0, 2.0)];
        assert!(box_covered(&target, &halves, 0.0));
        let quarters = [bx(0.0, 0.0, 1.0, 1.0), bx(1.0, 1.0, 2.0, 2.0), bx(1.0, 0.0, 2.0, 1.0)];
        assert!(!box_covered(&target, &quarters, 0.0));
        let ring =
            [bx(-1.0, -1.0, 3.0, 0.5), bx(-1.0, 1.5, 3.0, 3.0), bx(-1.0, -1.0, 0.5, 3.0), bx(1.5, -1.0, 3.0, 3.0)];
        assert!(!box_covered(&target, &ring, 0.0), "a hole in the middle");
        assert!(box_covered(&target, &[bx(0.0, 0.0, 2.0, 1.0 - 1e-12), bx(0.0, 1.0, 2.0, 2.0)], 1e-9));
    }

    #[test]
    fn segment_across_a_shared_face_is_within_the_union() {
        let boxes = [bx(0.0, 0.0, 1.0, 1.0), bx(1.0, 0.0, 2.0, 1.0)];
        assert!(segment_within_union([0.2, 0.2], [1.8, 0.9], &boxes, TOL));
        assert!(!segment_within_union([0.2, 0.2], [1.8, 1.1], &boxes, TOL));
        // Overlapping boxes.
        let boxes = [bx(0.0, 0.0, 1.2, 1.0), bx(0.8, 0.0, 2.0, 1.0)];
        assert!(segment_within_union([0.1, 0.5], [1.9, 0.5], &boxes, TOL));
    }

    #[test]
    fn segment_through_a_corner_is_not_within_the_union() {
        let diagonal = [bx(0.0, 0.0, 1.0, 1.0), bx(1.0, 1.0, 2.0, 2.0)];
        // Both end points inside, every point of the segment in a closed box:
        // only the junction test rejects it.
        assert!(!segment_within_union([0.5, 0.5], [1.5, 1.5], &diagonal, TOL));
        // Four boxes around the corner make the same segment fine.
        let four = [bx(0.0, 0.0, 1.0, 1.0), bx(1.0, 1.0, 2.0, 2.0), bx(1.0, 0.0, 2.0, 1.0), bx(0.0, 1.0, 1.0, 2.0)];
        assert!(segment_within_union([0.5, 0.5], [1.5, 1.5], &four, TOL));
    }

    #[test]
    fn segment_through_a_short_face_needs_the_margin() {
        // The boxes share x = 1 for y in [0.9, 1.0].
        let boxes = [bx(0.0, 0.0, 1.0, 1.0), bx(1.0, 0.9, 2.0, 2.0)];
        assert!(segment_within_union([0.5, 0.95], [1.5, 0.95], &boxes, TOL));
        let wide = UnionTolerance { eps: 1e-9, margin: 0.1 };
        assert!(!segment_within_union([0.5, 0.95], [1.5, 0.95], &boxes, wide));
        assert!(!segment_within_union([0.5, 0.5], [1.5, 1.5], &boxes, TOL), "crosses below the shared face");
    }

    #[test]
    fn segments_starting_on_a_boundary_are_fine() {
        let boxes = [bx(0.0, 0.0, 1.0, 1.0), bx(1.0, 0.0, 2.0, 1.0)];
        // Start on the shared face, right next to the outer wall.
        assert!(segment_within_union([1.0, 1e-8], [1.5, 0.5], &boxes, TOL));
        assert!(segment_within_union([1.0, 1e-8], [0.5, 0.5], &boxes, TOL));
        assert!(segment_within_union([0.3, 0.3], [0.3, 0.3], &boxes, TOL));
        assert!(!segment_within_union([3.0, 0.3], [3.0, 0.3], &boxes, TOL));
        assert!(!segment_within_union([0.3, 0.3], [0.3, 0.3], &[], TOL));
    }

    #[test]
    fn free_segments_avoid_touching_obstacles() {
        let allowed = [bx(0.0, 0.0, 4.0, 1.0)];
        let cone = [bx(1.0, 0.4, 1.2, 0.6)];
        assert!(!segment_is_free([0.1, 0.5], [3.0, 0.5], &allowed, &cone, TOL));
        assert!(segment_is_free([0.1, 0.2], [3.0, 0.2], &allowed, &cone, TOL));
        assert!(!segment_is_free([0.1, 0.6], [3.0, 0.6], &allowed, &cone, TOL), "grazing counts");
    }
}
