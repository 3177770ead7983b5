//! Runtime choice of the instruction set: the same group loop
//! ([`super::group::fly`], `#[inline(always)]`, as are the vmath entry
//! points) compiled three times — for the default target (SSE2 on x86-64),
//! inside `#[target_feature(enable = "avx2")]` and inside
//! `#[target_feature(enable = "avx512f")]` — and picked with
//! `is_x86_feature_detected!`. The loop uses only correctly rounded IEEE
//! operations, selects and no FMA, so the three give the same bits (tested).

use super::LineTrial;
use super::group::{LaneLaw, Setup, fly};
use crate::metrics::TrialMetrics;
use crate::record::Observer;

/// Which compiled copy of the group loop runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Isa {
    /// The crate's own target (x86-64: SSE2, two f64 per instruction).
    Baseline,
    /// AVX2: four f64 per instruction.
    Avx2,
    /// AVX-512F: eight f64 per instruction.
    Avx512,
}

impl Isa {
    /// Every instruction set, narrowest first.
    pub const ALL: [Isa; 3] = [Isa::Baseline, Isa::Avx2, Isa::Avx512];

    /// Whether this CPU runs it.
    pub fn available(self) -> bool {
        match self {
            Isa::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest this CPU runs.
    pub fn detect() -> Self {
        if Isa::Avx512.available() {
            Isa::Avx512
        } else if Isa::Avx2.available() {
            Isa::Avx2
        } else {
            Isa::Baseline
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }
}

fn fly_baseline<L: LaneLaw, O: Observer, const W: usize>(
    s: &Setup,
    law: &L,
    trials: &[LineTrial; W],
    observers: &mut [O; W],
) -> [TrialMetrics; W] {
    fly(s, law, trials, observers)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fly_avx2<L: LaneLaw, O: Observer, const W: usize>(
    s: &Setup,
    law: &L,
    trials: &[LineTrial; W],
    observers: &mut [O; W],
) -> [TrialMetrics; W] {
    fly(s, law, trials, observers)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn fly_avx512<L: LaneLaw, O: Observer, const W: usize>(
    s: &Setup,
    law: &L,
    trials: &[LineTrial; W],
    observers: &mut [O; W],
) -> [TrialMetrics; W] {
    fly(s, law, trials, observers)
}

/// One group on `isa`; the caller has checked [`Isa::available`].
pub(crate) fn fly_group<L: LaneLaw, O: Observer, const W: usize>(
    isa: Isa,
    s: &Setup,
    law: &L,
    trials: &[LineTrial; W],
    observers: &mut [O; W],
) -> [TrialMetrics; W] {
    debug_assert!(isa.available());
    match isa {
        Isa::Baseline => fly_baseline(s, law, trials, observers),
        // SAFETY: the caller checked that the CPU has AVX2 (`Isa::available`).
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { fly_avx2(s, law, trials, observers) },
        // SAFETY: the caller checked that the CPU has AVX-512F.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { fly_avx512(s, law, trials, observers) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => fly_baseline(s, law, trials, observers),
    }
}
