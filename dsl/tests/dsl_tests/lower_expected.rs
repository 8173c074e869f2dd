//! Expected-model tests, in the style of MathOptInterface's bridge tests: a small model is
//! lowered and its standard form, dumped as text, is compared with an expected model written by
//! hand. Every expected row below was derived on paper from the pass's documented target form
//! (the derivation is in the comment above each literal), not copied from the output.

use crate::common;

use crate::common::assert_dump;
use mico_dsl::lower::big_m::Side;
use mico_dsl::{
    lower, Bilinear, Group, Indicator, LinearConstraint, LowerOptions, Lowered, McCormickForm, Model, VarSpec,
};

fn lowered(m: &Model) -> Lowered {
    lower(m, &LowerOptions::default()).expect("model lowers")
}

/// `cap: z ⇒ x + y ≤ 1` with x ∈ [0, 4], y ∈ [-1, 1]:
/// max(x + y) = 5, so M = 5 − 1 = 4 and the row is x + y − 1 ≤ 4(1 − z), i.e. x + y + 4z ≤ 5.
/// `slack: z ⇒ x ≤ 4` has M = 4 − 4 = 0: it holds for every z and gives no row.
/// Objective (x − 2)² + y − z: ½·H_xx = 1 so H_xx = 2; linear −4x + y − z; constant 4;
/// the model's own square is kept for the decomposition.
#[test]
fn tiny_indicator_model() {
    let mut m = Model::new("tiny");
    let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::continuous(-1.0, 1.0).named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::leq(x + y, 1.0)).named("cap")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::leq(x, 4.0)).named("slack")).unwrap();
    m.minimize((x - 2.0).square() + y - z).unwrap();
    let l = lowered(&m);
    assert_dump(
        &l.form,
        "
        columns:
          x in [0, 4]
          y in [-1, 1]
          z in [0, 1] integer
        rows:
          cap_ub: 1 x + 1 y + 4 z <= 5
        objective: minimize (model sense Minimize)
          constant: 4
          linear: -4 x + 1 y - 1 z
          hessian: x*x 2
          squares (from model): constant 0; linear 1 y - 1 z; 1 * (1 x - 2)^2
        ",
    );
    assert_eq!(l.big_m.len(), 2);
    assert_eq!(
        (l.big_m[0].row.as_str(), l.big_m[0].side, l.big_m[0].derived, l.big_m[0].used),
        ("cap_ub", Side::Upper, 4.0, 4.0)
    );
    assert_eq!(l.big_m[0].reason, None);
    assert_eq!((l.big_m[1].row.as_str(), l.big_m[1].derived), ("slack_ub", 0.0));
    assert!(l.form.rows[0].origin.detail.contains("from bounds"), "{}", l.form.rows[0].origin.detail);
}

/// `eq: z ⇒ x − 2y = 1` with x ∈ [0, 4], y ∈ [0, 1]: x − 2y ∈ [−2, 4].
/// Upper side: M⁺ = 4 − 1 = 3, x − 2y + 3z ≤ 1 + 3 = 4.
/// Lower side: M⁻ = 1 − (−2) = 3, x − 2y − 3z ≥ 1 − 3 = −2.
#[test]
fn equality_under_indicator_gives_two_rows() {
    let mut m = Model::new("eq");
    let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 1.0).named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::equals(x - 2.0 * y, 1.0)).named("eq")).unwrap();
    assert_dump(
        &lowered(&m).form,
        "
        columns:
          x in [0, 4]
          y in [0, 1]
          z in [0, 1] integer
        rows:
          eq_ub: 1 x - 2 y + 3 z <= 4
          eq_lb: 1 x - 2 y - 3 z >= -2
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 0
        ",
    );
}

/// `band: !z ⇒ 1 ≤ x ≤ 3` with x ∈ [0, 4]: the constraint holds at z = 0, so the relaxation
/// is carried by z itself (not 1 − z).
/// Upper: M⁺ = 4 − 3 = 1, x − 3 ≤ 1·z, i.e. x − z ≤ 3.
/// Lower: M⁻ = 1 − 0 = 1, x − 1 ≥ −1·z, i.e. x + z ≥ 1.
/// (z = 1 leaves x ≤ 4 and x ≥ 0, exactly the box.)
#[test]
fn negated_indicator_uses_z_not_one_minus_z() {
    let mut m = Model::new("neg");
    let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(Indicator::new(z, false, LinearConstraint::range(1.0, x, 3.0)).named("band")).unwrap();
    assert_dump(
        &lowered(&m).form,
        "
        columns:
          x in [0, 4]
          z in [0, 1] integer
        rows:
          band_ub: 1 x - 1 z <= 3
          band_lb: 1 x + 1 z >= 1
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 0
        ",
    );
}

/// x ∈ [0, 10]; the bound-derived M of `z ⇒ x ≤ 1` is 10 − 1 = 9.
/// `small` overrides it with 2 (smaller: kept, reason recorded): x + 2·z1 ≤ 1 + 2 = 3.
/// `big` overrides it with 100 (larger: replaced by 9): x + 9·z2 ≤ 10.
/// Maximise x is stored as minimise −x.
#[test]
fn user_big_m_smaller_is_kept_larger_is_replaced() {
    let mut m = Model::new("override");
    let x = m.add_var(VarSpec::continuous(0.0, 10.0).named("x")).unwrap();
    let z1 = m.add_var(VarSpec::binary().named("z1")).unwrap();
    let z2 = m.add_var(VarSpec::binary().named("z2")).unwrap();
    let why = "x <= 3 whenever z1 = 1 (from the plant layout)";
    m.add(Indicator::new(z1, true, LinearConstraint::leq(x, 1.0)).with_big_m(2.0, why).named("small")).unwrap();
    m.add(Indicator::new(z2, true, LinearConstraint::leq(x, 1.0)).with_big_m(100.0, "generous").named("big")).unwrap();
    m.maximize(x).unwrap();
    let l = lowered(&m);
    assert_dump(
        &l.form,
        "
        columns:
          x in [0, 10]
          z1 in [0, 1] integer
          z2 in [0, 1] integer
        rows:
          small_ub: 1 x + 2 z1 <= 3
          big_ub: 1 x + 9 z2 <= 10
        objective: minimize (model sense Maximize)
          constant: 0
          linear: -1 x
        ",
    );
    let small = &l.big_m[0];
    assert_eq!((small.derived, small.used, small.reason.as_deref()), (9.0, 2.0, Some(why)));
    assert!(l.form.rows[0].origin.detail.contains(why), "{}", l.form.rows[0].origin.detail);
    let big = &l.big_m[1];
    assert_eq!((big.derived, big.used), (9.0, 9.0));
    assert!(big.reason.as_deref().unwrap_or("").contains("replaced"), "{:?}", big.reason);
    assert!(l.form.rows[1].origin.detail.contains("replaced"), "{}", l.form.rows[1].origin.detail);
}

/// Propagation runs before big-M: `lim: x ≤ 3` tightens the integer x ∈ [0, 10] to [0, 3]
/// (rounded, so no widening margin shows), and `ind: z ⇒ x ≤ 1` then gets M = 3 − 1 = 2,
/// not 9: x + 2z ≤ 3.
#[test]
fn big_m_uses_propagated_bounds() {
    let mut m = Model::new("prop");
    let x = m.add_var(VarSpec::integer(0.0, 10.0).named("x")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(LinearConstraint::leq(x, 3.0).named("lim")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::leq(x, 1.0)).named("ind")).unwrap();
    assert_dump(
        &lowered(&m).form,
        "
        columns:
          x in [0, 3] integer
          z in [0, 1] integer
        rows:
          lim: 1 x <= 3
          ind_ub: 1 x + 2 z <= 3
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 0
        ",
    );
}

/// Plain McCormick (one piece): u ∈ [0, 2], v ∈ [−1, 3]; w's bounds become the range of u·v,
/// [min(0, 0, −2, 6), max(…)] = [−2, 6]. The four cuts, moved to `w − a·u − b·v (≥/≤) c`:
/// - w ≥ vL·u + uL·v − uL·vL = −u          → u + w ≥ 0
/// - w ≥ vU·u + uU·v − uU·vU = 3u + 2v − 6 → −3u − 2v + w ≥ −6
/// - w ≤ vL·u + uU·v − uU·vL = −u + 2v + 2 → u − 2v + w ≤ 2
/// - w ≤ vU·u + uL·v − uL·vU = 3u          → −3u + w ≤ 0
///
/// No binaries, no SOS1.
#[test]
fn plain_mccormick_has_four_rows_and_no_binaries() {
    let mut m = Model::new("mc1");
    let u = m.add_var(VarSpec::continuous(0.0, 2.0).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(-1.0, 3.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    m.add(Bilinear::new(w, u, v).named("p")).unwrap();
    m.minimize(w).unwrap();
    let l = lowered(&m);
    assert_dump(
        &l.form,
        "
        columns:
          u in [0, 2]
          v in [-1, 3]
          w in [-2, 6]
        rows:
          p_box0: 1 u + 1 w >= 0
          p_box1: -3 u - 2 v + 1 w >= -6
          p_box2: 1 u - 2 v + 1 w <= 2
          p_box3: -3 u + 1 w <= 0
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 1 w
        ",
    );
    assert!(l.form.bilinears[0].cell_binaries.is_empty());
    // Both forms are the same for one cell.
    let hull =
        lower(&m, &LowerOptions { mccormick_form: Some(McCormickForm::BigM), ..LowerOptions::default() }).unwrap();
    assert_eq!(common::dump(&hull.form), common::dump(&l.form));
}

/// u ∈ [0, 2] in two pieces [0, 1], [1, 2]; v ∈ [0, 1]; w ∈ [0, 2] (range of u·v).
/// BigM form: the whole-box cuts, the exactly-one row, then per cell the indicators
/// `y ⇒ u in piece` and `y ⇒ cut`, with M = (bound-derived extreme) − rhs:
///
/// whole box (uL 0, uU 2, vL 0, vU 1): w ≥ 0; w ≥ u + 2v − 2; w ≤ 2v; w ≤ u.
///
/// cell 0 (u ∈ [0, 1]):
/// - u ≤ 1: M = 2 − 1 = 1 → u + y0 ≤ 2; u ≥ 0: M = 0, no row
/// - w ≥ 0 (cut 0): M = 0 − min w = 0, no row
/// - w − u − v ≥ −1: min = 0 − 2 − 1 = −3, M = 2 → w − u − v − 2y0 ≥ −3
/// - w − v ≤ 0: max = 2, M = 2 → w − v + 2y0 ≤ 2
/// - w − u ≤ 0: max = 2, M = 2 → w − u + 2y0 ≤ 2
///
/// cell 1 (u ∈ [1, 2]):
/// - u ≤ 2: M = 0, no row; u ≥ 1: M = 1 − 0 = 1 → u − y1 ≥ 0
/// - w − v ≥ 0: min = −1, M = 1 → w − v − y1 ≥ −1
/// - w − u − 2v ≥ −2: min = −4, M = 2 → w − u − 2v − 2y1 ≥ −4
/// - w − 2v ≤ 0: max = 2, M = 2 → w − 2v + 2y1 ≤ 2
/// - w − u − v ≤ −1: max = 2, M = 3 → w − u − v + 3y1 ≤ 2
#[test]
fn piecewise_two_cells_big_m_form() {
    let mut m = Model::new("mc2");
    let u = m.add_var(VarSpec::continuous(0.0, 2.0).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(0.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    m.add(Bilinear::new(w, u, v).pieces(2).form(McCormickForm::BigM).named("p")).unwrap();
    let l = lowered(&m);
    assert_dump(
        &l.form,
        "
        columns:
          u in [0, 2]
          v in [0, 1]
          w in [0, 2]
          p_y0 in [0, 1] integer
          p_y1 in [0, 1] integer
        rows:
          p_box0: 1 w >= 0
          p_box1: -1 u - 2 v + 1 w >= -2
          p_box2: -2 v + 1 w <= 0
          p_box3: -1 u + 1 w <= 0
          p_one: 1 p_y0 + 1 p_y1 == 1
          p_k0_u_ub: 1 u + 1 p_y0 <= 2
          p_k0_m1_lb: -1 u - 1 v + 1 w - 2 p_y0 >= -3
          p_k0_m2_ub: -1 v + 1 w + 2 p_y0 <= 2
          p_k0_m3_ub: -1 u + 1 w + 2 p_y0 <= 2
          p_k1_u_lb: 1 u - 1 p_y1 >= 0
          p_k1_m0_lb: -1 v + 1 w - 1 p_y1 >= -1
          p_k1_m1_lb: -1 u - 2 v + 1 w - 2 p_y1 >= -4
          p_k1_m2_ub: -2 v + 1 w + 2 p_y1 <= 2
          p_k1_m3_ub: -1 u - 1 v + 1 w + 3 p_y1 <= 2
        sos1:
          exactly-one {p_y0, p_y1} from Bilinear(BilinearId(0))
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 0
        ",
    );
    assert_eq!(l.form.bilinears[0].cell_binaries, vec![3, 4]);
}

/// The same bilinear in hull (disaggregated) form. Columns: y0, y1, then per cell the copies
/// u_c ∈ [min(uL, 0), max(uU, 0)], v_c likewise, w_c over [min(products, 0), max(products, 0)]:
/// cell 0 ([0, 1] × [0, 1]): u0, v0, w0 ∈ [0, 1]; cell 1 ([1, 2] × [0, 1]): u1 ∈ [0, 2],
/// v1 ∈ [0, 1], w1 ∈ [0, 2]. Rows: `u_c − uL·y_c ≥ 0`, `u_c − uU·y_c ≤ 0` (and v), then each
/// cut `w ≥ a·u + b·v + c` as `w_c − a·u_c − b·v_c − c·y_c ≥ 0`:
///
/// cell 0 (a, b, c): (0, 0, 0) ≥; (1, 1, −1) ≥; (0, 1, 0) ≤; (1, 0, 0) ≤
/// cell 1: (0, 1, 0) ≥; (1, 2, −2) ≥; (0, 2, 0) ≤; (1, 1, −1) ≤
///
/// and the sums u = u0 + u1, v = v0 + v1, w = w0 + w1. No whole-box rows (the hull implies them).
#[test]
fn piecewise_two_cells_hull_form() {
    let mut m = Model::new("mc2h");
    let u = m.add_var(VarSpec::continuous(0.0, 2.0).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(0.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    m.add(Bilinear::new(w, u, v).pieces(2).form(McCormickForm::Hull).named("p")).unwrap();
    assert_dump(
        &lowered(&m).form,
        "
        columns:
          u in [0, 2]
          v in [0, 1]
          w in [0, 2]
          p_y0 in [0, 1] integer
          p_y1 in [0, 1] integer
          p_u0 in [0, 1]
          p_v0 in [0, 1]
          p_w0 in [0, 1]
          p_u1 in [0, 2]
          p_v1 in [0, 1]
          p_w1 in [0, 2]
        rows:
          p_one: 1 p_y0 + 1 p_y1 == 1
          p_k0_ulo: 1 p_u0 >= 0
          p_k0_uhi: -1 p_y0 + 1 p_u0 <= 0
          p_k0_vlo: 1 p_v0 >= 0
          p_k0_vhi: -1 p_y0 + 1 p_v0 <= 0
          p_k0_m0: 1 p_w0 >= 0
          p_k0_m1: 1 p_y0 - 1 p_u0 - 1 p_v0 + 1 p_w0 >= 0
          p_k0_m2: -1 p_v0 + 1 p_w0 <= 0
          p_k0_m3: -1 p_u0 + 1 p_w0 <= 0
          p_k1_ulo: -1 p_y1 + 1 p_u1 >= 0
          p_k1_uhi: -2 p_y1 + 1 p_u1 <= 0
          p_k1_vlo: 1 p_v1 >= 0
          p_k1_vhi: -1 p_y1 + 1 p_v1 <= 0
          p_k1_m0: -1 p_v1 + 1 p_w1 >= 0
          p_k1_m1: 2 p_y1 - 1 p_u1 - 2 p_v1 + 1 p_w1 >= 0
          p_k1_m2: -2 p_v1 + 1 p_w1 <= 0
          p_k1_m3: 1 p_y1 - 1 p_u1 - 1 p_v1 + 1 p_w1 <= 0
          p_sumu: 1 u - 1 p_u0 - 1 p_u1 == 0
          p_sumv: 1 v - 1 p_v0 - 1 p_v1 == 0
          p_sumw: 1 w - 1 p_w0 - 1 p_w1 == 0
        sos1:
          exactly-one {p_y0, p_y1} from Bilinear(BilinearId(0))
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 0
        ",
    );
}

/// One piece over u ∈ [0, 1], v ∈ [−1, 1] split at zero: two cells [0, 1] × [−1, 0] and
/// [0, 1] × [0, 1]; w ∈ [−1, 1]. BigM form, so the v pieces appear as indicators too.
///
/// whole box (0, 1, −1, 1): w ≥ −u; w ≥ u + v − 1; w ≤ −u + v + 1; w ≤ u.
///
/// cell 0 (v ∈ [−1, 0]): u in piece: M = 0 both sides, no rows;
/// v ≤ 0: M = 1 → v + y0 ≤ 1; v ≥ −1: M = 0, no row;
/// cuts (a, b, c) = (−1, 0, 0) ≥: w + u ≥ 0, min −1, M 1 → w + u − y0 ≥ −1;
/// (0, 1, 0) ≥: w − v ≥ 0, min −2, M 2 → w − v − 2y0 ≥ −2;
/// (−1, 1, 1) ≤: w + u − v ≤ 1, max 3, M 2 → w + u − v + 2y0 ≤ 3;
/// (0, 0, 0) ≤: w ≤ 0, max 1, M 1 → w + y0 ≤ 1.
///
/// cell 1 (v ∈ [0, 1]): u: no rows; v ≤ 1: M = 0; v ≥ 0: M = 1 → v − y1 ≥ −1;
/// (0, 0, 0) ≥: w ≥ 0, M 1 → w − y1 ≥ −1; (1, 1, −1) ≥: min(w − u − v) = −3, M 2 →
/// w − u − v − 2y1 ≥ −3; (0, 1, 0) ≤: max(w − v) = 2, M 2 → w − v + 2y1 ≤ 2;
/// (1, 0, 0) ≤: max(w − u) = 1, M 1 → w − u + y1 ≤ 1.
#[test]
fn split_v_at_zero_big_m_form() {
    let mut m = Model::new("split");
    let u = m.add_var(VarSpec::continuous(0.0, 1.0).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(-1.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    m.add(Bilinear::new(w, u, v).split_v_at_zero(true).form(McCormickForm::BigM).named("p")).unwrap();
    assert_dump(
        &lowered(&m).form,
        "
        columns:
          u in [0, 1]
          v in [-1, 1]
          w in [-1, 1]
          p_y0 in [0, 1] integer
          p_y1 in [0, 1] integer
        rows:
          p_box0: 1 u + 1 w >= 0
          p_box1: -1 u - 1 v + 1 w >= -1
          p_box2: 1 u - 1 v + 1 w <= 1
          p_box3: -1 u + 1 w <= 0
          p_one: 1 p_y0 + 1 p_y1 == 1
          p_k0_v_ub: 1 v + 1 p_y0 <= 1
          p_k0_m0_lb: 1 u + 1 w - 1 p_y0 >= -1
          p_k0_m1_lb: -1 v + 1 w - 2 p_y0 >= -2
          p_k0_m2_ub: 1 u - 1 v + 1 w + 2 p_y0 <= 3
          p_k0_m3_ub: 1 w + 1 p_y0 <= 1
          p_k1_v_lb: 1 v - 1 p_y1 >= -1
          p_k1_m0_lb: 1 w - 1 p_y1 >= -1
          p_k1_m1_lb: -1 u - 1 v + 1 w - 2 p_y1 >= -3
          p_k1_m2_ub: -1 v + 1 w + 2 p_y1 <= 2
          p_k1_m3_ub: -1 u + 1 w + 1 p_y1 <= 1
        sos1:
          exactly-one {p_y0, p_y1} from Bilinear(BilinearId(0))
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 0
        ",
    );
}

/// The split model in hull form. Copies: cell 0 u0 ∈ [0, 1], v0 ∈ [−1, 0], products
/// {0, 0, −1, 0} → w0 ∈ [−1, 0]; cell 1 u1, v1, w1 ∈ [0, 1].
/// cell 0 rows: u0 ≥ 0·y0; u0 ≤ y0; v0 ≥ −y0 (v0 + y0 ≥ 0); v0 ≤ 0·y0; cuts (−1, 0, 0) ≥:
/// w0 + u0 ≥ 0; (0, 1, 0) ≥: w0 − v0 ≥ 0; (−1, 1, 1) ≤: w0 + u0 − v0 − y0 ≤ 0;
/// (0, 0, 0) ≤: w0 ≤ 0. cell 1 as in the unsplit [0, 1]² case.
#[test]
fn split_v_at_zero_hull_form() {
    let mut m = Model::new("splith");
    let u = m.add_var(VarSpec::continuous(0.0, 1.0).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(-1.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    m.add(Bilinear::new(w, u, v).split_v_at_zero(true).named("p")).unwrap();
    assert_dump(
        &lowered(&m).form,
        "
        columns:
          u in [0, 1]
          v in [-1, 1]
          w in [-1, 1]
          p_y0 in [0, 1] integer
          p_y1 in [0, 1] integer
          p_u0 in [0, 1]
          p_v0 in [-1, 0]
          p_w0 in [-1, 0]
          p_u1 in [0, 1]
          p_v1 in [0, 1]
          p_w1 in [0, 1]
        rows:
          p_one: 1 p_y0 + 1 p_y1 == 1
          p_k0_ulo: 1 p_u0 >= 0
          p_k0_uhi: -1 p_y0 + 1 p_u0 <= 0
          p_k0_vlo: 1 p_y0 + 1 p_v0 >= 0
          p_k0_vhi: 1 p_v0 <= 0
          p_k0_m0: 1 p_u0 + 1 p_w0 >= 0
          p_k0_m1: -1 p_v0 + 1 p_w0 >= 0
          p_k0_m2: -1 p_y0 + 1 p_u0 - 1 p_v0 + 1 p_w0 <= 0
          p_k0_m3: 1 p_w0 <= 0
          p_k1_ulo: 1 p_u1 >= 0
          p_k1_uhi: -1 p_y1 + 1 p_u1 <= 0
          p_k1_vlo: 1 p_v1 >= 0
          p_k1_vhi: -1 p_y1 + 1 p_v1 <= 0
          p_k1_m0: 1 p_w1 >= 0
          p_k1_m1: 1 p_y1 - 1 p_u1 - 1 p_v1 + 1 p_w1 >= 0
          p_k1_m2: -1 p_v1 + 1 p_w1 <= 0
          p_k1_m3: -1 p_u1 + 1 p_w1 <= 0
          p_sumu: 1 u - 1 p_u0 - 1 p_u1 == 0
          p_sumv: 1 v - 1 p_v0 - 1 p_v1 == 0
          p_sumw: 1 w - 1 p_w0 - 1 p_w1 == 0
        sos1:
          exactly-one {p_y0, p_y1} from Bilinear(BilinearId(0))
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 0
        ",
    );
}

/// Groups: each gives its row (members sorted by column) and an SOS1 set. Propagation over
/// Σz = 1 with z ∈ [0, 1] derives z ≤ 1 and z ≥ −1, nothing new.
#[test]
fn groups_give_a_row_and_an_sos1_set() {
    let mut m = Model::new("grp");
    let z1 = m.add_var(VarSpec::binary().named("z1")).unwrap();
    let z2 = m.add_var(VarSpec::binary().named("z2")).unwrap();
    let z3 = m.add_var(VarSpec::binary().named("z3")).unwrap();
    m.add(Group::exactly_one([z1, z2, z3]).named("pick")).unwrap();
    m.add(Group::at_most_one([z3, z1]).named("amo")).unwrap();
    m.minimize(z1 + 2.0 * z2).unwrap();
    let l = lowered(&m);
    assert_dump(
        &l.form,
        "
        columns:
          z1 in [0, 1] integer
          z2 in [0, 1] integer
          z3 in [0, 1] integer
        rows:
          pick: 1 z1 + 1 z2 + 1 z3 == 1
          amo: 1 z1 + 1 z3 <= 1
        sos1:
          exactly-one {z1, z2, z3} from Group(GroupId(0))
          at-most-one {z1, z3} from Group(GroupId(1))
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 1 z1 + 2 z2
        ",
    );
    assert_eq!(l.propagation.tightenings, 0);
}
