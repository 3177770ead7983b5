//! A group of W trials as structure-of-arrays state, advanced in lock-step
//! by one loop over the lanes whose body is branch-free (selects only), so
//! that LLVM's loop vectoriser turns it into W-wide SIMD.
//!
//! Each lane performs, operation for operation, what `Lane::step` in
//! `simulate.rs` does for a trial on a line with the paper vehicle or its
//! roll-lag plant (`Vehicle::roll_response`, `Vehicle::advance`'s series
//! branch, `MetricsAccumulator::observe`), with
//! every `if` of the scalar loop turned into a select on the lane's mask:
//! a lane that has diverged keeps its state and sums unchanged, as the
//! scalar loop's early return does. Rust never contracts `a·b + c` into an
//! FMA, so the bits of a lane do not depend on W or on the instruction set.

use super::LineTrial;
use crate::metrics::{MetricsAccumulator, TrialMetrics};
use crate::navigation::NavigationError;
use crate::record::{Observer, Sample};
use crate::vehicle::G_MPS2;
use crate::wind::OneMinusCosineGust;
use crosswind_core::{Line, PathGeometry, Vec2, vmath};

/// What a lane law reads at one step of one lane: the truth, or with
/// navigation errors the solution p̂ = p + e_p, v̂ = v_ground + e_v and the
/// line frame of p̂ (as `Lane::command` in `simulate.rs`); the heading, the
/// airspeed and the wind stay the truth.
#[derive(Debug, Clone, Copy)]
pub struct LaneInput {
    pub position_m: Vec2,
    /// Foot of the perpendicular on the line (from `position_m`).
    pub closest_m: Vec2,
    /// The line's origin, direction angle (as given, not wrapped) and unit
    /// tangent.
    pub origin_m: Vec2,
    pub line_angle_rad: f64,
    pub tangent: Vec2,
    /// Along-track coordinate of the vehicle from the origin, m.
    pub along_track_m: f64,
    /// Signed cross-track error, positive left, m.
    pub cross_track_m: f64,
    pub ground_velocity_mps: Vec2,
    /// The wind the law reads as its estimate (`GuidanceInput::wind_estimate_mps`):
    /// the truth, except for a trial whose [`super::WindSeries`] carries an
    /// estimate error. The ground velocity is always the truth's.
    pub wind_mps: Vec2,
    /// Unit vector of the air-relative heading.
    pub heading: Vec2,
    pub airspeed_mps: f64,
    /// The step, s (`GuidanceInput::dt_s`: L1's integrator reads it).
    pub dt_s: f64,
}

/// A guidance law written for the lanes: the unclipped command of one lane,
/// straight-line code (every branch computed and selected) so that the lane
/// loop stays vectorisable, and the same bits as the scalar law.
pub trait LaneLaw: Copy {
    /// What the law carries from one step to the next in each lane (L1's
    /// cross-track integrator; `()` for the memoryless laws). It starts at
    /// `Default` (the scalar law's `reset`), and the group keeps a lane's
    /// new state only while the lane flies: once it has diverged the scalar
    /// loop no longer calls the law, so its state must not matter.
    type State: Copy + Default;

    fn command(&self, state: &mut Self::State, input: &LaneInput) -> f64;

    /// Whether the lane form gives the scalar law's bits on `line` (the
    /// vector field's wrap is exact only up to a bound that the line's angle
    /// enters: `VectorFieldLanes`). The caller checks it before giving the
    /// law the lanes (`crosswind_campaign::lane_path::LanePlan`).
    fn supports_line(&self, line: &Line) -> bool {
        let _ = line;
        true
    }
}

/// The group-wide constants of a line trial.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Setup {
    pub line: Line,
    pub dt_s: f64,
    pub steps: u64,
    pub band_m: f64,
    pub divergence_limit_m: f64,
    pub airspeed_mps: f64,
    pub u_max_mps2: f64,
    /// The roll-lag plant, if the vehicle has one.
    pub roll: Option<RollSetup>,
}

/// The roll-lag plant's constants (`Vehicle::roll_response`): the bank
/// limit (+∞ for none) and the exact lag's weights
/// (`RollDynamics::lag_weights`, computed once; `lag` false for τ = 0).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RollSetup {
    pub bank_limit_rad: f64,
    pub lag: bool,
    pub decay: f64,
    pub mean_weight: f64,
}

impl Setup {
    /// What a lane law reads at position `p` with heading `c` in the true
    /// wind `w`, told the wind `estimate` (`Line::locate`'s arithmetic, the
    /// ground velocity c·v + w): one form for the step and the final sample.
    #[inline(always)]
    fn input(&self, p: Vec2, c: Vec2, w: Vec2, estimate: Vec2) -> LaneInput {
        let (origin, tangent) = (self.line.origin_m(), self.line.tangent());
        let r = p - origin;
        let along = tangent.dot(r);
        LaneInput {
            position_m: p,
            closest_m: origin + tangent * along,
            origin_m: origin,
            line_angle_rad: self.line.angle_rad(),
            tangent,
            along_track_m: along,
            cross_track_m: tangent.cross(r),
            ground_velocity_mps: c * self.airspeed_mps + w,
            wind_mps: estimate,
            heading: c,
            airspeed_mps: self.airspeed_mps,
            dt_s: self.dt_s,
        }
    }
}

/// State and running metrics of W trials, one array per quantity.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Group<'a, S: Copy, const W: usize> {
    // vehicle
    px: [f64; W],
    py: [f64; W],
    hx: [f64; W],
    hy: [f64; W],
    /// ψ, rad, unwrapped (`VehicleState::heading_rad`): only observers read it.
    psi: [f64; W],
    /// Bank φ, rad (the roll-lag plant's state; starts level).
    bank: [f64; W],
    // wind: the mean and one optional 1 − cos gust per lane
    wx: [f64; W],
    wy: [f64; W],
    has_gust: [bool; W],
    gust_onset_s: [f64; W],
    gust_duration_s: [f64; W],
    gust_amplitude_mps: [f64; W],
    gust_dx: [f64; W],
    gust_dy: [f64; W],
    gust_ramp: [bool; W],
    any_gust: bool,
    /// The gusts themselves, for the final sample (one lane at a time).
    gusts: [Option<OneMinusCosineGust>; W],
    // Dryden turbulence: one precomputed series per lane (empty for none),
    // or a `WindSeries`' true wind (below)
    turbulence: [&'a [Vec2]; W],
    has_turbulence: [bool; W],
    any_turbulence: bool,
    // A lane with a `WindSeries` flies its true wind as the turbulence
    // above on a mean of −0 (the exact identity of IEEE addition: −0 + x is
    // x for every x, ±0 included), with no gust of its own, so the lane
    // loop computes the wind as it does for every lane. What the law is
    // told (empty: the truth) and the gust signal (for observers; empty: 0)
    // are series too.
    estimate: [&'a [Vec2]; W],
    has_estimate: [bool; W],
    any_estimate: bool,
    has_series: [bool; W],
    series_gust: [&'a [f64]; W],
    // navigation errors: one precomputed series per lane (empty for none)
    navigation: [&'a [NavigationError]; W],
    has_navigation: [bool; W],
    // still flying (not diverged)
    active: [bool; W],
    // the law's state per lane (`LaneLaw::State`)
    law_state: [S; W],
    // metrics (counts as f64: exact below 2⁵³ steps)
    steps: [f64; W],
    peak: [f64; W],
    sum_d2: [f64; W],
    sum_abs_d: [f64; W],
    outside_steps: [f64; W],
    exits: [f64; W],
    /// Time of the first exit, s; negative while there is none.
    first_exit_s: [f64; W],
    was_outside: [bool; W],
    ever_inside: [bool; W],
    settle_time_s: [f64; W],
    sum_u2: [f64; W],
    sum_abs_u: [f64; W],
    saturated_steps: [f64; W],
    // what the last step computed, for the observers (`step::<_, true>`)
    seen_alive: [bool; W],
    seen_d: [f64; W],
    seen_wx: [f64; W],
    seen_wy: [f64; W],
    seen_u_raw: [f64; W],
    seen_u: [f64; W],
}

// The lane loops index a dozen arrays by one `i`: the form LLVM's loop
// vectoriser sees as one loop over the lanes.
#[allow(clippy::needless_range_loop)]
impl<'a, S: Copy + Default, const W: usize> Group<'a, S, W> {
    #[inline(always)]
    pub fn new(trials: &[LineTrial<'a>; W]) -> Self {
        // The heading's unit vector as `Vehicle::new` makes it (libm, once
        // per trial: not in the loop).
        let heading: [Vec2; W] = std::array::from_fn(|i| Vec2::from_angle(trials[i].initial.heading_rad));
        // A lane with a wind series: its true wind in the turbulence slot on
        // a −0 mean, no gust of its own (see the fields).
        let series: [Option<&'a super::WindSeries>; W] = std::array::from_fn(|i| trials[i].wind_series);
        let has_series: [bool; W] = std::array::from_fn(|i| series[i].is_some());
        let own_gust: [Option<OneMinusCosineGust>; W] =
            std::array::from_fn(|i| if has_series[i] { None } else { trials[i].gust });
        let gust = |f: &dyn Fn(&OneMinusCosineGust) -> f64| -> [f64; W] {
            std::array::from_fn(|i| own_gust[i].as_ref().map_or(0.0, f))
        };
        let has_gust = std::array::from_fn(|i| own_gust[i].is_some());
        let turbulence: [Option<&'a [Vec2]>; W] =
            std::array::from_fn(|i| series[i].map_or(trials[i].turbulence, |s| Some(s.wind_mps())));
        let has_turbulence = std::array::from_fn(|i| turbulence[i].is_some());
        let estimate: [&'a [Vec2]; W] = std::array::from_fn(|i| series[i].map_or(&[][..], |s| s.estimate_mps()));
        let has_estimate = std::array::from_fn(|i| !estimate[i].is_empty());
        let mean = |i: usize| if has_series[i] { Vec2::new(-0.0, -0.0) } else { trials[i].wind_mps };
        Self {
            px: std::array::from_fn(|i| trials[i].initial.position_m.x),
            py: std::array::from_fn(|i| trials[i].initial.position_m.y),
            hx: std::array::from_fn(|i| heading[i].x),
            hy: std::array::from_fn(|i| heading[i].y),
            psi: std::array::from_fn(|i| trials[i].initial.heading_rad),
            bank: [0.0; W],
            wx: std::array::from_fn(|i| mean(i).x),
            wy: std::array::from_fn(|i| mean(i).y),
            has_gust,
            gust_onset_s: gust(&|g| g.onset_s),
            gust_duration_s: gust(&|g| g.duration_s),
            gust_amplitude_mps: gust(&|g| g.amplitude_mps),
            gust_dx: gust(&|g| g.direction.x),
            gust_dy: gust(&|g| g.direction.y),
            gust_ramp: std::array::from_fn(|i| {
                own_gust[i].is_some_and(|g| g.shape == crate::wind::GustShape::RampHold)
            }),
            any_gust: has_gust.iter().any(|&g| g),
            gusts: own_gust,
            turbulence: std::array::from_fn(|i| turbulence[i].unwrap_or(&[])),
            has_turbulence,
            any_turbulence: has_turbulence.iter().any(|&t| t),
            estimate,
            has_estimate,
            any_estimate: has_estimate.iter().any(|&e| e),
            has_series,
            series_gust: std::array::from_fn(|i| series[i].map_or(&[][..], |s| s.gust_mps())),
            navigation: std::array::from_fn(|i| trials[i].navigation.unwrap_or(&[])),
            has_navigation: std::array::from_fn(|i| trials[i].navigation.is_some()),
            active: [true; W],
            law_state: [S::default(); W],
            steps: [0.0; W],
            peak: [0.0; W],
            sum_d2: [0.0; W],
            sum_abs_d: [0.0; W],
            outside_steps: [0.0; W],
            exits: [0.0; W],
            first_exit_s: [-1.0; W],
            was_outside: [false; W],
            ever_inside: [false; W],
            settle_time_s: [0.0; W],
            sum_u2: [0.0; W],
            sum_abs_u: [0.0; W],
            saturated_steps: [0.0; W],
            seen_alive: [false; W],
            seen_d: [0.0; W],
            seen_wx: [0.0; W],
            seen_wy: [0.0; W],
            seen_u_raw: [0.0; W],
            seen_u: [0.0; W],
        }
    }

    /// Each lane's gust speed at `t` (`OneMinusCosineGust::speed_mps`, its
    /// branches as selects, the cosine from vmath); 0 for lanes without one.
    /// The cosine (and its division) is computed only at steps where some
    /// lane is inside its gust's rise or pulse: elsewhere every select
    /// discards it, so skipping it changes no bit. The runner groups trials
    /// by gust onset (`crosswind_campaign::lane_path`), so that a group's
    /// windows overlap and most steps skip it.
    #[inline(always)]
    // `!(a < b)` on purpose: the exact negations of the selects' conditions, NaN included.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn gust_speed(&self, t: f64) -> [f64; W] {
        let mut shaping = false;
        for i in 0..W {
            let tau = t - self.gust_onset_s[i];
            let dur = self.gust_duration_s[i];
            // The negations of the selects' conditions below (NaN-exact).
            let inside = if self.gust_ramp[i] { !(tau >= dur) } else { !(tau > dur) };
            shaping |= !(tau < 0.0) & inside & !(dur <= 0.0) & !(self.gust_amplitude_mps[i] == 0.0);
        }
        let mut cos = [0.0; W];
        if shaping {
            let mut arg = [0.0; W];
            for i in 0..W {
                let tau = t - self.gust_onset_s[i];
                let dur = self.gust_duration_s[i];
                // Clamped to [0, T] so that the cosine never sees a huge argument;
                // the clamp changes only values the selects below discard.
                let x = tau.max(0.0).min(dur);
                let k = if self.gust_ramp[i] { std::f64::consts::PI } else { std::f64::consts::TAU };
                arg[i] = k * x / dur;
            }
            cos = vmath::cos_lanes(arg);
        }
        let mut out = [0.0; W];
        for i in 0..W {
            let tau = t - self.gust_onset_s[i];
            let (dur, amp) = (self.gust_duration_s[i], self.gust_amplitude_mps[i]);
            let shaped = 0.5 * amp * (1.0 - cos[i]);
            let pulse = if tau > dur || dur <= 0.0 { 0.0 } else { shaped };
            let ramp = if tau >= dur || dur <= 0.0 { amp } else { shaped };
            let v = if self.gust_ramp[i] { ramp } else { pulse };
            out[i] = if tau < 0.0 || amp == 0.0 { 0.0 } else { v };
        }
        out
    }

    /// Each lane's turbulence at step `k` (0 for lanes without): a scalar
    /// gather from the series, outside the lane loop, so that the loop
    /// reads two arrays.
    #[inline(always)]
    fn turbulence_at(&self, k: u64) -> ([f64; W], [f64; W]) {
        let (mut x, mut y) = ([0.0; W], [0.0; W]);
        if self.any_turbulence {
            for i in 0..W {
                if self.has_turbulence[i] {
                    let v = self.turbulence[i][k as usize];
                    (x[i], y[i]) = (v.x, v.y);
                }
            }
        }
        (x, y)
    }

    /// What each lane's law is told at step `k` where it is not the truth
    /// (a `WindSeries`' estimate; 0 for the other lanes, which the select
    /// in the lane loop discards): a scalar gather, as [`Self::turbulence_at`].
    #[inline(always)]
    fn estimate_at(&self, k: u64) -> ([f64; W], [f64; W]) {
        let (mut x, mut y) = ([0.0; W], [0.0; W]);
        if self.any_estimate {
            for i in 0..W {
                if self.has_estimate[i] {
                    let v = self.estimate[i][k as usize];
                    (x[i], y[i]) = (v.x, v.y);
                }
            }
        }
        (x, y)
    }

    /// Lane `i`'s gust signal at step `k` given its own gust's speed `own`
    /// (`WindModel::gust_speed_mps`: one gust's |speed|, or a series').
    #[inline(always)]
    fn gust_signal(&self, i: usize, k: usize, own: f64) -> f64 {
        if self.has_series[i] { self.series_gust[i].get(k).copied().unwrap_or(0.0) } else { own.abs() }
    }

    /// Each lane's navigation errors at step `k` (position x, y, velocity
    /// x, y; 0 for lanes without): a scalar gather as [`Self::turbulence_at`].
    #[inline(always)]
    fn navigation_at(&self, k: u64) -> [[f64; W]; 4] {
        let mut e = [[0.0; W]; 4];
        for i in 0..W {
            if self.has_navigation[i] {
                let n = self.navigation[i][k as usize];
                (e[0][i], e[1][i], e[2][i], e[3][i]) =
                    (n.position_m.x, n.position_m.y, n.velocity_mps.x, n.velocity_mps.y);
            }
        }
        e
    }

    /// What lane `i`'s law reads at `p`, `c` in the wind `w`, told the wind
    /// `estimate`, given its navigation errors `e` (`[ep_x, ep_y, ev_x, ev_y]`): `Lane::command`
    /// in `simulate.rs` with `NavigationNoise::measure` — the line frame of
    /// p + e_p (`Line::locate`, as [`Setup::input`]) and the ground velocity
    /// (c·v + w) + e_v, in that order; the truth, selected, for a lane
    /// without errors (not p + 0, which would turn a −0 into +0).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn navigated(&self, i: usize, s: &Setup, p: Vec2, c: Vec2, w: Vec2, estimate: Vec2, e: [f64; 4]) -> LaneInput {
        let nav = self.has_navigation[i];
        let measured = p + Vec2::new(e[0], e[1]);
        let x = s.input(if nav { measured } else { p }, c, w, estimate);
        let vg = x.ground_velocity_mps;
        let measured_vg = vg + Vec2::new(e[2], e[3]);
        LaneInput { ground_velocity_mps: if nav { measured_vg } else { vg }, ..x }
    }

    /// Step `k` of every lane (a diverged lane is left as it is); with
    /// `RECORD`, what each lane's observer is to see of the step goes to
    /// `seen` (`Lane::step` in `simulate.rs` records it at once; the group
    /// hands it over a chunk of steps at a time, [`fly`]). `ROLL`: the
    /// vehicle has the roll-lag plant (`s.roll` is `Some`). `NAV`: some lane
    /// has navigation errors (the law's input is then [`Self::navigated`];
    /// the divergence test, the metrics and the observers keep the truth's d).
    ///
    /// Without it, one lane loop. With it, the step's mean bank needs a
    /// tangent, whose huge-argument branch (`vmath::tan_lanes`) would stop
    /// the loop from vectorising, so the step is two loops around one
    /// `tan_lanes`: up to the bank (wind, command, metrics, the bank's
    /// lag), then the arc.
    #[inline(always)]
    fn step<L: LaneLaw<State = S>, const RECORD: bool, const ROLL: bool, const NAV: bool>(
        &mut self,
        k: u64,
        s: &Setup,
        law: &L,
        seen: &mut SeenLanes<W>,
    ) {
        let dt = s.dt_s;
        let t = k as f64 * dt;
        let gust = if self.any_gust { self.gust_speed(t) } else { [0.0; W] };
        let (tx, ty) = self.turbulence_at(k);
        let (ex, ey) = self.estimate_at(k);
        let nav = if NAV { self.navigation_at(k) } else { [[0.0; W]; 4] };
        let umax = s.u_max_mps2;
        let roll =
            s.roll.unwrap_or(RollSetup { bank_limit_rad: f64::INFINITY, lag: false, decay: 0.0, mean_weight: 0.0 });
        if RECORD {
            // The state at the start of the step.
            (seen.px, seen.py, seen.hx, seen.hy, seen.psi) = (self.px, self.py, self.hx, self.hy, self.psi);
            seen.gust = std::array::from_fn(|i| self.gust_signal(i, k as usize, gust[i]));
        }
        // What the second loop reads (ROLL only): the wind, the mean bank, alive.
        let mut wx = [0.0; W];
        let mut wy = [0.0; W];
        let mut mean_bank = [0.0; W];
        let mut alive_now = [false; W];
        for i in 0..W {
            let p = Vec2::new(self.px[i], self.py[i]);
            let c = Vec2::new(self.hx[i], self.hy[i]);
            // `TrialWind::wind_mps`: the mean, then the gust, then the
            // turbulence (`SteadyWithGusts` with one gust, `ConstantWind`
            // without either; a series' wind on −0); the law is told the
            // estimate (`TrialWind::estimate_mps`).
            let w = self.wind(i, gust[i], tx[i], ty[i]);
            let estimate = if self.has_estimate[i] { Vec2::new(ex[i], ey[i]) } else { w };
            let input = s.input(p, c, w, estimate);
            let d = input.cross_track_m;
            let input = if NAV {
                self.navigated(i, s, p, c, w, estimate, [nav[0][i], nav[1][i], nav[2][i], nav[3][i]])
            } else {
                input
            };
            let alive = self.active[i] & (d.abs() <= s.divergence_limit_m);
            let mut state = self.law_state[i];
            let u_raw = law.command(&mut state, &input);
            self.law_state[i] = if alive { state } else { self.law_state[i] };
            let u = u_raw.max(-umax).min(umax);
            let saturated = u_raw.abs() > umax;
            self.observe(i, alive, s, t, d, u, saturated);
            if RECORD {
                // What the step computed, in the group's own arrays (stores
                // through `seen` here kept LLVM from vectorising the loop).
                self.seen_alive[i] = alive;
                self.seen_d[i] = d;
                self.seen_wx[i] = w.x;
                self.seen_wy[i] = w.y;
                self.seen_u_raw[i] = u_raw;
                self.seen_u[i] = u;
            }
            if ROLL {
                // `Vehicle::roll_response`: the bank command, clamped, and
                // the exact lag over the step; the tangent in the next loop.
                let phi_c = vmath::atan(u / G_MPS2).max(-roll.bank_limit_rad).min(roll.bank_limit_rad);
                let phi0 = self.bank[i];
                let lagged = phi_c + (phi0 - phi_c) * roll.decay;
                let lagged_mean = phi_c + (phi0 - phi_c) * roll.mean_weight;
                let phi1 = if roll.lag { lagged } else { phi_c };
                mean_bank[i] = if roll.lag { lagged_mean } else { phi_c };
                self.bank[i] = if alive { phi1 } else { phi0 };
                (wx[i], wy[i]) = (w.x, w.y);
                alive_now[i] = alive;
            } else {
                self.advance::<RECORD>(i, alive, s, p, c, w, u);
            }
        }
        if ROLL {
            let tan = vmath::tan_lanes(mean_bank);
            for i in 0..W {
                let p = Vec2::new(self.px[i], self.py[i]);
                let c = Vec2::new(self.hx[i], self.hy[i]);
                self.advance::<RECORD>(i, alive_now[i], s, p, c, Vec2::new(wx[i], wy[i]), G_MPS2 * tan[i]);
            }
        }
        if RECORD {
            (seen.alive, seen.d, seen.wx, seen.wy, seen.u_raw, seen.u) =
                (self.seen_alive, self.seen_d, self.seen_wx, self.seen_wy, self.seen_u_raw, self.seen_u);
        }
    }

    /// Lane `i`'s wind with gust speed `gust` and turbulence (`tx`, `ty`):
    /// `TrialWind::wind_mps`'s additions in its order, each selected.
    #[inline(always)]
    fn wind(&self, i: usize, gust: f64, tx: f64, ty: f64) -> Vec2 {
        let mean = Vec2::new(self.wx[i], self.wy[i]);
        let gusty = mean + Vec2::new(self.gust_dx[i], self.gust_dy[i]) * gust;
        let w = if self.has_gust[i] { gusty } else { mean };
        let turbulent = w + Vec2::new(tx, ty);
        if self.has_turbulence[i] { turbulent } else { w }
    }

    /// `MetricsAccumulator::observe` of lane `i`, selected on `alive`
    /// (the clipped command `u`, as the scalar loop's metrics and `Sample`:
    /// not the roll plant's applied one).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn observe(&mut self, i: usize, alive: bool, s: &Setup, t: f64, d: f64, u: f64, saturated: bool) {
        let a = d.abs();
        let outside = a > s.band_m;
        let exit = outside & !self.was_outside[i] & (self.steps[i] > 0.0) & self.ever_inside[i];
        let sel = |new: f64, old: f64| if alive { new } else { old };
        self.peak[i] = sel(self.peak[i].max(a), self.peak[i]);
        self.sum_d2[i] = sel(self.sum_d2[i] + d * d, self.sum_d2[i]);
        self.sum_abs_d[i] = sel(self.sum_abs_d[i] + a, self.sum_abs_d[i]);
        let count = |flag: bool, n: f64| if alive & flag { n + 1.0 } else { n };
        self.outside_steps[i] = count(outside, self.outside_steps[i]);
        self.exits[i] = count(exit, self.exits[i]);
        let first_missing = self.first_exit_s[i] < 0.0;
        self.first_exit_s[i] = if alive & exit & first_missing { t } else { self.first_exit_s[i] };
        self.settle_time_s[i] = if alive & outside { t + s.dt_s } else { self.settle_time_s[i] };
        self.ever_inside[i] |= alive & !outside;
        self.was_outside[i] = if alive { outside } else { self.was_outside[i] };
        self.sum_u2[i] = sel(self.sum_u2[i] + u * u, self.sum_u2[i]);
        self.sum_abs_u[i] = sel(self.sum_abs_u[i] + u.abs(), self.sum_abs_u[i]);
        self.saturated_steps[i] = count(saturated, self.saturated_steps[i]);
        self.steps[i] = sel(self.steps[i] + 1.0, self.steps[i]);
    }

    /// `Vehicle::advance` of lane `i` from `p`, `c` with the applied command
    /// `u` and the wind `w`, selected on `alive`; its series branch (the
    /// group is built only when |h| ≤ (largest applied u)·dt/v < 0.1, where
    /// the scalar takes it every step: `LineLanes::new`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn advance<const RECORD: bool>(&mut self, i: usize, alive: bool, s: &Setup, p: Vec2, c: Vec2, w: Vec2, u: f64) {
        let (dt, v) = (s.dt_s, s.airspeed_mps);
        let h = u * (dt / v);
        let (sinc, versc, cos_h, sin_h) = crate::vehicle::arc_series(h);
        let cp = c.perp();
        let p1 = p + ((c * sinc + cp * versc) * (v * dt) + w * dt);
        let rotated = c * cos_h + cp * sin_h;
        let kn = 0.5 * (3.0 - rotated.norm_squared());
        let c1 = rotated * kn;
        let sel = |new: f64, old: f64| if alive { new } else { old };
        self.px[i] = sel(p1.x, p.x);
        self.py[i] = sel(p1.y, p.y);
        self.hx[i] = sel(c1.x, c.x);
        self.hy[i] = sel(c1.y, c.y);
        if RECORD {
            // Only observers read ψ (`Sample::heading_rad`).
            let psi = self.psi[i];
            self.psi[i] = sel(psi + h, psi);
        }
        self.active[i] = alive;
    }

    /// Hands each lane's observer its final state, as `Lane::record_final`
    /// does: the state the lane stopped in, at t = (steps flown)·dt, with
    /// the wind and the law's command there; nothing is advanced. One lane
    /// at a time, with the scalar gust (the same bits as the lanes'
    /// `gust_speed`, which `OneMinusCosineGust::speed_mps` is written as).
    fn record_final<L: LaneLaw<State = S>, O: Observer>(&self, s: &Setup, law: &L, observers: &mut [O; W]) {
        let tangent = s.line.tangent();
        for i in 0..W {
            if !observers[i].enabled() {
                continue;
            }
            let t = self.steps[i] * s.dt_s;
            let p = Vec2::new(self.px[i], self.py[i]);
            let c = Vec2::new(self.hx[i], self.hy[i]);
            let n = self.steps[i] as usize;
            let gust = self.gusts[i].map_or(0.0, |g| g.speed_mps(t));
            // The final state's turbulence sample (the series has it: K + 1 samples).
            let turb = if self.has_turbulence[i] { self.turbulence[i][n] } else { Vec2::ZERO };
            let w = self.wind(i, gust, turb.x, turb.y);
            // The estimate's call here is the scalar loop's next one (`WindSeries`).
            let estimate = if self.has_estimate[i] { self.estimate[i][n] } else { w };
            let gust = self.gust_signal(i, n, gust);
            let input = s.input(p, c, w, estimate);
            let (vg, d) = (input.ground_velocity_mps, input.cross_track_m);
            // The law reads the final measurement (the scalar loop's one more
            // `measure`: index = steps flown); the sample keeps the truth.
            let input = match self.navigation[i].get(self.steps[i] as usize) {
                Some(e) if self.has_navigation[i] => {
                    let e = [e.position_m.x, e.position_m.y, e.velocity_mps.x, e.velocity_mps.y];
                    self.navigated(i, s, p, c, w, estimate, e)
                }
                _ => input,
            };
            // The lane's state as the last step left it; the copy is dropped
            // (the scalar loop's extra call changes no result either).
            let mut state = self.law_state[i];
            let u_raw = law.command(&mut state, &input);
            let u = u_raw.max(-s.u_max_mps2).min(s.u_max_mps2);
            let seen = Seen { alive: true, p, c, psi: self.psi[i], d, w, vg, u_raw, u, gust };
            observers[i].record_final(&seen.sample(t, s, tangent));
        }
    }

    /// True while some lane is still flying.
    #[inline(always)]
    fn any_active(&self) -> bool {
        self.active.iter().fold(false, |acc, &a| acc | a)
    }

    /// Closes every lane as `Lane::finish` does.
    fn finish(&self, s: &Setup) -> [TrialMetrics; W] {
        std::array::from_fn(|i| {
            let final_d = s.line.locate(Vec2::new(self.px[i], self.py[i])).cross_track_m;
            let diverged = !self.active[i] || !final_d.is_finite() || final_d.abs() > s.divergence_limit_m;
            let acc = MetricsAccumulator {
                band_m: s.band_m,
                dt_s: s.dt_s,
                steps: self.steps[i] as u64,
                peak: self.peak[i],
                sum_d2: self.sum_d2[i],
                sum_abs_d: self.sum_abs_d[i],
                outside_steps: self.outside_steps[i] as u64,
                exits: self.exits[i] as u32,
                first_exit_s: (self.first_exit_s[i] >= 0.0).then_some(self.first_exit_s[i]),
                was_outside: self.was_outside[i],
                ever_inside: self.ever_inside[i],
                settle_time_s: self.settle_time_s[i],
                sum_u2: self.sum_u2[i],
                sum_abs_u: self.sum_abs_u[i],
                saturated_steps: self.saturated_steps[i] as u64,
            };
            acc.finish(final_d, diverged)
        })
    }
}

/// What the observers see of every lane at one step, one array per field.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SeenLanes<const W: usize> {
    alive: [bool; W],
    px: [f64; W],
    py: [f64; W],
    hx: [f64; W],
    hy: [f64; W],
    psi: [f64; W],
    d: [f64; W],
    wx: [f64; W],
    wy: [f64; W],
    u_raw: [f64; W],
    u: [f64; W],
    gust: [f64; W],
}

impl<const W: usize> SeenLanes<W> {
    const EMPTY: Self = Self {
        alive: [false; W],
        px: [0.0; W],
        py: [0.0; W],
        hx: [0.0; W],
        hy: [0.0; W],
        psi: [0.0; W],
        d: [0.0; W],
        wx: [0.0; W],
        wy: [0.0; W],
        u_raw: [0.0; W],
        u: [0.0; W],
        gust: [0.0; W],
    };

    /// Lane i, its ground velocity recomputed as the step computed it.
    #[inline(always)]
    fn lane(&self, i: usize, airspeed_mps: f64) -> Seen {
        let c = Vec2::new(self.hx[i], self.hy[i]);
        let w = Vec2::new(self.wx[i], self.wy[i]);
        Seen {
            alive: self.alive[i],
            p: Vec2::new(self.px[i], self.py[i]),
            c,
            psi: self.psi[i],
            d: self.d[i],
            w,
            vg: c * airspeed_mps + w,
            u_raw: self.u_raw[i],
            u: self.u[i],
            gust: self.gust[i],
        }
    }
}

/// Steps a group records before handing the samples over, lane by lane:
/// each lane's monitors then work through a run of samples while their
/// buffers are in cache, instead of sixteen lanes' monitors taking turns at
/// every step (measured: README, Performance).
const CHUNK: usize = 32;

/// One lane's state at the start of a step and what the step computed from
/// it: what its observer sees.
#[derive(Debug, Clone, Copy, Default)]
struct Seen {
    alive: bool,
    p: Vec2,
    c: Vec2,
    psi: f64,
    d: f64,
    w: Vec2,
    vg: Vec2,
    u_raw: f64,
    u: f64,
    /// The gust signal (`WindModel::gust_speed_mps`: one gust's |speed|, 0 without one).
    gust: f64,
}

impl Seen {
    /// `Lane::sample` in `simulate.rs` on a line: leg 0, not on a loiter;
    /// the gust signal as `WindModel::gust_speed_mps` gives it.
    #[inline(always)]
    fn sample(&self, t: f64, s: &Setup, tangent: Vec2) -> Sample {
        Sample {
            time_s: t,
            position_m: self.p,
            heading_rad: self.psi,
            cross_track_m: self.d,
            cross_track_rate_mps: tangent.cross(self.vg),
            command_mps2: self.u,
            wind_mps: self.w,
            command_unclipped_mps2: self.u_raw,
            u_max_mps2: s.u_max_mps2,
            heading: self.c,
            path_tangent: tangent,
            airspeed_mps: s.airspeed_mps,
            ground_velocity_mps: self.vg,
            gust_mps: self.gust,
            leg: 0,
            on_loiter: false,
        }
    }
}

/// Flies W trials to the end (or until every lane has diverged), lane i
/// observed by `observers[i]`. Inlined into each instruction-set entry
/// point of `dispatch.rs`, so the lane loop is compiled with that
/// function's target features.
#[inline(always)]
pub(crate) fn fly<L: LaneLaw, O: Observer, const W: usize>(
    s: &Setup,
    law: &L,
    trials: &[LineTrial<'_>; W],
    observers: &mut [O; W],
) -> [TrialMetrics; W] {
    // Without navigation errors the lane loop is the one it was (no second
    // frame, no selects).
    let nav = trials.iter().any(|t| t.navigation.is_some());
    match (s.roll.is_some(), nav) {
        (true, true) => fly_with::<L, O, W, true, true>(s, law, trials, observers),
        (true, false) => fly_with::<L, O, W, true, false>(s, law, trials, observers),
        (false, true) => fly_with::<L, O, W, false, true>(s, law, trials, observers),
        (false, false) => fly_with::<L, O, W, false, false>(s, law, trials, observers),
    }
}

/// [`fly`] with the roll-lag plant (`ROLL`) or without, decided per
/// campaign, and with navigation errors in some lane (`NAV`) or none.
#[inline(always)]
fn fly_with<L: LaneLaw, O: Observer, const W: usize, const ROLL: bool, const NAV: bool>(
    s: &Setup,
    law: &L,
    trials: &[LineTrial<'_>; W],
    observers: &mut [O; W],
) -> [TrialMetrics; W] {
    let mut g = Group::<L::State, W>::new(trials);
    if !observers.iter().any(|o| o.enabled()) {
        // `NoRecord`: no sample is kept (the branch is decided at compile time).
        let mut unused = SeenLanes::EMPTY;
        for k in 0..s.steps {
            g.step::<L, false, ROLL, NAV>(k, s, law, &mut unused);
            if !g.any_active() {
                break;
            }
        }
        return g.finish(s);
    }
    let tangent = s.line.tangent();
    let mut seen = [SeenLanes::EMPTY; CHUNK];
    let mut k = 0;
    'flight: while k < s.steps {
        let first = k;
        let mut n = 0;
        let mut flying = true;
        while n < CHUNK && k < s.steps && flying {
            g.step::<L, true, ROLL, NAV>(k, s, law, &mut seen[n]);
            n += 1;
            k += 1;
            flying = g.any_active();
        }
        // A lane that diverged stays diverged: its samples are a prefix of the chunk.
        let mut run = [seen[0].lane(0, s.airspeed_mps).sample(0.0, s, tangent); CHUNK];
        for (i, observer) in observers.iter_mut().enumerate() {
            let mut m = 0;
            for (j, step) in seen[..n].iter().enumerate() {
                let lane = step.lane(i, s.airspeed_mps);
                if lane.alive {
                    run[m] = lane.sample((first + j as u64) as f64 * s.dt_s, s, tangent);
                    m += 1;
                }
            }
            observer.record_run(&run[..m]);
        }
        if !flying {
            break 'flight;
        }
    }
    g.record_final(s, law, observers);
    g.finish(s)
}
