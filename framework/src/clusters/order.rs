//! The Kuramoto order parameter of an ensemble of oscillators.

use crate::model::StateLayout;

/// R = |(1/N) sum_k z_k / |z_k||, with z_k the first complex coordinate of unit k: 1 when
/// all phases agree, 0 for phases spread evenly (the anti-phase state of two clusters).
/// Units at the origin have no phase and are left out of the sum (but not of N). `None`
/// for a model whose units have no complex coordinate.
pub fn order_parameter(layout: &StateLayout, x: &[f64]) -> Option<f64> {
    let &offset = layout.complex_offsets.first()?;
    let d = layout.unit_dimension;
    let units = x.len() / d;
    if units == 0 {
        return None;
    }
    let (mut re, mut im) = (0.0, 0.0);
    for unit in x.chunks_exact(d) {
        let (a, b) = (unit[offset], unit[offset + 1]);
        let r = a.hypot(b);
        if r > 0.0 {
            re += a / r;
            im += b / r;
        }
    }
    Some(re.hypot(im) / units as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synchronized_phases_give_one_and_balanced_opposites_zero() {
        let layout = StateLayout::complex_units(4, "z");
        let same = [2.0, 0.0, 0.5, 0.0, 3.0, 0.0, 1.0, 0.0];
        assert!((order_parameter(&layout, &same).unwrap() - 1.0).abs() < 1e-15);
        let opposite = [1.0, 0.0, -2.0, 0.0, 0.0, 1.0, 0.0, -0.5];
        assert!(order_parameter(&layout, &opposite).unwrap() < 1e-15);
        // Three at phase 0, one at phase pi / 2: |3 + i| / 4.
        let three_one = [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 7.0];
        let r = order_parameter(&layout, &three_one).unwrap();
        assert!((r - 10f64.sqrt() / 4.0).abs() < 1e-15, "{r}");
        let real = StateLayout::real_units(2, &["x"]);
        assert_eq!(order_parameter(&real, &[1.0, 2.0]), None);
    }
}
