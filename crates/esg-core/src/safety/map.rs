//! The Safety Map itself: per configuration and direction, the (reflected mass, maximum speed) pair of
//! the elastic robot and of its rigid counterpart (paper 000 Sec. V, Fig. 7).

use std::sync::Arc;

use super::reflected_mass::{unit_direction, ReflectedMass, RotorInertia};
use crate::error::{Error, Result};
use crate::robot::Robot;
use crate::sets::{AnalysisOptions, Hypothesis, Method, Sense, TaskAxes, VelocityAnalysis};

/// What a [`SafetyMap`] evaluates, built and checked by [`SafetyMapSettings::builder`].
#[derive(Clone, Debug, PartialEq)]
pub struct SafetyMapSettings {
    hypothesis: Hypothesis,
    sense: Sense,
    directions: Vec<[f64; 3]>,
    labels: Vec<String>,
    method: Method,
}

impl Default for SafetyMapSettings {
    /// The paper's choice: H2c in the weak sense for the elastic robot (conservative for DLR David,
    /// Sec. V), directions ±X, ±Y, ±Z, geometric radial speeds.
    fn default() -> Self {
        let axes = [("+x", [1.0, 0.0, 0.0]), ("-x", [-1.0, 0.0, 0.0]), ("+y", [0.0, 1.0, 0.0]), ("-y", [0.0, -1.0, 0.0])];
        let more = [("+z", [0.0, 0.0, 1.0]), ("-z", [0.0, 0.0, -1.0])];
        let (labels, directions) = axes.iter().chain(&more).map(|(l, d)| ((*l).to_owned(), *d)).unzip();
        Self { hypothesis: Hypothesis::H2c, sense: Sense::Weak, directions, labels, method: Method::Geometric }
    }
}

impl SafetyMapSettings {
    /// A builder starting from the defaults.
    pub fn builder() -> SafetyMapSettingsBuilder {
        SafetyMapSettingsBuilder { settings: Self::default(), directions: None }
    }

    /// The elastic robot's hypothesis.
    pub fn hypothesis(&self) -> Hypothesis {
        self.hypothesis
    }

    /// The sense of both robots' speeds.
    pub fn sense(&self) -> Sense {
        self.sense
    }

    /// The unit directions, base frame.
    pub fn directions(&self) -> &[[f64; 3]] {
        &self.directions
    }

    /// A label per direction ("+x", … or the components as given).
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// The radial-speed method.
    pub fn method(&self) -> Method {
        self.method
    }
}

/// Builds [`SafetyMapSettings`].
#[derive(Clone, Debug)]
pub struct SafetyMapSettingsBuilder {
    settings: SafetyMapSettings,
    directions: Option<Vec<(String, Vec<f64>)>>,
}

impl SafetyMapSettingsBuilder {
    /// The elastic robot's hypothesis (not `tmp`: that is the rigid robot's set).
    pub fn hypothesis(mut self, hypothesis: Hypothesis) -> Self {
        self.settings.hypothesis = hypothesis;
        self
    }

    /// The sense of both robots' speeds.
    pub fn sense(mut self, sense: Sense) -> Self {
        self.settings.sense = sense;
        self
    }

    /// The directions, each a label and three components (any non-zero length).
    pub fn directions(mut self, directions: Vec<(String, Vec<f64>)>) -> Self {
        self.directions = Some(directions);
        self
    }

    /// The radial-speed method.
    pub fn method(mut self, method: Method) -> Self {
        self.settings.method = method;
        self
    }

    /// The settings, or an error: `tmp` as the elastic hypothesis, a hypothesis undefined in the sense,
    /// no direction, or a direction that is not three finite components of non-zero length.
    pub fn build(self) -> Result<SafetyMapSettings> {
        let mut s = self.settings;
        if !s.hypothesis.is_elastic() {
            return Err(Error::UnknownName {
                what: "elastic hypothesis of the Safety Map".into(),
                name: s.hypothesis.name().into(),
                expected: "h1a, h1b, h2a, h2b, h2c, h2c-simple (tmp is the rigid robot's set, always shown)".into(),
            });
        }
        if !s.hypothesis.is_defined_in(s.sense) {
            return Err(Error::StrongOnly { hypothesis: s.hypothesis.name().into() });
        }
        if let Some(directions) = self.directions {
            if directions.is_empty() {
                return Err(Error::WrongLength { what: "directions of the Safety Map (at least one)".into(), expected: 1, got: 0 });
            }
            s.directions = directions.iter().map(|(_, d)| unit_direction(d)).collect::<Result<_>>()?;
            s.labels = directions.into_iter().map(|(l, _)| l).collect();
        }
        Ok(s)
    }
}

/// One (configuration, direction) pair of the map.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct MapPoint {
    /// Reflected mass of the elastic robot (link-side M) \[kg\]; ∞ where the TCP cannot move along u.
    pub elastic_mass: f64,
    /// Maximum speed of the elastic robot along u (the chosen hypothesis and sense) [m/s].
    pub elastic_speed: f64,
    /// Reflected mass of the rigid counterpart (M + diag(B_i r_i²)) \[kg\].
    pub rigid_mass: f64,
    /// Maximum speed of the rigid counterpart along u (TMP, same sense and motors) [m/s].
    pub rigid_speed: f64,
}

/// The range [min, max] of one quantity over the configurations, for one direction.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Range {
    /// Smallest value.
    pub min: f64,
    /// Largest value (∞ for masses where some configuration cannot move along the direction).
    pub max: f64,
}

impl Range {
    fn of(values: impl Iterator<Item = f64>) -> Option<Self> {
        values
            .fold(None, |r: Option<Range>, v| Some(r.map_or(Range { min: v, max: v }, |r| Range { min: r.min.min(v), max: r.max.max(v) })))
    }
}

/// The ranges of one direction: what paper 000 Fig. 7 draws as the elastic and the rigid region.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DirectionRanges {
    /// Elastic robot: reflected mass.
    pub elastic_mass: Range,
    /// Elastic robot: maximum speed.
    pub elastic_speed: Range,
    /// Rigid robot: reflected mass.
    pub rigid_mass: Range,
    /// Rigid robot: maximum speed.
    pub rigid_speed: Range,
}

/// The Safety Map of a robot over a set of configurations (paper 000 Sec. V): for configuration c and
/// unit direction u,
///
/// ```text
///     elastic: (m_u(q_c), ρ_H(u; q_c)),   m_u = 1 / (uᵀ J_v M⁻¹ J_vᵀ u),       H the elastic hypothesis
///     rigid:   (m̄_u(q_c), ρ_TMP(u; q_c)), m̄_u with M + diag(B_i r_i²),        the same motors
/// ```
///
/// Both robots share kinematics and motors; the rigid one has no springs (its speeds are the TMP's, never
/// above H2c's: the TMP is a subset of H2c) and its links carry the rotors (its masses are never below
/// the elastic ones).
#[derive(Clone, Debug, PartialEq)]
pub struct SafetyMap {
    settings: SafetyMapSettings,
    configurations: Vec<Vec<f64>>,
    points: Vec<MapPoint>,
}

impl SafetyMap {
    /// Evaluates the map at `configurations` of `robot` with the motors and springs of `options` (its
    /// task axes are not used: the map is three-dimensional) and the rotor inertias `rotor`, in
    /// parallel over the configurations (bit-identical to a serial run).
    pub fn compute(
        robot: Arc<Robot>,
        configurations: &[Vec<f64>],
        options: &AnalysisOptions,
        rotor: &RotorInertia,
        settings: &SafetyMapSettings,
    ) -> Result<Self> {
        crate::error::ensure_count("rotor inertias", rotor.values().len(), robot.dof())?;
        if settings.hypothesis.is_elastic() && options.springs().is_none() {
            return Err(Error::MissingElastic { hypothesis: settings.hypothesis.name().into() });
        }
        let options = AnalysisOptions::builder()
            .motor_velocity_if(options.motor_velocity())
            .springs_if(options.springs().cloned())
            .axes(TaskAxes::xyz())
            .build();
        let per_configuration = crate::parallel::try_map_init(
            configurations,
            || None::<(VelocityAnalysis, ReflectedMass)>,
            |state, q| -> Result<Vec<MapPoint>> {
                let (analysis, reflected) = match state {
                    Some((analysis, reflected)) => {
                        analysis.update(q)?;
                        (analysis, reflected)
                    }
                    None => {
                        let analysis = VelocityAnalysis::with_shared_robot(robot.clone(), q, &options)?;
                        let reflected = ReflectedMass::new(&robot, rotor.clone())?;
                        let (analysis, reflected) = state.insert((analysis, reflected));
                        (analysis, reflected)
                    }
                };
                reflected.update_from_analysis(analysis)?;
                let elastic_set = analysis.velocity_set(settings.hypothesis, settings.sense)?;
                let rigid_set = analysis.velocity_set(Hypothesis::Tmp, settings.sense)?;
                settings
                    .directions
                    .iter()
                    .map(|u| {
                        let masses = reflected.along(u)?;
                        Ok(MapPoint {
                            elastic_mass: masses.elastic,
                            elastic_speed: elastic_set.radial_speed(u, settings.method)?,
                            rigid_mass: masses.rigid,
                            rigid_speed: rigid_set.radial_speed(u, settings.method)?,
                        })
                    })
                    .collect()
            },
        )?;
        Ok(Self {
            settings: settings.clone(),
            configurations: configurations.to_vec(),
            points: per_configuration.into_iter().flatten().collect(),
        })
    }

    /// The settings the map was computed with.
    pub fn settings(&self) -> &SafetyMapSettings {
        &self.settings
    }

    /// The configurations, in the order given.
    pub fn configurations(&self) -> &[Vec<f64>] {
        &self.configurations
    }

    /// Every pair, configuration-major: `points()[c * directions + d]`.
    pub fn points(&self) -> &[MapPoint] {
        &self.points
    }

    /// The pair of configuration `c` and direction `d`.
    pub fn point(&self, c: usize, d: usize) -> &MapPoint {
        &self.points[c * self.settings.directions.len() + d]
    }

    /// The pairs of direction `d`, one per configuration.
    pub fn direction_points(&self, d: usize) -> impl Iterator<Item = &MapPoint> + '_ {
        self.points.iter().skip(d).step_by(self.settings.directions.len())
    }

    /// The ranges of direction `d`, or `None` when the map has no configuration.
    pub fn ranges(&self, d: usize) -> Option<DirectionRanges> {
        let pick = |f: fn(&MapPoint) -> f64| Range::of(self.direction_points(d).map(f));
        Some(DirectionRanges {
            elastic_mass: pick(|p| p.elastic_mass)?,
            elastic_speed: pick(|p| p.elastic_speed)?,
            rigid_mass: pick(|p| p.rigid_mass)?,
            rigid_speed: pick(|p| p.rigid_speed)?,
        })
    }
}
