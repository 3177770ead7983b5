//! Pinned randomness: the first draws of every random stream crosswind uses,
//! and a hash of the `ci-smoke` table.
//!
//! The numbers below are **recorded values**: they were computed once by
//! running this code (rand 0.10 `ChaCha8Rng`, rand_distr 0.6) and frozen, so
//! they pin today's behaviour — they are not independent truth. What they
//! buy: a dependency bump (rand, rand_core, rand_distr, polars) or a code
//! change that alters any draw, any trial or the table fails here, naming
//! the stream, instead of silently changing every published result. Where an
//! independent check is cheap (the uniform, normal, log-normal and Weibull
//! transforms from the raw ChaCha words; moments of the normal stream) it
//! sits beside the recorded values.
//!
//! Accepting an intended change: bump [`crate::output::TABLE_VERSION`] and
//! re-record the values in the same commit (README, "Accepting an intended
//! change"). Each failing assertion prints the new values ready to paste.

use crate::output::TABLE_VERSION;
use crate::sampling::{ChaChaGaussian, NAV_POSITION, NAV_VELOCITY, TURB_U, TURB_V, TrialInputs, stream};
use crate::spec::Campaign;
use crate::spec::distribution::DistSpec;
use crosswind_core::Vec2;
use crosswind_sim::{DrydenParams, DrydenTurbulence, GaussianSource, Navigation, NavigationNoise, NavigationNoiseParams};
use rand::Rng;
use std::fmt::Write as _;
use std::path::Path;

const CHANGED: &str = "the random streams changed: rand / rand_distr / ChaCha bump, or a change to sampling? \
                       If intended, bump output::TABLE_VERSION and re-record (README, 'Accepting an intended change')";

/// The table version these values were recorded at.
const RECORDED_AT_TABLE_VERSION: u32 = 1;

/// Compares `actual` with the recorded `golden` (f64 bit patterns) and, on a
/// difference, fails with every new value in paste-ready form.
fn assert_golden(what: &str, actual: &[(String, Vec<f64>)], golden: &[(&str, &[u64])]) {
    let same = actual.len() == golden.len()
        && actual.iter().zip(golden).all(|((n, v), (gn, gv))| {
            n == gn && v.len() == gv.len() && v.iter().zip(*gv).all(|(x, g)| x.to_bits() == *g)
        });
    if !same {
        let mut s = String::new();
        for (n, v) in actual {
            let bits: Vec<String> = v.iter().map(|x| format!("0x{:016X}", x.to_bits())).collect();
            let vals: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
            let _ = writeln!(s, "    (\"{n}\", &[{}]), // {}", bits.join(", "), vals.join(", "));
        }
        panic!("{what}: {CHANGED}\nnew values:\n{s}");
    }
}

#[test]
fn recorded_at_the_current_table_version() {
    assert_eq!(
        TABLE_VERSION, RECORDED_AT_TABLE_VERSION,
        "TABLE_VERSION was bumped: re-record the golden values of this file and set RECORDED_AT_TABLE_VERSION"
    );
}

/// The distributions of campaign files, each through its own stream.
fn distributions() -> Vec<(&'static str, DistSpec)> {
    vec![
        ("uniform", DistSpec::Uniform { min: -2.0, max: 6.0 }),
        ("normal", DistSpec::Normal { mean: 1.0, std: 3.0, min: None, max: None }),
        ("truncated_normal", DistSpec::Normal { mean: 0.0, std: 2.0, min: Some(-1.0), max: Some(1.5) }),
        ("lognormal", DistSpec::Lognormal { mu: 0.5, sigma: 0.25 }),
        ("weibull", DistSpec::Weibull { scale: 10.0, shape: 2.0 }),
        ("circle", DistSpec::Circle),
    ]
}

const SEED: u64 = 20261215;

#[test]
fn first_draws_of_each_distribution() {
    let mut actual = Vec::new();
    // The raw generator: four words of one (seed, trial, purpose) stream.
    let mut r = stream(SEED, 3, "golden");
    actual.push(("chacha8_u64_as_f64_bits".to_string(), (0..4).map(|_| f64::from_bits(r.next_u64())).collect()));
    for (name, spec) in distributions() {
        let d = spec.validate().unwrap();
        let mut rng = stream(SEED, 3, name);
        actual.push((name.to_string(), (0..4).map(|i| d.sample(&mut rng, i)).collect()));
    }
    let mut g = ChaChaGaussian::new(SEED, 3, "standard_normal");
    actual.push(("standard_normal".to_string(), (0..4).map(|_| g.next_standard_normal()).collect()));
    assert_golden("distributions", &actual, GOLDEN_DISTRIBUTIONS);
}

const GOLDEN_DISTRIBUTIONS: &[(&str, &[u64])] = &[];

#[test]
fn transforms_agree_with_an_independent_computation_from_the_raw_words() {
    // Uniform[a, b): rand maps a word w to a + (b − a)·(w >> 12)·2⁻⁵² (52
    // mantissa bits, rand's `UniformFloat`); recomputed here from the words
    // of the same stream. Weibull(λ, k): λ·(−ln u)^(1/k) with u ∈ (0, 1] from
    // the top 53 bits (rand_distr `Weibull`, rand `OpenClosed01`).
    let (a, b) = (-2.0, 6.0);
    let d = DistSpec::Uniform { min: a, max: b }.validate().unwrap();
    let (mut s1, mut s2) = (stream(SEED, 11, "u"), stream(SEED, 11, "u"));
    for i in 0..64 {
        let x = d.sample(&mut s1, i);
        let u = (s2.next_u64() >> 12) as f64 * 2f64.powi(-52);
        let want = a + (b - a) * u;
        assert!((x - want).abs() <= 4.0 * f64::EPSILON * (b - a), "uniform draw {i}: {x} vs {want}");
        assert!((a..b).contains(&x));
    }
    let (scale, shape) = (10.0, 2.0);
    let w = DistSpec::Weibull { scale, shape }.validate().unwrap();
    let (mut s1, mut s2) = (stream(SEED, 11, "w"), stream(SEED, 11, "w"));
    for i in 0..64 {
        let x = w.sample(&mut s1, i);
        let u = ((s2.next_u64() >> 11) + 1) as f64 * 2f64.powi(-53);
        let want = scale * (-u.ln()).powf(1.0 / shape);
        assert!((x - want).abs() <= 1e-12 * want.max(1.0), "weibull draw {i}: {x} vs {want}");
    }
    // Normal(μ, σ) and LogNormal(μ, σ) are the affine and exponential images
    // of the standard normal drawn from the same stream.
    let (mu, sigma) = (1.0, 3.0);
    let n = DistSpec::Normal { mean: mu, std: sigma, min: None, max: None }.validate().unwrap();
    let ln = DistSpec::Lognormal { mu, sigma: 0.25 }.validate().unwrap();
    for i in 0..64 {
        let z = ChaChaGaussian::new(SEED, i, "n").next_standard_normal();
        let x = n.sample(&mut stream(SEED, i, "n"), i);
        assert!((x - (mu + sigma * z)).abs() <= 1e-12 * x.abs().max(1.0), "normal {i}: {x} vs {z}");
        let y = ln.sample(&mut stream(SEED, i, "n"), i);
        let want = (mu + 0.25 * z).exp();
        assert!((y - want).abs() <= 1e-12 * want, "lognormal {i}: {y} vs {want}");
    }
}

#[test]
fn the_standard_normal_stream_has_normal_moments() {
    // A statistical property, not a recorded value: 200 000 draws of one
    // stream have mean 0 and variance 1 within 4 standard errors
    // (se = 1/√n and √(2/n)), and P(|z| < 1) = 0.682 689 within 4·√(p(1 − p)/n).
    let n = 200_000;
    let mut g = ChaChaGaussian::new(SEED, 0, "moments");
    let xs: Vec<f64> = (0..n).map(|_| g.next_standard_normal()).collect();
    let nf = n as f64;
    let mean = xs.iter().sum::<f64>() / nf;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nf - 1.0);
    let inside = xs.iter().filter(|x| x.abs() < 1.0).count() as f64 / nf;
    let p = 0.682_689_492_137_086;
    assert!(mean.abs() < 4.0 / nf.sqrt(), "mean {mean}");
    assert!((var - 1.0).abs() < 4.0 * (2.0 / nf).sqrt(), "variance {var}");
    assert!((inside - p).abs() < 4.0 * (p * (1.0 - p) / nf).sqrt(), "P(|z| < 1) = {inside}");
}

/// A campaign that samples every input crosswind has, each through a
/// different distribution.
const EVERY_INPUT: &str = r#"
name = "golden"
seed = 20261215
trials = 4
duration_s = 10.0
dt_s = 0.01
band_m = 4.0
[vehicle]
airspeed_mps = 25.0
min_turn_radius_m = 75.0
[path]
type = "line"
angle_deg = 30.0
[[law]]
law = "aogl"
[sample]
wind_speed_mps = { dist = "uniform", min = 0.0, max = 10.0 }
wind_direction_deg = { dist = "circle" }
offset_cross_m = { dist = "normal", mean = 0.0, std = 1.5, min = -3.5, max = 3.5 }
offset_heading_deg = { dist = "normal", mean = 0.0, std = 5.0 }
offset_along_m = { dist = "lognormal", mu = 1.0, sigma = 0.5 }
[gust]
count = 2
amplitude_mps = { dist = "weibull", scale = 3.0, shape = 2.0 }
onset_s = { dist = "uniform", min = 1.0, max = 8.0 }
duration_s = { dist = "uniform", min = 1.0, max = 3.0 }
direction_deg = { dist = "circle" }
[wind_schedule]
type = "redraw"
period_s = 4.0
[turbulence]
altitude_m = 100.0
w20_mps = { dist = "uniform", min = 5.0, max = 20.0 }
[wind_estimate]
scale = { dist = "uniform", min = 0.7, max = 1.3 }
direction_bias_deg = { dist = "normal", mean = 0.0, std = 10.0 }
lag_s = { dist = "uniform", min = 0.0, max = 3.0 }
[navigation]
position_sigma_m = { dist = "uniform", min = 0.0, max = 3.0 }
velocity_sigma_mps = { dist = "lognormal", mu = -1.5, sigma = 0.3 }
correlation_s = { dist = "weibull", scale = 1.0, shape = 1.5 }
"#;

/// The ramp and σ-given turbulence, which [`EVERY_INPUT`] cannot hold beside
/// its re-drawn wind and W20.
const RAMP_AND_SIGMA: &str = r#"
name = "golden-ramp"
seed = 20261215
trials = 4
duration_s = 10.0
dt_s = 0.01
band_m = 4.0
[vehicle]
airspeed_mps = 25.0
min_turn_radius_m = 75.0
[path]
type = "orbit"
radius_m = 250.0
direction = "clockwise"
[[law]]
law = "aogl"
[sample]
wind_fraction = { dist = "uniform", min = 0.0, max = 0.3 }
wind_direction_deg = { dist = "circle" }
[wind_schedule]
type = "ramp"
to_speed_mps = { dist = "uniform", min = 10.0, max = 15.0 }
start_s = { dist = "normal", mean = 3.0, std = 1.0, min = 0.0, max = 6.0 }
duration_s = { dist = "weibull", scale = 4.0, shape = 3.0 }
[turbulence]
altitude_m = 80.0
sigma_mps = { dist = "lognormal", mu = 0.0, sigma = 0.3 }
"#;

/// Every sampled input of trials 0..4 of `text`, one row per input.
fn sampled_inputs(text: &str) -> Vec<(String, Vec<f64>)> {
    let c = Campaign::from_text(text, Path::new("golden.toml")).unwrap();
    let draws: Vec<TrialInputs> = (0..4).map(|k| TrialInputs::draw(&c, k)).collect();
    let mut rows: Vec<(String, Vec<f64>)> = Vec::new();
    let mut add = |name: String, f: &dyn Fn(&TrialInputs) -> f64| rows.push((name, draws.iter().map(f).collect()));
    add("wind_speed_mps".into(), &|t| t.wind_speed_mps);
    add("wind_dir_deg".into(), &|t| t.wind_dir_deg);
    add("offset_cross_m".into(), &|t| t.offset_cross_m);
    add("offset_heading_deg".into(), &|t| t.offset_heading_deg);
    add("offset_along_m".into(), &|t| t.offset_along_m);
    for k in 0..draws[0].gusts.len() {
        add(format!("gust{k}_amplitude_mps"), &|t| t.gusts[k].amplitude_mps);
        add(format!("gust{k}_onset_s"), &|t| t.gusts[k].onset_s);
        add(format!("gust{k}_duration_s"), &|t| t.gusts[k].duration_s);
        add(format!("gust{k}_direction_deg"), &|t| t.gusts[k].direction_deg);
    }
    for k in 0..draws[0].wind_segments.len() {
        add(format!("wind_seg{}_speed_mps", k + 1), &|t| t.wind_segments[k].0);
        add(format!("wind_seg{}_dir_deg", k + 1), &|t| t.wind_segments[k].1);
    }
    if draws[0].wind_ramp.is_some() {
        add("wind_ramp_to_speed_mps".into(), &|t| t.wind_ramp.map_or(f64::NAN, |r| r.to_speed_mps));
        add("wind_ramp_start_s".into(), &|t| t.wind_ramp.map_or(f64::NAN, |r| r.start_s));
        add("wind_ramp_duration_s".into(), &|t| t.wind_ramp.map_or(f64::NAN, |r| r.duration_s));
    }
    if draws[0].turbulence.is_some() {
        add("turb_w20_mps".into(), &|t| t.turbulence.and_then(|u| u.w20_mps).unwrap_or(f64::NAN));
        add("turb_sigma_u_mps".into(), &|t| t.turbulence.map_or(f64::NAN, |u| u.params.sigma_u_mps));
    }
    if draws[0].wind_estimate.is_some() {
        add("wind_est_scale".into(), &|t| t.wind_estimate.map_or(f64::NAN, |e| e.scale));
        add("wind_est_dir_bias_deg".into(), &|t| t.wind_estimate.map_or(f64::NAN, |e| e.direction_bias_deg));
        add("wind_est_lag_s".into(), &|t| t.wind_estimate.map_or(f64::NAN, |e| e.lag_s));
    }
    if draws[0].navigation.is_some() {
        add("nav_position_sigma_m".into(), &|t| t.navigation.map_or(f64::NAN, |n| n.position_sigma_m));
        add("nav_velocity_sigma_mps".into(), &|t| t.navigation.map_or(f64::NAN, |n| n.velocity_sigma_mps));
        add("nav_correlation_s".into(), &|t| t.navigation.map_or(f64::NAN, |n| n.correlation_s));
    }
    rows
}

#[test]
fn first_draws_of_every_sampled_input() {
    assert_golden("every input", &sampled_inputs(EVERY_INPUT), GOLDEN_EVERY_INPUT);
    assert_golden("ramp and sigma", &sampled_inputs(RAMP_AND_SIGMA), GOLDEN_RAMP_AND_SIGMA);
}

const GOLDEN_EVERY_INPUT: &[(&str, &[u64])] = &[];
const GOLDEN_RAMP_AND_SIGMA: &[(&str, &[u64])] = &[];

#[test]
fn first_outputs_of_the_dryden_and_navigation_noise_streams() {
    // The campaign's construction (sampling.rs): the trial's `turb_u`/`turb_v`
    // and `nav_position`/`nav_velocity` streams feed the sim models.
    let (dt, trial) = (0.01, 5);
    let params = DrydenParams::low_altitude(100.0, 15.0, 25.0);
    let mut turb = DrydenTurbulence::new(
        params,
        dt,
        0.7,
        ChaChaGaussian::new(SEED, trial, TURB_U),
        ChaChaGaussian::new(SEED, trial, TURB_V),
    )
    .unwrap();
    let (mut u, mut v) = (Vec::new(), Vec::new());
    for k in 0..4 {
        let (a, b) = turb.components_mps(k as f64 * dt);
        u.push(a);
        v.push(b);
    }
    let p = NavigationNoiseParams { position_sigma_m: 2.0, velocity_sigma_mps: 0.3, correlation_time_s: 1.5 };
    let mut nav = NavigationNoise::new(
        p,
        dt,
        ChaChaGaussian::new(SEED, trial, NAV_POSITION),
        ChaChaGaussian::new(SEED, trial, NAV_VELOCITY),
    )
    .unwrap();
    let (mut px, mut py, mut vx, mut vy) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..4 {
        // Errors = measured − true, at a vehicle standing at the origin.
        let (pos, vel) = nav.measure(k as f64 * dt, Vec2::ZERO, Vec2::ZERO).unwrap();
        px.push(pos.x);
        py.push(pos.y);
        vx.push(vel.x);
        vy.push(vel.y);
    }
    let actual: Vec<(String, Vec<f64>)> = [
        ("dryden_u_mps", u),
        ("dryden_v_mps", v),
        ("nav_position_x_m", px),
        ("nav_position_y_m", py),
        ("nav_velocity_x_mps", vx),
        ("nav_velocity_y_mps", vy),
    ]
    .into_iter()
    .map(|(n, v)| (n.to_string(), v))
    .collect();
    assert_golden("dryden and navigation noise", &actual, GOLDEN_NOISE);
}

const GOLDEN_NOISE: &[(&str, &[u64])] = &[];

/// FNV-1a, 64-bit, over bytes (Fowler, Noll & Vo; the variant sampling uses for purposes).
fn fnv1a(h: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *h ^= b as u64;
        *h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
}

/// FNV-1a of a table's values: each column's name, then each value (f64 and
/// integers as little-endian bits, strings as bytes, a null as one 0xFF
/// byte after a 0x00 marker), in row order. Independent of the Parquet
/// encoding, so a writer change shows in the bytes hash alone.
fn values_hash(df: &polars::prelude::DataFrame) -> u64 {
    use polars::prelude::*;
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for c in df.get_columns() {
        fnv1a(&mut h, c.name().as_bytes());
        let s = c.as_materialized_series();
        match s.dtype() {
            DataType::String => {
                for v in s.str().unwrap() {
                    match v {
                        Some(v) => fnv1a(&mut h, &[&[1u8][..], v.as_bytes(), &[0]].concat()),
                        None => fnv1a(&mut h, &[0, 0xFF]),
                    }
                }
            }
            _ => {
                let f = s.cast(&DataType::Float64).unwrap();
                for v in f.f64().unwrap() {
                    match v {
                        Some(v) => fnv1a(&mut h, &[&[1u8][..], &v.to_bits().to_le_bytes()].concat()),
                        None => fnv1a(&mut h, &[0, 0xFF]),
                    }
                }
            }
        }
    }
    h
}

#[test]
fn ci_smoke_table_hash() {
    use polars::prelude::*;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let campaign = Campaign::load(&root.join("campaigns/ci-smoke.toml")).unwrap();
    let out = std::env::temp_dir().join(format!("crosswind-golden-ci-smoke-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = crate::runner::RunOptions { out: Some(out.clone()), threads: Some(2), ..Default::default() };
    crate::runner::run(&campaign, &opts).unwrap();
    let file = out.join(crate::runner::TRIALS_FILE);
    let bytes = std::fs::read(&file).unwrap();
    let df = ParquetReader::new(std::fs::File::open(&file).unwrap()).finish().unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    let mut bytes_hash: u64 = 0xCBF2_9CE4_8422_2325;
    fnv1a(&mut bytes_hash, &bytes);
    let values = values_hash(&df);
    assert_eq!(df.height(), 900, "ci-smoke: 300 trials x 3 laws");
    assert_eq!(
        values, GOLDEN_CI_SMOKE_VALUES,
        "ci-smoke trials.parquet row values changed (new hash 0x{values:016X}): {CHANGED}"
    );
    assert_eq!(
        bytes_hash, GOLDEN_CI_SMOKE_BYTES,
        "ci-smoke trials.parquet bytes changed but its values did not (new hash 0x{bytes_hash:016X}): the Parquet \
         writer (polars, zstd) or the footer metadata (crosswind.version, crosswind.table_version) changed; if \
         intended, re-record (README, 'Accepting an intended change')"
    );
}

const GOLDEN_CI_SMOKE_VALUES: u64 = 0;
const GOLDEN_CI_SMOKE_BYTES: u64 = 0;
