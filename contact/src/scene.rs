//! Scenes: the object, its environment, the plane of motion, the given trajectory, the
//! fingers and the model's parameters, read from TOML and validated.
//!
//! # Conventions
//! - Units: metres, kilograms, seconds, newtons, radians (counter-clockwise positive).
//! - The object's **body frame** has its origin at the object's centre of mass, which this
//!   crate takes to be the area centroid of the polygon (uniform density). Vertices are given
//!   in the body frame, counter-clockwise; the loader rejects a polygon whose centroid is more
//!   than 1e-6 m from the origin and says which offset to subtract. A pose `(x, y, θ)` is the
//!   pose of the body frame: a body point `v` is at `(x, y) + R(θ)·v` in the world.
//! - Facet `f` of the object joins vertex `f` to vertex `f + 1` (mod N); all indices are
//!   0-based.
//! - An environment facet is the segment `from → to`; the free space lies on its `free_side`
//!   (by default the left of `from → to`), and the solid fills the strip behind the segment.
//! - `sagittal` plane: gravity `g` along −y. `transverse` plane: seen from above, no gravity in
//!   the plane; the table carries the normal load `m·g`, spread evenly over the `N` vertices.
//!
//! The TOML schema is documented field by field on the `*Spec` types below and, with an
//! example for every feature, in `contact/scenes/README.md`. Every table rejects unknown
//! fields.

use std::collections::BTreeSet;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};

use crate::friction::{circumscribed_polygon, FrictionCone};
use crate::geometry::{
    centroid, clip_square, closest_on_segment, first_self_intersection, is_convex_ccw, polar_moment_about_centroid,
    signed_area, Aabb, HalfPlane, Pose, Vec2,
};
use crate::kinematics::Kinematics;

/// Largest distance (m) allowed between the polygon's area centroid and the body-frame origin.
pub const CENTROID_TOLERANCE: f64 = 1e-6;
/// Default tolerance (m) within which an object vertex counts as touching an environment
/// facet, and beyond which it counts as penetrating it.
pub const DEFAULT_CONTACT_TOLERANCE: f64 = 1e-6;
/// Default speed (m/s) below which a vertex counts as at rest (sticking).
pub const DEFAULT_REST_SPEED_TOLERANCE: f64 = 1e-5;
/// Default gravitational acceleration (m/s²).
pub const DEFAULT_GRAVITY: f64 = 9.8;

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{}: cannot read the scene file: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid TOML, or does not match the schema (unknown field, wrong type,
    /// missing field); the message names the field and the line.
    #[error("{}: {message}", describe(path))]
    Parse {
        /// The file, when the scene came from one.
        path: Option<PathBuf>,
        /// The parser's message.
        message: String,
    },
    /// A value is out of its domain or inconsistent with the rest of the scene.
    #[error("{}: field `{field}` = {value}: expected {expected}", describe(path))]
    Invalid {
        /// The file, when the scene came from one.
        path: Option<PathBuf>,
        /// Dotted path of the offending field, e.g. `trajectory.poses[3]`.
        field: String,
        /// The offending value, as text.
        value: String,
        /// What was expected instead.
        expected: String,
    },
}

fn describe(path: &Option<PathBuf>) -> String {
    match path {
        Some(p) => format!("scene {}", p.display()),
        None => "scene".to_string(),
    }
}

impl SceneError {
    fn invalid(field: impl Into<String>, value: impl Into<String>, expected: impl Into<String>) -> SceneError {
        SceneError::Invalid { path: None, field: field.into(), value: value.into(), expected: expected.into() }
    }

    fn with_path(self, p: &Path) -> SceneError {
        match self {
            SceneError::Parse { message, .. } => SceneError::Parse { path: Some(p.to_path_buf()), message },
            SceneError::Invalid { field, value, expected, .. } => {
                SceneError::Invalid { path: Some(p.to_path_buf()), field, value, expected }
            }
            e @ SceneError::Io { .. } => e,
        }
    }

    /// The dotted field path of an [`SceneError::Invalid`] error.
    pub fn field(&self) -> Option<&str> {
        match self {
            SceneError::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The TOML schema
// ---------------------------------------------------------------------------------------------

/// A scene file as written (before validation). See `contact/scenes/README.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// Short name; defaults to the file stem (or `"scene"`).
    #[serde(default)]
    pub name: Option<String>,
    /// Free text: what the scene is and where its numbers come from.
    #[serde(default)]
    pub description: Option<String>,
    /// The manipulated object.
    pub object: ObjectSpec,
    /// Floor, walls and their tolerances; may be omitted (no facets).
    #[serde(default)]
    pub environment: EnvironmentSpec,
    /// Sagittal (gravity in the plane) or transverse (top view on a table); default sagittal
    /// with g = 9.8.
    #[serde(default)]
    pub plane: PlaneSpec,
    /// The object's given motion.
    pub trajectory: TrajectorySpec,
    /// The robot's point fingers.
    pub fingers: FingersSpec,
    /// Parameters of the relaxations (McCormick pieces, table-disc polygon).
    #[serde(default)]
    pub model: ModelSpec,
    /// Weights of the cost `J`.
    #[serde(default)]
    pub cost: CostSpec,
    /// Free-space regions for the fingers (CT7); default `mode = "auto"`.
    #[serde(default)]
    pub regions: RegionsSpec,
}

/// `[object]`: a rigid polygon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Vertices `[x, y]` in the body frame (m), counter-clockwise, at least 3, forming a
    /// simple (not self-intersecting) polygon, convex or not, whose area centroid is the
    /// origin.
    #[serde(deserialize_with = "exact::points")]
    pub vertices: Vec<[f64; 2]>,
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Moment of inertia about the centre of mass (kg·m²), > 0. Default: the polygon's at
    /// uniform density, `m/A·∫(x² + y²) dA`.
    #[serde(default)]
    pub inertia: Option<f64>,
    /// Finger–object friction: one coefficient for every facet, or a list with one per facet
    /// (facet `f` joins vertex `f` to `f + 1`). Each ≥ 0.
    pub mu: FrictionSpec,
    /// The facets a finger may touch (0-based). Default: every facet.
    #[serde(default)]
    pub finger_facets: Option<Vec<usize>>,
    /// Fraction of each facet's length, at each end, where a finger may not push: a pushing
    /// finger's facet weights are at least this (the authors' code uses 0.3, i.e. the middle
    /// 40% of a facet). In [0, 0.5). Default 0.
    #[serde(default)]
    pub finger_facet_margin: f64,
}

/// A friction coefficient for every facet (`mu = 0.5`), or one per facet (`mu = [0.5, 1.0, …]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum FrictionSpec {
    /// The same μ on every facet.
    Uniform(f64),
    /// μ of facet `f` at index `f`.
    PerFacet(Vec<f64>),
}

impl<'de> Deserialize<'de> for FrictionSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = FrictionSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a friction coefficient (number) or a list of them, one per facet")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<FrictionSpec, E> {
                Ok(FrictionSpec::Uniform(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<FrictionSpec, E> {
                Ok(FrictionSpec::Uniform(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<FrictionSpec, E> {
                Ok(FrictionSpec::Uniform(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<FrictionSpec, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    out.push(x);
                }
                Ok(FrictionSpec::PerFacet(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// `[environment]`: fixed facets (floor, walls) and the tolerances of the contact schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// The facets, as `[[environment.facets]]` tables.
    #[serde(default)]
    pub facets: Vec<EnvironmentFacetSpec>,
    /// Distance (m) within which a vertex touches a facet, and beyond which (on the solid side)
    /// it penetrates it. Default 1e-6.
    #[serde(default = "default_contact_tolerance")]
    pub contact_tolerance: f64,
    /// Speed (m/s) below which a vertex counts as at rest: a touching vertex whose tangential
    /// speed is below it sticks, otherwise it slides. Default 1e-5.
    #[serde(default = "default_rest_speed_tolerance")]
    pub rest_speed_tolerance: f64,
    /// Bound (N) on each Cartesian component of each environment contact force, for the
    /// model's bounds (not a physical limit; the verifier does not check it). Default 1.
    #[serde(default = "default_environment_force_max")]
    pub force_max: f64,
}

impl Default for EnvironmentSpec {
    fn default() -> Self {
        EnvironmentSpec {
            facets: Vec::new(),
            contact_tolerance: DEFAULT_CONTACT_TOLERANCE,
            rest_speed_tolerance: DEFAULT_REST_SPEED_TOLERANCE,
            force_max: default_environment_force_max(),
        }
    }
}

fn default_contact_tolerance() -> f64 {
    DEFAULT_CONTACT_TOLERANCE
}
fn default_rest_speed_tolerance() -> f64 {
    DEFAULT_REST_SPEED_TOLERANCE
}
fn default_environment_force_max() -> f64 {
    1.0
}

/// Which side of an environment facet is free space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FreeSide {
    /// Left of the direction `from → to` (a floor written left to right has free space above).
    #[default]
    Left,
    /// Right of the direction `from → to`.
    Right,
}

/// `[[environment.facets]]`: a segment of the environment's surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentFacetSpec {
    /// Name shown in messages and pictures (default `facet<i>`).
    #[serde(default)]
    pub name: Option<String>,
    /// First end point `[x, y]` in the world (m).
    #[serde(deserialize_with = "exact::point")]
    pub from: [f64; 2],
    /// Second end point `[x, y]` in the world (m), different from `from`.
    #[serde(deserialize_with = "exact::point")]
    pub to: [f64; 2],
    /// Friction coefficient between this facet and the object's vertices, ≥ 0.
    pub mu: f64,
    /// Side of `from → to` that is free space: `"left"` (default) or `"right"`.
    #[serde(default)]
    pub free_side: FreeSide,
}

/// `[plane]`: the plane of motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlaneSpec {
    /// A vertical plane: gravity `g` along −y.
    Sagittal {
        /// Gravitational acceleration (m/s²), ≥ 0. Default 9.8.
        #[serde(default = "default_gravity")]
        gravity: f64,
    },
    /// A horizontal table seen from above: no gravity in the plane; the table's friction acts
    /// at every vertex. A vertex moving with velocity `v` feels `−μ_s·m·g/N · v/|v|`; a vertex at
    /// rest feels any force of magnitude `≤ μ_s·m·g/N` (N = number of vertices).
    Transverse {
        /// Gravitational acceleration (m/s²) that makes the normal load `m·g`, ≥ 0. Default 9.8.
        #[serde(default = "default_gravity")]
        gravity: f64,
        /// Table–object friction coefficient μ_s, ≥ 0.
        table_mu: f64,
    },
}

impl Default for PlaneSpec {
    fn default() -> Self {
        PlaneSpec::Sagittal { gravity: DEFAULT_GRAVITY }
    }
}

fn default_gravity() -> f64 {
    DEFAULT_GRAVITY
}

/// What holds before the first pose; it fixes the accelerations and velocities at the first
/// steps (backward differences need `q(−1)` and `q(−2)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Before {
    /// The object was at rest: `q(−2) = q(−1) = q(0)`.
    #[default]
    Rest,
    /// The first difference extends backwards: `q(−1) = 2q(0) − q(1)`, `q(−2) = 3q(0) − 2q(1)`,
    /// so the first two accelerations vanish and the first velocity equals the second.
    ConstantVelocity,
}

/// `[trajectory]`: the object's given motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Time step (s), at least [`MIN_DT`].
    pub dt: f64,
    /// What holds before the first pose: `"rest"` (default) or `"constant_velocity"`.
    #[serde(default)]
    pub before: Before,
    /// Poses `[x, y, θ]` (m, m, rad) of the body frame, one per step, at least 3. θ is not
    /// wrapped: write it continuously.
    #[serde(deserialize_with = "exact::points")]
    pub poses: Vec<[f64; 3]>,
}

/// `[fingers]`: the robot's point fingers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingersSpec {
    /// Number of fingers, 1 to [`MAX_FINGERS`].
    pub count: usize,
    /// Box every finger stays in (world frame).
    pub workspace: BoxSpec,
    /// Bound (N) on each Cartesian component of each finger force: `|λx|, |λy| ≤ force_max`.
    pub force_max: f64,
}

/// An axis-aligned box `{ min = [x, y], max = [x, y] }` (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Lower-left corner.
    #[serde(deserialize_with = "exact::point")]
    pub min: [f64; 2],
    /// Upper-right corner, component-wise greater than `min`.
    #[serde(deserialize_with = "exact::point")]
    pub max: [f64; 2],
}

/// `[model]`: parameters of the model's relaxations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Number M of McCormick pieces per bilinear term (CT8–CT9), 1 to [`MAX_MCCORMICK_PIECES`].
    /// Default 4 (the paper).
    #[serde(default = "default_pieces")]
    pub mccormick_pieces: usize,
    /// Sides of the regular polygon circumscribed about the table-friction disc of a resting
    /// vertex (transverse plane), 3 to [`MAX_TABLE_POLYGON_SIDES`]. Default 8.
    #[serde(default = "default_sides")]
    pub table_polygon_sides: usize,
}

impl Default for ModelSpec {
    fn default() -> Self {
        ModelSpec { mccormick_pieces: default_pieces(), table_polygon_sides: default_sides() }
    }
}

fn default_pieces() -> usize {
    4
}
fn default_sides() -> usize {
    8
}

/// `[cost]`: weights of `J = w_f·Σ‖λ‖² + w_a·Σ‖p̈‖² + w_e·Σ‖λᵉ‖² − w_β·Σβ`.
///
/// Defaults 1, 1, 0 and 100 follow the authors' code (the paper's `J` with the margin weighted
/// by 100; the environment term is the 2022 code's addition, off by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    /// Weight of the squared finger forces, ≥ 0. Default 1.
    #[serde(default = "one")]
    pub force: f64,
    /// Weight of the squared finger accelerations (backward second differences), ≥ 0.
    /// Default 1.
    #[serde(default = "one")]
    pub acceleration: f64,
    /// Weight of the friction-margin term β (subtracted), ≥ 0. Default 100.
    #[serde(default = "hundred")]
    pub margin: f64,
    /// Weight of the squared environment forces, ≥ 0. Default 0.
    #[serde(default)]
    pub environment_force: f64,
}

impl Default for CostSpec {
    fn default() -> Self {
        CostSpec { force: 1.0, acceleration: 1.0, margin: 100.0, environment_force: 0.0 }
    }
}

fn one() -> f64 {
    1.0
}
fn hundred() -> f64 {
    100.0
}

/// How the free-space regions are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionsMode {
    /// Convex objects only: region `f` is the half-plane outside facet `f` (object frame),
    /// intersected with the free side of every environment facet (world frame), kept
    /// `clearance` away from it.
    #[default]
    Auto,
    /// The regions listed in `regions.list`.
    Explicit,
}

/// `[regions]`: the convex free-space regions of CT7.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionsSpec {
    /// `"auto"` (default) or `"explicit"`.
    #[serde(default)]
    pub mode: RegionsMode,
    /// Auto mode: distance (m) the fingers keep from every environment facet's line, ≥ 0.
    /// Default 0.
    #[serde(default)]
    pub clearance: f64,
    /// Explicit mode: the regions, as `[[regions.list]]` tables.
    #[serde(default)]
    pub list: Vec<RegionSpec>,
}

impl Default for RegionsSpec {
    fn default() -> Self {
        RegionsSpec { mode: RegionsMode::Auto, clearance: 0.0, list: Vec::new() }
    }
}

/// `[[regions.list]]`: one convex region, the intersection of its half-planes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    /// Name shown in messages (default `region<i>`).
    #[serde(default)]
    pub name: Option<String>,
    /// Half-planes `a·p ≤ b` in the object's body frame (they move with the pose).
    #[serde(default)]
    pub object: Vec<HalfPlaneSpec>,
    /// Half-planes `a·p ≤ b` in the world frame.
    #[serde(default)]
    pub world: Vec<HalfPlaneSpec>,
}

/// A half-plane `{ a = [ax, ay], b = … }` meaning `ax·x + ay·y ≤ b` (a ≠ 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HalfPlaneSpec {
    /// Normal `[ax, ay]`, not zero.
    #[serde(deserialize_with = "exact::point")]
    pub a: [f64; 2],
    /// Offset (m when `a` is a unit vector).
    pub b: f64,
}

/// Fixed-length coordinate arrays read strictly. serde's `[f64; N]` through the toml crate stops
/// after `N` elements and drops the rest without a word, so a pose written `[x, y, z, θ]` would
/// be read as `[x, y, z]`; these read every element and reject any other length.
mod exact {
    use serde::de::{self, Deserializer, SeqAccess, Visitor};
    use serde::Deserialize;
    use std::fmt;

    /// `N` numbers, exactly.
    struct Exact<const N: usize>([f64; N]);

    impl<'de, const N: usize> Deserialize<'de> for Exact<N> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V<const N: usize>;
            impl<'de, const N: usize> Visitor<'de> for V<N> {
                type Value = Exact<N>;
                fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                    write!(f, "an array of exactly {N} numbers")
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Exact<N>, A::Error> {
                    let mut out = [0.0; N];
                    let mut len = 0usize;
                    while let Some(x) = seq.next_element::<f64>()? {
                        if len < N {
                            out[len] = x;
                        }
                        len += 1;
                    }
                    if len != N {
                        return Err(de::Error::invalid_length(len, &self));
                    }
                    Ok(Exact(out))
                }
            }
            d.deserialize_seq(V::<N>)
        }
    }

    /// One point `[f64; N]`.
    pub(super) fn point<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
        Exact::<N>::deserialize(d).map(|e| e.0)
    }

    /// A list of points `[f64; N]`.
    pub(super) fn points<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Vec<[f64; N]>, D::Error> {
        Vec::<Exact<N>>::deserialize(d).map(|v| v.into_iter().map(|e| e.0).collect())
    }
}

// ---------------------------------------------------------------------------------------------
// The validated scene
// ---------------------------------------------------------------------------------------------

/// A facet of the object in some frame: the segment from vertex `index` to vertex `index + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Facet {
    /// Facet index (0-based).
    pub index: usize,
    /// Start point (vertex `index`).
    pub start: Vec2,
    /// End point (vertex `index + 1`).
    pub end: Vec2,
    /// Finger–facet friction coefficient.
    pub mu: f64,
}

impl Facet {
    /// Unit tangent `start → end`.
    pub fn tangent(&self) -> Vec2 {
        (self.end - self.start).normalized().unwrap_or(Vec2::new(1.0, 0.0))
    }

    /// Unit outward normal (the tangent turned by −90°, for a counter-clockwise polygon).
    pub fn outward_normal(&self) -> Vec2 {
        let t = self.tangent();
        Vec2::new(t.y, -t.x)
    }

    /// Unit inward normal: the direction a finger pushes.
    pub fn inward_normal(&self) -> Vec2 {
        -self.outward_normal()
    }

    /// Length (m).
    pub fn length(&self) -> f64 {
        (self.end - self.start).norm()
    }

    /// The point `start + s·(end − start)`.
    pub fn point(&self, s: f64) -> Vec2 {
        self.start + (self.end - self.start) * s
    }

    /// Distance from `p` to the segment.
    pub fn distance(&self, p: Vec2) -> f64 {
        (closest_on_segment(self.start, self.end, p).0 - p).norm()
    }

    /// Parameter `s ∈ [0, 1]` of the point of the facet closest to `p`.
    pub fn parameter(&self, p: Vec2) -> f64 {
        closest_on_segment(self.start, self.end, p).1
    }

    /// Distance (m) from `p` to the part of the facet where a finger may push, the segment
    /// `s ∈ [margin, 1 − margin]`.
    pub fn distance_to_middle(&self, p: Vec2, margin: f64) -> f64 {
        let a = self.point(margin);
        let b = self.point(1.0 - margin);
        (closest_on_segment(a, b, p).0 - p).norm()
    }

    /// The facet moved to the world frame by `pose`.
    pub fn to_world(&self, pose: Pose) -> Facet {
        Facet { index: self.index, start: pose.to_world(self.start), end: pose.to_world(self.end), mu: self.mu }
    }

    /// The finger friction cone of this facet (in this facet's frame).
    pub fn friction_cone(&self) -> FrictionCone {
        FrictionCone { normal: self.inward_normal(), tangent: self.tangent(), mu: self.mu }
    }
}

/// The validated object.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    vertices: Vec<Vec2>,
    mass: f64,
    inertia: f64,
    inertia_given: bool,
    area: f64,
    facet_mu: Vec<f64>,
    finger_facets: Vec<usize>,
    finger_facet_margin: f64,
    convex: bool,
}

impl Object {
    /// Body-frame vertices, counter-clockwise, centroid at the origin.
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }
    /// Number of vertices N_v (= number of facets N_f).
    pub fn num_vertices(&self) -> usize {
        self.vertices.len()
    }
    /// Number of facets N_f.
    pub fn num_facets(&self) -> usize {
        self.vertices.len()
    }
    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Moment of inertia about the centre of mass (kg·m²).
    pub fn inertia(&self) -> f64 {
        self.inertia
    }
    /// Whether the inertia was given in the file (otherwise computed at uniform density).
    pub fn inertia_given(&self) -> bool {
        self.inertia_given
    }
    /// Area (m²).
    pub fn area(&self) -> f64 {
        self.area
    }
    /// Whether the polygon is convex.
    pub fn is_convex(&self) -> bool {
        self.convex
    }
    /// Finger friction coefficient of facet `f`.
    pub fn facet_mu(&self, f: usize) -> f64 {
        self.facet_mu[f]
    }
    /// Facet `f` in the body frame. Panics if `f ≥ num_facets()`.
    pub fn facet(&self, f: usize) -> Facet {
        let n = self.vertices.len();
        Facet { index: f, start: self.vertices[f], end: self.vertices[(f + 1) % n], mu: self.facet_mu[f] }
    }
    /// All facets in the body frame.
    pub fn facets(&self) -> Vec<Facet> {
        (0..self.num_facets()).map(|f| self.facet(f)).collect()
    }
    /// The facets a finger may touch, ascending.
    pub fn finger_facets(&self) -> &[usize] {
        &self.finger_facets
    }
    /// Fraction of a facet's length at each end where a finger may not push.
    pub fn finger_facet_margin(&self) -> f64 {
        self.finger_facet_margin
    }
    /// Whether a finger may touch facet `f`.
    pub fn finger_may_touch(&self, f: usize) -> bool {
        self.finger_facets.binary_search(&f).is_ok()
    }
    /// World positions of the vertices at `pose`.
    pub fn world_vertices(&self, pose: Pose) -> Vec<Vec2> {
        self.vertices.iter().map(|&v| pose.to_world(v)).collect()
    }
    /// Largest distance of a vertex from the centre of mass (m): a bound on every lever arm
    /// `|p − q|` of a finger on the object.
    pub fn radius(&self) -> f64 {
        self.vertices.iter().map(|v| v.norm()).fold(0.0, f64::max)
    }
}

/// A validated environment facet.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvironmentFacet {
    /// Name.
    pub name: String,
    /// First end point (world).
    pub from: Vec2,
    /// Second end point (world).
    pub to: Vec2,
    /// Friction coefficient with the object's vertices.
    pub mu: f64,
    /// Unit normal pointing into free space.
    pub normal: Vec2,
}

impl EnvironmentFacet {
    /// Unit tangent `from → to`.
    pub fn tangent(&self) -> Vec2 {
        (self.to - self.from).normalized().unwrap_or(Vec2::new(1.0, 0.0))
    }
    /// Signed distance of `p` from the facet's line, positive on the free side.
    pub fn signed_distance(&self, p: Vec2) -> f64 {
        self.normal.dot(p - self.from)
    }
    /// Parameter of the projection of `p` on the segment (0 at `from`, 1 at `to`).
    pub fn projection(&self, p: Vec2) -> f64 {
        let d = self.to - self.from;
        (p - self.from).dot(d) / d.dot(d)
    }
    /// Length (m).
    pub fn length(&self) -> f64 {
        (self.to - self.from).norm()
    }
    /// Whether `p`'s projection falls on the segment extended by `tol` (m) at both ends.
    pub fn within_extent(&self, p: Vec2, tol: f64) -> bool {
        let s = self.projection(p);
        let e = tol / self.length();
        (-e..=1.0 + e).contains(&s)
    }
    /// How deep `p` lies in the solid behind the facet (m): `−signed_distance` when `p` is on
    /// the solid side and projects onto the segment, else 0.
    pub fn penetration(&self, p: Vec2) -> f64 {
        let d = self.signed_distance(p);
        if d < 0.0 && self.within_extent(p, 0.0) {
            -d
        } else {
            0.0
        }
    }
    /// Whether `p` touches the facet: within `tol` of its line and projecting onto it.
    pub fn touches(&self, p: Vec2, tol: f64) -> bool {
        self.signed_distance(p).abs() <= tol && self.within_extent(p, tol)
    }
    /// The friction cone of an object vertex on this facet (normal into free space).
    pub fn friction_cone(&self) -> FrictionCone {
        FrictionCone { normal: self.normal, tangent: self.tangent(), mu: self.mu }
    }
    /// The half-plane of points at least `clearance` on the free side of the facet's line,
    /// `−n·p ≤ −n·from − clearance`.
    pub fn free_half_plane(&self, clearance: f64) -> HalfPlane {
        HalfPlane::new(-self.normal, -self.normal.dot(self.from) - clearance)
    }
}

/// The validated environment.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    facets: Vec<EnvironmentFacet>,
    contact_tolerance: f64,
    rest_speed_tolerance: f64,
    force_max: f64,
}

impl Environment {
    /// The facets.
    pub fn facets(&self) -> &[EnvironmentFacet] {
        &self.facets
    }
    /// Contact tolerance (m).
    pub fn contact_tolerance(&self) -> f64 {
        self.contact_tolerance
    }
    /// Rest speed tolerance (m/s).
    pub fn rest_speed_tolerance(&self) -> f64 {
        self.rest_speed_tolerance
    }
    /// Model bound (N) on each component of an environment contact force.
    pub fn force_max(&self) -> f64 {
        self.force_max
    }
    /// Deepest penetration of `p` into any facet's solid (m), and that facet.
    pub fn penetration(&self, p: Vec2) -> (f64, Option<usize>) {
        let mut best = (0.0, None);
        for (i, f) in self.facets.iter().enumerate() {
            let d = f.penetration(p);
            if d > best.0 {
                best = (d, Some(i));
            }
        }
        best
    }
}

/// The transverse table's friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    /// Table friction coefficient μ_s.
    pub mu: f64,
    /// Gravitational acceleration making the normal load (m/s²).
    pub gravity: f64,
}

impl Table {
    /// Friction force limit per vertex `μ_s·m·g/N` (N): the magnitude at a moving vertex, the
    /// disc radius at a resting one.
    pub fn force_per_vertex(&self, mass: f64, vertices: usize) -> f64 {
        self.mu * mass * self.gravity / vertices as f64
    }
}

/// The validated plane of motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Plane {
    /// Vertical plane, gravity `g` along −y.
    Sagittal {
        /// g (m/s²).
        gravity: f64,
    },
    /// Top view on a table.
    Transverse(Table),
}

impl Plane {
    /// Gravity's force on a mass `m` in the plane: `(0, −m·g)` sagittal, zero transverse.
    pub fn gravity_force(&self, mass: f64) -> Vec2 {
        match self {
            Plane::Sagittal { gravity } => Vec2::new(0.0, -mass * gravity),
            Plane::Transverse(_) => Vec2::ZERO,
        }
    }
    /// The table, in the transverse plane.
    pub fn table(&self) -> Option<Table> {
        match self {
            Plane::Transverse(t) => Some(*t),
            Plane::Sagittal { .. } => None,
        }
    }
    /// Whether this is the transverse plane.
    pub fn is_transverse(&self) -> bool {
        matches!(self, Plane::Transverse(_))
    }
}

/// The validated trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    dt: f64,
    before: Before,
    poses: Vec<Pose>,
}

impl Trajectory {
    /// Time step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The rule for the steps before the first pose.
    pub fn before(&self) -> Before {
        self.before
    }
    /// The poses, one per step.
    pub fn poses(&self) -> &[Pose] {
        &self.poses
    }
    /// Number of steps T.
    pub fn len(&self) -> usize {
        self.poses.len()
    }
    /// Always false for a validated trajectory (T ≥ 3).
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }
    /// The pose at step `t`, extended backwards (`t < 0`) by the `before` rule. Panics if
    /// `t ≥ T`.
    pub fn extended_pose(&self, t: isize) -> Pose {
        if t >= 0 {
            return self.poses[t as usize];
        }
        let q0 = self.poses[0];
        match self.before {
            Before::Rest => q0,
            Before::ConstantVelocity => {
                let q1 = self.poses[1];
                // q(t) = q0 + t·(q1 − q0) for t < 0.
                let k = t as f64;
                q0.combine(1.0 - k, q1, k)
            }
        }
    }
}

/// The validated fingers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fingers {
    /// Number of fingers N_c.
    pub count: usize,
    /// Workspace box (world).
    pub workspace: Aabb,
    /// Bound (N) on each component of each finger force.
    pub force_max: f64,
}

/// The validated model parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelParams {
    /// McCormick pieces M.
    pub mccormick_pieces: usize,
    /// Sides of the polygon circumscribed about the table disc.
    pub table_polygon_sides: usize,
}

/// The validated cost weights, see [`CostSpec`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostWeights {
    /// Weight of Σ‖λ‖².
    pub force: f64,
    /// Weight of Σ‖p̈‖².
    pub acceleration: f64,
    /// Weight of −Σβ.
    pub margin: f64,
    /// Weight of Σ‖λᵉ‖².
    pub environment_force: f64,
}

/// Where a region came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RegionSource {
    /// Generated outside facet `facet` of a convex object.
    Auto {
        /// The object facet.
        facet: usize,
    },
    /// Listed in the file at this index of `regions.list`.
    Explicit {
        /// Index in `regions.list`.
        index: usize,
    },
}

/// A convex free-space region: the points satisfying every body-frame half-plane (moved with
/// the pose) and every world-frame half-plane. All normals are unit vectors, so a
/// half-plane's violation is a distance in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Name.
    pub name: String,
    /// Half-planes in the body frame.
    pub object: Vec<HalfPlane>,
    /// Half-planes in the world frame.
    pub world: Vec<HalfPlane>,
    /// Origin of the region.
    pub source: RegionSource,
}

impl Region {
    /// Every half-plane of the region in the world frame at `pose` (object ones first).
    pub fn world_half_planes(&self, pose: Pose) -> Vec<HalfPlane> {
        self.object.iter().map(|h| h.to_world(pose)).chain(self.world.iter().copied()).collect()
    }
    /// Largest violation `a·p − b` (m) of `p` over the region's half-planes at `pose`;
    /// `≤ 0` inside.
    pub fn violation(&self, pose: Pose, p: Vec2) -> f64 {
        self.world_half_planes(pose).iter().map(|h| h.violation(p)).fold(f64::NEG_INFINITY, f64::max)
    }
    /// Whether `p` is in the region at `pose`, up to `tol` (m).
    pub fn contains(&self, pose: Pose, p: Vec2, tol: f64) -> bool {
        self.violation(pose, p) <= tol
    }
}

/// A validated scene, with its derived kinematics.
#[derive(Debug, Clone)]
pub struct Scene {
    name: String,
    description: String,
    spec: SceneSpec,
    object: Object,
    environment: Environment,
    plane: Plane,
    trajectory: Trajectory,
    fingers: Fingers,
    model: ModelParams,
    cost: CostWeights,
    regions: Vec<Region>,
    kinematics: Kinematics,
}

impl Scene {
    /// Reads and validates a scene file; errors carry the path.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|source| SceneError::Io { path: path.to_path_buf(), source })?;
        let mut spec: SceneSpec = parse(&text).map_err(|e| e.with_path(path))?;
        if spec.name.is_none() {
            spec.name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        }
        Scene::from_spec(spec).map_err(|e| e.with_path(path))
    }

    /// Parses and validates a scene from TOML text.
    pub fn from_toml_str(s: &str) -> Result<Scene, SceneError> {
        Scene::from_spec(parse(s)?)
    }

    /// Validates a scene given as a spec (e.g. built in code).
    pub fn from_spec(spec: SceneSpec) -> Result<Scene, SceneError> {
        build(spec)
    }

    /// The scene's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The scene's description (may be empty).
    pub fn description(&self) -> &str {
        &self.description
    }
    /// The spec it was built from.
    pub fn spec(&self) -> &SceneSpec {
        &self.spec
    }
    /// The spec as TOML text.
    pub fn to_toml_string(&self) -> Result<String, SceneError> {
        toml::to_string_pretty(&self.spec).map_err(|e| SceneError::Parse { path: None, message: e.to_string() })
    }
    /// The object.
    pub fn object(&self) -> &Object {
        &self.object
    }
    /// The environment.
    pub fn environment(&self) -> &Environment {
        &self.environment
    }
    /// The plane of motion.
    pub fn plane(&self) -> &Plane {
        &self.plane
    }
    /// The trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }
    /// Number of steps T.
    pub fn steps(&self) -> usize {
        self.trajectory.len()
    }
    /// The fingers.
    pub fn fingers(&self) -> &Fingers {
        &self.fingers
    }
    /// The model parameters.
    pub fn model(&self) -> &ModelParams {
        &self.model
    }
    /// The cost weights.
    pub fn cost(&self) -> &CostWeights {
        &self.cost
    }
    /// The free-space regions (auto-generated or explicit).
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }
    /// Accelerations, vertex motion and the environment contact schedule per step.
    pub fn kinematics(&self) -> &Kinematics {
        &self.kinematics
    }
    /// The finger friction cone of object facet `f` at step `t`, in the world frame. Panics if
    /// `t ≥ T` or `f ≥ N_f`.
    pub fn finger_cone(&self, t: usize, f: usize) -> FrictionCone {
        self.object.facet(f).to_world(self.trajectory.poses[t]).friction_cone()
    }
    /// Object facet `f` at step `t`, in the world frame. Panics if `t ≥ T` or `f ≥ N_f`.
    pub fn world_facet(&self, t: usize, f: usize) -> Facet {
        self.object.facet(f).to_world(self.trajectory.poses[t])
    }
    /// The table's friction limit per vertex `μ_s·m·g/N` (N), in the transverse plane.
    pub fn table_force_per_vertex(&self) -> Option<f64> {
        self.plane.table().map(|t| t.force_per_vertex(self.object.mass, self.object.num_vertices()))
    }
    /// The model's polygon for a resting vertex's table friction: half-planes `n_k·f ≤ r` of
    /// the regular `table_polygon_sides`-gon circumscribed about the exact disc of radius
    /// `r = μ_s·m·g/N`. `None` in the sagittal plane.
    pub fn table_polygon(&self) -> Option<Vec<HalfPlane>> {
        self.table_force_per_vertex().map(|r| circumscribed_polygon(r, self.model.table_polygon_sides))
    }
}

fn parse(text: &str) -> Result<SceneSpec, SceneError> {
    toml::from_str(text).map_err(|e| SceneError::Parse { path: None, message: e.to_string().trim_end().to_string() })
}

fn fmt_pt(p: [f64; 2]) -> String {
    format!("[{}, {}]", p[0], p[1])
}

/// Largest magnitude of any number in a scene (SI units). Far beyond any table-top scene, and
/// small enough that the model's products and squares of these numbers stay finite (at 1e300 a
/// friction coefficient made an infinite Hessian entry, and a coordinate a NaN bound).
pub const MAX_MAGNITUDE: f64 = 1e6;

/// Smallest time step (s): the model divides by `dt²`, and below this its coefficients outgrow
/// what the solvers resolve.
pub const MIN_DT: f64 = 1e-4;

/// What a coordinate pair must be, for error messages.
fn coordinates() -> String {
    format!("finite coordinates of magnitude at most {MAX_MAGNITUDE:e}")
}

/// Finite and of magnitude at most [`MAX_MAGNITUDE`].
fn in_range(x: f64) -> bool {
    x.is_finite() && x.abs() <= MAX_MAGNITUDE
}

fn check_finite(field: &str, x: f64) -> Result<(), SceneError> {
    if in_range(x) {
        Ok(())
    } else {
        Err(SceneError::invalid(
            field,
            x.to_string(),
            format!("a finite number of magnitude at most {MAX_MAGNITUDE:e}"),
        ))
    }
}

fn check_positive(field: &str, x: f64) -> Result<(), SceneError> {
    check_finite(field, x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(SceneError::invalid(field, x.to_string(), "a positive number"))
    }
}

fn check_nonneg(field: &str, x: f64) -> Result<(), SceneError> {
    check_finite(field, x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(SceneError::invalid(field, x.to_string(), "a number ≥ 0"))
    }
}

fn build_object(spec: &ObjectSpec) -> Result<Object, SceneError> {
    let n = spec.vertices.len();
    if n < 3 {
        return Err(SceneError::invalid(
            "object.vertices",
            format!("{n} vertices"),
            "at least 3 vertices of a polygon",
        ));
    }
    for (i, v) in spec.vertices.iter().enumerate() {
        if !(in_range(v[0]) && in_range(v[1])) {
            return Err(SceneError::invalid(format!("object.vertices[{i}]"), fmt_pt(*v), coordinates()));
        }
    }
    let vertices: Vec<Vec2> = spec.vertices.iter().map(|&v| Vec2::from_array(v)).collect();
    for i in 0..n {
        let j = (i + 1) % n;
        if (vertices[j] - vertices[i]).norm() <= 1e-12 {
            return Err(SceneError::invalid(
                format!("object.vertices[{j}]"),
                fmt_pt(spec.vertices[j]),
                format!("a vertex distinct from vertex {i} (facets have positive length)"),
            ));
        }
    }
    let area = signed_area(&vertices);
    if area <= 0.0 {
        return Err(SceneError::invalid(
            "object.vertices",
            format!("a polygon with signed area {area:.6e} m² (clockwise or degenerate)"),
            "vertices in counter-clockwise order (positive signed area)",
        ));
    }
    if let Some((i, j)) = first_self_intersection(&vertices) {
        return Err(SceneError::invalid(
            "object.vertices",
            format!("a polygon whose facets {i} and {j} intersect"),
            "a simple (not self-intersecting) polygon",
        ));
    }
    let c = centroid(&vertices).unwrap_or(Vec2::ZERO);
    if c.norm() > CENTROID_TOLERANCE {
        return Err(SceneError::invalid(
            "object.vertices",
            format!("a polygon with centroid ({:.9}, {:.9})", c.x, c.y),
            format!(
                "the body-frame origin at the centre of mass (the area centroid) within {CENTROID_TOLERANCE} m: \
                 subtract ({:.9}, {:.9}) from every vertex (and move the poses accordingly)",
                c.x, c.y
            ),
        ));
    }
    check_positive("object.mass", spec.mass)?;
    let (inertia, inertia_given) = match spec.inertia {
        Some(i) => {
            check_positive("object.inertia", i)?;
            (i, true)
        }
        None => {
            let j = polar_moment_about_centroid(&vertices).unwrap_or(0.0);
            (spec.mass / area * j, false)
        }
    };
    let facet_mu = match &spec.mu {
        FrictionSpec::Uniform(m) => {
            check_nonneg("object.mu", *m)?;
            vec![*m; n]
        }
        FrictionSpec::PerFacet(list) => {
            if list.len() != n {
                return Err(SceneError::invalid(
                    "object.mu",
                    format!("a list of {} coefficients", list.len()),
                    format!("one coefficient, or one per facet ({n})"),
                ));
            }
            for (i, m) in list.iter().enumerate() {
                check_nonneg(&format!("object.mu[{i}]"), *m)?;
            }
            list.clone()
        }
    };
    let finger_facets = match &spec.finger_facets {
        None => (0..n).collect(),
        Some(list) => {
            if list.is_empty() {
                return Err(SceneError::invalid("object.finger_facets", "[]", "at least one facet index"));
            }
            let mut set = BTreeSet::new();
            for (i, &f) in list.iter().enumerate() {
                if f >= n {
                    return Err(SceneError::invalid(
                        format!("object.finger_facets[{i}]"),
                        f.to_string(),
                        format!("a facet index in 0..{n}"),
                    ));
                }
                if !set.insert(f) {
                    return Err(SceneError::invalid(
                        format!("object.finger_facets[{i}]"),
                        f.to_string(),
                        "each facet listed once",
                    ));
                }
            }
            set.into_iter().collect()
        }
    };
    check_nonneg("object.finger_facet_margin", spec.finger_facet_margin)?;
    if spec.finger_facet_margin >= 0.5 {
        return Err(SceneError::invalid(
            "object.finger_facet_margin",
            spec.finger_facet_margin.to_string(),
            "a fraction in [0, 0.5) of the facet length",
        ));
    }
    let convex = is_convex_ccw(&vertices);
    Ok(Object {
        vertices,
        mass: spec.mass,
        inertia,
        inertia_given,
        area,
        facet_mu,
        finger_facets,
        finger_facet_margin: spec.finger_facet_margin,
        convex,
    })
}

fn build_environment(spec: &EnvironmentSpec) -> Result<Environment, SceneError> {
    check_positive("environment.contact_tolerance", spec.contact_tolerance)?;
    check_positive("environment.rest_speed_tolerance", spec.rest_speed_tolerance)?;
    check_positive("environment.force_max", spec.force_max)?;
    let mut facets = Vec::new();
    for (i, f) in spec.facets.iter().enumerate() {
        let field = format!("environment.facets[{i}]");
        for (name, p) in [("from", f.from), ("to", f.to)] {
            if !(in_range(p[0]) && in_range(p[1])) {
                return Err(SceneError::invalid(format!("{field}.{name}"), fmt_pt(p), coordinates()));
            }
        }
        let from = Vec2::from_array(f.from);
        let to = Vec2::from_array(f.to);
        let Some(t) = (to - from).normalized().filter(|_| (to - from).norm() > 1e-12) else {
            return Err(SceneError::invalid(format!("{field}.to"), fmt_pt(f.to), "a point distinct from `from`"));
        };
        check_nonneg(&format!("{field}.mu"), f.mu)?;
        let normal = match f.free_side {
            FreeSide::Left => t.perp(),
            FreeSide::Right => -t.perp(),
        };
        facets.push(EnvironmentFacet {
            name: f.name.clone().unwrap_or_else(|| format!("facet{i}")),
            from,
            to,
            mu: f.mu,
            normal,
        });
    }
    Ok(Environment {
        facets,
        contact_tolerance: spec.contact_tolerance,
        rest_speed_tolerance: spec.rest_speed_tolerance,
        force_max: spec.force_max,
    })
}

fn build_plane(spec: &PlaneSpec) -> Result<Plane, SceneError> {
    match *spec {
        PlaneSpec::Sagittal { gravity } => {
            check_nonneg("plane.gravity", gravity)?;
            Ok(Plane::Sagittal { gravity })
        }
        PlaneSpec::Transverse { gravity, table_mu } => {
            check_nonneg("plane.gravity", gravity)?;
            check_nonneg("plane.table_mu", table_mu)?;
            Ok(Plane::Transverse(Table { mu: table_mu, gravity }))
        }
    }
}

fn build_trajectory(spec: &TrajectorySpec) -> Result<Trajectory, SceneError> {
    check_positive("trajectory.dt", spec.dt)?;
    if spec.dt < MIN_DT {
        return Err(SceneError::invalid("trajectory.dt", spec.dt.to_string(), format!("at least {MIN_DT:e} s")));
    }
    if spec.poses.len() < 3 {
        return Err(SceneError::invalid(
            "trajectory.poses",
            format!("{} poses", spec.poses.len()),
            "at least 3 poses (accelerations are second differences)",
        ));
    }
    for (t, p) in spec.poses.iter().enumerate() {
        if !p.iter().all(|&x| in_range(x)) {
            return Err(SceneError::invalid(
                format!("trajectory.poses[{t}]"),
                format!("[{}, {}, {}]", p[0], p[1], p[2]),
                format!("finite [x, y, θ], each of magnitude at most {MAX_MAGNITUDE:e}"),
            ));
        }
    }
    Ok(Trajectory {
        dt: spec.dt,
        before: spec.before,
        poses: spec.poses.iter().map(|&p| Pose::from_array(p)).collect(),
    })
}

/// Most fingers a scene may have. The paper's problems have one to three fingers and the model
/// grows with the count; a count past this is taken for a typo (a huge one would exhaust memory
/// before any message).
pub const MAX_FINGERS: usize = 16;

/// Most McCormick pieces per bilinear term ([`ModelSpec::mccormick_pieces`], and the planner's
/// override of it). Each piece adds a binary and rows per finger and step; past a few dozen the
/// envelope is tighter than the model's tolerances can tell, and a huge value exhausts memory.
pub const MAX_MCCORMICK_PIECES: usize = 64;

/// Most sides of the table-friction polygon ([`ModelSpec::table_polygon_sides`]); at 64 sides
/// the polygon is within 0.12% of the disc.
pub const MAX_TABLE_POLYGON_SIDES: usize = 64;

fn build_fingers(spec: &FingersSpec) -> Result<Fingers, SceneError> {
    if !(1..=MAX_FINGERS).contains(&spec.count) {
        return Err(SceneError::invalid(
            "fingers.count",
            spec.count.to_string(),
            format!("between 1 and {MAX_FINGERS} fingers"),
        ));
    }
    let (lo, hi) = (spec.workspace.min, spec.workspace.max);
    for (name, p) in [("min", lo), ("max", hi)] {
        if !(in_range(p[0]) && in_range(p[1])) {
            return Err(SceneError::invalid(format!("fingers.workspace.{name}"), fmt_pt(p), coordinates()));
        }
    }
    if !(lo[0] < hi[0] && lo[1] < hi[1]) {
        return Err(SceneError::invalid(
            "fingers.workspace",
            format!("min = {}, max = {}", fmt_pt(lo), fmt_pt(hi)),
            "min < max in both coordinates",
        ));
    }
    check_positive("fingers.force_max", spec.force_max)?;
    Ok(Fingers {
        count: spec.count,
        workspace: Aabb::new(Vec2::from_array(lo), Vec2::from_array(hi)),
        force_max: spec.force_max,
    })
}

fn build_model(spec: &ModelSpec) -> Result<ModelParams, SceneError> {
    if !(1..=MAX_MCCORMICK_PIECES).contains(&spec.mccormick_pieces) {
        return Err(SceneError::invalid(
            "model.mccormick_pieces",
            spec.mccormick_pieces.to_string(),
            format!("between 1 and {MAX_MCCORMICK_PIECES} pieces"),
        ));
    }
    if !(3..=MAX_TABLE_POLYGON_SIDES).contains(&spec.table_polygon_sides) {
        return Err(SceneError::invalid(
            "model.table_polygon_sides",
            spec.table_polygon_sides.to_string(),
            format!("between 3 and {MAX_TABLE_POLYGON_SIDES} sides"),
        ));
    }
    Ok(ModelParams { mccormick_pieces: spec.mccormick_pieces, table_polygon_sides: spec.table_polygon_sides })
}

fn build_cost(spec: &CostSpec) -> Result<CostWeights, SceneError> {
    check_nonneg("cost.force", spec.force)?;
    check_nonneg("cost.acceleration", spec.acceleration)?;
    check_nonneg("cost.margin", spec.margin)?;
    check_nonneg("cost.environment_force", spec.environment_force)?;
    Ok(CostWeights {
        force: spec.force,
        acceleration: spec.acceleration,
        margin: spec.margin,
        environment_force: spec.environment_force,
    })
}

fn half_plane(field: &str, h: &HalfPlaneSpec) -> Result<HalfPlane, SceneError> {
    let value = format!("{{ a = {}, b = {} }}", fmt_pt(h.a), h.b);
    if !(in_range(h.a[0]) && in_range(h.a[1]) && in_range(h.b)) {
        return Err(SceneError::invalid(
            field,
            value,
            format!("finite a and b, each of magnitude at most {MAX_MAGNITUDE:e}"),
        ));
    }
    HalfPlane::new(Vec2::from_array(h.a), h.b)
        .normalized()
        .filter(|_| Vec2::from_array(h.a).norm() > 1e-12)
        .ok_or_else(|| SceneError::invalid(field, value, "a non-zero normal a"))
}

fn build_regions(spec: &RegionsSpec, object: &Object, env: &Environment) -> Result<Vec<Region>, SceneError> {
    check_nonneg("regions.clearance", spec.clearance)?;
    match spec.mode {
        RegionsMode::Auto => {
            if !spec.list.is_empty() {
                return Err(SceneError::invalid(
                    "regions.list",
                    format!("{} regions with mode = \"auto\"", spec.list.len()),
                    "no list in auto mode (or mode = \"explicit\")",
                ));
            }
            if !object.is_convex() {
                return Err(SceneError::invalid(
                    "regions.mode",
                    "\"auto\" for a non-convex object",
                    "mode = \"explicit\" with a [[regions.list]] of convex regions covering the free space",
                ));
            }
            let world: Vec<HalfPlane> = env.facets.iter().map(|f| f.free_half_plane(spec.clearance)).collect();
            Ok((0..object.num_facets())
                .map(|f| {
                    let facet = object.facet(f);
                    let n = facet.outward_normal();
                    // Outside facet f: n·(p − start) ≥ 0  ⇔  (−n)·p ≤ −n·start.
                    Region {
                        name: format!("outside_facet{f}"),
                        object: vec![HalfPlane::new(-n, -n.dot(facet.start))],
                        world: world.clone(),
                        source: RegionSource::Auto { facet: f },
                    }
                })
                .collect())
        }
        RegionsMode::Explicit => {
            if spec.list.is_empty() {
                return Err(SceneError::invalid(
                    "regions.list",
                    "no regions with mode = \"explicit\"",
                    "at least one [[regions.list]] region",
                ));
            }
            if spec.clearance != 0.0 {
                return Err(SceneError::invalid(
                    "regions.clearance",
                    spec.clearance.to_string(),
                    "no clearance in explicit mode (write it into the world half-planes)",
                ));
            }
            let mut out = Vec::new();
            for (i, r) in spec.list.iter().enumerate() {
                let field = format!("regions.list[{i}]");
                if r.object.is_empty() && r.world.is_empty() {
                    return Err(SceneError::invalid(field, "a region with no half-planes", "at least one half-plane"));
                }
                let object = r
                    .object
                    .iter()
                    .enumerate()
                    .map(|(k, h)| half_plane(&format!("{field}.object[{k}]"), h))
                    .collect::<Result<Vec<_>, _>>()?;
                let world = r
                    .world
                    .iter()
                    .enumerate()
                    .map(|(k, h)| half_plane(&format!("{field}.world[{k}]"), h))
                    .collect::<Result<Vec<_>, _>>()?;
                // Each frame's half-planes must leave room for a finger: an empty set would make
                // every plan infeasible with a reason only bound propagation's report gives.
                for (frame, planes, specs) in [("object", &object, &r.object), ("world", &world, &r.world)] {
                    let part = clip_square(planes, 2.0 * MAX_MAGNITUDE);
                    if signed_area(&part) <= 1e-12 {
                        let shown: Vec<String> =
                            specs.iter().map(|h| format!("{{ a = {}, b = {} }}", fmt_pt(h.a), h.b)).collect();
                        return Err(SceneError::invalid(
                            format!("{field}.{frame}"),
                            format!("[{}]", shown.join(", ")),
                            "half-planes whose intersection has an interior (a place a finger can be)",
                        ));
                    }
                }
                out.push(Region {
                    name: r.name.clone().unwrap_or_else(|| format!("region{i}")),
                    object,
                    world,
                    source: RegionSource::Explicit { index: i },
                });
            }
            Ok(out)
        }
    }
}

fn check_poses_outside_environment(
    object: &Object,
    env: &Environment,
    trajectory: &Trajectory,
) -> Result<(), SceneError> {
    for (t, &pose) in trajectory.poses.iter().enumerate() {
        for (v, p) in object.world_vertices(pose).into_iter().enumerate() {
            let (depth, facet) = env.penetration(p);
            if depth > env.contact_tolerance {
                let k = facet.unwrap_or(0);
                return Err(SceneError::invalid(
                    format!("trajectory.poses[{t}]"),
                    format!(
                        "[{}, {}, {}], which puts object vertex {v} at ({:.7}, {:.7}), {depth:.3e} m inside \
                         environment facet {k} ({})",
                        pose.x, pose.y, pose.theta, p.x, p.y, env.facets[k].name
                    ),
                    format!(
                        "a pose with every vertex on the free side of every facet (within {} m)",
                        env.contact_tolerance
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn build(spec: SceneSpec) -> Result<Scene, SceneError> {
    let object = build_object(&spec.object)?;
    let environment = build_environment(&spec.environment)?;
    let plane = build_plane(&spec.plane)?;
    let trajectory = build_trajectory(&spec.trajectory)?;
    let fingers = build_fingers(&spec.fingers)?;
    let model = build_model(&spec.model)?;
    let cost = build_cost(&spec.cost)?;
    let regions = build_regions(&spec.regions, &object, &environment)?;
    check_poses_outside_environment(&object, &environment, &trajectory)?;
    let kinematics = Kinematics::compute(&object, &environment, &plane, &trajectory);
    Ok(Scene {
        name: spec.name.clone().unwrap_or_else(|| "scene".to_string()),
        description: spec.description.clone().unwrap_or_default(),
        spec,
        object,
        environment,
        plane,
        trajectory,
        fingers,
        model,
        cost,
        regions,
        kinematics,
    })
}
