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

/// `items.map(f)` collected in order with per-thread state made by `init` (rayon's `map_init`: one
/// state per work split, reused across the items it maps), in parallel when the `parallel` feature
/// is on.
pub(crate) fn map_init<T: Sync, S, R: Send>(
    items: &[T],
    init: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, &T) -> R + Sync + Send,
) -> Vec<R> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter().map_init(init, f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut state = init();
        items.iter().map(|item| f(&mut state, item)).collect()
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
