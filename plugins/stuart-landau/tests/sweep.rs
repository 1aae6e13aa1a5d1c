//! Persistence sweeps of sixteen Stuart-Landau oscillators on the paper's Fig. 7 cut (c2 = 2,
//! alpha = 1.12, beta up through the cascade of two-cluster states and back), checked against
//! the losses of stability that continuation computes for the states the ensemble leaves.

use clusterfold_framework::clusters::ClusterDetection;
use clusterfold_framework::continuation::{continue_branch, ClusterBranchProblem, Continuation};
use clusterfold_framework::equilibria::ClusterState;
use clusterfold_framework::integrate::AdamsBashforthMoulton;
use clusterfold_framework::model::{Model, System};
use clusterfold_framework::reduce::ClusterField;
use clusterfold_framework::sweep::{
    LeftState, Protocol, SettleMode, SettledPoint, Sweep, SweepObserver, SweepOutcome, SweepPath,
};
use clusterfold_stuart_landau::StuartLandau;

const STEP: f64 = 0.02;

fn sixteen() -> System<StuartLandau> {
    StuartLandau::ensemble(16)
        .with("c2", 2.0)
        .unwrap()
        .with("alpha", 1.12)
        .unwrap()
}

fn synchronized() -> Vec<f64> {
    (0..16).flat_map(|_| [1.0, 0.0]).collect()
}

/// `sweep` along `path` from sync, with the paper's integrator, seen by `observer`.
fn from_sync(sweep: &Sweep, path: &SweepPath, observer: &mut dyn SweepObserver) -> SweepOutcome {
    let system = sixteen();
    sweep
        .run(
            &system.model,
            system.parameters.values(),
            path,
            &synchronized(),
            &AdamsBashforthMoulton::new(0.01),
            observer,
        )
        .unwrap()
}

/// beta from -3 up to -0.8 and back down, from sync, with the paper's integrator.
fn hysteresis_loop(sweep: &Sweep) -> SweepOutcome {
    let beta = sixteen().parameters.index_of("beta").unwrap();
    let path = SweepPath::line(beta, [-3.0, -0.8], STEP, Protocol::UpDown).unwrap();
    from_sync(sweep, &path, &mut ())
}

/// Where the cluster state `state`, stable at beta = `at`, first loses stability going up
/// (or down) in beta: the first special point of its branch (continued by the dense engine,
/// independently of the sweep) where the unstable count leaves zero.
fn loss_of_stability(state: &ClusterState, at: f64, up: bool) -> f64 {
    let system = sixteen();
    let beta = system.parameters.index_of("beta").unwrap();
    let mut p = system.parameters.values().to_vec();
    p[beta] = at;
    let field = ClusterField::new(&system.model, state.partition.clone()).unwrap();
    let mut problem = ClusterBranchProblem::new(field, beta, p, &state.clusters);
    let z = problem.pack(state, at);
    let mut direction = vec![0.0; z.len()];
    direction[z.len() - 1] = if up { 1.0 } else { -1.0 };
    let branch = continue_branch(
        &mut problem,
        &z,
        &direction,
        &Continuation::within(-4.0, 0.0),
    );
    branch
        .special
        .iter()
        .find(|s| s.unstable_before == 0 && s.unstable_after > 0)
        .unwrap_or_else(|| {
            panic!(
                "{} never loses stability: {:?}",
                state.partition, branch.stop
            )
        })
        .parameter
}

/// For every transition out of a synchronized or two-cluster state the ensemble rested on
/// while it was stable, how many steps after the computed loss of stability of that state
/// it came (1 = at the first point past the loss). With a fixed settle time the ensemble may
/// still rest, slowly escaping, on the state at points past its loss: the loss is computed
/// from the last point of the same partition where the refined state was stable.
fn delays(outcome: &SweepOutcome) -> Vec<(String, f64, usize)> {
    let mut delays = Vec::new();
    for transition in &outcome.transitions {
        let sizes = transition.before.sizes();
        if sizes.len() > 2 {
            continue;
        }
        let stable = outcome.steps[..transition.index]
            .iter()
            .rev()
            .take_while(|s| s.sizes() == sizes)
            .find(|s| s.refined.as_ref().is_some_and(|r| r.unstable() == 0));
        let Some(before) = stable.filter(|s| s.resting) else {
            continue;
        };
        let refined = before.refined.as_ref().unwrap();
        let up = transition.direction == "up";
        assert_eq!(before.direction, transition.direction, "{transition:?}");
        let (from, to) = (before.values[0], transition.values[0]);
        let loss = loss_of_stability(&refined.state, from, up);
        let past = if up { to - loss } else { loss - to };
        // Steps of the path from the loss to the transition, rounding up.
        let steps = (past / STEP + 1.0 - 1e-9).floor();
        assert!(
            steps >= 1.0,
            "{} left at beta = {to} before its loss of stability at {loss}",
            transition.before
        );
        delays.push((
            format!("{} -> {} at {to:.2}", transition.before, transition.after),
            loss,
            steps as usize,
        ));
    }
    delays
}

#[test]
fn in_the_adaptive_mode_every_transition_comes_at_the_first_step_past_the_loss_of_stability() {
    let sweep = Sweep {
        mode: SettleMode::Adaptive { cap: 12000.0 },
        ..Sweep::fixed(600.0)
    };
    let outcome = hysteresis_loop(&sweep);
    let delays = delays(&outcome);
    // Up: 16, 15-1, ..., 8-8, and back out towards sync; down: the other staircase.
    assert!(delays.len() >= 20, "{delays:?}");
    for (transition, loss, steps) in &delays {
        assert_eq!(*steps, 1, "{transition}: the loss is at {loss}");
    }
    // Every transition leaves a state that is unstable where it is left (or gone).
    for transition in &outcome.transitions {
        assert!(
            matches!(
                transition.left,
                LeftState::Unstable { .. } | LeftState::Vanished
            ),
            "{transition:?}"
        );
    }
    // The paper: going up from sync the ensemble visits every partition 15-1 ... 8-8 in turn.
    let up: Vec<String> = outcome
        .transitions
        .iter()
        .filter(|t| t.direction == "up")
        .map(|t| t.after.label())
        .collect();
    let cascade = ["15-1", "14-2", "13-3", "12-4", "11-5", "10-6", "9-7", "8-8"];
    assert_eq!(&up[..cascade.len()], &cascade, "{up:?}");
    assert_eq!(up.last().map(String::as_str), Some("16"), "{up:?}");
    // Hysteresis: down from sync the ensemble takes the other staircase, whose states at the
    // same beta have other amplitudes; it leaves sync at the upper boundary, near -1.29.
    let leave = outcome
        .transitions
        .iter()
        .find(|t| t.direction == "down")
        .unwrap();
    assert_eq!(leave.before.label(), "16");
    assert!((leave.values[0] + 1.30).abs() < 0.03, "{leave:?}");
}

#[test]
fn with_the_papers_fixed_settle_time_transitions_come_within_three_steps() {
    let outcome = hysteresis_loop(&Sweep::fixed(600.0));
    let delays = delays(&outcome);
    assert!(delays.len() >= 15, "{delays:?}");
    eprintln!("{delays:#?}");
    let late = delays.iter().filter(|(_, _, steps)| *steps > 1).count();
    for (transition, loss, steps) in &delays {
        assert!(
            *steps <= 3,
            "{transition}: {steps} steps after the loss at {loss}"
        );
    }
    // The fixed settle time is why the adaptive mode exists: some escapes take longer.
    assert!(late > 0, "{delays:?}");
}

#[test]
fn a_sweep_is_reproducible_from_its_seed() {
    let system = sixteen();
    let beta = system.parameters.index_of("beta").unwrap();
    // Across sync's loss of stability near -2.7: the noise decides the first cluster.
    let path = SweepPath::line(beta, [-2.76, -2.62], STEP, Protocol::Up).unwrap();
    let run = |seed| {
        let sweep = Sweep {
            seed,
            ..Sweep::fixed(300.0)
        };
        from_sync(&sweep, &path, &mut ())
    };
    let (first, again, other) = (run(7), run(7), run(8));
    assert_eq!(first, again);
    assert_ne!(first.final_state, other.final_state);
    assert_eq!(first.steps.len(), 8);
}

#[test]
fn independent_copies_are_the_single_runs_whatever_the_number_of_threads() {
    let system = sixteen();
    let beta = system.parameters.index_of("beta").unwrap();
    let alpha = system.parameters.index_of("alpha").unwrap();
    let path = SweepPath::line(beta, [-2.74, -2.66], STEP, Protocol::Up).unwrap();
    let sweep = Sweep {
        seed: 11,
        ..Sweep::fixed(200.0)
    };
    let copies: Vec<(Vec<f64>, Vec<f64>)> = [1.12, 1.10, 1.14]
        .iter()
        .map(|&a| {
            let mut p = system.parameters.values().to_vec();
            p[alpha] = a;
            (p, synchronized())
        })
        .collect();
    let integrator = AdamsBashforthMoulton::new(0.01);
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut observers = vec![(); copies.len()];
        pool.install(|| sweep.run_each(&system.model, &copies, &path, &integrator, &mut observers))
            .into_iter()
            .map(Result::unwrap)
            .collect::<Vec<_>>()
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one, two);
    for (k, (p, start)) in copies.iter().enumerate() {
        let alone = Sweep {
            seed: 11 + k as u64,
            ..sweep.clone()
        }
        .run(&system.model, p, &path, start, &integrator, &mut ())
        .unwrap();
        assert_eq!(one[k], alone, "copy {k}");
    }
    // The copies differ: another alpha, another seed.
    assert_ne!(one[0].final_state, one[1].final_state);
}

/// The paper's Fig. 8 claims, for N = 100 from the balanced state swept up in alpha: across
/// the cluster singularity (beta = beta_CS) the two clusters merge into sync at alpha_CS
/// (Appendix B: alpha_CS = (2 sqrt 3 - 1) / 2 at c2 = 2), keeping the 50-50 partition up to
/// there; passing beside it (beta_CS + 0.3) the ensemble sheds oscillators one cluster to the
/// other, the larger cluster growing at every transition, until it is synchronized.
#[test]
fn near_the_cluster_singularity_the_clusters_merge_across_it_and_shed_beside_it() {
    let system = StuartLandau::ensemble(100).with("c2", 2.0).unwrap();
    let alpha = system.parameters.index_of("alpha").unwrap();
    let beta = system.parameters.index_of("beta").unwrap();
    let alpha_cs = (2.0 * 3f64.sqrt() - 1.0) / 2.0;
    let beta_cs = -(2.0 + 3f64.sqrt()) / 2.0;
    // Near alpha_CS the clusters part as sqrt(alpha_CS - alpha) (a pitchfork): to see them
    // apart up to a step from it, the detection resolves 1e-4 of the state's spread.
    let sweep = Sweep {
        mode: SettleMode::Adaptive { cap: 12000.0 },
        detection: ClusterDetection {
            tolerance: 1e-4,
            ..ClusterDetection::default()
        },
        ..Sweep::fixed(600.0)
    };
    let run = |beta_value: f64, range: [f64; 2], step: f64| {
        let mut p = system.parameters.values().to_vec();
        p[beta] = beta_value;
        p[alpha] = range[0];
        let guess = system.model.named_state("balanced", &p).unwrap();
        let state = ClusterState::solve(
            &system.model,
            guess.partition,
            &guess.clusters,
            guess.frequency,
            &p,
            &Default::default(),
        )
        .unwrap();
        let path = SweepPath::line(alpha, range, step, Protocol::Up).unwrap();
        sweep
            .run(
                &system.model,
                &p,
                &path,
                &state.full_state(2),
                &AdamsBashforthMoulton::new(0.01),
                &mut (),
            )
            .unwrap()
    };
    let across = run(beta_cs, [1.229, 1.236], 0.001);
    assert_eq!(across.transitions.len(), 1, "{:?}", across.transitions);
    let merge = &across.transitions[0];
    assert_eq!(
        (merge.before.label(), merge.after.label()),
        ("50-50".into(), "100".into())
    );
    let before = across.steps[merge.index - 1].values[0];
    assert!(
        before < alpha_cs + 1e-9 && alpha_cs <= merge.values[0] + 1e-9,
        "merged at {} (last 50-50 at {before}), alpha_CS = {alpha_cs}",
        merge.values[0]
    );
    let beside = run(beta_cs + 0.3, [1.17, 1.19], 0.002);
    let larger: Vec<usize> = beside
        .transitions
        .iter()
        .map(|t| t.after.sizes()[0])
        .collect();
    assert!(beside.transitions.len() >= 5, "{larger:?}");
    assert_eq!(beside.transitions[0].before.label(), "50-50");
    // One or a few oscillators at a time while the clusters are near balance (the run to
    // sync is in examples/paper/fig8_singularity_hundred.toml).
    assert!(larger.windows(2).all(|w| w[1] > w[0]), "{larger:?}");
    assert!(
        larger[..4].iter().zip(51..).all(|(&n, m)| n <= m + 1),
        "{larger:?}"
    );
}

/// Records how each point's simulation ended, and hands out points to replay.
#[derive(Default)]
struct Replaying {
    replay: std::collections::VecDeque<SettledPoint>,
    settled: Vec<SettledPoint>,
}

impl SweepObserver for Replaying {
    fn replayed(&mut self) -> Option<SettledPoint> {
        self.replay.pop_front()
    }

    fn settled(&mut self, point: &SettledPoint) {
        self.settled.push(point.clone());
    }
}

/// `run --resume` for sweeps: replaying the first points of a noisy adaptive sweep across
/// sync's loss of stability (what its observer saw them end with) gives that sweep's outcome
/// exactly, refined states included, and reports the replayed points like simulated ones; a
/// replayed point is taken as given (a changed one changes the outcome), not simulated again.
#[test]
fn a_sweep_replaying_its_first_points_gives_the_uninterrupted_outcome() {
    let system = sixteen();
    let beta = system.parameters.index_of("beta").unwrap();
    let path = SweepPath::line(beta, [-2.76, -2.62], STEP, Protocol::Up).unwrap();
    let sweep = Sweep {
        seed: 5,
        noise: 1e-5,
        mode: SettleMode::Adaptive { cap: 1200.0 },
        ..Sweep::fixed(300.0)
    };
    let run = |observer: &mut Replaying| from_sync(&sweep, &path, observer);
    let mut first = Replaying::default();
    let uninterrupted = run(&mut first);
    assert_eq!(first.settled.len(), 8);
    assert!(first.settled.iter().any(|p| p.refined_from.is_some()));
    for k in [1, 5] {
        let mut resumed = Replaying {
            replay: first.settled[..k].iter().cloned().collect(),
            ..Replaying::default()
        };
        assert_eq!(run(&mut resumed), uninterrupted, "{k} replayed");
        assert_eq!(resumed.settled, first.settled);
    }
    let mut changed = first.settled[0].clone();
    changed.state.iter_mut().for_each(|v| *v *= 1.01);
    let mut resumed = Replaying {
        replay: [changed].into(),
        ..Replaying::default()
    };
    let outcome = run(&mut resumed);
    assert_ne!(
        outcome.steps[0].unit_amplitude,
        uninterrupted.steps[0].unit_amplitude
    );
}
