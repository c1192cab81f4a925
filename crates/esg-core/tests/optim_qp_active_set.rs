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
//! active set (else the test would check Clarabel against itself).

use esg_core::nalgebra::{DMatrix, DVector};
use esg_core::optim::{BoundKind, QpSettings, QpSubproblem, SparseMatrix};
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

#[test]
fn answers_on_the_predicted_active_set_are_the_qp_solutions() {
    let mut rng = ChaCha8Rng::seed_from_u64(20_261_224);
    let tol = 1e-9;
    let guessing_settings = QpSettings { tolerance: tol, active_set_tries: 6, ..QpSettings::default() };
    let reference_settings = QpSettings { tolerance: tol, ..QpSettings::default() };
    let sizes = [1e-4, 1e-2, 0.3];
    let mut answered = [0usize; 3];
    let cases = 64;
    for case_index in 0..cases {
        let case = random_case(&mut rng);
        let (h, _, j, _) = sparse(&case.qp);
        let mut guessing = QpSubproblem::new(&h, &j, &case.row_kinds, &case.var_kinds, false, guessing_settings).unwrap();
        let mut reference = QpSubproblem::new(&h, &j, &case.row_kinds, &case.var_kinds, false, reference_settings).unwrap();
        solve(&mut guessing, &case.qp);
        solve(&mut reference, &case.qp);
        assert_eq!(guessing.work().active_set_solves, 0, "case {case_index}: no prediction before the first answer");
        for (k, &size) in sizes.iter().enumerate() {
            let qp = perturbed(&case, size, &mut rng);
            let before = guessing.work().active_set_solves;
            let (p, lambda, z) = solve(&mut guessing, &qp);
            answered[k] += (guessing.work().active_set_solves - before) as usize;
            let (p_ref, _, _) = solve(&mut reference, &qp);
            let violation = kkt_violation(&qp, &p, &lambda, &z);
            assert!(violation <= 1e-7, "case {case_index}, size {size}: the optimality conditions are violated by {violation:e}");
            let (f, f_ref) = (objective(&qp, &p), objective(&qp, &p_ref));
            let df = 1e-9 * (1.0 + f_ref.abs());
            assert!((f - f_ref).abs() <= df, "case {case_index}, size {size}: objective {f} against Clarabel's {f_ref}");
            let distance = p.iter().zip(&p_ref).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
            assert!(distance <= (2.0 * df / 0.5).sqrt() + 1e-9, "case {case_index}, size {size}: ‖p − p_ref‖ = {distance:e}");
        }
    }
    // The smallest perturbation rarely changes the active set: its QPs must mostly take the path.
    assert!(
        2 * answered[0] > cases,
        "only {} of {cases} QPs at size 10⁻⁴ answered on the predicted active set ({answered:?})",
        answered[0]
    );
    eprintln!("answered on the predicted active set, per perturbation size {sizes:?}: {answered:?} of {cases}");
}
