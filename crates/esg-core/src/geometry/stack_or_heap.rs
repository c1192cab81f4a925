//! A scratch slice that lives on the stack for the usual sizes and on the heap only beyond them.
//!
//! The per-waypoint paths (zonotope facets, Jacobi sweeps, subspace ordering) need short work arrays
//! whose length is the number of joints or of task dimensions: at most a few tens, so a fixed array
//! on the caller's stack holds them without allocation; longer chains still work, through a `Vec`.

/// The first `len` entries of `stack`, each set to `fill`, if they fit; else `heap` resized to `len`
/// copies of `fill`. Both buffers are the caller's, so the slice borrows from one of them.
pub(crate) fn stack_or_heap<'a, T: Copy, const N: usize>(stack: &'a mut [T; N], heap: &'a mut Vec<T>, len: usize, fill: T) -> &'a mut [T] {
    if len <= N {
        let slice = &mut stack[..len];
        slice.fill(fill);
        slice
    } else {
        heap.clear();
        heap.resize(len, fill);
        heap
    }
}

#[cfg(test)]
mod tests {
    use super::stack_or_heap;

    #[test]
    fn short_slices_use_the_stack_and_long_ones_the_heap() {
        let (mut stack, mut heap) = ([7.0; 4], Vec::new());
        let short = stack_or_heap(&mut stack, &mut heap, 3, 0.5);
        assert_eq!(short, &[0.5; 3]);
        assert!(heap.is_empty());
        let (mut stack, mut heap) = ([7.0; 4], Vec::new());
        let long = stack_or_heap(&mut stack, &mut heap, 6, 0.5);
        assert_eq!(long, &[0.5; 6]);
        assert_eq!(stack, [7.0; 4]);
    }
}
