//! Names of the velocity sets, the two senses, and the two methods.

use std::fmt;
use std::str::FromStr;

use crate::error::Error;

/// A hypothesis on how motor velocity and spring energy combine into link velocity (paper 000
/// Sec. III), or the rigid robot's translational manipulability polytope.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Hypothesis {
    /// Rigid robot: the motor box |q̇ᵢ| ≤ θ̇maxᵢ (the TMP, Sec. III-A).
    Tmp,
    /// Energy ellipsoid q̇ᵀ M q̇ ≤ 2 V_ch, V_ch = ½ θ̇maxᵀ M θ̇max + U, eq. (4a).
    H1a,
    /// Energy ellipsoid with V_f = V_ch + θ̇maxᵀ √(2M) √u_S, eq. (4b).
    H1b,
    /// Box |q̇ᵢ| ≤ θ̇maxᵢ + √(2Uᵢ/mᵢ), mᵢ the inertia of link i alone about axis i, eq. (9).
    H2a,
    /// As H2a with mᵢ = M_ii(q).
    H2b,
    /// Minkowski sum of the motor box and the spring ellipsoid Δq̇ᵀ M Δq̇ ≤ 2U, eqs. (8), (10).
    H2c,
    /// Strong sense only: strong motor polytope ⊕ strong spring ellipsoid, a subset of strong H2c.
    H2cSimple,
}

impl Hypothesis {
    /// Every hypothesis, in the paper's order.
    pub const ALL: [Hypothesis; 7] =
        [Hypothesis::Tmp, Hypothesis::H1a, Hypothesis::H1b, Hypothesis::H2a, Hypothesis::H2b, Hypothesis::H2c, Hypothesis::H2cSimple];

    /// The name used on the command line and in JSON keys.
    pub fn name(self) -> &'static str {
        match self {
            Hypothesis::Tmp => "tmp",
            Hypothesis::H1a => "h1a",
            Hypothesis::H1b => "h1b",
            Hypothesis::H2a => "h2a",
            Hypothesis::H2b => "h2b",
            Hypothesis::H2c => "h2c",
            Hypothesis::H2cSimple => "h2c-simple",
        }
    }

    /// Whether the set is defined in this sense (H2c-simple only in the strong sense).
    pub fn is_defined_in(self, sense: Sense) -> bool {
        self != Hypothesis::H2cSimple || sense == Sense::Strong
    }

    /// Whether the set needs spring data (all but the rigid TMP).
    pub fn is_elastic(self) -> bool {
        self != Hypothesis::Tmp
    }
}

impl fmt::Display for Hypothesis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl FromStr for Hypothesis {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        Hypothesis::ALL
            .into_iter()
            .find(|h| h.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| Error::UnknownHypothesis { name: s.to_owned() })
    }
}

/// Weak sense: the angular velocity of the TCP is free. Strong sense: it must be zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    /// S = J_v(set).
    Weak,
    /// S = { J_v q̇ : q̇ ∈ set, J_ω q̇ = 0 }.
    Strong,
}

impl Sense {
    /// Both senses.
    pub const ALL: [Sense; 2] = [Sense::Weak, Sense::Strong];

    /// "weak" or "strong".
    pub fn name(self) -> &'static str {
        match self {
            Sense::Weak => "weak",
            Sense::Strong => "strong",
        }
    }
}

impl fmt::Display for Sense {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl Sense {
    /// "weak", "strong", or "both" (the two senses, weak first).
    pub fn parse_senses(s: &str) -> Result<Vec<Sense>, Error> {
        match s.trim().to_ascii_lowercase().as_str() {
            "both" => Ok(Sense::ALL.to_vec()),
            _ => s.parse().map(|sense| vec![sense]).map_err(|_| unknown("sense", s, "weak, strong, both")),
        }
    }
}

impl FromStr for Sense {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        Sense::ALL.into_iter().find(|x| x.name().eq_ignore_ascii_case(s.trim())).ok_or_else(|| unknown("sense", s, "weak, strong"))
    }
}

fn unknown(what: &str, name: &str, expected: &str) -> Error {
    Error::UnknownName { what: what.into(), name: name.into(), expected: expected.into() }
}

/// How radial speeds are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Facets and Cyrus–Beck clipping, closed-form ellipsoids, GJK + Newton for Minkowski sums.
    #[default]
    Geometric,
    /// The second-order cone program, solved by Clarabel.
    Exact,
}

impl Method {
    /// "geometric" or "exact".
    pub fn name(self) -> &'static str {
        match self {
            Method::Geometric => "geometric",
            Method::Exact => "exact",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl FromStr for Method {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        [Method::Geometric, Method::Exact]
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| unknown("method", s, "geometric, exact"))
    }
}
