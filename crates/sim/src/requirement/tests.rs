//! Hand-computed margins, and online = offline to the bit on random formulas.

use super::*;

/// Samples at dt with `d` and `u` given and the rest derived (so every
/// signal is read somewhere).
fn samples(dt: f64, d: &[f64], u: &[f64]) -> Vec<SignalSample> {
    (0..d.len())
        .map(|k| SignalSample {
            t: k as f64 * dt,
            d: d[k],
            u: u.get(k).copied().unwrap_or(0.0),
            band: 4.0,
            ..Default::default()
        })
        .collect()
}

fn online(f: &Formula, dt: f64, s: &[SignalSample]) -> f64 {
    let mut m = Monitor::new(f, dt, s.len()).unwrap();
    let cap = m.buffer_capacity();
    for x in s {
        m.push(x);
    }
    let v = m.finish().unwrap();
    assert_eq!(m.buffer_capacity(), cap, "a buffer grew");
    v
}

/// ρ(φ, 0) offline and online, asserted equal to the bit.
fn rho(spec: &str, dt: f64, d: &[f64], u: &[f64]) -> f64 {
    let f = parse(spec).unwrap();
    let s = samples(dt, d, u);
    let off = evaluate(&f, dt, s.as_slice()).unwrap();
    let on = online(&f, dt, &s);
    assert_eq!(off.to_bits(), on.to_bits(), "{spec}: offline {off}, online {on}");
    off
}

#[test]
fn always_is_the_smallest_margin() {
    assert_eq!(rho("always (abs(d) <= 4)", 1.0, &[1.0, -3.0, 2.0], &[]), 1.0);
    assert_eq!(rho("always (abs(d) <= band)", 1.0, &[1.0, -3.5, 2.0], &[]), 0.5);
    // A predicate alone is its value at t = 0.
    assert_eq!(rho("abs(d) <= 4", 1.0, &[1.0, -3.0, 2.0], &[]), 3.0);
    assert_eq!(rho("d > 0.5", 1.0, &[2.0, -3.0], &[]), 1.5);
}

#[test]
fn eventually_windows_count_samples_from_now() {
    let d = [5.0, -1.0, 3.0, 7.0];
    assert_eq!(rho("eventually[1, 2] (d > 0)", 1.0, &d, &[]), 3.0);
    assert_eq!(rho("always[1, 2] (d > 0)", 1.0, &d, &[]), -1.0);
    // a = b: exactly one sample.
    assert_eq!(rho("eventually[2, 2] d > 0", 1.0, &d, &[]), 3.0);
    // Window shorter than dt: [0, 0.5] at dt = 1 is sample 0 alone.
    assert_eq!(rho("always[0, 0.5] d > 0", 1.0, &d, &[]), 5.0);
    // Nested: always over k of (eventually over k+1..=k+2), truncated.
    // k=0: max(-1,3)=3; k=1: max(3,7)=7; k=2: 7; k=3: empty → −∞.
    assert_eq!(rho("always[0, 2] eventually[1, 2] d > 0", 1.0, &d, &[]), 3.0);
    assert_eq!(rho("always eventually[1, 2] d > 0", 1.0, &d, &[]), f64::NEG_INFINITY);
}

#[test]
fn window_bounds_round_to_the_nearest_sample_within_eps() {
    // 0.3 / 0.1 = 2.9999999999999996 and 0.6 / 0.1 = 5.999999999999999:
    // the window is steps 3..=6, not 3..=5.
    let mut d = vec![0.0; 10];
    d[2] = 9.0;
    d[6] = 5.0;
    d[7] = 8.0;
    assert_eq!(rho("eventually[0.3, 0.6] d > 0", 0.1, &d, &[]), 5.0);
    // A window holding no sample is refused, at the operator's column.
    let f = parse("d > 0 and always[0.2, 0.7] d > 0").unwrap();
    let e = discretize(&f, 1.0, 5).unwrap_err();
    assert_eq!(e.column(), Some(10));
    assert!(e.to_string().contains("[0.2, 0.7] holds no sample at dt = 1 s"), "{e}");
    assert!(matches!(discretize(&f, 0.0, 5), Err(DiscretizeError::BadStep(_))));
    assert!(matches!(discretize(&f, 0.1, 0), Err(DiscretizeError::NoSamples)));
}

#[test]
fn windows_are_truncated_at_the_end() {
    let d = [5.0, -1.0, 3.0];
    // Reaching past the end: the samples that exist.
    assert_eq!(rho("eventually[1, 50] (d > 0)", 1.0, &d, &[]), 3.0);
    assert_eq!(rho("always[1, end] (d > 0)", 1.0, &d, &[]), -1.0);
    // Starting past the end: empty, +∞ for always, −∞ for eventually.
    assert_eq!(rho("always[5, 9] (d > 0)", 1.0, &d, &[]), f64::INFINITY);
    assert_eq!(rho("eventually[5, end] (d > 0)", 1.0, &d, &[]), f64::NEG_INFINITY);
    assert_eq!(rho("d > 0 until[5, 9] d > 0", 1.0, &d, &[]), f64::NEG_INFINITY);
    // The hold requirement: after 10 s only.
    let mut d = vec![50.0; 10];
    d.extend([1.0, -2.5, 3.5, 0.0]);
    assert_eq!(rho("always[10, end] (abs(d) <= 4)", 1.0, &d, &[]), 0.5);
    assert_eq!(rho("always[10, end] (abs(d) <= 4)", 0.5, &d, &[]), f64::INFINITY);
}

#[test]
fn implication_is_not_lhs_or_rhs() {
    assert_eq!(rho("d > 0 -> u > 1", 1.0, &[2.0], &[0.5]), -0.5);
    assert_eq!(rho("d > 0 -> u > 1", 1.0, &[-2.0], &[0.5]), 2.0);
    // After every sample with d > 0, u > 0 within one step (k and k+1):
    // k=0: d=1>0: max(-1, max(u0,u1)=max(-2,3)=3)=3; k=1: d=-1: max(1, 3)=3;
    // k=2: d=2: max(-2, max(u2,u3)=max(-4,-1)=-1)=-1; k=3: d=0.5: max(-0.5, -1)=-0.5.
    assert_eq!(
        rho("always (d > 0 -> eventually[0, 1] u > 0)", 1.0, &[1.0, -1.0, 2.0, 0.5], &[-2.0, 3.0, -4.0, -1.0]),
        -1.0
    );
}

#[test]
fn until_takes_phi_over_the_closed_interval() {
    let d = [3.0, 2.0, -1.0, 4.0];
    let u = [-5.0, -2.0, 6.0, 1.0];
    // t'=1: min(u1=-2, min(d0,d1)=2) = -2; t'=2: min(u2=6, min(d0,d1,d2)=-1) = -1.
    // Excluding d at t' (rtamt) would give min(6, 2) = 2.
    assert_eq!(rho("d > 0 until[1, 2] u > 0", 1.0, &d, &u), -1.0);
    // φ at t' is already in the minimum, so adding it to ψ changes nothing:
    // rtamt's `φ until (ψ and φ)`, with its half-open [t, t'), is ours.
    assert_eq!(rho("(d > 0) until[1, 2] (u > 0 and d > 0)", 1.0, &d, &u), -1.0);
    // Bare until: [0, end]; t'=3: min(u3=1, min(d)=-1) → the best is -1 at t'=2 or 3.
    assert_eq!(rho("d > 0 until u > 0", 1.0, &d, &u), -1.0);
    // ψ at once with φ holding then: min(ψ0, φ0).
    assert_eq!(rho("d > 0 until[0, 0] u < 0", 1.0, &d, &u), 3.0);
    // Truncated: t' ∈ {2, 3} only.
    assert_eq!(rho("u > 0 until[2, 9] d > 0", 1.0, &d, &u), -5.0);
}

#[test]
fn non_numbers_and_negative_zero_have_one_representation() {
    // 0/0 is −∞ before the `not`, so `not` of it is +∞.
    assert_eq!(rho("d / d > 0", 1.0, &[0.0], &[]), f64::NEG_INFINITY);
    assert_eq!(rho("not (d / d > 0)", 1.0, &[0.0], &[]), f64::INFINITY);
    // No −0: neither from a predicate (−0 − 0) nor from a negation.
    assert_eq!(rho("0 <= d", 1.0, &[-0.0], &[]).to_bits(), 0.0f64.to_bits());
    assert_eq!(rho("not (d <= 0)", 1.0, &[0.0], &[]).to_bits(), 0.0f64.to_bits());
    assert!(!satisfied(0.0) && satisfied(f64::MIN_POSITIVE) && !satisfied(-1.0));
}

#[test]
fn band_requirement_is_band_minus_peak_to_the_bit() {
    let mut rng = SplitMix64(7);
    for _ in 0..200 {
        let n = 1 + (rng.next() % 300) as usize;
        let d: Vec<f64> = (0..n).map(|_| (rng.unit() - 0.5) * 13.0).collect();
        let peak = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert_eq!(rho("always (abs(d) <= band)", 0.01, &d, &[]).to_bits(), (4.0 - peak).to_bits());
    }
}

#[test]
fn margin_units() {
    let unit = |s: &str| parse(s).unwrap().unit();
    assert_eq!(unit("always (abs(d) <= band)"), Some(Unit::Metre));
    assert_eq!(unit("always (2 * abs(d) - 1 <= band / 2)"), Some(Unit::Metre));
    assert_eq!(unit("always (eventually[0, 2] (abs(u_applied) < u_max))"), Some(Unit::MetrePerSecond2));
    assert_eq!(unit("abs(d) <= 4 and u < 2"), None);
    assert_eq!(unit("d * d_dot < 1"), None);
    assert_eq!(unit("d < t"), None);
    assert_eq!(Unit::MetrePerSecond2.suffix(), "mps2");
    for s in Signal::ALL {
        assert_eq!(Signal::from_name(s.name()), Some(*s));
    }
}

#[test]
fn offline_checks_the_signal_lengths() {
    let f = parse("always (abs(d) <= 4 or u > 0)").unwrap();
    let (d, u) = ([1.0, 2.0, 3.0], [1.0, 2.0]);
    let s = Signals { d: &d, u: &u, ..Default::default() };
    assert_eq!(evaluate(&f, 1.0, &s), Err(EvalError::LengthMismatch { signal: "u", len: 2, expected: 3 }));
    let s = Signals { d: &d, u: &[0.0, 0.0, 0.0], ..Default::default() };
    assert_eq!(evaluate(&f, 1.0, &s), Ok(1.0));
    assert!(matches!(evaluate(&f, 1.0, &Signals::default()), Err(EvalError::Discretize(DiscretizeError::NoSamples))));
    assert_eq!(Monitor::new(&f, 1.0, 3).unwrap().finish(), None);
}

/// SplitMix64 (Steele, Lea & Flood 2014): the tests' random numbers.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

fn random_window(rng: &mut SplitMix64, dt: f64) -> String {
    let steps = |rng: &mut SplitMix64| match rng.below(4) {
        0 => 0.0,
        1 => rng.below(6) as f64 * dt,
        2 => rng.below(80) as f64 * dt,
        _ => rng.unit() * 8.0,
    };
    let a = steps(rng);
    match rng.below(5) {
        0 => String::new(),
        1 => format!("[{a}, end]"),
        2 => format!("[{a}, {a}]"),
        _ => format!("[{a}, {}]", a + steps(rng)),
    }
}

fn random_expr(rng: &mut SplitMix64, depth: u32) -> String {
    let leaf = ["d", "u", "gust", "t", "band", "1", "0", "2.5", "-1"];
    if depth == 0 || rng.below(3) == 0 {
        return leaf[rng.below(leaf.len() as u64) as usize].into();
    }
    match rng.below(4) {
        0 => format!("abs({})", random_expr(rng, depth - 1)),
        1 => format!("-{}", random_expr(rng, depth - 1)),
        2 => format!("({} - {})", random_expr(rng, depth - 1), random_expr(rng, depth - 1)),
        _ => format!("({} * 0.5 + {})", random_expr(rng, depth - 1), random_expr(rng, depth - 1)),
    }
}

fn random_formula(rng: &mut SplitMix64, dt: f64, depth: u32) -> String {
    if depth == 0 || rng.below(4) == 0 {
        let op = ["<", "<=", ">", ">="][rng.below(4) as usize];
        return format!("({} {op} {})", random_expr(rng, 2), random_expr(rng, 1));
    }
    let mut sub = || random_formula(rng, dt, depth - 1);
    let (x, y) = (sub(), sub());
    match rng.below(8) {
        0 => format!("(not {x})"),
        1 => format!("({x} and {y})"),
        2 => format!("({x} or {y})"),
        3 => format!("({x} -> {y})"),
        4 => format!("(always{} {x})", random_window(rng, dt)),
        5 => format!("(eventually{} {x})", random_window(rng, dt)),
        6 => format!("({x} until{} {y})", random_window(rng, dt)),
        _ => format!("(always{} (eventually{} {x}))", random_window(rng, dt), random_window(rng, dt)),
    }
}

fn random_signals(rng: &mut SplitMix64, dt: f64, n: usize) -> Vec<SignalSample> {
    // Few distinct values, so windows hold ties and exact zeros.
    let value = |rng: &mut SplitMix64| match rng.below(3) {
        0 => rng.below(7) as f64 - 3.0,
        1 => (rng.below(9) as f64 - 4.0) * 0.5,
        _ => (rng.unit() - 0.5) * 10.0,
    };
    (0..n)
        .map(|k| SignalSample {
            t: k as f64 * dt,
            d: value(rng),
            u: value(rng),
            gust: if rng.below(4) == 0 { value(rng).abs() } else { 0.0 },
            band: 1.5,
            ..Default::default()
        })
        .collect()
}

#[test]
fn online_equals_offline_to_the_bit_on_random_formulas() {
    let mut rng = SplitMix64(0x5EED);
    let mut checked = 0;
    let fixed = [
        "always (gust > 0.5 -> eventually[0, 1.5] always[0, 0.5] (abs(d) <= band))",
        "always (eventually[0, 2] (abs(u) < 2.5))",
        "always[1, end] (abs(d) <= 2)",
        "eventually always (abs(d) < 1) and (d > 0 until[0.5, 3] u > 1)",
    ];
    for trial in 0..4000 {
        let dt = [0.1, 0.25, 0.5, 1.0][rng.below(4) as usize];
        let spec = if trial < 400 { fixed[trial % fixed.len()].to_string() } else { random_formula(&mut rng, dt, 4) };
        let f = parse(&spec).unwrap_or_else(|e| panic!("{}", e.render(&spec)));
        let n = 1 + rng.below(70) as usize;
        let s = random_signals(&mut rng, dt, n);
        let off = match evaluate(&f, dt, s.as_slice()) {
            Ok(v) => v,
            Err(EvalError::Discretize(DiscretizeError::EmptyWindow { .. })) => continue,
            Err(e) => panic!("{spec}: {e}"),
        };
        let on = online(&f, dt, &s);
        assert_eq!(off.to_bits(), on.to_bits(), "{spec} on {n} samples at dt {dt}: offline {off}, online {on}");
        // A trial stopped early (a diverged trial): the monitor sized for
        // more samples, truncated at the last one pushed.
        let m = 1 + rng.below(n as u64) as usize;
        let mut mon = Monitor::new(&f, dt, n + rng.below(20) as usize).unwrap();
        for x in &s[..m] {
            mon.push(x);
        }
        let early = mon.finish().unwrap();
        let off_m = evaluate(&f, dt, &s[..m]).unwrap();
        assert_eq!(off_m.to_bits(), early.to_bits(), "{spec}: first {m} of {n} samples");
        // Reused for another trial after a reset.
        mon.reset();
        let cap = mon.buffer_capacity();
        for x in &s {
            mon.push(x);
        }
        assert_eq!(mon.finish().unwrap().to_bits(), off.to_bits(), "{spec} after reset");
        assert_eq!(mon.buffer_capacity(), cap);
        checked += 1;
    }
    assert!(checked > 3000, "only {checked} formulas had non-empty windows");
}

#[test]
fn online_equals_offline_on_trials_much_longer_than_the_windows() {
    // Steady state: windows fill, slide and empty many times over.
    let mut rng = SplitMix64(0xB16);
    let mut checked = 0;
    for _ in 0..300 {
        let dt = [0.1, 0.25][rng.below(2) as usize];
        let spec = random_formula(&mut rng, dt, 4);
        let f = parse(&spec).unwrap();
        let n = 200 + rng.below(600) as usize;
        let s = random_signals(&mut rng, dt, n);
        let off = match evaluate(&f, dt, s.as_slice()) {
            Ok(v) => v,
            Err(EvalError::Discretize(DiscretizeError::EmptyWindow { .. })) => continue,
            Err(e) => panic!("{spec}: {e}"),
        };
        assert_eq!(off.to_bits(), online(&f, dt, &s).to_bits(), "{spec} on {n} samples at dt {dt}");
        checked += 1;
    }
    assert!(checked > 200, "{checked}");
}

#[test]
fn monitor_buffers_stay_bounded_by_the_windows() {
    // 60 s at dt = 0.01: the recover requirement holds a 15 s and a 5 s
    // window, not the trial; the hold requirement keeps one running minimum
    // and a block of predicate values.
    let n = 6001;
    let hold = Monitor::new(&parse("always[10, end] (abs(d) <= 4)").unwrap(), 0.01, n).unwrap();
    assert!(hold.is_fused());
    assert!(hold.buffer_capacity() <= 64, "{}", hold.buffer_capacity());
    let recover = parse("always (gust > 0.5 -> eventually[0, 15] always[0, 5] (abs(d) <= band))").unwrap();
    let m = Monitor::new(&recover, 0.01, n).unwrap();
    assert!(m.is_fused());
    // The gust side waits 20 s (2000 values, and a block) for the other; van
    // Herk buffers of 1501 and 501 samples; two blocks of 64.
    assert!(m.buffer_capacity() <= 2000 + 64 + 2 + 1501 + 501 + 2 * 64, "{}", m.buffer_capacity());
    // The general engine (an `until`): wedges and queues, not the trial.
    let m = Monitor::new(&parse("always (d > 0 until[0, 5] abs(d) <= band)").unwrap(), 0.01, n).unwrap();
    assert!(!m.is_fused());
    assert!(m.buffer_capacity() <= 4 * 1024, "{}", m.buffer_capacity());
}

/// A formula of the shapes the fused form takes (`fused.rs`): a top-level
/// window over a chain (a predicate under negations and windows) or over
/// the min/max of two chains.
fn random_fused_formula(rng: &mut SplitMix64, dt: f64) -> String {
    let chain = |rng: &mut SplitMix64| {
        let op = ["<", "<=", ">", ">="][rng.below(4) as usize];
        let mut f = format!("({} {op} {})", random_expr(rng, 2), random_expr(rng, 1));
        for _ in 0..rng.below(4) {
            f = match rng.below(3) {
                0 => format!("(not {f})"),
                1 => format!("(always{} {f})", random_window(rng, dt)),
                _ => format!("(eventually{} {f})", random_window(rng, dt)),
            };
        }
        f
    };
    let body = match rng.below(4) {
        0 => chain(rng),
        1 => format!("({} and {})", chain(rng), chain(rng)),
        2 => format!("({} or {})", chain(rng), chain(rng)),
        _ => format!("({} -> {})", chain(rng), chain(rng)),
    };
    let top = if rng.below(3) == 0 { "eventually" } else { "always" };
    format!("{top}{} {body}", random_window(rng, dt))
}

#[test]
fn fused_form_equals_offline_to_the_bit() {
    let mut rng = SplitMix64(0xF05E);
    let mut fused = 0;
    let mut checked = 0;
    for trial in 0..3000 {
        let dt = [0.1, 0.25, 0.5, 1.0][rng.below(4) as usize];
        let spec = random_fused_formula(&mut rng, dt);
        let f = parse(&spec).unwrap_or_else(|e| panic!("{}", e.render(&spec)));
        // Short trials (windows longer than the trial, partial blocks) and
        // long ones (many blocks of the van Herk buffers and of 64 samples).
        let n = if trial % 3 == 0 { 100 + rng.below(700) as usize } else { 1 + rng.below(90) as usize };
        let s = random_signals(&mut rng, dt, n);
        let off = match evaluate(&f, dt, s.as_slice()) {
            Ok(v) => v,
            Err(EvalError::Discretize(DiscretizeError::EmptyWindow { .. })) => continue,
            Err(e) => panic!("{spec}: {e}"),
        };
        let mut mon = Monitor::new(&f, dt, n).unwrap();
        fused += usize::from(mon.is_fused());
        checked += 1;
        for x in &s {
            mon.push(x);
        }
        assert_eq!(mon.finish().unwrap().to_bits(), off.to_bits(), "{spec} on {n} samples at dt {dt}");
        // Stopped early, then reused after a reset.
        let m = 1 + rng.below(n as u64) as usize;
        let mut mon = Monitor::new(&f, dt, n + rng.below(20) as usize).unwrap();
        for x in &s[..m] {
            mon.push(x);
        }
        let off_m = evaluate(&f, dt, &s[..m]).unwrap();
        assert_eq!(mon.finish().unwrap().to_bits(), off_m.to_bits(), "{spec}: first {m} of {n} samples");
        mon.reset();
        for x in &s {
            mon.push(x);
        }
        assert_eq!(mon.finish().unwrap().to_bits(), off.to_bits(), "{spec} after reset");
    }
    assert_eq!(fused, checked, "every formula of these shapes takes the fused form");
    assert!(checked > 2000, "only {checked} formulas had non-empty windows");
}

/// Pushes `s` in runs of random lengths (0 to 80: inside a block, across
/// block ends, longer than a block) mixed with single pushes.
fn push_in_runs(mon: &mut Monitor, s: &[SignalSample], rng: &mut SplitMix64) {
    let mut k = 0;
    while k < s.len() {
        if rng.below(4) == 0 {
            mon.push(&s[k]);
            k += 1;
        } else {
            let n = (rng.below(81) as usize).min(s.len() - k);
            mon.push_run(&s[k..k + n]);
            k += n;
        }
    }
}

#[test]
fn pushing_runs_equals_pushing_samples_to_the_bit() {
    // The lanes hand monitors runs of samples (`Monitor::push_run`); the
    // fused form cuts them at its block ends, the general engine pushes each.
    let mut rng = SplitMix64(0x2B15);
    let (mut fused, mut general) = (0, 0);
    for trial in 0..3000 {
        let dt = [0.1, 0.25, 0.5, 1.0][rng.below(4) as usize];
        let spec = if trial % 2 == 0 { random_fused_formula(&mut rng, dt) } else { random_formula(&mut rng, dt, 4) };
        let f = parse(&spec).unwrap_or_else(|e| panic!("{}", e.render(&spec)));
        let n = if trial % 3 == 0 { 100 + rng.below(700) as usize } else { 1 + rng.below(90) as usize };
        let s = random_signals(&mut rng, dt, n);
        let Ok(off) = evaluate(&f, dt, s.as_slice()) else { continue };
        let mut mon = Monitor::new(&f, dt, n + rng.below(3) as usize).unwrap();
        push_in_runs(&mut mon, &s, &mut rng);
        assert_eq!(mon.finish().unwrap().to_bits(), off.to_bits(), "{spec} on {n} samples at dt {dt}");
        if mon.is_fused() {
            fused += 1
        } else {
            general += 1
        }
        // Reused after a reset, stopped early.
        mon.reset();
        let m = 1 + rng.below(n as u64) as usize;
        push_in_runs(&mut mon, &s[..m], &mut rng);
        let off_m = evaluate(&f, dt, &s[..m]).unwrap();
        assert_eq!(mon.finish().unwrap().to_bits(), off_m.to_bits(), "{spec}: first {m} of {n} samples");
    }
    assert!(fused > 1000 && general > 500, "fused {fused}, general {general}");
}

#[test]
#[should_panic(expected = "beyond the planned")]
fn a_run_past_the_planned_samples_panics() {
    let f = parse("always (abs(d) <= 1)").unwrap();
    let s = samples(0.1, &[0.0; 5], &[0.0; 5]);
    let mut mon = Monitor::new(&f, 0.1, 4).unwrap();
    mon.push_run(&s);
}

#[test]
fn a_trial_that_diverges_before_a_window_opens_fails_it() {
    // 20 s at dt 0.1 (201 samples); the trial diverges at t = 3 s, before
    // `always[10, end]` opens. Truncated, the window would be empty (+∞, a
    // pass); held to the planned end it sees the diverged |d| = 6000 m.
    let dt = 0.1;
    let f = parse("always[10, end] (abs(d) <= 4)").unwrap();
    let mut d: Vec<f64> = (0..30).map(|k| 0.1 * k as f64).collect();
    d.push(6000.0);
    let flown = samples(dt, &d, &[]);
    assert_eq!(evaluate(&f, dt, flown.as_slice()).unwrap(), f64::INFINITY, "the truncated reading passes it");

    let mut m = Monitor::new(&f, dt, 201).unwrap();
    for s in &flown {
        m.push(s);
    }
    m.hold_to_end(flown.last().unwrap(), dt);
    let online = m.finish().unwrap();
    assert_eq!(online, 4.0 - 6000.0);

    let mut held = flown.clone();
    hold_to_end(&mut held, 201, dt);
    assert_eq!(held.len(), 201);
    assert_eq!(held[200].t, 200.0 * dt, "t advances as the loop's k·dt");
    assert_eq!(held[150].d, 6000.0);
    assert_eq!(evaluate(&f, dt, held.as_slice()).unwrap().to_bits(), online.to_bits());

    // A trial that ran its planned samples is untouched.
    let mut full = samples(dt, &[1.0; 201], &[]);
    hold_to_end(&mut full, 201, dt);
    assert_eq!(full.len(), 201);
    let mut m = Monitor::new(&f, dt, 201).unwrap();
    for s in &full {
        m.push(s);
    }
    m.hold_to_end(full.last().unwrap(), dt);
    assert_eq!(m.finish().unwrap(), 3.0);
}
