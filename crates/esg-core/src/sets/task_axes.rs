//! Which translational rows form the task.

use std::fmt;
use std::str::FromStr;

use crate::error::Error;

/// The translational task rows (a subset of x, y, z, in order). The strong sense always constrains the
/// whole angular velocity to zero, whatever the task rows.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskAxes {
    rows: Vec<usize>,
}

impl TaskAxes {
    /// All three translational rows.
    pub fn xyz() -> Self {
        Self { rows: vec![0, 1, 2] }
    }

    /// The rows (0 = x, 1 = y, 2 = z).
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }

    /// Task dimension d.
    pub fn dim(&self) -> usize {
        self.rows.len()
    }
}

impl fmt::Display for TaskAxes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for &r in &self.rows {
            f.write_str(["x", "y", "z"][r])?;
        }
        Ok(())
    }
}

impl FromStr for TaskAxes {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        let rows = match s.trim().to_ascii_lowercase().as_str() {
            "xyz" => vec![0, 1, 2],
            "xy" => vec![0, 1],
            "xz" => vec![0, 2],
            "yz" => vec![1, 2],
            "x" => vec![0],
            "y" => vec![1],
            "z" => vec![2],
            _ => return Err(Error::InvalidAxes { axes: s.to_owned() }),
        };
        Ok(Self { rows })
    }
}
