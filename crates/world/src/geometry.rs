//! Axis-aligned boxes in one to three dimensions: containment for grounding,
//! adjacency for move skills.

/// A closed axis-aligned box: `bounds[i] = (lo, hi)` along dimension `i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Aabb {
    /// `(lo, hi)` per dimension, one to three of them, `lo <= hi`.
    pub bounds: Vec<(f64, f64)>,
}

/// Slack for comparing coordinates written with a few decimals.
const EPS: f64 = 1e-9;

impl Aabb {
    /// A box, or why it is not one (no dimension, more than three, `lo >= hi`,
    /// or a coordinate that is not finite). A box of no extent along a
    /// dimension holds no pose a sensor would report, touches everything
    /// it borders at a single point and overlaps nothing, so it slipped
    /// through every check and failed at run time.
    pub fn new(bounds: Vec<(f64, f64)>) -> Result<Aabb, String> {
        if bounds.is_empty() || bounds.len() > 3 {
            return Err(format!("a box has 1 to 3 dimensions, this one has {}", bounds.len()));
        }
        for (i, (lo, hi)) in bounds.iter().enumerate() {
            if !lo.is_finite() || !hi.is_finite() {
                return Err(format!("dimension {i}: bounds must be finite numbers"));
            }
            if lo > hi {
                return Err(format!("dimension {i}: lower bound {lo} is above upper bound {hi}"));
            }
            if hi - lo <= EPS {
                return Err(format!("dimension {i}: the box has no extent ({lo} to {hi}): give it a size above 0"));
            }
        }
        Ok(Aabb { bounds })
    }

    /// Number of dimensions.
    pub fn dims(&self) -> usize {
        self.bounds.len()
    }

    /// Whether a point lies in the box (boundary included). Coordinates
    /// beyond the box's dimensions are ignored, so a floor region drawn in
    /// the plane contains a base pose given with a height. `None` when the
    /// point has fewer coordinates than the box.
    pub fn contains(&self, p: &[f64]) -> Option<bool> {
        if p.len() < self.bounds.len() {
            return None;
        }
        Some(self.bounds.iter().zip(p).all(|((lo, hi), x)| *x >= lo - EPS && *x <= hi + EPS))
    }

    /// The centre point.
    pub fn center(&self) -> Vec<f64> {
        self.bounds.iter().map(|(lo, hi)| (lo + hi) / 2.0).collect()
    }

    /// Two boxes are adjacent when they share a face (a piece of boundary
    /// of dimension n-1): they touch or overlap along every dimension and at
    /// most one of those contacts is a single point. Boxes meeting only at a
    /// corner are not adjacent: a robot cannot drive through a corner. Only
    /// the dimensions both boxes have are compared.
    pub fn adjacent(&self, other: &Aabb) -> bool {
        let n = self.dims().min(other.dims());
        let mut degenerate = 0;
        for i in 0..n {
            let (a0, a1) = self.bounds[i];
            let (b0, b1) = other.bounds[i];
            let lo = a0.max(b0);
            let hi = a1.min(b1);
            if hi < lo - EPS {
                return false;
            }
            if hi - lo <= EPS {
                degenerate += 1;
            }
        }
        degenerate <= 1
    }

    /// Whether both boxes have the same dimensions and bounds (two regions
    /// drawn with one box cannot be told apart by a pose).
    pub fn same_as(&self, other: &Aabb) -> bool {
        self.dims() == other.dims()
            && self.bounds.iter().zip(&other.bounds).all(|(a, b)| (a.0 - b.0).abs() <= EPS && (a.1 - b.1).abs() <= EPS)
    }

    /// Whether the interiors overlap (regions of one type must not).
    pub fn overlaps(&self, other: &Aabb) -> bool {
        let n = self.dims().min(other.dims());
        (0..n).all(|i| {
            let (a0, a1) = self.bounds[i];
            let (b0, b1) = other.bounds[i];
            a0.max(b0) < a1.min(b1) - EPS
        })
    }
}

/// Euclidean distance over the coordinates both points have.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b(v: &[(f64, f64)]) -> Aabb {
        Aabb::new(v.to_vec()).unwrap()
    }

    #[test]
    fn contains_includes_the_boundary_and_ignores_extra_coordinates() {
        let r = b(&[(0.0, 1.0), (0.0, 2.0)]);
        assert_eq!(r.contains(&[1.0, 2.0]), Some(true));
        assert_eq!(r.contains(&[0.5, 1.0, 7.0]), Some(true));
        assert_eq!(r.contains(&[1.5, 1.0]), Some(false));
        assert_eq!(r.contains(&[0.5]), None);
    }

    #[test]
    fn adjacency_needs_a_shared_face_not_a_corner() {
        let a = b(&[(0.0, 1.0), (0.0, 1.0)]);
        assert!(a.adjacent(&b(&[(1.0, 2.0), (0.5, 3.0)])));
        assert!(!a.adjacent(&b(&[(1.0, 2.0), (1.0, 2.0)])), "corner only");
        assert!(!a.adjacent(&b(&[(1.5, 2.0), (0.0, 1.0)])), "gap");
        let line = b(&[(0.0, 1.0)]);
        assert!(line.adjacent(&b(&[(1.0, 3.0)])));
    }

    #[test]
    fn malformed_boxes_are_rejected() {
        assert!(Aabb::new(vec![]).is_err());
        assert!(Aabb::new(vec![(1.0, 0.0)]).is_err());
        assert!(Aabb::new(vec![(0.0, f64::NAN)]).is_err());
        assert!(Aabb::new(vec![(0.0, 1.0); 4]).is_err());
        let flat = Aabb::new(vec![(0.0, 1.0), (2.0, 2.0)]).unwrap_err();
        assert_eq!(flat, "dimension 1: the box has no extent (2 to 2): give it a size above 0");
    }

    #[test]
    fn same_box_is_within_the_slack() {
        let a = b(&[(0.0, 1.0), (0.0, 1.0)]);
        assert!(a.same_as(&b(&[(0.0, 1.0), (0.0, 1.0 + 1e-12)])));
        assert!(!a.same_as(&b(&[(0.0, 1.0), (0.0, 1.5)])));
        assert!(!a.same_as(&b(&[(0.0, 1.0)])), "a different number of dimensions");
    }

    #[test]
    fn overlap_is_about_interiors() {
        let a = b(&[(0.0, 1.0), (0.0, 1.0)]);
        assert!(!a.overlaps(&b(&[(1.0, 2.0), (0.0, 1.0)])));
        assert!(a.overlaps(&b(&[(0.5, 2.0), (0.5, 1.0)])));
    }
}
