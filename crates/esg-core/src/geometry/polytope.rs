//! Polytopes: support-mapped (zonotope or vertex list) for distance queries, and the V- and
//! H-representation pair that `esg polytope` prints.

use nalgebra::{DMatrix, DVector};

use super::{Halfspaces, Zonotope};

/// A convex polytope given by a support mapping.
#[derive(Clone, Debug)]
pub enum ConvexPolytope {
    /// A zonotope (box image).
    Zonotope(Zonotope),
    /// The convex hull of the columns (e.g. the vertices of a strong-sense slice).
    Vertices(DMatrix<f64>),
}

impl ConvexPolytope {
    /// Ambient dimension.
    pub fn dim(&self) -> usize {
        match self {
            Self::Zonotope(z) => z.dim(),
            Self::Vertices(v) => v.nrows(),
        }
    }

    /// A point x of the polytope maximizing dᵀx.
    pub fn support_point(&self, d: &DVector<f64>) -> DVector<f64> {
        match self {
            Self::Zonotope(z) => z.support_point(d),
            Self::Vertices(v) => {
                let scores = v.tr_mul(d);
                v.column(scores.argmax().0).into_owned()
            }
        }
    }

    /// Support function h(d) = max dᵀx.
    pub fn support(&self, d: &DVector<f64>) -> f64 {
        match self {
            Self::Zonotope(z) => z.support(d),
            Self::Vertices(v) => (v.tr_mul(d)).max(),
        }
    }

    /// The image under the linear map `w`.
    pub fn linear_image(&self, w: &DMatrix<f64>) -> Self {
        match self {
            Self::Zonotope(z) => Self::Zonotope(Zonotope { generators: w * &z.generators }),
            Self::Vertices(v) => Self::Vertices(w * v),
        }
    }
}

/// A polytope in both representations: vertices, and irredundant facets A x ≤ b with the equalities
/// E x = 0 of its affine hull.
#[derive(Clone, Debug)]
pub struct Polytope {
    /// D×m vertices (columns).
    pub vertices: DMatrix<f64>,
    /// The facets, one per row, and the equalities.
    pub halfspaces: Halfspaces,
}
