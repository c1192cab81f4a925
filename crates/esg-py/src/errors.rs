//! The one Python exception of esg, and the mapping from esg-core errors to it.

use pyo3::exceptions::{PyException, PyValueError};
use pyo3::PyErr;

pyo3::create_exception!(
    esg,
    EsgError,
    PyException,
    "An error reported by esg-core (bad URDF, unknown link, missing velocity limit, non-finite value, ...).\n\n\
     The message is the esg-core error text, the same line the `esg` command line prints."
);

/// `esg_core::Error` → `esg.EsgError(message)`, except a vector of the wrong length (a shape error:
/// `ValueError`, with the same message). The message is the error and its causes on one line, joined
/// by ": " ([`esg_core::error::report`]), so that a file that cannot be read still names the operating
/// system's reason and a malformed URDF the parser's.
pub(crate) fn esg_error(error: esg_core::Error) -> PyErr {
    let message = esg_core::error::report(&error);
    match error {
        esg_core::Error::WrongLength { .. } => PyValueError::new_err(message),
        _ => EsgError::new_err(message),
    }
}

/// An `EsgError` with a message written by the bindings (for argument values esg-core has no parser
/// for, such as the sense "both"), in the style of the esg-core messages.
pub(crate) fn esg_error_msg(message: impl Into<String>) -> PyErr {
    EsgError::new_err(message.into())
}

/// A `ValueError` (wrong array shape or inconsistent arguments).
pub(crate) fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// `?` on esg-core results.
pub(crate) trait IntoPyResult<T> {
    /// Maps the esg-core error to `EsgError`.
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPyResult<T> for esg_core::Result<T> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(esg_error)
    }
}
