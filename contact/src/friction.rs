//! Coulomb friction in the plane: the two-ray cone of a facet contact, and the disc (with its
//! circumscribed polygon) of a vertex resting on the transverse table.

use serde::{Deserialize, Serialize};

use crate::geometry::{HalfPlane, Vec2};

/// A planar Coulomb friction cone `{ f : n·f ≥ 0, |t·f| ≤ μ·(n·f) }`.
///
/// `normal` is the unit direction in which the contact can push the body it acts on (the
/// inward normal of an object facet for a finger, the free-space normal of an environment
/// facet for the object's vertices); `tangent` is a unit vector along the surface. The cone is
/// the conic hull of its two edge rays `n + μ·t` and `n − μ·t` (the paper's `R_d = 2` rays).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrictionCone {
    /// Unit normal: the direction of a purely normal contact force.
    pub normal: Vec2,
    /// Unit tangent along the contact surface.
    pub tangent: Vec2,
    /// Friction coefficient μ ≥ 0.
    pub mu: f64,
}

impl FrictionCone {
    /// The two edge rays `[n + μ·t, n − μ·t]` (not normalised: their normal part is 1).
    pub fn rays(&self) -> [Vec2; 2] {
        [self.normal + self.tangent * self.mu, self.normal - self.tangent * self.mu]
    }

    /// Normal component `n·f` of a force.
    pub fn normal_part(&self, f: Vec2) -> f64 {
        self.normal.dot(f)
    }

    /// Tangential component `t·f` of a force.
    pub fn tangential_part(&self, f: Vec2) -> f64 {
        self.tangent.dot(f)
    }

    /// How far `f` is outside the cone (N): `max(−n·f, |t·f| − μ·n·f)`; `≤ 0` inside.
    pub fn violation(&self, f: Vec2) -> f64 {
        let fnrm = self.normal_part(f);
        let ftan = self.tangential_part(f);
        (-fnrm).max(ftan.abs() - self.mu * fnrm)
    }

    /// Whether `f` lies in the cone up to `tol` (N).
    pub fn contains(&self, f: Vec2, tol: f64) -> bool {
        self.violation(f) <= tol
    }

    /// The edge ray that opposes sliding along `direction` (a unit vector, or any vector whose
    /// tangential part gives the sense of motion): `n − μ·sign(t·d)·t`. A sliding contact's
    /// force is a non-negative multiple of it.
    pub fn edge_opposing(&self, direction: Vec2) -> Vec2 {
        let s = if self.tangent.dot(direction) >= 0.0 { 1.0 } else { -1.0 };
        self.normal - self.tangent * (self.mu * s)
    }

    /// Distance of `f` from the edge ray that opposes sliding along `direction` (N): the
    /// residual `|t·f + μ·sign(t·d)·(n·f)|` of the sliding law, measured with the force's own
    /// normal part.
    pub fn sliding_residual(&self, f: Vec2, direction: Vec2) -> f64 {
        let s = if self.tangent.dot(direction) >= 0.0 { 1.0 } else { -1.0 };
        (self.tangential_part(f) + s * self.mu * self.normal_part(f)).abs()
    }
}

/// The largest ray weights of a force in a cone whose components are bounded:
/// `max α₁`, `max α₂` and `max (α₁ + α₂)` over `{α ≥ 0 : |(α₁γ₁ + α₂γ₂)_x|, |(…)_y| ≤ F}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayWeightBounds {
    /// Largest weight of the first ray.
    pub alpha1: f64,
    /// Largest weight of the second ray.
    pub alpha2: f64,
    /// Largest sum of the weights (the normal part: `n·γ = 1` for both rays).
    pub sum: f64,
}

impl FrictionCone {
    /// The exact [`RayWeightBounds`] for force components bounded by `force_max`: the
    /// feasible weights form a polygon (a box mapped through the rays, cut by `α ≥ 0`), so each
    /// maximum is attained at one of its vertices, which are enumerated as intersections of
    /// pairs of its six boundary lines. These are the tightest bounds the force limit gives a
    /// finger's cone weights (the isotropic `√2·F` is reached only by a diagonal normal).
    pub fn weight_bounds(&self, force_max: f64) -> RayWeightBounds {
        let [g1, g2] = self.rays();
        // Lines a·α = b: α₁ = 0, α₂ = 0, ±(g1.x α₁ + g2.x α₂) = F, ±(g1.y α₁ + g2.y α₂) = F.
        let lines = [
            (1.0, 0.0, 0.0),
            (0.0, 1.0, 0.0),
            (g1.x, g2.x, force_max),
            (g1.x, g2.x, -force_max),
            (g1.y, g2.y, force_max),
            (g1.y, g2.y, -force_max),
        ];
        let feasible = |a1: f64, a2: f64| {
            let f = g1 * a1 + g2 * a2;
            let tol = 1e-9 * force_max.max(1.0);
            a1 >= -tol && a2 >= -tol && f.x.abs() <= force_max + tol && f.y.abs() <= force_max + tol
        };
        let mut best = RayWeightBounds { alpha1: 0.0, alpha2: 0.0, sum: 0.0 };
        for (i, &(a, b, c)) in lines.iter().enumerate() {
            for &(d, e, f) in &lines[i + 1..] {
                let det = a * e - b * d;
                if det.abs() < 1e-12 {
                    continue;
                }
                let (x, y) = ((c * e - b * f) / det, (a * f - c * d) / det);
                if feasible(x, y) {
                    best.alpha1 = best.alpha1.max(x);
                    best.alpha2 = best.alpha2.max(y);
                    best.sum = best.sum.max(x + y);
                }
            }
        }
        best
    }
}

/// The regular polygon with `sides` sides circumscribed about the disc `|f| ≤ radius`, as
/// half-planes `n_k·f ≤ radius` with `n_k = (cos 2πk/K, sin 2πk/K)`.
///
/// The polygon contains the disc (its inscribed circle is the disc), so a model that uses it
/// for a resting vertex's table friction is a relaxation of the exact disc; its corners lie at
/// `radius / cos(π/K)` from the centre.
pub fn circumscribed_polygon(radius: f64, sides: usize) -> Vec<HalfPlane> {
    (0..sides)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / sides as f64;
            HalfPlane::new(Vec2::new(a.cos(), a.sin()), radius)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weight_bounds_are_attained_and_never_exceeded() {
        // A rotated cone: compare with a dense grid over the weights.
        let th: f64 = 0.4;
        let c =
            FrictionCone { normal: Vec2::new(th.cos(), th.sin()), tangent: Vec2::new(-th.sin(), th.cos()), mu: 0.5 };
        let b = c.weight_bounds(1.0);
        let [g1, g2] = c.rays();
        let (mut m1, mut m2, mut ms) = (0.0f64, 0.0f64, 0.0f64);
        let n = 400;
        for i in 0..=n {
            for j in 0..=n {
                let (a1, a2) = (2.0 * i as f64 / n as f64, 2.0 * j as f64 / n as f64);
                let f = g1 * a1 + g2 * a2;
                if f.x.abs() <= 1.0 && f.y.abs() <= 1.0 {
                    m1 = m1.max(a1);
                    m2 = m2.max(a2);
                    ms = ms.max(a1 + a2);
                }
            }
        }
        // The grid's best is below the exact maximum and within one grid step of it.
        for (grid, exact) in [(m1, b.alpha1), (m2, b.alpha2), (ms, b.sum)] {
            assert!(grid <= exact + 1e-12 && exact - grid <= 2.0 * 2.0 / n as f64, "{grid} vs {exact}");
        }
        // An axis-aligned normal: the normal part is at most F.
        let up = FrictionCone { normal: Vec2::new(0.0, 1.0), tangent: Vec2::new(1.0, 0.0), mu: 0.5 };
        assert!((up.weight_bounds(1.0).sum - 1.0).abs() < 1e-12);
    }

    #[test]
    fn cone_rays_and_violation() {
        let c = FrictionCone { normal: Vec2::new(0.0, 1.0), tangent: Vec2::new(1.0, 0.0), mu: 0.5 };
        for r in c.rays() {
            assert!(c.violation(r).abs() < 1e-15);
        }
        assert!(c.contains(Vec2::new(0.2, 1.0), 0.0));
        assert!(!c.contains(Vec2::new(0.6, 1.0), 1e-9));
        assert!((c.violation(Vec2::new(0.0, -1.0)) - 1.0).abs() < 1e-15);
        // Sliding along +x: the force points to −x at the cone edge.
        let e = c.edge_opposing(Vec2::new(1.0, 0.0));
        assert_eq!(e, Vec2::new(-0.5, 1.0));
        assert!(c.sliding_residual(e * 0.3, Vec2::new(1.0, 0.0)) < 1e-15);
        assert!(c.sliding_residual(Vec2::new(0.0, 1.0), Vec2::new(1.0, 0.0)) > 0.4);
    }

    #[test]
    fn circumscribed_polygon_contains_disc() {
        let p = circumscribed_polygon(2.0, 8);
        for i in 0..360 {
            let a = (i as f64).to_radians();
            let f = Vec2::new(a.cos(), a.sin()) * 2.0;
            assert!(p.iter().all(|h| h.contains(f, 1e-12)));
        }
    }
}
