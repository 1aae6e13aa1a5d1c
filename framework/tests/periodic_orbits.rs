//! Periodic orbits by collocation against closed forms: the Hopf normal forms, whose orbits are
//! circles of known radius, period and Floquet multiplier, and whose subcritical form turns in
//! a fold of cycles at a known point.

use clusterfold_framework::analysis::{self, Interrupt, RunOptions};
use clusterfold_framework::config::Config;
use clusterfold_framework::continuation::Refinement;
use clusterfold_framework::model::Model;
use clusterfold_framework::model::VectorField;
use clusterfold_framework::orbits::{
    continue_orbits, orbit_from_hopf, CollocationMesh, OrbitBranch, OrbitOptions, OrbitSpecialKind,
    OrbitStop, PeriodicOrbitProblem, ShootingProblem,
};
use clusterfold_framework::plugin::{BuiltinModel, Registry};
use clusterfold_framework::reduce::ClusterField;
use clusterfold_framework::symmetry::Partition;
use clusterfold_framework::testing::models::{Brusselator, NormalForm, NormalFormKind, Rossler};

use std::f64::consts::PI;

/// The branch of orbits of a Hopf normal form born at its Hopf point lambda = a = 0, followed
/// within `bounds`, on a mesh of `intervals` intervals of degree 4.
fn hopf_branch(model: &dyn Model, bounds: (f64, f64), intervals: usize) -> OrbitBranch {
    let field = ClusterField::new(model, Partition::new(&[1]).unwrap()).unwrap();
    let mesh = CollocationMesh::uniform(intervals, 4).unwrap();
    let mut problem = PeriodicOrbitProblem::new(field, 0, vec![0.0, 0.0], mesh, false);
    let origin = vec![0.0; model.dimension()];
    let (start, tangent) = orbit_from_hopf(&mut problem, &origin, 0.0, 0.0, 0.02, 1e-11)
        .expect("an orbit starts at the Hopf point");
    let mut options = OrbitOptions::within(bounds.0, bounds.1);
    options.continuation.max_points = 400;
    continue_orbits(&problem, &start, &tangent, &options, |_| true)
}

/// Radius of every node of an orbit of the plane: max |r - r_mean| and the mean.
fn radius(profile: &[f64]) -> (f64, f64) {
    let radii: Vec<f64> = profile.chunks_exact(2).map(|x| x[0].hypot(x[1])).collect();
    let mean = radii.iter().sum::<f64>() / radii.len() as f64;
    let spread = radii.iter().map(|r| (r - mean).abs()).fold(0.0, f64::max);
    (mean, spread)
}

#[test]
fn supercritical_hopf_orbits_have_radius_sqrt_mu_period_2_pi_and_multiplier_exp_minus_4_pi_mu() {
    let model = NormalForm::new(NormalFormKind::Hopf);
    let branch = hopf_branch(&model, (-0.5, 1.0), 20);
    assert_eq!(branch.stop, OrbitStop::ParameterBound, "{:?}", branch.stop);
    assert!(branch.points.len() > 10);
    assert!(branch.special.is_empty(), "{:?}", branch.special);
    for point in &branch.points {
        let mu = point.parameter;
        assert!(mu > 0.0, "the supercritical orbits lie at mu > 0, got {mu}");
        let (r, spread) = radius(&point.profile);
        assert!((r - mu.sqrt()).abs() < 1e-8, "mu {mu}: radius {r}");
        assert!(spread < 1e-8, "mu {mu}: not a circle ({spread})");
        assert!(
            (point.period - 2.0 * PI).abs() < 1e-8,
            "period {}",
            point.period
        );
        let values = &point.multipliers.values;
        assert_eq!(values.len(), 1);
        let exact = (-4.0 * PI * mu).exp();
        assert!(
            (values[0].re - exact).abs() < 1e-8 * exact.max(1e-3) && values[0].im.abs() < 1e-10,
            "mu {mu}: multiplier {} vs {exact}",
            values[0]
        );
        assert!(point.multipliers.trivial_defect() < 1e-8);
        assert_eq!(point.unstable, 0);
    }
    // The last orbit lies on the bound, solved there (its radius checked above).
    let last = branch.points.last().unwrap();
    assert_eq!(last.parameter, 1.0, "ended on the bound");
}

#[test]
fn the_subcritical_hopf_branch_turns_in_a_fold_of_cycles_at_mu_minus_a_quarter() {
    let model = NormalForm::new(NormalFormKind::SubcriticalHopf);
    let branch = hopf_branch(&model, (-1.0, 0.5), 40);
    let folds: Vec<_> = branch
        .special
        .iter()
        .filter(|s| s.kind == OrbitSpecialKind::FoldOfCycles)
        .collect();
    assert_eq!(folds.len(), 1, "{:?}", branch.special);
    assert_eq!(
        branch.special.len(),
        1,
        "only the fold: {:?}",
        branch.special
    );
    let fold = folds[0];
    assert_eq!(fold.refinement, Refinement::Converged);
    assert!(
        (fold.point.parameter + 0.25).abs() < 1e-8,
        "fold at {}",
        fold.point.parameter
    );
    let (r, _) = radius(&fold.point.profile);
    assert!((r * r - 0.5).abs() < 1e-4, "r^2 = {} at the fold", r * r);
    // the small orbits are unstable (one multiplier outside), the large ones stable
    assert_eq!(fold.unstable, (1, 0));
    for point in &branch.points {
        let mu = point.parameter;
        let (r, _) = radius(&point.profile);
        let r2 = r * r;
        // on the branch mu = r^4 - r^2, whichever side of the fold
        assert!((mu - (r2 * r2 - r2)).abs() < 1e-8, "mu {mu}, r^2 {r2}");
        let exact = (2.0 * PI * (2.0 * r2 - 4.0 * r2 * r2)).exp();
        let found = point.multipliers.values[0].re;
        assert!(
            (found - exact).abs() < 1e-7 * exact.max(1.0),
            "r^2 {r2}: multiplier {found} vs {exact}"
        );
        assert_eq!(point.unstable, usize::from(r2 < 0.5));
    }
}

#[test]
fn the_driven_oscillator_loses_stability_in_a_neimark_sacker_point_at_mu_one_half() {
    let model = NormalForm::new(NormalFormKind::Torus);
    let branch = hopf_branch(&model, (-0.5, 1.0), 20);
    assert_eq!(branch.special.len(), 1, "{:?}", branch.special);
    let ns = &branch.special[0];
    let OrbitSpecialKind::NeimarkSacker { angle } = ns.kind else {
        panic!("{:?}", ns.kind)
    };
    assert_eq!(ns.refinement, Refinement::Converged);
    assert!(
        (ns.point.parameter - 0.5).abs() < 1e-8,
        "NS at {}",
        ns.point.parameter
    );
    assert!((angle - 0.6 * PI).abs() < 1e-8, "angle {angle}");
    assert_eq!(ns.unstable, (0, 2));
    for point in &branch.points {
        let mu = point.parameter;
        let pair = (2.0 * PI * (mu - 0.5)).exp();
        let found = point
            .multipliers
            .values
            .iter()
            .filter(|m| m.im.abs() > 1e-3)
            .map(|m| m.norm())
            .collect::<Vec<_>>();
        assert_eq!(found.len(), 2, "mu {mu}: {:?}", point.multipliers.values);
        for f in found {
            assert!(
                (f - pair).abs() < 1e-8 * pair.max(1.0),
                "mu {mu}: {f} vs {pair}"
            );
        }
        assert_eq!(point.unstable, if mu > 0.5 { 2 } else { 0 });
    }
}

#[test]
fn orbits_converge_at_the_collocation_order() {
    // Radius error at mu = 0.5 of the supercritical form on coarse meshes of degree 4:
    // superconvergence at the nodes makes it O(h^8); halving h divides it by ~256.
    let model = NormalForm::new(NormalFormKind::Hopf);
    let error = |intervals: usize| {
        let branch = hopf_branch(&model, (-0.1, 0.5), intervals);
        let point = branch.points.last().unwrap();
        let (r, _) = radius(&point.profile);
        (r - point.parameter.sqrt()).abs()
    };
    let (coarse, fine) = (error(3), error(6));
    assert!(fine < coarse, "{coarse} then {fine}");
    assert!(coarse / fine > 50.0, "ratio {}", coarse / fine);
}

/// The Rössler system at a = b = 0.2: the orbit born where the equilibria meet (c = 2 sqrt(a b)
/// = 0.4, a fold with a Hopf pair, found as the branch's Hopf point) period-doubles as c grows
/// (the start of the cascade to chaos). The period
/// doubling is located where a multiplier is -1, and a direct integration of the variational
/// equation along the orbit (shooting) gives the same period closure and multipliers; the
/// branch switched onto there has twice the period and doubles again.
#[test]
fn the_rossler_orbit_period_doubles_where_shooting_finds_a_multiplier_minus_one_and_doubles_again()
{
    use clusterfold_framework::continuation::{
        continue_branch, ClusterBranchProblem, Continuation, SpecialKind,
    };
    use clusterfold_framework::equilibria::ClusterState;
    use clusterfold_framework::orbits::{orbit_from_period_doubling, OrbitPoint};
    use clusterfold_framework::testing::models::Rossler;
    use clusterfold_framework::testing::Conformance;
    let model = Rossler::new();
    let report = Conformance::default()
        .check(&model, &[0.2, 0.2, 1.3])
        .unwrap();
    assert!(report.jacobian.unwrap() < 1e-8, "{report:?}");
    let p = vec![0.2, 0.2, 0.5];
    let equilibrium = Rossler::inner_equilibrium(&p).unwrap();
    let partition = Partition::new(&[1]).unwrap();
    let field = ClusterField::new(&model, partition.clone()).unwrap();
    let start = ClusterState {
        partition,
        clusters: equilibrium.to_vec(),
        frequency: None,
        residual: 0.0,
    };
    let mut branch_problem = ClusterBranchProblem::new(field.clone(), 2, p.clone(), &equilibrium);
    let z = branch_problem.pack(&start, 0.5);
    let branch = continue_branch(
        &mut branch_problem,
        &z,
        &[0.0, 0.0, 0.0, -1.0],
        &Continuation::within(0.3, 4.0),
    );
    let hopf = branch
        .special
        .iter()
        .find(|s| matches!(s.kind, SpecialKind::Hopf { .. }))
        .unwrap_or_else(|| {
            panic!(
                "no Hopf point: {:?} {:?}",
                branch
                    .special
                    .iter()
                    .map(|s| (&s.kind, s.parameter))
                    .collect::<Vec<_>>(),
                branch
                    .points
                    .iter()
                    .step_by(20)
                    .map(|p| (p.parameter, p.unstable))
                    .collect::<Vec<_>>()
            )
        });
    let mesh = CollocationMesh::uniform(40, 4).unwrap();
    let mut problem = PeriodicOrbitProblem::new(field, 2, p.clone(), mesh, false);
    let (z, t) = orbit_from_hopf(
        &mut problem,
        &hopf.state.clusters,
        0.0,
        hopf.parameter,
        1e-3,
        1e-11,
    )
    .unwrap();
    let mut options = OrbitOptions::within(0.0, 4.0);
    options.continuation.max_points = 400;
    options.continuation.max_step = 0.2;
    let orbits = continue_orbits(&problem, &z, &t, &options, |_| true);
    let doublings: Vec<_> = orbits
        .special
        .iter()
        .filter(|s| s.kind == OrbitSpecialKind::PeriodDoubling)
        .collect();
    assert_eq!(
        doublings.len(),
        1,
        "{:?} {:?}",
        orbits
            .special
            .iter()
            .map(|s| (&s.kind, s.point.parameter))
            .collect::<Vec<_>>(),
        orbits.stop
    );
    let pd = doublings[0];
    assert_eq!(pd.refinement, Refinement::Converged);
    assert_eq!(pd.unstable, (0, 1));
    let c = pd.point.parameter;
    // found at c = 2.8324450 (period 5.7698); the first doubling of this cascade is usually
    // quoted as c = 2.83 (the shooting check below is the independent one)
    assert!((2.825..2.84).contains(&c), "PD at c = {c}");
    let critical = pd
        .point
        .multipliers
        .values
        .iter()
        .min_by(|a, b| (*a + 1.0).norm().total_cmp(&(*b + 1.0).norm()))
        .unwrap();
    assert!((critical + 1.0).norm() < 1e-6, "{critical}");
    // The period-doubled branch: born with twice the period, stable where the first orbit is
    // unstable, and itself doubling again near c = 3.84, the second doubling of the cascade.
    let (doubled, z2, t2) = orbit_from_period_doubling(&problem, pd, 1e-3, 1e-11).unwrap();
    let onset = OrbitPoint::at(&doubled, &z2).unwrap();
    assert!(
        (onset.period - 2.0 * pd.point.period).abs() < 1e-4,
        "{}",
        onset.period
    );
    let mut doubled_options = OrbitOptions::within(0.0, 4.0);
    doubled_options.continuation.max_points = 400;
    doubled_options.continuation.max_step = 0.2;
    let twice = continue_orbits(&doubled, &z2, &t2, &doubled_options, |_| true);
    assert!(twice.points.iter().all(|o| o.parameter > c - 1e-6));
    let second: Vec<_> = twice
        .special
        .iter()
        .filter(|s| s.kind == OrbitSpecialKind::PeriodDoubling)
        .collect();
    assert_eq!(
        second.len(),
        1,
        "{:?}",
        twice
            .special
            .iter()
            .map(|s| (&s.kind, s.point.parameter))
            .collect::<Vec<_>>()
    );
    let c2 = second[0].point.parameter;
    // found at c = 3.8373582 (period 11.5727); usually quoted as 3.837
    assert!((3.83..3.845).contains(&c2), "second PD at c = {c2}");
    let between = twice
        .points
        .iter()
        .find(|o| (o.parameter - 3.2).abs() < 0.1)
        .unwrap();
    assert_eq!(between.unstable, 0);
    // Shooting on the same problem, from the collocation orbit: the orbit closes under
    // integration (RK4, 4 segments of 5000 steps) with the same period and start.
    let shot = |problem: &PeriodicOrbitProblem<'_>, point: &OrbitPoint| {
        let mut shooting = ShootingProblem::like(problem, 4, 5000).unwrap();
        let guess = shooting.from_orbit(point, 4).unwrap();
        let orbit = shooting.solve(&guess, 1e-10).unwrap();
        let moved = (0..3)
            .map(|i| (orbit.z[i] - guess[i]).abs())
            .fold(0.0, f64::max);
        assert!(
            moved < 1e-7,
            "the orbit does not close under integration: {moved:e}"
        );
        assert!((orbit.period - point.period).abs() < 1e-7);
        orbit
    };
    shot(&doubled, between);
    let halves = ShootingProblem::like(&doubled, 2, 1)
        .unwrap()
        .from_orbit(between, 4)
        .unwrap();
    let half = (0..3)
        .map(|i| (halves[i] - halves[3 + i]).abs())
        .fold(0.0, f64::max);
    assert!(
        half > 1e-2,
        "the doubled orbit is not the single one twice: {half:e}"
    );
    let at_doubling = shot(&problem, &pd.point);
    let near = at_doubling
        .multipliers
        .values
        .iter()
        .min_by(|a, b| (*a + 1.0).norm().total_cmp(&(*b + 1.0).norm()))
        .unwrap();
    assert!((near + 1.0).norm() < 1e-5, "shooting multiplier {near}");
    // and away from the doubling the two methods agree on every multiplier
    let before = orbits
        .points
        .iter()
        .find(|o| (o.parameter - 2.0).abs() < 0.2)
        .unwrap();
    let shot_before = shot(&problem, before);
    let mut shot_values = shot_before.multipliers.values.clone();
    shot_values.extend(shot_before.multipliers.trivial.iter().copied());
    let mut collocated: Vec<_> = before.multipliers.values.clone();
    collocated.extend(before.multipliers.trivial.iter().copied());
    for mu in &collocated {
        let nearest = shot_values
            .iter()
            .map(|s| (s - mu).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-6 * mu.norm().max(1.0),
            "{mu} not among {shot_values:?}"
        );
    }
}

#[test]
fn unusable_options_give_an_empty_branch_that_names_the_option() {
    let model = NormalForm::new(NormalFormKind::Hopf);
    let field = ClusterField::new(&model, Partition::new(&[1]).unwrap()).unwrap();
    let mesh = CollocationMesh::uniform(8, 3).unwrap();
    let mut problem = PeriodicOrbitProblem::new(field, 0, vec![0.0, 0.0], mesh, false);
    let (start, tangent) =
        orbit_from_hopf(&mut problem, &[0.0, 0.0], 0.0, 0.0, 0.02, 1e-11).unwrap();
    let mut options = OrbitOptions::within(0.0, 1.0);
    options.continuation.step = 0.0;
    let branch = continue_orbits(&problem, &start, &tangent, &options, |_| true);
    assert!(branch.points.is_empty());
    match &branch.stop {
        OrbitStop::Failure(e) => assert!(e.to_string().contains("`step`"), "{e}"),
        other => panic!("{other:?}"),
    }
    // and an interrupt from the first point on keeps what was found
    let options = OrbitOptions::within(0.0, 1.0);
    let mut seen = 0;
    let branch = continue_orbits(&problem, &start, &tangent, &options, |_| {
        seen += 1;
        seen < 3
    });
    assert_eq!(branch.stop, OrbitStop::Interrupted);
    assert_eq!(branch.points.len(), 3);
}

/// The registry of the Brusselator ensemble, as a config names it: `plugin = "brusselator"`.
fn brusselator_registry() -> Registry {
    let mut registry = Registry::new();
    registry.register(BuiltinModel {
        name: "brusselator",
        version: "test",
        description: "the mean-coupled Brusselator ensemble",
        parameters: || Brusselator::new(1).parameters().to_vec(),
        create: |spec| Ok(Box::new(Brusselator::new(spec.required_units()?))),
    });
    registry.register(BuiltinModel {
        name: "rossler",
        version: "test",
        description: "the Rossler system",
        parameters: || Rossler::new().parameters().to_vec(),
        create: |_| Ok(Box::new(Rossler::new())),
    });
    registry
}

/// Runs `config` (written to `dir/run.toml`) with the test models, outputs under `dir/out`.
fn run_config(dir: &std::path::Path, config: &str) -> Result<(), String> {
    std::fs::create_dir_all(dir).unwrap();
    let file = dir.join("run.toml");
    std::fs::write(&file, config).unwrap();
    let config = Config::load(&file).map_err(|e| e.to_string())?;
    let options = RunOptions {
        show_progress: false,
        plots: false,
        ..RunOptions::new(dir.join("out"))
    };
    analysis::run(
        &config,
        &brusselator_registry(),
        &options,
        &Interrupt::new(),
        &mut |_| {},
    )
    .map(|_| ())
    .map_err(|e| e.to_string())
}

/// The Rossler system's orbits from its Hopf point, saved; a second run restarts from the
/// saved period doubling by its label (AUTO's IRS at a PD) and follows the doubled branch,
/// which starts at twice the period and doubles again at c = 3.8374 (where the library-level
/// test finds it); a run from a saved orbit row goes on along the first branch.
#[test]
fn a_saved_period_doubling_restarts_the_doubled_branch_of_the_rossler_orbit() {
    let dir = std::env::temp_dir().join(format!("clusterfold-rossler-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let model = "[model]\nplugin = \"rossler\"\nunits = 1\nparameters = { a = 0.2, b = 0.2 }\n";
    let continuation = |name: &str, c: f64, range: &str, start: &str, direction: &str| {
        format!(
            "{model}[[analysis]]\nkind = \"continuation\"\nname = \"{name}\"\n\
             parameters = {{ c = {c} }}\nparameter = \"c\"\nrange = {range}\n\
             start = {start}\ndirection = \"{direction}\"\n\
             [analysis.orbits]\nintervals = 40\nmax_step = 0.2\nmax_points = 400\n"
        )
    };
    run_config(
        &dir,
        &continuation(
            "first",
            0.5,
            "[0.3, 3.0]",
            "{ partition = [1], guess = [[0.1, -0.5, 0.5]] }",
            "down",
        ),
    )
    .unwrap();
    let special = csv_rows(&dir.join("out/first/orbit_special_points.csv"));
    let doublings: Vec<&Vec<String>> = special.iter().filter(|r| r[1] == "PD").collect();
    assert_eq!(doublings.len(), 1, "{special:?}");
    let (c_pd, period_pd): (f64, f64) = (
        doublings[0][2].parse().unwrap(),
        doublings[0][3].parse().unwrap(),
    );
    assert!((c_pd - 2.8324450).abs() < 1e-6, "{c_pd}");
    let restart = |start: &str| {
        continuation(
            "restart",
            1.0,
            "[2.0, 4.0]",
            &format!("{{ from = \"out/first/orbit_special_points.csv\", {start} }}"),
            "up",
        )
    };
    run_config(&dir, &restart("label = \"PD\"")).unwrap();
    let out = dir.join("out/restart");
    let orbits = csv_rows(&out.join("orbits.csv"));
    assert!(orbits.iter().all(|r| r[1] == "PD"), "{orbits:?}");
    let first_period: f64 = orbits[0][5].parse().unwrap();
    assert!(
        (first_period - 2.0 * period_pd).abs() < 1e-5,
        "{first_period} vs {period_pd}"
    );
    let second: Vec<f64> = csv_rows(&out.join("orbit_special_points.csv"))
        .iter()
        .filter(|r| r[1] == "PD")
        .map(|r| r[2].parse().unwrap())
        .collect();
    assert_eq!(second.len(), 1, "{second:?}");
    assert!(
        (second[0] - 3.8373582).abs() < 1e-6,
        "second PD at {}",
        second[0]
    );
    // the saved parameter, not this analysis's c = 1, is where the branch starts
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("record.json")).unwrap()).unwrap();
    assert_eq!(record["details"]["start"]["saved_value"], c_pd);

    // a label the table lacks, and an orbit without [analysis.orbits], are refused
    let error = run_config(&dir, &restart("label = \"NS\"")).unwrap_err();
    assert!(
        error.contains("has no row of kind `NS` (its kinds: PD)"),
        "{error}"
    );
    let without_orbits = restart("label = \"PD\"").replace("[analysis.orbits]", "[unused]");
    let without_orbits = without_orbits.split("[unused]").next().unwrap().to_string();
    let error = run_config(&dir, &without_orbits).unwrap_err();
    assert!(error.contains("add `[analysis.orbits]`"), "{error}");
    let switching = restart("label = \"PD\"").replace(
        "direction = \"up\"\n",
        "direction = \"up\"\nswitch_depth = 1\n",
    );
    let error = run_config(&dir, &switching).unwrap_err();
    assert!(
        error.contains("switch_depth") && error.contains("applies to branches of equilibria"),
        "{error}"
    );
    // a `stability` does not start from a saved orbit
    let stability = format!(
        "{model}[[analysis]]\nkind = \"stability\"\n\
         start = {{ from = \"out/first/orbit_special_points.csv\", label = \"PD\" }}\n"
    );
    let error = run_config(&dir, &stability).unwrap_err();
    assert!(
        error.contains("analysis[0].start.from")
            && error.contains("starts a branch of periodic orbits"),
        "{error}"
    );

    // a saved orbit of the first branch, row 10, goes on along that branch: the same
    // orbits, so its period doubling comes back where the first run located it
    let row = continuation(
        "row",
        1.0,
        "[0.3, 3.0]",
        "{ from = \"out/first/orbits.csv\", row = 10 }",
        "up",
    );
    run_config(&dir, &row).unwrap();
    let again: Vec<f64> = csv_rows(&dir.join("out/row/orbit_special_points.csv"))
        .iter()
        .filter(|r| r[1] == "PD")
        .map(|r| r[2].parse().unwrap())
        .collect();
    assert_eq!(again.len(), 1, "{again:?}");
    assert!((again[0] - c_pd).abs() < 1e-8, "{} vs {c_pd}", again[0]);
    let saved_rows = csv_rows(&dir.join("out/first/orbits.csv"));
    let restarted = csv_rows(&dir.join("out/row/orbits.csv"));
    assert_eq!(
        restarted[0][4], saved_rows[9][4],
        "the saved parameter value"
    );
    let (saved_period, period): (f64, f64) = (
        saved_rows[9][5].parse().unwrap(),
        restarted[0][5].parse().unwrap(),
    );
    assert!(
        (saved_period - period).abs() < 1e-9,
        "{saved_period} vs {period}"
    );
    // and it is the saved orbit itself, node by node (the saved profile is the guess, and its
    // phase the reference: a profile read from the wrong place converges elsewhere in phase)
    use clusterfold_framework::output::npy;
    let (shape, saved_profiles) = npy::read(&dir.join("out/first/orbits.npy")).unwrap();
    let (_, restarted_profiles) = npy::read(&dir.join("out/row/orbits.npy")).unwrap();
    let length = (shape[1] * shape[2]) as usize;
    let saved_orbit = &saved_profiles[9 * length..10 * length];
    let moved = saved_orbit
        .iter()
        .zip(&restarted_profiles[..length])
        .filter(|(a, _)| !a.is_nan())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved < 1e-8, "the restarted orbit moved by {moved:e}");

    // refused: another degree than the saved mesh's, a stability analysis, a missing profile
    let error = run_config(&dir, &row.replace("intervals = 40", "degree = 3")).unwrap_err();
    assert!(error.contains("are not a mesh of degree 3"), "{error}");
    let stability = format!(
        "{model}[[analysis]]\nkind = \"stability\"\n\
         start = {{ from = \"out/first/orbits.csv\", row = 10 }}\n"
    );
    let error = run_config(&dir, &stability).unwrap_err();
    assert!(
        error.contains("a saved orbit (a row of orbits.csv"),
        "{error}"
    );
    let times = dir.join("out/first/orbit_times.npy");
    let (times_shape, saved_times) = npy::read(&times).unwrap();
    npy::write(&times, &[3, 2], &[0.0; 6]).unwrap();
    let error = run_config(&dir, &row).unwrap_err();
    assert!(error.contains("has shape"), "{error}");
    npy::write(&times, &times_shape, &saved_times).unwrap();
    let profiles = dir.join("out/first/orbits.npy");
    let mut holed = saved_profiles.clone();
    holed[9 * length] = f64::NAN;
    npy::write(&profiles, &shape, &holed).unwrap();
    let error = run_config(&dir, &row).unwrap_err();
    assert!(error.contains("holds no complete orbit"), "{error}");
    std::fs::remove_file(&times).unwrap();
    let error = run_config(&dir, &row).unwrap_err();
    assert!(
        error.contains("the profile of") && error.contains("orbit_times.npy"),
        "{error}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Rows of a CSV under its header, split at commas.
fn csv_rows(path: &std::path::Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|line| line.split(',').map(str::to_string).collect())
        .collect()
}

/// Two Brusselators (a = 1.3) repelling each other through x (kx = -0.5): the synchronized
/// state at (a, b / a) loses its integrity in an oscillatory transverse point at
/// b = 1 + a^2 + kx = 2.19, frequency sqrt(a^2 / 2), before its own Hopf point at
/// b = 1 + a^2 = 2.69, frequency a. A
/// continuation of sync with `[analysis.orbits]` follows the orbits born at both: at the Hopf
/// point the synchronized oscillation (period 2 pi / a at onset), at the transverse point the
/// orbits of the 1-1 partition, whose two units oscillate half a period apart (the
/// spatio-temporal symmetry of an S_2-equivariant Hopf point: equal extremes in both units).
#[test]
fn the_brusselator_pairs_orbits_start_at_its_hopf_and_oscillatory_transverse_points() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("brusselator-orbits");
    let _ = std::fs::remove_dir_all(&dir);
    run_config(
        &dir,
        "[model]\nplugin = \"brusselator\"\nunits = 2\n\
         parameters = { a = 1.3, b = 1.8, kx = -0.5, ky = 0.0 }\n\
         [[analysis]]\nkind = \"continuation\"\nname = \"sync\"\nparameter = \"b\"\n\
         range = [1.8, 3.0]\nstart = { state = \"sync\" }\ndirection = \"up\"\n\
         [analysis.orbits]\nintervals = 20\nmax_points = 30\namplitude = 1e-4\n",
    )
    .unwrap();
    let out = dir.join("out/sync");

    let p = [1.3, 0.0, -0.5, 0.0];
    let (hopf, omega) = Brusselator::sync_hopf(&p);
    let (transverse, omega_transverse) = Brusselator::transverse_hopf(&p).unwrap();
    let special = csv_rows(&out.join("special_points.csv"));
    let located = |kind: &str| -> Vec<f64> {
        special
            .iter()
            .filter(|row| row[2] == kind)
            .map(|row| row[3].parse().unwrap())
            .collect()
    };
    assert_eq!(located("HB").len(), 1, "{special:?}");
    assert_eq!(located("T").len(), 1, "{special:?}");
    assert!((located("HB")[0] - hopf).abs() < 1e-8, "{special:?}");
    assert!((located("T")[0] - transverse).abs() < 1e-8, "{special:?}");

    let orbits = csv_rows(&out.join("orbits.csv"));
    let onset = |origin: &str, partition: &str| -> &Vec<String> {
        orbits
            .iter()
            .find(|row| row[1] == origin && row[2] == partition && row[3] == "0")
            .unwrap_or_else(|| panic!("no {partition} orbits from {origin}: {orbits:?}"))
    };
    let number = |row: &Vec<String>, column: usize| -> f64 { row[column].parse().unwrap() };
    let from_hopf = onset("HB", "2");
    let from_transverse = onset("T", "1-1");
    assert!(
        (number(from_hopf, 5) - 2.0 * PI / omega).abs() < 1e-6,
        "{from_hopf:?}"
    );
    assert!(
        (number(from_transverse, 5) - 2.0 * PI / omega_transverse).abs() < 1e-6,
        "{from_transverse:?}"
    );
    // Every orbit of the 1-1 branch: the extremes of x and y agree between the two units, and
    // the largest x differs from the smallest (a true oscillation).
    let header = std::fs::read_to_string(out.join("orbits.csv")).unwrap();
    let header: Vec<&str> = header.lines().next().unwrap().split(',').collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column `{name}` in {header:?}"))
    };
    let pairs: Vec<_> = orbits
        .iter()
        .filter(|row| row[1] == "T" && row[2] == "1-1")
        .collect();
    assert!(pairs.len() > 5, "{pairs:?}");
    for row in pairs {
        for extreme in ["max x", "min x", "max y", "min y"] {
            let one = number(row, column(&format!("{extreme} (cluster 1)")));
            let two = number(row, column(&format!("{extreme} (cluster 2)")));
            assert!(
                (one - two).abs() < 1e-8,
                "{extreme}: {one} vs {two} in {row:?}"
            );
        }
        let spread =
            number(row, column("max x (cluster 1)")) - number(row, column("min x (cluster 1)"));
        assert!(spread > 1e-5, "{row:?}");
    }
}

/// A third coordinate destabilised by the Hopf orbit, z' = (r^2 - 1/2) z - z^3: on the orbits
/// r^2 = mu, z = 0 its multiplier exp(2 pi (mu - 1/2)) passes +1 at mu = 1/2 while the branch
/// goes straight on: a branch point of cycles (BPC), not a fold, located to 1e-8.
#[test]
fn a_real_multiplier_through_plus_one_on_a_straight_branch_is_a_branch_point_of_cycles() {
    let model = NormalForm::new(NormalFormKind::CycleBranchPoint);
    let branch = hopf_branch(&model, (-0.5, 1.0), 20);
    assert_eq!(branch.stop, OrbitStop::ParameterBound, "{:?}", branch.stop);
    assert_eq!(branch.special.len(), 1, "{:?}", branch.special);
    let bp = &branch.special[0];
    assert_eq!(bp.kind, OrbitSpecialKind::BranchPoint);
    assert_eq!(bp.kind.label(), "BPC");
    assert_eq!(bp.refinement, Refinement::Converged);
    assert!(
        (bp.point.parameter - 0.5).abs() < 1e-8,
        "BPC at {}",
        bp.point.parameter
    );
    assert_eq!(bp.unstable, (0, 1));
    for point in &branch.points {
        let exact = (2.0 * PI * (point.parameter - 0.5)).exp();
        let nearest = point
            .multipliers
            .values
            .iter()
            .map(|m| (m.re - exact).abs() + m.im.abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-7 * exact.max(1.0),
            "mu {}: {:?}",
            point.parameter,
            point.multipliers.values
        );
    }
}
