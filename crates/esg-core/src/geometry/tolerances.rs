//! The tolerances of the geometry, in one place, each relative to a quantity of known scale.
//!
//! Every decision the geometry makes — is this singular value zero, are these generators independent,
//! does this generator lie in that facet plane — compares numbers whose scale is fixed by construction
//! (unit vectors, orthonormal bases, singular values relative to the largest), never raw magnitudes of
//! the robot data. So the decisions do not depend on units or on the spread of the joint limits, and
//! the error of each is stated next to its constant.

/// Singular values below this fraction of the largest count as zero (rank of a span). Applied to
/// matrices of unit columns, or of columns of the same physical kind; a set thinner than this relative
/// to its size is treated as flat (its radial value across is 0).
pub const RANK: f64 = 1e-9;

/// A Jacobian column shorter than this fraction of the longest is rounding noise (FK carries errors of
/// ~1e-16 of the reach; a real lever arm 1e-11 of the reach is sub-nanometre on any robot).
pub const ZERO_COLUMN: f64 = 1e-11;

/// In task spaces of up to three dimensions, facet normals are cross products computed without
/// cancellation (`accurate_cross`: relative error ~ε whatever the angle between the generators), so
/// any independent pair gives the exact normal; pairs whose unit directions span less than this are
/// dependent up to the rounding of the Jacobian (~1e-15) and define no facet.
pub const INDEPENDENT_VOLUME_EXACT: f64 = 1e-13;

/// Above three dimensions (strong-sense sets, r = d + 3), normals are cofactor determinants with a
/// relative error of ~ε/v for r − 1 unit directions spanning the volume v. Keeping a subset costs an
/// error ~ε/v in a thin facet, dropping it ~v (the facet's width relative to its length): the two
/// balance at v = √ε, and the radial values are then exact to ~1e-8 relative.
pub const INDEPENDENT_VOLUME: f64 = 1.5e-8;

/// A unit generator direction lies in the plane of a unit facet normal c when |cᵀĝ| is at most this
/// (the normals of the ≤ 3-dimensional task spaces, where vertices are computed, are exact to ~ε).
pub const IN_FACET_PLANE: f64 = 1e-12;

/// Two unit facet normals closer than this are the same facet (found from two subsets of coplanar
/// generators).
pub const SAME_NORMAL: f64 = 1e-9;
