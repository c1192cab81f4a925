//! Self-collision checking of the chain from the URDF's `<collision>` geometry, with parry.
//!
//! # What is checked
//!
//! Every `<collision>` element of every link at or below the chain base becomes a parry shape fixed
//! in the frame of the chain body that carries the link (the base for base-fixed links; links off
//! the chain, e.g. gripper fingers, with their joints frozen at zero, as [`Robot`] lumps them).
//! Boxes, spheres, cylinders and capsules are exact; an STL mesh is replaced by its convex hull,
//! which contains it (never misses a collision, may report one inside a concavity).
//!
//! Two links are checked against each other unless
//! - they are carried by the same body (links lumped into one rigid body never move relative to each
//!   other),
//! - their bodies are adjacent in the chain (base and body 0, body i and body i+1: they touch at the
//!   joint by construction),
//! - the pair is disabled: [`SelfCollisionBuilder::disable_pair`] or an SRDF's
//!   `<disable_collisions link1 link2>` / `<disable_default_collisions link>`
//!   ([`SelfCollisionBuilder::srdf_file`]).
//!
//! Two links are in collision when the distance between their geometries is at most the margin
//! (default 0: touching or overlapping).
//!
//! # What is not checked
//!
//! - collision elements that could not be built: meshes in other formats (`.dae`, `.obj`, ...), mesh
//!   files not found, unreadable or malformed STL files, meshes that span no volume, primitives with
//!   invalid dimensions. They are listed by [`SelfCollision::unchecked`] (the other elements of the
//!   link are still checked); [`SelfCollisionBuilder::require_all_checked`] makes them an error instead;
//! - links above the chain base (not part of the chain model), the environment, and the joints'
//!   positions themselves (see [`Robot::check_configuration`] for joint limits).

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use parry3d_f64::math::{Mat3, Pose as PPose, Rot3, Vector as PVector};
use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::{Shape, SharedShape};

use super::collision_geometry::collision_shape;
use super::mesh_file::{ros_package_path, MeshSearch};
use crate::error::{Error, Result};
use crate::robot::urdf::place_links;
use crate::robot::{ChainOptions, Pose, Robot};
use crate::supported_range;
use crate::workspace::Workspace;

/// A pair of links in collision (or within the margin), by name, in the checker's link order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CollisionPair<'a> {
    /// The first link.
    pub link1: &'a str,
    /// The second link.
    pub link2: &'a str,
}

/// A pair of links in collision with their distance, for reports ([`SelfCollision::collisions`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision<'a> {
    /// The two links.
    pub pair: CollisionPair<'a>,
    /// The distance between their geometries \[m\]: 0 when they touch or overlap, at most the margin.
    pub distance: f64,
}

/// A collision element that is not checked, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UncheckedGeometry {
    /// The URDF link.
    pub link: String,
    /// Which `<collision>` element of the link (0-based, in URDF order).
    pub element: usize,
    /// Why it is not checked (one line).
    pub reason: String,
}

/// One collision element of the checker: its shape fixed in a chain body.
#[derive(Clone)]
pub struct CollisionElement {
    body: Option<usize>,
    shape: SharedShape,
    /// Pose of the shape in the body frame (F_i, or the base frame).
    local: Pose,
    local_parry: PPose,
    /// Bounding sphere in the body frame.
    center: Vector3<f64>,
    radius: f64,
}

impl CollisionElement {
    /// The chain body carrying it: `Some(i)` for joint frame F_i, `None` for the base.
    pub fn body(&self) -> Option<usize> {
        self.body
    }

    /// The parry shape (in its own frame).
    pub fn shape(&self) -> &dyn Shape {
        self.shape.as_ref()
    }

    /// The pose of the shape in the frame of its body (F_i, or the base frame).
    pub fn local_pose(&self) -> &Pose {
        &self.local
    }
}

/// A link with at least one checked element.
#[derive(Clone, Debug)]
struct LinkGeometry {
    name: String,
    /// 0 for the base, i + 1 for chain body i.
    slot: usize,
    elements: std::ops::Range<usize>,
    center: Vector3<f64>,
    radius: f64,
}

/// Options of [`SelfCollision`]; [`SelfCollisionBuilder::build`] validates them and builds the checker.
#[derive(Clone, Debug)]
pub struct SelfCollisionBuilder {
    urdf: String,
    urdf_dir: Option<PathBuf>,
    package_dirs: Vec<PathBuf>,
    packages: Vec<(String, PathBuf)>,
    ros_package_path: bool,
    margin: f64,
    disabled: Vec<(String, String)>,
    disabled_links: Vec<String>,
    srdf_files: Vec<PathBuf>,
    require_all_checked: bool,
}

impl SelfCollisionBuilder {
    /// A package directory for `package://NAME/...` mesh URIs: either the package itself (a directory
    /// named NAME) or a directory holding packages (with a subdirectory NAME). Searched before the
    /// URDF file's ancestor directories and `$ROS_PACKAGE_PATH`.
    pub fn package_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.package_dirs.push(dir.into());
        self
    }

    /// The directory of package `name` (ROS's `package://name/...` → `dir/...`), whatever the directory
    /// is called. Searched before every other place.
    pub fn package(mut self, name: impl Into<String>, dir: impl Into<PathBuf>) -> Self {
        self.packages.push((name.into(), dir.into()));
        self
    }

    /// Whether `$ROS_PACKAGE_PATH` is searched for packages (default: yes).
    pub fn ros_package_path(mut self, on: bool) -> Self {
        self.ros_package_path = on;
        self
    }

    /// Safety margin \[m\] (default 0): two links closer than this count as in collision. Finite and
    /// non-negative, at most 1e3 m.
    pub fn margin(mut self, margin: f64) -> Self {
        self.margin = margin;
        self
    }

    /// Never check these two links against each other (e.g. links that touch by design).
    pub fn disable_pair(mut self, link1: impl Into<String>, link2: impl Into<String>) -> Self {
        self.disabled.push((link1.into(), link2.into()));
        self
    }

    /// Reads the disabled pairs of a MoveIt SRDF file when building: every
    /// `<disable_collisions link1=".." link2=".."/>`, and every `<disable_default_collisions link=".."/>`
    /// (that link against all others). Other SRDF elements are ignored.
    pub fn srdf_file(mut self, path: impl Into<PathBuf>) -> Self {
        self.srdf_files.push(path.into());
        self
    }

    /// Makes a collision element that cannot be checked an error ([`Error::CollisionGeometry`])
    /// instead of an entry of [`SelfCollision::unchecked`] (default: off).
    pub fn require_all_checked(mut self, on: bool) -> Self {
        self.require_all_checked = on;
        self
    }

    /// Builds the checker for `robot`, which must have been loaded from the same URDF (any chain
    /// options: the base and TCP links are taken from the robot).
    ///
    /// Errors: an invalid margin ([`Error::OutOfRange`], [`Error::NotFinite`]), malformed URDF, a URDF
    /// that does not give this robot's chain ([`Error::RobotMismatch`]), a disabled pair or SRDF naming
    /// a link the URDF does not have ([`Error::UnknownLink`]), an SRDF file that cannot be read or
    /// parsed ([`Error::InvalidSrdf`]), and with `require_all_checked` an unchecked element.
    pub fn build(self, robot: &Robot) -> Result<SelfCollision> {
        if !self.margin.is_finite() {
            return Err(Error::NotFinite { what: "self-collision margin".into(), value: self.margin });
        }
        if self.margin < 0.0 {
            return Err(Error::OutOfRange { what: "self-collision margin".into(), requirement: "non-negative".into(), value: self.margin });
        }
        supported_range::LENGTH.check("self-collision margin", &[self.margin])?;
        let urdf = urdf_rs::read_from_string(&self.urdf).map_err(|e| Error::UrdfParse { source: Box::new(e) })?;
        let options = ChainOptions { base: Some(robot.base_link().into()), tcp: Some(robot.tcp_link().into()), tcp_offset: None };
        let placement = place_links(&urdf, &options)?;
        let names: Vec<&str> = placement.joints.iter().map(|j| j.name.as_str()).collect();
        let robot_names: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
        if names != robot_names {
            return Err(Error::RobotMismatch {
                reason: format!("chain joints [{}] in the URDF, [{}] in the robot", names.join(", "), robot_names.join(", ")),
            });
        }
        if placement.joints.iter().zip(robot.joints()).any(|(a, b)| a.origin != b.origin || a.axis != b.axis || a.kind != b.kind) {
            return Err(Error::RobotMismatch { reason: "joint origins, axes or kinds differ".into() });
        }

        let mut disabled = self.disabled.clone();
        let mut disabled_links = self.disabled_links.clone();
        for path in &self.srdf_files {
            read_srdf(path, &mut disabled, &mut disabled_links)?;
        }
        for name in disabled.iter().flat_map(|(a, b)| [a, b]).chain(&disabled_links) {
            if !placement.has_link(name) {
                return Err(Error::UnknownLink { name: name.clone(), available: placement.link_names() });
            }
        }

        let mut search = MeshSearch {
            urdf_dir: self.urdf_dir.clone(),
            package_dirs: self.package_dirs.clone(),
            ros_dirs: Vec::new(),
            packages: self.packages.clone(),
        };
        if self.ros_package_path {
            search.ros_dirs = ros_package_path();
        }
        let mut links: Vec<LinkGeometry> = Vec::new();
        let mut elements: Vec<CollisionElement> = Vec::new();
        let mut unchecked = Vec::new();
        for (link, body, link_pose) in placement.links() {
            let start = elements.len();
            for (k, collision) in link.collision.iter().enumerate() {
                match collision_shape(collision, &search) {
                    Ok(s) => {
                        let local = link_pose.compose(&s.pose);
                        let sphere = s.shape.compute_local_bounding_sphere();
                        let c = sphere.center;
                        let center = local.transform_point(&Vector3::new(c.x, c.y, c.z));
                        elements.push(CollisionElement {
                            body,
                            local_parry: to_parry(&local),
                            local,
                            shape: s.shape,
                            center,
                            radius: sphere.radius,
                        });
                    }
                    Err(reason) => {
                        if self.require_all_checked {
                            return Err(Error::CollisionGeometry {
                                link: link.name.clone(),
                                reason: format!("<collision> element {k}: {reason}"),
                            });
                        }
                        unchecked.push(UncheckedGeometry { link: link.name.clone(), element: k, reason });
                    }
                }
            }
            if elements.len() > start {
                let own = &elements[start..];
                // A sphere around the element spheres: centred at their mean, radius the farthest reach.
                let center = own.iter().map(|e| e.center).sum::<Vector3<f64>>() / own.len() as f64;
                let radius = own.iter().map(|e| (e.center - center).norm() + e.radius).fold(0.0, f64::max);
                links.push(LinkGeometry {
                    name: link.name.clone(),
                    slot: body.map_or(0, |b| b + 1),
                    elements: start..elements.len(),
                    center,
                    radius,
                });
            }
        }

        let is_disabled = |a: &str, b: &str| {
            disabled_links.iter().any(|l| l == a || l == b) || disabled.iter().any(|(x, y)| (x == a && y == b) || (x == b && y == a))
        };
        let mut pairs = Vec::new();
        for i in 0..links.len() {
            for j in i + 1..links.len() {
                let (a, b) = (&links[i], &links[j]);
                if a.slot.abs_diff(b.slot) > 1 && !is_disabled(&a.name, &b.name) {
                    pairs.push((i, j));
                }
            }
        }
        Ok(SelfCollision { dof: robot.dof(), margin: self.margin, links, elements, pairs, unchecked })
    }
}

/// The self-collision checker of a chain (see the [module documentation](self) for what is checked).
///
/// Built once ([`SelfCollision::builder`]), then [`SelfCollision::check`] is called on a
/// [`Workspace`] after [`Workspace::update_kinematics`]: shapes, their poses in the body frames and the
/// list of pairs are computed at build time; a check allocates nothing, tests a bounding sphere per
/// link pair and per element pair, and runs parry's intersection test (margin 0) or closest-points
/// query (margin > 0) only on pairs whose spheres overlap. `Send + Sync`: share it between threads.
#[derive(Clone)]
pub struct SelfCollision {
    dof: usize,
    margin: f64,
    links: Vec<LinkGeometry>,
    elements: Vec<CollisionElement>,
    pairs: Vec<(usize, usize)>,
    unchecked: Vec<UncheckedGeometry>,
}

impl std::fmt::Debug for SelfCollision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SelfCollision")
            .field("margin", &self.margin)
            .field("links", &self.links.iter().map(|l| l.name.as_str()).collect::<Vec<_>>())
            .field("elements", &self.elements.len())
            .field("pairs", &self.pairs.len())
            .field("unchecked", &self.unchecked)
            .finish()
    }
}

impl SelfCollision {
    /// The builder, from URDF text and the directory of the URDF file (for relative mesh paths and
    /// `package://` lookups in its ancestors; `None` if the text has no file).
    pub fn builder(urdf: impl Into<String>, urdf_dir: Option<&Path>) -> SelfCollisionBuilder {
        SelfCollisionBuilder {
            urdf: urdf.into(),
            urdf_dir: urdf_dir.map(Path::to_path_buf),
            package_dirs: Vec::new(),
            packages: Vec::new(),
            ros_package_path: true,
            margin: 0.0,
            disabled: Vec::new(),
            disabled_links: Vec::new(),
            srdf_files: Vec::new(),
            require_all_checked: false,
        }
    }

    /// The builder from a URDF file (read now; its directory is the URDF directory).
    pub fn builder_from_file(path: impl AsRef<Path>) -> Result<SelfCollisionBuilder> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::UrdfRead { path: path.to_path_buf(), source })?;
        Ok(Self::builder(text, path.parent()))
    }

    /// The safety margin \[m\].
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The collision elements that are not checked, and why (empty when all are).
    pub fn unchecked(&self) -> &[UncheckedGeometry] {
        &self.unchecked
    }

    /// The links with at least one checked collision element.
    pub fn checked_links(&self) -> impl Iterator<Item = &str> {
        self.links.iter().map(|l| l.name.as_str())
    }

    /// The pairs of links checked against each other.
    pub fn checked_pairs(&self) -> impl Iterator<Item = CollisionPair<'_>> {
        self.pairs.iter().map(|&(a, b)| self.pair(a, b))
    }

    /// The checked collision elements of a link (empty if it has none or is unknown).
    pub fn elements_of(&self, link: &str) -> &[CollisionElement] {
        self.links.iter().find(|l| l.name == link).map_or(&[], |l| &self.elements[l.elements.clone()])
    }

    fn pair(&self, a: usize, b: usize) -> CollisionPair<'_> {
        CollisionPair { link1: &self.links[a].name, link2: &self.links[b].name }
    }

    fn frames<'w>(&self, workspace: &'w Workspace) -> Result<&'w [Pose]> {
        let frames = workspace.joint_frames();
        if frames.len() != self.dof {
            return Err(Error::WrongLength { what: "workspace joint frames".into(), expected: self.dof, got: frames.len() });
        }
        Ok(frames)
    }

    /// The first checked pair in collision (distance ≤ margin) at the configuration of the last
    /// [`Workspace::update_kinematics`], or `None`. Errors only if the workspace is of a robot with
    /// another number of joints.
    pub fn check(&self, workspace: &Workspace) -> Result<Option<CollisionPair<'_>>> {
        let frames = self.frames(workspace)?;
        Ok(self.pairs.iter().find(|&&(a, b)| self.link_distance(frames, a, b, true).is_some()).map(|&(a, b)| self.pair(a, b)))
    }

    /// [`Workspace::update_kinematics`] at `q`, then [`SelfCollision::check`].
    pub fn check_configuration(&self, robot: &Robot, workspace: &mut Workspace, q: &[f64]) -> Result<Option<CollisionPair<'_>>> {
        workspace.update_kinematics(robot, q)?;
        self.check(workspace)
    }

    /// Every checked pair in collision (distance ≤ margin) with its distance, for reports (allocates
    /// the list; computes the distance of each pair whose bounding spheres come within the margin).
    pub fn collisions(&self, workspace: &Workspace) -> Result<Vec<Collision<'_>>> {
        let frames = self.frames(workspace)?;
        Ok(self
            .pairs
            .iter()
            .filter_map(|&(a, b)| self.link_distance(frames, a, b, false).map(|distance| Collision { pair: self.pair(a, b), distance }))
            .collect())
    }

    /// `Some(distance)` if links a and b are within the margin (`first`: stop at the first element pair,
    /// distance reported as 0), `None` otherwise.
    fn link_distance(&self, frames: &[Pose], a: usize, b: usize, first: bool) -> Option<f64> {
        let (la, lb) = (&self.links[a], &self.links[b]);
        let body_pose = |slot: usize| if slot == 0 { None } else { Some(&frames[slot - 1]) };
        let (fa, fb) = (body_pose(la.slot), body_pose(lb.slot));
        let world = |f: Option<&Pose>, c: &Vector3<f64>| f.map_or(*c, |f| f.transform_point(c));
        if (world(fa, &la.center) - world(fb, &lb.center)).norm() > la.radius + lb.radius + self.margin {
            return None;
        }
        let (pa, pb) = (fa.map_or(PPose::IDENTITY, to_parry), fb.map_or(PPose::IDENTITY, to_parry));
        let mut best: Option<f64> = None;
        for ea in &self.elements[la.elements.clone()] {
            let ca = world(fa, &ea.center);
            for eb in &self.elements[lb.elements.clone()] {
                if (ca - world(fb, &eb.center)).norm() > ea.radius + eb.radius + self.margin {
                    continue;
                }
                let (wa, wb) = (pa * ea.local_parry, pb * eb.local_parry);
                let d = if first {
                    // An unsupported shape pair cannot occur (all shapes are convex support maps); if
                    // it did, the pair counts as in collision (conservative).
                    let hit = if self.margin == 0.0 {
                        query::intersection_test(&wa, ea.shape.as_ref(), &wb, eb.shape.as_ref()).map_or(true, |r| r.intersecting)
                    } else {
                        !matches!(
                            query::closest_points(&wa, ea.shape.as_ref(), &wb, eb.shape.as_ref(), self.margin),
                            Ok(ClosestPoints::Disjoint)
                        )
                    };
                    hit.then_some(0.0)
                } else {
                    let d = query::distance(&wa, ea.shape.as_ref(), &wb, eb.shape.as_ref()).map_or(0.0, |r| r.distance.max(0.0));
                    (d <= self.margin).then_some(d)
                };
                if let Some(d) = d {
                    if first {
                        return Some(d);
                    }
                    best = Some(best.map_or(d, |b: f64| b.min(d)));
                }
            }
        }
        best
    }
}

/// An esg pose as a parry pose.
pub(crate) fn to_parry(pose: &Pose) -> PPose {
    let t = pose.translation;
    let rotation = Rot3::from_mat3(&Mat3::from_cols_slice(pose.rotation.as_slice())).normalize();
    PPose::from_parts(PVector::new(t.x, t.y, t.z), rotation)
}

/// Appends the `<disable_collisions>` pairs and `<disable_default_collisions>` links of an SRDF file.
fn read_srdf(path: &Path, pairs: &mut Vec<(String, String)>, links: &mut Vec<String>) -> Result<()> {
    use quick_xml::events::Event;
    let invalid = |reason: String| Error::InvalidSrdf { path: path.to_path_buf(), reason };
    let text = std::fs::read_to_string(path).map_err(|e| invalid(e.to_string()))?;
    let mut reader = quick_xml::Reader::from_str(&text);
    loop {
        let event = reader.read_event().map_err(|e| invalid(format!("at byte {}: {e}", reader.error_position())))?;
        let element = match &event {
            Event::Start(e) | Event::Empty(e) => e,
            Event::Eof => break,
            _ => continue,
        };
        let tag = element.name();
        let attribute = |name: &str| -> Result<String> {
            let tag_name = String::from_utf8_lossy(tag.as_ref()).into_owned();
            let attr = element
                .try_get_attribute(name)
                .map_err(|e| invalid(format!("<{tag_name}>: {e}")))?
                .ok_or_else(|| invalid(format!("<{tag_name}> without attribute '{name}'")))?;
            Ok(attr.unescape_value().map_err(|e| invalid(format!("<{tag_name}> attribute '{name}': {e}")))?.into_owned())
        };
        match tag.as_ref() {
            b"disable_collisions" => pairs.push((attribute("link1")?, attribute("link2")?)),
            b"disable_default_collisions" => links.push(attribute("link")?),
            _ => {}
        }
    }
    Ok(())
}
