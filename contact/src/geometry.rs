//! Planar geometry: vectors, poses, half-planes, boxes and polygon utilities.
//!
//! Everything here is plain `f64` arithmetic with no tolerance hidden inside: functions that
//! need a tolerance take it as an argument. Angles are in radians, counter-clockwise positive.
//! The 2-D cross product `a × b` is the scalar `a.x·b.y − a.y·b.x`.

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

use serde::{Deserialize, Serialize};

/// A point or vector in the plane.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec2 {
    /// First coordinate (m, or N for a force).
    pub x: f64,
    /// Second coordinate (m, or N for a force).
    pub y: f64,
}

impl Vec2 {
    /// The zero vector.
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    /// A vector from its coordinates.
    pub const fn new(x: f64, y: f64) -> Vec2 {
        Vec2 { x, y }
    }

    /// A vector from a `[x, y]` array.
    pub const fn from_array(a: [f64; 2]) -> Vec2 {
        Vec2 { x: a[0], y: a[1] }
    }

    /// The `[x, y]` array of this vector.
    pub const fn to_array(self) -> [f64; 2] {
        [self.x, self.y]
    }

    /// Dot product.
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    /// Scalar 2-D cross product `self × o = self.x·o.y − self.y·o.x`.
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }

    /// Euclidean norm.
    pub fn norm(self) -> f64 {
        self.x.hypot(self.y)
    }

    /// Largest absolute coordinate (the ∞-norm).
    pub fn max_abs(self) -> f64 {
        self.x.abs().max(self.y.abs())
    }

    /// The unit vector along `self`, or `None` for a vector shorter than `1e-300`.
    pub fn normalized(self) -> Option<Vec2> {
        let n = self.norm();
        if n > 1e-300 && n.is_finite() {
            Some(self * (1.0 / n))
        } else {
            None
        }
    }

    /// The vector turned by +90° (counter-clockwise): `(−y, x)`.
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }

    /// The vector rotated counter-clockwise by `theta` radians.
    pub fn rotated(self, theta: f64) -> Vec2 {
        let (s, c) = theta.sin_cos();
        Vec2::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }

    /// Whether both coordinates are finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl AddAssign for Vec2 {
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, s: f64) -> Vec2 {
        Vec2::new(self.x * s, self.y * s)
    }
}

impl Mul<Vec2> for f64 {
    type Output = Vec2;
    fn mul(self, v: Vec2) -> Vec2 {
        v * self
    }
}

/// The pose of the object's body frame in the world: position of its origin (the centre of
/// mass, see [`crate::scene`]) and orientation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// x of the body-frame origin in the world (m).
    pub x: f64,
    /// y of the body-frame origin in the world (m).
    pub y: f64,
    /// Orientation (rad, counter-clockwise).
    pub theta: f64,
}

impl Pose {
    /// A pose from its coordinates.
    pub const fn new(x: f64, y: f64, theta: f64) -> Pose {
        Pose { x, y, theta }
    }

    /// A pose from an `[x, y, θ]` array.
    pub const fn from_array(a: [f64; 3]) -> Pose {
        Pose { x: a[0], y: a[1], theta: a[2] }
    }

    /// The `[x, y, θ]` array of this pose.
    pub const fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.theta]
    }

    /// The position `q_t` of the body-frame origin.
    pub fn position(self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// A body-frame vector expressed in the world frame (rotation only): `R(θ)·v`.
    pub fn rotate(self, v: Vec2) -> Vec2 {
        v.rotated(self.theta)
    }

    /// A body-frame point expressed in the world frame: `q_t + R(θ)·p`.
    pub fn to_world(self, p: Vec2) -> Vec2 {
        self.position() + self.rotate(p)
    }

    /// A world point expressed in the body frame: `R(θ)ᵀ·(p − q_t)`.
    pub fn to_body(self, p: Vec2) -> Vec2 {
        (p - self.position()).rotated(-self.theta)
    }

    /// Component-wise `a·self + b·other`, used for finite differences of poses.
    pub fn combine(self, a: f64, other: Pose, b: f64) -> Pose {
        Pose::new(a * self.x + b * other.x, a * self.y + b * other.y, a * self.theta + b * other.theta)
    }

    /// Whether every coordinate is finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }
}

/// A half-plane `{ p : a·p ≤ b }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HalfPlane {
    /// The outward normal (not necessarily unit length; never zero in a validated scene).
    pub a: Vec2,
    /// The offset.
    pub b: f64,
}

impl HalfPlane {
    /// A half-plane `a·p ≤ b`.
    pub const fn new(a: Vec2, b: f64) -> HalfPlane {
        HalfPlane { a, b }
    }

    /// The same half-plane with a unit normal (`None` when `a` is zero).
    pub fn normalized(self) -> Option<HalfPlane> {
        let n = self.a.norm();
        if n > 1e-300 && n.is_finite() {
            Some(HalfPlane::new(self.a * (1.0 / n), self.b / n))
        } else {
            None
        }
    }

    /// `a·p − b`: non-positive inside; for a unit normal, the signed distance to the boundary.
    pub fn violation(self, p: Vec2) -> f64 {
        self.a.dot(p) - self.b
    }

    /// Whether `a·p ≤ b + tol`.
    pub fn contains(self, p: Vec2, tol: f64) -> bool {
        self.violation(p) <= tol
    }

    /// A body-frame half-plane moved to the world frame by `pose`:
    /// `a·R(θ)ᵀ(p − q) ≤ b` becomes `(R(θ)a)·p ≤ b + (R(θ)a)·q`.
    pub fn to_world(self, pose: Pose) -> HalfPlane {
        let a = pose.rotate(self.a);
        HalfPlane::new(a, self.b + a.dot(pose.position()))
    }
}

/// An axis-aligned box `[min.x, max.x] × [min.y, max.y]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// A box from its corners.
    pub const fn new(min: Vec2, max: Vec2) -> Aabb {
        Aabb { min, max }
    }

    /// The smallest box holding all `points` (`None` for no points).
    pub fn around(points: impl IntoIterator<Item = Vec2>) -> Option<Aabb> {
        let mut it = points.into_iter();
        let first = it.next()?;
        let mut b = Aabb::new(first, first);
        for p in it {
            b.include(p);
        }
        Some(b)
    }

    /// Grows the box to hold `p`.
    pub fn include(&mut self, p: Vec2) {
        self.min.x = self.min.x.min(p.x);
        self.min.y = self.min.y.min(p.y);
        self.max.x = self.max.x.max(p.x);
        self.max.y = self.max.y.max(p.y);
    }

    /// Width (x extent).
    pub fn width(&self) -> f64 {
        self.max.x - self.min.x
    }

    /// Height (y extent).
    pub fn height(&self) -> f64 {
        self.max.y - self.min.y
    }

    /// How far `p` lies outside the box (0 inside), in the ∞-norm.
    pub fn excess(&self, p: Vec2) -> f64 {
        let dx = (self.min.x - p.x).max(p.x - self.max.x).max(0.0);
        let dy = (self.min.y - p.y).max(p.y - self.max.y).max(0.0);
        dx.max(dy)
    }

    /// The box grown by `m` on every side.
    pub fn inflated(&self, m: f64) -> Aabb {
        Aabb::new(self.min - Vec2::new(m, m), self.max + Vec2::new(m, m))
    }
}

/// The closest point of segment `[a, b]` to `p`, and its parameter `s ∈ [0, 1]` (`a + s·(b − a)`).
pub fn closest_on_segment(a: Vec2, b: Vec2, p: Vec2) -> (Vec2, f64) {
    let d = b - a;
    let l2 = d.dot(d);
    let s = if l2 > 0.0 { ((p - a).dot(d) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (a + d * s, s)
}

/// Euclidean distance from `p` to the segment `[a, b]`.
pub fn distance_to_segment(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    (closest_on_segment(a, b, p).0 - p).norm()
}

/// Signed area of a polygon (positive for counter-clockwise vertex order).
pub fn signed_area(vertices: &[Vec2]) -> f64 {
    area_about(vertices, vertex_mean(vertices))
}

/// The mean of the vertices (zero for none): the reference point of the area formulas. They
/// sum products of coordinates, so about a far-away origin they would lose the digits of a
/// small polygon (the second moment by `(distance / size)²`); about a point inside, they keep
/// them.
fn vertex_mean(vertices: &[Vec2]) -> Vec2 {
    if vertices.is_empty() {
        return Vec2::ZERO;
    }
    let sum = vertices.iter().fold(Vec2::ZERO, |acc, &v| acc + v);
    sum * (1.0 / vertices.len() as f64)
}

/// The polygon's edges `(p, q)` with both ends taken relative to `o`.
fn edges_about(vertices: &[Vec2], o: Vec2) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
    let n = vertices.len();
    (0..n).map(move |i| (vertices[i] - o, vertices[(i + 1) % n] - o))
}

/// Signed area, summed about `o`.
fn area_about(vertices: &[Vec2], o: Vec2) -> f64 {
    edges_about(vertices, o).map(|(p, q)| p.cross(q)).sum::<f64>() / 2.0
}

/// The vertex mean `o`, the signed area `a` and the centroid relative to `o`, all summed about
/// `o` (`None` for zero area).
fn area_and_centroid_about_mean(vertices: &[Vec2]) -> Option<(Vec2, f64, Vec2)> {
    let o = vertex_mean(vertices);
    let a = area_about(vertices, o);
    if a.abs() < 1e-300 {
        return None;
    }
    let c = edges_about(vertices, o).fold(Vec2::ZERO, |c, (p, q)| c + (p + q) * p.cross(q));
    Some((o, a, c * (1.0 / (6.0 * a))))
}

/// Area centroid of a simple polygon with non-zero area (`None` for zero area).
pub fn centroid(vertices: &[Vec2]) -> Option<Vec2> {
    area_and_centroid_about_mean(vertices).map(|(o, _, c)| o + c)
}

/// Polar second moment of area `∫(x² + y²) dA` of a simple counter-clockwise polygon about
/// its centroid (m⁴). Multiply by the density `m / area` for the moment of inertia.
pub fn polar_moment_about_centroid(vertices: &[Vec2]) -> Option<f64> {
    let (o, a, c) = area_and_centroid_about_mean(vertices)?;
    let j = edges_about(vertices, o)
        .map(|(p, q)| p.cross(q) * (p.x * p.x + p.x * q.x + q.x * q.x + p.y * p.y + p.y * q.y + q.y * q.y))
        .sum::<f64>()
        / 12.0;
    // Parallel-axis theorem about the vertex mean o: J_o = J_centroid + A·|c − o|².
    Some(j - a * c.dot(c))
}

/// Whether the closed segments `[p1, p2]` and `[q1, q2]` share a point.
pub fn segments_intersect(p1: Vec2, p2: Vec2, q1: Vec2, q2: Vec2) -> bool {
    fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
        (b - a).cross(c - a)
    }
    fn on_segment(a: Vec2, b: Vec2, p: Vec2) -> bool {
        p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
    }
    let d1 = orient(q1, q2, p1);
    let d2 = orient(q1, q2, p2);
    let d3 = orient(p1, p2, q1);
    let d4 = orient(p1, p2, q2);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && on_segment(q1, q2, p1))
        || (d2 == 0.0 && on_segment(q1, q2, p2))
        || (d3 == 0.0 && on_segment(p1, p2, q1))
        || (d4 == 0.0 && on_segment(p1, p2, q2))
}

/// The first pair of non-adjacent edges `(i, j)` of a closed polygon that intersect, if any
/// (edge `i` joins vertex `i` to vertex `i + 1`). Adjacent edges that fold back onto each
/// other (overlap in more than their shared vertex) are reported too.
pub fn first_self_intersection(vertices: &[Vec2]) -> Option<(usize, usize)> {
    let n = vertices.len();
    let edge = |i: usize| (vertices[i], vertices[(i + 1) % n]);
    for i in 0..n {
        for j in (i + 1)..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let (p1, p2) = edge(i);
            let (q1, q2) = edge(j);
            if adjacent {
                // Shared vertex; a fold-back is collinear with opposite directions.
                let d1 = p2 - p1;
                let d2 = q2 - q1;
                if d1.cross(d2) == 0.0 && d1.dot(d2) < 0.0 {
                    return Some((i, j));
                }
                continue;
            }
            if segments_intersect(p1, p2, q1, q2) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Whether a counter-clockwise polygon is convex (every turn is left or straight).
pub fn is_convex_ccw(vertices: &[Vec2]) -> bool {
    let n = vertices.len();
    (0..n).all(|i| {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        let c = vertices[(i + 2) % n];
        (b - a).cross(c - b) >= -1e-15 * (b - a).norm() * (c - b).norm()
    })
}

/// Whether `p` lies strictly inside a simple polygon (crossing-number test; points on the
/// boundary may go either way — combine with [`distance_to_boundary`]).
pub fn point_in_polygon(vertices: &[Vec2], p: Vec2) -> bool {
    let n = vertices.len();
    let mut inside = false;
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from `p` to the boundary of a closed polygon.
pub fn distance_to_boundary(vertices: &[Vec2], p: Vec2) -> f64 {
    let n = vertices.len();
    (0..n).map(|i| distance_to_segment(vertices[i], vertices[(i + 1) % n], p)).fold(f64::INFINITY, f64::min)
}

/// How deep `p` lies inside a simple polygon: the distance to its boundary when inside, 0
/// when outside or on the boundary.
pub fn penetration_depth(vertices: &[Vec2], p: Vec2) -> f64 {
    if point_in_polygon(vertices, p) {
        distance_to_boundary(vertices, p)
    } else {
        0.0
    }
}

/// The part of the square `[−half, half]²` inside every half-plane, as a counter-clockwise
/// polygon (Sutherland–Hodgman clipping); empty when nothing of the square is left.
pub fn clip_square(planes: &[HalfPlane], half: f64) -> Vec<Vec2> {
    let mut poly = vec![Vec2::new(-half, -half), Vec2::new(half, -half), Vec2::new(half, half), Vec2::new(-half, half)];
    for h in planes {
        let mut next = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            let (vp, vq) = (h.violation(p), h.violation(q));
            if vp <= 0.0 {
                next.push(p);
            }
            if (vp < 0.0 && vq > 0.0) || (vp > 0.0 && vq < 0.0) {
                next.push(p + (q - p) * (vp / (vp - vq)));
            }
        }
        poly = next;
        if poly.is_empty() {
            break;
        }
    }
    poly
}

#[cfg(test)]
mod tests {
    #[test]
    fn clipping_the_square_by_half_planes() {
        use super::{clip_square, signed_area, HalfPlane, Vec2};
        // x ≤ 0.5 and y ≥ −0.25 leave a 1.5 × 1.25 rectangle of the unit square [−1, 1]²
        let planes = [HalfPlane::new(Vec2::new(1.0, 0.0), 0.5), HalfPlane::new(Vec2::new(0.0, -1.0), 0.25)];
        assert!((signed_area(&clip_square(&planes, 1.0)) - 1.5 * 1.25).abs() < 1e-12);
        // opposite half-planes that do not meet leave nothing
        let apart = [HalfPlane::new(Vec2::new(1.0, 0.0), -0.1), HalfPlane::new(Vec2::new(-1.0, 0.0), -0.1)];
        assert!(clip_square(&apart, 1.0).is_empty());
        // no half-plane: the square itself
        assert!((signed_area(&clip_square(&[], 2.0)) - 16.0).abs() < 1e-12);
    }

    use super::*;

    fn square() -> Vec<Vec2> {
        vec![Vec2::new(-0.05, -0.05), Vec2::new(0.05, -0.05), Vec2::new(0.05, 0.05), Vec2::new(-0.05, 0.05)]
    }

    #[test]
    fn square_area_centroid_inertia() {
        let s = square();
        assert!((signed_area(&s) - 0.01).abs() < 1e-15);
        let c = centroid(&s).unwrap();
        assert!(c.norm() < 1e-15);
        // J = a⁴/6 for a square of side a.
        let j = polar_moment_about_centroid(&s).unwrap();
        assert!((j - 0.1f64.powi(4) / 6.0).abs() < 1e-15);
    }

    #[test]
    fn shifted_polygon_moment_is_about_centroid() {
        let s: Vec<Vec2> = square().into_iter().map(|v| v + Vec2::new(0.3, -0.2)).collect();
        let j = polar_moment_about_centroid(&s).unwrap();
        assert!((j - 0.1f64.powi(4) / 6.0).abs() < 1e-13);
    }

    #[test]
    fn self_intersection_found() {
        let bow = vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)];
        assert!(first_self_intersection(&bow).is_some());
        assert!(first_self_intersection(&square()).is_none());
    }

    #[test]
    fn point_inside_and_depth() {
        let s = square();
        assert!(point_in_polygon(&s, Vec2::new(0.0, 0.0)));
        assert!((penetration_depth(&s, Vec2::new(0.04, 0.0)) - 0.01).abs() < 1e-15);
        assert_eq!(penetration_depth(&s, Vec2::new(0.06, 0.0)), 0.0);
    }

    #[test]
    fn half_plane_moves_with_pose() {
        // Body half-plane x ≤ -0.05 (left of the square), pose rotated by 90° and moved.
        let h = HalfPlane::new(Vec2::new(1.0, 0.0), -0.05);
        let pose = Pose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let w = h.to_world(pose);
        let body_point = Vec2::new(-0.06, 0.0);
        let world_point = pose.to_world(body_point);
        assert!((w.violation(world_point) - h.violation(body_point)).abs() < 1e-12);
        assert!((pose.to_body(world_point) - body_point).norm() < 1e-12);
    }
}
