//! Zero sets of a function on a grid (marching squares), for drawing closed-form curves.

/// Segments ((x0, y0), (x1, y1)) approximating { (x, y) : g(x, y) = 0 } over the rectangle
/// `x_range` x `y_range`, sampled on a `resolution` x `resolution` grid. Within each cell the
/// crossing points on its edges are found by linear interpolation and joined pairwise.
pub fn zero_set(
    g: impl Fn(f64, f64) -> f64,
    x_range: (f64, f64),
    y_range: (f64, f64),
    resolution: usize,
) -> Vec<[(f64, f64); 2]> {
    let n = resolution.max(2);
    let x = |i: usize| x_range.0 + (x_range.1 - x_range.0) * i as f64 / (n - 1) as f64;
    let y = |j: usize| y_range.0 + (y_range.1 - y_range.0) * j as f64 / (n - 1) as f64;
    let values: Vec<f64> = (0..n)
        .flat_map(|j| (0..n).map(move |i| (i, j)))
        .map(|(i, j)| g(x(i), y(j)))
        .collect();
    let value = |i: usize, j: usize| values[j * n + i];
    let mut segments = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            // Corners counter-clockwise from (i, j).
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let mut crossings = Vec::with_capacity(4);
            for edge in 0..4 {
                let (a, b) = (corners[edge], corners[(edge + 1) % 4]);
                let (ga, gb) = (value(a.0, a.1), value(b.0, b.1));
                if !(ga.is_finite() && gb.is_finite()) || (ga > 0.0) == (gb > 0.0) {
                    continue;
                }
                let s = ga / (ga - gb);
                crossings.push((
                    x(a.0) + s * (x(b.0) - x(a.0)),
                    y(a.1) + s * (y(b.1) - y(a.1)),
                ));
            }
            for pair in crossings.chunks_exact(2) {
                segments.push([pair[0], pair[1]]);
            }
        }
    }
    segments
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_circle_is_found() {
        let segments = zero_set(|x, y| x * x + y * y - 1.0, (-2.0, 2.0), (-2.0, 2.0), 101);
        assert!(segments.len() > 50);
        for [a, b] in segments {
            for (x, y) in [a, b] {
                assert!((x.hypot(y) - 1.0).abs() < 2e-3);
            }
        }
    }
}
