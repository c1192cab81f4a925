//! The order in which a sweep chains its warm starts over the directions.
//!
//! A warm start helps only from a nearby direction. Around the circle (two task axes) the
//! directions come in order, each beside the last. On the Fibonacci sphere of
//! [`crate::directions`] consecutive indices are 137.5° apart in azimuth (the golden angle), so
//! index order would start every solve from a far direction. In three task axes the chain follows a
//! greedy nearest-neighbour tour instead: from the first direction, always the unvisited one with
//! the smallest angle to the current one (ties to the lower index).

/// The order of the warm-start chain over `directions` (unit vectors): the given order for fewer
/// than three components, else the nearest-neighbour tour from the first direction (see the
/// [module documentation](self)). A permutation of `0..directions.len()`.
pub fn warm_start_tour(directions: &[Vec<f64>]) -> Vec<usize> {
    let count = directions.len();
    if directions.first().is_none_or(|u| u.len() < 3) {
        return (0..count).collect();
    }
    let mut visited = vec![false; count];
    let mut tour = Vec::with_capacity(count);
    let mut current = 0;
    visited[0] = true;
    tour.push(0);
    while tour.len() < count {
        let here = &directions[current];
        let mut best: Option<(usize, f64)> = None;
        for (i, u) in directions.iter().enumerate().filter(|(i, _)| !visited[*i]) {
            let cosine: f64 = here.iter().zip(u).map(|(a, b)| a * b).sum();
            if best.is_none_or(|(_, c)| cosine > c) {
                best = Some((i, cosine));
            }
        }
        let Some((next, _)) = best else { break };
        visited[next] = true;
        tour.push(next);
        current = next;
    }
    tour
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sets::directions;

    fn mean_step(dirs: &[Vec<f64>], order: &[usize]) -> f64 {
        let angle = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>().clamp(-1.0, 1.0).acos();
        order.windows(2).map(|w| angle(&dirs[w[0]], &dirs[w[1]])).sum::<f64>() / (order.len() - 1) as f64
    }

    /// On the 100-direction Fibonacci sphere the tour is a permutation whose steps are short: their
    /// mean is within 1.5× of the spacing √(4π/100) of the points, where index order steps about
    /// 2 rad on average.
    #[test]
    fn tour_of_the_sphere_takes_short_steps() {
        let dirs = directions(3, 100).unwrap();
        let tour = warm_start_tour(&dirs);
        let mut sorted = tour.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..100).collect::<Vec<_>>());
        assert_eq!(tour[0], 0);
        let spacing = (4.0 * std::f64::consts::PI / 100.0).sqrt();
        let (by_tour, by_index) = (mean_step(&dirs, &tour), mean_step(&dirs, &(0..100).collect::<Vec<_>>()));
        assert!(by_tour < 1.5 * spacing, "tour steps {by_tour} rad, spacing {spacing}");
        assert!(by_index > 3.0 * by_tour, "index order steps {by_index} rad against the tour's {by_tour}");
    }

    /// Around the circle the order is the given one.
    #[test]
    fn circle_keeps_its_order() {
        let dirs = directions(2, 12).unwrap();
        assert_eq!(warm_start_tour(&dirs), (0..12).collect::<Vec<_>>());
        assert!(warm_start_tour(&[]).is_empty());
    }
}
