//! The QP subproblem answered on a predicted active set ([`QpSettings::active_set_tries`]) is the
//! QP's solution, and the path is taken.
//!
//! Each case is a random strictly convex QP (H = LLᵀ + ½I, equalities, one- and two-sided
//! inequality rows, bounds, all consistent around a random point) solved as an SQP would: once,
//! then again after three perturbations of its gradient and bounds (sizes 10⁻⁴, 10⁻² and 0.3 of the
//! data), each by two [`QpSubproblem`]s fed the same data — one with active-set tries, one with
//! Clarabel alone (the reference). Every answer of the first must
//!
//! - satisfy the QP's optimality conditions, checked here on the dense data: stationarity
//!   ‖Hp + g + Jᵀλ + z‖∞, feasibility of J p and p, multipliers of the right sign and zero off
//!   their bounds (complementarity), all to 10⁻⁷;
//! - agree with Clarabel's answer as strong convexity implies: objectives to 10⁻⁹ (relative) and
//!   ‖p − p_ref‖ ≤ √(2Δf / λ_min(H)) with λ_min(H) ≥ ½.
//!
//! And over all cases, most of the smallest perturbations' QPs must be answered on the predicted
//! active set (else the test would check Clarabel against itself). Both methods
//! ([`ActiveSetMethod::Repair`], [`ActiveSetMethod::Dual`]) are checked so; the dual one also on
//! QPs with dependent rows, past the size of its Schur complement, on an infeasible QP and from a
//! warm start's multipliers.

use esg_core::nalgebra::{DMatrix, DVector};
use esg_core::optim::{ActiveSetMethod, BoundKind, QpSettings, QpSubproblem, SparseMatrix};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Uniform on [lo, hi).
fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
}

/// A random QP in p: ½pᵀHp + gᵀp, row_lower ≤ J p ≤ row_upper, var_lower ≤ p ≤ var_upper.
#[derive(Clone, Debug)]
struct Qp {
    h: DMatrix<f64>,
    g: DVector<f64>,
    j: DMatrix<f64>,
    row_lower: Vec<f64>,
    row_upper: Vec<f64>,
    var_lower: Vec<f64>,
    var_upper: Vec<f64>,
}

/// Row and variable bounds around the point `x` (so that the QP is feasible), with the kinds fixed by
/// `kinds` (equality, lower, upper, both) and widths `widths`.
fn bounds_around(j: &DMatrix<f64>, x: &DVector<f64>, kinds: &[BoundKind], widths: &[(f64, f64)]) -> (Vec<f64>, Vec<f64>) {
    let jx = j * x;
    let value = |i: usize| if i < jx.len() { jx[i] } else { x[i - jx.len()] };
    let mut lower = vec![f64::NEG_INFINITY; kinds.len()];
    let mut upper = vec![f64::INFINITY; kinds.len()];
    for (i, (kind, &(below, above))) in kinds.iter().zip(widths).enumerate() {
        match kind {
            BoundKind::Equality => (lower[i], upper[i]) = (value(i), value(i)),
            BoundKind::Lower => lower[i] = value(i) - below,
            BoundKind::Upper => upper[i] = value(i) + above,
            BoundKind::Both => (lower[i], upper[i]) = (value(i) - below, value(i) + above),
            BoundKind::Free => {}
        }
    }
    (lower, upper)
}

struct Case {
    qp: Qp,
    row_kinds: Vec<BoundKind>,
    var_kinds: Vec<BoundKind>,
    /// The point the bounds are built around, and the kinds and widths of all bounds (rows, then variables).
    point: DVector<f64>,
    kinds: Vec<BoundKind>,
    widths: Vec<(f64, f64)>,
}

fn random_case(rng: &mut ChaCha8Rng) -> Case {
    let n = 3 + (rng.next_u64() % 8) as usize;
    let meq = (rng.next_u64() % 3) as usize;
    let m = meq + 1 + (rng.next_u64() % 6) as usize;
    let l = DMatrix::from_fn(n, n, |_, _| uniform(rng, -1.0, 1.0));
    let h = &l * l.transpose() + DMatrix::identity(n, n) * 0.5;
    let g = DVector::from_fn(n, |_, _| uniform(rng, -2.0, 2.0));
    let j = DMatrix::from_fn(m, n, |_, _| if uniform(rng, 0.0, 1.0) < 0.6 { uniform(rng, -1.0, 1.0) } else { 0.0 });
    let point = DVector::from_fn(n, |_, _| uniform(rng, -0.5, 0.5));
    let mut kinds = Vec::new();
    for i in 0..m + n {
        let draw = uniform(rng, 0.0, 1.0);
        kinds.push(if i < meq {
            BoundKind::Equality
        } else if draw < 0.25 {
            BoundKind::Lower
        } else if draw < 0.5 {
            BoundKind::Upper
        } else if draw < 0.85 || i < m {
            BoundKind::Both
        } else {
            BoundKind::Free
        });
    }
    let widths: Vec<(f64, f64)> = (0..m + n).map(|_| (uniform(rng, 0.05, 0.5), uniform(rng, 0.05, 0.5))).collect();
    let (rl, ru) = bounds_around(&j, &point, &kinds, &widths);
    let qp =
        Qp { h, g, j, row_lower: rl[..m].to_vec(), row_upper: ru[..m].to_vec(), var_lower: rl[m..].to_vec(), var_upper: ru[m..].to_vec() };
    Case { row_kinds: kinds[..m].to_vec(), var_kinds: kinds[m..].to_vec(), qp, point, kinds, widths }
}

/// The case's QP with its gradient and bound centre moved by `size` times random unit amounts.
fn perturbed(case: &Case, size: f64, rng: &mut ChaCha8Rng) -> Qp {
    let (m, n) = case.qp.j.shape();
    let g = &case.qp.g + DVector::from_fn(n, |_, _| size * uniform(rng, -1.0, 1.0));
    let point = &case.point + DVector::from_fn(n, |_, _| size * uniform(rng, -1.0, 1.0));
    let (rl, ru) = bounds_around(&case.qp.j, &point, &case.kinds, &case.widths);
    Qp {
        g,
        row_lower: rl[..m].to_vec(),
        row_upper: ru[..m].to_vec(),
        var_lower: rl[m..].to_vec(),
        var_upper: ru[m..].to_vec(),
        ..case.qp.clone()
    }
}

/// H's upper triangle and J as sparse matrices (J's zeros left out, so the patterns are sparse).
fn sparse(qp: &Qp) -> (SparseMatrix, Vec<f64>, SparseMatrix, Vec<f64>) {
    let (m, n) = qp.j.shape();
    let h_entries: Vec<(usize, usize)> = (0..n).flat_map(|c| (0..=c).map(move |r| (r, c))).collect();
    let h_values = h_entries.iter().map(|&(r, c)| qp.h[(r, c)]).collect();
    let j_entries: Vec<(usize, usize)> = (0..m).flat_map(|r| (0..n).map(move |c| (r, c))).filter(|&(r, c)| qp.j[(r, c)] != 0.0).collect();
    let j_values = j_entries.iter().map(|&(r, c)| qp.j[(r, c)]).collect();
    let h = SparseMatrix::symmetric_upper_from_entries("H", n, &h_entries).unwrap();
    let j = SparseMatrix::from_entries("J", m, n, &j_entries).unwrap();
    (h, h_values, j, j_values)
}

/// Solves `qp` with `solver`; the step and multipliers (λ, z).
fn solve(solver: &mut QpSubproblem, qp: &Qp) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut h, h_values, mut j, j_values) = sparse(qp);
    h.set_values(&h_values).unwrap();
    j.set_values(&j_values).unwrap();
    let status = solver.solve(&h, qp.g.as_slice(), &j, &qp.row_lower, &qp.row_upper, &qp.var_lower, &qp.var_upper, 0.0).unwrap();
    assert!(status.is_usable(), "{status:?}");
    (solver.step().to_vec(), solver.row_multipliers().to_vec(), solver.bound_multipliers().to_vec())
}

fn objective(qp: &Qp, p: &[f64]) -> f64 {
    let p = DVector::from_column_slice(p);
    0.5 * p.dot(&(&qp.h * &p)) + qp.g.dot(&p)
}

/// The largest violation of the QP's optimality conditions by (p, λ, z) (module documentation).
fn kkt_violation(qp: &Qp, p: &[f64], lambda: &[f64], z: &[f64]) -> f64 {
    let pv = DVector::from_column_slice(p);
    let jp = &qp.j * &pv;
    let stationarity = (&qp.h * &pv + &qp.g + qp.j.transpose() * DVector::from_column_slice(lambda) + DVector::from_column_slice(z)).amax();
    let mut worst = stationarity;
    let sides = jp.iter().zip(lambda).zip(qp.row_lower.iter().zip(&qp.row_upper));
    let var_sides = pv.iter().zip(z).zip(qp.var_lower.iter().zip(&qp.var_upper));
    for ((&value, &multiplier), (&lower, &upper)) in sides.chain(var_sides) {
        worst = worst.max(lower - value).max(value - upper);
        // λ > 0 needs the upper bound active, λ < 0 the lower one.
        if multiplier > 0.0 {
            worst = worst.max(if upper.is_finite() { multiplier * (upper - value).abs() } else { multiplier });
        } else if multiplier < 0.0 {
            worst = worst.max(if lower.is_finite() { -multiplier * (value - lower).abs() } else { -multiplier });
        }
    }
    worst
}

/// Checks one answer of `method`'s subproblem against the reference's on `qp` (module
/// documentation); whether it was answered on the predicted active set.
fn check_answer(guessing: &mut QpSubproblem, reference: &mut QpSubproblem, qp: &Qp, what: &str) -> bool {
    let before = guessing.work().active_set_solves;
    let (p, lambda, z) = solve(guessing, qp);
    let answered = guessing.work().active_set_solves > before;
    let (p_ref, _, _) = solve(reference, qp);
    let violation = kkt_violation(qp, &p, &lambda, &z);
    assert!(violation <= 1e-7, "{what}: the optimality conditions are violated by {violation:e}");
    let (f, f_ref) = (objective(qp, &p), objective(qp, &p_ref));
    let df = 1e-9 * (1.0 + f_ref.abs());
    assert!((f - f_ref).abs() <= df, "{what}: objective {f} against Clarabel's {f_ref}");
    let distance = p.iter().zip(&p_ref).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    assert!(distance <= (2.0 * df / 0.5).sqrt() + 1e-9, "{what}: ‖p − p_ref‖ = {distance:e}");
    answered
}

/// The random cases of the module documentation, `dependent` extra rows each (sums of two other
/// rows, with bounds that hold at the case's point) when asked; QPs answered per perturbation size.
fn answers_are_the_qp_solutions(method: ActiveSetMethod, dependent: usize, seed: u64) -> [usize; 3] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tol = 1e-9;
    let guessing_settings = QpSettings { tolerance: tol, active_set_tries: 6, active_set_method: method, ..QpSettings::default() };
    let reference_settings = QpSettings { tolerance: tol, active_set_tries: 0, ..QpSettings::default() };
    let sizes = [1e-4, 1e-2, 0.3];
    let mut answered = [0usize; 3];
    for case_index in 0..CASES {
        let case = with_dependent_rows(random_case(&mut rng), dependent, &mut rng);
        let (h, _, j, _) = sparse(&case.qp);
        let mut guessing = QpSubproblem::new(&h, &j, &case.row_kinds, &case.var_kinds, false, guessing_settings).unwrap();
        let mut reference = QpSubproblem::new(&h, &j, &case.row_kinds, &case.var_kinds, false, reference_settings).unwrap();
        solve(&mut guessing, &case.qp);
        solve(&mut reference, &case.qp);
        assert_eq!(guessing.work().active_set_solves, 0, "case {case_index}: no prediction before the first answer");
        for (k, &size) in sizes.iter().enumerate() {
            let qp = perturbed(&case, size, &mut rng);
            let what = format!("{method:?}, case {case_index}, size {size}");
            answered[k] += usize::from(check_answer(&mut guessing, &mut reference, &qp, &what));
        }
    }
    eprintln!("{method:?}, {dependent} dependent rows: answered on the predicted active set, per perturbation size {sizes:?}: {answered:?} of {CASES}");
    answered
}

const CASES: usize = 64;

/// The case with `count` more rows, each the sum of two of its rows, bounded on both sides around
/// the case's point (so the QP stays feasible; such rows are active together with the rows they
/// sum, a dependent working set).
fn with_dependent_rows(mut case: Case, count: usize, rng: &mut ChaCha8Rng) -> Case {
    let (m, n) = case.qp.j.shape();
    if count == 0 || m < 2 {
        return case;
    }
    let mut j = case.qp.j.clone().resize_vertically(m + count, 0.0);
    let mut new_kinds = Vec::new();
    let mut new_widths = Vec::new();
    for k in 0..count {
        let (a, b) = ((rng.next_u64() as usize) % m, (rng.next_u64() as usize) % m);
        let row = case.qp.j.row(a) + case.qp.j.row(b);
        j.set_row(m + k, &row);
        new_kinds.push(BoundKind::Both);
        // Narrow: often active at the solution, together with the rows it sums.
        new_widths.push((uniform(rng, 0.01, 0.1), uniform(rng, 0.01, 0.1)));
    }
    let kinds: Vec<BoundKind> = case.kinds[..m].iter().copied().chain(new_kinds).chain(case.kinds[m..].iter().copied()).collect();
    let widths: Vec<(f64, f64)> = case.widths[..m].iter().copied().chain(new_widths).chain(case.widths[m..].iter().copied()).collect();
    let (rl, ru) = bounds_around(&j, &case.point, &kinds, &widths);
    let mm = m + count;
    case.qp = Qp {
        j,
        row_lower: rl[..mm].to_vec(),
        row_upper: ru[..mm].to_vec(),
        var_lower: rl[mm..].to_vec(),
        var_upper: ru[mm..].to_vec(),
        ..case.qp
    };
    case.row_kinds = kinds[..mm].to_vec();
    case.var_kinds = kinds[mm..].to_vec();
    debug_assert_eq!(case.var_kinds.len(), n);
    case.kinds = kinds;
    case.widths = widths;
    case
}

#[test]
fn answers_on_the_predicted_active_set_are_the_qp_solutions() {
    for method in [ActiveSetMethod::Repair, ActiveSetMethod::Dual] {
        let answered = answers_are_the_qp_solutions(method, 0, 20_261_224);
        // The smallest perturbation rarely changes the active set: its QPs must mostly take the path.
        assert!(2 * answered[0] > CASES, "{method:?}: only {} of {CASES} QPs at size 10⁻⁴ answered ({answered:?})", answered[0]);
    }
}

/// Rows that are sums of other rows make the predicted working set dependent; the dual method
/// keeps W independent (a dependent row gets a pure dual step) and must still answer most QPs,
/// with the answers of the module documentation.
#[test]
fn the_dual_method_answers_with_dependent_rows() {
    let dual = answers_are_the_qp_solutions(ActiveSetMethod::Dual, 3, 20_261_225);
    assert!(2 * dual[0] > CASES, "only {} of {CASES} QPs at size 10⁻⁴ answered ({dual:?})", dual[0]);
    // Checked for correctness too, not counted: the repair method's tries on the same QPs.
    answers_are_the_qp_solutions(ActiveSetMethod::Repair, 3, 20_261_225);
}

/// H = I, g and box bounds on 80 variables: after the first solve the gradient's sign flips, so
/// that about 80 bounds change sides — more changes than one Schur complement holds (32), which
/// refactors K₀ on the way. The answer must be the reference's, and the dual method must give it.
#[test]
fn the_dual_method_refactors_past_the_schur_complements_size() {
    let n = 80;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let g = DVector::from_fn(n, |_, _| uniform(&mut rng, 1.0, 2.0) * if uniform(&mut rng, 0.0, 1.0) < 0.5 { 1.0 } else { -1.0 });
    let j = DMatrix::from_fn(1, n, |_, c| if c < 2 { 1.0 } else { 0.0 });
    let qp = Qp {
        h: DMatrix::identity(n, n),
        g: g.clone(),
        j,
        row_lower: vec![-1.5],
        row_upper: vec![1.5],
        var_lower: vec![-0.5; n],
        var_upper: vec![0.5; n],
    };
    let (h, _, js, _) = sparse(&qp);
    let kinds = (vec![BoundKind::Both], vec![BoundKind::Both; n]);
    let settings = QpSettings { tolerance: 1e-9, active_set_tries: 6, ..QpSettings::default() };
    let mut guessing = QpSubproblem::new(&h, &js, &kinds.0, &kinds.1, false, settings).unwrap();
    let reference_settings = QpSettings { tolerance: 1e-9, active_set_tries: 0, ..QpSettings::default() };
    let mut reference = QpSubproblem::new(&h, &js, &kinds.0, &kinds.1, false, reference_settings).unwrap();
    solve(&mut guessing, &qp);
    let flipped = Qp { g: -g, ..qp };
    let before = guessing.work();
    assert!(check_answer(&mut guessing, &mut reference, &flipped, "flipped gradient"), "{:?}", guessing.work());
    // One factorization at the start, at least one more on the way.
    let work = guessing.work() - before;
    assert!(work.factorizations >= 2, "{work:?}");
}

/// An infeasible QP after a feasible one: the dual method, started from the feasible QP's
/// active set, must leave it to Clarabel, whose status says so.
#[test]
fn an_infeasible_qp_is_left_to_clarabel() {
    let n = 3;
    let j = DMatrix::from_row_slice(2, n, &[1.0, 1.0, 0.0, 1.0, -1.0, 0.0]);
    let qp = Qp {
        h: DMatrix::identity(n, n),
        g: DVector::from_column_slice(&[-2.0, -1.0, 0.5]),
        j,
        row_lower: vec![f64::NEG_INFINITY, -1.0],
        row_upper: vec![1.0, 1.0],
        var_lower: vec![-1.0; n],
        var_upper: vec![1.0; n],
    };
    let (h, _, js, _) = sparse(&qp);
    let (row_kinds, var_kinds) = (vec![BoundKind::Upper, BoundKind::Both], vec![BoundKind::Both; n]);
    let settings = QpSettings { tolerance: 1e-9, active_set_tries: 6, ..QpSettings::default() };
    let mut guessing = QpSubproblem::new(&h, &js, &row_kinds, &var_kinds, false, settings).unwrap();
    solve(&mut guessing, &qp);
    // x₀ + x₁ ≤ −3 with x ≥ −1: inconsistent.
    let infeasible = Qp { row_upper: vec![-3.0, 1.0], ..qp };
    let (mut hs, h_values, mut jm, j_values) = sparse(&infeasible);
    hs.set_values(&h_values).unwrap();
    jm.set_values(&j_values).unwrap();
    let before = guessing.work().active_set_solves;
    let status = guessing
        .solve(
            &hs,
            infeasible.g.as_slice(),
            &jm,
            &infeasible.row_lower,
            &infeasible.row_upper,
            &infeasible.var_lower,
            &infeasible.var_upper,
            0.0,
        )
        .unwrap();
    assert!(status.is_primal_infeasible(), "{status:?}");
    assert_eq!(guessing.work().active_set_solves, before);
}

/// `QpSubproblem::predict_from_multipliers`: a new subproblem told the reference's multipliers
/// answers its first QP on that active set (the dual method), where without them it asks Clarabel.
#[test]
fn multipliers_predict_the_first_qp() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut answered = 0;
    for case_index in 0..32 {
        let case = random_case(&mut rng);
        let (h, _, j, _) = sparse(&case.qp);
        let settings = QpSettings { tolerance: 1e-9, active_set_tries: 6, ..QpSettings::default() };
        let reference_settings = QpSettings { tolerance: 1e-9, active_set_tries: 0, ..QpSettings::default() };
        let mut reference = QpSubproblem::new(&h, &j, &case.row_kinds, &case.var_kinds, false, reference_settings).unwrap();
        let mut guessing = QpSubproblem::new(&h, &j, &case.row_kinds, &case.var_kinds, false, settings).unwrap();
        let (_, lambda, z) = solve(&mut reference, &case.qp);
        guessing.predict_from_multipliers(&lambda, &z);
        let qp = perturbed(&case, 1e-4, &mut rng);
        let mut reference = QpSubproblem::new(&h, &j, &case.row_kinds, &case.var_kinds, false, reference_settings).unwrap();
        answered += usize::from(check_answer(&mut guessing, &mut reference, &qp, &format!("case {case_index}")));
    }
    assert!(answered > 16, "{answered} of 32 first QPs answered on the multipliers' active set");
}
