//! The support polygon of the stance feet and the static stability margin.
//!
//! The support polygon is the convex hull of the stance feet projected on the ground
//! (world x-y). It is built by Andrew's monotone chain on at most six points in fixed
//! arrays (no allocation): sort by (x, y), then build the lower and the upper chain,
//! keeping only left turns (cross product > 0), so collinear and repeated points drop
//! out and the vertices come counter-clockwise.
//!
//! The **static stability margin** of a point c (the centre of mass projected on the
//! ground) is its signed distance to the polygon's boundary: inside, the distance to
//! the nearest edge (positive); outside, minus the distance to the polygon. With fewer
//! than three non-collinear feet the polygon has no interior and the margin is minus
//! the distance to the segment or point (zero on it): the robot is not statically
//! stable (`docs/conventions.md`, "Stability margin").

use nalgebra::Vector2;

/// Convex polygon of up to six vertices, counter-clockwise, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportPolygon {
    vertices: [Vector2<f64>; 6],
    len: usize,
}

#[inline(always)]
fn cross(o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Distance from `p` to the segment `a`–`b`, m.
#[inline(always)]
fn segment_distance(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

impl SupportPolygon {
    /// Convex hull of `points` (at most six are used; extra points are ignored), m.
    ///
    /// ```
    /// use hexabot::hexapod::support_polygon::SupportPolygon;
    /// use nalgebra::Vector2;
    /// let pts = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), Vector2::new(0.5, 0.2),
    ///            Vector2::new(1.0, 1.0), Vector2::new(0.0, 1.0)];
    /// let hull = SupportPolygon::hull(&pts);
    /// assert_eq!(hull.vertices().len(), 4); // the inner point is not a vertex
    /// assert!((hull.area() - 1.0).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn hull(points: &[Vector2<f64>]) -> Self {
        let n = points.len().min(6);
        let mut p = [Vector2::zeros(); 6];
        p[..n].copy_from_slice(&points[..n]);
        // Insertion sort by (x, y): n ≤ 6.
        for i in 1..n {
            let mut j = i;
            while j > 0 && (p[j].x, p[j].y) < (p[j - 1].x, p[j - 1].y) {
                p.swap(j, j - 1);
                j -= 1;
            }
        }
        let mut hull = [Vector2::zeros(); 13];
        let mut k = 0;
        if n < 3 {
            // Zero, one or two points (two possibly equal).
            if n >= 1 {
                hull[0] = p[0];
                k = 1;
            }
            if n == 2 && p[1] != p[0] {
                hull[1] = p[1];
                k = 2;
            }
        } else {
            // Lower chain, left to right.
            for pt in &p[..n] {
                while k >= 2 && cross(&hull[k - 2], &hull[k - 1], pt) <= 0.0 {
                    k -= 1;
                }
                hull[k] = *pt;
                k += 1;
            }
            // Upper chain, right to left.
            let lower = k + 1;
            for pt in p[..n - 1].iter().rev() {
                while k >= lower && cross(&hull[k - 2], &hull[k - 1], pt) <= 0.0 {
                    k -= 1;
                }
                hull[k] = *pt;
                k += 1;
            }
            k -= 1; // the last point repeats the first
            if k == 2 && hull[0] == hull[1] {
                k = 1; // all points coincide
            }
        }
        let mut vertices = [Vector2::zeros(); 6];
        let len = k.min(6);
        vertices[..len].copy_from_slice(&hull[..len]);
        SupportPolygon { vertices, len }
    }

    /// Vertices, counter-clockwise (1 or 2 when degenerate), m.
    pub fn vertices(&self) -> &[Vector2<f64>] {
        &self.vertices[..self.len]
    }

    /// Area, m² (zero when degenerate).
    pub fn area(&self) -> f64 {
        crate::hexapod::robot::polygon_area(self.vertices())
    }

    /// Static stability margin of `point` (the centre of mass on the ground), m: the
    /// distance to the nearest edge when inside (> 0), minus the distance to the polygon
    /// when outside (< 0); for a degenerate polygon (one or two vertices) minus the
    /// distance to it. `None` when there is no foot at all.
    ///
    /// ```
    /// use hexabot::hexapod::support_polygon::SupportPolygon;
    /// use nalgebra::Vector2;
    /// let square = [Vector2::new(0.0, 0.0), Vector2::new(2.0, 0.0), Vector2::new(2.0, 2.0), Vector2::new(0.0, 2.0)];
    /// let hull = SupportPolygon::hull(&square);
    /// assert!((hull.margin(&Vector2::new(1.0, 0.5)).unwrap() - 0.5).abs() < 1e-15);
    /// assert!((hull.margin(&Vector2::new(3.0, 1.0)).unwrap() + 1.0).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn margin(&self, point: &Vector2<f64>) -> Option<f64> {
        let v = self.vertices();
        Some(match v.len() {
            0 => return None,
            1 => -(point - v[0]).norm(),
            2 => -segment_distance(point, &v[0], &v[1]),
            n => {
                let mut inside = true;
                let mut nearest = f64::INFINITY;
                for i in 0..n {
                    let (a, b) = (&v[i], &v[(i + 1) % n]);
                    if cross(a, b, point) < 0.0 {
                        inside = false; // right of a counter-clockwise edge
                    }
                    nearest = nearest.min(segment_distance(point, a, b));
                }
                if inside {
                    nearest
                } else {
                    -nearest
                }
            }
        })
    }
}
