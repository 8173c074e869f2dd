//! Random models with on/off squares whose switched-on terms can cancel each other (the
//! situation of a finger spread over opposite facets), shared by the HiGHS and `bnb`
//! perspective tests.
#![cfg(feature = "clarabel")]

use mico_dsl::{LinExpr, LinearConstraint, Model, QuadExpr, VarSpec};

use crate::xorshift::Rng;

/// `m` switches `z_i` (at most 1–3 on), terms `x_i ∈ [−u_i·z_i, u_i·z_i]` with
/// `Σ a_i·x_i = b`, cost `Σ w_i·x_i² + Σ c_i·z_i − Σ d_i·σ_i·x_i` (σ_i = ±1): the reward pushes
/// each term to one side and the balance row makes the terms cancel.
pub fn instance(seed: u64, on_off: bool) -> Model {
    let mut r = Rng::seeded(seed);
    let m = 3 + (r.next() * 3.0) as usize;
    let mut model = Model::new(format!("perspective_{seed}"));
    let mut cost = QuadExpr::new();
    let mut balance = LinExpr::new();
    let mut count = LinExpr::new();
    for i in 0..m {
        let u = r.range(0.5, 2.0);
        let z = model.add_var(VarSpec::binary().named(format!("z{i}"))).unwrap();
        let x = model.add_var(VarSpec::continuous(-u, u).named(format!("x{i}"))).unwrap();
        model.add(LinearConstraint::leq(x - u * z, 0.0)).unwrap();
        model.add(LinearConstraint::geq(x + u * z, 0.0)).unwrap();
        let w = r.range(0.5, 3.0);
        if on_off {
            cost.add_square_on(w, x.into(), z);
        } else {
            cost.add_square(w, x.into());
        }
        let side = if r.next() < 0.5 { 1.0 } else { -1.0 };
        cost.linear += r.range(0.0, 0.5) * z;
        cost.linear -= side * r.range(0.5, 2.0) * x;
        balance += r.range(0.5, 1.5) * x;
        count += z;
    }
    // |b| ≤ ¼ ≤ a_i·u_i: one term alone can meet the balance
    model.add(LinearConstraint::equals(balance, r.range(-0.25, 0.25))).unwrap();
    // a second switch on the count (it keeps the model a MIP when the z_i are relaxed)
    let extra = model.add_var(VarSpec::binary().named("extra")).unwrap();
    model.add(LinearConstraint::leq(count - 2.0 * extra, 1.0 + (r.next() * 2.0).floor())).unwrap();
    cost.linear += 0.3 * extra;
    model.minimize(cost).unwrap();
    model
}
