//! Command-line arguments.
//!
//! Every option that takes numbers has `allow_hyphen_values`, so that a value may begin with a minus
//! sign (`--q -110,70,70`, `--direction -1,0`); clap's `allow_negative_numbers` is not enough because
//! `-110,70,70` as a whole is not a number. Values out of range (a negative energy) are then refused by
//! the checks of esg-core with a clear message.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// Maximum Cartesian endpoint velocity of rigid and elastic-joint robots (velocity polytopes and the
/// speed-gain hypotheses of Mansfeld, Keppler & Haddadin, RA-L 2021).
#[derive(Debug, Parser)]
#[command(name = "esg", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Show the chain esg builds from a URDF: joints, limits, bodies, masses.
    Info(InfoArgs),
    /// Maximum TCP speed along directions, for the rigid TMP and every elastic hypothesis.
    MaxVel(MaxVelArgs),
    /// Vertices and facets of the rigid velocity polytope (TMP), weak or strong sense.
    Polytope(PolytopeArgs),
    /// Speed limits along a joint-space path: the TCP tangent and the maximum speed along it at each
    /// waypoint.
    PathSpeed(PathSpeedArgs),
    /// One visco-elastic joint (paper 001): maximum speeds, reaching and braking cases, design region,
    /// and for a state whether it can be reached from rest or braked to rest, and how fast.
    Joint(JointArgs),
    /// Brake an elastic-joint robot from a moving state in near-minimum time (paper 001 Sec. IV),
    /// simulated on the full dynamics; compared with holding the motors still.
    Brake(BrakeArgs),
    /// Verify the hypotheses by optimal control (paper 000 Sec. IV): the largest TCP speed along each
    /// direction from rest, by direct multiple shooting and SQP, beside every hypothesis, with the
    /// mean absolute percentage error of each.
    Verify(VerifyArgs),
    /// The Safety Map of a workspace box (paper 000 Sec. V, Fig. 7): for the configurations that put
    /// the TCP in the box and for each direction, reflected mass and maximum speed of the elastic robot
    /// and of its rigid counterpart, against a human injury limit.
    SafetyMap(SafetyMapArgs),
}

/// Which part of the URDF is the chain.
#[derive(Debug, Args)]
pub struct ChainArgs {
    /// The robot's URDF file.
    pub robot: PathBuf,
    /// TCP link (default: the single leaf link below the base).
    #[arg(long, value_name = "LINK")]
    pub tcp: Option<String>,
    /// Base link (default: the URDF root).
    #[arg(long, value_name = "LINK")]
    pub base: Option<String>,
    /// TCP point in the TCP link frame [m].
    #[arg(long, value_name = "X,Y,Z", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub tcp_offset: Option<Vec<f64>>,
}

/// The configuration and the motors.
#[derive(Debug, Args)]
pub struct StateArgs {
    /// Joint positions, base to TCP [rad, or degrees with --deg; m for prismatic joints].
    #[arg(long, value_name = "Q1,Q2,...", value_delimiter = ',', allow_hyphen_values = true, required = true, num_args = 1)]
    pub q: Vec<f64>,
    /// --q and --phi-max are in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Translational task rows; the strong sense always constrains the whole angular velocity.
    #[arg(long, default_value = "xyz", value_name = "xyz|xy|xz|yz")]
    pub axes: String,
    /// Motor velocity limits θ̇max [rad/s]: one value for all joints or one per joint (default: URDF
    /// <limit velocity>).
    #[arg(long, value_name = "V|V1,V2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub motor_velocity: Option<Vec<f64>>,
}

/// Spring data: energy directly, or stiffness with maximum deflection, on the command line or in a file.
#[derive(Debug, Args)]
pub struct SpringArgs {
    /// A TOML file with the springs: `energy = U` or `energy = [U1, …]` [J], or `stiffness = …`
    /// [Nm/rad] with `phi_max = …` [rad] (or `phi_max_deg = …`).
    #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["energy", "stiffness", "phi_max"])]
    pub springs: Option<std::path::PathBuf>,
    /// Exploitable spring energy per joint U_i [J]: one value for all joints or one per joint.
    #[arg(long, value_name = "U|U1,U2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1, conflicts_with_all = ["stiffness", "phi_max"])]
    pub energy: Option<Vec<f64>>,
    /// Joint stiffness K_i [Nm/rad]; U_i = ½ K_i φmax_i².
    #[arg(long, value_name = "K|K1,K2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1, requires = "phi_max")]
    pub stiffness: Option<Vec<f64>>,
    /// Maximum spring deflection φmax_i [rad, or degrees with --deg].
    #[arg(long, value_name = "P|P1,P2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1, requires = "stiffness")]
    pub phi_max: Option<Vec<f64>>,
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct MaxVelArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    #[command(flatten)]
    pub state: StateArgs,
    #[command(flatten)]
    pub springs: SpringArgs,
    /// Velocity sets: all, or a comma-separated list of tmp, h1a, h1b, h2a, h2b, h2c, h2c-simple.
    #[arg(long, default_value = "all", value_name = "all|tmp|h1a|...", value_delimiter = ',', num_args = 1)]
    pub hypothesis: Vec<String>,
    /// Weak sense (angular velocity free), strong sense (angular velocity zero), or both.
    #[arg(long, value_enum, default_value_t = SenseArg::Both)]
    pub sense: SenseArg,
    /// Number of evenly spread directions (circle in 2-D, Fibonacci sphere in 3-D).
    #[arg(long, value_name = "N", default_value_t = 100, allow_hyphen_values = true, conflicts_with = "direction")]
    pub directions: usize,
    /// One direction instead (normalized), with one component per task axis.
    #[arg(long, value_name = "UX,UY[,UZ]", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub direction: Option<Vec<f64>>,
    /// Geometric methods (fast) or the exact cone program (Clarabel).
    #[arg(long, value_enum, default_value_t = MethodArg::Geometric)]
    pub method: MethodArg,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Draw the sets as closed curves in the task plane (two task axes) into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PathSpeedArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    /// CSV file, one configuration per row (base to TCP); an optional header row of joint names
    /// (in any order) names the columns.
    #[arg(long, value_name = "FILE.csv")]
    pub path: PathBuf,
    /// The path's rotational joint values (and --phi-max) are in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Translational task rows; the tangent is the TCP motion projected on them.
    #[arg(long, default_value = "xyz", value_name = "xyz|xy|xz|yz")]
    pub axes: String,
    /// Motor velocity limits θ̇max [rad/s]: one value for all joints or one per joint (default: URDF
    /// <limit velocity>).
    #[arg(long, value_name = "V|V1,V2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub motor_velocity: Option<Vec<f64>>,
    #[command(flatten)]
    pub springs: SpringArgs,
    /// Velocity sets: all, or a comma-separated list of tmp, h1a, h1b, h2a, h2b, h2c, h2c-simple.
    #[arg(long, default_value = "all", value_name = "all|tmp|h1a|...", value_delimiter = ',', num_args = 1)]
    pub hypothesis: Vec<String>,
    /// Weak sense (angular velocity free), strong sense (angular velocity zero), or both.
    #[arg(long, value_enum, default_value_t = SenseArg::Both)]
    pub sense: SenseArg,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct JointArgs {
    /// Link inertia M [kg m²] (a prismatic joint: mass [kg]).
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub inertia: f64,
    /// Spring stiffness K [Nm/rad] (prismatic: N/m).
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub stiffness: f64,
    /// Damping ratio D = D_J / (2 √(K M)), 0 ≤ D < 1 (default 0).
    #[arg(long, value_name = "D", allow_hyphen_values = true, conflicts_with = "damping")]
    pub damping_ratio: Option<f64>,
    /// Joint damping coefficient D_J [Nms/rad].
    #[arg(long, value_name = "DJ", allow_hyphen_values = true)]
    pub damping: Option<f64>,
    /// Maximum spring deflection φmax [rad] (degrees with --deg).
    #[arg(long, value_name = "P", allow_hyphen_values = true)]
    pub phi_max: f64,
    /// --phi-max and the deflection of --state are in degrees (speeds stay in rad/s).
    #[arg(long)]
    pub deg: bool,
    /// Motor velocity limit u_max = θ̇max [rad/s].
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub motor_velocity: f64,
    /// A state: link speed q̇ [rad/s] and deflection φ [rad, or degrees with --deg].
    #[arg(long, value_name = "QD,PHI", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub state: Option<Vec<f64>>,
    /// Output format (table or json).
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Draw the phase plane (both sets, switching curves, the optimal trajectories of --state) into
    /// this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Draw the design chart (case boundaries over √e_SL and D, this joint marked) into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot_design: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct BrakeArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    /// Joint positions q, base to TCP [rad, or degrees with --deg; m for prismatic joints].
    #[arg(long, value_name = "Q1,Q2,...", value_delimiter = ',', allow_hyphen_values = true, required = true, num_args = 1)]
    pub q: Vec<f64>,
    /// Joint velocities q̇ [rad/s, or deg/s with --deg].
    #[arg(long, value_name = "QD1,QD2,...", value_delimiter = ',', allow_hyphen_values = true, required = true, num_args = 1)]
    pub qd: Vec<f64>,
    /// Motor positions θ (default θ = q: springs relaxed) [rad, or degrees with --deg].
    #[arg(long, value_name = "T1,T2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub theta: Option<Vec<f64>>,
    /// --q, --theta and --phi-max in degrees, --qd in deg/s.
    #[arg(long)]
    pub deg: bool,
    /// Motor velocity limits θ̇max [rad/s]: one value or one per joint (default: URDF <limit velocity>).
    #[arg(long, value_name = "V|V1,V2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub motor_velocity: Option<Vec<f64>>,
    /// Joint stiffness K_i [Nm/rad]: one value or one per joint.
    #[arg(long, value_name = "K|K1,K2,...", value_delimiter = ',', allow_hyphen_values = true, required = true, num_args = 1)]
    pub stiffness: Vec<f64>,
    /// Maximum deflection φmax_i [rad, or degrees with --deg].
    #[arg(long, value_name = "P|P1,P2,...", value_delimiter = ',', allow_hyphen_values = true, required = true, num_args = 1)]
    pub phi_max: Vec<f64>,
    /// Stiffness-proportional joint damping D = β K with β chosen so that the fastest vibration mode at
    /// --q has this damping ratio (the others less); default 0 (undamped).
    #[arg(long, value_name = "D", allow_hyphen_values = true, conflicts_with = "damping")]
    pub damping_ratio: Option<f64>,
    /// Joint damping coefficients D_i [Nms/rad] (one value or one per joint). Damping that is not
    /// proportional to the stiffness is not decoupled by the controller (see README).
    #[arg(long, value_name = "DJ|DJ1,DJ2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub damping: Option<Vec<f64>>,
    /// Control period [s].
    #[arg(long, default_value_t = 1e-3, value_name = "S", allow_hyphen_values = true)]
    pub dt: f64,
    /// Simulated time after which a run that has not stopped ends [s].
    #[arg(long, default_value_t = 5.0, value_name = "T", allow_hyphen_values = true)]
    pub max_time: f64,
    /// Output format (table or json).
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Write the braking trajectory (t, q, qd, theta, theta_dot per control step) as CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Draw joint speeds, deflections and motor velocities over time (limits dashed) into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct VerifyArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    #[command(flatten)]
    pub state: StateArgs,
    /// The springs; the optimal-control problem needs them linear: --stiffness K with --phi-max P (or a
    /// --springs file with stiffness and phi_max), not --energy alone.
    #[command(flatten)]
    pub springs: SpringArgs,
    /// Velocity sets compared with optimal control: all, or a comma-separated list of tmp, h1a, h1b,
    /// h2a, h2b, h2c, h2c-simple.
    #[arg(long, default_value = "all", value_name = "all|tmp|h1a|...", value_delimiter = ',', num_args = 1)]
    pub hypothesis: Vec<String>,
    /// Weak sense (angular velocity free), strong sense (angular velocity zero), or both.
    #[arg(long, value_enum, default_value_t = SenseArg::Both)]
    pub sense: SenseArg,
    /// Number of evenly spread directions (circle in 2-D, Fibonacci sphere in 3-D); every direction
    /// costs about two optimal-control solves per sense (seconds each on a 3R).
    #[arg(long, value_name = "N", default_value_t = 8, allow_hyphen_values = true, conflicts_with = "direction")]
    pub directions: usize,
    /// One direction instead (normalized), with one component per task axis.
    #[arg(long, value_name = "UX,UY[,UZ]", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub direction: Option<Vec<f64>>,
    /// Shooting intervals N (the motor velocity is constant on each).
    #[arg(long, value_name = "N", default_value_t = 40, allow_hyphen_values = true)]
    pub intervals: usize,
    /// Control weight r of R = r I in the objective's ∫ ½ wᵀRw dt; the optimal speed depends on it.
    #[arg(long, value_name = "R", default_value_t = 0.1, allow_hyphen_values = true)]
    pub regularization: f64,
    /// Weight ε of the final time t_f in the objective.
    #[arg(long, value_name = "E", default_value_t = 1e-3, allow_hyphen_values = true)]
    pub time_weight: f64,
    /// Upper bound on the final time t_f [s].
    #[arg(long, value_name = "T", default_value_t = 3.0, allow_hyphen_values = true)]
    pub max_time: f64,
    /// SQP iteration limit of each solve (a direction runs several: check-point rounds, refinements,
    /// the final polish); a solve that reaches it has no speed (status iteration_limit).
    #[arg(long, value_name = "N", default_value_t = esg_core::ocp::OcpSettings::DEFAULT_MAX_ITERATIONS, allow_hyphen_values = true)]
    pub max_iterations: usize,
    /// Also solve every direction from the pumping guess alone, beside the two chains of warm starts,
    /// and keep the best (about 1.5× the time; for few directions on a sphere, whose neighbours are
    /// too far apart to be good starts).
    #[arg(long)]
    pub cold_starts: bool,
    /// Where a solve broke the deflection bound between the nodes, impose it again at every
    /// sub-step of those intervals (intervals) or only at the violated points and those within 2 %
    /// of the bound (points: far smaller QPs on 7-DOF arms, but more rounds and other local optima
    /// on some directions; docs/verify-performance.md, "Check points").
    #[arg(long, value_name = "intervals|points", default_value = "intervals")]
    pub check_points: esg_core::ocp::CheckPointGeneration,
    /// Append every finished solve to this journal (JSON lines) and, if it already holds solves of
    /// the same verification (robot, configuration, springs, limits, axes, senses, directions,
    /// settings), skip them: a sweep stopped part-way resumes where it stopped, with the result of
    /// the sweep that was not stopped.
    #[arg(long, value_name = "FILE.jsonl")]
    pub journal: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Draw the optimal-control speed and the hypotheses over the direction (angle for two task axes,
    /// index for three), one panel per sense, into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Write the optimal trajectories (converged solves) as CSV: per sense, direction and shooting node
    /// the time, θ, q, q̇ and the motor velocity w of the interval that starts there.
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct SafetyMapArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    /// Centre of the workspace box, base frame [m].
    #[arg(long, value_name = "X,Y,Z", value_delimiter = ',', allow_hyphen_values = true, num_args = 1, required = true)]
    pub box_center: Vec<f64>,
    /// Edge lengths of the box [m]: one value (a cube) or three.
    #[arg(long, value_name = "A|A,B,C", value_delimiter = ',', allow_hyphen_values = true, num_args = 1, required = true)]
    pub box_size: Vec<f64>,
    /// Inverse kinematics toward the N x N x N cell centres of the box (the default, N = 5).
    #[arg(long, value_name = "N", allow_hyphen_values = true, conflicts_with = "samples")]
    pub grid: Option<usize>,
    /// IK starts per grid point, random within the joint limits (default 4).
    #[arg(long, value_name = "K", allow_hyphen_values = true, conflicts_with = "samples")]
    pub seeds: Option<usize>,
    /// Uniform joint-space samples instead of IK, kept when the TCP is in the box.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub samples: Option<usize>,
    /// Seed of the random IK starts or samples (the result does not depend on the thread count).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Motor velocity limits θ̇max [rad/s]: one value for all joints or one per joint (default: URDF
    /// <limit velocity>).
    #[arg(long, value_name = "V|V1,V2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub motor_velocity: Option<Vec<f64>>,
    #[command(flatten)]
    pub springs: SpringArgs,
    /// --phi-max is in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Reflected rotor inertias B_i r_i² [kg m²] of the rigid counterpart (added to M): one value or one
    /// per joint (default 0: the rigid robot then has the elastic robot's masses).
    #[arg(long, value_name = "B|B1,B2,...", value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub rotor_inertia: Option<Vec<f64>>,
    /// Directions, base frame: items separated by ';' (or the flag repeated), each a comma-separated
    /// list of axis names (x, +x, -x, y, -y, z, -z) or one vector of three components, e.g.
    /// `--directions 'x,-z;1,1,0'`.
    #[arg(long, value_name = "LIST", default_value = "x,-x,y,-y,z,-z", allow_hyphen_values = true, action = clap::ArgAction::Append)]
    pub directions: Vec<String>,
    /// The elastic robot's velocity set (the rigid one is always tmp): h1a, h1b, h2a, h2b, h2c,
    /// h2c-simple.
    #[arg(long, default_value = "h2c", value_name = "SET")]
    pub hypothesis: String,
    /// Weak sense (angular velocity free) or strong sense (angular velocity zero), both robots.
    #[arg(long, value_enum, default_value_t = OneSense::Weak)]
    pub sense: OneSense,
    /// Injury limit: ISO/TS 15066 transient contact for this body region (chest, hand, ...).
    #[arg(long, value_name = "REGION", conflicts_with_all = ["chest_model", "threshold"])]
    pub body_region: Option<String>,
    /// Injury limit: a chest model in the TOML format of esg-core's data/chest_lobdell.toml.
    #[arg(long, value_name = "FILE.toml", conflicts_with = "threshold")]
    pub chest_model: Option<PathBuf>,
    /// Injury limit: a (mass, speed) table in CSV (header row, then mass_kg,speed_m_per_s rows).
    #[arg(long, value_name = "FILE.csv")]
    pub threshold: Option<PathBuf>,
    /// Keep the configurations in self-collision in the map (marked) instead of dropping them.
    #[arg(long)]
    pub keep_colliding: bool,
    /// A MoveIt SRDF whose <disable_collisions> pairs are not checked (may be repeated).
    #[arg(long, value_name = "FILE.srdf")]
    pub srdf: Vec<PathBuf>,
    /// Where `package://NAME/...` meshes are: NAME=DIR (package NAME is directory DIR), or DIR (a
    /// directory named like its package, or one holding packages). May be repeated.
    #[arg(long, value_name = "[NAME=]DIR")]
    pub package_dir: Vec<String>,
    /// Links closer than this count as in self-collision [m].
    #[arg(long, value_name = "M", default_value_t = 0.0, allow_hyphen_values = true)]
    pub collision_margin: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Draw the Safety Map (reflected mass against speed, one panel per direction) into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PolytopeArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    #[command(flatten)]
    pub state: StateArgs,
    /// Weak or strong sense.
    #[arg(long, value_enum, default_value_t = OneSense::Weak)]
    pub sense: OneSense,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Table,
    Json,
    Csv,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SenseArg {
    Weak,
    Strong,
    Both,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OneSense {
    Weak,
    Strong,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    Geometric,
    Exact,
}
