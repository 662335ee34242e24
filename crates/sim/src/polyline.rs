//! A planned path of the base: a polyline, with its length and the point at
//! a given distance along it, which is what a kinematic simulator driving at
//! a fixed speed asks for at every tick.

use serde::{Deserialize, Serialize};

use crate::geometry::GeometryError;
use crate::geometry::{distance, lerp, validate_point, Point};

/// A polyline from its first point to its last. It has at least one point
/// (a path that stays put).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<Point>", into = "Vec<Point>")]
pub struct Polyline {
    points: Vec<Point>,
    /// `cumulative[i]` is the length of the polyline up to `points[i]`;
    /// kept so that `point_at` is a binary search rather than a walk.
    cumulative: Vec<f64>,
}

impl Polyline {
    /// A path through `points`, which must be finite and at least one.
    pub fn new(points: Vec<Point>) -> Result<Polyline, GeometryError> {
        if points.is_empty() {
            return Err(GeometryError::EmptyPath);
        }
        for p in &points {
            validate_point(*p, "path point")?;
        }
        let mut cumulative = Vec::with_capacity(points.len());
        let mut total = 0.0;
        cumulative.push(0.0);
        for w in points.windows(2) {
            total += distance(w[0], w[1]);
            cumulative.push(total);
        }
        Ok(Polyline { points, cumulative })
    }

    /// The corners, from start to end (at least one).
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// The first point.
    pub fn start(&self) -> Point {
        self.points[0]
    }

    /// The last point.
    pub fn end(&self) -> Point {
        self.points[self.points.len() - 1]
    }

    /// The total length of the segments.
    pub fn length(&self) -> f64 {
        self.cumulative[self.cumulative.len() - 1]
    }

    /// The straight pieces, in order.
    pub fn segments(&self) -> impl Iterator<Item = (Point, Point)> + '_ {
        self.points.windows(2).map(|w| (w[0], w[1]))
    }

    /// The point at distance `s` along the path, clamped to its ends (and
    /// the start for a `NaN`), so a simulator can overshoot the last tick.
    pub fn point_at(&self, s: f64) -> Point {
        if s.is_nan() || s <= 0.0 {
            return self.start();
        }
        if s >= self.length() {
            return self.end();
        }
        // The first vertex at or beyond s; s > 0 = cumulative[0] puts it at
        // index 1 or later.
        let i = self.cumulative.partition_point(|&c| c < s).max(1);
        let (c0, c1) = (self.cumulative[i - 1], self.cumulative[i]);
        let t = if c1 > c0 { (s - c0) / (c1 - c0) } else { 0.0 };
        lerp(self.points[i - 1], self.points[i], t)
    }

    /// Points every `step` along the path, the start first and the end last
    /// (also when the length is not a multiple of `step`). A `step` that is
    /// not positive gives just the two ends.
    pub fn resample(&self, step: f64) -> Vec<Point> {
        let len = self.length();
        let mut out = vec![self.start()];
        if step > 0.0 && step.is_finite() {
            let n = (len / step).floor();
            // Bounded so that a tiny step cannot allocate without limit.
            let n = n.min(1_000_000.0) as usize;
            for k in 1..=n {
                let s = k as f64 * step;
                if s < len {
                    out.push(self.point_at(s));
                }
            }
        }
        if len > 0.0 || self.points.len() > 1 {
            out.push(self.end());
        }
        out
    }
}

impl TryFrom<Vec<Point>> for Polyline {
    type Error = GeometryError;

    fn try_from(points: Vec<Point>) -> Result<Polyline, GeometryError> {
        Polyline::new(points)
    }
}

impl From<Polyline> for Vec<Point> {
    fn from(p: Polyline) -> Vec<Point> {
        p.points
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Point, b: Point) -> bool {
        distance(a, b) < 1e-12
    }

    #[test]
    fn length_and_point_at() {
        let p = Polyline::new(vec![[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]).unwrap();
        assert_eq!(p.length(), 7.0);
        assert!(close(p.point_at(0.0), [0.0, 0.0]));
        assert!(close(p.point_at(1.5), [1.5, 0.0]));
        assert!(close(p.point_at(3.0), [3.0, 0.0]));
        assert!(close(p.point_at(5.0), [3.0, 2.0]));
        assert!(close(p.point_at(99.0), [3.0, 4.0]));
        assert!(close(p.point_at(-1.0), [0.0, 0.0]));
        assert!(close(p.point_at(f64::NAN), [0.0, 0.0]));
        assert_eq!(p.segments().count(), 2);
    }

    #[test]
    fn repeated_points_do_not_divide_by_zero() {
        let p = Polyline::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).unwrap();
        assert!(close(p.point_at(1.0), [1.0, 0.0]));
        assert!(close(p.point_at(1.5), [1.5, 0.0]));
    }

    #[test]
    fn resampling_keeps_both_ends() {
        let p = Polyline::new(vec![[0.0, 0.0], [2.5, 0.0]]).unwrap();
        let r = p.resample(1.0);
        assert_eq!(r, vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.5, 0.0]]);
        assert_eq!(p.resample(0.0), vec![[0.0, 0.0], [2.5, 0.0]]);
        let still = Polyline::new(vec![[1.0, 1.0]]).unwrap();
        assert_eq!(still.resample(0.5), vec![[1.0, 1.0]]);
        assert_eq!(still.length(), 0.0);
    }

    #[test]
    fn invalid_paths_are_errors() {
        assert_eq!(Polyline::new(vec![]), Err(GeometryError::EmptyPath));
        assert!(Polyline::new(vec![[0.0, f64::NAN]]).is_err());
    }
}
