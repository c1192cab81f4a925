//! Velocity sets of every hypothesis of paper 000 (TMP, H1a, H1b, H2a, H2b, H2c, H2c-simple) in the
//! weak and strong sense, and the maximum speed in a direction.

mod analysis;
mod directions;
mod hypothesis;
mod path_speed;
mod speed_table;
mod task_axes;
mod velocity_set;

pub use analysis::{AnalysisOptions, AnalysisOptionsBuilder, VelocityAnalysis};
pub use directions::{directions, MAX_DIRECTIONS};
pub use hypothesis::{Hypothesis, Method, Sense};
pub use path_speed::{path_speed_limits, Waypoint, WaypointStatus, STATIONARY_TOLERANCE};
pub use speed_table::{max_speeds, SenseSpeeds, SpeedTable};
pub use task_axes::TaskAxes;
pub use velocity_set::VelocitySet;
