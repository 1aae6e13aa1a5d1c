//! Symmetry as data: the groups a model declares and their action on states.
//!
//! A model declares a [`SymmetryGroup`], a direct product of [`GroupFactor`]s acting on its
//! [`StateLayout`]: the symmetric group S_N permuting N identical units, the translations and
//! reflections of a periodic lattice of units ([`Lattice`]: Z_n, D_n, the torus and the
//! square), and the phase rotation S^1 acting on every complex coordinate. Continuous factors
//! have [`Generator`]s. Everything symmetric in the framework (equivariance
//! checks, neutral modes, cluster subspaces) is derived from this declaration.

mod equivariance;
mod generator;
mod lattice;
mod membership;
mod partition;
pub mod permutation;
pub mod phase_rotation;
mod twisted;

pub use equivariance::{check_equivariance, EquivarianceViolation};
pub use generator::{continuous_generators, moving_generators, Generator, Translation};
pub use lattice::Lattice;
pub use membership::Membership;
pub use partition::{cluster_number, FixedSubspace, Partition, PartitionError};
pub use permutation::Permutation;
pub use twisted::TwistedPair;

use crate::model::StateLayout;
use crate::random::Random;

/// One factor of a product group.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GroupFactor {
    /// S_N: all permutations of the N units of the layout.
    SymmetricGroup,
    /// S^1: W -> e^{i phi} W on every complex coordinate of the layout, the same phi for all.
    PhaseRotation,
    /// The cyclic translations of the units on a periodic lattice (Z_n on a ring, Z_n x Z_m
    /// on a torus).
    LatticeTranslations(Lattice),
    /// The reflections of a periodic lattice's axes (with translations: D_n per axis), and on
    /// a square torus the exchange of its axes.
    LatticeReflections(Lattice),
}

/// The symmetry group of a model: a direct product of factors acting on one layout.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SymmetryGroup {
    layout: StateLayout,
    factors: Vec<GroupFactor>,
}

/// One element of a [`SymmetryGroup`]: a permutation of units (if a factor permutes units: S_N
/// or a lattice group; their elements composed into one) followed by a phase rotation (if S^1
/// is a factor). The two commute.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupElement {
    /// The permutation of units, `None` when no factor permutes units.
    pub permutation: Option<Permutation>,
    /// The rotation angle phi, zero when the group has no S^1 factor.
    pub phase: f64,
}

impl SymmetryGroup {
    /// The trivial group: no symmetry.
    pub fn trivial(layout: StateLayout) -> Self {
        Self {
            layout,
            factors: Vec::new(),
        }
    }

    /// The product of the given factors acting on `layout`. A phase rotation needs complex
    /// coordinates in the layout; S_N needs at least one unit; a lattice must hold exactly the
    /// layout's units.
    pub fn new(layout: StateLayout, factors: Vec<GroupFactor>) -> Self {
        debug_assert!(
            !factors.contains(&GroupFactor::PhaseRotation) || !layout.complex_offsets.is_empty(),
            "a phase rotation needs complex coordinates"
        );
        debug_assert!(
            factors.iter().all(|f| match f {
                GroupFactor::LatticeTranslations(l) | GroupFactor::LatticeReflections(l) =>
                    l.units() == layout.units,
                _ => true,
            }),
            "a lattice must hold the layout's units"
        );
        Self { layout, factors }
    }

    /// S_N x S^1 on N complex units: the symmetry of mean-coupled oscillator ensembles.
    pub fn permutations_and_phase(layout: StateLayout) -> Self {
        Self::new(
            layout,
            vec![GroupFactor::SymmetricGroup, GroupFactor::PhaseRotation],
        )
    }

    /// The layout the group acts on.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }

    /// The factors, in declaration order.
    pub fn factors(&self) -> &[GroupFactor] {
        &self.factors
    }

    /// True when S_N permuting the units is a factor.
    pub fn permutes_units(&self) -> bool {
        self.factors.contains(&GroupFactor::SymmetricGroup)
    }

    /// True when the group moves every unit to every other: S_N, or a lattice's translations.
    /// The synchronized subspace (all units equal) is then the fixed space of the whole group.
    pub fn is_transitive_on_units(&self) -> bool {
        self.factors.iter().any(|f| {
            matches!(
                f,
                GroupFactor::SymmetricGroup | GroupFactor::LatticeTranslations(_)
            )
        })
    }

    /// True when the phase rotation S^1 is a factor.
    pub fn has_phase_rotation(&self) -> bool {
        self.factors.contains(&GroupFactor::PhaseRotation)
    }

    /// Number of continuous symmetry directions: neutral modes of every relative equilibrium.
    pub fn continuous_dimension(&self) -> usize {
        self.generators().len()
    }

    /// The generators of the continuous factors, in declaration order.
    pub fn generators(&self) -> Vec<Generator> {
        self.factors
            .iter()
            .filter_map(|f| match f {
                GroupFactor::PhaseRotation => Some(Generator::PhaseRotation),
                _ => None,
            })
            .collect()
    }

    /// Whether some factor acts by permuting units (S_N or a lattice group).
    fn has_unit_permutations(&self) -> bool {
        self.factors
            .iter()
            .any(|f| !matches!(f, GroupFactor::PhaseRotation))
    }

    /// The identity element.
    pub fn identity(&self) -> GroupElement {
        GroupElement {
            permutation: self
                .has_unit_permutations()
                .then(|| Permutation::identity(self.layout.units)),
            phase: 0.0,
        }
    }

    /// A random element: uniform in every finite factor (a uniform permutation of S_N, a
    /// uniform lattice translation and reflection) and a uniform angle in [0, 2 pi).
    pub fn random_element(&self, rng: &mut Random) -> GroupElement {
        let mut permutation: Option<Permutation> = None;
        for factor in &self.factors {
            let next = match factor {
                GroupFactor::SymmetricGroup => Permutation::random(self.layout.units, rng),
                GroupFactor::LatticeTranslations(lattice) => lattice.random_translation(rng),
                GroupFactor::LatticeReflections(lattice) => lattice.random_reflection(rng),
                GroupFactor::PhaseRotation => continue,
            };
            permutation = Some(match permutation {
                None => next,
                Some(first) => first.then(&next),
            });
        }
        GroupElement {
            permutation,
            phase: if self.has_phase_rotation() {
                rng.uniform_in(0.0, std::f64::consts::TAU)
            } else {
                0.0
            },
        }
    }

    /// out = g x.
    pub fn act(&self, g: &GroupElement, x: &[f64], out: &mut [f64]) {
        match &g.permutation {
            Some(sigma) => sigma.act_on_blocks(self.layout.unit_dimension, x, out),
            None => out.copy_from_slice(x),
        }
        if g.phase != 0.0 {
            phase_rotation::rotate(&self.layout, g.phase, out);
        }
    }

    /// The generator of the phase rotation at x (i W per complex coordinate), or `None` when
    /// S^1 is not a factor.
    pub fn phase_generator(&self, x: &[f64]) -> Option<Vec<f64>> {
        self.has_phase_rotation().then(|| {
            let mut out = vec![0.0; x.len()];
            phase_rotation::generator(&self.layout, x, &mut out);
            out
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn action_moves_units_then_rotates() {
        let group = SymmetryGroup::permutations_and_phase(StateLayout::complex_units(3, "W"));
        let g = GroupElement {
            permutation: Permutation::from_images(vec![1, 2, 0]),
            phase: std::f64::consts::FRAC_PI_2,
        };
        let x = [1.0, 0.0, 2.0, 0.0, 3.0, 0.0];
        let mut out = [0.0; 6];
        group.act(&g, &x, &mut out);
        // unit 0 -> position 1, 1 -> 2, 2 -> 0; then multiplied by i.
        let expected = [0.0, 3.0, 0.0, 1.0, 0.0, 2.0];
        for (o, e) in out.iter().zip(expected) {
            assert!((o - e).abs() < 1e-15, "{out:?}");
        }
    }

    #[test]
    fn inverse_undoes_permutation() {
        let mut rng = Random::seeded(3);
        let sigma = Permutation::random(7, &mut rng);
        let x: Vec<f64> = (0..14).map(f64::from).collect();
        let (mut y, mut z) = (vec![0.0; 14], vec![0.0; 14]);
        sigma.act_on_blocks(2, &x, &mut y);
        sigma.inverse().act_on_blocks(2, &y, &mut z);
        assert_eq!(x, z);
    }

    #[test]
    fn from_images_rejects_non_bijections() {
        assert!(Permutation::from_images(vec![0, 0]).is_none());
        assert!(Permutation::from_images(vec![0, 2]).is_none());
        assert!(Permutation::from_images(vec![1, 0]).is_some());
    }
}
