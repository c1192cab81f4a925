//! A compressed-sparse-column matrix whose pattern is fixed once and whose values are rewritten in
//! place, built from a list of (row, column) entries that may repeat.
//!
//! A nonlinear program states the pattern of its constraint Jacobian (and Hessian) once, as a list of
//! entries in an order of its choosing, and then writes the values in that same order at every
//! iterate — the convention of IPOPT's `eval_jac_g` (Wächter & Biegler 2006). [`SparseMatrix`] turns
//! that list into a `clarabel::algebra::CscMatrix` and remembers, for every entry of the list, which
//! stored nonzero it lands in, so that [`SparseMatrix::set_values`] is one pass without allocation.
//! Repeated entries are summed. Entries stay in the pattern even when their value is zero: the pattern
//! never changes, which is what lets Clarabel reuse its factorization structure
//! ([`crate::optim::QpSubproblem`]).

use clarabel::algebra::CscMatrix;

use crate::error::{Error, Result};

/// A sparse `nrows × ncols` matrix in compressed-sparse-column form with a fixed pattern.
#[derive(Clone, Debug)]
pub struct SparseMatrix {
    csc: CscMatrix<f64>,
    /// For entry `k` of the list the matrix was built from, its index in `csc.nzval`.
    entry_to_nonzero: Vec<usize>,
}

impl SparseMatrix {
    /// The pattern of the listed `(row, column)` entries; repeated entries share one stored nonzero
    /// (their values are summed by [`SparseMatrix::set_values`]). All values start at zero.
    ///
    /// An entry outside `nrows × ncols` is an [`Error::OutOfRange`]; `what` names the matrix in it.
    pub fn from_entries(what: &str, nrows: usize, ncols: usize, entries: &[(usize, usize)]) -> Result<Self> {
        if let Some(&(r, c)) = entries.iter().find(|&&(r, c)| r >= nrows || c >= ncols) {
            return Err(Error::OutOfRange {
                what: format!("{what} entry ({r}, {c})"),
                requirement: format!("inside the {nrows}×{ncols} matrix"),
                value: if r >= nrows { r as f64 } else { c as f64 },
            });
        }
        Ok(Self::build(nrows, ncols, entries))
    }

    /// The upper triangle of a symmetric `n × n` matrix: an entry `(i, j)` with `i > j` stands for
    /// `(j, i)`. This is the form Clarabel takes for the quadratic term.
    pub fn symmetric_upper_from_entries(what: &str, n: usize, entries: &[(usize, usize)]) -> Result<Self> {
        let mirrored: Vec<(usize, usize)> = entries.iter().map(|&(r, c)| (r.min(c), r.max(c))).collect();
        Self::from_entries(what, n, n, &mirrored)
    }

    fn build(nrows: usize, ncols: usize, entries: &[(usize, usize)]) -> Self {
        // Sort the entry numbers by (column, row); equal neighbours are one nonzero.
        let mut order: Vec<usize> = (0..entries.len()).collect();
        order.sort_unstable_by_key(|&k| (entries[k].1, entries[k].0));
        let mut colptr = vec![0usize; ncols + 1];
        let mut rowval = Vec::with_capacity(entries.len());
        let mut entry_to_nonzero = vec![0usize; entries.len()];
        let mut previous: Option<(usize, usize)> = None;
        for &k in &order {
            let (r, c) = entries[k];
            if previous != Some((r, c)) {
                rowval.push(r);
                colptr[c + 1] += 1;
                previous = Some((r, c));
            }
            entry_to_nonzero[k] = rowval.len() - 1;
        }
        for c in 0..ncols {
            colptr[c + 1] += colptr[c];
        }
        let nnz = rowval.len();
        Self { csc: CscMatrix::new(nrows, ncols, colptr, rowval, vec![0.0; nnz]), entry_to_nonzero }
    }

    /// Overwrites the values: `values[k]` belongs to entry `k` of the list the matrix was built from
    /// (repeated entries summed). `values` must have one value per listed entry.
    pub fn set_values(&mut self, values: &[f64]) -> Result<()> {
        crate::error::ensure_len("sparse matrix values", values, self.entry_to_nonzero.len())?;
        self.csc.nzval.fill(0.0);
        for (&v, &k) in values.iter().zip(&self.entry_to_nonzero) {
            self.csc.nzval[k] += v;
        }
        Ok(())
    }

    /// The number of listed entries (the length [`SparseMatrix::set_values`] expects).
    pub fn entries(&self) -> usize {
        self.entry_to_nonzero.len()
    }

    /// The stored nonzero that listed entry `k` lands in, if `k` is a listed entry.
    pub fn nonzero_of_entry(&self, k: usize) -> Option<usize> {
        self.entry_to_nonzero.get(k).copied()
    }

    /// The matrix in Clarabel's form.
    pub fn csc(&self) -> &CscMatrix<f64> {
        &self.csc
    }

    /// The stored nonzeros, column by column.
    pub fn values(&self) -> &[f64] {
        &self.csc.nzval
    }

    /// The stored nonzeros, to be written in place (the pattern stays).
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.csc.nzval
    }

    /// Rows.
    pub fn nrows(&self) -> usize {
        self.csc.m
    }

    /// Columns.
    pub fn ncols(&self) -> usize {
        self.csc.n
    }

    /// Stored nonzeros (after summing repeated entries).
    pub fn nnz(&self) -> usize {
        self.csc.nzval.len()
    }

    /// The stored nonzeros as `(row, column, index into values)`, column by column.
    pub fn iter_nonzeros(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        (0..self.csc.n).flat_map(move |c| (self.csc.colptr[c]..self.csc.colptr[c + 1]).map(move |k| (self.csc.rowval[k], c, k)))
    }

    /// y ← y + A x. `x` has `ncols` entries and `y` has `nrows`; shorter slices are read or written
    /// only as far as they reach (the caller's sizes are checked where they come from the user).
    pub fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        for (c, &xc) in x.iter().enumerate().take(self.csc.n) {
            if xc != 0.0 {
                for k in self.csc.colptr[c]..self.csc.colptr[c + 1] {
                    if let Some(yr) = y.get_mut(self.csc.rowval[k]) {
                        *yr += self.csc.nzval[k] * xc;
                    }
                }
            }
        }
    }

    /// y ← y + Aᵀ x.
    pub fn mul_transpose_add(&self, x: &[f64], y: &mut [f64]) {
        for (c, yc) in y.iter_mut().enumerate().take(self.csc.n) {
            let mut sum = 0.0;
            for k in self.csc.colptr[c]..self.csc.colptr[c + 1] {
                sum += self.csc.nzval[k] * x.get(self.csc.rowval[k]).copied().unwrap_or(0.0);
            }
            *yc += sum;
        }
    }

    /// y ← y + S x, where this matrix holds the upper triangle of the symmetric S.
    pub fn symmetric_upper_mul_add(&self, x: &[f64], y: &mut [f64]) {
        for (r, c, k) in self.iter_nonzeros() {
            let v = self.csc.nzval[k];
            if let (Some(&xc), Some(&xr)) = (x.get(c), x.get(r)) {
                if let Some(yr) = y.get_mut(r) {
                    *yr += v * xc;
                }
                if r != c {
                    if let Some(yc) = y.get_mut(c) {
                        *yc += v * xr;
                    }
                }
            }
        }
    }
}
