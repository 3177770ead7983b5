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
use crosswind_sim::{
    DrydenParams, DrydenTurbulence, GaussianSource, Navigation, NavigationNoise, NavigationNoiseParams,
};
use rand::Rng;
use std::fmt::Write as _;
use std::path::Path;

const CHANGED: &str = "the random streams changed: rand / rand_distr / ChaCha bump, or a change to sampling? \
                       If intended, bump output::TABLE_VERSION and re-record (README, 'Accepting an intended change')";

/// The table version these values were recorded at.
const RECORDED_AT_TABLE_VERSION: u32 = 4;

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

#[rustfmt::skip]
const GOLDEN_DISTRIBUTIONS: &[(&str, &[u64])] = &[
    ("chacha8_u64_as_f64_bits", &[0x0DD3DF40476F8222, 0xC5951701AC733030, 0x12C4F9C513D30BBF, 0xDD88B411D3AE413D]), // 4.656576081049027e-242, -1.6317496009015083e27, 2.971042455139473e-218, -3.7655172765793576e142
    ("uniform", &[0x3FF06911AB59E790, 0xBFF5DF4C52B0E748, 0xBFE4C00F68BE9EB0, 0xBFE7E20164870B20]), // 1.0256516164213032e0, -1.3670161466711352e0, -6.484448476594107e-1, -7.463385547092436e-1
    ("normal", &[0x4018C1F4C5075369, 0x40003DAA9C51FB37, 0xC0098A42F5F083EC, 0xC0107CFC9E5A5C12]), // 6.189410284587987e0, 2.0301105701941213e0, -3.192510529901929e0, -4.12205741335403e0
    ("truncated_normal", &[0xBFE3723BE145FC8C, 0x3FD737A18DFDD47B, 0x3F91D26208E1D12B, 0x3FE027424030D7CA]), // -6.076945686217115e-1, 3.6277045122489654e-1, 1.740410975658439e-2, 5.0479233300461e-1
    ("lognormal", &[0x3FF519E76F208428, 0x400240EDA395BB62, 0x4000D5E0CAB94025, 0x4000C42BAB1F61F0]), // 1.3188242283724865e0, 2.2817032604283876e0, 2.1044326627525316e0, 2.095786415953846e0
    ("weibull", &[0x401859944F0D1A9D, 0x400876DC276F1098, 0x40234944F782627C, 0x401CA067B532ACED]), // 6.087479815649798e0, 3.0580370980042737e0, 9.643104300180532e0, 7.156645613878237e0
    ("circle", &[0x404E7A8A6F76C81D, 0x40717A013C4CDCCB, 0x4075860E2A09852B, 0x4057624262ADF50A]), // 6.0957349713324426e1, 2.79625301647419e2, 3.4437845805853675e2, 9.35353018473435e1
    ("standard_normal", &[0xBFFDDB2DD2DC7DF0, 0xBFD35E7A7B9DAE45, 0xBFE15947F5519B7D, 0x400471168601E5A1]), // -1.866010497738781e0, -3.0264150688046626e-1, -5.421485701925658e-1, 2.5552187413529315e0
];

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
    add("wind_speed_mps".into(), &|t: &TrialInputs| t.wind_speed_mps);
    add("wind_dir_deg".into(), &|t: &TrialInputs| t.wind_dir_deg);
    add("offset_cross_m".into(), &|t: &TrialInputs| t.offset_cross_m);
    add("offset_heading_deg".into(), &|t: &TrialInputs| t.offset_heading_deg);
    add("offset_along_m".into(), &|t: &TrialInputs| t.offset_along_m);
    for k in 0..draws[0].gusts.len() {
        add(format!("gust{k}_amplitude_mps"), &|t: &TrialInputs| t.gusts[k].amplitude_mps);
        add(format!("gust{k}_onset_s"), &|t: &TrialInputs| t.gusts[k].onset_s);
        add(format!("gust{k}_duration_s"), &|t: &TrialInputs| t.gusts[k].duration_s);
        add(format!("gust{k}_direction_deg"), &|t: &TrialInputs| t.gusts[k].direction_deg);
    }
    for k in 0..draws[0].wind_segments.len() {
        add(format!("wind_seg{}_speed_mps", k + 1), &|t: &TrialInputs| t.wind_segments[k].0);
        add(format!("wind_seg{}_dir_deg", k + 1), &|t: &TrialInputs| t.wind_segments[k].1);
    }
    if draws[0].wind_ramp.is_some() {
        add("wind_ramp_to_speed_mps".into(), &|t: &TrialInputs| t.wind_ramp.map_or(f64::NAN, |r| r.to_speed_mps));
        add("wind_ramp_start_s".into(), &|t: &TrialInputs| t.wind_ramp.map_or(f64::NAN, |r| r.start_s));
        add("wind_ramp_duration_s".into(), &|t: &TrialInputs| t.wind_ramp.map_or(f64::NAN, |r| r.duration_s));
    }
    if draws[0].turbulence.is_some() {
        add("turb_w20_mps".into(), &|t: &TrialInputs| t.turbulence.and_then(|u| u.w20_mps).unwrap_or(f64::NAN));
        add("turb_sigma_u_mps".into(), &|t: &TrialInputs| t.turbulence.map_or(f64::NAN, |u| u.params.sigma_u_mps));
    }
    if draws[0].wind_estimate.is_some() {
        add("wind_est_scale".into(), &|t: &TrialInputs| t.wind_estimate.map_or(f64::NAN, |e| e.scale));
        add("wind_est_dir_bias_deg".into(), &|t: &TrialInputs| {
            t.wind_estimate.map_or(f64::NAN, |e| e.direction_bias_deg)
        });
        add("wind_est_lag_s".into(), &|t: &TrialInputs| t.wind_estimate.map_or(f64::NAN, |e| e.lag_s));
    }
    if draws[0].navigation.is_some() {
        add("nav_position_sigma_m".into(), &|t: &TrialInputs| t.navigation.map_or(f64::NAN, |n| n.position_sigma_m));
        add("nav_velocity_sigma_mps".into(), &|t: &TrialInputs| {
            t.navigation.map_or(f64::NAN, |n| n.velocity_sigma_mps)
        });
        add("nav_correlation_s".into(), &|t: &TrialInputs| t.navigation.map_or(f64::NAN, |n| n.correlation_s));
    }
    rows
}

#[test]
fn first_draws_of_every_sampled_input() {
    assert_golden("every input", &sampled_inputs(EVERY_INPUT), GOLDEN_EVERY_INPUT);
}

#[test]
fn first_draws_of_the_ramp_and_sigma_inputs() {
    assert_golden("ramp and sigma", &sampled_inputs(RAMP_AND_SIGMA), GOLDEN_RAMP_AND_SIGMA);
}

#[rustfmt::skip]
const GOLDEN_EVERY_INPUT: &[(&str, &[u64])] = &[
    ("wind_speed_mps", &[0x40147A810015358E, 0x4020487C84B873D9, 0x3FE8C013B87206EC, 0x3FFD61AC25074428]), // 5.119632722181803e0, 8.14157500030153e0, 7.734469034623692e-1, 1.8363458105489006e0
    ("wind_dir_deg", &[0x4048CEF32B646D8C, 0x406E83E14DFD8D6C, 0x404053DDE3D8C29E, 0x4063A0AD1B01F0AB]), // 4.961679594424922e1, 2.4412125300905188e2, 3.26552090462112e1, 1.570211310422795e2
    ("offset_cross_m", &[0xBFFBC2BA68B45D86, 0x3FF771571B2CAD18, 0xBFFA6EAE1A451D3C, 0x3FF824B02ED72FF8]), // -1.7350410547277035e0, 1.465170961523489e0, -1.6520215059443464e0, 1.5089570836744297e0
    ("offset_heading_deg", &[0x402065B71317DDBD, 0x4029A7FD4C5B35E1, 0x400CAEBF91E0B4DF, 0xBFBE738E50A63BEA]), // 8.198662373221731e0, 1.2828104387411203e1, 3.5853263279628744e0, -1.1895074337938608e-1
    ("offset_along_m", &[0x401D387643240CFF, 0x400FDB8ECDA34853, 0x4020BABB3B260FA1, 0x4008788C42B51757]), // 7.3051386347535745e0, 3.9822059693770284e0, 8.364709709545254e0, 3.05886127581736e0
    ("gust0_amplitude_mps", &[0x3FF9BA4C4D43C673, 0x40168EDAEA63240D, 0x40067B03A45ECEAA, 0x400A17A0546A02CA]), // 1.6079829233316587e0, 5.639506971646381e0, 2.8100655404503714e0, 3.2615362734653432e0
    ("gust0_onset_s", &[0x400C62A6C509584F, 0x4005DC442586FA38, 0x4011829898B024C4, 0x401B2534AC323270]), // 3.5481696504093985e0, 2.732551854306873e0, 4.377535234213784e0, 6.786333742679389e0
    ("gust0_duration_s", &[0x40020311C95057B5, 0x3FF06DE57FAE84AA, 0x400137865633A180, 0x4001A2B91708609A]), // 2.2514987685817354e0, 1.0268301951948993e0, 2.152111695719384e0, 2.204454593604237e0
    ("gust0_direction_deg", &[0x404A4EF4EBE244F4, 0x406CA8A9196E7196, 0x4065A89DD16DE8D2, 0x4032DD86F133F071]), // 5.261684940861042e1, 2.2927064200945887e2, 1.7326926490275088e2, 1.886534030454681e1
    ("gust1_amplitude_mps", &[0x400EAE5987812BAB, 0x40015BD163029A4D, 0x3FE8FA00C939E2D6, 0x4009401F74F9096D]), // 3.8351317011160595e0, 2.1698329672974865e0, 7.805179529378516e-1, 3.156309999322892e0
    ("gust1_onset_s", &[0x401051ED758E4655, 0x401B44396016A5F4, 0x4017DD6BD546CD34, 0x401B21B89945BC3E]), // 4.080007397469292e0, 6.816625119573917e0, 5.96623166317595e0, 6.782930750733668e0
    ("gust1_duration_s", &[0x4003512E28371A5F, 0x3FF5DB9397112B18, 0x4003B9DB88B181EB, 0x3FF64B3622A68226]), // 2.414638818914042e0, 1.366107549768179e0, 2.465750759045695e0, 1.393362174370972e0
    ("gust1_direction_deg", &[0x406EA1CD8BEC504F, 0x40750CD12A274E79, 0x4000CB0CE7AA488A, 0x4070B738A42695B5]), // 2.4505634113459607e2, 3.3680106559137454e2, 2.0991457079736096e0, 2.6745132842132745e2
    ("wind_seg1_speed_mps", &[0x400874D7EAC43B1F, 0x40237018CA77AA5E, 0x3FD5A27BBDBA8538, 0x401C83F27FC0C4C2]), // 3.0570524541029864e0, 9.71893913946877e0, 3.380421974962533e-1, 7.128854747906361e0
    ("wind_seg1_dir_deg", &[0x4074A515D4E57E28, 0x4071E6F3CC96F400, 0x406A9FA87EF5DB63, 0x4072695FC0A2729A]), // 3.3031782998700737e2, 2.8643452128377976e2, 2.1298931835192624e2, 2.9458587707000845e2
    ("wind_seg2_speed_mps", &[0x4009677630B0F21C, 0x4014B7DC72327F97, 0x401929D20C33A907, 0x40103C4A8DAE8AA2]), // 3.1755183986663393e0, 5.179551872570207e0, 6.290840330746739e0, 4.058878148821039e0
    ("wind_seg2_dir_deg", &[0x4003534093157ADD, 0x406492AB698C8B87, 0x407179199A5CCED8, 0x4037434810BCBF9B]), // 2.415650509922996e0, 1.6458342435312463e2, 2.795687507272064e2, 2.326281838043324e1
    ("turb_w20_mps", &[0x401BFA13B035ADE6, 0x402C577236A546B4, 0x4023D4D96546B314, 0x401737876D3A1150]), // 6.994215729976963e0, 1.4170793254542652e1, 9.91572109687835e0, 5.80422754923741e0
    ("turb_sigma_u_mps", &[0x3FEEE2CD49407768, 0x3FFF49E13C96CB57, 0x3FF5E4BFA7CC14F1, 0x3FE9A18C1C81BE72]), // 9.651857786845826e-1, 1.9555370680579551e0, 1.3683468393876945e0, 8.009701306127239e-1
    ("wind_est_scale", &[0x3FE86A5BB250D3DC, 0x3FF4AF02414DDAC9, 0x3FF47C12BFBB7A99, 0x3FF11FD7A1494ACD]), // 7.629831774453311e-1, 1.2927267600004362e0, 1.2802913178963193e0, 1.0702740001913071e0
    ("wind_est_dir_bias_deg", &[0xC035CF91444321F0, 0xC011D191E2208169, 0xBFEFAA7C27C2DD26, 0xC02809FBAEB1EE44]), // -2.1810810343160426e1, -4.454658063158015e0, -9.895611549935992e-1, -1.2019498309345302e1
    ("wind_est_lag_s", &[0x4004ACD6F3E0A887, 0x3FFEE79CB9601C27, 0x3FF2EB9CDCE07580, 0x3FEBE4D2CBCE8F3C]), // 2.5843943646369243e0, 1.9315459481456487e0, 1.1825226428985331e0, 8.716825466731062e-1
    ("nav_position_sigma_m", &[0x3FDE814C5B4E469C, 0x3FF29F3230BD1F03, 0x40029AAAEC0127E0, 0x3FEAA42EBF3340D0]), // 4.766417400033818e-1, 1.1638662246568294e0, 2.325521320138236e0, 8.325418218974168e-1
    ("nav_velocity_sigma_mps", &[0x3FCCDCBDF5A61037, 0x3FD268BE77A40D3B, 0x3FC481451C4AE07C, 0x3FD342A2BE629A7D]), // 2.2548651213230794e-1, 2.876430672042322e-1, 1.6019500619382032e-1, 3.0094212143232096e-1
    ("nav_correlation_s", &[0x3FD490E31DC6191B, 0x3FE35DC651532A36, 0x3FDD51DDEB346AD3, 0x3FF610988F2BFF4F]), // 3.213432112464873e-1, 6.051971042991855e-1, 4.5812175721372944e-1, 1.3790517418528514e0
];
#[rustfmt::skip]
const GOLDEN_RAMP_AND_SIGMA: &[(&str, &[u64])] = &[
    ("wind_speed_mps", &[0x400EB7C1801FD056, 0x40186CBAC714ADC5, 0x3FE2900ECA558531, 0x3FF609411BC5731E]), // 3.839724541636353e0, 6.106181250226148e0, 5.800851775967769e-1, 1.3772593579116754e0
    ("wind_dir_deg", &[0x4048CEF32B646D8C, 0x406E83E14DFD8D6C, 0x404053DDE3D8C29E, 0x4063A0AD1B01F0AB]), // 4.961679594424922e1, 2.4412125300905188e2, 3.26552090462112e1, 1.570211310422795e2
    ("offset_cross_m", &[0x0000000000000000, 0x0000000000000000, 0x0000000000000000, 0x0000000000000000]), // 0e0, 0e0, 0e0, 0e0
    ("offset_heading_deg", &[0x0000000000000000, 0x0000000000000000, 0x0000000000000000, 0x0000000000000000]), // 0e0, 0e0, 0e0, 0e0
    ("offset_along_m", &[0x0000000000000000, 0x0000000000000000, 0x0000000000000000, 0x0000000000000000]), // 0e0, 0e0, 0e0, 0e0
    ("wind_ramp_to_speed_mps", &[0x40241C0DB2347183, 0x402AE07D0F45C0B9, 0x402D2092E1FA2386, 0x40297A2201F61DF4]), // 1.0054791993047507e1, 1.343845412947154e1, 1.4563620626244084e1, 1.2738540707868175e1
    ("wind_ramp_start_s", &[0x4012D136737ED799, 0x3FFFAD59EC6ED40E, 0x4003EED1691624AA, 0x4002790ED4F58D8A]), // 4.7043092771690675e0, 1.9798220859204352e0, 2.491610356319673e0, 2.3091103208004755e0
    ("wind_ramp_duration_s", &[0x400CD23CFA2721DE, 0x401B0EDD28A772D3, 0x400EA8F6A736B3A9, 0x40101EC7DDBD928D]), // 3.6026553672020176e0, 6.764515528888938e0, 3.8325017036026634e0, 4.030059303947053e0
    ("turb_w20_mps", &[0x7FF8000000000000, 0x7FF8000000000000, 0x7FF8000000000000, 0x7FF8000000000000]), // NaN, NaN, NaN, NaN
    ("turb_sigma_u_mps", &[0x3FF539F51F454798, 0x3FF57BE6B174CA4F, 0x3FE37BB5F7C02AE1, 0x4002AE4095328C1A]), // 1.3266497823246706e0, 1.3427493030436783e0, 6.088514174346892e-1, 2.335084119420128e0
];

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

#[rustfmt::skip]
const GOLDEN_NOISE: &[(&str, &[u64])] = &[
    ("dryden_u_mps", &[0xBFE6766F5CE70C47, 0xBFE69A8504B64C9E, 0xBFE154F2937F7FE0, 0xBFE1AF9740A456F3]), // -7.019573988440094e-1, -7.063622562440235e-1, -5.416195755788031e-1, -5.526844275034065e-1
    ("dryden_v_mps", &[0xBFF00C946F9DF26E, 0xBFE9ADC567699D96, 0xBFEBF7006B1A1927, 0xBFE9FA641738AA34]), // -1.0030712471044825e0, -8.024622936035708e-1, -8.739015666804207e-1, -8.118153050939498e-1
    ("nav_position_x_m", &[0xBFB82C1657CC51F5, 0xBFD69B60D23105E8, 0xBFF0ABE85E65DCFE, 0xBFF24D0324D0AFB5]), // -9.442271846302915e-2, -3.532335331584293e-1, -1.0419696509759997e0, -1.1438018262951861e0
    ("nav_position_y_m", &[0x400B4E0A0A7D60AD, 0x4008CA49946A4610, 0x40091F45685B59C3, 0x400A9CF5587F98C7]), // 3.4131050891411037e0, 3.098773154729095e0, 3.1402691033246994e0, 3.326639834779687e0
    ("nav_velocity_x_mps", &[0xBFC374A1FF2A8B27, 0xBFBDE77D16080EE1, 0xBFB1144A84F1DFD7, 0xBFB06420718249C3]), // -1.5199685057913223e-1, -1.168134859836374e-1, -6.67158674785918e-2, -6.402781268324191e-2
    ("nav_velocity_y_mps", &[0xBFDD5DE7864185BA, 0xBFDE14A20546614A, 0xBFDBC015F05466C5, 0xBFDA8DA0F1F6D4F7]), // -4.5885646925861645e-1, -4.700093318474684e-1, -4.335989806146297e-1, -4.1489432935061593e-1
];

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
    for c in df.columns() {
        fnv1a(&mut h, c.name().as_bytes());
        let s = c.as_materialized_series();
        match s.dtype() {
            DataType::String => {
                for v in s.str().unwrap().iter() {
                    match v {
                        Some(v) => fnv1a(&mut h, &[&[1u8][..], v.as_bytes(), &[0]].concat()),
                        None => fnv1a(&mut h, &[0, 0xFF]),
                    }
                }
            }
            _ => {
                let f = s.cast(&DataType::Float64).unwrap();
                for v in f.f64().unwrap().iter() {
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
    let file = out.join(crate::result_dir::TRIALS_FILE);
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

const GOLDEN_CI_SMOKE_VALUES: u64 = 0xD839_72E3_32CC_1E54;
const GOLDEN_CI_SMOKE_BYTES: u64 = 0x5471_B221_3060_45BB;
