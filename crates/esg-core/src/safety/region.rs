//! The configurations that put the TCP in a workspace region: an axis-aligned box in the base frame,
//! reached by inverse kinematics toward a grid of points, or found by sampling joint space.

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::inverse_kinematics::{joint_bounds, IkSettings, IkStatus, InverseKinematics};
use super::self_collision::SelfCollision;
use crate::error::{ensure_finite, Error, Result};
use crate::robot::Robot;
use crate::workspace::Workspace;

/// An axis-aligned box in the base frame: centre c and edge lengths a; a point p is inside when
/// |p_k − c_k| ≤ a_k / 2 on every axis.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct WorkspaceBox {
    center: [f64; 3],
    size: [f64; 3],
}

impl WorkspaceBox {
    /// The box of centre `center` \[m\] and edge lengths `size` \[m\] (finite, positive).
    pub fn new(center: [f64; 3], size: [f64; 3]) -> Result<Self> {
        ensure_finite("box centre", &center)?;
        ensure_finite("box size", &size)?;
        crate::supported_range::LENGTH.check("box centre", &center)?;
        crate::supported_range::LENGTH.check("box size", &size)?;
        if let Some(&value) = size.iter().find(|&&a| a <= 0.0) {
            return Err(Error::OutOfRange { what: "box edge length".into(), requirement: "positive".into(), value });
        }
        Ok(Self { center, size })
    }

    /// The centre \[m\].
    pub fn center(&self) -> [f64; 3] {
        self.center
    }

    /// The edge lengths \[m\].
    pub fn size(&self) -> [f64; 3] {
        self.size
    }

    /// Whether `p` lies in the box (faces included).
    pub fn contains(&self, p: &[f64; 3]) -> bool {
        (0..3).all(|k| (p[k] - self.center[k]).abs() <= 0.5 * self.size[k])
    }

    /// N³ points at the centres of the cells of an N × N × N division of the box, x-fastest: point
    /// (i, j, k) is c + ((i + ½)/N − ½) a_x … — strictly inside, so an IK solution within its tolerance
    /// of a point is in the box.
    pub fn grid(&self, points_per_axis: usize) -> Vec<[f64; 3]> {
        let n = points_per_axis;
        let coordinate = |axis: usize, i: usize| self.center[axis] + ((i as f64 + 0.5) / n as f64 - 0.5) * self.size[axis];
        let mut points = Vec::with_capacity(n * n * n);
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    points.push([coordinate(0, i), coordinate(1, j), coordinate(2, k)]);
                }
            }
        }
        points
    }
}

/// How the configurations in the box are found.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "method")]
pub enum RegionSampling {
    /// IK toward the N³ cell centres of the box ([`WorkspaceBox::grid`]), from `seeds` random
    /// configurations within the joint limits per point; distinct solutions are all kept (on a redundant
    /// arm they are points of the self-motion through the same TCP position). The default of the Safety
    /// Map: it covers the box evenly and reaches small boxes that joint-space sampling rarely hits.
    InverseKinematics {
        /// Grid points per axis N.
        points_per_axis: usize,
        /// IK seeds per grid point.
        seeds: usize,
    },
    /// Uniform samples of joint space within the joint limits ([−π, π] for unbounded joints), kept when
    /// the TCP lies in the box. Unbiased in joint space (the configurations a random motion visits), but
    /// uneven in the box and wasteful for small boxes: the acceptance is reported.
    JointSpace {
        /// Configurations drawn.
        samples: usize,
    },
}

/// At most this many IK solves or joint-space samples in one call.
pub const MAX_ATTEMPTS: usize = 50_000_000;

/// What [`configurations_in_box`] looks for and how, built by [`RegionSettings::builder`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegionSettings {
    sampling: RegionSampling,
    seed: u64,
    ik: IkSettings,
}

impl Default for RegionSettings {
    /// IK toward a 5 × 5 × 5 grid from 4 seeds per point, seed 0, default IK settings.
    fn default() -> Self {
        Self { sampling: RegionSampling::InverseKinematics { points_per_axis: 5, seeds: 4 }, seed: 0, ik: IkSettings::default() }
    }
}

impl RegionSettings {
    /// A builder starting from the defaults.
    pub fn builder() -> RegionSettingsBuilder {
        RegionSettingsBuilder(Self::default())
    }

    /// The sampling method.
    pub fn sampling(&self) -> RegionSampling {
        self.sampling
    }

    /// The seed of the random configurations.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The IK settings.
    pub fn ik(&self) -> &IkSettings {
        &self.ik
    }
}

/// Builds [`RegionSettings`]; [`RegionSettingsBuilder::build`] checks the counts.
#[derive(Clone, Copy, Debug)]
pub struct RegionSettingsBuilder(RegionSettings);

impl RegionSettingsBuilder {
    /// IK toward an N × N × N grid, `seeds` starts per point.
    pub fn grid(mut self, points_per_axis: usize, seeds: usize) -> Self {
        self.0.sampling = RegionSampling::InverseKinematics { points_per_axis, seeds };
        self
    }

    /// `samples` uniform joint-space samples.
    pub fn samples(mut self, samples: usize) -> Self {
        self.0.sampling = RegionSampling::JointSpace { samples };
        self
    }

    /// The seed of every random draw (IK starts, samples).
    pub fn seed(mut self, seed: u64) -> Self {
        self.0.seed = seed;
        self
    }

    /// The IK settings.
    pub fn ik(mut self, ik: IkSettings) -> Self {
        self.0.ik = ik;
        self
    }

    /// The settings, or an error for a zero count or more than [`MAX_ATTEMPTS`] attempts.
    pub fn build(self) -> Result<RegionSettings> {
        let attempts = match self.0.sampling {
            RegionSampling::InverseKinematics { points_per_axis, seeds } => {
                for (what, value) in [("grid points per axis", points_per_axis), ("IK seeds per grid point", seeds)] {
                    if value == 0 {
                        return Err(Error::OutOfRange { what: what.into(), requirement: "at least 1".into(), value: 0.0 });
                    }
                }
                points_per_axis.checked_pow(3).and_then(|p| p.checked_mul(seeds))
            }
            RegionSampling::JointSpace { samples } => {
                if samples == 0 {
                    return Err(Error::OutOfRange { what: "samples".into(), requirement: "at least 1".into(), value: 0.0 });
                }
                Some(samples)
            }
        };
        match attempts {
            Some(a) if a <= MAX_ATTEMPTS => Ok(self.0),
            _ => Err(Error::TooLarge {
                what: "the region search".into(),
                detail: format!("more than {MAX_ATTEMPTS} IK solves or samples; use a coarser grid, fewer seeds or fewer samples"),
            }),
        }
    }
}

/// One configuration with its TCP in the box.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionConfiguration {
    /// Joint positions, within the joint limits.
    pub q: Vec<f64>,
    /// TCP position \[m\], base frame (forward kinematics of `q`).
    pub tcp: [f64; 3],
    /// The grid point it was solved for (IK sampling), or `None` (joint-space sampling).
    pub grid_point: Option<usize>,
    /// The first pair of links found in self-collision, once
    /// [`RegionConfigurations::check_self_collisions`] ran; `None` when free or not checked.
    pub self_collision: Option<[String; 2]>,
}

/// The configurations found in a box.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionConfigurations {
    /// The box.
    pub region: WorkspaceBox,
    /// How they were found.
    pub sampling: RegionSampling,
    /// The grid points (IK sampling; empty for joint-space sampling).
    pub grid_points: Vec<[f64; 3]>,
    /// Distinct configurations found per grid point (IK sampling; empty otherwise).
    pub found_per_grid_point: Vec<usize>,
    /// IK solves run or samples drawn.
    pub attempts: usize,
    /// The configurations, grid point by grid point (in seed order), or in sample order.
    pub configurations: Vec<RegionConfiguration>,
    /// Whether [`RegionConfigurations::check_self_collisions`] ran.
    pub self_collision_checked: bool,
}

impl RegionConfigurations {
    /// Marks every configuration in self-collision ([`RegionConfiguration::self_collision`]) as
    /// `checker` sees it, in parallel.
    pub fn check_self_collisions(&mut self, robot: &Robot, checker: &SelfCollision) -> Result<()> {
        let pairs = crate::parallel::try_map_init(
            &self.configurations,
            || Workspace::new(robot),
            |ws, c| -> Result<Option<[String; 2]>> {
                Ok(checker.check_configuration(robot, ws, &c.q)?.map(|p| [p.link1.to_owned(), p.link2.to_owned()]))
            },
        )?;
        for (c, pair) in self.configurations.iter_mut().zip(pairs) {
            c.self_collision = pair;
        }
        self.self_collision_checked = true;
        Ok(())
    }

    /// The configurations not found in self-collision (all of them if no check ran).
    pub fn collision_free(&self) -> impl Iterator<Item = &RegionConfiguration> + '_ {
        self.configurations.iter().filter(|c| c.self_collision.is_none())
    }

    /// Configurations found in self-collision.
    pub fn colliding_count(&self) -> usize {
        self.configurations.iter().filter(|c| c.self_collision.is_some()).count()
    }

    /// Collision-free configurations per grid point (IK sampling; empty otherwise).
    pub fn collision_free_per_grid_point(&self) -> Vec<usize> {
        let mut counts = vec![0; self.grid_points.len()];
        for g in self.collision_free().filter_map(|c| c.grid_point) {
            counts[g] += 1;
        }
        counts
    }
}

/// Two IK solutions of one grid point closer than this in every joint [rad or m] are the same
/// configuration reached from two seeds.
pub const SAME_SOLUTION: f64 = 1e-4;

/// The configurations of `robot` whose TCP lies in `region`, within the joint limits, found as
/// `settings` says. Reproducible: grid point g draws its IK seeds from ChaCha8 stream g of
/// `settings.seed()`, joint-space samples come from stream 0 in order, so the result does not depend on
/// the number of threads. Self-collision is checked afterwards, by
/// [`RegionConfigurations::check_self_collisions`].
pub fn configurations_in_box(robot: &Robot, region: &WorkspaceBox, settings: &RegionSettings) -> Result<RegionConfigurations> {
    let (lower, upper) = joint_bounds(robot);
    let sample_bounds: Vec<(f64, f64)> = lower
        .iter()
        .zip(&upper)
        .map(|(&lo, &hi)| if lo.is_finite() && hi.is_finite() { (lo, hi) } else { (-std::f64::consts::PI, std::f64::consts::PI) })
        .collect();
    match settings.sampling {
        RegionSampling::InverseKinematics { points_per_axis, seeds } => {
            let grid = region.grid(points_per_axis);
            let indices: Vec<usize> = (0..grid.len()).collect();
            let per_point = crate::parallel::try_map_init(
                &indices,
                || (InverseKinematics::new(robot, settings.ik), vec![0.0; robot.dof()]),
                |(ik, start), &g| -> Result<Vec<RegionConfiguration>> {
                    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
                    rng.set_stream(g as u64);
                    let mut found: Vec<RegionConfiguration> = Vec::new();
                    for _ in 0..seeds {
                        draw_configuration(&mut rng, &sample_bounds, start);
                        if let IkStatus::Converged { .. } = ik.solve(robot, &grid[g], start)? {
                            let q = ik.solution();
                            let duplicate = found.iter().any(|c| c.q.iter().zip(q).all(|(a, b)| (a - b).abs() <= SAME_SOLUTION));
                            let tcp = tcp_position(robot, q)?;
                            if !duplicate && region.contains(&tcp) {
                                found.push(RegionConfiguration { q: q.to_vec(), tcp, grid_point: Some(g), self_collision: None });
                            }
                        }
                    }
                    Ok(found)
                },
            )?;
            let found_per_grid_point = per_point.iter().map(Vec::len).collect();
            Ok(RegionConfigurations {
                region: *region,
                sampling: settings.sampling,
                attempts: grid.len() * seeds,
                grid_points: grid,
                found_per_grid_point,
                configurations: per_point.into_iter().flatten().collect(),
                self_collision_checked: false,
            })
        }
        RegionSampling::JointSpace { samples } => {
            let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
            let n = robot.dof();
            let mut drawn = vec![0.0; samples * n];
            for q in drawn.chunks_mut(n) {
                draw_configuration(&mut rng, &sample_bounds, q);
            }
            let rows: Vec<&[f64]> = drawn.chunks(n).collect();
            let kept = crate::parallel::try_map_init(
                &rows,
                || Workspace::new(robot),
                |ws, q| -> Result<Option<RegionConfiguration>> {
                    ws.update_kinematics(robot, q)?;
                    let t = ws.tcp_pose().translation;
                    let tcp = [t.x, t.y, t.z];
                    Ok(region.contains(&tcp).then(|| RegionConfiguration { q: q.to_vec(), tcp, grid_point: None, self_collision: None }))
                },
            )?;
            Ok(RegionConfigurations {
                region: *region,
                sampling: settings.sampling,
                grid_points: Vec::new(),
                found_per_grid_point: Vec::new(),
                attempts: samples,
                configurations: kept.into_iter().flatten().collect(),
                self_collision_checked: false,
            })
        }
    }
}

/// A configuration uniform in `bounds`: each coordinate from the 53 high bits of one ChaCha8 word.
fn draw_configuration(rng: &mut ChaCha8Rng, bounds: &[(f64, f64)], q: &mut [f64]) {
    for (qi, &(lo, hi)) in q.iter_mut().zip(bounds) {
        let unit = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        *qi = lo + unit * (hi - lo);
    }
}

/// The TCP position at `q` (base frame).
fn tcp_position(robot: &Robot, q: &[f64]) -> Result<[f64; 3]> {
    let t = robot.forward_kinematics(q)?.translation;
    Ok([t.x, t.y, t.z])
}
