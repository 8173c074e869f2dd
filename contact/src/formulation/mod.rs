//! The contact-trajectory model MIQP1 of Aceituno-Cabezas & Rodriguez, written with mico's DSL.
//!
//! One module per constraint group, each citing its equation:
//! [`variables`] (decision variables with bounds derived from the scene), [`dynamics`]
//! (CT1–CT2), [`assignment`] (CT3–CT4), [`sticking`] (CT5), [`environment`] (CT6), [`regions`]
//! (CT7), [`torque`] (CT8–CT9 through the DSL's bilinear construct) and [`cost`] (J).
//! [`extract`] turns a solver's point back into a [`crate::Solution`]. Optional strengthening:
//! [`symmetry`] (order interchangeable fingers) and [`priorities`] (branching priorities).
//!
//! No big-M constant appears here: every implication is an [`mico_dsl::Indicator`] or a
//! [`mico_dsl::Disjunction`] arm (CT3, CT7) whose M the DSL derives from variable bounds — or,
//! with [`FormulationOptions::disjunctions`] = hull, no M at all — and every bound is derived
//! from the scene (workspace, force limits, object geometry).

pub mod assignment;
pub mod cost;
pub mod dynamics;
pub mod environment;
pub mod extract;
pub mod implied_cuts;
pub mod priorities;
pub mod regions;
pub mod sticking;
pub mod symmetry;
pub mod torque;
pub mod variables;

use crate::scene::Scene;
use mico_dsl::{DisjunctionLowering, McCormickForm, Model, ModelError};
pub use symmetry::SymmetryOrder;
use thiserror::Error;
pub use torque::torque_hull_table;
pub use variables::{EnvironmentVars, FacetShare, FacetVars, FingerVars, Handles, TorqueVars};

/// How the torque `(p − q) × λ` of a finger is relaxed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TorqueForm {
    /// The paper's world-frame form (CT8–CT9): `τ = r_x·λ_y − r_y·λ_x` with two bilinear terms per
    /// finger, each a piecewise McCormick envelope over the lever `r` split into M pieces and
    /// the force split at zero (2M cells).
    Paper,
    /// Body frame: with the contact point `a_f + s·e_f` and the force `α₁γ₁ + α₂γ₂` in facet f's
    /// cone, `e_f × γ = |e_f|` for both rays, so `τ = Σ_f α_f·(a_f × γ_f) + s·L` with the single
    /// sign-definite product `s·L`, `L = Σ_f |e_f|(α_f1 + α_f2) ≥ 0`: M cells, no sign split.
    #[default]
    Body,
}

/// How the force term `Σ‖λ‖²` of the cost is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceCost {
    /// [`ForceCost::Facet`] for a backend that relaxes on/off squares by their perspective
    /// (HiGHS's tangent cuts, `bnb`'s cones; see
    /// [`mico_backends::BackendKind::uses_perspective`]), [`ForceCost::Total`] otherwise: the
    /// planner resolves it for its backend
    /// ([`ForceCost::for_backend`]); [`formulate`] alone, knowing no backend, reads it as
    /// `Total`.
    #[default]
    Auto,
    /// The paper's `‖λ_c(t)‖²` of each finger's total force.
    Total,
    /// `Σ_f ‖λ_f‖²` over the facet forces `λ_f = α_f1·γ_f1 + α_f2·γ_f2`, each an on/off square
    /// of its contact binary `T_f` ([`mico_dsl::QuadExpr::add_square_on`]). The same value at
    /// every integer point (one facet carries the whole force); a backend that relaxes on/off
    /// squares by their perspective (HiGHS's tangent cuts, `bnb`'s cones) no longer lets a
    /// fractional finger cancel forces on opposite facets for free. A backend that keeps the
    /// plain squares sees a different relaxation, not a tighter one (measured: BENCHMARKS.md).
    Facet,
}

impl ForceCost {
    /// `Auto` resolved for a backend (see [`ForceCost::Auto`]); the other values unchanged.
    pub fn for_backend(self, backend: mico_backends::BackendKind) -> ForceCost {
        match self {
            ForceCost::Auto if backend.uses_perspective() => ForceCost::Facet,
            ForceCost::Auto => ForceCost::Total,
            other => other,
        }
    }
}

impl std::fmt::Display for ForceCost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ForceCost::Auto => "auto",
            ForceCost::Total => "total",
            ForceCost::Facet => "facet",
        })
    }
}

impl std::str::FromStr for ForceCost {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(ForceCost::Auto),
            "total" => Ok(ForceCost::Total),
            "facet" => Ok(ForceCost::Facet),
            other => Err(format!("`{other}`: expected `auto`, `total` or `facet`")),
        }
    }
}

/// Which terms of the cost J are included.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CostTerms {
    /// `Σ‖λ‖²`.
    pub force: bool,
    /// `Σ‖p̈‖²`.
    pub acceleration: bool,
    /// `−Σβ`.
    pub margin: bool,
}

impl Default for CostTerms {
    fn default() -> Self {
        CostTerms { force: true, acceleration: true, margin: true }
    }
}

impl std::fmt::Display for CostTerms {
    /// The `--cost` spelling: the included terms, comma-separated (`none` when there is none).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = [(self.force, "force"), (self.acceleration, "acceleration"), (self.margin, "margin")]
            .iter()
            .filter_map(|&(on, name)| on.then_some(name))
            .collect();
        f.write_str(if names.is_empty() { "none" } else { "" })?;
        f.write_str(&names.join(","))
    }
}

impl std::str::FromStr for CostTerms {
    type Err = String;
    /// A comma-separated list of `force`, `acceleration`, `margin` (e.g. `force,margin`), each
    /// at most once; or `none` (none of the three; the scene's `environment_force` term is not
    /// one of them, and with its weight at 0 any feasible plan is optimal).
    fn from_str(s: &str) -> Result<Self, String> {
        let mut t = CostTerms { force: false, acceleration: false, margin: false };
        if s.trim() == "none" {
            return Ok(t);
        }
        for part in s.split(',').map(str::trim) {
            let slot = match part {
                "force" => &mut t.force,
                "acceleration" => &mut t.acceleration,
                "margin" => &mut t.margin,
                "" => return Err(format!("`{s}`: an empty cost term (expected force, acceleration, margin, or none)")),
                other => return Err(format!("unknown cost term `{other}` (expected force, acceleration, margin)")),
            };
            if *slot {
                return Err(format!("`{s}`: the cost term `{part}` is listed twice"));
            }
            *slot = true;
        }
        Ok(t)
    }
}

/// Options of the formulation.
#[derive(Clone, Debug, PartialEq)]
pub struct FormulationOptions {
    /// Torque relaxation.
    pub torque: TorqueForm,
    /// How McCormick cells are selected (hull or big-M).
    pub mccormick_form: McCormickForm,
    /// Override of the scene's number of McCormick pieces, 1 to
    /// [`crate::scene::MAX_MCCORMICK_PIECES`].
    pub pieces: Option<usize>,
    /// Cost terms.
    pub cost: CostTerms,
    /// Order interchangeable fingers ([`symmetry`]), cutting off relabelled copies of plans.
    pub symmetry_breaking: bool,
    /// Which order [`symmetry`] imposes when `symmetry_breaking` is on.
    pub symmetry_order: SymmetryOrder,
    /// Give the binaries branching priorities ([`priorities`]: facets, regions, cells).
    pub branching_priorities: bool,
    /// How the facet (CT3) and region (CT7) disjunctions are lowered: big-M indicators (the
    /// paper's form) or the convex hull.
    pub disjunctions: DisjunctionLowering,
    /// Write the force limit and the friction margin per facet, scaled by the facet's binary
    /// (the hull of the facet's force set, [`assignment`]), instead of only on the finger's total
    /// force and weights as the paper does. Exact at integer points, a tighter relaxation.
    pub force_hull: bool,
    /// How the force term of the cost is written ([`ForceCost`]).
    pub force_cost: ForceCost,
    /// Bound finger positions by the free space at each step and restrict each facet's contact
    /// parameters to the part a finger can reach there and, sticking, one step later
    /// ([`crate::reach`]); a facet it cannot reach has its binary fixed at 0.
    pub reach_bounds: bool,
    /// With the body-frame torque: also write each facet's share of the product `s·L` within
    /// its own McCormick envelope scaled by the facet's binary ([`torque`]'s torque hull). Valid
    /// (it cuts off no point whose torque is the exact product) and tighter than the envelope of
    /// the finger's total product alone, at fractional and at integer points: not an exact
    /// reformulation, so its optimum can be higher. Ignored by the paper's form.
    pub torque_hull: bool,
    /// Forbid a finger in contact with one facet at a step to be on a facet apart from it one
    /// step later ([`implied_cuts`]' transition cuts, implied by CT5). Valid at every integer
    /// point, so it changes no optimum; a tighter relaxation.
    pub transition_cuts: bool,
    /// Tie a finger's facet binary to the free-space regions that hold the facet's contact
    /// range at that step and, sticking, one step later ([`implied_cuts`]' region cuts, implied
    /// by CT3, CT5 and CT7). Valid at every integer point; a tighter relaxation.
    pub region_cuts: bool,
}

impl FormulationOptions {
    /// These options with the choices that depend on the backend resolved for `backend`
    /// ([`ForceCost::for_backend`]).
    pub fn for_backend(&self, backend: mico_backends::BackendKind) -> FormulationOptions {
        FormulationOptions { force_cost: self.force_cost.for_backend(backend), ..self.clone() }
    }
}

impl Default for FormulationOptions {
    fn default() -> Self {
        FormulationOptions {
            torque: TorqueForm::default(),
            mccormick_form: McCormickForm::Hull,
            pieces: None,
            cost: CostTerms::default(),
            // Measured (BENCHMARKS.md): priorities cut bnb's nodes 1.7–4.5×; ordering the
            // fingers by their first-step facet speeds up every 2-finger T = 5 scene, HiGHS
            // 2.2–3.7×, bnb up to 1.3×, with the same optima.
            symmetry_breaking: true,
            symmetry_order: SymmetryOrder::default(),
            branching_priorities: true,
            disjunctions: DisjunctionLowering::BigM,
            // Measured (BENCHMARKS.md): with the hull, HiGHS solves the 2-finger T = 5 scenes
            // 2.2–5.6× faster and the T = 10 transverse wall scene within the limit; with the
            // force cost per facet (perspective cuts on HiGHS) the slow scenes gain again.
            force_hull: true,
            force_cost: ForceCost::default(),
            reach_bounds: true,
            // Measured (BENCHMARKS.md, "The torque hull"): `bnb` needs 1.6–2.6× fewer nodes on
            // the 2-finger scenes that branch; HiGHS, which wins most races, is 16–90% slower on
            // the 2-finger pivots, the rotation and the transverse wall.
            torque_hull: false,
            // Measured (BENCHMARKS.md, "Cuts implied by CT3, CT5 and CT7"): the region cuts cut
            // bnb's nodes on the T = 10 wall scenes 874 -> 262 and 521 -> 325, and on every
            // 2-finger T = 5 scene that branches; the transition cuts alone do about as well on
            // the sagittal wall, worse on the rest, and nothing on top of the region cuts.
            transition_cuts: false,
            region_cuts: true,
        }
    }
}

/// Why a scene could not be formulated.
#[derive(Debug, Error)]
pub enum FormulationError {
    /// The DSL rejected something the formulation built (a bug, or a degenerate scene).
    #[error("building the model: {0}")]
    Model(#[from] ModelError),
    /// An option value is invalid.
    #[error("formulation option `{option}` = {value}: expected {expected}")]
    InvalidOption {
        /// Option.
        option: &'static str,
        /// Value.
        value: String,
        /// What is allowed.
        expected: String,
    },
}

/// A scene's model with handles to its variables.
#[derive(Clone, Debug)]
pub struct ContactModel {
    /// The DSL model.
    pub model: Model,
    /// Handles to read a solution back.
    pub handles: Handles,
    /// The options it was built with.
    pub options: FormulationOptions,
}

/// Builds MIQP1 for a scene.
pub fn formulate(scene: &Scene, options: &FormulationOptions) -> Result<ContactModel, FormulationError> {
    let pieces = options.pieces.unwrap_or(scene.model().mccormick_pieces);
    if !(1..=crate::scene::MAX_MCCORMICK_PIECES).contains(&pieces) {
        return Err(FormulationError::InvalidOption {
            option: "pieces",
            value: pieces.to_string(),
            expected: format!("between 1 and {}", crate::scene::MAX_MCCORMICK_PIECES),
        });
    }
    let mut model = Model::new(scene.name());
    let reach = options.reach_bounds.then(|| crate::reach::reach(scene));
    let mut h = variables::create(&mut model, scene, options, reach.as_ref())?;
    assignment::add(&mut model, scene, &h, options.disjunctions, options.force_hull)?;
    sticking::add(&mut model, scene, &h)?;
    if options.transition_cuts {
        implied_cuts::add_transition_cuts(&mut model, scene, &h)?;
    }
    if options.region_cuts {
        implied_cuts::add_region_cuts(&mut model, scene, &h)?;
    }
    environment::add(&mut model, scene, &h)?;
    regions::add(&mut model, scene, &h, options.disjunctions)?;
    torque::add(&mut model, scene, &mut h, options, pieces)?;
    dynamics::add(&mut model, scene, &h)?;
    cost::set(&mut model, scene, &h, options.cost, options.force_cost)?;
    if options.symmetry_breaking {
        symmetry::add(&mut model, &h, options.symmetry_order)?;
    }
    if options.branching_priorities {
        priorities::set(&mut model, &h)?;
    }
    Ok(ContactModel { model, handles: h, options: options.clone() })
}
