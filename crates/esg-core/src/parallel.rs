//! Data parallelism behind the `parallel` feature (rayon, on by default): an order-preserving map over
//! independent items. Each item is computed by the same code whichever thread runs it, so the results
//! are bit-identical to the serial ones (tested in `tests/parallel.rs`).

/// `items.map(f)` collected in order, in parallel when the `parallel` feature is on; the first error
/// (in item order) is returned.
pub(crate) fn try_map<T: Sync, R: Send, E: Send>(items: &[T], f: impl Fn(&T) -> Result<R, E> + Sync + Send) -> Result<Vec<R>, E> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter().map(f).collect::<Vec<_>>().into_iter().collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.iter().map(f).collect()
    }
}

/// Per-thread states kept between parallel maps, so that a map on a hot path does not make them
/// again: [`StatePool::map`] lends each work split a state from the pool (or a fresh one) and takes it
/// back when the split ends.
#[derive(Debug)]
pub(crate) struct StatePool<S> {
    idle: std::sync::Mutex<Vec<S>>,
}

/// A state lent by a [`StatePool`], returned to it on drop.
struct Lease<'a, S> {
    pool: &'a StatePool<S>,
    state: Option<S>,
}

impl<S> Drop for Lease<'_, S> {
    fn drop(&mut self) {
        if let Some(state) = self.state.take() {
            self.pool.idle.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(state);
        }
    }
}

impl<S: Send> StatePool<S> {
    /// An empty pool.
    pub(crate) fn new() -> Self {
        Self { idle: std::sync::Mutex::new(Vec::new()) }
    }

    /// `items.map(f)` collected in order, in parallel when the `parallel` feature is on, each work
    /// split with a state of the pool, or one `make` makes when none is idle (rayon's `map_init`).
    pub(crate) fn map<T: Sync, R: Send>(
        &self,
        items: &[T],
        make: impl Fn() -> S + Sync + Send,
        f: impl Fn(&mut S, &T) -> R + Sync + Send,
    ) -> Vec<R> {
        let lend = || {
            let idle = self.idle.lock().unwrap_or_else(std::sync::PoisonError::into_inner).pop();
            Lease { pool: self, state: Some(idle.unwrap_or_else(&make)) }
        };
        let apply = |lease: &mut Lease<'_, S>, item: &T| match lease.state.as_mut() {
            Some(state) => f(state, item),
            None => unreachable!("a lease holds its state until it is dropped"),
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            items.par_iter().map_init(lend, apply).collect()
        }
        #[cfg(not(feature = "parallel"))]
        {
            let mut lease = lend();
            items.iter().map(|item| apply(&mut lease, item)).collect()
        }
    }
}

/// [`try_map`] with per-thread state made by `init` (rayon's `map_init`: one state per work split,
/// reused across the items it maps).
pub(crate) fn try_map_init<T: Sync, S, R: Send, E: Send>(
    items: &[T],
    init: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, &T) -> Result<R, E> + Sync + Send,
) -> Result<Vec<R>, E> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter().map_init(init, f).collect::<Vec<_>>().into_iter().collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut state = init();
        items.iter().map(|item| f(&mut state, item)).collect()
    }
}
