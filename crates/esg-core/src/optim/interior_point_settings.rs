//! The settings of the interior-point method, made through a validated builder.
//!
//! ```
//! use esg_core::optim::InteriorPointSettings;
//!
//! let settings = InteriorPointSettings::builder().tolerance(1e-8).max_iterations(200).build()?;
//! assert_eq!(settings.max_iterations(), 200);
//! assert!(InteriorPointSettings::builder().initial_barrier(0.0).build().is_err()); // μ₀ must be positive
//! # Ok::<(), esg_core::Error>(())
//! ```

use crate::error::{Error, Result};

/// The settings of [`InteriorPointSolver`](crate::optim::InteriorPointSolver). Build them with
/// [`InteriorPointSettings::builder`]; [`InteriorPointSettings::default`] is the builder's defaults.
/// The names of the parameters are those of Wächter & Biegler, Math. Program. 106 (2006), whose
/// defaults (IPOPT's) they take unless said otherwise.
#[derive(Clone, Debug, PartialEq)]
pub struct InteriorPointSettings {
    pub(crate) tol_stationarity: f64,
    pub(crate) tol_feasibility: f64,
    pub(crate) tol_complementarity: f64,
    pub(crate) max_iterations: usize,
    pub(crate) time_limit: f64,
    pub(crate) initial_barrier: f64,
    pub(crate) warm_barrier: f64,
    pub(crate) bound_push: f64,
    pub(crate) verbose: bool,
}

impl Default for InteriorPointSettings {
    fn default() -> Self {
        InteriorPointSettingsBuilder::new().settings
    }
}

impl InteriorPointSettings {
    /// A builder with the defaults.
    pub fn builder() -> InteriorPointSettingsBuilder {
        InteriorPointSettingsBuilder::new()
    }

    /// Tolerance on the scaled stationarity (the measure of [`crate::optim::KktResiduals`]).
    pub fn tol_stationarity(&self) -> f64 {
        self.tol_stationarity
    }

    /// Tolerance on the largest constraint violation (absolute, in the constraints' units).
    pub fn tol_feasibility(&self) -> f64 {
        self.tol_feasibility
    }

    /// Tolerance on the scaled complementarity; the barrier parameter is driven to a tenth of it.
    pub fn tol_complementarity(&self) -> f64 {
        self.tol_complementarity
    }

    /// The largest number of iterations (Newton steps on the barrier problems).
    pub fn max_iterations(&self) -> usize {
        self.max_iterations
    }

    /// Wall-clock limit in seconds (∞ for none).
    pub fn time_limit(&self) -> f64 {
        self.time_limit
    }

    /// The barrier parameter μ₀ of a cold start (IPOPT's 0.1).
    pub fn initial_barrier(&self) -> f64 {
        self.initial_barrier
    }

    /// The barrier parameter of a warm start from given multipliers, and the least distance
    /// (relative, κ₁ of the bound push) its variables are moved inside their bounds.
    pub fn warm_barrier(&self) -> f64 {
        self.warm_barrier
    }

    /// κ₁ = κ₂ of the initial point's push inside its bounds (IPOPT's `bound_push`, `bound_frac`).
    pub fn bound_push(&self) -> f64 {
        self.bound_push
    }

    /// Whether each iteration is printed to standard error.
    pub fn verbose(&self) -> bool {
        self.verbose
    }
}

/// The builder of [`InteriorPointSettings`]; [`InteriorPointSettingsBuilder::build`] checks the values.
#[derive(Clone, Debug)]
pub struct InteriorPointSettingsBuilder {
    settings: InteriorPointSettings,
}

impl Default for InteriorPointSettingsBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl InteriorPointSettingsBuilder {
    /// The defaults: tolerances 10⁻⁸, 3000 iterations, no time limit, μ₀ = 0.1, a warm start at
    /// μ = 10⁻⁴, bound push 10⁻².
    pub fn new() -> Self {
        Self {
            settings: InteriorPointSettings {
                tol_stationarity: 1e-8,
                tol_feasibility: 1e-8,
                tol_complementarity: 1e-8,
                max_iterations: 3000,
                time_limit: f64::INFINITY,
                initial_barrier: 0.1,
                warm_barrier: 1e-4,
                bound_push: 1e-2,
                verbose: false,
            },
        }
    }

    /// All three tolerances at once.
    pub fn tolerance(mut self, tol: f64) -> Self {
        self.settings.tol_stationarity = tol;
        self.settings.tol_feasibility = tol;
        self.settings.tol_complementarity = tol;
        self
    }

    /// See [`InteriorPointSettings::tol_stationarity`].
    pub fn tol_stationarity(mut self, tol: f64) -> Self {
        self.settings.tol_stationarity = tol;
        self
    }

    /// See [`InteriorPointSettings::tol_feasibility`].
    pub fn tol_feasibility(mut self, tol: f64) -> Self {
        self.settings.tol_feasibility = tol;
        self
    }

    /// See [`InteriorPointSettings::tol_complementarity`].
    pub fn tol_complementarity(mut self, tol: f64) -> Self {
        self.settings.tol_complementarity = tol;
        self
    }

    /// See [`InteriorPointSettings::max_iterations`].
    pub fn max_iterations(mut self, iterations: usize) -> Self {
        self.settings.max_iterations = iterations;
        self
    }

    /// See [`InteriorPointSettings::time_limit`].
    pub fn time_limit(mut self, seconds: f64) -> Self {
        self.settings.time_limit = seconds;
        self
    }

    /// See [`InteriorPointSettings::initial_barrier`].
    pub fn initial_barrier(mut self, mu: f64) -> Self {
        self.settings.initial_barrier = mu;
        self
    }

    /// See [`InteriorPointSettings::warm_barrier`].
    pub fn warm_barrier(mut self, mu: f64) -> Self {
        self.settings.warm_barrier = mu;
        self
    }

    /// See [`InteriorPointSettings::bound_push`].
    pub fn bound_push(mut self, kappa: f64) -> Self {
        self.settings.bound_push = kappa;
        self
    }

    /// See [`InteriorPointSettings::verbose`].
    pub fn verbose(mut self, verbose: bool) -> Self {
        self.settings.verbose = verbose;
        self
    }

    /// The settings, or [`Error::OutOfRange`] / [`Error::NotFinite`] naming the first bad value.
    pub fn build(self) -> Result<InteriorPointSettings> {
        let s = self.settings;
        let check = |what: &str, value: f64, ok: bool, requirement: &str| -> Result<()> {
            if value.is_nan() {
                Err(Error::NotFinite { what: format!("interior-point setting {what}"), value })
            } else if ok {
                Ok(())
            } else {
                Err(Error::OutOfRange { what: format!("interior-point setting {what}"), requirement: requirement.to_owned(), value })
            }
        };
        let positive = |v: f64| v.is_finite() && v > 0.0;
        check("tol_stationarity", s.tol_stationarity, positive(s.tol_stationarity), "positive and finite")?;
        check("tol_feasibility", s.tol_feasibility, positive(s.tol_feasibility), "positive and finite")?;
        check("tol_complementarity", s.tol_complementarity, positive(s.tol_complementarity), "positive and finite")?;
        check("max_iterations", s.max_iterations as f64, s.max_iterations >= 1, "at least 1")?;
        check("time_limit", s.time_limit, s.time_limit > 0.0, "positive")?;
        check("initial_barrier", s.initial_barrier, positive(s.initial_barrier), "positive and finite")?;
        check("warm_barrier", s.warm_barrier, positive(s.warm_barrier), "positive and finite")?;
        check("bound_push", s.bound_push, s.bound_push > 0.0 && s.bound_push < 0.5, "in (0, 0.5)")?;
        Ok(s)
    }
}
