//! Feeding monitors from the step loop, as an [`Observer`].

use super::online::Monitor;
use super::signal::SignalSample;
use crate::record::{Observer, Sample};

/// An [`Observer`] that converts every step's [`Sample`] into a
/// [`SignalSample`] with `convert` and pushes it to each monitor, after
/// passing the sample on to `inner` (e.g. [`crate::NoRecord`] or a
/// [`crate::TimeSeries`]).
///
/// The conversion is the caller's: a `Sample` does not carry every signal
/// (the gust speed, the unsaturated command and the band are the campaign's
/// to supply). The step loop records the K step samples k = 0 … K − 1
/// (`SimConfig::steps`), not the final state, so the monitors are built for
/// K samples; a trial that diverges stops early and `Monitor::finish`
/// truncates there.
pub struct Monitored<'m, O, F> {
    pub monitors: &'m mut [Monitor],
    pub inner: O,
    pub convert: F,
}

impl<O: Observer, F: FnMut(&Sample) -> SignalSample> Observer for Monitored<'_, O, F> {
    #[inline]
    fn record(&mut self, sample: &Sample) {
        self.inner.record(sample);
        let s = (self.convert)(sample);
        for m in self.monitors.iter_mut() {
            m.push(&s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::requirement::{evaluate, parse};
    use crate::{ConstantWind, InitialState, SimConfig, TimeSeries, VehicleParams, simulate};
    use crosswind_core::guidance::Nlgl;
    use crosswind_core::{Line, Path, Vec2};

    fn convert(band_m: f64) -> impl FnMut(&Sample) -> SignalSample {
        move |s| SignalSample {
            t: s.time_s,
            d: s.cross_track_m,
            d_dot: s.cross_track_rate_mps,
            u_applied: s.command_mps2,
            wind_speed_mps: s.wind_mps.norm(),
            band: band_m,
            ..Default::default()
        }
    }

    #[test]
    fn monitors_fed_from_the_loop_equal_the_offline_replay_of_its_record() {
        let cfg = SimConfig::new(0.01, 30.0, 1.0).unwrap();
        let path = Path::Line(Line::new(Vec2::ZERO, 0.0).unwrap());
        let init = InitialState { position_m: Vec2::new(0.0, 12.0), heading_rad: 0.3 };
        let specs = [
            "always (abs(d) <= band)",
            "always[10, end] (abs(d) <= band)",
            "eventually[0, 20] always (abs(d) <= band)",
            "always (eventually[0, 2] (abs(d_dot) < 0.5))",
        ];
        let formulas: Vec<_> = specs.iter().map(|s| parse(s).unwrap()).collect();
        let k = cfg.steps() as usize;
        let mut monitors: Vec<Monitor> = formulas.iter().map(|f| Monitor::new(f, cfg.dt_s(), k).unwrap()).collect();
        let mut obs = Monitored { monitors: &mut monitors, inner: TimeSeries::new(1), convert: convert(cfg.band_m()) };
        let mut wind = ConstantWind::towards(5.0, 1.2);
        let m = simulate(&cfg, VehicleParams::paper(), &path, &mut Nlgl::default(), &mut wind, init, &mut obs);
        let recorded: Vec<SignalSample> = obs.inner.samples.iter().map(convert(cfg.band_m())).collect();
        assert_eq!(recorded.len(), k);
        for (f, mon) in formulas.iter().zip(monitors.iter_mut()) {
            let online = mon.finish().unwrap();
            assert_eq!(online.to_bits(), evaluate(f, cfg.dt_s(), recorded.as_slice()).unwrap().to_bits(), "{f}");
        }
        // The band requirement over the step samples is band − their peak; the
        // metric's peak also counts the final state, so it can only be larger.
        let peak_steps = recorded.iter().fold(0.0f64, |p, s| p.max(s.d.abs()));
        let band = monitors[0].finish().unwrap();
        assert_eq!(band.to_bits(), (cfg.band_m() - peak_steps).to_bits());
        assert!(m.peak_abs_error_m >= peak_steps && band < 0.0, "starts 12 m off a 1 m band");
        // After 10 s the margin is over fewer samples, so no smaller.
        assert!(monitors[1].finish().unwrap() > band);
    }
}
