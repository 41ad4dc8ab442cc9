//! Monte Carlo campaigns (issue 15): reproducibility per run, shards and
//! their merge, per-run failures, dispersion statistics, the library API on
//! compiled-style `Dynamics` code with a control law, the outputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use eomgen::campaign::{
    Draw, RunOptions, Table, draw, load_campaign, prepare, run_seed, run_with, shard_range,
};
use eomgen_runtime::rotation::{cross, mat3_vec, quat_mul, quat_to_dcm};
use eomgen_runtime::{Dynamics, DynamicsSystem};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("campaign_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn eomgen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eomgen")).args(args).env("NO_COLOR", "1").output().unwrap()
}

fn succeed(out: &Output) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "exit {:?}\n{stdout}\n{}", out.status, String::from_utf8_lossy(&out.stderr));
    stdout
}

fn stderr_of_failure(out: &Output) -> String {
    assert!(!out.status.success(), "expected a failure, got\n{}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A campaign file in `dir` on the bundled satellite, with `body` after the common keys.
fn campaign_file(dir: &Path, runs: u64, body: &str) -> PathBuf {
    let model = workspace().join("models/satellite_three_wheels.toml");
    let text = format!(
        "model = {model:?}\nruns = {runs}\nseed = 7\nduration = 2.0\noutput_interval = 0.5\n{body}",
        model = model.display().to_string()
    );
    let path = dir.join("campaign.toml");
    std::fs::write(&path, text).unwrap();
    path
}

const DISPERSIONS: &str = r#"
[[dispersions]]
path = "bus.mass"
normal = { mean = 500.0, std = 10.0 }
[[dispersions]]
path = "initial.wheel_x.rate"
uniform = { low = 15.0, high = 25.0 }
[[dispersions]]
path = "initial.base.angular_velocity[1]"
normal = { mean = -0.03, std = 0.005 }
[[dispersions]]
path = "initial.base.orientation"
attitude = { std_deg = 2.0 }
"#;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn sixty_four_runs_locally_equal_two_merged_shards() {
    let dir = scratch("shards");
    let file = campaign_file(&dir, 64, DISPERSIONS);
    let (f, local, sharded) = (file.to_str().unwrap(), dir.join("local"), dir.join("sharded"));
    succeed(&eomgen(&["campaign", f, "-o", local.to_str().unwrap(), "--quiet", "--no-plots"]));
    let s = sharded.to_str().unwrap();
    // Shards in any order, each with its own thread count.
    succeed(&eomgen(&["campaign", f, "-o", s, "--quiet", "--shard", "2/2", "--jobs", "1"]));
    succeed(&eomgen(&["campaign", f, "-o", s, "--quiet", "--shard", "1/2"]));
    let merged = succeed(&eomgen(&["campaign", "merge", s, "--no-plots"]));
    assert!(merged.contains("merged 64 runs"), "{merged}");
    let csv = read(&local.join("runs.csv"));
    assert_eq!(csv.lines().count(), 65);
    assert_eq!(csv, read(&sharded.join("runs.csv")), "merged shards differ from the local run");
    assert_eq!(read(&local.join("summary.json")), read(&sharded.join("summary.json")));
    assert_eq!(
        std::fs::read(local.join("runs.parquet")).unwrap(),
        std::fs::read(sharded.join("runs.parquet")).unwrap()
    );
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header[..7],
        [
            "run",
            "seed",
            "bus.mass",
            "initial.wheel_x.rate",
            "initial.base.angular_velocity[1]",
            "initial.base.orientation",
            "final.t"
        ]
    );
    // Every run moved: the dispersed initial rates reach the final state.
    let finals: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(header.iter().position(|h| *h == "final.wheel_x.rate").unwrap()).unwrap())
        .collect();
    let distinct: std::collections::BTreeSet<&str> = finals.iter().copied().collect();
    assert_eq!(distinct.len(), 64, "every run has its own outcome");

    // A missing part and a second split are refused.
    std::fs::remove_file(sharded.join("parts/part-2-of-2.json")).unwrap();
    let err = stderr_of_failure(&eomgen(&["campaign", "merge", s]));
    assert!(err.contains("missing shard(s) 2 of 2"), "{err}");
    succeed(&eomgen(&["campaign", f, "-o", s, "--quiet", "--shard", "2/3"]));
    let err = stderr_of_failure(&eomgen(&["campaign", "merge", s]));
    assert!(err.contains("duplicate shards"), "{err}");
}

#[test]
fn a_run_depends_only_on_the_seed_and_its_index() {
    let dir = scratch("reproducible");
    let big = load_campaign(campaign_file(&dir, 64, DISPERSIONS)).unwrap();
    let small_dir = dir.join("small");
    std::fs::create_dir_all(&small_dir).unwrap();
    let small = load_campaign(campaign_file(&small_dir, 5, DISPERSIONS)).unwrap();
    for k in [0, 3, 4] {
        let (a, b) = (prepare(&big, k), prepare(&small, k));
        assert_eq!((a.seed, &a.values), (b.seed, &b.values), "run {k}");
        assert_eq!(a.seed, run_seed(7, k));
    }
    assert_ne!(prepare(&big, 1).values, prepare(&big, 2).values);
    // Shards partition the runs.
    for n in 1..=7u64 {
        let all: Vec<u64> = (1..=n).flat_map(|k| shard_range(64, k, n)).collect();
        assert_eq!(all, (0..64).collect::<Vec<_>>(), "{n} shards");
    }
}

#[test]
fn an_invalid_dispersed_model_is_a_failed_run_with_its_reason() {
    let dir = scratch("failures");
    let body = "[[dispersions]]\npath = \"wheel_y.mass\"\nuniform = { low = -2.0, high = 3.0 }\n";
    let campaign = load_campaign(campaign_file(&dir, 40, body)).unwrap();
    let out = dir.join("out");
    let report = succeed(&eomgen(&[
        "campaign",
        campaign.file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
        "--no-plots",
    ]));
    let csv = read(&out.join("runs.csv"));
    let failures = read(&out.join("failures.csv"));
    let mut failed = 0;
    for line in csv.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let mass: f64 = fields[2].parse().unwrap();
        let row_failed = fields[3].is_empty();
        assert_eq!(row_failed, mass <= 0.0, "run {}: mass {mass}", fields[0]);
        if row_failed {
            failed += 1;
            let reason =
                failures.lines().find(|l| l.starts_with(&format!("{},", fields[0]))).expect("listed in failures.csv");
            assert!(reason.contains("body `wheel_y` has mass") && reason.contains("must be >= 0"), "{reason}");
        }
    }
    assert!(failed > 5 && failed < 35, "{failed} of 40 failed");
    assert!(report.contains(&format!("{failed} failed")), "{report}");
    let summary: serde_json::Value = serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(summary["failed"], failed);
    assert_eq!(summary["outcomes"]["final.t"]["count"], 40 - failed);
}

/// Kolmogorov-Smirnov distance of samples from a continuous CDF.
fn ks_distance(mut xs: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    xs.iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            (f - i as f64 / n).abs().max(((i + 1) as f64 / n - f).abs())
        })
        .fold(0.0, |a: f64, b| if b.is_nan() || a.is_nan() { f64::NAN } else { a.max(b) })
}

/// Standard normal CDF via the complementary error function (Abramowitz-Stegun 7.1.26, |error| < 1.5e-7).
fn normal_cdf(z: f64) -> f64 {
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.3275911 * x);
    let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    let erfc = poly * (-x * x).exp();
    if z >= 0.0 { 1.0 - 0.5 * erfc } else { 0.5 * erfc }
}

#[test]
fn dispersions_follow_their_distributions() {
    let dir = scratch("statistics");
    let n = 4000u64;
    let campaign = load_campaign(campaign_file(&dir, n, DISPERSIONS)).unwrap();
    let samples: Vec<_> = (0..n).map(|k| prepare(&campaign, k)).collect();
    let column = |i: usize| samples.iter().map(|s| s.values[i]).collect::<Vec<f64>>();
    // KS critical value at alpha = 0.001 is 1.95 / sqrt(n); the seed is fixed, so this cannot flake.
    let critical = 1.95 / (n as f64).sqrt();
    let mass = column(0);
    let d = ks_distance(mass.clone(), |x| normal_cdf((x - 500.0) / 10.0));
    assert!(d < critical, "bus.mass: KS distance {d} >= {critical}");
    let d = ks_distance(mass.clone(), |x| normal_cdf((x - 505.0) / 10.0));
    assert!(d > critical, "the test must see a 0.5 sigma shift: {d}");
    let d = ks_distance(column(1), |x| ((x - 15.0) / 10.0).clamp(0.0, 1.0));
    assert!(d < critical, "wheel rate: KS distance {d}");
    let d = ks_distance(column(2), |x| normal_cdf((x + 0.03) / 0.005));
    assert!(d < critical, "angular velocity: KS distance {d}");
    // Attitude: the rotation vector has three N(0, sigma) components, so
    // (angle / sigma)^2 is chi-square with 3 degrees of freedom: CDF via the normal CDF.
    let chi3 = |x: f64| {
        let r = x.max(0.0).sqrt();
        2.0 * normal_cdf(r) - 1.0 - (2.0 / std::f64::consts::PI).sqrt() * r * (-x / 2.0).exp()
    };
    let sigma = 2.0f64;
    let d = ks_distance(column(3).iter().map(|a| (a / sigma).powi(2)).collect(), chi3);
    assert!(d < critical, "attitude angle: KS distance {d}");
    // The dispersed quaternion is the file's turned by the recorded angle (an independent reading of it).
    let base = campaign.model.joint_index("base").unwrap();
    let q_file = campaign
        .model
        .initial
        .iter()
        .find(|s| s.joint == base)
        .map_or([0.0, 0.0, 0.0, 1.0], |s| [s.q[3], s.q[4], s.q[5], s.q[6]]);
    for s in samples.iter().take(50) {
        let m = s.model.as_ref().unwrap();
        let q = &m.initial.iter().find(|st| st.joint == base).unwrap().q[3..7];
        let dot: f64 = q.iter().zip(q_file).map(|(a, b)| a * b).sum();
        let angle = 2.0 * dot.abs().min(1.0).acos();
        assert!((angle.to_degrees() - s.values[3]).abs() < 1e-6, "{} vs {}", angle.to_degrees(), s.values[3]);
        assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn a_rotation_draw_is_a_unit_quaternion_of_the_recorded_angle() {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for _ in 0..100 {
        let Draw::Rotation { angle_deg, quat } =
            draw(&eomgen::campaign::Distribution::Attitude { std_deg: 5.0 }, &mut rng)
        else {
            panic!("an attitude dispersion draws a rotation");
        };
        let back = quat_mul(&quat, &[-quat[0], -quat[1], -quat[2], quat[3]]);
        assert!((back[3] - 1.0).abs() < 1e-12);
        assert!((2.0 * quat[3].clamp(-1.0, 1.0).acos() - angle_deg.to_radians()).abs() < 1e-9);
    }
}

#[test]
fn revalidation_gives_back_every_bundled_model() {
    for entry in std::fs::read_dir(workspace().join("models")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") && !path.ends_with("Cargo.toml") {
            let model = eomgen::model::load_file(&path).unwrap();
            let mut back = model.revalidated().unwrap();
            // Initial quaternions are normalised again: equal to the last bit or two.
            for (b, m) in back.initial.iter_mut().zip(&model.initial) {
                for (x, y) in b.q.iter_mut().zip(&m.q) {
                    assert!((*x - y).abs() <= 4.0 * f64::EPSILON * y.abs().max(1.0), "{}: {x} vs {y}", path.display());
                    *x = *y;
                }
            }
            assert_eq!(back, model, "{}", path.display());
        }
    }
}

#[test]
fn bad_campaign_files_name_every_problem_with_its_line() {
    let dir = scratch("bad");
    let body = r#"
[[dispersions]]
path = "bus.masss"
normal = { mean = 1.0, std = 1.0 }
[[dispersions]]
path = "initial.base.orientation[0]"
normal = { mean = 0.0, std = 0.1 }
[[dispersions]]
path = "bus.mass"
attitude = { std_deg = 1.0 }
[[dispersions]]
path = "bus.inertia"
uniform = { low = 2.0, high = 1.0 }
"#;
    let file = campaign_file(&dir, 10, body);
    let err = stderr_of_failure(&eomgen(&["campaign", file.to_str().unwrap()]));
    for (needle, line) in [
        ("bus.masss", 8),
        ("quaternion is dispersed whole", 11),
        ("`attitude` disperses an orientation", 14),
        ("low 2, high 1", 18),
    ] {
        assert!(err.contains(needle), "missing `{needle}` in\n{err}");
        assert!(err.contains(&format!("campaign.toml:{line}:")), "no line {line} in\n{err}");
    }
    let unknown = campaign_file(&dir, 10, "colour = 3\n");
    let err = stderr_of_failure(&eomgen(&["campaign", unknown.to_str().unwrap()]));
    assert!(err.contains("colour") && err.contains("campaign.toml:6:"), "{err}");
}

#[test]
fn slurm_scripts_run_the_shards_as_an_array_and_merge_after_it() {
    let dir = scratch("slurm");
    let file = campaign_file(&dir, 64, DISPERSIONS);
    let out = dir.join("cluster");
    succeed(&eomgen(&["campaign", file.to_str().unwrap(), "-o", out.to_str().unwrap(), "--slurm", "--shards", "4"]));
    let array = read(&out.join("campaign.sbatch"));
    assert!(array.lines().any(|l| l == "#SBATCH --array=1-4"), "{array}");
    assert!(array.contains("--shard \"$SLURM_ARRAY_TASK_ID/4\""), "{array}");
    assert!(array.contains(&format!("'{}'", file.display())), "{array}");
    assert!(read(&out.join("merge.sbatch")).contains(&format!("campaign merge '{}'", out.display())));
    assert!(read(&out.join("submit.sh")).contains("--dependency=afterok:$array"));
}

#[test]
fn outputs_summary_parquet_plots_and_kept_trajectories() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;
    let dir = scratch("outputs");
    let file = campaign_file(&dir, 12, DISPERSIONS);
    let out = dir.join("out");
    succeed(&eomgen(&[
        "campaign",
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
        "--keep-trajectories",
        "3",
    ]));
    let csv = read(&out.join("runs.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    // summary.json against statistics computed here.
    let summary: serde_json::Value = serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    let col = header.iter().position(|h| *h == "final.wheel_x.rate").unwrap();
    let mut v: Vec<f64> = rows.iter().map(|r| r[col]).collect();
    v.sort_by(f64::total_cmp);
    let mean = v.iter().sum::<f64>() / 12.0;
    let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 11.0).sqrt();
    let s = &summary["outcomes"]["final.wheel_x.rate"];
    let close = |a: &serde_json::Value, b: f64| (a.as_f64().unwrap() - b).abs() <= 1e-12 * b.abs().max(1.0);
    assert!(close(&s["mean"], mean) && close(&s["std"], std), "{s}");
    assert!(close(&s["min"], v[0]) && close(&s["max"], v[11]) && close(&s["p50"], 0.5 * (v[5] + v[6])), "{s}");
    // p95 = v[10] + 0.45 (v[11] - v[10]) (rank 0.95 * 11 = 10.45).
    assert!(close(&s["p95"], v[10] + 0.45 * (v[11] - v[10])), "{s}");
    // Parquet: the same columns and values.
    let reader = SerializedFileReader::new(std::fs::File::open(out.join("runs.parquet")).unwrap()).unwrap();
    let fields: Vec<String> =
        reader.metadata().file_metadata().schema().get_fields().iter().map(|f| f.name().to_string()).collect();
    assert_eq!(fields, header);
    let parquet_rows: Vec<_> = reader.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(parquet_rows.len(), 12);
    for (prow, crow) in parquet_rows.iter().zip(&rows) {
        assert_eq!(prow.get_ulong(0).unwrap() as f64, crow[0]);
        assert_eq!(prow.get_double(col).unwrap(), crow[col]);
    }
    for name in ["histograms.png", "scatter_bus_mass.png", "scatter_initial_base_orientation.png"] {
        let bytes = std::fs::read(out.join(name)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000, "{name}");
    }
    let kept: Vec<_> = std::fs::read_dir(out.join("trajectories")).unwrap().collect();
    assert_eq!(kept.len(), 3);
    let traj = read(&out.join("trajectories/run-000002.csv"));
    assert_eq!(traj.lines().count(), 1 + 5, "0 .. 2 s every 0.5 s");
    let last: Vec<&str> = traj.lines().last().unwrap().split(',').collect();
    assert_eq!(last[col - 6].parse::<f64>().unwrap(), rows[2][col], "the kept trajectory ends at run 2's final row");
}

// ---- library API: any `Dynamics`, with a control law per run ----------------

/// One free rigid body (CoM at the frame origin) with a body-axes torque,
/// written by hand: `M = diag(m, m, m, I)`, `h = [0, ω × I ω]`, `Q = [0, u]`.
struct RigidBody {
    params: (f64, [f64; 3]),
}

impl Dynamics<7, 6, 3> for RigidBody {
    type Params = (f64, [f64; 3]);
    const NAME: &'static str = "rigid_body";
    const Q_NAMES: [&'static str; 7] = ["base.x", "base.y", "base.z", "base.qx", "base.qy", "base.qz", "base.qs"];
    const V_NAMES: [&'static str; 6] = ["base.vx", "base.vy", "base.vz", "base.wx", "base.wy", "base.wz"];
    const U_NAMES: [&'static str; 3] = ["torque.x", "torque.y", "torque.z"];
    const QUATERNIONS: &'static [usize] = &[3];
    fn params(&self) -> &Self::Params {
        &self.params
    }
    fn params_mut(&mut self) -> &mut Self::Params {
        &mut self.params
    }
    fn mass_matrix(&self, _q: &[f64; 7]) -> [[f64; 6]; 6] {
        let (m, i) = self.params;
        let mut out = [[0.0; 6]; 6];
        for k in 0..3 {
            out[k][k] = m;
            out[k + 3][k + 3] = i[k];
        }
        out
    }
    fn bias(&self, _q: &[f64; 7], v: &[f64; 6]) -> [f64; 6] {
        let i = self.params.1;
        let w = [v[3], v[4], v[5]];
        let g = cross(&w, &[i[0] * w[0], i[1] * w[1], i[2] * w[2]]);
        [0.0, 0.0, 0.0, g[0], g[1], g[2]]
    }
    fn generalized_forces(&self, _q: &[f64; 7], _v: &[f64; 6], u: &[f64; 3]) -> [f64; 6] {
        [0.0, 0.0, 0.0, u[0], u[1], u[2]]
    }
    fn potential_energy(&self, _q: &[f64; 7]) -> f64 {
        0.0
    }
    fn linear_momentum(&self, _q: &[f64; 7], v: &[f64; 6]) -> [f64; 3] {
        [self.params.0 * v[0], self.params.0 * v[1], self.params.0 * v[2]]
    }
    fn angular_momentum(&self, q: &[f64; 7], v: &[f64; 6]) -> [f64; 3] {
        let (m, i) = self.params;
        let spin = mat3_vec(&quat_to_dcm(&[q[3], q[4], q[5], q[6]]), &[i[0] * v[3], i[1] * v[4], i[2] * v[5]]);
        let orbit = cross(&[q[0], q[1], q[2]], &[m * v[0], m * v[1], m * v[2]]);
        [spin[0] + orbit[0], spin[1] + orbit[1], spin[2] + orbit[2]]
    }
}

const RIGID_BODY: &str = r#"
name = "rigid_body"
[[bodies]]
name = "bus"
mass = 100.0
inertia = [20.0, 25.0, 30.0]
[[joints]]
name = "base"
kind = "free"
parent = "world"
child = "bus"
[[loads]]
name = "torque"
body = "bus"
kind = "torque"
[initial]
base = { velocity = [0.1, 0.0, 0.0], angular_velocity = [0.3, 0.2, -0.1] }
"#;

const RIGID_DISPERSIONS: &str = r#"
[[dispersions]]
path = "bus.inertia.yy"
uniform = { low = 22.0, high = 28.0 }
[[dispersions]]
path = "initial.base.angular_velocity[0]"
normal = { mean = 0.3, std = 0.05 }
[[dispersions]]
path = "initial.base.orientation"
attitude = { std_deg = 10.0 }
"#;

fn rigid_body_campaign(name: &str) -> eomgen::campaign::Campaign {
    let dir = scratch(name);
    std::fs::write(dir.join("rigid_body.toml"), RIGID_BODY).unwrap();
    let text = format!(
        "model = \"rigid_body.toml\"\nruns = 16\nseed = 11\nduration = 20.0\noutput_interval = 1.0\n{RIGID_DISPERSIONS}"
    );
    std::fs::write(dir.join("campaign.toml"), text).unwrap();
    load_campaign(dir.join("campaign.toml")).unwrap()
}

/// `u = −k ω`: a rate damper (torques in body axes).
fn damper(k: f64) -> impl FnMut(f64, &[f64], &mut [f64]) {
    move |_t, x, u| {
        for i in 0..3 {
            u[i] = -k * x[7 + 3 + i];
        }
    }
}

fn compiled_run(campaign: &eomgen::campaign::Campaign, k_damp: f64) -> Vec<eomgen::campaign::RunResult> {
    let bus = campaign.model.body_index("bus").unwrap();
    run_with(campaign, 0..campaign.runs, &RunOptions::default(), &|_| {}, |_run, model| {
        let b = &model.bodies[bus];
        let system = DynamicsSystem::new(RigidBody { params: (b.mass, [b.inertia.xx, b.inertia.yy, b.inertia.zz]) });
        Ok((system, damper(k_damp)))
    })
    .unwrap()
}

#[test]
fn compiled_dynamics_with_a_control_law_match_the_interpreter() {
    let campaign = rigid_body_campaign("compiled");
    let interpreted = eomgen::campaign::InterpretedCampaign::new(&campaign);
    let reference = run_with(
        &campaign,
        0..campaign.runs,
        &RunOptions { jobs: Some(2), ..Default::default() },
        &|_| {},
        |_, model| Ok((interpreted.system(model)?, damper(5.0))),
    )
    .unwrap();
    let compiled = compiled_run(&campaign, 5.0);
    let columns = eomgen::campaign::final_columns(&campaign.model);
    let w = columns.iter().position(|c| c == "final.base.wx").unwrap();
    for (a, b) in reference.iter().zip(&compiled) {
        assert_eq!((a.run, &a.values), (b.run, &b.values));
        let (fa, fb) = (a.outcome.as_ref().unwrap(), b.outcome.as_ref().unwrap());
        for (c, (x, y)) in columns.iter().zip(fa.iter().zip(fb)) {
            assert!((x - y).abs() <= 1e-7 * (1.0 + x.abs()), "run {} {c}: interpreted {x}, compiled {y}", a.run);
        }
        // The damper acts: |ω| fell from ~0.37 rad/s by about e^(-5 t / I) over 20 s.
        let rate = fa[w..w + 3].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(rate < 0.1, "run {}: |ω| = {rate}", a.run);
    }
    // Without the control law the body keeps spinning.
    let free = compiled_run(&campaign, 0.0);
    let rate = |r: &eomgen::campaign::RunResult| {
        r.outcome.as_ref().unwrap()[w..w + 3].iter().map(|x| x * x).sum::<f64>().sqrt()
    };
    assert!(free.iter().all(|r| rate(r) > 0.2));
    let table = Table::new(&campaign, &compiled);
    assert_eq!(table.rows.len(), 16);
    assert!(table.failures.is_empty());
}

#[test]
fn campaign_defaults_are_simulate_defaults() {
    use eomgen::cli::simulate as s;
    assert_eq!(eomgen::campaign::DEFAULT_TOL, s::DEFAULT_TOL);
    assert_eq!(eomgen::campaign::DEFAULT_RK4_STEP, s::DEFAULT_RK4_STEP);
    assert_eq!(eomgen::campaign::DEFAULT_OUTPUT_INTERVAL, s::DEFAULT_OUTPUT_INTERVAL);
}
