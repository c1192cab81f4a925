//! A lumped-parameter model of blunt chest impact in the form of Lobdell et al. (1973), and the
//! impact speed at which it reaches the Compression Criterion's chest deflection.
//!
//! # The model
//!
//! A rigid impactor of mass m₁ (the robot's reflected mass; +∞ allowed) at speed v hits the sternum
//! (mass m₂) through the interface (skin, flesh) spring k₁₂. Between the sternum and the spine/back
//! (mass m₃, free in space) act in parallel the chest spring k₂₃, the chest damper c₂₃ and a Maxwell
//! element (spring k_e in series with damper c_e). With positions x₁, x₂, x₃ (in the direction of
//! impact), the chest deflection d = x₂ − x₃ (compression positive), the interface compression
//! g = x₁ − x₂ and the Maxwell force f:
//!
//! > m₁ ẍ₁ = −F_c,  m₂ ẍ₂ = F_c − (k₂₃ d + c₂₃ ḋ + f),  m₃ ẍ₃ = k₂₃ d + c₂₃ ḋ + f,  ḟ = k_e ḋ − (k_e/c_e) f,
//!
//! with the contact force F_c = k₁₂ g while in contact and 0 otherwise. **Contact is unilateral**: it
//! ends when g would become negative (the interface spring would pull) and starts again when g becomes
//! positive. A Maxwell damper c_e = 0 relaxes infinitely fast: the element then carries no force
//! (f ≡ 0). For m₁ = +∞ the impactor keeps its speed (1/m₁ = 0).
//!
//! At t = 0 every body is at rest at g = d = 0 except the impactor, x₁' = v.
//!
//! # Integration (exact for the linear phases)
//!
//! In each contact phase the system is linear, ṡ = A s with s = (x₁, x₂, x₃, ẋ₁, ẋ₂, ẋ₃, f); it is
//! advanced over a fixed step h by the exact transition matrix Φ = exp(A h) (nalgebra's matrix
//! exponential), so there is no integration error apart from rounding. A change of contact inside a step
//! is located by linear interpolation of g over the step and the step is split there (two further
//! matrix exponentials). The step is h = 0.05 / ω_max, with ω_max the largest of sqrt(k/m) over the
//! springs on each body and of the damping rates c/m and k_e/c_e. The peak deflection is the largest
//! sample of d, each local maximum refined by the parabola through its three samples (error of order
//! (ω h)⁴ ≈ 6·10⁻⁶ relative).
//!
//! # When the impact is over
//!
//! The simulation stops as soon as no later deflection can exceed the peak found (relative tolerance
//! 10⁻⁶): either the energy E of the whole system in its centre-of-mass frame (for m₁ = +∞: in the
//! impactor's frame), which never increases, bounds every future deflection by sqrt(2E/k₂₃) ≤ peak; or
//! the impactor is out of contact, not faster than the chest's centre of mass, behind the farthest the
//! sternum can swing back (x₁ ≤ x_c − m₃/(m₂+m₃) · sqrt(2E_c/k₂₃)), and the chest's own internal energy E_c
//! bounds its future deflection by sqrt(2E_c/k₂₃) ≤ peak. After [`MAX_STEPS`] steps without either,
//! [`Error::SimulationUnfinished`].
//!
//! # Homogeneity: the threshold speed
//!
//! Every equation is linear and the contact switch depends only on the sign of g, so scaling v scales
//! the whole trajectory: the model is positively homogeneous in v, the peak deflection is linear in the
//! impact speed, peak(m, v) = v · peak(m, 1 m/s), and the speed at which the peak reaches the threshold
//! d_max is
//!
//! > v_thr(m) = v_ref · d_max / peak(m, v_ref),  v_ref = 1 m/s.
//!
//! # Parameters
//!
//! [`ChestModel::lobdell`] ships crates/esg-core/data/chest_lobdell.toml (embedded), which documents
//! the values and how far they are verified: **they could not be checked against Lobdell et al. (1973)
//! or another primary source** — the values are those commonly reproduced from Lobdell's model in the
//! impact-biomechanics literature (e.g. Viano & King, "Biomechanics of chest and abdomen impact", The
//! Biomedical Engineering Handbook, CRC 2000, ch. 24, not accessible to us) as we remember them. The
//! threshold d_max = 22 mm is the Compression Criterion value of paper 000 (Fig. 7 caption: "CC,
//! threshold: 22 mm chest deflection", at least 5 % probability of serious chest injury).
//! Users supply their own parameters in the same TOML format ([`ChestModel::from_toml_str`]).

use std::fmt;
use std::path::Path;

use nalgebra::{SMatrix, SVector};
use serde::Deserialize;

use crate::error::{Error, Result};

use super::injury_limit::check_reflected_mass;

/// The default chest model parameters (Lobdell et al. 1973, see the file for the sources), also the
/// example of the user file format.
pub const LOBDELL_TOML: &str = include_str!("../../../data/chest_lobdell.toml");

/// The step budget of one impact simulation.
pub const MAX_STEPS: usize = 2_000_000;

/// The relative tolerance of the end criterion (module documentation).
const END_TOLERANCE: f64 = 1e-6;

/// The reference speed of the threshold computation [m/s].
pub const REFERENCE_SPEED: f64 = 1.0;

type State = SVector<f64, 7>;
type Transition = SMatrix<f64, 7, 7>;

/// The parameters of a lumped chest model (module documentation), SI units. Built from a TOML file
/// ([`ChestModel::from_toml_str`]), validated there; a model with fields set by hand is validated by
/// every method that simulates.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChestModel {
    /// A name for reports.
    pub name: String,
    /// Where the parameters come from (for reports).
    pub source: String,
    /// Sternum mass m₂ \[kg\] (positive).
    pub sternum_mass_kg: f64,
    /// Spine/back mass m₃ \[kg\] (positive).
    pub spine_mass_kg: f64,
    /// Interface (skin) spring k₁₂ between impactor and sternum [N/m] (positive).
    pub interface_stiffness_n_per_m: f64,
    /// Chest spring k₂₃ between sternum and spine [N/m] (positive).
    pub chest_stiffness_n_per_m: f64,
    /// Chest damper c₂₃ between sternum and spine [N s/m] (non-negative).
    pub chest_damping_ns_per_m: f64,
    /// Spring k_e of the Maxwell element [N/m] (positive).
    pub maxwell_stiffness_n_per_m: f64,
    /// Damper c_e of the Maxwell element [N s/m] (non-negative; 0: the element carries no force).
    pub maxwell_damping_ns_per_m: f64,
    /// The injury threshold on the peak chest deflection \[m\] (positive; the Compression Criterion: 0.022).
    pub deflection_threshold_m: f64,
}

/// One sample of a simulated impact ([`ChestModel::simulate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChestSample {
    /// Time since first contact \[s\].
    pub time: f64,
    /// Positions of impactor, sternum, spine \[m\].
    pub position: [f64; 3],
    /// Velocities of impactor, sternum, spine [m/s].
    pub velocity: [f64; 3],
    /// The force of the Maxwell element \[N\] (compressive positive).
    pub maxwell_force: f64,
    /// Whether the impactor touches the sternum (interface compressed).
    pub in_contact: bool,
}

impl ChestSample {
    /// The chest deflection d = x₂ − x₃ \[m\] (compression positive).
    pub fn deflection(&self) -> f64 {
        self.position[1] - self.position[2]
    }
}

/// The outcome of one impact ([`ChestModel::impact`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChestImpact {
    /// The peak chest deflection \[m\].
    pub peak_deflection: f64,
    /// When it occurred \[s\].
    pub time_of_peak: f64,
    /// When the simulation ended \[s\].
    pub end_time: f64,
    /// How many steps it took.
    pub steps: usize,
}

impl ChestModel {
    /// Lobdell's chest model with the Compression Criterion threshold 22 mm: the parameters of
    /// [`LOBDELL_TOML`] (their sources and verification: that file).
    pub fn lobdell() -> Self {
        Self::from_toml_str(LOBDELL_TOML).expect("the embedded chest_lobdell.toml is valid (tested)")
    }

    /// Reads and validates parameters from TOML text (the format of [`LOBDELL_TOML`]: top-level keys
    /// `name`, `source`, `sternum_mass_kg`, `spine_mass_kg`, `interface_stiffness_n_per_m`,
    /// `chest_stiffness_n_per_m`, `chest_damping_ns_per_m`, `maxwell_stiffness_n_per_m`,
    /// `maxwell_damping_ns_per_m`, `deflection_threshold_m`; all required, no others).
    ///
    /// # Errors
    /// [`Error::MalformedData`] for TOML syntax, a missing or unknown key or a value that is not a
    /// number (the parser's message names the key and line); [`Error::NotFinite`] /
    /// [`Error::OutOfRange`] naming the key for a value out of its range ([`ChestModel::validate`]).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let model: Self = toml::from_str(text).map_err(|e| Error::MalformedData {
            what: "chest model TOML".to_owned(),
            reason: e.to_string().split_whitespace().collect::<Vec<_>>().join(" "),
        })?;
        model.validate()?;
        Ok(model)
    }

    /// Reads and validates parameters from a TOML file ([`ChestModel::from_toml_str`]).
    ///
    /// # Errors
    /// [`Error::DataFileRead`] if the file cannot be read, otherwise as [`ChestModel::from_toml_str`].
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::DataFileRead {
            what: "chest model".to_owned(),
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml_str(&text)
    }

    /// Checks the parameters: masses, springs and the threshold finite and positive, dampers finite and
    /// non-negative.
    ///
    /// # Errors
    /// [`Error::NotFinite`] or [`Error::OutOfRange`], `what` naming the TOML key.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("sternum_mass_kg", self.sternum_mass_kg),
            ("spine_mass_kg", self.spine_mass_kg),
            ("interface_stiffness_n_per_m", self.interface_stiffness_n_per_m),
            ("chest_stiffness_n_per_m", self.chest_stiffness_n_per_m),
            ("maxwell_stiffness_n_per_m", self.maxwell_stiffness_n_per_m),
            ("deflection_threshold_m", self.deflection_threshold_m),
        ];
        let non_negative =
            [("chest_damping_ns_per_m", self.chest_damping_ns_per_m), ("maxwell_damping_ns_per_m", self.maxwell_damping_ns_per_m)];
        for (key, value, requirement) in
            positive.iter().map(|&(k, v)| (k, v, "positive")).chain(non_negative.iter().map(|&(k, v)| (k, v, "non-negative")))
        {
            let what = format!("chest model parameter '{key}'");
            if !value.is_finite() {
                return Err(Error::NotFinite { what, value });
            }
            if value < 0.0 || (requirement == "positive" && value == 0.0) {
                return Err(Error::OutOfRange { what, requirement: requirement.to_owned(), value });
            }
        }
        Ok(())
    }

    /// The system matrix A of ṡ = A s for an impactor of inverse mass `inv_m1`, in or out of contact.
    fn system_matrix(&self, inv_m1: f64, contact: bool) -> Transition {
        let (i2, i3) = (1.0 / self.sternum_mass_kg, 1.0 / self.spine_mass_kg);
        let k12 = if contact { self.interface_stiffness_n_per_m } else { 0.0 };
        let (k23, c23, ke, ce) =
            (self.chest_stiffness_n_per_m, self.chest_damping_ns_per_m, self.maxwell_stiffness_n_per_m, self.maxwell_damping_ns_per_m);
        let mut a = Transition::zeros();
        a[(0, 3)] = 1.0;
        a[(1, 4)] = 1.0;
        a[(2, 5)] = 1.0;
        // Impactor: −k12 g / m1.
        a[(3, 0)] = -k12 * inv_m1;
        a[(3, 1)] = k12 * inv_m1;
        // Sternum: (k12 g − k23 d − c23 ḋ − f) / m2.
        a[(4, 0)] = k12 * i2;
        a[(4, 1)] = -(k12 + k23) * i2;
        a[(4, 2)] = k23 * i2;
        a[(4, 4)] = -c23 * i2;
        a[(4, 5)] = c23 * i2;
        // Spine: (k23 d + c23 ḋ + f) / m3.
        a[(5, 1)] = k23 * i3;
        a[(5, 2)] = -k23 * i3;
        a[(5, 4)] = c23 * i3;
        a[(5, 5)] = -c23 * i3;
        if ce > 0.0 {
            a[(4, 6)] = -i2;
            a[(5, 6)] = i3;
            // Maxwell: ḟ = ke ḋ − (ke/ce) f.
            a[(6, 4)] = ke;
            a[(6, 5)] = -ke;
            a[(6, 6)] = -ke / ce;
        }
        a
    }

    /// The time step h = 0.05 / ω_max for an impactor of inverse mass `inv_m1` (module documentation).
    fn time_step(&self, inv_m1: f64) -> f64 {
        let (m2, m3) = (self.sternum_mass_kg, self.spine_mass_kg);
        let (k12, k23, c23, ke, ce) = (
            self.interface_stiffness_n_per_m,
            self.chest_stiffness_n_per_m,
            self.chest_damping_ns_per_m,
            self.maxwell_stiffness_n_per_m,
            self.maxwell_damping_ns_per_m,
        );
        let maxwell = if ce > 0.0 { ke } else { 0.0 };
        let mut rates = vec![(k12 * inv_m1).sqrt(), ((k12 + k23 + maxwell) / m2).sqrt(), ((k23 + maxwell) / m3).sqrt(), c23 / m2, c23 / m3];
        if ce > 0.0 {
            rates.push(ke / ce);
        }
        0.05 / rates.into_iter().fold(0.0, f64::max)
    }

    fn check_impact(&self, impactor_mass: f64, speed: f64) -> Result<f64> {
        self.validate()?;
        check_reflected_mass(impactor_mass)?;
        if !speed.is_finite() {
            return Err(Error::NotFinite { what: "impact speed [m/s]".to_owned(), value: speed });
        }
        if speed <= 0.0 {
            return Err(Error::OutOfRange { what: "impact speed [m/s]".to_owned(), requirement: "positive".to_owned(), value: speed });
        }
        Ok(1.0 / impactor_mass)
    }

    /// Simulates an impact of `impactor_mass` \[kg\] (+∞ allowed) at `speed` [m/s] for `duration` \[s\],
    /// returning the state after every step (and the initial one), whatever the contact does.
    ///
    /// # Errors
    /// The parameter, mass and speed checks; [`Error::OutOfRange`] for a duration that is negative, not
    /// finite or would take more than [`MAX_STEPS`] steps.
    pub fn simulate(&self, impactor_mass: f64, speed: f64, duration: f64) -> Result<Vec<ChestSample>> {
        let inv_m1 = self.check_impact(impactor_mass, speed)?;
        let mut stepper = Stepper::new(self, inv_m1, speed);
        let steps = duration / stepper.h;
        if !(0.0..=MAX_STEPS as f64).contains(&steps) {
            return Err(Error::OutOfRange {
                what: "simulated duration [s]".to_owned(),
                requirement: format!("non-negative and at most {MAX_STEPS} steps of {:e} s", stepper.h),
                value: duration,
            });
        }
        let mut samples = vec![stepper.sample()];
        for _ in 0..steps.ceil() as usize {
            stepper.step();
            samples.push(stepper.sample());
        }
        Ok(samples)
    }

    /// Simulates an impact of `impactor_mass` \[kg\] (+∞ allowed) at `speed` [m/s] until no later
    /// deflection can exceed the peak (module documentation) and returns the peak deflection.
    ///
    /// # Errors
    /// [`Error::NotFinite`] / [`Error::OutOfRange`] for the parameters, the mass (as
    /// [`super::InjuryLimit::permissible_speed`]) or a speed that is not positive;
    /// [`Error::SimulationUnfinished`] after [`MAX_STEPS`] steps.
    pub fn impact(&self, impactor_mass: f64, speed: f64) -> Result<ChestImpact> {
        let inv_m1 = self.check_impact(impactor_mass, speed)?;
        let mut stepper = Stepper::new(self, inv_m1, speed);
        let k23 = self.chest_stiffness_n_per_m;
        let (m2, m3) = (self.sternum_mass_kg, self.spine_mass_kg);
        let (mut peak, mut time_of_peak) = (0.0_f64, 0.0);
        let mut previous = [0.0_f64; 2]; // d two steps and one step ago
        for n in 1..=MAX_STEPS {
            stepper.step();
            let s = &stepper.s;
            let d = s[1] - s[2];
            // A local maximum at the previous sample, refined by the parabola through three samples.
            if n >= 2 && previous[1] > previous[0] && previous[1] >= d {
                let curvature = 2.0 * previous[1] - previous[0] - d;
                let top = if curvature > 0.0 { previous[1] + (d - previous[0]).powi(2) / (8.0 * curvature) } else { previous[1] };
                if top > peak {
                    peak = top;
                    let shift = if curvature > 0.0 { (d - previous[0]) / (2.0 * curvature) } else { 0.0 };
                    time_of_peak = (n as f64 - 1.0 + shift) * stepper.h;
                }
            }
            if d > peak {
                peak = d;
                time_of_peak = n as f64 * stepper.h;
            }
            previous = [previous[1], d];
            let limit = peak * (1.0 + END_TOLERANCE);
            if peak > 0.0 {
                if (2.0 * stepper.frame_energy() / k23).sqrt() <= limit {
                    return Ok(ChestImpact { peak_deflection: peak, time_of_peak, end_time: n as f64 * stepper.h, steps: n });
                }
                if !stepper.contact {
                    let internal = stepper.chest_internal_energy();
                    let reach = (2.0 * internal / k23).sqrt();
                    let (vc, xc) = ((m2 * s[4] + m3 * s[5]) / (m2 + m3), (m2 * s[1] + m3 * s[2]) / (m2 + m3));
                    if s[3] <= vc && s[0] <= xc - m3 / (m2 + m3) * reach && reach <= limit {
                        return Ok(ChestImpact { peak_deflection: peak, time_of_peak, end_time: n as f64 * stepper.h, steps: n });
                    }
                }
            }
        }
        Err(Error::SimulationUnfinished {
            what: format!("the chest model impact simulation (impactor {impactor_mass} kg at {speed} m/s)"),
            detail: format!("no end of the impact within {MAX_STEPS} steps of {:e} s", stepper.h),
        })
    }

    /// The peak chest deflection \[m\] of an impact ([`ChestModel::impact`]).
    ///
    /// # Errors
    /// As [`ChestModel::impact`].
    pub fn peak_deflection(&self, impactor_mass: f64, speed: f64) -> Result<f64> {
        Ok(self.impact(impactor_mass, speed)?.peak_deflection)
    }

    /// The impact speed [m/s] at which the peak deflection reaches the threshold:
    /// v_thr(m) = v_ref · d_max / peak(m, v_ref), v_ref = 1 m/s (homogeneity, module documentation). One
    /// simulation per call (about 10⁴ steps for the Lobdell parameters); for many masses use
    /// [`super::ChestThresholdCurve`].
    ///
    /// # Errors
    /// As [`ChestModel::impact`].
    pub fn threshold_speed(&self, impactor_mass: f64) -> Result<f64> {
        let peak = self.peak_deflection(impactor_mass, REFERENCE_SPEED)?;
        Ok(REFERENCE_SPEED * self.deflection_threshold_m / peak)
    }

    /// A one-line description for reports.
    pub fn describe(&self) -> String {
        format!(
            "{} ({}): m2 = {} kg, m3 = {} kg, k12 = {} N/m, k23 = {} N/m, c23 = {} N s/m, ke = {} N/m, ce = {} N s/m; peak deflection threshold {} mm",
            self.name,
            self.source,
            self.sternum_mass_kg,
            self.spine_mass_kg,
            self.interface_stiffness_n_per_m,
            self.chest_stiffness_n_per_m,
            self.chest_damping_ns_per_m,
            self.maxwell_stiffness_n_per_m,
            self.maxwell_damping_ns_per_m,
            self.deflection_threshold_m * 1e3
        )
    }
}

impl fmt::Display for ChestModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe())
    }
}

/// The exact piecewise-linear stepper of one impact.
struct Stepper<'a> {
    model: &'a ChestModel,
    inv_m1: f64,
    h: f64,
    a_contact: Transition,
    a_free: Transition,
    phi_contact: Transition,
    phi_free: Transition,
    s: State,
    contact: bool,
    time: f64,
}

impl<'a> Stepper<'a> {
    fn new(model: &'a ChestModel, inv_m1: f64, speed: f64) -> Self {
        let h = model.time_step(inv_m1);
        let a_contact = model.system_matrix(inv_m1, true);
        let a_free = model.system_matrix(inv_m1, false);
        let mut s = State::zeros();
        s[3] = speed;
        Self {
            model,
            inv_m1,
            h,
            phi_contact: (a_contact * h).exp(),
            phi_free: (a_free * h).exp(),
            a_contact,
            a_free,
            s,
            contact: true,
            time: 0.0,
        }
    }

    fn gap(s: &State) -> f64 {
        s[0] - s[1]
    }

    /// One step of length h, split where the contact changes.
    fn step(&mut self) {
        let phi = if self.contact { &self.phi_contact } else { &self.phi_free };
        let next = phi * self.s;
        let (g0, g1) = (Self::gap(&self.s), Self::gap(&next));
        let switches = if self.contact { g1 < 0.0 } else { g1 > 0.0 };
        if switches {
            // The fraction of the step before the switch, by linear interpolation of the gap.
            let tau = if g0 != g1 { (g0 / (g0 - g1)).clamp(0.0, 1.0) } else { 0.0 };
            let (a_now, a_then) = if self.contact { (&self.a_contact, &self.a_free) } else { (&self.a_free, &self.a_contact) };
            let at_switch = (a_now * (tau * self.h)).exp() * self.s;
            self.s = (a_then * ((1.0 - tau) * self.h)).exp() * at_switch;
            self.contact = !self.contact;
        } else {
            self.s = next;
        }
        self.time += self.h;
    }

    fn sample(&self) -> ChestSample {
        let s = &self.s;
        ChestSample {
            time: self.time,
            position: [s[0], s[1], s[2]],
            velocity: [s[3], s[4], s[5]],
            maxwell_force: s[6],
            in_contact: self.contact,
        }
    }

    /// Spring energy of the chest elements (k23, Maxwell) [J].
    fn chest_spring_energy(&self) -> f64 {
        let m = self.model;
        let d = self.s[1] - self.s[2];
        let maxwell = if m.maxwell_damping_ns_per_m > 0.0 { self.s[6] * self.s[6] / (2.0 * m.maxwell_stiffness_n_per_m) } else { 0.0 };
        0.5 * m.chest_stiffness_n_per_m * d * d + maxwell
    }

    /// The chest's internal energy in its own centre-of-mass frame [J].
    fn chest_internal_energy(&self) -> f64 {
        let m = self.model;
        let mu = m.sternum_mass_kg * m.spine_mass_kg / (m.sternum_mass_kg + m.spine_mass_kg);
        let dv = self.s[4] - self.s[5];
        0.5 * mu * dv * dv + self.chest_spring_energy()
    }

    /// The energy of the whole system in its centre-of-mass frame (for an infinite impactor: in the
    /// impactor's frame) [J]; it never increases.
    fn frame_energy(&self) -> f64 {
        let m = self.model;
        let s = &self.s;
        let (m2, m3) = (m.sternum_mass_kg, m.spine_mass_kg);
        let frame_velocity = if self.inv_m1 == 0.0 {
            s[3]
        } else {
            let m1 = 1.0 / self.inv_m1;
            (m1 * s[3] + m2 * s[4] + m3 * s[5]) / (m1 + m2 + m3)
        };
        let impactor = if self.inv_m1 == 0.0 { 0.0 } else { 0.5 / self.inv_m1 * (s[3] - frame_velocity).powi(2) };
        let g = Self::gap(s);
        let interface = if self.contact { 0.5 * m.interface_stiffness_n_per_m * g * g } else { 0.0 };
        impactor
            + 0.5 * m2 * (s[4] - frame_velocity).powi(2)
            + 0.5 * m3 * (s[5] - frame_velocity).powi(2)
            + interface
            + self.chest_spring_energy()
    }
}
