//! One velocity set — a hypothesis in a sense at a configuration — and its radial speed.

use std::sync::OnceLock;

use nalgebra::{DMatrix, DVector, DVectorView};

use super::{Hypothesis, Method, Sense, VelocityAnalysis};
use crate::error::{Error, Result};
use crate::geometry::{
    normalize_into, radial_socp, ConvexPolytope, Ellipsoid, Halfspaces, MinkowskiSum, Polytope, RadialProgram, Subspace, Zonotope,
};

/// The Cartesian shape of a velocity set, in the space its radial function is taken in.
#[derive(Clone, Debug)]
enum Shape {
    /// A box image (TMP, H2a, H2b); strong sense: the slice at ω = 0, in task coordinates.
    Polytope(Halfspaces),
    /// A weak box image that spans the task space (2-D or 3-D): its radial values clip the ray
    /// against the facet pairs directly (`Zonotope::task_space_radial`); the facet list is built only
    /// for [`VelocitySet::polytope`]. With the generator lengths |gᵢ|.
    TaskZonotope(Zonotope, Vec<f64>),
    /// An energy ellipsoid (H1a, H1b); strong sense: in the combined (ν, ω) space.
    Ellipsoid(Ellipsoid),
    /// Box ⊕ ellipsoid (H2c; strong sense in the combined space; H2c-simple in task coordinates).
    Sum(Box<MinkowskiSum>),
    /// A polytope whose facets are too many to enumerate (more than [`MAX_FACET_SUBSETS`] subsets of
    /// generators: strong sets of long chains), or H2c-simple when the vertices of its strong slice
    /// are: the radial value is the optimum of the linear (or cone) program of the exact method.
    Program,
}

/// The most (r − 1)-subsets of generators whose facets are enumerated (r = d + 3 in the strong
/// sense): C(22, 5) = 26 334 is over, C(20, 5) = 15 504 under. Above, radial values come from the
/// linear program max { s : T a = s v, |a| ≤ l } (Clarabel), which needs no facets.
pub const MAX_FACET_SUBSETS: f64 = 20_000.0;

/// The set of achievable Cartesian TCP velocities under one hypothesis and sense at one configuration,
/// with its joint-space description kept for the exact cone program.
#[derive(Clone, Debug)]
pub struct VelocitySet {
    hypothesis: Hypothesis,
    sense: Sense,
    task_dim: usize,
    shape: Shape,
    /// Whether radial directions are padded with ω = 0 (strong sense in the combined space).
    pad_angular: bool,
    // The joint-space description, for the exact method.
    task_map: DMatrix<f64>,
    box_limits: Option<Vec<f64>>,
    ellipsoid: Option<(DMatrix<f64>, f64)>,
    angular_null: Option<DMatrix<f64>>,
    /// Vertices and facets of a polytope shape, enumerated on first use.
    polytope: OnceLock<Polytope>,
}

impl VelocitySet {
    pub(crate) fn new(analysis: &VelocityAnalysis, hypothesis: Hypothesis, sense: Sense) -> Result<Self> {
        if !hypothesis.is_defined_in(sense) {
            return Err(Error::StrongOnly { hypothesis: hypothesis.to_string() });
        }
        let d = analysis.axes().dim();
        let strong = sense == Sense::Strong;
        let task_map = if strong && hypothesis != Hypothesis::H2cSimple { analysis.combined_jacobian() } else { analysis.task_jacobian() };
        let l_chol = analysis.cholesky_l();
        let mut box_limits = None;
        let mut ellipsoid = None;
        let mut angular_null = None;
        let mut pad_angular = false;
        // T · box(limits): the analysis' shared weak motor box when that is the one asked for (the
        // same matrix as built here).
        let box_zonotope = |map: &DMatrix<f64>, limits: &[f64]| {
            if strong || limits != analysis.motor_limits() {
                Zonotope::from_box(map, limits)
            } else {
                analysis.weak_motor_box().clone()
            }
        };
        // The shape of a box image: a weak zonotope that spans the task space as it is; otherwise its
        // H-representation, sliced at ω = 0 in the strong sense; the program when there are too many
        // facets to enumerate.
        let box_shape = |map: &DMatrix<f64>, limits: &[f64]| -> Result<Shape> {
            let zonotope = box_zonotope(map, limits);
            if zonotope.facet_candidates()? > MAX_FACET_SUBSETS {
                return Ok(Shape::Program);
            }
            if !strong {
                if let Some(lengths) = zonotope.full_task_space_lengths()? {
                    return Ok(Shape::TaskZonotope(zonotope, lengths));
                }
            }
            let halfspaces = zonotope.halfspaces()?;
            Ok(Shape::Polytope(if strong { halfspaces.slice_leading(d)? } else { halfspaces }))
        };
        let shape = match hypothesis {
            Hypothesis::Tmp | Hypothesis::H2a | Hypothesis::H2b => {
                let limits = analysis.box_limits(hypothesis)?;
                let shape = box_shape(&task_map, &limits)?;
                box_limits = Some(limits);
                shape
            }
            Hypothesis::H1a | Hypothesis::H1b => {
                let energy = analysis.ellipsoid_energy(hypothesis)?;
                ellipsoid = Some((l_chol.clone(), energy));
                pad_angular = strong;
                Shape::Ellipsoid(Ellipsoid::from_energy(&task_map, l_chol, energy)?)
            }
            Hypothesis::H2c => {
                let limits = analysis.box_limits(hypothesis)?;
                let energy = analysis.ellipsoid_energy(hypothesis)?;
                let shape = if energy > 0.0 {
                    pad_angular = strong;
                    let zonotope = box_zonotope(&task_map, &limits);
                    Shape::Sum(Box::new(MinkowskiSum::new(
                        ConvexPolytope::Zonotope(zonotope),
                        Ellipsoid::from_energy(&task_map, l_chol, energy)?,
                    )?))
                } else {
                    box_shape(&task_map, &limits)?
                };
                box_limits = Some(limits);
                ellipsoid = Some((l_chol.clone(), energy));
                shape
            }
            Hypothesis::H2cSimple => {
                let limits = analysis.box_limits(hypothesis)?;
                let energy = analysis.ellipsoid_energy(hypothesis)?;
                let j_omega = analysis.angular_jacobian();
                let strong_box = {
                    let zonotope = Zonotope::from_box(&analysis.combined_jacobian(), &limits);
                    if zonotope.facet_candidates()? > MAX_FACET_SUBSETS {
                        None
                    } else {
                        Some(zonotope.halfspaces()?.slice_leading(d)?)
                    }
                };
                let shape = match strong_box {
                    Some(strong_box) if energy > 0.0 => match strong_box.to_polytope() {
                        // A slice through the origin has at least one vertex; none is a defect.
                        Ok(polytope) if polytope.vertices.ncols() == 0 => {
                            return Err(Error::NotConverged {
                                method: crate::error::NumericalMethod::VertexEnumeration,
                                status: crate::error::SolverStatus::NoVertex,
                            })
                        }
                        Ok(polytope) => Shape::Sum(Box::new(MinkowskiSum::new(
                            ConvexPolytope::Vertices(polytope.vertices),
                            strong_ellipsoid(analysis, &j_omega, energy)?,
                        )?)),
                        Err(Error::TooLarge { .. }) => Shape::Program,
                        Err(other) => return Err(other),
                    },
                    Some(strong_box) => Shape::Polytope(strong_box),
                    None => Shape::Program,
                };
                box_limits = Some(limits);
                ellipsoid = Some((l_chol.clone(), energy));
                angular_null = Some(j_omega);
                shape
            }
        };
        Ok(Self {
            hypothesis,
            sense,
            task_dim: d,
            shape,
            pad_angular,
            task_map,
            box_limits,
            ellipsoid,
            angular_null,
            polytope: OnceLock::new(),
        })
    }

    /// The hypothesis.
    pub fn hypothesis(&self) -> Hypothesis {
        self.hypothesis
    }

    /// The sense.
    pub fn sense(&self) -> Sense {
        self.sense
    }

    /// Task dimension d.
    pub fn task_dim(&self) -> usize {
        self.task_dim
    }

    /// The maximum speed along `direction` (normalized here): the radial function
    /// ρ(u) = max { s ≥ 0 : s u ∈ S } [m/s] — not the support function.
    ///
    /// The geometric method of the polytope, ellipsoid and low-dimensional Minkowski-sum sets makes no
    /// heap allocation here (the direction is normalized on the stack; `tests/allocations.rs`).
    pub fn radial_speed(&self, direction: &[f64], method: Method) -> Result<f64> {
        crate::error::ensure_len("direction", direction, self.task_dim)?;
        let mut unit = [0.0; MAX_RAY_DIM];
        normalize_into(direction, &mut unit[..self.task_dim])?;
        self.radial_speed_unit(&unit[..self.task_dim], method)
    }

    /// [`VelocitySet::radial_speed`] along a direction already checked and normalized.
    ///
    /// A radial value of a bounded set is finite and non-negative: anything else is reported as
    /// [`Error::NonFiniteResult`], never returned.
    pub(crate) fn radial_speed_unit(&self, u: &[f64], method: Method) -> Result<f64> {
        let speed = match method {
            Method::Geometric => self.radial_geometric(u)?,
            Method::Exact => self.radial_exact(u)?,
        };
        if speed.is_finite() && speed >= 0.0 {
            Ok(speed)
        } else {
            Err(Error::NonFiniteResult {
                what: format!("the {} {} radial speed ({method} method)", self.sense, self.hypothesis),
                value: speed,
            })
        }
    }

    /// Whether the geometric method of this set solves the linear/cone program (see `Shape::Program`).
    pub fn uses_program(&self) -> bool {
        matches!(self.shape, Shape::Program)
    }

    fn radial_geometric(&self, u: &[f64]) -> Result<f64> {
        // The ray on the stack, padded with ω = 0 for the strong sets in the combined space.
        let len = if self.pad_angular { u.len() + 3 } else { u.len() };
        let mut ray = [0.0; MAX_RAY_DIM];
        ray[..u.len()].copy_from_slice(u);
        let v = DVectorView::from_slice(&ray[..len], len);
        match &self.shape {
            Shape::Polytope(h) => Ok(h.radial(&v)),
            Shape::TaskZonotope(z, lengths) => Ok(z.task_space_radial(lengths, &v)),
            Shape::Ellipsoid(e) => Ok(e.radial(&v)),
            Shape::Sum(s) => s.radial(&v),
            Shape::Program => self.radial_exact(u),
        }
    }

    fn radial_exact(&self, u: &[f64]) -> Result<f64> {
        let u = DVector::from_column_slice(u);
        let v = if self.hypothesis == Hypothesis::H2cSimple { u } else { self.ray_for_task_map(&u) };
        let program = RadialProgram {
            task: &self.task_map,
            box_limits: self.box_limits.as_deref(),
            // An ellipsoid of zero energy is the point 0 and is left out (H2c without springs). H1 sets
            // have no box part, and their energies are non-negative: V_ch ≥ ½ θ̇maxᵀ M θ̇max > 0 and
            // V_f = ‖½ √(2M) θ̇max + √u_S‖² ≥ 0.
            ellipsoid: self.ellipsoid.as_ref().filter(|(_, energy)| *energy > 0.0).map(|(l, e)| (l, *e)),
            null_a: self.angular_null.as_ref(),
            null_b: self.angular_null.as_ref(),
        };
        radial_socp(&program, &v)
    }

    /// The support function h(d) = max { dᵀν : ν ∈ S }: closed form for ellipsoids (‖Bᵀd‖) and sums
    /// (h_P + h_E, support functions add under Minkowski sums), the vertex maximum for polytopes, and
    /// `None` for the strong-sense curved sets, which are slices without a closed-form support function.
    pub fn support(&self, direction: &[f64]) -> Result<Option<f64>> {
        let d = self.checked_direction(direction)?;
        Ok(match &self.shape {
            Shape::Polytope(_) | Shape::TaskZonotope(..) => {
                let polytope =
                    self.polytope()?.ok_or_else(|| Error::Internal { what: "a polytope-shaped set without a polytope".into() })?;
                Some(polytope.vertices.column_iter().map(|v| v.dot(&d)).fold(f64::NEG_INFINITY, f64::max))
            }
            Shape::Ellipsoid(e) if !self.pad_angular => Some(e.support(&d)),
            Shape::Sum(s) if !self.pad_angular => Some(s.support(&d)),
            _ => None,
        })
    }

    /// Vertices and facets of a polytope set (TMP, H2a, H2b, or H2c without spring energy); `None` for
    /// sets with curved boundary.
    pub fn polytope(&self) -> Result<Option<Polytope>> {
        if let Some(p) = self.polytope.get() {
            return Ok(Some(p.clone()));
        }
        let computed = match (&self.shape, &self.box_limits) {
            // A weak box set is a zonotope: its vertices come from the facets directly
            // (`Zonotope::vertices`), and every zonotope facet is irredundant.
            (Shape::Polytope(h), Some(limits)) if self.sense == Sense::Weak => {
                let vertices = Zonotope::from_box(&self.task_map, limits).vertices_with_facets(h)?;
                Polytope { vertices, halfspaces: h.clone() }
            }
            (Shape::Polytope(h), _) => h.to_polytope()?,
            // The same, with the facets of the weak task-space zonotope built here.
            (Shape::TaskZonotope(zonotope, _), _) => {
                let h = zonotope.halfspaces()?;
                Polytope { vertices: zonotope.vertices_with_facets(&h)?, halfspaces: h }
            }
            // A box set (no spring ellipsoid, or one of zero energy) too large to enumerate.
            (Shape::Program, Some(_)) if self.ellipsoid.as_ref().is_none_or(|(_, energy)| *energy == 0.0) => {
                return Err(Error::TooLarge {
                    what: format!("the facet enumeration of the {} {} polytope", self.sense, self.hypothesis),
                    detail: format!(
                        "more than {MAX_FACET_SUBSETS} subsets of {} generators in {} dimensions (its radial speeds come from the linear program)",
                        self.task_map.ncols(),
                        self.task_map.nrows()
                    ),
                })
            }
            _ => return Ok(None),
        };
        Ok(Some(self.polytope.get_or_init(|| computed).clone()))
    }

    /// The direction in the rows of the task map (combined for strong sets other than H2c-simple).
    fn ray_for_task_map(&self, u: &DVector<f64>) -> DVector<f64> {
        pad(u, self.task_map.nrows() - self.task_dim)
    }

    fn checked_direction(&self, direction: &[f64]) -> Result<DVector<f64>> {
        crate::error::ensure_len("direction", direction, self.task_dim)?;
        crate::error::ensure_finite("direction component", direction)?;
        Ok(DVector::from_column_slice(direction))
    }

    pub(crate) fn unit_direction(&self, direction: &[f64]) -> Result<Vec<f64>> {
        crate::error::ensure_len("direction", direction, self.task_dim)?;
        let mut unit = vec![0.0; direction.len()];
        normalize_into(direction, &mut unit)?;
        Ok(unit)
    }
}

/// The longest ray a radial function is taken along: three task axes and three angular rows.
const MAX_RAY_DIM: usize = 6;

fn pad(u: &DVector<f64>, zeros: usize) -> DVector<f64> {
    let mut v = DVector::zeros(u.len() + zeros);
    v.rows_mut(0, u.len()).copy_from(u);
    v
}

/// The strong spring ellipsoid { J_v b : bᵀ M b ≤ 2U, J_ω b = 0 } (paper 000 eq. (7)): with N an
/// orthonormal basis of null(J_ω), b = N y and yᵀ (Nᵀ M N) y ≤ 2U.
fn strong_ellipsoid(analysis: &VelocityAnalysis, j_omega: &DMatrix<f64>, energy: f64) -> Result<Ellipsoid> {
    let null = Subspace::null_space_of(j_omega)?;
    let d = analysis.axes().dim();
    if null.ncols() == 0 {
        return Ellipsoid::new(DMatrix::zeros(d, 0));
    }
    let reduced_mass = null.transpose() * analysis.mass_matrix() * &null;
    let l = reduced_mass.cholesky().ok_or_else(|| Error::SingularMassMatrix { joint: analysis.robot().joints()[0].name.clone() })?.l();
    Ellipsoid::from_energy(&(analysis.task_jacobian() * null), &l, energy)
}
