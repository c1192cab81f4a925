//! Robots for the unit tests: a chain with every joint kind, and the shipped 7-DOF arm.

use crate::{ChainOptions, Robot};

/// A chain with every kind of joint esg supports, skewed origins and axes, full inertias.
pub(crate) fn mixed_chain() -> Robot {
    let inertial = |m: f64, c: &str, rpy: &str| {
        format!(
            r#"<inertial><mass value="{m}"/><origin xyz="{c}" rpy="{rpy}"/><inertia ixx="0.03" ixy="0.002" ixz="-0.001" iyy="0.04" iyz="0.003" izz="0.05"/></inertial>"#
        )
    };
    let joint = |name: &str, kind: &str, parent: &str, child: &str, xyz: &str, rpy: &str, axis: &str| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>"#
        )
    };
    let urdf = format!(
        r#"<robot name="mixed"><link name="base"/>
        {}<link name="a">{}</link>
        {}<link name="b">{}</link>
        {}<link name="c">{}</link>
        {}<link name="d">{}</link>
        <joint name="tool" type="fixed"><parent link="d"/><child link="tcp"/><origin xyz="0.05 0.1 0.2" rpy="0.2 0 0.1"/></joint><link name="tcp"/>
        </robot>"#,
        joint("j1", "revolute", "base", "a", "0.1 0 0.2", "0.1 0.2 0.3", "0 0 1"),
        inertial(2.0, "0.1 0.05 0", "0.1 0 0"),
        joint("j2", "prismatic", "a", "b", "0 0.3 0", "0.4 -0.2 0", "0.6 0 0.8"),
        inertial(1.5, "0 0.1 0.05", "0 0.2 0"),
        joint("j3", "continuous", "b", "c", "0.2 0 0.1", "0 0.5 0", "0 1 0"),
        inertial(1.0, "0.15 0 0", "0 0 0.3"),
        joint("j4", "revolute", "c", "d", "0.25 0.05 0", "-0.3 0 0.2", "1 0 0"),
        inertial(0.5, "0.05 0 0.02", "0.2 0.1 0"),
    );
    Robot::from_urdf_str(&urdf, &ChainOptions::default()).expect("the test chain loads")
}

pub(crate) fn arm7() -> Robot {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/arm7.urdf");
    Robot::from_urdf_file(path, &ChainOptions::default()).expect("the shipped arm loads")
}
