//! The S^1 reduction of a field on complex units: amplitudes and phase differences.

use super::ReductionError;
use crate::model::{FieldError, Model, ModelInfo, ParameterSpec, StateLayout, VectorField};
use crate::symmetry::SymmetryGroup;

/// A field on k complex units W_j = R_j e^{i phi_j}, equivariant under the common rotation
/// W -> e^{i theta} W, written in the 2k - 1 invariant coordinates
/// (R_1, ..., R_k, psi_2, ..., psi_k) with psi_j = phi_j - phi_1:
///
/// ```text
/// R_j'   = Re(conj(W_j) W_j') / R_j
/// phi_j' = Im(conj(W_j) W_j') / R_j^2,     psi_j' = phi_j' - phi_1'
/// ```
///
/// evaluated at the representative W_1 = R_1 (phi_1 = 0). Equilibria are the relative
/// equilibria (rigidly rotating states) of the complex field; their frequency is phi_1'.
pub struct PolarField<F> {
    inner: F,
    units: usize,
    info: ModelInfo,
    symmetry: SymmetryGroup,
}

impl<F: Model> PolarField<F> {
    /// The polar form of `inner`, which must have units of one complex coordinate and the
    /// phase rotation.
    pub fn new(inner: F) -> Result<Self, ReductionError> {
        let layout = inner.layout();
        if !(inner.symmetry().has_phase_rotation()
            && layout.unit_dimension == 2
            && layout.complex_offsets == [0])
        {
            return Err(ReductionError::NotComplexUnits);
        }
        let units = layout.units;
        let mut names: Vec<String> = (1..=units).map(|j| format!("R{j}")).collect();
        names.extend((2..=units).map(|j| format!("psi{j}")));
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let info = ModelInfo {
            name: format!("{} in polar coordinates", inner.info().name),
            version: inner.info().version.clone(),
            description: "amplitudes and phase differences".into(),
        };
        Ok(Self {
            inner,
            units,
            info,
            symmetry: SymmetryGroup::trivial(StateLayout::real_units(1, &names)),
        })
    }

    /// The field in Cartesian coordinates.
    pub fn inner(&self) -> &F {
        &self.inner
    }

    /// Cartesian representative (Re W_1, Im W_1, ...) with phi_1 = 0.
    pub fn to_cartesian(&self, y: &[f64]) -> Vec<f64> {
        let k = self.units;
        let mut w = vec![0.0; 2 * k];
        w[0] = y[0];
        for j in 1..k {
            let (s, c) = y[k + j - 1].sin_cos();
            w[2 * j] = y[j] * c;
            w[2 * j + 1] = y[j] * s;
        }
        w
    }

    /// Polar coordinates of a Cartesian state (phase differences wrapped to (-pi, pi]).
    pub fn from_cartesian(&self, w: &[f64]) -> Vec<f64> {
        let k = self.units;
        let phase = |j: usize| w[2 * j + 1].atan2(w[2 * j]);
        let mut y: Vec<f64> = (0..k).map(|j| w[2 * j].hypot(w[2 * j + 1])).collect();
        for j in 1..k {
            let mut psi = phase(j) - phase(0);
            while psi > std::f64::consts::PI {
                psi -= std::f64::consts::TAU;
            }
            while psi <= -std::f64::consts::PI {
                psi += std::f64::consts::TAU;
            }
            y.push(psi);
        }
        y
    }

    /// The rotation frequency phi_1' at y (for an equilibrium, the frequency of the relative
    /// equilibrium).
    pub fn frequency(&self, y: &[f64], p: &[f64]) -> Result<f64, FieldError> {
        let w = self.to_cartesian(y);
        let mut dw = vec![0.0; w.len()];
        self.inner.eval(&w, p, &mut dw)?;
        Ok(dw[1] / y[0])
    }
}

impl<F: Model> VectorField for PolarField<F> {
    fn dimension(&self) -> usize {
        2 * self.units - 1
    }

    fn parameters(&self) -> &[ParameterSpec] {
        self.inner.parameters()
    }

    fn eval(&self, y: &[f64], p: &[f64], dy: &mut [f64]) -> Result<(), FieldError> {
        let k = self.units;
        if let Some(j) = y[..k].iter().position(|&r| r.is_nan() || r <= 0.0) {
            return Err(FieldError::Domain(format!(
                "amplitude R{} = {} is not positive",
                j + 1,
                y[j]
            )));
        }
        let w = self.to_cartesian(y);
        let mut dw = vec![0.0; 2 * k];
        self.inner.eval(&w, p, &mut dw)?;
        let mut phase_rate = vec![0.0; k];
        for j in 0..k {
            let (u, v, du, dv) = (w[2 * j], w[2 * j + 1], dw[2 * j], dw[2 * j + 1]);
            let r = y[j];
            dy[j] = (u * du + v * dv) / r;
            phase_rate[j] = (u * dv - v * du) / (r * r);
        }
        for j in 1..k {
            dy[k + j - 1] = phase_rate[j] - phase_rate[0];
        }
        Ok(())
    }
}

impl<F: Model> Model for PolarField<F> {
    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn layout(&self) -> &StateLayout {
        self.symmetry.layout()
    }

    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }
}
