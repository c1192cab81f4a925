//! One-joint robots, where every velocity set has a closed form derived by hand (paper 000 Sec. II,
//! docs/design.md §4 "Known exact case").
//!
//! A single joint of inertia I about its axis (or mass m along it) carries the TCP at lever arm L
//! (L = 1 for a prismatic joint). Joint-space sets are intervals |q̇| ≤ q̇max:
//! - tmp: q̇max = θ̇max;
//! - h2a, h2b, h2c: q̇max = θ̇max + √(2U/I) (m_1 = M_11 = I; the Minkowski sum of [−θ̇max, θ̇max] and
//!   {b : I b² ≤ 2U});
//! - h1a: q̇max = √(2 V_ch / I), V_ch = ½ I θ̇max² + U;
//! - h1b: V_f = V_ch + θ̇max √(2I) √U = ½ I (θ̇max + √(2U/I))², so again θ̇max + √(2U/I).
//!
//! Tangential TCP speed = L q̇max; the radial (along the lever) speed is 0. For a revolute joint J_ω = 1,
//! so every strong set is {0}; for a prismatic joint J_ω = 0 and strong = weak.

mod common;

use common::*;
use esg_core::{AnalysisOptions, ChainOptions, ElasticJoints, Hypothesis, Method, Robot, Sense, VelocityAnalysis};

/// Expected joint-space half-width of each hypothesis for inertia `i`, motor limit `theta`, energy `u`.
fn expected_joint_speed(h: Hypothesis, i: f64, theta: f64, u: f64) -> f64 {
    match h {
        Hypothesis::Tmp => theta,
        Hypothesis::H1a => (2.0 * (0.5 * i * theta * theta + u) / i).sqrt(),
        _ => theta + (2.0 * u / i).sqrt(),
    }
}

fn revolute_urdf(velocity: f64, inertial: &InertialSpec, tcp: [f64; 3]) -> String {
    format!(
        r#"<robot name="one_revolute">
  <link name="base"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="{velocity}"/></joint>
  <link name="arm">{}</link>
  <joint name="tcp_joint" type="fixed"><parent link="arm"/><child link="tcp"/><origin xyz="{} {} {}" rpy="0 0 0"/></joint>
  <link name="tcp"/>
</robot>"#,
        inertial_xml(inertial),
        tcp[0],
        tcp[1],
        tcp[2]
    )
}

/// Checks all hypotheses of a one-joint robot: `tangent(q)` is the unit direction of TCP motion,
/// `radial(q)` one orthogonal to it in the task plane.
#[allow(clippy::too_many_arguments)]
fn check_one_joint(
    robot: &Robot,
    inertia: f64,
    lever: f64,
    theta: f64,
    u: f64,
    strong_is_zero: bool,
    qs: &[f64],
    tangent: impl Fn(f64) -> [f64; 2],
) {
    for &q in qs {
        let springs = ElasticJoints::from_energy(robot, &[u]).unwrap();
        let analysis =
            VelocityAnalysis::new(robot, &[q], &AnalysisOptions::builder().springs(springs).axes("xy".parse().unwrap()).build()).unwrap();
        assert_close(analysis.mass_matrix()[(0, 0)], inertia, 1e-12, 1e-15, "M_11 = I");
        let t = tangent(q);
        let n = [-t[1], t[0]];
        for sense in Sense::ALL {
            for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
                let set = analysis.velocity_set(h, sense).unwrap();
                let expected =
                    if sense == Sense::Strong && strong_is_zero { 0.0 } else { lever * expected_joint_speed(h, inertia, theta, u) };
                for method in [Method::Geometric, Method::Exact] {
                    for dir in [t, neg(&t).try_into().unwrap()] {
                        let got = set.radial_speed(&dir, method).unwrap();
                        assert_close(got, expected, 1e-7, 1e-9, &format!("{sense} {h} {method:?} q = {q} tangent {dir:?}"));
                    }
                    let across = set.radial_speed(&n, method).unwrap();
                    assert_close(across, 0.0, 0.0, 1e-9, &format!("{sense} {h} {method:?} q = {q} across the motion"));
                }
            }
        }
    }
}

const QS: [f64; 4] = [0.0, 0.7, 2.0, -2.6];

/// Point mass m = 1.5 kg at r = 0.4 m, TCP at the mass: I = m r², tangent (−sin q, cos q).
#[test]
fn revolute_point_mass() {
    let (m, r, theta, u) = (1.5, 0.4, 1.3, 0.7);
    let inertial = InertialSpec { mass: m, com: [r, 0.0, 0.0], rpy: [0.0; 3], inertia: [0.0; 6] };
    let robot = Robot::from_urdf_str(&revolute_urdf(theta, &inertial, [r, 0.0, 0.0]), &ChainOptions::default()).unwrap();
    check_one_joint(&robot, m * r * r, r, theta, u, true, &QS, |q| [-q.sin(), q.cos()]);
}

/// A body with a full inertia tensor, its inertial frame rolled by α about x, its centre of mass at
/// distance ρ_c from the axis (height irrelevant), and the TCP at lever L in another direction γ.
/// Axial inertia by hand: I = (Rx(α) I_c Rx(α)ᵀ)_zz + m ρ_c² = s² I_yy + 2 s c I_yz + c² I_zz + m ρ_c²,
/// (s, c) = (sin α, cos α).
#[test]
fn revolute_rigid_body_with_inertia_tensor() {
    let (m, theta, u) = (2.2, 1.8, 1.4);
    let (ixx, ixy, ixz, iyy, iyz, izz) = (0.03, 0.004, -0.002, 0.025, 0.003, 0.018);
    let alpha: f64 = 0.6;
    let (beta, rho_c, height) = (0.9f64, 0.3, 0.12);
    let (gamma, lever, tcp_height) = (-0.4f64, 0.55, 0.2);
    let inertial = InertialSpec {
        mass: m,
        com: [rho_c * beta.cos(), rho_c * beta.sin(), height],
        rpy: [alpha, 0.0, 0.0],
        inertia: [ixx, ixy, ixz, iyy, iyz, izz],
    };
    let (s, c) = alpha.sin_cos();
    let axial = s * s * iyy + 2.0 * s * c * iyz + c * c * izz + m * rho_c * rho_c;
    let tcp = [lever * gamma.cos(), lever * gamma.sin(), tcp_height];
    let robot = Robot::from_urdf_str(&revolute_urdf(theta, &inertial, tcp), &ChainOptions::default()).unwrap();
    check_one_joint(&robot, axial, lever, theta, u, true, &QS, |q| [-(q + gamma).sin(), (q + gamma).cos()]);
}

/// A prismatic joint along x moving a body of mass m (its rotational inertia irrelevant):
/// h2c = θ̇max + √(2U/m); J_ω = 0, so strong = weak (h2c-simple included).
#[test]
fn prismatic_mass() {
    let (m, theta, u) = (3.0, 0.8, 2.5);
    let urdf = format!(
        r#"<robot name="one_prismatic">
  <link name="base"/>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="cart"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="{theta}"/></joint>
  <link name="cart">{}</link>
  <joint name="tcp_joint" type="fixed"><parent link="cart"/><child link="tcp"/><origin xyz="0.1 0.2 0.3" rpy="0 0 0"/></joint>
  <link name="tcp"/>
</robot>"#,
        inertial_xml(&InertialSpec {
            mass: m,
            com: [0.05, -0.1, 0.2],
            rpy: [0.3, 0.2, 0.1],
            inertia: [0.02, 0.001, 0.0, 0.03, 0.002, 0.04]
        })
    );
    let robot = Robot::from_urdf_str(&urdf, &ChainOptions::default()).unwrap();
    check_one_joint(&robot, m, 1.0, theta, u, false, &[-0.5, 0.0, 0.3], |_| [1.0, 0.0]);
}

/// The H2a and H2b half-widths and the ellipsoid energies of the one-joint robot, directly.
#[test]
fn one_joint_box_limits_and_energies() {
    let (m, r, theta, u) = (1.5, 0.4, 1.3, 0.7);
    let inertial = InertialSpec { mass: m, com: [r, 0.0, 0.0], rpy: [0.0; 3], inertia: [0.0; 6] };
    let robot = Robot::from_urdf_str(&revolute_urdf(theta, &inertial, [r, 0.0, 0.0]), &ChainOptions::default()).unwrap();
    let springs = ElasticJoints::from_energy(&robot, &[u]).unwrap();
    let analysis =
        VelocityAnalysis::new(&robot, &[0.3], &AnalysisOptions::builder().springs(springs).axes("xy".parse().unwrap()).build()).unwrap();
    let i = m * r * r;
    let gain = theta + (2.0 * u / i).sqrt();
    assert_close(analysis.box_limits(Hypothesis::H2a).unwrap()[0], gain, 1e-12, 0.0, "H2a");
    assert_close(analysis.box_limits(Hypothesis::H2b).unwrap()[0], gain, 1e-12, 0.0, "H2b");
    let v_ch = 0.5 * i * theta * theta + u;
    assert_close(analysis.ellipsoid_energy(Hypothesis::H1a).unwrap(), v_ch, 1e-12, 0.0, "V_ch");
    assert_close(analysis.ellipsoid_energy(Hypothesis::H1b).unwrap(), 0.5 * i * gain * gain, 1e-12, 0.0, "V_f");
}
