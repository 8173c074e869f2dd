//! The decision variables of MIQP1 (the paper's Table I), with bounds derived from the scene.
//!
//! Per step `t` and finger `c`: position `p` (the workspace box, or with
//! [`FormulationOptions::reach_bounds`] the bounding box of the free space in it at that step),
//! force `λ` (`|λx|, |λy| ≤ F`), and
//! per facet `f` the finger may touch a contact binary `T_f` (CT3), a contact parameter
//! `s_f ∈ [0, 1]` (the point `a_f + s_f·e_f`, the paper's facet weights `ρ = (1 − s, s)`), and
//! cone weights `α_f1, α_f2 ≥ 0` (CT3); region binaries `R_r` (CT7); the friction margin `β`;
//! the torque surrogate `τ`. Per environment contact: its force and cone weights (CT6).
//! The cone rays have normal part 1, so `α_f1 + α_f2` is the normal force. Each weight and their
//! sum are bounded exactly by what `|λx|, |λy| ≤ F` allows in that facet's world cone at that
//! step ([`crate::friction::FrictionCone::weight_bounds`]), and the margin by
//! `β ≤ 2·max_f min(max α_f1, max α_f2)`; the isotropic `√2·F` bounds only the torque. With the
//! force hull on ([`FormulationOptions::force_hull`]) each facet also gets its share `β_f` of the
//! margin, bounded by `2·min(max α_f1, max α_f2)`.

use super::FormulationOptions;
use crate::kinematics::{ContactMode, ContactSupport};
use crate::reach::Reach;
use crate::scene::Scene;
use mico_dsl::{BilinearId, Model, ModelError, Var, VarSpec};

/// The variables of one facet for one finger at one step.
#[derive(Clone, Debug)]
pub struct FacetVars {
    /// Object facet index.
    pub facet: usize,
    /// Contact binary `T_f`.
    pub contact: Var,
    /// Position along the facet, `s ∈ [0, 1]` (0 when not in contact).
    pub s: Var,
    /// Weight of the cone ray `n + μ·t`.
    pub alpha1: Var,
    /// Weight of the cone ray `n − μ·t`.
    pub alpha2: Var,
    /// Largest `α₁ + α₂` (the force's normal part) that the finger's force limit allows on
    /// this facet at this step ([`crate::friction::FrictionCone::weight_bounds`]).
    pub alpha_sum_max: f64,
    /// The range `[lo, hi]` of `s_f` while the facet is active (`lo·T_f ≤ s_f ≤ hi·T_f`, CT3):
    /// the scene's `finger_facet_margin` from the facet's ends or, with the reach bounds, the
    /// part of the facet a finger can reach at this step and, sticking, one step later (the
    /// margin's range for a facet it cannot reach, whose binary is fixed at 0).
    pub s_range: (f64, f64),
    /// This facet's share `β_f` of the friction margin, with the force hull on
    /// ([`super::FormulationOptions::force_hull`]) and the margin term in the cost: the finger's
    /// `β` is `Σ_f β_f`, and each `β_f` is at most twice either ray weight of its facet.
    pub beta: Option<Var>,
}

/// The torque surrogate's variables, by form.
#[derive(Clone, Debug, Default)]
pub enum TorqueVars {
    /// Not built yet.
    #[default]
    None,
    /// Body form: `w = σ·L`.
    Body {
        /// `σ = Σ_f s_f`.
        sigma: Var,
        /// `L = Σ_f |e_f|(α_f1 + α_f2)`.
        lever_force: Var,
        /// The product surrogate.
        w: Var,
        /// The bilinear equality.
        bilinear: BilinearId,
        /// Each facet's share of `w`, in the order of [`FingerVars::facets`], with the torque
        /// hull on ([`super::FormulationOptions::torque_hull`]); empty without it.
        shares: Vec<FacetShare>,
    },
    /// Paper form: `τ = w₁ − w₂`, `w₁ ≈ r_x·λ_y`, `w₂ ≈ r_y·λ_x`.
    Paper {
        /// World lever `r_x`.
        rx: Var,
        /// World lever `r_y`.
        ry: Var,
        /// Surrogate of `r_x·λ_y`.
        w1: Var,
        /// Surrogate of `r_y·λ_x`.
        w2: Var,
        /// The two bilinear equalities.
        bilinears: [BilinearId; 2],
    },
}

/// One facet's share `w_f ≈ s_f·L_f` of a finger's body-frame product (the torque hull). Its
/// envelope's range of `s_f` is the facet's [`FacetVars::s_range`].
#[derive(Clone, Debug, PartialEq)]
pub struct FacetShare {
    /// The share's column.
    pub w: Var,
    /// The upper end `L̄_f = |e_f|·A_f` of `L_f = |e_f|(α_f1 + α_f2)`, whose lower end is 0.
    pub l_max: f64,
}

/// One finger at one step.
#[derive(Clone, Debug)]
pub struct FingerVars {
    /// Position x (world).
    pub px: Var,
    /// Position y (world).
    pub py: Var,
    /// Force x (world).
    pub fx: Var,
    /// Force y (world).
    pub fy: Var,
    /// Per allowed facet.
    pub facets: Vec<FacetVars>,
    /// Region binaries, one per scene region.
    pub regions: Vec<Var>,
    /// Friction margin β (when the margin term is on).
    pub beta: Option<Var>,
    /// Torque surrogate τ.
    pub tau: Var,
    /// The torque relaxation's variables.
    pub torque: TorqueVars,
}

/// One environment contact at one step.
#[derive(Clone, Debug)]
pub struct EnvironmentVars {
    /// Object vertex.
    pub vertex: usize,
    /// Environment facet, `None` for the transverse table.
    pub facet: Option<usize>,
    /// Force x (world); fixed for a sliding table contact.
    pub fx: Var,
    /// Force y (world).
    pub fy: Var,
    /// Cone weights (two sticking, one sliding, none on the table).
    pub weights: Vec<Var>,
}

/// All handles, indexed `[t][c]` for fingers and `[t][k]` for environment contacts.
#[derive(Clone, Debug)]
pub struct Handles {
    /// Fingers per step.
    pub fingers: Vec<Vec<FingerVars>>,
    /// Environment contacts per step (same order as the kinematics' contact list).
    pub environment: Vec<Vec<EnvironmentVars>>,
    /// Largest normal force of a finger in any direction, `√2·F` (bounds the torque surrogate).
    pub alpha_max: f64,
}

fn var(m: &mut Model, name: String, lb: f64, ub: f64) -> Result<Var, ModelError> {
    m.add_var(VarSpec::continuous(lb, ub).named(name))
}

fn binary(m: &mut Model, name: String) -> Result<Var, ModelError> {
    m.add_var(VarSpec::binary().named(name))
}

/// Creates every variable with its bounds.
pub fn create(
    m: &mut Model,
    scene: &Scene,
    opts: &FormulationOptions,
    reach: Option<&Reach>,
) -> Result<Handles, ModelError> {
    let fingers = scene.fingers();
    let ws = fingers.workspace;
    let f_max = fingers.force_max;
    let margin = scene.object().finger_facet_margin();
    let alpha_max = std::f64::consts::SQRT_2 * f_max;
    let tau_max = scene.object().radius() * alpha_max * (1.0 + max_mu(scene));
    let mut all_fingers = Vec::with_capacity(scene.steps());
    let mut all_env = Vec::with_capacity(scene.steps());
    for t in 0..scene.steps() {
        let mut row = Vec::with_capacity(fingers.count);
        for c in 0..fingers.count {
            let tag = |n: &str| format!("{n}[{c}][{t}]");
            // the free space's bounding box at this step, within the workspace
            let b = reach.and_then(|r| r.position[t]).unwrap_or(ws);
            let px = var(m, tag("px"), b.min.x, b.max.x)?;
            let py = var(m, tag("py"), b.min.y, b.max.y)?;
            let fx = var(m, tag("fx"), -f_max, f_max)?;
            let fy = var(m, tag("fy"), -f_max, f_max)?;
            let mut facets = Vec::new();
            // β ≤ 2·min(α₁, α₂) on the one active facet.
            let mut beta_max = 0.0f64;
            for (k, &f) in scene.object().finger_facets().iter().enumerate() {
                let ftag = |n: &str| format!("{n}[{c}][{t}][{f}]");
                // The cone's weights are bounded by the force components' limit, exactly.
                let wb = scene.finger_cone(t, f).weight_bounds(f_max);
                beta_max = beta_max.max(2.0 * wb.alpha1.min(wb.alpha2));
                let beta = if opts.cost.margin && opts.force_hull {
                    Some(var(m, ftag("beta"), 0.0, 2.0 * wb.alpha1.min(wb.alpha2))?)
                } else {
                    None
                };
                let contact = binary(m, ftag("T"))?;
                if reach.is_some_and(|r| r.contact[t][k].is_none()) {
                    // no point of the facet is reachable here (and, sticking, one step later)
                    m.set_bounds(contact, 0.0, 0.0)?;
                }
                let s_range = reach.and_then(|r| r.contact[t][k]).unwrap_or((margin, 1.0 - margin));
                facets.push(FacetVars {
                    facet: f,
                    contact,
                    s: var(m, ftag("s"), 0.0, 1.0)?,
                    alpha1: var(m, ftag("a1"), 0.0, wb.alpha1)?,
                    alpha2: var(m, ftag("a2"), 0.0, wb.alpha2)?,
                    alpha_sum_max: wb.sum,
                    s_range,
                    beta,
                });
            }
            let regions =
                (0..scene.regions().len()).map(|r| binary(m, format!("R[{c}][{t}][{r}]"))).collect::<Result<_, _>>()?;
            let beta = if opts.cost.margin { Some(var(m, tag("beta"), 0.0, beta_max)?) } else { None };
            let tau = var(m, tag("tau"), -tau_max, tau_max)?;
            row.push(FingerVars { px, py, fx, fy, facets, regions, beta, tau, torque: TorqueVars::None });
        }
        all_fingers.push(row);

        let fe = scene.environment().force_max();
        let mut env = Vec::new();
        for (k, contact) in scene.kinematics().step(t).contacts.iter().enumerate() {
            let tag = |n: &str| format!("{n}[{t}][{k}]");
            let (fx, fy, weights) = match (&contact.support, &contact.mode) {
                (ContactSupport::Table { .. }, ContactMode::Sliding { .. }) => {
                    // The table's friction at a moving vertex is known: fix it.
                    let f = contact.table_sliding_force().unwrap_or(crate::Vec2::ZERO);
                    (var(m, tag("ex"), f.x, f.x)?, var(m, tag("ey"), f.y, f.y)?, Vec::new())
                }
                (ContactSupport::Table { limit }, ContactMode::Sticking) => {
                    // Corners of the circumscribed polygon lie at limit / cos(π/K).
                    let k_sides = scene.model().table_polygon_sides as f64;
                    let r = limit / (std::f64::consts::PI / k_sides).cos();
                    (var(m, tag("ex"), -r, r)?, var(m, tag("ey"), -r, r)?, Vec::new())
                }
                (ContactSupport::Facet { .. }, ContactMode::Sliding { .. }) => {
                    let w = var(m, tag("eb"), 0.0, 2.0 * fe)?;
                    (var(m, tag("ex"), -fe, fe)?, var(m, tag("ey"), -fe, fe)?, vec![w])
                }
                (ContactSupport::Facet { .. }, ContactMode::Sticking) => {
                    let w1 = var(m, tag("eb1"), 0.0, 2.0 * fe)?;
                    let w2 = var(m, tag("eb2"), 0.0, 2.0 * fe)?;
                    (var(m, tag("ex"), -fe, fe)?, var(m, tag("ey"), -fe, fe)?, vec![w1, w2])
                }
            };
            env.push(EnvironmentVars { vertex: contact.vertex, facet: contact.facet, fx, fy, weights });
        }
        all_env.push(env);
    }
    Ok(Handles { fingers: all_fingers, environment: all_env, alpha_max })
}

/// Largest finger friction coefficient over the facets a finger may touch.
pub fn max_mu(scene: &Scene) -> f64 {
    scene.object().finger_facets().iter().map(|&f| scene.object().facet_mu(f)).fold(0.0, f64::max)
}
