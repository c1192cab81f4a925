"""Type stubs of ``esg._esg``, the native module (pyo3) behind the ``esg`` package.

Conventions: n is the robot's number of movable joints (``Robot.dof``), N a batch size, d the number
of task axes (``len(axes)``: 3 for "xyz", 2 for "xy", ...). Inputs are array-likes of real numbers
(lists, tuples, numpy arrays of any real dtype and any strides), converted to float64; outputs are
C-ordered float64 arrays. Units: SI (m, rad, s, kg, J).
"""

from os import PathLike
from typing import Dict, List, Literal, Mapping, Optional, Sequence, SupportsIndex, Tuple, TypedDict, Union, final, overload

import numpy as np
import numpy.typing as npt

__all__ = [
    "BODY_REGIONS",
    "EsgError",
    "HYPOTHESES",
    "Joint",
    "Polytope",
    "Robot",
    "__version__",
    "brake",
    "SafetyMap",
    "directions",
    "injury_limit_description",
    "max_speed",
    "path_speed_limits",
    "permissible_speed",
    "reflected_mass",
    "safety_map",
    "velocity_polytope",
    "verify",
]

__version__: str

#: Hypothesis names, in the paper's order: tmp, h1a, h1b, h2a, h2b, h2c, h2c-simple.
HYPOTHESES: List[str]

_FloatArray = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
#: One number for every joint, or one number per joint (length n).
_PerJoint = Union[float, Sequence[float], npt.NDArray[np.floating]]
_HypothesisName = Literal["tmp", "h1a", "h1b", "h2a", "h2b", "h2c", "h2c-simple"]
_SenseName = Literal["weak", "strong"]
_Axes = Literal["xyz", "xy", "xz", "yz", "x", "y", "z"]
_Method = Literal["geometric", "exact"]

class _ForwardDynamicsDerivatives(TypedDict):
    """What :meth:`Robot.forward_dynamics_derivatives` returns (a plain ``dict`` at run time)."""

    qdd: _FloatArray
    d_q: _FloatArray
    d_qd: _FloatArray
    d_tau: _FloatArray

class _OcpTrajectory(TypedDict):
    """The trajectory of one optimal-control solve at its N + 1 shooting nodes (a plain ``dict``)."""

    t: _FloatArray
    theta: _FloatArray
    q: _FloatArray
    qd: _FloatArray
    w: _FloatArray

class _OcpSolve(TypedDict):
    """One optimal-control solve of :func:`verify` (a plain ``dict`` at run time)."""

    direction: int
    speed: Optional[float]
    status: Literal[
        "converged",
        "below_rigid",
        "iteration_limit",
        "time_limit",
        "locally_infeasible",
        "line_search_failed",
        "qp_failed",
        "diverged",
    ]
    iterations: int
    seconds: float
    final_time: Optional[float]
    substeps: int
    max_deflection: Optional[float]
    max_deflection_ratio: Optional[float]
    discretization_error: Optional[float]
    trajectory: _OcpTrajectory

class _Mape(TypedDict):
    """The MAPE of one hypothesis against the converged optimal-control speeds (a plain ``dict``)."""

    percent: Optional[float]
    directions: int
    overestimates: int
    zero_speed: int

class _OcpSettings(TypedDict):
    """The numerical settings a :func:`verify` call used (a plain ``dict`` at run time)."""

    intervals: int
    substeps: int
    regularization: float
    time_weight: float
    max_time: float
    max_iterations: int
    cold_starts: bool
    check_points: Literal["intervals", "points"]

class _Verification(TypedDict):
    """What :func:`verify` returns (a plain ``dict`` at run time), the layout of ``esg verify``'s JSON."""

    directions: _FloatArray
    settings: _OcpSettings
    solves: Dict[str, List[_OcpSolve]]
    speeds: Dict[str, Dict[str, _FloatArray]]
    mape: Dict[str, Dict[str, _Mape]]

class EsgError(Exception):
    """An error reported by esg-core (bad URDF, unknown link, missing velocity limit, non-finite
    value, unknown hypothesis, ...). ``str(error)`` is the esg-core message, the line the ``esg``
    command line prints."""

@final
class Robot:
    """The serial chain of revolute, continuous and prismatic joints from a base link to a TCP link,
    loaded from URDF: fixed joints merged, branches off the chain (e.g. gripper fingers) frozen at zero
    and lumped into the chain link they hang on. Meshes are never opened by the chain; the robot keeps
    the URDF text (and the file's directory) for the self-collision check of :func:`safety_map`.

    Kinematics and dynamics accept one configuration ``q`` of shape (n,) or a batch of shape (N, n);
    a batch returns the results stacked along a leading axis of length N and is computed with the
    GIL released. A ``q`` whose last axis is not n raises ``ValueError``; a non-finite entry, or one
    outside the magnitudes esg supports, raises ``EsgError``. A result that is not finite (finite
    inputs whose products overflow double precision, e.g. ``coriolis`` with q̇ = 1e200) raises
    ``EsgError`` naming the function, the inputs and, in a batch, the row.
    """

    @staticmethod
    def from_urdf(
        path: Union[str, "PathLike[str]"],
        tcp: Optional[str] = None,
        base: Optional[str] = None,
        tcp_offset: Optional[_ArrayLike] = None,
    ) -> "Robot":
        """Loads the chain from a URDF file.

        tcp: TCP link (default: the single leaf link below the base; ``EsgError`` if there are
        several). base: base link (default: the URDF root); every pose and Jacobian is expressed in
        its frame. tcp_offset: (3,) TCP point in the TCP link frame [m] (default: the link origin).
        """
    @staticmethod
    def from_urdf_string(
        text: str,
        tcp: Optional[str] = None,
        base: Optional[str] = None,
        tcp_offset: Optional[_ArrayLike] = None,
    ) -> "Robot":
        """Loads the chain from URDF text (same options as :meth:`from_urdf`). Having no file, the
        self-collision check of :func:`safety_map` resolves only absolute and ``package://`` mesh
        paths of its collision geometry."""
    def __eq__(self, other: object) -> bool:
        """Same URDF text, same resolved chain (base link, TCP link, TCP offset) and same URDF
        directory."""
    def __hash__(self) -> int: ...
    def __reduce__(self) -> Tuple[object, Tuple[object, ...]]:
        """Pickling: the URDF text, the chain options and the file's directory (the file is not read
        again), so ``pickle.loads(pickle.dumps(robot)) == robot``."""
    @property
    def name(self) -> str:
        """Robot name from the URDF."""
    @property
    def dof(self) -> int:
        """Number of movable joints n."""
    @property
    def joint_names(self) -> List[str]:
        """The n movable joint names, base to TCP."""
    @property
    def joint_types(self) -> List[str]:
        """The n joint types ("revolute", "continuous", "prismatic"), base to TCP."""
    @property
    def base_link(self) -> str:
        """Base link name."""
    @property
    def tcp_link(self) -> str:
        """TCP link name."""
    @property
    def tcp_offset(self) -> _FloatArray:
        """(3,) TCP point in the TCP link frame [m]."""
    @property
    def motor_velocity_limits(self) -> _FloatArray:
        """(n,) motor velocity limits θ̇max from the URDF ``<limit velocity>`` [rad/s or m/s].
        Raises ``EsgError`` when a joint has none (a velocity of 0 counts as none)."""
    @property
    def position_limits(self) -> _FloatArray:
        """(n, 2) joint position limits, rows (lower, upper); (-inf, inf) for joints without
        limits (continuous joints, or a URDF limit with lower >= upper)."""
    def fk(self, q: _ArrayLike) -> _FloatArray:
        """TCP pose in the base frame as a homogeneous matrix (TCP link orientation, translation at
        the TCP point). q: (n,) → (4, 4); q: (N, n) → (N, 4, 4)."""
    def jacobian(self, q: _ArrayLike) -> _FloatArray:
        """Geometric Jacobian J = [J_v; J_ω] of the TCP point, in the base frame, translational rows
        first (Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian). q: (n,) → (6, n); q: (N, n) →
        (N, 6, n)."""
    def mass_matrix(self, q: _ArrayLike) -> _FloatArray:
        """Joint-space mass matrix M(q) (composite rigid body algorithm), symmetric positive
        definite. q: (n,) → (n, n); q: (N, n) → (N, n, n)."""
    def coriolis(self, q: _ArrayLike, qd: _ArrayLike) -> _FloatArray:
        """Coriolis and centrifugal torques C(q, q̇) q̇ (recursive Newton–Euler, zero gravity,
        q̈ = 0). q, qd: (n,) → (n,); q, qd: (N, n) → (N, n). q and qd must have the same shape."""
    def jacobian_derivatives(self, q: _ArrayLike) -> _FloatArray:
        """∂J/∂q, exact to rounding (forward-mode dual numbers through :meth:`jacobian`): ``[k]`` is
        the (6, n) matrix ∂J/∂q_k, so ``[k, r, i]`` = ∂J_ri/∂q_k. q: (n,) → (n, 6, n); q: (N, n) →
        (N, n, 6, n). Computed with the GIL released."""
    def mass_matrix_derivatives(self, q: _ArrayLike) -> _FloatArray:
        """∂M/∂q, exact to rounding (forward-mode dual numbers through :meth:`mass_matrix`): ``[k]``
        is the symmetric (n, n) matrix ∂M/∂q_k, so ``[k, i, j]`` = ∂M_ij/∂q_k. q: (n,) → (n, n, n);
        q: (N, n) → (N, n, n, n). Computed with the GIL released."""
    def forward_dynamics_derivatives(self, q: _ArrayLike, qd: _ArrayLike, tau: _ArrayLike) -> _ForwardDynamicsDerivatives:
        """Forward dynamics q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇) (zero gravity) and its Jacobians, exact to
        rounding (forward-mode dual numbers through the whole computation, Cholesky solve included):
        ``{"qdd": (n,), "d_q": ∂q̈/∂q, "d_qd": ∂q̈/∂q̇, "d_tau": ∂q̈/∂τ = M⁻¹}``, each Jacobian
        (n, n) with ``[i, k]`` = ∂q̈_i/∂x_k. q, qd, tau of one shape, (n,) or (N, n) (every array then
        gains a leading axis N). A non-finite qd or tau raises ``EsgError``, a mass matrix that is
        not positive definite too. Computed with the GIL released."""

@final
class Polytope:
    """A convex polytope in task coordinates, in both representations:
    { v : A v ≤ b, E v = 0 } = conv(vertices)."""

    @property
    def vertices(self) -> _FloatArray:
        """(m, d) vertices, one per row."""
    @property
    def A(self) -> _FloatArray:
        """(k, d) unit facet normals (irredundant), one per row."""
    @property
    def b(self) -> _FloatArray:
        """(k,) facet offsets, all positive (the origin is inside)."""
    @property
    def E(self) -> _FloatArray:
        """(e, d) orthonormal rows with E v = 0 on the set; e = 0 unless the polytope is flat
        (e.g. a planar robot with axes "xyz")."""

@overload
def max_speed(
    robot: Robot,
    q: _ArrayLike,
    directions: Union[_ArrayLike, int],
    hypothesis: _HypothesisName = "h2c",
    sense: _SenseName = "weak",
    motor_velocity: Optional[_PerJoint] = None,
    energy: Optional[_PerJoint] = None,
    stiffness: Optional[_PerJoint] = None,
    phi_max: Optional[_PerJoint] = None,
    axes: _Axes = "xyz",
    method: _Method = "geometric",
) -> _FloatArray:
    """Maximum TCP speed [m/s] along each direction: the radial function
    ρ(u) = max{ s ≥ 0 : s·u ∈ S } of the velocity set S (not the support function).

    q: (n,) joint positions [rad or m], or (M, n) configurations (one analysis moved along the rows,
    its storage reused; a row esg refuses raises ``EsgError`` naming it). directions: (N, d) array, one direction per row (normalized
    here; a zero row raises ``EsgError``), or an int N for N evenly spread directions (those of
    :func:`directions`; N in 1..1000000, a negative N raises ``ValueError``, 0 or more than 1000000
    ``EsgError``). hypothesis: one of ``HYPOTHESES``, or "all". sense: "weak" (TCP angular
    velocity free), "strong" (angular velocity zero), or "both". motor_velocity: overrides the URDF
    velocity limits. Springs (needed by every hypothesis but "tmp"): energy U_i [J], or stiffness K_i
    with maximum deflection phi_max_i (U_i = ½ K_i φmax_i²); each one number for every joint or one
    per joint. axes: the translational task rows. method: "geometric" (facets and clipping, closed
    forms, GJK) or "exact" (second-order cone program, Clarabel).

    Returns an (N,) array (an (M, N) array for (M, n) configurations) for one hypothesis in one
    sense. With hypothesis="all" or sense="both",
    returns ``{sense: {hypothesis: (N,) array}}`` keyed like the ``speeds`` object of
    ``esg max-vel --format json`` ("weak"/"strong"; "h2c-simple" only under "strong").
    """
@overload
def max_speed(
    robot: Robot,
    q: _ArrayLike,
    directions: Union[_ArrayLike, int],
    hypothesis: Literal["all"],
    sense: Literal["weak", "strong", "both"] = "weak",
    motor_velocity: Optional[_PerJoint] = None,
    energy: Optional[_PerJoint] = None,
    stiffness: Optional[_PerJoint] = None,
    phi_max: Optional[_PerJoint] = None,
    axes: _Axes = "xyz",
    method: _Method = "geometric",
) -> Dict[str, Dict[str, _FloatArray]]: ...
@overload
def max_speed(
    robot: Robot,
    q: _ArrayLike,
    directions: Union[_ArrayLike, int],
    hypothesis: Union[Literal["all"], _HypothesisName] = "h2c",
    *,
    sense: Literal["both"],
    motor_velocity: Optional[_PerJoint] = None,
    energy: Optional[_PerJoint] = None,
    stiffness: Optional[_PerJoint] = None,
    phi_max: Optional[_PerJoint] = None,
    axes: _Axes = "xyz",
    method: _Method = "geometric",
) -> Dict[str, Dict[str, _FloatArray]]: ...
@overload
def max_speed(
    robot: Robot,
    q: _ArrayLike,
    directions: Union[_ArrayLike, int],
    hypothesis: str = "h2c",
    sense: str = "weak",
    motor_velocity: Optional[_PerJoint] = None,
    energy: Optional[_PerJoint] = None,
    stiffness: Optional[_PerJoint] = None,
    phi_max: Optional[_PerJoint] = None,
    axes: str = "xyz",
    method: str = "geometric",
) -> Union[_FloatArray, Dict[str, Dict[str, _FloatArray]]]: ...

def velocity_polytope(
    robot: Robot,
    q: _ArrayLike,
    sense: _SenseName = "weak",
    axes: _Axes = "xyz",
    motor_velocity: Optional[_PerJoint] = None,
) -> Polytope:
    """The rigid robot's velocity polytope (TMP) in task coordinates: J_v · { |q̇_i| ≤ θ̇max_i }
    (weak sense), or its slice { J_v q̇ : |q̇_i| ≤ θ̇max_i, J_ω q̇ = 0 } (strong sense).
    q: (n,); motor_velocity: overrides the URDF limits (one number or one per joint)."""

def path_speed_limits(
    robot: Robot,
    path: _ArrayLike,
    hypothesis: str = "all",
    sense: str = "both",
    motor_velocity: Optional[_PerJoint] = None,
    energy: Optional[_PerJoint] = None,
    stiffness: Optional[_PerJoint] = None,
    phi_max: Optional[_PerJoint] = None,
    axes: str = "xyz",
) -> Dict[str, object]:
    """Speed limits along a joint-space path: for each row of ``path`` ((N, n) joint positions), the
    unit TCP tangent in the task axes (central differences of the TCP positions, one-sided at the
    ends) and the maximum speed [m/s] along it of each requested set — ``esg path-speed``.

    hypothesis: "all", one of ``HYPOTHESES``, or a comma-separated list. sense: "weak", "strong" or
    "both". Springs and motor limits as in :func:`max_speed`. Returns ``{"tangent": (N, d) array,
    "status": [str] * N, "speeds": {sense: {hypothesis: (N,) array}}}``; where the TCP does not move
    (status "stationary: ...") or the analysis failed (status "failed: ..."), the tangent and the
    speeds are NaN. A row with the wrong length or a NaN raises ``EsgError`` naming the row."""

def brake(
    robot: Robot,
    q: _ArrayLike,
    qd: _ArrayLike,
    stiffness: _PerJoint,
    phi_max: _PerJoint,
    *,
    theta: Optional[_ArrayLike] = None,
    motor_velocity: Optional[_PerJoint] = None,
    damping_ratio: Optional[float] = None,
    damping: Optional[_PerJoint] = None,
    dt: float = 1e-3,
    max_time: float = 5.0,
) -> Dict[str, object]:
    """Near-time-optimal braking of the elastic-joint robot from (q, qd) with θ = q (springs relaxed)
    unless ``theta`` is given (paper 001 Sec. IV) — ``esg brake``: decoupling at every control step of
    ``dt`` seconds, Algorithm 1, the 1-DOF time-optimal law per mode, simulated on the full dynamics;
    and the same robot with the motors held still. SI units (rad, rad/s). ``damping_ratio``: stiffness-
    proportional damping with the fastest mode at that ratio; ``damping``: coefficients D_i (not
    proportional damping is only partly decoupled). Returns ``{"status": "stopped" | "time_limit" |
    "not_brakable", "braking_time", "holding_time" (None if not stopped within max_time),
    "holding_status", "max_deflection", "max_deflection_ratio", "max_motor_velocity",
    "max_motor_velocity_ratio", "trajectory": {"t": (T,), "q", "qd", "theta", "theta_dot": (T, n)}}``."""

def verify(
    robot: Robot,
    q: _ArrayLike,
    directions: Union[_ArrayLike, int],
    *,
    stiffness: _PerJoint,
    phi_max: _PerJoint,
    sense: Literal["weak", "strong", "both"] = "both",
    hypothesis: str = "all",
    motor_velocity: Optional[_PerJoint] = None,
    axes: str = "xyz",
    intervals: int = 40,
    substeps: Optional[int] = None,
    regularization: float = 0.1,
    time_weight: float = 1e-3,
    max_time: float = 3.0,
    max_iterations: int = 1000,
    cold_starts: bool = False,
    check_points: Literal["intervals", "points"] = "intervals",
    journal: Optional[Union[str, "PathLike[str]"]] = None,
) -> _Verification:
    """Verifies the speed hypotheses by optimal control (paper 000 Sec. IV) — ``esg verify``: per sense
    and direction u the largest TCP speed the undamped elastic-joint robot reaches along u, starting at
    rest in equilibrium at ``q`` and returning to ``q`` at the final time t_f (direct multiple shooting,
    RK4, SQP with Clarabel QPs; per sense two warm-started sweeps over the directions, in parallel, the
    better solve kept), beside the hypotheses' radial speeds at the same directions and their mean
    absolute percentage error (MAPE) against the converged OC speeds. The objective
    −uᵀJ_v q̇(t_f) + ε t_f + ∫ ½ r |w|² dt depends on ``regularization`` r and ``time_weight`` ε: report
    them with every figure. Computed with the GIL released; each solve takes from milliseconds (one
    joint) to seconds (the 3R).

    q: (n,). directions: (D, d) (one unit or non-unit direction per row), one direction (d,), or an
    int D for esg's D evenly spread directions (:func:`directions`); d = ``len(axes)``. stiffness K and
    phi_max φmax: one number or one per joint (linear springs). motor_velocity: overrides the URDF
    limits. hypothesis: "all", one of ``HYPOTHESES`` or a comma-separated list. intervals N: shooting
    intervals (2..10000); substeps: RK4 steps per interval (default 6; raised when the discretization
    error needs it, to the count RK4's rate predicts, at most 4×); max_time: the bound T_max on t_f (s); max_iterations: the SQP iteration limit of
    each solve (a solve that reaches it has the status "iteration_limit" and no speed); cold_starts:
    also solve every direction from the pumping guess alone and keep the best of three (about 1.5× the
    time; for a few directions on a sphere, whose neighbours are too far apart to be good warm starts);
    check_points: where a solve broke the deflection bound between the nodes, impose it again at every
    sub-step of those intervals ("intervals") or only at the violated points and those within 2 % of
    the bound ("points": far smaller QPs on 7-DOF arms, but more rounds and other local optima on some
    directions; ``esg verify --check-points``); journal: a file (JSON lines) to which every finished solve of the chains is appended; if it
    already holds solves of the same verification (robot, q, springs, limits, axes, senses,
    directions, settings) they are not solved again — a sweep stopped part-way resumes where it
    stopped, with the result of one that was not (``esg verify --journal``); a journal of another
    verification, or a line of it that does not parse, raises ``EsgError``.

    Returns ``{"directions": (D, d) unit directions, "settings": {"intervals", "substeps",
    "regularization", "time_weight", "max_time", "max_iterations", "cold_starts", "check_points"}, "solves": {sense: [one dict per direction:
    "direction" (its row), "speed" (m/s), "status", "iterations" (SQP), "qp_solves", "qp_iterations"
    (KKT factorizations, summed over the QPs: Clarabel's iterations and the dual active-set method's
    factorizations from a predicted active set), "qp_active_set_solves" (QPs answered from the
    predicted active set without Clarabel), "feasibility_projections" (SQP iterations that projected a
    nearly optimal iterate onto its linearized constraints), "seconds", "final_time" (s),
    "substeps", "max_deflection", "max_deflection_ratio", "discretization_error", "trajectory": {"t":
    (N+1,), "theta", "q", "qd": (N+1, n), "w": (N, n)}]}, "speeds": {sense: {hypothesis: (D,)}},
    "mape": {sense: {hypothesis: {"percent", "directions", "overestimates", "zero_speed"}}}}`` — the layout of
    ``esg verify --format json`` plus the trajectories. "speed", "final_time", the deflections and
    "discretization_error" are None unless "status" is "converged"; the trajectory is then the last
    iterate's (a diagnostic). "percent" averages over the directions whose solve converged to a non-zero
    speed (None if there are none; "zero_speed" counts the converged ones left out because their OC
    speed is zero, at most 1e-9 of the largest OC speed or of the problem's speed unit sum_j |J_v e_j| motor_velocity_j); "overestimates" counts those where the hypothesis is above the OC speed. A zero or
    non-finite direction, invalid springs or limits, or a setting out of range raise ``EsgError``; a
    direction with the wrong number of components or a negative count ``ValueError``."""

def directions(dim: SupportsIndex, count: SupportsIndex) -> _FloatArray:
    """(count, dim) evenly spread unit directions: for dim 2, u_k = (cos 2πk/N, sin 2πk/N); for dim
    3, the Fibonacci sphere; for dim 1, alternately +1 and -1.

    dim: 1, 2 or 3 (else ``ValueError``). count: 1 to 1000000 (``esg_core::MAX_DIRECTIONS``); a
    negative count raises ``ValueError``, 0 or a larger one (any Python int) ``EsgError``. Both accept
    NumPy integers; floats raise ``TypeError``."""

@final
class Joint:
    """One visco-elastic joint of paper 001 (Mansfeld & Haddadin, IROS 2014): a link of inertia M on a
    spring of stiffness K with damping, deflection |φ| ≤ φmax, driven by a motor that is a velocity
    source |θ̇| ≤ u_max. States are [q̇, φ] (rad/s, rad). Invalid parameters (not finite, not positive,
    damping ratio outside [0, 1)) raise ``EsgError``; both ``damping_ratio`` and ``damping`` raise
    ``ValueError``."""

    def __new__(
        cls,
        inertia: float,
        stiffness: float,
        phi_max: float,
        motor_velocity: float,
        *,
        damping_ratio: Optional[float] = None,
        damping: Optional[float] = None,
    ) -> "Joint": ...
    @property
    def inertia(self) -> float: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def damping_ratio(self) -> float:
        """D = D_J / (2√(K M))."""
    @property
    def damping(self) -> float:
        """The damping coefficient D_J [Nms/rad]."""
    @property
    def phi_max(self) -> float: ...
    @property
    def motor_velocity(self) -> float: ...
    @property
    def omega(self) -> float:
        """ω = √(K/M)."""
    @property
    def omega_d(self) -> float:
        """ω_d = ω√(1 − D²)."""
    @property
    def sqrt_esl(self) -> float:
        """√e_SL = ω φmax / u_max."""
    @property
    def max_speed(self) -> float:
        """The maximum link speed from rest: the smaller of (19) and (22)."""
    @property
    def max_speed_bound(self) -> str:
        """"limit_cycle" (19) or "deflection" (22): which one binds."""
    @property
    def max_speed_limit_cycle(self) -> Optional[float]:
        """The bang-bang limit cycle's peak speed (19); None for D = 0."""
    @property
    def max_speed_deflection(self) -> float:
        """The deflection-bounded maximum speed (22)."""
    @property
    def deflection_at_max_speed(self) -> float:
        """The deflection where the maximum speed is reached (24)."""
    @property
    def reaching_case(self) -> str:
        """"r1", "r2" or "r3"."""
    @property
    def braking_case(self) -> str:
        """"b1" or "b2"."""
    @property
    def region(self) -> str:
        """The design region of paper 001 Fig. 10, "I" … "VIII"."""
    def is_reachable(self, x: Sequence[float]) -> bool:
        """Whether the state [q̇, φ] can be reached from rest."""
    def is_brakable(self, x: Sequence[float]) -> bool:
        """Whether the state [q̇, φ] can be braked to rest."""
    def min_time_to_reach(self, x: Sequence[float]) -> Optional[float]:
        """The minimum time [s] from rest to x; None if x is not reachable."""
    def min_time_to_brake(self, x: Sequence[float]) -> Optional[float]:
        """The minimum time [s] from x to rest; None if x is not brakable."""
    def braking_control(self, x: Sequence[float]) -> float:
        """The time-optimal motor velocity u = θ̇ at x that brakes the joint to rest."""
    def reachable_boundary(self, n_points: int = 400) -> _FloatArray:
        """The boundary of the reachable set: an (n, 2) array of [q̇, φ], a closed polyline."""
    def brakable_boundary(self, n_points: int = 400) -> _FloatArray:
        """The boundary of the brakable set: an (n, 2) array of [q̇, φ], a closed polyline."""

# --- Safety Map (DESIGN.md §5) --------------------------------------------------------------------

#: The ISO/TS 15066:2016 Annex A body regions, head to foot (values of ``body_region=``).
BODY_REGIONS: List[str]

_PathLike = Union[str, "PathLike[str]"]
_BodyRegionName = Literal[
    "skull-forehead",
    "face",
    "neck",
    "back-shoulders",
    "chest",
    "abdomen",
    "pelvis",
    "upper-arm",
    "lower-arm",
    "hand",
    "thigh",
    "lower-leg",
]

def reflected_mass(
    robot: Robot,
    q: _ArrayLike,
    u: _ArrayLike,
    rotor_inertia: Optional[_PerJoint] = None,
) -> Tuple[Union[float, _FloatArray], Union[float, _FloatArray]]:
    """The reflected mass [kg] of the TCP along directions u, m_u = 1 / (uᵀ J_v M⁻¹ J_vᵀ u)
    (Khatib's operational-space inertia seen along u; J_v the TCP's translational Jacobian, base
    frame), as ``(elastic, rigid)``: the elastic robot's with the link-side M(q), the rigid
    counterpart's with M(q) + diag(rotor_inertia). ``inf`` where the TCP cannot move along u.

    q: (n,) or (N, n) joint positions. u: one direction (3,) or a stack (D, 3), base frame, any
    non-zero length (normalized here). rotor_inertia: B_i·r_i² [kg m²] (rotor inertia times squared
    gear ratio; a mass [kg] for a prismatic joint), ``None`` for zero, one number for every joint or
    one per joint; non-negative.

    Shapes follow the inputs, like :meth:`Robot.fk`: a 2-D q adds a leading axis N, a 2-D u an axis
    D: (N, D), (N,), (D,), or a ``float`` for one q and one u. A wrong length raises ``ValueError``;
    a non-finite q, a zero or non-finite direction or a negative rotor inertia raises ``EsgError``.
    """

def permissible_speed(
    mass: _ArrayLike,
    *,
    body_region: Optional[Union[_BodyRegionName, str]] = None,
    chest_model: Optional[_PathLike] = None,
    threshold: Optional[Union[_PathLike, _ArrayLike]] = None,
) -> Union[float, _FloatArray]:
    """The highest permissible impact speed [m/s] for a robot of reflected mass ``mass`` [kg]
    (any shape; ``inf`` allowed), under an injury limit — the threshold curve a Safety Map is judged
    by. Same shape as ``mass`` (a ``float`` for a number); NaN where the limit has no answer (a
    threshold table outside its mass range).

    At most one limit: body_region, one of ``BODY_REGIONS`` (ISO/TS 15066:2016 Annex A transient
    contact, v = F_T / sqrt(μ K), F_T = 2 F, μ = (1/m_H + 1/m_R)⁻¹; 0 for the head, where transient
    contact is not permitted); chest_model, a TOML file of chest-model parameters (the threshold
    speed of its Compression Criterion, tabulated); threshold, a CSV file ``mass,speed`` with a
    header or an (M, 2) array of (mass [kg], speed [m/s]) rows, log–log interpolated. Default:
    Lobdell's chest model with the 22 mm Compression Criterion (paper 000 Fig. 7).

    A mass that is NaN or below 1e-6 kg raises ``EsgError``.
    """

def injury_limit_description(
    *,
    body_region: Optional[Union[_BodyRegionName, str]] = None,
    chest_model: Optional[_PathLike] = None,
    threshold: Optional[Union[_PathLike, _ArrayLike]] = None,
) -> str:
    """The one-line description of the injury limit of these arguments (as
    :func:`permissible_speed` takes them), the ``limit`` of a :class:`SafetyMap`."""

class _SafetyMapRanges(TypedDict):
    """:attr:`SafetyMap.ranges` (a plain ``dict``): per quantity a (D, 2) array of [min, max] over
    the configurations, one row per direction (NaN when the map is empty) — the regions paper 000
    Fig. 7 draws."""

    elastic_mass: _FloatArray
    elastic_speed: _FloatArray
    rigid_mass: _FloatArray
    rigid_speed: _FloatArray

_IntArray = npt.NDArray[np.int64]
_BoolArray = npt.NDArray[np.bool_]

@final
class SafetyMap:
    """The Safety Map of a workspace box, as :func:`safety_map` returns it. C is the number of
    configurations of the map (those found in the box, without the self-colliding ones unless
    ``keep_colliding=True``), D the number of directions, n the robot's joints, G the grid points.
    Pair arrays are (C, D): row c is configuration ``q[c]``, column k is direction
    ``directions[k]``."""

    @property
    def q(self) -> _FloatArray:
        """(C, n) joint positions, within the joint limits."""
    @property
    def tcp(self) -> _FloatArray:
        """(C, 3) TCP positions [m], base frame (all in the box)."""
    @property
    def grid_point(self) -> _IntArray:
        """(C,) the index into ``grid_points`` each configuration was solved for; -1 for
        joint-space sampling."""
    @property
    def self_collision(self) -> _BoolArray:
        """(C,) whether the configuration is in self-collision (all False unless
        ``keep_colliding=True``)."""
    @property
    def collision_pairs(self) -> List[Optional[Tuple[str, str]]]:
        """Per configuration the first pair of links found in collision, or None."""
    @property
    def elastic_mass(self) -> _FloatArray:
        """(C, D) reflected mass of the elastic robot [kg] (link-side M); inf where the TCP cannot
        move along the direction."""
    @property
    def elastic_speed(self) -> _FloatArray:
        """(C, D) maximum speed of the elastic robot [m/s] (the hypothesis and sense of the map)."""
    @property
    def rigid_mass(self) -> _FloatArray:
        """(C, D) reflected mass of the rigid counterpart [kg] (M + diag(rotor_inertia))."""
    @property
    def rigid_speed(self) -> _FloatArray:
        """(C, D) maximum speed of the rigid counterpart [m/s] (TMP, same sense and motors)."""
    @property
    def elastic_limit(self) -> _FloatArray:
        """(C, D) permissible speed at ``elastic_mass`` [m/s]; NaN where the limit has no answer."""
    @property
    def rigid_limit(self) -> _FloatArray:
        """(C, D) permissible speed at ``rigid_mass`` [m/s]; NaN where the limit has no answer."""
    @property
    def elastic_above(self) -> _BoolArray:
        """(C, D) ``elastic_speed > elastic_limit`` (False where the limit is NaN)."""
    @property
    def rigid_above(self) -> _BoolArray:
        """(C, D) ``rigid_speed > rigid_limit`` (False where the limit is NaN)."""
    @property
    def elastic_fraction_above(self) -> _FloatArray:
        """(D,) fraction of the assessed elastic pairs above the limit, per direction; NaN when
        none was assessed."""
    @property
    def rigid_fraction_above(self) -> _FloatArray:
        """(D,) fraction of the assessed rigid pairs above the limit; NaN when none was assessed."""
    @property
    def elastic_assessed(self) -> _IntArray:
        """(D,) elastic pairs the limit answers for (the denominators of the fractions)."""
    @property
    def rigid_assessed(self) -> _IntArray:
        """(D,) rigid pairs the limit answers for."""
    @property
    def ranges(self) -> _SafetyMapRanges:
        """Per quantity a (D, 2) array of [min, max] per direction."""
    @property
    def directions(self) -> _FloatArray:
        """(D, 3) unit directions, base frame."""
    @property
    def labels(self) -> List[str]:
        """D labels: "+x", "-x", ... for the axes, else the components as given."""
    @property
    def limit(self) -> str:
        """The injury limit, described (model, parameters and their source, formula)."""
    @property
    def hypothesis(self) -> str:
        """The elastic robot's hypothesis."""
    @property
    def sense(self) -> str:
        """The sense of both robots' speeds."""
    @property
    def box_center(self) -> _FloatArray:
        """(3,) centre of the box [m]."""
    @property
    def box_size(self) -> _FloatArray:
        """(3,) edge lengths of the box [m]."""
    @property
    def sampling(self) -> Literal["grid", "samples"]:
        """How the configurations were found: IK toward a grid, or joint-space samples."""
    @property
    def grid_points(self) -> _FloatArray:
        """(G, 3) the grid points, x fastest (G = grid³; (0, 3) for joint-space sampling)."""
    @property
    def found_per_grid_point(self) -> _IntArray:
        """(G,) distinct configurations found per grid point, before the self-collision check."""
    @property
    def attempts(self) -> int:
        """IK solves run (G × seeds) or samples drawn."""
    @property
    def found(self) -> int:
        """Configurations found in the box, self-colliding ones included."""
    @property
    def colliding(self) -> int:
        """Configurations found in self-collision (left out of the map unless keep_colliding)."""
    @property
    def self_collision_checked(self) -> bool:
        """Whether self-collision was checked. False with ``self_collision=False``, or when the
        URDF gives no pair of non-adjacent links with collision geometry (``collision_note``
        says which)."""
    @property
    def checked_links(self) -> List[str]:
        """The links whose collision geometry was checked."""
    @property
    def unchecked(self) -> List[Tuple[str, int, str]]:
        """Collision elements that could not be checked: (link, element index, reason), e.g. a mesh
        file not found or a mesh format other than STL."""
    @property
    def collision_note(self) -> Optional[str]:
        """Why self-collision was not checked, or None."""

def safety_map(
    robot: Robot,
    box_center: _ArrayLike,
    box_size: _ArrayLike,
    *,
    grid: Optional[int] = None,
    seeds: Optional[int] = None,
    samples: Optional[int] = None,
    seed: int = 0,
    motor_velocity: Optional[_PerJoint] = None,
    energy: Optional[_PerJoint] = None,
    stiffness: Optional[_PerJoint] = None,
    phi_max: Optional[_PerJoint] = None,
    rotor_inertia: Optional[_PerJoint] = None,
    directions: Optional[_ArrayLike] = None,
    hypothesis: Union[_HypothesisName, str] = "h2c",
    sense: Union[_SenseName, str] = "weak",
    method: Union[_Method, str] = "geometric",
    body_region: Optional[Union[_BodyRegionName, str]] = None,
    chest_model: Optional[_PathLike] = None,
    threshold: Optional[Union[_PathLike, _ArrayLike]] = None,
    keep_colliding: bool = False,
    self_collision: bool = True,
    srdf: Optional[Union[_PathLike, Sequence[_PathLike]]] = None,
    package_dirs: Optional[Union[_PathLike, Sequence[_PathLike], Mapping[str, _PathLike]]] = None,
    collision_margin: float = 0.0,
) -> SafetyMap:
    """The Safety Map of an axis-aligned box of the workspace (paper 000 Sec. V): for every
    configuration that puts the TCP in the box and every direction u, the pair (reflected mass,
    maximum speed) of the elastic robot (``hypothesis`` in ``sense``) and of its rigid counterpart
    (TMP, same motors, rotor inertia added to M), judged by a human injury limit. The computation
    (IK, self-collision, velocity sets) runs in parallel with the GIL released.

    box_center, box_size: (3,) centre and edge lengths [m], base frame (sizes positive); box_size may be one
        number (a cube).
    Configurations: ``grid`` (default 5) points per axis, IK toward the grid³ cell centres from
    ``seeds`` (default 4) random starts each, distinct solutions kept; or ``samples`` uniform
    joint-space samples kept when the TCP is in the box (not both). ``seed`` makes it reproducible.
    motor_velocity, energy / stiffness + phi_max: as :func:`max_speed` (springs are needed by every
    elastic hypothesis). rotor_inertia: as :func:`reflected_mass`. directions: (D, 3) or (3,),
    default ±x, ±y, ±z. hypothesis: the elastic robot's set (not "tmp"). method: as
    :func:`max_speed`. body_region / chest_model / threshold: the injury limit as
    :func:`permissible_speed` takes it (default Lobdell's chest model).

    Self-collision (``self_collision=True``): from the ``<collision>`` geometry of the URDF the
    robot was loaded from (mesh paths relative to its file; ``package://`` URIs through
    ``package_dirs`` — a dict ``{name: directory}`` maps packages by name, a path or paths are
    directories named like their package or holding packages —, the file's ancestors and
    ``$ROS_PACKAGE_PATH``; a robot from
    :meth:`Robot.from_urdf_string` resolves only absolute and ``package://`` paths); links adjacent in
    the chain and pairs disabled by the ``srdf`` files are not checked; two links closer than
    ``collision_margin`` [m] collide. Colliding configurations are left out unless
    ``keep_colliding``. What could not be checked is in ``unchecked`` / ``collision_note``.

    Inconsistent arguments (grid with samples, several limits, wrong shapes) raise ``ValueError``;
    bad values (non-positive box size, unknown hypothesis or body region, missing springs, negative
    rotor inertia, zero direction, ...) ``EsgError``.
    """
