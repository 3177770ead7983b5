//! Feeding monitors from the step loop, as an [`Observer`]: the meaning of
//! every signal in terms of a step's [`Sample`] ([`Conversion`]), the
//! observer ([`Monitored`]) and a trial's set of monitors ([`TrialMonitors`]).

use super::formula::Formula;
use super::online::Monitor;
use super::plan::DiscretizeError;
use super::signal::{Signal, SignalSample};
use crate::record::{Observer, Sample};
use crate::simulate::SimConfig;

/// How a step's [`Sample`] becomes a [`SignalSample`]: the campaign's band
/// (the loop does not know which band a requirement means), and which
/// signals to compute.
///
/// The signals, all of the truth (not the navigation solution), at the
/// start of step k (t = k·dt) or in the final state:
///
/// - `t` = [`Sample::time_s`]; `d`, `d_dot` = the cross-track error and its
///   rate n̂·v_g.
/// - `u` = the law's command before saturation; `u_applied` = after
///   clipping to ±`u_max` (the command the airframe is asked for; with the
///   roll-lag plant the delivered acceleration lags it); `u_max` = the
///   vehicle's limit. A NaN command is NaN in `u` (robustness −∞ wherever a
///   predicate reads it) and −`u_max` in `u_applied`, as the vehicle clips it.
/// - `heading_error_deg` = the air-relative heading ψ (where the nose
///   points) minus the direction of the path's tangent at the closest point
///   (the direction of travel), wrapped to (−180, 180]: positive when the
///   nose points left of the path, the side on which d is positive. It is
///   not the course error: in a crosswind a vehicle on the path crabs, and
///   its heading error is the crab angle. (The course error is
///   asin(d_dot / ground_speed_mps) on a line.)
/// - `ground_speed_mps` = |v_g| (airspeed along the heading plus the true
///   wind); `airspeed_mps` = the current airspeed (constant unless the
///   vehicle has airspeed dynamics); `wind_speed_mps` = |true wind| at the
///   vehicle (mean, gusts and turbulence).
/// - `gust` = [`crate::WindModel::gust_speed_mps`]: the magnitude of the
///   sum of the discrete gusts' velocities, 0 outside gusts; turbulence and
///   re-drawn or ramped means are not gusts.
/// - `band` = the band given here.
///
/// Signals a conversion is not asked for are left at 0: [`Monitor`]s read
/// only the signals of their formulas, and the expensive ones (the heading
/// error's atan2, the speeds' square roots) then cost nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conversion {
    band_m: f64,
    /// Bit `s as u32` set: compute signal `s`.
    reads: u32,
}

impl Conversion {
    /// Every signal.
    pub fn all(band_m: f64) -> Self {
        Self { band_m, reads: u32::MAX }
    }

    /// The signals the formulas read.
    pub fn reading<'f>(band_m: f64, formulas: impl IntoIterator<Item = &'f Formula>) -> Self {
        let reads = formulas.into_iter().flat_map(|f| f.signals()).fold(0, |m, s| m | 1 << s as u32);
        Self { band_m, reads }
    }

    pub fn band_m(&self) -> f64 {
        self.band_m
    }

    #[inline(always)]
    fn reads(&self, s: Signal) -> bool {
        self.reads & (1 << s as u32) != 0
    }

    /// The signals of one sample (see the type's documentation).
    #[inline]
    pub fn convert(&self, s: &Sample) -> SignalSample {
        // Copies are free; only the derived signals are computed on demand.
        let mut out = SignalSample {
            t: s.time_s,
            d: s.cross_track_m,
            d_dot: s.cross_track_rate_mps,
            u: s.command_unclipped_mps2,
            u_applied: s.command_mps2,
            u_max: s.u_max_mps2,
            airspeed_mps: s.airspeed_mps,
            gust: s.gust_mps,
            band: self.band_m,
            leg: s.leg as f64,
            on_loiter: if s.on_loiter { 1.0 } else { 0.0 },
            ..SignalSample::default()
        };
        if self.reads(Signal::HeadingErrorDeg) {
            out.heading_error_deg = heading_error_deg(s.path_tangent, s.heading);
        }
        if self.reads(Signal::GroundSpeed) {
            out.ground_speed_mps = s.ground_velocity_mps.norm();
        }
        if self.reads(Signal::WindSpeed) {
            out.wind_speed_mps = s.wind_mps.norm();
        }
        out
    }
}

/// The angle from `path` to `heading` (both unit vectors), degrees in
/// (−180, 180], positive counter-clockwise (left).
fn heading_error_deg(path: crosswind_core::Vec2, heading: crosswind_core::Vec2) -> f64 {
    let cross = path.x * heading.y - path.y * heading.x;
    let dot = path.x * heading.x + path.y * heading.y;
    let e = cross.atan2(dot).to_degrees();
    // atan2 is in [−π, π]: −π (a cross product of −0 behind the path) is
    // the same direction as +π.
    if e <= -180.0 { e + 360.0 } else { e }
}

/// Sample `k` of a trial that stopped after `last`: `last` held, at
/// t = k·dt (the time step k of the loop would have had). See
/// [`crate::requirement`], "Divergence".
#[inline]
pub fn held_sample(last: &SignalSample, k: usize, dt_s: f64) -> SignalSample {
    SignalSample { t: k as f64 * dt_s, ..*last }
}

/// Extends the recorded samples of a trial that stopped early to `planned`
/// samples with [`held_sample`]s: what the online monitors saw
/// ([`Monitor::hold_to_end`]), for the offline evaluation of a replay.
pub fn hold_to_end(samples: &mut Vec<SignalSample>, planned: usize, dt_s: f64) {
    if let Some(&last) = samples.last() {
        for k in samples.len()..planned {
            samples.push(held_sample(&last, k, dt_s));
        }
    }
}

/// An [`Observer`] that converts every step's [`Sample`] into a
/// [`SignalSample`] with `convert` and pushes it to each monitor, after
/// passing the sample on to `inner` (e.g. [`crate::NoRecord`] or a
/// [`crate::TimeSeries`], or `&mut` one to read it afterwards).
///
/// The final state ([`Observer::record_final`]) is pushed too, so the
/// monitors see K + 1 samples for K steps (build them for
/// `SimConfig::steps() + 1`, as [`TrialMonitors`] does): the samples
/// `peak_abs_error_m` counts. A trial that diverges stops early; its last
/// sample is the state it stopped in, held to the planned end
/// ([`Monitor::hold_to_end`]), so a requirement about later times fails
/// instead of looking at an empty window.
/// `convert` is usually [`Conversion::convert`]; [`TrialMonitors::observer`]
/// builds the whole thing.
///
/// The converted samples are handed to the monitors [`RUN`] at a time
/// ([`Monitor::push_run`]: one dispatch per run, the same margins as one
/// push per sample); the final sample, or dropping the observer, hands over
/// what is pending.
pub struct Monitored<'m, O, F> {
    monitors: &'m mut [Monitor],
    inner: O,
    convert: F,
    /// The step, for the held samples of a trial that stopped early
    /// ([`Monitor::hold_to_end`]).
    dt_s: f64,
    pending: [SignalSample; RUN],
    filled: usize,
}

impl<'m, O: Observer, F: FnMut(&Sample) -> SignalSample> Monitored<'m, O, F> {
    pub fn new(monitors: &'m mut [Monitor], inner: O, convert: F, dt_s: f64) -> Self {
        Self { monitors, inner, convert, dt_s, pending: [SignalSample::default(); RUN], filled: 0 }
    }

    /// The observer the samples are passed on to.
    pub fn inner(&self) -> &O {
        &self.inner
    }
}

impl<O, F> Monitored<'_, O, F> {
    /// Hands the pending samples to the monitors.
    #[inline]
    fn flush(&mut self) {
        if self.filled > 0 {
            for m in self.monitors.iter_mut() {
                m.push_run(&self.pending[..self.filled]);
            }
            self.filled = 0;
        }
    }
}

impl<O, F> Drop for Monitored<'_, O, F> {
    fn drop(&mut self) {
        // A loop always ends with `record_final`, which hands everything
        // over; this keeps a caller that stops early from losing samples.
        self.flush();
    }
}

impl<O: Observer, F: FnMut(&Sample) -> SignalSample> Observer for Monitored<'_, O, F> {
    #[inline]
    fn record(&mut self, sample: &Sample) {
        self.inner.record(sample);
        self.pending[self.filled] = (self.convert)(sample);
        self.filled += 1;
        if self.filled == RUN {
            self.flush();
        }
    }

    fn record_run(&mut self, samples: &[Sample]) {
        self.inner.record_run(samples);
        self.flush();
        for chunk in samples.chunks(RUN) {
            for (out, s) in self.pending.iter_mut().zip(chunk) {
                *out = (self.convert)(s);
            }
            self.filled = chunk.len();
            self.flush();
        }
    }

    fn record_final(&mut self, final_sample: &Sample) {
        self.inner.record_final(final_sample);
        self.flush();
        let s = (self.convert)(final_sample);
        for m in self.monitors.iter_mut() {
            m.push(&s);
            m.hold_to_end(&s, self.dt_s);
        }
    }
}

/// Samples handed to the monitors at a time by [`Monitored`].
pub const RUN: usize = 32;

/// The monitors of a list of requirements for the trials of one
/// configuration: built once (every buffer sized for the configuration's
/// K + 1 samples), then per trial [`TrialMonitors::reset`], fly with
/// [`TrialMonitors::observer`], read [`TrialMonitors::margins`]. Nothing is
/// allocated per trial or per step. For lock-step lanes, one per lane.
#[derive(Debug, Clone)]
pub struct TrialMonitors {
    monitors: Vec<Monitor>,
    conversion: Conversion,
    dt_s: f64,
}

impl TrialMonitors {
    /// Monitors of `formulas` for trials of `config` (its step, its K steps
    /// + the final state, its band as `band`).
    pub fn new<'f>(
        formulas: impl IntoIterator<Item = &'f Formula> + Clone,
        config: &SimConfig,
        band_m: f64,
    ) -> Result<Self, DiscretizeError> {
        let samples = config.steps() as usize + 1;
        let monitors =
            formulas.clone().into_iter().map(|f| Monitor::new(f, config.dt_s(), samples)).collect::<Result<_, _>>()?;
        Ok(Self { monitors, conversion: Conversion::reading(band_m, formulas), dt_s: config.dt_s() })
    }

    /// Ready for the next trial.
    pub fn reset(&mut self) {
        for m in &mut self.monitors {
            m.reset();
        }
    }

    /// The observer that feeds these monitors, passing every sample on to `inner`.
    pub fn observer<O: Observer>(
        &mut self,
        inner: O,
    ) -> Monitored<'_, O, impl FnMut(&Sample) -> SignalSample + use<O>> {
        let conversion = self.conversion;
        Monitored::new(&mut self.monitors, inner, move |s: &Sample| conversion.convert(s), self.dt_s)
    }

    /// ρ(φ, 0) of each requirement, in the order given, over the samples
    /// pushed since the last reset (`None` before any).
    pub fn margins(&mut self) -> impl Iterator<Item = Option<f64>> + '_ {
        self.monitors.iter_mut().map(Monitor::finish)
    }

    pub fn conversion(&self) -> Conversion {
        self.conversion
    }

    pub fn len(&self) -> usize {
        self.monitors.len()
    }

    pub fn is_empty(&self) -> bool {
        self.monitors.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::SplitMixGaussian;
    use crate::requirement::{evaluate, parse, satisfied};
    use crate::wind::{DrydenParams, DrydenTurbulence, GustShape, MeanWind, OneMinusCosineGust, Severity, TrialWind};
    use crate::{
        InitialState, NoRecord, PerfectNavigation, SimConfig, TimeSeries, TrialMetrics, TrialStatus, VehicleParams,
        WindModel, simulate, simulate_lanes_observed,
    };
    use crosswind_core::guidance::{Aogl, Nlgl};
    use crosswind_core::{GuidanceInput, GuidanceLaw, Line, Orbit, OrbitDirection, Path, Vec2};

    type Wind = TrialWind<SplitMixGaussian>;

    const HOLD: &str = "always[10, end] (abs(d) <= 4)";
    const RECOVER: &str = "always (gust > 0.5 -> eventually[0, 15] always[0, 5] (abs(d) <= band))";
    const SATURATION: &str = "always (eventually[0, 2] (abs(u_applied) < u_max))";
    /// Reads every signal (each conjunct's margin can be the smallest).
    const EVERY_SIGNAL: &str = "always (t < 1000 and abs(d) - band < 30 and abs(d_dot) < 30 \
        and abs(u) < 3 * u_max and abs(u_applied) <= u_max and abs(heading_error_deg) < 170 \
        and ground_speed_mps > 10 and airspeed_mps > 20 and wind_speed_mps < 25 and gust < 8)";

    fn line() -> Path {
        Path::Line(Line::new(Vec2::ZERO, 0.4).unwrap())
    }

    fn orbit() -> Path {
        Path::Orbit(Orbit::new(Vec2::ZERO, 200.0, OrbitDirection::Clockwise).unwrap())
    }

    fn gust(onset_s: f64, amplitude_mps: f64, dir_rad: f64, shape: GustShape) -> OneMinusCosineGust {
        OneMinusCosineGust { onset_s, duration_s: 3.0, amplitude_mps, direction: Vec2::from_angle(dir_rad), shape }
    }

    /// A trial's wind: a steady mean, gusts, and turbulence if `seed` is given.
    fn wind(mean_mps: Vec2, gusts: Vec<OneMinusCosineGust>, seed: Option<u64>, dt_s: f64) -> Wind {
        let turbulence = seed.map(|s| {
            let p = DrydenParams::low_altitude(100.0, Severity::Moderate.w20_mps(), 25.0);
            DrydenTurbulence::new(p, dt_s, mean_mps.angle(), SplitMixGaussian::new(s), SplitMixGaussian::new(s + 1))
                .unwrap()
        });
        TrialWind::new(MeanWind::Steady(mean_mps), gusts, turbulence, None)
    }

    /// The K + 1 samples of a recorded trial, with every signal.
    fn recorded(ts: &TimeSeries, band_m: f64) -> Vec<SignalSample> {
        let c = Conversion::all(band_m);
        ts.with_final().map(|s| c.convert(s)).collect()
    }

    /// Flies one trial with monitors of `formulas` and a recorder; returns
    /// the metrics, the online margins and the record.
    fn fly<L: GuidanceLaw>(
        cfg: &SimConfig,
        vehicle: VehicleParams,
        path: &Path,
        law: &mut L,
        wind: &mut Wind,
        init: InitialState,
        formulas: &[Formula],
    ) -> (TrialMetrics, Vec<f64>, TimeSeries) {
        let mut monitors = TrialMonitors::new(formulas, cfg, cfg.band_m()).unwrap();
        let mut ts = TimeSeries::new(1);
        let m = simulate(cfg, vehicle, path, law, wind, init, &mut monitors.observer(&mut ts));
        let margins = monitors.margins().map(Option::unwrap).collect();
        (m, margins, ts)
    }

    #[test]
    fn the_final_sample_is_what_the_next_step_would_record_and_changes_no_metric() {
        let path = line();
        let init = InitialState { position_m: Vec2::new(0.0, 15.0), heading_rad: 0.1 };
        let gusts = vec![gust(3.0, 6.0, 2.0, GustShape::Pulse)];
        let run = |seconds: f64, obs: &mut dyn Observer| {
            let cfg = SimConfig::new(0.01, seconds, 4.0).unwrap();
            let mut w = wind(Vec2::new(3.0, 9.0), gusts.clone(), Some(11), 0.01);
            simulate(&cfg, VehicleParams::paper(), &path, &mut Nlgl::default(), &mut w, init, obs)
        };
        let (mut short, mut long) = (TimeSeries::new(1), TimeSeries::new(1));
        let m = run(4.0, &mut short);
        run(4.5, &mut long);
        assert_eq!(short.samples.len(), 400);
        // Sample 400 of the longer trial: its time, state, wind, gust and command.
        assert_eq!(short.final_sample, Some(long.samples[400]));
        assert_eq!(short.samples[..], long.samples[..400]);
        assert!(long.samples[400].gust_mps > 1.0, "inside the gust");
        assert_eq!(m, run(4.0, &mut NoRecord), "recording the final state changed a metric");
        assert_eq!(m.final_abs_error_m, short.final_sample.unwrap().cross_track_m.abs());
    }

    #[test]
    fn signals_mean_what_the_conversion_says() {
        // Calm air, a 20 m/s² request against the paper's 8.33 m/s² limit,
        // nose 0.3 rad left of a line along +x, inside a pulse gust at t = 1.5 s.
        struct Constant(f64);
        impl GuidanceLaw for Constant {
            fn name(&self) -> &'static str {
                "constant"
            }
            fn command(&mut self, _input: &GuidanceInput<'_>) -> f64 {
                self.0
            }
        }
        let cfg = SimConfig::new(0.01, 2.0, 4.0).unwrap();
        let path = Path::Line(Line::new(Vec2::ZERO, 0.0).unwrap());
        let g = gust(1.0, 2.0, 1.0, GustShape::Pulse);
        let mut w = wind(Vec2::ZERO, vec![g], None, 0.01);
        let mut ts = TimeSeries::new(1);
        let init = InitialState { position_m: Vec2::new(0.0, 1.0), heading_rad: 0.3 };
        simulate(&cfg, VehicleParams::paper(), &path, &mut Constant(20.0), &mut w, init, &mut ts);
        let s = recorded(&ts, 4.0);
        assert_eq!(s.len(), 201);
        let umax = VehicleParams::paper().u_max_mps2();
        assert_eq!((s[0].u, s[0].u_applied, s[0].u_max), (20.0, umax, umax));
        assert!((s[0].heading_error_deg - 0.3f64.to_degrees()).abs() < 1e-12, "{}", s[0].heading_error_deg);
        assert_eq!((s[0].airspeed_mps, s[0].wind_speed_mps, s[0].gust), (25.0, 0.0, 0.0));
        assert!((s[0].ground_speed_mps - 25.0).abs() < 1e-12);
        assert_eq!((s[0].d, s[0].t, s[0].band), (1.0, 0.0, 4.0));
        // d_dot = 25 sin 0.3 at the start.
        assert!((s[0].d_dot - 25.0 * 0.3f64.sin()).abs() < 1e-12);
        // In the gust: at t = 1.5 s, (2/2)(1 − cos(2π·0.5/3)) = 0.5 m/s, all of the wind.
        assert_eq!(s[150].gust, g.speed_mps(1.5));
        assert!((s[150].gust - 0.5).abs() < 1e-12 && (s[150].wind_speed_mps - 0.5).abs() < 1e-12);
        // The heading turns left at u_max/v rad/s: after 2 s, 0.3 + 2·umax/25 rad.
        let last = s[200];
        assert_eq!(last.t, 2.0);
        assert!((last.heading_error_deg - (0.3 + 2.0 * umax / 25.0).to_degrees()).abs() < 1e-9);
        // Wrapped to (−180, 180]: straight back along the path is +180.
        assert_eq!(heading_error_deg(Vec2::new(1.0, 0.0), Vec2::new(-1.0, -0.0)), 180.0);
        assert_eq!(heading_error_deg(Vec2::new(1.0, 0.0), Vec2::new(-1.0, 0.0)), 180.0);
        assert!((heading_error_deg(Vec2::new(0.0, 1.0), Vec2::new(1.0, 0.0)) + 90.0).abs() < 1e-12);
        // A conversion asked for fewer signals leaves the others at 0.
        let f = parse("always (abs(d) <= band)").unwrap();
        let lazy = Conversion::reading(4.0, [&f]).convert(&ts.samples[0]);
        assert_eq!((lazy.d, lazy.heading_error_deg, lazy.ground_speed_mps), (1.0, 0.0, 0.0));
        // Two gusts: the magnitude of their summed velocity.
        let two =
            wind(Vec2::ZERO, vec![g, gust(1.0, 2.0, 1.0 + std::f64::consts::FRAC_PI_2, GustShape::Pulse)], None, 0.01);
        assert!((two.gust_speed_mps(1.5) - 0.5 * 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(crate::ConstantWind::calm().gust_speed_mps(1.5), 0.0);
    }

    #[test]
    fn online_margins_from_the_loop_equal_the_offline_evaluation_of_the_record() {
        let specs = ["always (abs(d) <= band)", HOLD, RECOVER, SATURATION, EVERY_SIGNAL];
        let formulas: Vec<Formula> = specs.iter().map(|s| parse(s).unwrap()).collect();
        // A weaker airframe (r_min = 150 m) saturates while capturing.
        let vehicle = VehicleParams::from_turn_radius(25.0, 150.0).unwrap();
        let cfg = SimConfig::new(0.01, 60.0, 4.0).unwrap();
        let mut seen_recover_finite = false;
        let (mut sat_pass, mut sat_fail, mut band_fail) = (0, 0, 0);
        for trial in 0..12u64 {
            let (path, init) = if trial % 2 == 0 {
                (line(), InitialState { position_m: Vec2::new(0.0, 10.0 + trial as f64), heading_rad: 0.4 })
            } else {
                (orbit(), InitialState { position_m: Vec2::new(230.0, 0.0), heading_rad: -1.5 })
            };
            let shape = if trial % 3 == 0 { GustShape::RampHold } else { GustShape::Pulse };
            let gusts = vec![
                gust(20.0, 2.0 + trial as f64, 1.0 + trial as f64, shape),
                gust(41.0, 5.0, -1.0, GustShape::Pulse),
            ];
            let turbulence = (trial % 4 < 2).then_some(100 + trial);
            let mean = Vec2::from_polar(2.0 + trial as f64, 0.5 * trial as f64);
            let mut w = wind(mean, gusts, turbulence, cfg.dt_s());
            let (m, online, ts) = if trial % 4 == 3 {
                fly(&cfg, vehicle, &path, &mut Aogl::default(), &mut w, init, &formulas)
            } else {
                fly(&cfg, vehicle, &path, &mut Nlgl::default(), &mut w, init, &formulas)
            };
            let samples = recorded(&ts, cfg.band_m());
            assert_eq!(samples.len(), cfg.steps() as usize + 1);
            for ((f, on), spec) in formulas.iter().zip(&online).zip(specs) {
                let off = evaluate(f, cfg.dt_s(), samples.as_slice()).unwrap();
                assert_eq!(on.to_bits(), off.to_bits(), "trial {trial}, {spec}: online {on}, offline {off}");
            }
            assert_eq!(online[0].to_bits(), (cfg.band_m() - m.peak_abs_error_m).to_bits(), "trial {trial}");
            seen_recover_finite |= online[2].is_finite();
            if satisfied(online[3]) {
                sat_pass += 1
            } else {
                sat_fail += 1
            }
            band_fail += !satisfied(online[0]) as u32;
        }
        // Not vacuous: the gusts trigger `recover`, saturation both passes and
        // fails, and trials leave the band.
        assert!(seen_recover_finite);
        assert!(sat_pass > 0 && sat_fail > 0, "{sat_pass} / {sat_fail}");
        assert!(band_fail > 0);
    }

    /// Cheap deterministic numbers in [0, 1) for varied trials.
    fn uniform(state: &mut u64) -> f64 {
        *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A wind that turns to NaN at `from_s` (a non-finite state: divergence
    /// by NaN rather than by distance).
    struct Poisoned {
        inner: Wind,
        from_s: f64,
    }
    impl WindModel for Poisoned {
        fn wind_mps(&mut self, t: f64, p: Vec2) -> Vec2 {
            if t >= self.from_s { Vec2::new(f64::NAN, 0.0) } else { self.inner.wind_mps(t, p) }
        }
        fn reset(&mut self) {
            self.inner.reset()
        }
        fn gust_speed_mps(&self, t: f64) -> f64 {
            self.inner.gust_speed_mps(t)
        }
    }

    #[test]
    fn band_requirement_margin_is_band_minus_peak_for_every_trial() {
        let band = parse("always (abs(d) <= band)").unwrap();
        let (mut outside, mut diverged, mut inside, mut nan) = (0, 0, 0, 0);
        let mut differ = Vec::new();
        let mut rng = 7u64;
        for trial in 0..300u64 {
            let band_m = 2.0 + 4.0 * uniform(&mut rng);
            // Every 7th trial has a divergence limit it can reach.
            let limit = if trial % 7 == 0 { 30.0 } else { 5000.0 };
            let cfg = SimConfig::new(0.01, 20.0, band_m).unwrap().with_divergence_limit(limit).unwrap();
            let mean = Vec2::from_polar(20.0 * uniform(&mut rng), std::f64::consts::TAU * uniform(&mut rng));
            let gusts = vec![gust(
                20.0 * uniform(&mut rng),
                10.0 * uniform(&mut rng),
                6.0 * uniform(&mut rng),
                GustShape::Pulse,
            )];
            let turbulence = (trial % 3 == 0).then_some(1000 + trial);
            let path = if trial % 2 == 0 { line() } else { orbit() };
            let init = match &path {
                Path::Line(_) => {
                    InitialState { position_m: Vec2::new(0.0, 6.0 * uniform(&mut rng) - 3.0), heading_rad: 0.4 }
                }
                _ => InitialState {
                    position_m: Vec2::new(200.0 + 6.0 * uniform(&mut rng) - 3.0, 0.0),
                    heading_rad: -1.57,
                },
            };
            let vehicle = VehicleParams::from_turn_radius(25.0, 60.0 + 200.0 * uniform(&mut rng)).unwrap();
            let mut monitors = TrialMonitors::new([&band], &cfg, band_m).unwrap();
            let inner = wind(mean, gusts, turbulence, 0.01);
            // A NaN wind on a line (on an orbit a NaN position locates at
            // the centre, d = radius: see the report).
            let m = if trial % 50 == 2 {
                let mut w = Poisoned { inner, from_s: 5.0 };
                simulate(&cfg, vehicle, &path, &mut Nlgl::default(), &mut w, init, &mut monitors.observer(NoRecord))
            } else {
                let mut w = inner;
                simulate(&cfg, vehicle, &path, &mut Nlgl::default(), &mut w, init, &mut monitors.observer(NoRecord))
            };
            let rho = monitors.margins().next().unwrap().unwrap();
            assert_eq!(rho.to_bits(), (band_m - m.peak_abs_error_m).to_bits(), "trial {trial}: {rho} vs {m:?}");
            let was_diverged = m.status == TrialStatus::Diverged;
            let violated_today = m.time_outside_band_s > 0.0 || was_diverged;
            if satisfied(rho) == violated_today {
                differ.push(trial);
            }
            outside += (m.time_outside_band_s > 0.0) as u32;
            diverged += was_diverged as u32;
            inside += satisfied(rho) as u32;
            nan += m.peak_abs_error_m.is_infinite() as u32;
        }
        assert!(differ.is_empty(), "verdicts differ from today's violation in trials {differ:?}");
        assert!(outside > 20 && inside > 20 && diverged > 3 && nan > 0, "{outside} {inside} {diverged} {nan}");
    }

    #[test]
    fn an_exit_at_the_final_state_alone_is_a_violation_for_the_monitor_only() {
        // Flying straight 0.01 rad off a line from d = 0: d grows by
        // 25 sin(0.01) m/s and leaves the 4 m band near t = 16 s. A trial
        // that ends at the first step outside has every step sample inside:
        // today's metrics see no violation, but the peak (and the margin)
        // include the final state.
        struct Straight;
        impl GuidanceLaw for Straight {
            fn name(&self) -> &'static str {
                "straight"
            }
            fn command(&mut self, _input: &GuidanceInput<'_>) -> f64 {
                0.0
            }
        }
        let path = Path::Line(Line::new(Vec2::ZERO, 0.0).unwrap());
        let init = InitialState { position_m: Vec2::ZERO, heading_rad: 0.01 };
        let band = parse("always (abs(d) <= band)").unwrap();
        let mut ts = TimeSeries::new(1);
        let long = SimConfig::new(0.01, 30.0, 4.0).unwrap();
        let mut calm = wind(Vec2::ZERO, vec![], None, 0.01);
        simulate(&long, VehicleParams::paper(), &path, &mut Straight, &mut calm, init, &mut ts);
        let first_out = ts.samples.iter().position(|s| s.cross_track_m.abs() > 4.0).unwrap();
        let cfg = SimConfig::new(0.01, first_out as f64 * 0.01, 4.0).unwrap();
        assert_eq!(cfg.steps() as usize, first_out);
        let mut monitors = TrialMonitors::new([&band], &cfg, 4.0).unwrap();
        let m = simulate(
            &cfg,
            VehicleParams::paper(),
            &path,
            &mut Straight,
            &mut calm,
            init,
            &mut monitors.observer(NoRecord),
        );
        let rho = monitors.margins().next().unwrap().unwrap();
        assert_eq!((m.time_outside_band_s, m.status), (0.0, TrialStatus::Ok));
        assert!(m.final_abs_error_m > 4.0);
        assert_eq!(rho.to_bits(), (4.0 - m.peak_abs_error_m).to_bits());
        assert!(!satisfied(rho));
    }

    #[test]
    fn a_trial_has_the_same_margins_alone_and_in_any_lane() {
        let specs = ["always (abs(d) <= band)", HOLD, RECOVER, SATURATION, EVERY_SIGNAL];
        let formulas: Vec<Formula> = specs.iter().map(|s| parse(s).unwrap()).collect();
        // The fourth trial diverges (a 40 m limit, far off and pointing away).
        let cfg = SimConfig::new(0.01, 30.0, 4.0).unwrap().with_divergence_limit(40.0).unwrap();
        let vehicle = VehicleParams::from_turn_radius(25.0, 150.0).unwrap();
        let path = line();
        let trials: [(InitialState, Wind); 4] = std::array::from_fn(|i| {
            let init = if i == 3 {
                InitialState { position_m: Vec2::new(0.0, 35.0), heading_rad: 0.4 + 1.5 }
            } else {
                InitialState { position_m: Vec2::new(0.0, 3.0 * i as f64), heading_rad: 0.4 - 0.2 * i as f64 }
            };
            let gusts = vec![gust(5.0 + i as f64, 6.0, i as f64, GustShape::Pulse)];
            (init, wind(Vec2::from_polar(4.0 * i as f64, 1.0), gusts, (i % 2 == 0).then_some(50 + i as u64), 0.01))
        });
        let alone: Vec<(TrialMetrics, Vec<u64>)> = trials
            .iter()
            .map(|(init, w)| {
                let (m, margins, _) = fly(&cfg, vehicle, &path, &mut Nlgl::default(), &mut w.clone(), *init, &formulas);
                (m, margins.iter().map(|x| x.to_bits()).collect())
            })
            .collect();
        assert_eq!(alone[3].0.status, TrialStatus::Diverged);
        for rotation in 0..4 {
            let order: [usize; 4] = std::array::from_fn(|lane| (lane + rotation) % 4);
            let mut winds = order.map(|i| trials[i].1.clone());
            let initial = order.map(|i| trials[i].0);
            let mut laws = [Nlgl::default(); 4];
            let mut navs = [PerfectNavigation; 4];
            let mut sets: [TrialMonitors; 4] =
                std::array::from_fn(|_| TrialMonitors::new(&formulas, &cfg, 4.0).unwrap());
            let mut observers = sets.each_mut().map(|s| s.observer(NoRecord));
            let metrics = simulate_lanes_observed(
                &cfg,
                vehicle,
                &path,
                &mut laws,
                &mut winds,
                &mut navs,
                &initial,
                &mut observers,
            );
            drop(observers);
            for (lane, &i) in order.iter().enumerate() {
                let margins: Vec<u64> = sets[lane].margins().map(|x| x.unwrap().to_bits()).collect();
                assert_eq!(metrics[lane], alone[i].0, "trial {i} in lane {lane}");
                assert_eq!(margins, alone[i].1, "trial {i} in lane {lane}");
            }
        }
    }
}
