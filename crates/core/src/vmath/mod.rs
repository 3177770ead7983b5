//! Branch-free, vectorisable f64 maths for lock-step lanes of trials.
//!
//! The functions: sin, cos, sin_cos, tan, exp, exp_m1, atan, atan2,
//! asin, acos and hypot; and [`wrap_pi_bounded`], `vec2::wrap_pi` without
//! `%` (exact, for the arguments the lane laws produce), and
//! [`sin_cos_bounded`], `sin_cos` without its huge-argument call. Each comes twice: over `[f64; W]` (`sin_lanes::<W>` …), written
//! as a loop over the lanes whose body is straight-line arithmetic, bit
//! operations and selects, so that LLVM's vectoriser turns it into SIMD
//! (SSE2 on the default x86-64 target; AVX2/AVX-512 where the caller is
//! compiled for them, e.g. inside a `#[target_feature]` function), and as a
//! scalar (`sin` …) that is the width-1 lane. Both run the same per-element
//! kernel, so a trial's bits do not depend on whether it runs alone or in
//! any lane of any group.
//!
//! ```
//! use crosswind_core::vmath;
//! let psi = [0.1, 1.2, -2.5, 3.0];
//! let (s, c) = vmath::sin_cos_lanes(psi);
//! // lane 2 is the scalar call, bit for bit, and within an ulp of libm
//! assert_eq!(s[2].to_bits(), vmath::sin(-2.5).to_bits());
//! assert!((c[1] - 1.2f64.cos()).abs() <= f64::EPSILON);
//! ```
//!
//! **Portable bits.** The kernels use only `+ − × ÷ √`, comparisons and bit
//! operations — each correctly rounded by IEEE 754 — and never `mul_add`:
//! Rust does not contract `a * b + c`, so the results are the same bits on
//! every target and at every SIMD width, and the default x86-64 build (no
//! FMA) vectorises them instead of calling a software `fma`. The price is a
//! few more instructions per polynomial than with FMA.
//!
//! Every entry point is `#[inline(always)]`: the code is compiled with the
//! target features of the function it lands in, so a lane loop inside a
//! `#[target_feature(enable = "avx512f")]` function gets zmm registers.
//!
//! **Method.** Cody & Waite (1980) additive range reduction (π/2 in three
//! 33-bit pieces with the remainder carried as a double-double; ln 2 in two
//! pieces), then a polynomial on the reduced interval whose coefficients
//! are Chebyshev fits computed with mpmath (`coefficients.py`), evaluated by
//! Horner's rule; the interval splits and the final additions follow the
//! structure of Sun's fdlibm (1993) so that the last rounding dominates the
//! error. Special values (±0, ±∞, NaN, subnormals, out-of-domain inputs)
//! give what libm gives. Trigonometric arguments with |x| > 2²⁰ — far
//! outside anything the step loop produces — are passed to the `libm`
//! crate (Payne–Hanek reduction) in a scalar branch taken only when some
//! lane holds one: correct everywhere, fast in the range that matters.
//!
//! **Accuracy** (measured against the `libm` crate over a dense sweep of
//! every binade of the domain, random bit patterns and the edge cases; the
//! tests in `tests.rs` pin the maxima, `examples/vmath_accuracy.rs` prints
//! the longer sweep): see docs/modelling-choices.md (M27).

mod coefficients;
mod exp;
mod hypot;
mod inverse;
mod kernel;
mod trig;
mod wrap;

pub use wrap::{WRAP_EXACT_LIMIT, wrap_pi_bounded};

/// Above this |x| the trigonometric functions reduce their argument with
/// libm's Payne–Hanek path (a scalar branch); below it, Cody–Waite with
/// |n| < 2²⁰ multiples of π/2 keeps every product n·Pᵢ exact.
pub const TRIG_FAST_LIMIT: f64 = 1_048_576.0;

/// Applies a per-element kernel over the lanes (the loop LLVM vectorises).
#[inline(always)]
fn map<const W: usize>(x: [f64; W], f: impl Fn(f64) -> f64) -> [f64; W] {
    let mut out = [0.0; W];
    for (o, &v) in out.iter_mut().zip(&x) {
        *o = f(v);
    }
    out
}

/// True when some lane needs the huge-argument path (a reduction without
/// early exit, so that it vectorises too).
#[inline(always)]
fn any_huge<const W: usize>(x: &[f64; W]) -> bool {
    x.iter().fold(false, |acc, v| acc | (v.abs() > TRIG_FAST_LIMIT))
}

/// Replaces the huge-argument lanes by libm's values.
#[cold]
#[inline(never)]
fn huge_fallback<const W: usize>(x: &[f64; W], out: &mut [f64; W], f: fn(f64) -> f64) {
    for (o, &v) in out.iter_mut().zip(x) {
        if v.abs() > TRIG_FAST_LIMIT {
            *o = f(v);
        }
    }
}

/// sin x in every lane (≤ 1 ulp from libm measured; see the module doc).
#[inline(always)]
pub fn sin_lanes<const W: usize>(x: [f64; W]) -> [f64; W] {
    let mut out = map(x, |v| trig::sin_cos(v).0);
    if any_huge(&x) {
        huge_fallback(&x, &mut out, libm::sin);
    }
    out
}

/// cos x in every lane.
#[inline(always)]
pub fn cos_lanes<const W: usize>(x: [f64; W]) -> [f64; W] {
    let mut out = map(x, |v| trig::sin_cos(v).1);
    if any_huge(&x) {
        huge_fallback(&x, &mut out, libm::cos);
    }
    out
}

/// (sin x, cos x) in every lane, sharing one range reduction.
#[inline(always)]
pub fn sin_cos_lanes<const W: usize>(x: [f64; W]) -> ([f64; W], [f64; W]) {
    let mut s = [0.0; W];
    let mut c = [0.0; W];
    for ((s, c), &v) in s.iter_mut().zip(c.iter_mut()).zip(&x) {
        (*s, *c) = trig::sin_cos(v);
    }
    if any_huge(&x) {
        huge_fallback(&x, &mut s, libm::sin);
        huge_fallback(&x, &mut c, libm::cos);
    }
    (s, c)
}

/// tan x in every lane.
#[inline(always)]
pub fn tan_lanes<const W: usize>(x: [f64; W]) -> [f64; W] {
    let mut out = map(x, trig::tan);
    if any_huge(&x) {
        huge_fallback(&x, &mut out, libm::tan);
    }
    out
}

/// eˣ in every lane.
#[inline(always)]
pub fn exp_lanes<const W: usize>(x: [f64; W]) -> [f64; W] {
    map(x, exp::exp)
}

/// eˣ − 1 in every lane (accurate for small |x|).
#[inline(always)]
pub fn exp_m1_lanes<const W: usize>(x: [f64; W]) -> [f64; W] {
    map(x, exp::exp_m1)
}

/// atan x in every lane, in [−π/2, π/2].
#[inline(always)]
pub fn atan_lanes<const W: usize>(x: [f64; W]) -> [f64; W] {
    map(x, inverse::atan)
}

/// atan2(y, x) in every lane, in [−π, π], with IEEE/C99 special values.
#[inline(always)]
pub fn atan2_lanes<const W: usize>(y: [f64; W], x: [f64; W]) -> [f64; W] {
    let mut out = [0.0; W];
    for ((o, &y), &x) in out.iter_mut().zip(&y).zip(&x) {
        *o = inverse::atan2(y, x);
    }
    out
}

/// hypot(x, y) = √(x² + y²) in every lane, without spurious overflow or
/// underflow.
#[inline(always)]
pub fn hypot_lanes<const W: usize>(x: [f64; W], y: [f64; W]) -> [f64; W] {
    let mut out = [0.0; W];
    for ((o, &x), &y) in out.iter_mut().zip(&x).zip(&y) {
        *o = hypot::hypot(x, y);
    }
    out
}

/// asin x in every lane (NaN outside [−1, 1]).
#[inline(always)]
pub fn asin_lanes<const W: usize>(x: [f64; W]) -> [f64; W] {
    map(x, inverse::asin)
}

/// acos x in every lane (NaN outside [−1, 1]).
#[inline(always)]
pub fn acos_lanes<const W: usize>(x: [f64; W]) -> [f64; W] {
    map(x, inverse::acos)
}

macro_rules! scalar {
    ($(#[$doc:meta] $name:ident => $lanes:ident;)*) => {$(
        #[$doc]
        #[inline(always)]
        pub fn $name(x: f64) -> f64 {
            $lanes([x])[0]
        }
    )*};
}

scalar! {
    /// sin x: the width-1 lane of [`sin_lanes`] (the same bits).
    sin => sin_lanes;
    /// cos x: the width-1 lane of [`cos_lanes`].
    cos => cos_lanes;
    /// tan x: the width-1 lane of [`tan_lanes`].
    tan => tan_lanes;
    /// eˣ: the width-1 lane of [`exp_lanes`].
    exp => exp_lanes;
    /// eˣ − 1: the width-1 lane of [`exp_m1_lanes`].
    exp_m1 => exp_m1_lanes;
    /// atan x: the width-1 lane of [`atan_lanes`].
    atan => atan_lanes;
    /// asin x: the width-1 lane of [`asin_lanes`].
    asin => asin_lanes;
    /// acos x: the width-1 lane of [`acos_lanes`].
    acos => acos_lanes;
}

/// (sin x, cos x): the width-1 lane of [`sin_cos_lanes`].
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let (s, c) = sin_cos_lanes([x]);
    (s[0], c[0])
}

/// (sin x, cos x) without the huge-argument path: [`sin_cos`] bit for bit
/// for |x| ≤ [`TRIG_FAST_LIMIT`] and for NaN, but straight-line code with
/// no call, so that a lane loop calling it once per lane vectorises (the
/// scalar forms' libm branch is a call, which blocks LLVM's vectoriser).
/// Beyond the limit (and for ±∞) the result is not libm's: only for
/// arguments bounded by construction (NPFG's look-ahead and feasibility
/// angles lie in [0, π/2]; `crosswind_sim::lanes`).
#[inline(always)]
pub fn sin_cos_bounded(x: f64) -> (f64, f64) {
    trig::sin_cos(x)
}

/// sin x for |x| ≤ [`TRIG_FAST_LIMIT`]: [`sin`]'s bits there (NaN → NaN),
/// without its huge-argument branch. A lane loop that calls a scalar
/// function per lane must stay branch-free to vectorise, and `sin`'s
/// fallback is a call in a branch; a caller whose argument is bounded
/// (L1's η ∈ [−π/2, π/2]: `crosswind_sim::lanes`) calls this instead.
/// Beyond the limit (±∞ included) the value is not sin's.
#[inline(always)]
pub fn sin_bounded(x: f64) -> f64 {
    trig::sin_cos(x).0
}

/// hypot(x, y): the width-1 lane of [`hypot_lanes`].
#[inline(always)]
pub fn hypot(x: f64, y: f64) -> f64 {
    hypot_lanes([x], [y])[0]
}

/// atan2(y, x): the width-1 lane of [`atan2_lanes`].
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    atan2_lanes([y], [x])[0]
}
