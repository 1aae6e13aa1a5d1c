//! The reusable check f(g x) = g f(x) for random group elements and random states.

use crate::linalg::{max_difference, max_norm};
use crate::model::{FieldError, Model};
use crate::random::Random;

/// The worst violation found by [`check_equivariance`].
#[derive(Debug, Clone, PartialEq)]
pub struct EquivarianceViolation {
    /// max_i |f(g x)_i - (g f(x))_i| / max(1, |f(x)|_inf).
    pub relative_error: f64,
    /// The sample at which it occurred.
    pub sample: usize,
}

/// Evaluates max |f(g x) - g f(x)| / max(1, |f(x)|_inf) over `samples` random pairs of states
/// (components uniform in [-scale, scale]) and group elements, at parameters `p`.
///
/// Returns the worst sample; an equivariant field gives rounding-level values (~1e-15). A
/// non-finite evaluation gives a NaN error at the first sample where it occurs.
pub fn check_equivariance<M: Model + ?Sized>(
    model: &M,
    p: &[f64],
    samples: usize,
    scale: f64,
    rng: &mut Random,
) -> Result<EquivarianceViolation, FieldError> {
    let group = model.symmetry();
    let n = model.dimension();
    let (mut x, mut gx, mut fx, mut gfx, mut fgx) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut worst = EquivarianceViolation {
        relative_error: 0.0,
        sample: 0,
    };
    for sample in 0..samples {
        x.iter_mut()
            .for_each(|v| *v = rng.uniform_in(-scale, scale));
        let g = group.random_element(rng);
        model.eval(&x, p, &mut fx)?;
        group.act(&g, &fx, &mut gfx);
        group.act(&g, &x, &mut gx);
        model.eval(&gx, p, &mut fgx)?;
        let error = max_difference(&fgx, &gfx) / max_norm(&fx).max(1.0);
        if error.is_nan() {
            return Ok(EquivarianceViolation {
                relative_error: f64::NAN,
                sample,
            });
        }
        if error > worst.relative_error {
            worst = EquivarianceViolation {
                relative_error: error,
                sample,
            };
        }
    }
    Ok(worst)
}
