//! The stage structure of an optimal-control NLP, as the problem states it to the SQP method
//! ([`crate::optim::Nlp::stage_layout`]): which variables are the states s_k and the controls u_k of
//! each stage, and which equality rows are the initial conditions and the dynamics
//!
//! ```text
//!   s_0 − s_start = 0                              (the initial rows)
//!   s_{k+1} − f_k(s_k, u_k) = 0,   k = 0 … N − 1   (the dynamics rows of stage k)
//! ```
//!
//! With it the SQP can condense the states out of the equality-constrained QP on the active set
//! and take Newton's step with the problem's own Hessian ([`super::eqp`],
//! [`crate::optim::SqpSettingsBuilder::eqp_step`]).
//!
//! **The contract**, checked against the Jacobian's pattern when a solve starts (a layout that
//! breaks it is an error, not a silent fallback):
//!
//! - every variable is a state or a control of exactly one stage (or a final state);
//! - `initial_rows[i]` is an equality row whose only Jacobian entry is on `stages[0].states[i]`,
//!   with the value +1 (the values are checked at every use): every state of the first stage is
//!   fixed;
//! - `stages[k].dynamics_rows[i]` is an equality row with the entry +1 on the i-th state of the
//!   next stage (`stages[k + 1].states[i]`, or `final_states[i]` after the last stage) and its
//!   other entries only on `stages[k].states` and `stages[k].controls`.
//!
//! A free initial quantity (such as a free final time copied along the stages) is a control of the
//! first stage and a state of the later ones, tied by the dynamics row T_{k+1} − T_k = 0.

/// One stage of a [`StageLayout`]: the states s_k, the controls u_k and the dynamics rows that define
/// the next stage's states from them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Stage {
    /// Variable indices of the states s_k.
    pub states: Vec<usize>,
    /// Variable indices of the controls u_k.
    pub controls: Vec<usize>,
    /// Constraint rows s_{k+1,i} − f_{k,i}(s_k, u_k) = 0, one per state of the next stage, in its
    /// order.
    pub dynamics_rows: Vec<usize>,
}

/// The stages of an optimal-control NLP (see the [module documentation](self)).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StageLayout {
    /// Constraint rows s_0,i − s_start,i = 0, one per state of the first stage, in its order.
    pub initial_rows: Vec<usize>,
    /// The stages k = 0 … N − 1.
    pub stages: Vec<Stage>,
    /// Variable indices of the final states s_N.
    pub final_states: Vec<usize>,
}

impl StageLayout {
    /// The states of stage `k` (k ≤ N; `final_states` for k = N).
    pub fn states(&self, k: usize) -> &[usize] {
        self.stages.get(k).map_or(&self.final_states[..], |s| &s.states[..])
    }
}
