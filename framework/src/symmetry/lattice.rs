//! Symmetries of a periodic lattice of units: cyclic translations and reflections.
//!
//! Units sit on a periodic grid of shape [n] (a ring) or [n, m] (a torus), unit index
//! k = i_0 + n i_1 (the first axis runs fastest). Translations form Z_n (or Z_n x Z_m),
//! reflections i_a -> -i_a mod n_a add the dihedral group D_n per axis, and on a square torus
//! the exchange of the axes completes the square's symmetries. Every element permutes units,
//! so it acts on states as a [`Permutation`].

use super::Permutation;
use crate::random::Random;

/// The grid shape: one or two periodic axes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lattice {
    shape: Vec<usize>,
}

impl Lattice {
    /// A ring of n units (n >= 1).
    pub fn ring(n: usize) -> Self {
        Self { shape: vec![n] }
    }

    /// A torus of n x m units, the first axis running fastest in the unit index.
    pub fn torus(n: usize, m: usize) -> Self {
        Self { shape: vec![n, m] }
    }

    /// The extent of each axis.
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// The number of units, the product of the extents.
    pub fn units(&self) -> usize {
        self.shape.iter().product()
    }

    /// Whether the torus is square (two axes of one extent): the axis exchange is a symmetry.
    pub fn is_square(&self) -> bool {
        self.shape.len() == 2 && self.shape[0] == self.shape[1]
    }

    fn coordinates(&self, k: usize) -> [usize; 2] {
        match self.shape[..] {
            [_] => [k, 0],
            [n, _] => [k % n, k / n],
            _ => unreachable!("a lattice has one or two axes"),
        }
    }

    fn index(&self, c: [usize; 2]) -> usize {
        match self.shape[..] {
            [_] => c[0],
            [n, _] => c[0] + n * c[1],
            _ => unreachable!("a lattice has one or two axes"),
        }
    }

    /// The translation by `shift[a]` sites along each axis a: unit at i moves to i + shift.
    pub fn translation(&self, shift: &[usize]) -> Permutation {
        self.map(|c| {
            let mut out = c;
            for (a, &n) in self.shape.iter().enumerate() {
                out[a] = (c[a] + shift[a] % n) % n;
            }
            out
        })
    }

    /// The reflection of the axes flagged in `flip` (i_a -> -i_a mod n_a), followed by the
    /// exchange of the two axes when `exchange` is set (square tori only).
    pub fn reflection(&self, flip: &[bool], exchange: bool) -> Permutation {
        self.map(|c| {
            let mut out = c;
            for (a, &n) in self.shape.iter().enumerate() {
                if flip[a] {
                    out[a] = (n - c[a]) % n;
                }
            }
            if exchange {
                out.swap(0, 1);
            }
            out
        })
    }

    /// A uniformly random translation.
    pub fn random_translation(&self, rng: &mut Random) -> Permutation {
        let shift: Vec<usize> = self.shape.iter().map(|&n| rng.below(n)).collect();
        self.translation(&shift)
    }

    /// A uniformly random element of the point group: each axis flipped or not, and on a
    /// square torus the axes exchanged or not.
    pub fn random_reflection(&self, rng: &mut Random) -> Permutation {
        let flip: Vec<bool> = self.shape.iter().map(|_| rng.below(2) == 1).collect();
        let exchange = self.is_square() && rng.below(2) == 1;
        self.reflection(&flip, exchange)
    }

    fn map(&self, f: impl Fn([usize; 2]) -> [usize; 2]) -> Permutation {
        let image = (0..self.units())
            .map(|k| self.index(f(self.coordinates(k))))
            .collect();
        Permutation::from_images(image).expect("a lattice map is a bijection")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_translation_and_reflection() {
        let ring = Lattice::ring(5);
        assert_eq!((ring.shape(), ring.units()), (&[5][..], 5));
        let t = ring.translation(&[2]);
        assert_eq!(
            (0..5).map(|k| t.image(k)).collect::<Vec<_>>(),
            [2, 3, 4, 0, 1]
        );
        let r = ring.reflection(&[true], false);
        assert_eq!(
            (0..5).map(|k| r.image(k)).collect::<Vec<_>>(),
            [0, 4, 3, 2, 1]
        );
    }

    #[test]
    fn torus_axes_and_exchange() {
        let torus = Lattice::torus(3, 2);
        assert_eq!((torus.shape(), torus.units()), (&[3, 2][..], 6));
        // (i0, i1) -> (i0 + 1, i1 + 1): unit 0 = (0, 0) -> (1, 1) = 4.
        let t = torus.translation(&[1, 1]);
        assert_eq!(t.image(0), 4);
        assert_eq!(t.image(5), 0); // (2, 1) -> (0, 0)
        let square = Lattice::torus(3, 3);
        let e = square.reflection(&[false, false], true);
        assert_eq!(e.image(1), 3); // (1, 0) -> (0, 1)
        assert!(!torus.is_square() && square.is_square());
    }

    #[test]
    fn random_reflections_are_the_point_groups_elements_and_reach_all_of_them() {
        // Each draw is one of the group's elements (no axis exchange off the square), and 64
        // draws meet every element: 2 of the ring, 4 of a 3 x 4 torus, 8 of the square.
        let mut rng = Random::seeded(3);
        for (lattice, order) in [
            (Lattice::ring(5), 2),
            (Lattice::torus(3, 4), 4),
            (Lattice::torus(3, 3), 8),
        ] {
            let axes = lattice.shape().len();
            let mut elements = Vec::new();
            for flips in 0..1 << axes {
                let flip: Vec<bool> = (0..axes).map(|a| flips >> a & 1 == 1).collect();
                elements.push(lattice.reflection(&flip, false));
                if lattice.is_square() {
                    elements.push(lattice.reflection(&flip, true));
                }
            }
            assert_eq!(elements.len(), order);
            let mut seen = vec![false; order];
            for _ in 0..64 {
                let g = lattice.random_reflection(&mut rng);
                let at = elements.iter().position(|e| *e == g);
                seen[at.expect("a random reflection is a point-group element")] = true;
            }
            assert!(seen.iter().all(|s| *s), "{seen:?}");
        }
    }

    #[test]
    fn a_shift_of_any_size_is_taken_modulo_the_axis() {
        // usize::MAX = 2^64 - 1 is 0 mod 5 (2^4 = 1 mod 5) and 3 mod 4: reducing the shift
        // first keeps c + shift from overflowing.
        let ring = Lattice::ring(5);
        assert_eq!(ring.translation(&[usize::MAX]), ring.translation(&[0]));
        let torus = Lattice::torus(4, 5);
        assert_eq!(
            torus.translation(&[usize::MAX, usize::MAX - 1]),
            torus.translation(&[3, 4])
        );
    }
}
