//! Shared helpers of the esg-core integration tests: the shipped robots, a deterministic random number
//! generator, random robots written as URDF text, finite differences, and small linear-algebra checks
//! that the tests compute on their own (independently of the code under test).
#![allow(dead_code)]

pub mod exact_rational;

use esg_core::{ChainOptions, Robot};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------------
// Shipped robots
// ---------------------------------------------------------------------------------------------------

/// Path of a file in the workspace `data/` folder.
pub fn data_path(name: &str) -> String {
    format!("{}/../../data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// One revolute joint about z carrying a 2 kg point mass 0.5 m out (link inertia 0.5 kg m²), velocity
/// limit 2 rad/s, TCP at the point mass (0.5 m out): the optimal-control tests' exact case.
pub const ONE_JOINT_URDF: &str = r#"<?xml version="1.0"?>
<robot name="one_joint">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="100" velocity="2.0"/>
  </joint>
  <link name="arm">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="tcp_joint" type="fixed"><parent link="arm"/><child link="tcp"/><origin xyz="0.5 0 0" rpy="0 0 0"/></joint>
  <link name="tcp"/>
</robot>"#;

/// The paper's 3R planar robot (data/planar3r.urdf).
pub fn planar3r() -> Robot {
    Robot::from_urdf_file(data_path("planar3r.urdf"), &ChainOptions::default()).expect("planar3r.urdf loads")
}

/// The 7-DOF spatial arm (data/arm7.urdf).
pub fn arm7() -> Robot {
    Robot::from_urdf_file(data_path("arm7.urdf"), &ChainOptions::default()).expect("arm7.urdf loads")
}

/// Degrees to radians, element-wise.
pub fn deg(q: &[f64]) -> Vec<f64> {
    q.iter().map(|d| d.to_radians()).collect()
}

/// The three configurations of the paper, in radians.
pub fn paper_configurations() -> Vec<Vec<f64>> {
    vec![deg(&[110.0, -70.0, -70.0]), deg(&[140.0, -100.0, -100.0]), deg(&[70.0, 30.0, 30.0])]
}

// ---------------------------------------------------------------------------------------------------
// Deterministic random numbers (SplitMix64)
// ---------------------------------------------------------------------------------------------------

/// A small deterministic generator so that "random" configurations are reproducible.
pub struct SeededRng(u64);

impl SeededRng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    pub fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }

    /// A uniformly distributed unit vector in R^dim (normalized Gaussian-ish vector; rejection of tiny
    /// norms).
    pub fn unit(&mut self, dim: usize) -> Vec<f64> {
        loop {
            let v = self.vec(dim, -1.0, 1.0);
            let n = norm(&v);
            if n > 0.2 && n <= 1.0 {
                return v.iter().map(|x| x / n).collect();
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Small numerical helpers
// ---------------------------------------------------------------------------------------------------

pub fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

pub fn neg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| -x).collect()
}

/// |a − b| ≤ abs + rel·max(|a|, |b|).
pub fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= abs + rel * a.abs().max(b.abs())
}

#[track_caller]
pub fn assert_close(a: f64, b: f64, rel: f64, abs: f64, what: &str) {
    assert!(close(a, b, rel, abs), "{what}: {a} vs {b} (diff {:.3e}, rel {rel:e}, abs {abs:e})", (a - b).abs());
}

#[track_caller]
pub fn assert_matrix_close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes differ");
    let diff = (a - b).abs().max();
    assert!(diff <= tol, "{what}: max abs difference {diff:.3e} > {tol:e}\nleft = {a}\nright = {b}");
}

/// vee of the skew-symmetric part: for A ≈ I + [w]× returns w.
pub fn vee_skew(a: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(a[(2, 1)] - a[(1, 2)], a[(0, 2)] - a[(2, 0)], a[(1, 0)] - a[(0, 1)]) * 0.5
}

/// Rotations about the coordinate axes, written out by hand.
pub fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
pub fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}
/// URDF rpy convention: R = Rz(yaw) Ry(pitch) Rx(roll).
pub fn rot_rpy(rpy: [f64; 3]) -> Matrix3<f64> {
    rot_z(rpy[2]) * rot_y(rpy[1]) * rot_x(rpy[0])
}

/// Whether a symmetric matrix is positive definite, by a hand-written Cholesky (all pivots > 0).
pub fn is_positive_definite(m: &DMatrix<f64>) -> bool {
    let n = m.nrows();
    let mut l = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let pivot = m[(j, j)] - (0..j).map(|k| l[(j, k)].powi(2)).sum::<f64>();
        if pivot.is_nan() || pivot <= 0.0 {
            return false;
        }
        l[(j, j)] = pivot.sqrt();
        for i in j + 1..n {
            l[(i, j)] = (m[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum::<f64>()) / l[(j, j)];
        }
    }
    true
}

/// Central finite difference of a vector-valued function along `dir`: (f(x + h d) − f(x − h d)) / 2h.
pub fn central_difference(f: impl Fn(&[f64]) -> DVector<f64>, x: &[f64], dir: &[f64], h: f64) -> DVector<f64> {
    let plus: Vec<f64> = x.iter().zip(dir).map(|(a, d)| a + h * d).collect();
    let minus: Vec<f64> = x.iter().zip(dir).map(|(a, d)| a - h * d).collect();
    (f(&plus) - f(&minus)) / (2.0 * h)
}

pub fn unit_vector(n: usize, i: usize) -> Vec<f64> {
    let mut e = vec![0.0; n];
    e[i] = 1.0;
    e
}

/// ∂M/∂q_k by central differences of `robot.mass_matrix`.
pub fn mass_matrix_derivatives(robot: &Robot, q: &[f64], h: f64) -> Vec<DMatrix<f64>> {
    let n = robot.dof();
    (0..n)
        .map(|k| {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[k] += h;
            qm[k] -= h;
            (robot.mass_matrix(&qp).unwrap() - robot.mass_matrix(&qm).unwrap()) / (2.0 * h)
        })
        .collect()
}

/// Coriolis/centrifugal torques from the Christoffel symbols of the first kind, with ∂M/∂q from finite
/// differences: c_i = Σ_jk (∂M_ij/∂q_k − ½ ∂M_jk/∂q_i) q̇_j q̇_k.
pub fn christoffel_coriolis(robot: &Robot, q: &[f64], qd: &[f64]) -> DVector<f64> {
    let n = robot.dof();
    let dm = mass_matrix_derivatives(robot, q, 1e-5);
    DVector::from_fn(n, |i, _| {
        let mut c = 0.0;
        for j in 0..n {
            for k in 0..n {
                c += (dm[k][(i, j)] - 0.5 * dm[i][(j, k)]) * qd[j] * qd[k];
            }
        }
        c
    })
}

/// Principal square root of a symmetric positive definite matrix by the Denman–Beavers iteration
/// Y ← ½(Y + Z⁻¹), Z ← ½(Z + Y⁻¹), Y₀ = A, Z₀ = I (a different algorithm from the eigendecomposition
/// the crate uses).
pub fn sqrtm_spd(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut y = a.clone();
    let mut z = DMatrix::identity(n, n);
    for _ in 0..100 {
        let yi = y.clone().try_inverse().expect("invertible iterate");
        let zi = z.clone().try_inverse().expect("invertible iterate");
        let y_next = (&y + zi) * 0.5;
        z = (&z + yi) * 0.5;
        let done = (&y_next - &y).amax() <= 1e-15 * y_next.amax();
        y = y_next;
        if done {
            break;
        }
    }
    y
}

// ---------------------------------------------------------------------------------------------------
// Robots written as URDF text
// ---------------------------------------------------------------------------------------------------

/// The `<inertial>` of a link.
#[derive(Clone, Debug)]
pub struct InertialSpec {
    pub mass: f64,
    pub com: [f64; 3],
    pub rpy: [f64; 3],
    /// ixx, ixy, ixz, iyy, iyz, izz about the centre of mass, in the inertial frame.
    pub inertia: [f64; 6],
}

/// One joint of a serial chain and the link it carries.
#[derive(Clone, Debug)]
pub struct JointSpec {
    /// "revolute", "continuous" or "prismatic".
    pub kind: &'static str,
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
    pub axis: [f64; 3],
    /// `<limit velocity>`; `None` writes no `<limit>` element.
    pub velocity: Option<f64>,
    /// The child link's inertial; `None` writes a link without `<inertial>`.
    pub inertial: Option<InertialSpec>,
}

/// A serial chain base → link1 → … → link_n → tcp (fixed joint at `tcp_xyz`).
#[derive(Clone, Debug)]
pub struct ChainSpec {
    pub joints: Vec<JointSpec>,
    pub tcp_xyz: [f64; 3],
}

fn v3(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

pub fn inertial_xml(i: &InertialSpec) -> String {
    let t = i.inertia;
    format!(
        "<inertial><origin xyz=\"{}\" rpy=\"{}\"/><mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/></inertial>",
        v3(i.com),
        v3(i.rpy),
        i.mass,
        t[0],
        t[1],
        t[2],
        t[3],
        t[4],
        t[5]
    )
}

impl ChainSpec {
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    pub fn to_urdf(&self) -> String {
        let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"random_chain\">\n  <link name=\"base\"/>\n");
        for (i, j) in self.joints.iter().enumerate() {
            let parent = if i == 0 { "base".to_string() } else { format!("link{i}") };
            let limit = match (j.velocity, j.kind) {
                (None, _) => String::new(),
                (Some(v), "continuous") => format!("<limit effort=\"10\" velocity=\"{v}\"/>"),
                (Some(v), _) => format!("<limit lower=\"-10\" upper=\"10\" effort=\"10\" velocity=\"{v}\"/>"),
            };
            s += &format!(
                "  <joint name=\"joint{}\" type=\"{}\"><parent link=\"{parent}\"/><child link=\"link{}\"/><origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{}\"/>{limit}</joint>\n",
                i + 1,
                j.kind,
                i + 1,
                v3(j.xyz),
                v3(j.rpy),
                v3(j.axis)
            );
            let inertial = j.inertial.as_ref().map(inertial_xml).unwrap_or_default();
            s += &format!("  <link name=\"link{}\">{inertial}</link>\n", i + 1);
        }
        s += &format!(
            "  <joint name=\"tcp_joint\" type=\"fixed\"><parent link=\"link{}\"/><child link=\"tcp\"/><origin xyz=\"{}\" rpy=\"0 0 0\"/></joint>\n  <link name=\"tcp\"/>\n</robot>\n",
            self.joints.len(),
            v3(self.tcp_xyz)
        );
        s
    }

    pub fn robot(&self) -> Robot {
        Robot::from_urdf_str(&self.to_urdf(), &ChainOptions::default()).expect("generated URDF loads")
    }
}

/// A deterministic pseudo-random spatial chain of `n` revolute joints (no special structure: axes,
/// origins, orientations, masses and inertias all drawn from `rng`), velocity limits in [0.5, 3].
pub fn seeded_chain(rng: &mut SeededRng, n: usize) -> ChainSpec {
    let joints = (0..n)
        .map(|_| {
            let p = [rng.uniform(1e-3, 5e-2), rng.uniform(1e-3, 5e-2), rng.uniform(1e-3, 5e-2)];
            let r = rot_rpy([rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)]);
            let t = r * Matrix3::from_diagonal(&Vector3::from(p)) * r.transpose();
            JointSpec {
                kind: "revolute",
                xyz: [rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(0.1, 0.6)],
                rpy: [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)],
                axis: rng.unit(3).try_into().unwrap(),
                velocity: Some(rng.uniform(0.5, 3.0)),
                inertial: Some(InertialSpec {
                    mass: rng.uniform(0.5, 3.0),
                    com: [rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)],
                    rpy: [0.0; 3],
                    inertia: [t[(0, 0)], t[(0, 1)], t[(0, 2)], t[(1, 1)], t[(1, 2)], t[(2, 2)]],
                }),
            }
        })
        .collect();
    ChainSpec { joints, tcp_xyz: [rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(0.1, 0.4)] }
}

/// A random robot for property tests: its chain, spring energies and a configuration.
#[derive(Clone, Debug)]
pub struct RandomRobot {
    pub chain: ChainSpec,
    pub energies: Vec<f64>,
    pub q: Vec<f64>,
    pub planar: bool,
}

/// A positive definite inertia tensor R diag(p) Rᵀ with principal moments in [1e-3, 5e-2] kg m²,
/// as (ixx, ixy, ixz, iyy, iyz, izz).
pub fn arb_inertia() -> impl Strategy<Value = [f64; 6]> {
    (prop::array::uniform3(1e-3..5e-2f64), prop::array::uniform3(-3.2..3.2f64)).prop_map(|(p, rpy)| {
        let r = rot_rpy(rpy);
        let t = r * Matrix3::from_diagonal(&Vector3::from(p)) * r.transpose();
        [t[(0, 0)], t[(0, 1)], t[(0, 2)], t[(1, 1)], t[(1, 2)], t[(2, 2)]]
    })
}

pub fn arb_inertial(planar: bool) -> impl Strategy<Value = InertialSpec> {
    (0.5..3.0f64, prop::array::uniform3(-0.3..0.3f64), prop::array::uniform3(-3.2..3.2f64), arb_inertia()).prop_map(
        move |(mass, mut com, rpy, inertia)| {
            if planar {
                com[2] *= 0.2;
            }
            InertialSpec { mass, com, rpy, inertia }
        },
    )
}

/// A unit-ish random axis (never shorter than 0.3 before normalization by the loader).
pub fn arb_axis() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-1.0..1.0f64).prop_map(|a| {
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if n < 0.3 {
            [0.0, 0.0, 1.0]
        } else {
            a
        }
    })
}

/// One random joint. Planar: axis ±z, origin in the xy-plane, rotation about z only (every motion stays
/// in the plane). Spatial: random origin, orientation and axis; prismatic joints only if `prismatic`.
pub fn arb_joint(planar: bool, prismatic: bool) -> impl Strategy<Value = JointSpec> {
    (
        0.1..0.8f64,
        prop::array::uniform3(-0.3..0.3f64),
        prop::array::uniform3(-3.2..3.2f64),
        arb_axis(),
        prop::bool::ANY,
        0..4u8,
        0.5..3.0f64,
        arb_inertial(planar),
    )
        .prop_map(move |(length, xyz, rpy, axis, flip, kind, velocity, inertial)| {
            if planar {
                JointSpec {
                    kind: "revolute",
                    xyz: [length, xyz[1], 0.0],
                    rpy: [0.0, 0.0, rpy[2]],
                    axis: [0.0, 0.0, if flip { -1.0 } else { 1.0 }],
                    velocity: Some(velocity),
                    inertial: Some(inertial),
                }
            } else {
                let kind = match kind {
                    0 if prismatic => "prismatic",
                    1 => "continuous",
                    _ => "revolute",
                };
                JointSpec { kind, xyz: [xyz[0], xyz[1], length], rpy, axis, velocity: Some(velocity), inertial: Some(inertial) }
            }
        })
}

/// A random serial chain of 2–5 joints with TCP offset, spring energies in [0, 5] J (some exactly zero)
/// and a configuration in [−π, π]ⁿ.
pub fn arb_robot(planar: bool, prismatic: bool) -> impl Strategy<Value = RandomRobot> {
    prop::collection::vec(arb_joint(planar, prismatic), 2..=5)
        .prop_flat_map(move |joints| {
            let n = joints.len();
            (
                Just(joints),
                prop::array::uniform3(-0.3..0.3f64),
                0.1..0.6f64,
                prop::collection::vec(prop_oneof![1 => Just(0.0), 4 => 0.1..5.0f64], n),
                prop::collection::vec(-std::f64::consts::PI..std::f64::consts::PI, n),
            )
        })
        .prop_map(move |(joints, tcp, reach, energies, q)| {
            let tcp_xyz = if planar { [reach, tcp[1], tcp[2]] } else { [tcp[0], tcp[1], reach] };
            RandomRobot { chain: ChainSpec { joints, tcp_xyz }, energies, q, planar }
        })
}

/// A random unit direction of dimension `dim` (components not all tiny).
pub fn arb_direction(dim: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.0..1.0f64, dim).prop_filter("direction too short", |v| norm(v) > 0.1).prop_map(|v| {
        let n = norm(&v);
        v.iter().map(|x| x / n).collect()
    })
}

/// Support function of the strong box image, h(d) = max dᵀ J_v q̇ s.t. |q̇_i| ≤ l_i, J_ω q̇ = 0, as a
/// linear program written here and solved by Clarabel (an LP, independent of the crate's zonotope
/// facets, slicing and vertex enumeration).
pub fn strong_box_support(j_v: &DMatrix<f64>, j_w: &DMatrix<f64>, limits: &[f64], d: &[f64]) -> f64 {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
    let n = j_v.ncols();
    let c = j_v.transpose() * DVector::from_column_slice(d);
    let q: Vec<f64> = c.iter().map(|x| -x).collect();
    let (mut rows, mut cols, mut vals, mut rhs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for r in 0..j_w.nrows() {
        for k in 0..n {
            rows.push(r);
            cols.push(k);
            vals.push(j_w[(r, k)]);
        }
        rhs.push(0.0);
    }
    let m0 = j_w.nrows();
    for (k, &l) in limits.iter().enumerate().take(n) {
        rows.extend([m0 + 2 * k, m0 + 2 * k + 1]);
        cols.extend([k, k]);
        vals.extend([1.0, -1.0]);
        rhs.extend([l, l]);
    }
    let a = CscMatrix::new_from_triplets(m0 + 2 * n, n, rows, cols, vals);
    let p = CscMatrix::new(n, n, vec![0; n + 1], vec![], vec![]);
    let cones = [SupportedConeT::ZeroConeT(m0), SupportedConeT::NonnegativeConeT(2 * n)];
    let settings = DefaultSettingsBuilder::default().verbose(false).tol_gap_abs(1e-11).tol_gap_rel(1e-11).tol_feas(1e-11).build().unwrap();
    let mut solver = DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings).unwrap();
    solver.solve();
    assert!(matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved), "LP status {:?}", solver.solution.status);
    -solver.solution.obj_val
}

/// ρ(u) of the strong energy ellipsoid { J_v q̇ : q̇ᵀMq̇ ≤ 2V, J_ω q̇ = 0 } by a decomposition of its
/// own: q̇ = N y with N a null-space basis of J_ω (exact, `exact_rational.rs`), yᵀ(NᵀMN)y ≤ 2V, so with
/// A = J_v N L_r⁻ᵀ (NᵀMN = L_r L_rᵀ) the set is √(2V)·A·ball and ρ(u) = √(2V) / ‖A⁺u‖ (0 if u ∉ range A).
pub fn strong_ellipsoid_closed_form(a: &esg_core::VelocityAnalysis, energy: f64, u: &[f64]) -> f64 {
    let Some(big_a) = strong_ellipsoid_shape(a) else {
        return 0.0; // J_ω has full column rank: the strong set is the point 0
    };
    let u = nalgebra::DVector::from_column_slice(u);
    // A of full row rank: the minimum-norm x with A x = u has ‖x‖² = uᵀ(AAᵀ)⁻¹u (Cholesky, no SVD).
    let gram = &big_a * big_a.transpose();
    let gram_eigen = gram.clone().symmetric_eigen().eigenvalues;
    if gram_eigen.min() > 1e-10 * gram_eigen.max() {
        let solved = gram.cholesky().expect("AAᵀ is positive definite").solve(&u);
        return (2.0 * energy).sqrt() / u.dot(&solved).sqrt();
    }
    match least_squares_in_span(&big_a, &u) {
        Some(x) => (2.0 * energy).sqrt() / x.norm(),
        None => 0.0, // u is not in the span of the (flat) strong set
    }
}

/// A = J_v N L_r⁻ᵀ of `strong_ellipsoid_closed_form` (the strong energy ellipsoid is √(2V)·A·ball),
/// or `None` if null(J_ω) is {0}. Any basis N of null(J_ω) describes the same set; this one is exact
/// (rational arithmetic, no SVD).
pub fn strong_ellipsoid_shape(a: &esg_core::VelocityAnalysis) -> Option<DMatrix<f64>> {
    let null = exact_rational::null_space_exact(&a.angular_jacobian());
    if null.ncols() == 0 {
        return None;
    }
    let reduced = null.transpose() * a.mass_matrix() * &null;
    let l = reduced.cholesky().unwrap().l();
    Some(a.task_jacobian() * &null * l.transpose().try_inverse().unwrap())
}

/// Support function of the strong energy ellipsoid √(2V)·A·ball, h(d) = √(2V) ‖Aᵀd‖, for its shape A
/// from `strong_ellipsoid_shape` (computed once by the caller; the set is the point 0 without one).
pub fn strong_ellipsoid_support(shape: &DMatrix<f64>, energy: f64, d: &[f64]) -> f64 {
    (2.0 * energy).sqrt() * (shape.transpose() * DVector::from_column_slice(d)).norm()
}

/// The minimum-norm x with A x = u (pseudo-inverse), or `None` if u is not in the column span of
/// A (residual above 1e-6 ‖u‖).
fn least_squares_in_span(a: &DMatrix<f64>, u: &DVector<f64>) -> Option<DVector<f64>> {
    let x = a.clone().pseudo_inverse(1e-14).unwrap() * u;
    ((a * &x - u).norm() <= 1e-6 * u.norm()).then_some(x)
}

/// Whether every strong set of `a` is flat across u: each lies in J_v null(J_ω) (design notes §2,
/// S = { J_v q̇ : q̇ ∈ set, J_ω q̇ = 0 }), so if u is not in that span — null(J_ω) exact in rational
/// arithmetic (`exact_rational.rs`), the span by a pseudo-inverse — ρ(u) = 0 in every hypothesis,
/// whatever a cone program's tolerance leaves (an independent reference for the value 0).
pub fn strong_sets_flat_across(a: &esg_core::VelocityAnalysis, u: &[f64]) -> bool {
    let null = exact_rational::null_space_exact(&a.angular_jacobian());
    null.ncols() == 0 || least_squares_in_span(&(a.task_jacobian() * &null), &DVector::from_column_slice(u)).is_none()
}
