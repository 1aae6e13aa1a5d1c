//! Lyapunov and integrity exponents along trajectories by the QR method, against the
//! eigenvalues of relative equilibria: at a relative equilibrium x(t) = exp(omega t T) x0 the
//! exponents are the real parts of the eigenvalues of J - omega T (the neutral one of the
//! phase rotation is zero).

use std::ops::ControlFlow;

use clusterfold_framework::equilibria::{ClusterState, Newton};
use clusterfold_framework::exponents::{FullTangent, IntegrityTangent, Lyapunov};
use clusterfold_framework::integrate::Rk4;
use clusterfold_framework::model::{Model, System};
use clusterfold_framework::reduce::ClusterField;
use clusterfold_framework::tolerance::STABILITY;
use clusterfold_stuart_landau::StuartLandau;

/// Four oscillators on the balanced 2-2 state at c2 = 2, alpha = 1.12, beta = -1.6 (stable:
/// Fig. 4(b)).
fn balanced_four() -> (System<StuartLandau>, ClusterState) {
    let system = StuartLandau::ensemble(4)
        .with("c2", 2.0)
        .unwrap()
        .with("alpha", 1.12)
        .unwrap()
        .with("beta", -1.6)
        .unwrap();
    let p = system.parameters.values();
    let guess = system.model.named_state("balanced", p).unwrap();
    let state = ClusterState::solve(
        &system.model,
        guess.partition,
        &guess.clusters,
        guess.frequency,
        p,
        &Newton::default(),
    )
    .unwrap();
    (system, state)
}

fn run_on() -> impl FnMut(f64) -> ControlFlow<()> {
    |_| ControlFlow::Continue(())
}

#[test]
fn the_qr_spectrum_at_a_relative_equilibrium_is_the_real_parts_of_its_eigenvalues() {
    let (system, state) = balanced_four();
    let p = system.parameters.values();
    let field = ClusterField::new(&system.model, state.partition.clone()).unwrap();
    let stability = state.stability(&field, p, STABILITY).unwrap();
    // Every eigenvalue of the full co-rotating Jacobian: the system orbit, the neutral
    // phase mode, and each cluster's integrity exponents with their multiplicity.
    let mut expected: Vec<f64> = stability
        .system_orbit
        .eigenvalues
        .iter()
        .chain(&stability.neutral.eigenvalues)
        .map(|z| z.re)
        .collect();
    for cluster in &stability.integrity {
        for z in &cluster.exponents.eigenvalues {
            expected.extend(std::iter::repeat_n(z.re, cluster.multiplicity));
        }
    }
    expected.sort_by(|a, b| b.total_cmp(a));
    assert_eq!(expected.len(), 8);
    let flow = FullTangent::new(&system.model, 8);
    let options = Lyapunov {
        duration: 4000.0,
        transient: 200.0,
        ..Lyapunov::default()
    };
    let spectrum = options
        .spectrum(
            &flow,
            p,
            &state.full_state(2),
            &Rk4::new(0.01),
            &mut run_on(),
        )
        .unwrap();
    for (i, (got, want)) in spectrum.exponents.iter().zip(&expected).enumerate() {
        assert!(
            (got - want).abs() < 1e-3,
            "exponent {i}: {got} against {want}"
        );
    }
    // The neutral exponent of the phase rotation.
    let neutral = spectrum
        .exponents
        .iter()
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap();
    assert!(neutral.abs() < 1e-3, "{neutral}");
    // The state stays on the relative equilibrium.
    let drift: f64 = spectrum
        .final_state
        .chunks(2)
        .zip(state.full_state(2).chunks(2))
        .map(|(a, b)| (a[0].hypot(a[1]) - b[0].hypot(b[1])).abs())
        .fold(0.0, f64::max);
    assert!(drift < 1e-8, "{drift}");
}

#[test]
fn time_averaged_integrity_exponents_of_a_relative_equilibrium_are_its_integrity_eigenvalues() {
    let (system, state) = balanced_four();
    let p = system.parameters.values();
    let field = ClusterField::new(&system.model, state.partition.clone()).unwrap();
    let stability = state.stability(&field, p, STABILITY).unwrap();
    let options = Lyapunov {
        duration: 4000.0,
        transient: 200.0,
        ..Lyapunov::default()
    };
    for cluster in 0..2 {
        let flow = IntegrityTangent::new(&field, cluster);
        let spectrum = options
            .spectrum(&flow, p, &state.clusters, &Rk4::new(0.01), &mut run_on())
            .unwrap();
        let mut expected: Vec<f64> = stability.integrity[cluster]
            .exponents
            .eigenvalues
            .iter()
            .map(|z| z.re)
            .collect();
        expected.sort_by(|a, b| b.total_cmp(a));
        for (got, want) in spectrum.exponents.iter().zip(&expected) {
            assert!(
                (got - want).abs() < 1e-3,
                "cluster {cluster}: {got} against {want}"
            );
        }
        assert_eq!(spectrum.exponents.len(), 2);
        assert!(spectrum.standard_errors.iter().all(|e| *e < 1e-3));
    }
}

/// Past the Hopf bifurcation of the balanced 2-2 state (c2 = 1, alpha = -0.25, beta = 1.70;
/// the Hopf point is at 1.71811) the clusters oscillate: a periodic orbit in the co-rotating
/// frame, so the reduced system has two zero exponents (the phase rotation and the motion
/// along the orbit) where a relative equilibrium has one. The ensemble stays in the 2-2
/// subspace exactly (the units of a cluster compute the same numbers), and its full
/// spectrum splits into the reduced spectrum and the time-averaged integrity exponents of
/// the two clusters, each once (n_j - 1 = 1): the integrity tangent flow along the reduced
/// trajectory and the full tangent flow agree.
#[test]
fn along_an_oscillating_cluster_state_the_spectrum_splits_into_reduced_and_integrity_exponents() {
    let system = StuartLandau::ensemble(4)
        .with("c2", 1.0)
        .unwrap()
        .with("alpha", -0.25)
        .unwrap()
        .with("beta", 1.70)
        .unwrap();
    let p = system.parameters.values();
    let partition = clusterfold_framework::symmetry::Partition::new(&[2, 2]).unwrap();
    let start = [1.21, 0.0, -0.58, -0.39];
    let field = ClusterField::new(&system.model, partition.clone()).unwrap();
    let options = Lyapunov {
        transient: 500.0,
        duration: 2000.0,
        ..Lyapunov::default()
    };
    let integrator = Rk4::new(0.01);
    let reduced = options
        .spectrum(
            &FullTangent::new(&field, 4),
            p,
            &start,
            &integrator,
            &mut run_on(),
        )
        .unwrap();
    let zeros = reduced.exponents.iter().filter(|e| e.abs() < 1e-3).count();
    assert_eq!(zeros, 2, "{:?}", reduced.exponents);
    let mut parts = reduced.exponents.clone();
    for cluster in 0..2 {
        let integrity = options
            .spectrum(
                &IntegrityTangent::new(&field, cluster),
                p,
                &start,
                &integrator,
                &mut run_on(),
            )
            .unwrap();
        parts.extend(&integrity.exponents);
    }
    parts.sort_by(|a, b| b.total_cmp(a));
    let mut full_start = Vec::new();
    for (k, &size) in partition.sizes().iter().enumerate() {
        for _ in 0..size {
            full_start.extend_from_slice(&start[2 * k..2 * k + 2]);
        }
    }
    let full = options
        .spectrum(
            &FullTangent::new(&system.model, 8),
            p,
            &full_start,
            &integrator,
            &mut run_on(),
        )
        .unwrap();
    for (i, (got, want)) in full.exponents.iter().zip(&parts).enumerate() {
        assert!(
            (got - want).abs() < 1e-3,
            "exponent {i}: {got} against {want}"
        );
    }
    // One cluster comes apart along the orbit: its integrity exponent is positive.
    assert!(full.exponents[0] > 0.5, "{:?}", full.exponents);
}
