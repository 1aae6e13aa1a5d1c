//! Domain walls: where neighbouring grid points belong to different clusters.

use crate::symmetry::Membership;

/// The domain walls of a clustered field on a periodic grid of `shape` (n, or n_x x n_y with
/// x fastest) and spacing `spacing`.
///
/// In 1D the count of label changes between neighbours around the ring (even on a ring: each
/// plateau is bounded by two walls); in 2D the interface length, the number of neighbouring
/// pairs (along x and along y, periodically) with different labels times the spacing.
pub fn domain_walls(membership: &Membership, shape: &[usize], spacing: f64) -> f64 {
    let label = |k: usize| membership.cluster_of(k);
    match *shape {
        [n] => (0..n).filter(|&k| label(k) != label((k + 1) % n)).count() as f64,
        [nx, ny] => {
            let mut pairs = 0usize;
            for iy in 0..ny {
                for ix in 0..nx {
                    let k = iy * nx + ix;
                    pairs += usize::from(label(k) != label(iy * nx + (ix + 1) % nx));
                    pairs += usize::from(label(k) != label(((iy + 1) % ny) * nx + ix));
                }
            }
            pairs as f64 * spacing
        }
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_with_three_plateaus_has_the_walls_between_them() {
        // labels 0 0 1 1 1 0 2 2 | (ring) -> changes at 1|2, 4|5, 5|6, 7|0.
        let m = Membership::new(vec![0, 0, 1, 1, 1, 0, 2, 2]).unwrap();
        assert_eq!(domain_walls(&m, &[8], 0.1), 4.0);
        let uniform = Membership::new(vec![0; 8]).unwrap();
        assert_eq!(domain_walls(&uniform, &[8], 0.1), 0.0);
    }

    #[test]
    fn a_stripe_on_the_torus_has_two_interfaces_of_the_domain_length() {
        // 4 x 4, columns 0 and 1 in cluster 1: two vertical interfaces of length 4 h.
        let labels = (0..16).map(|k| usize::from(k % 4 < 2)).collect();
        let m = Membership::new(labels).unwrap();
        assert!((domain_walls(&m, &[4, 4], 0.25) - 2.0).abs() < 1e-15);
        // A single point in cluster 1: a square of perimeter 4 h.
        let mut labels = vec![0; 16];
        labels[5] = 1;
        let m = Membership::new(labels).unwrap();
        assert!((domain_walls(&m, &[4, 4], 0.25) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn interfaces_across_the_periodic_edges_are_counted() {
        // 5 x 5, spacing 0.2: a point at (2, 3) away from the edges has perimeter 4 h.
        let mut labels = vec![0; 25];
        labels[3 * 5 + 2] = 1;
        let m = Membership::new(labels).unwrap();
        assert!((domain_walls(&m, &[5, 5], 0.2) - 0.8).abs() < 1e-15);
        // Points at (4, 1) and (0, 1) are neighbours through the x edge, and (2, 4) and
        // (2, 0) through the y edge: two dominoes, 6 h of interface each.
        let mut labels = vec![0; 25];
        for k in [5 + 4, 5, 4 * 5 + 2, 2] {
            labels[k] = 1;
        }
        let m = Membership::new(labels).unwrap();
        assert!((domain_walls(&m, &[5, 5], 0.2) - 2.4).abs() < 1e-12);
    }
}
