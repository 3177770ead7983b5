//! Accuracy of `crosswind_core::vmath` against the `libm` crate, pinned at
//! the measured maxima (a change that loses accuracy fails here), the
//! special values bit for bit, and the lanes equal to the scalar to the bit.
//!
//! Each sweep covers every binade of the function's domain (subnormals to
//! the overflow or fast-path limit and a binade beyond), 256 evenly spaced
//! plus 256 random bit patterns per binade and sign, and 200 000 uniform
//! draws over the range the step loop uses. `cargo run --release -p
//! crosswind-core --example vmath_accuracy` runs the same with 64× more.

mod vmath_support;

use crosswind_core::vmath;
use vmath_support::{edge_cases, inputs, max_error, pairs, ulp_distance};

const PER_BINADE: u64 = 256;
const RANDOM: usize = 200_000;

/// Asserts the maximum error over the sweep and the exact special values.
fn check(name: &str, max_abs: f64, pinned_ulp: u64, f: fn(f64) -> f64, reference: fn(f64) -> f64, exact: &[f64]) {
    let xs = inputs(max_abs, PER_BINADE, RANDOM, 17);
    let (worst, at) = max_error(&xs, f, reference);
    assert!(
        worst <= pinned_ulp,
        "{name}: {worst} ulp at x = {at:e} ({:e}), pinned {pinned_ulp}",
        f64::from_bits(at.to_bits())
    );
    let (edge, at) = max_error(&edge_cases(), f, reference);
    assert!(edge <= pinned_ulp, "{name}: {edge} ulp at the edge case x = {at:e}");
    for &x in exact {
        let (got, want) = (f(x), reference(x));
        assert!(
            ulp_distance(got, want) == 0 && got.to_bits() == want.to_bits() || got.is_nan() && want.is_nan(),
            "{name}({x:e}) = {got:e}, libm {want:e}"
        );
    }
    eprintln!("{name}: max {worst} ulp over {} inputs", xs.len());
}

/// Values whose result every careful libm gets exactly (zeros, infinities,
/// NaN, subnormals).
const SPECIAL: [f64; 7] = [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 5e-324, -2.2250738585072014e-308];

#[test]
fn sin_within_pinned_ulp() {
    check("sin", 2_097_152.0, 1, vmath::sin, libm::sin, &SPECIAL);
}

#[test]
fn sin_bounded_is_sin_up_to_the_fast_limit() {
    for x in inputs(vmath::TRIG_FAST_LIMIT, 16, 10_000, 5).into_iter().chain(edge_cases()) {
        if x.abs() <= vmath::TRIG_FAST_LIMIT || x.is_nan() {
            let (got, want) = (vmath::sin_bounded(x), vmath::sin(x));
            assert!(got.to_bits() == want.to_bits() || got.is_nan() && want.is_nan(), "{x:e}: {got:e} vs {want:e}");
        }
    }
    for x in [vmath::TRIG_FAST_LIMIT, -vmath::TRIG_FAST_LIMIT, std::f64::consts::FRAC_PI_2, -0.0, 0.0] {
        assert_eq!(vmath::sin_bounded(x).to_bits(), vmath::sin(x).to_bits(), "{x:e}");
    }
}

#[test]
fn cos_within_pinned_ulp() {
    check("cos", 2_097_152.0, 1, vmath::cos, libm::cos, &SPECIAL);
}

#[test]
fn sin_cos_is_sin_and_cos() {
    for x in inputs(2_097_152.0, 16, 10_000, 3).into_iter().chain(edge_cases()) {
        let (s, c) = vmath::sin_cos(x);
        assert!(s.to_bits() == vmath::sin(x).to_bits() || s.is_nan() && x.is_nan() || x.is_infinite(), "{x}");
        assert!(c.to_bits() == vmath::cos(x).to_bits() || c.is_nan() && vmath::cos(x).is_nan(), "{x}");
    }
}

#[test]
fn sin_cos_bounded_is_sin_cos_up_to_the_fast_limit() {
    let limit = vmath::TRIG_FAST_LIMIT;
    let xs = inputs(limit, 16, 10_000, 5).into_iter().chain(edge_cases()).chain([
        limit,
        -limit,
        f64::from_bits(limit.to_bits() - 1),
        std::f64::consts::FRAC_PI_2,
        f64::NAN,
    ]);
    let mut checked = 0;
    for x in xs.filter(|x| x.abs() <= limit || x.is_nan()) {
        let (a, b) = (vmath::sin_cos_bounded(x), vmath::sin_cos(x));
        let same = |p: f64, q: f64| p.to_bits() == q.to_bits() || p.is_nan() && q.is_nan();
        assert!(same(a.0, b.0) && same(a.1, b.1), "x = {x:e}: {a:?} vs {b:?}");
        checked += 1;
    }
    assert!(checked > 10_000, "{checked}");
}

#[test]
fn tan_within_pinned_ulp() {
    check("tan", 2_097_152.0, 2, vmath::tan, libm::tan, &SPECIAL);
}

#[test]
fn exp_within_pinned_ulp() {
    check(
        "exp",
        2048.0,
        1,
        vmath::exp,
        libm::exp,
        &[0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 710.0, -746.0],
    );
}

#[test]
fn exp_m1_within_pinned_ulp() {
    check(
        "exp_m1",
        2048.0,
        1,
        vmath::exp_m1,
        libm::expm1,
        &[0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 5e-324, -5e-324, 710.0, -50.0],
    );
}

#[test]
fn atan_within_pinned_ulp() {
    check("atan", f64::MAX, 1, vmath::atan, libm::atan, &SPECIAL);
}

#[test]
fn asin_within_pinned_ulp() {
    check("asin", 2.0, 1, vmath::asin, libm::asin, &[0.0, -0.0, 1.0, -1.0, 1.5, f64::NAN, f64::INFINITY, 5e-324]);
}

#[test]
fn acos_within_pinned_ulp() {
    check("acos", 2.0, 1, vmath::acos, libm::acos, &[1.0, -1.0, 1.5, -1.5, f64::NAN, f64::INFINITY]);
}

#[test]
fn atan2_within_pinned_ulp() {
    let ps = pairs(4, RANDOM, 29);
    let (worst, at) = ps.iter().fold((0, (0.0, 0.0)), |(w, at), &(y, x)| {
        let e = ulp_distance(vmath::atan2(y, x), libm::atan2(y, x));
        if e > w { (e, (y, x)) } else { (w, at) }
    });
    assert!(worst <= 1, "atan2: {worst} ulp at (y, x) = {at:?}");
    // zeros, infinities and NaN: exactly libm's (C99 Annex F) values
    let specials = [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1.0, -1.0];
    for y in specials {
        for x in specials {
            let (got, want) = (vmath::atan2(y, x), libm::atan2(y, x));
            assert!(
                got.to_bits() == want.to_bits() || got.is_nan() && want.is_nan(),
                "atan2({y}, {x}) = {got}, libm {want}"
            );
        }
    }
    eprintln!("atan2: max {worst} ulp over {} pairs", ps.len());
}

#[test]
fn hypot_within_pinned_ulp() {
    let ps = pairs(4, RANDOM, 31);
    let (worst, at) = ps.iter().fold((0, (0.0, 0.0)), |(w, at), &(y, x)| {
        let e = ulp_distance(vmath::hypot(x, y), libm::hypot(x, y));
        if e > w { (e, (x, y)) } else { (w, at) }
    });
    assert!(worst <= 1, "hypot: {worst} ulp at (x, y) = {at:?}");
    // infinities win over NaN (C99 Annex F), zeros and subnormals exactly
    let specials = [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 5e-324, -1.0, f64::MAX];
    for y in specials {
        for x in specials {
            let (got, want) = (vmath::hypot(x, y), libm::hypot(x, y));
            assert!(
                got.to_bits() == want.to_bits() || got.is_nan() && want.is_nan(),
                "hypot({x}, {y}) = {got}, libm {want}"
            );
        }
    }
    assert_eq!(vmath::hypot(3e300, 4e300), 5e300);
    assert_eq!(vmath::hypot(3e-320, 4e-320), 5e-320);
    eprintln!("hypot: max {worst} ulp over {} pairs", ps.len());
}

/// Every lane of a group gives the scalar's bits, whatever its neighbours
/// hold (huge arguments in other lanes included).
#[test]
fn lanes_equal_the_scalar_to_the_bit() {
    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || a.is_nan() && b.is_nan()
    }
    fn group<const W: usize>(xs: &[f64]) {
        for chunk in xs.chunks_exact(W) {
            let x: [f64; W] = chunk.try_into().unwrap();
            let y: [f64; W] = std::array::from_fn(|i| x[(i + 1) % W] * 0.5);
            let (s, c) = vmath::sin_cos_lanes(x);
            type Case<const W: usize> = ([f64; W], fn(f64) -> f64);
            let cases: [Case<W>; 9] = [
                (vmath::sin_lanes(x), vmath::sin),
                (vmath::cos_lanes(x), vmath::cos),
                (s, vmath::sin),
                (c, vmath::cos),
                (vmath::tan_lanes(x), vmath::tan),
                (vmath::exp_lanes(x), vmath::exp),
                (vmath::exp_m1_lanes(x), vmath::exp_m1),
                (vmath::atan_lanes(x), vmath::atan),
                (vmath::asin_lanes(x), vmath::asin),
            ];
            for (lanes, scalar) in cases {
                for i in 0..W {
                    assert!(same(lanes[i], scalar(x[i])), "lane {i} of {W} at {}", x[i]);
                }
            }
            let (ac, a2, h) = (vmath::acos_lanes(x), vmath::atan2_lanes(y, x), vmath::hypot_lanes(x, y));
            for i in 0..W {
                assert!(same(ac[i], vmath::acos(x[i])) && same(a2[i], vmath::atan2(y[i], x[i])), "{}", x[i]);
                assert!(same(h[i], vmath::hypot(x[i], y[i])), "{}", x[i]);
            }
        }
    }
    let mut xs = inputs(4.0, 8, 4000, 5);
    xs.extend(edge_cases());
    xs.extend([3e6, -1e20, 1e300, f64::INFINITY]);
    let mut rng = vmath_support::SplitMix(11);
    for i in (0..xs.len()).rev() {
        xs.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    group::<1>(&xs);
    group::<4>(&xs);
    group::<8>(&xs);
}

/// The harness's ulp count is exact where it is known (so a pinned maximum
/// means what it says).
#[test]
fn ulp_distance_counts_representable_values() {
    let one_up = f64::from_bits(1.0f64.to_bits() + 1);
    assert_eq!(ulp_distance(one_up, 1.0), 1);
    assert_eq!(ulp_distance(1.0, f64::from_bits(1.0f64.to_bits() - 3)), 3);
    assert_eq!(ulp_distance(0.0, -0.0), 1);
    assert_eq!(ulp_distance(5e-324, -5e-324), 3);
    assert_eq!(ulp_distance(f64::NAN, f64::NAN), 0);
    assert_eq!(ulp_distance(f64::NAN, 1.0), u64::MAX);
    assert_eq!(ulp_distance(f64::MAX, f64::INFINITY), 1);
    // a function one ulp above libm everywhere is measured as 1
    let xs = inputs(4.0, 16, 100, 1);
    let (worst, _) = max_error(&xs, |x| f64::from_bits(libm::sin(x).to_bits() + 1), libm::sin);
    assert_eq!(worst, 1);
}

/// The same lane code compiled for AVX2 and AVX-512 (as a runtime-dispatched
/// lane group would be) gives the baseline build's bits: no FMA
/// contraction, every operation correctly rounded. Runs where the CPU has
/// the features (the project's machines have both); elsewhere it checks the
/// baseline against itself.
#[cfg(target_arch = "x86_64")]
#[test]
fn target_features_do_not_change_the_bits() {
    type Kernel = fn([f64; 8]) -> [f64; 8];
    const KERNELS: [(&str, Kernel); 11] = [
        ("sin", vmath::sin_lanes::<8>),
        ("cos", vmath::cos_lanes::<8>),
        ("sin_cos", |x| vmath::sin_cos_lanes(x).0),
        ("tan", vmath::tan_lanes::<8>),
        ("exp", vmath::exp_lanes::<8>),
        ("exp_m1", vmath::exp_m1_lanes::<8>),
        ("atan", vmath::atan_lanes::<8>),
        ("asin", vmath::asin_lanes::<8>),
        ("acos", vmath::acos_lanes::<8>),
        ("atan2", |x| vmath::atan2_lanes(x, std::array::from_fn(|i| 0.75 - x[i]))),
        ("hypot", |x| vmath::hypot_lanes(x, std::array::from_fn(|i| 0.75 - x[i]))),
    ];
    #[target_feature(enable = "avx2")]
    fn avx2(k: usize, x: [f64; 8]) -> [f64; 8] {
        // the match inlines each kernel into this function's features
        match k {
            0 => vmath::sin_lanes(x),
            1 => vmath::cos_lanes(x),
            2 => vmath::sin_cos_lanes(x).0,
            3 => vmath::tan_lanes(x),
            4 => vmath::exp_lanes(x),
            5 => vmath::exp_m1_lanes(x),
            6 => vmath::atan_lanes(x),
            7 => vmath::asin_lanes(x),
            8 => vmath::acos_lanes(x),
            9 => vmath::atan2_lanes(x, std::array::from_fn(|i| 0.75 - x[i])),
            _ => vmath::hypot_lanes(x, std::array::from_fn(|i| 0.75 - x[i])),
        }
    }
    #[target_feature(enable = "avx512f")]
    fn avx512(k: usize, x: [f64; 8]) -> [f64; 8] {
        match k {
            0 => vmath::sin_lanes(x),
            1 => vmath::cos_lanes(x),
            2 => vmath::sin_cos_lanes(x).0,
            3 => vmath::tan_lanes(x),
            4 => vmath::exp_lanes(x),
            5 => vmath::exp_m1_lanes(x),
            6 => vmath::atan_lanes(x),
            7 => vmath::asin_lanes(x),
            8 => vmath::acos_lanes(x),
            9 => vmath::atan2_lanes(x, std::array::from_fn(|i| 0.75 - x[i])),
            _ => vmath::hypot_lanes(x, std::array::from_fn(|i| 0.75 - x[i])),
        }
    }
    let has_avx2 = std::arch::is_x86_feature_detected!("avx2");
    let has_avx512 = std::arch::is_x86_feature_detected!("avx512f");
    let mut xs = inputs(2048.0, 32, 50_000, 23);
    xs.extend(edge_cases());
    let bits = |v: [f64; 8]| v.map(|x| if x.is_nan() { u64::MAX } else { x.to_bits() });
    for (k, (name, kernel)) in KERNELS.iter().enumerate() {
        for chunk in xs.chunks_exact(8) {
            let x: [f64; 8] = chunk.try_into().unwrap();
            let base = bits(kernel(x));
            if has_avx2 {
                // SAFETY: the CPU has AVX2 (detected above).
                assert_eq!(bits(unsafe { avx2(k, x) }), base, "{name} AVX2 at {x:?}");
            }
            if has_avx512 {
                // SAFETY: the CPU has AVX-512F (detected above).
                assert_eq!(bits(unsafe { avx512(k, x) }), base, "{name} AVX-512 at {x:?}");
            }
        }
    }
}

/// Next to multiples of π/2 the reduced argument is tiny and the
/// reduction's cancellation is largest: sin, cos and tan keep their pinned
/// error at the doubles nearest k·π/2 (and two either side) for k up to the
/// fast path's limit.
#[test]
fn trig_near_multiples_of_half_pi() {
    let mut worst = [0u64; 3];
    for k in (1..667_000u64).step_by(3) {
        let centre = (k as f64 * std::f64::consts::FRAC_PI_2).to_bits();
        for bits in centre - 2..=centre + 2 {
            let x = f64::from_bits(bits);
            worst[0] = worst[0].max(ulp_distance(vmath::sin(x), libm::sin(x)));
            worst[1] = worst[1].max(ulp_distance(vmath::cos(x), libm::cos(x)));
            worst[2] = worst[2].max(ulp_distance(vmath::tan(x), libm::tan(x)));
        }
    }
    assert!(worst[0] <= 1 && worst[1] <= 1 && worst[2] <= 2, "sin, cos, tan: {worst:?} ulp");
}
