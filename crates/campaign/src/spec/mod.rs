//! Campaign files: the TOML a user writes, parsed in two stages (as ripgrep
//! parses flags): [`CampaignFile`] mirrors the file with serde
//! (`deny_unknown_fields` everywhere, so a typo is an error, not a silently
//! ignored key), then [`Campaign::from_file`] validates it into the objects
//! the runner uses, naming the key path of the first problem.

pub mod distribution;

use crate::error::InputError;
use crate::laws::{LawInstance, LawSpec};
use crosswind_core::GuidanceLaw;
use crosswind_core::{Line, Orbit, OrbitDirection, Path, PathGeometry, Vec2};
use crosswind_sim::vehicle::{AirspeedCommand, AirspeedDynamics, RollDynamics};
use crosswind_sim::{GustShape, Severity, SimConfig, VehicleParams};
use distribution::{Dist, DistSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path as FsPath, PathBuf};

/// A campaign file as written.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignFile {
    /// Name of the campaign; the default output is `results/<name>/`.
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Master seed: every random draw is a function of (seed, trial, purpose).
    pub seed: u64,
    pub trials: u64,
    pub duration_s: f64,
    pub dt_s: f64,
    /// Error band d_b, m.
    pub band_m: f64,
    /// |d| beyond which a trial is declared diverged, m (default 5000).
    pub divergence_limit_m: Option<f64>,
    pub vehicle: VehicleSpec,
    pub path: PathSpec,
    #[serde(rename = "law")]
    pub laws: Vec<LawSpec>,
    #[serde(default)]
    pub sample: SampleSpec,
    pub gust: Option<GustSpec>,
    /// Dryden turbulence (off when absent).
    pub turbulence: Option<TurbulenceSpec>,
    /// Time-varying mean wind (steady when absent).
    pub wind_schedule: Option<WindScheduleSpec>,
    /// Error of the wind estimate the laws see (perfect when absent).
    pub wind_estimate: Option<WindEstimateSpec>,
    /// Errors of the position and ground velocity the laws see (perfect when absent).
    pub navigation: Option<NavigationSpec>,
}

/// One severity for every trial, or a list cycled by trial index.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(untagged)]
pub enum SeverityChoice {
    One(Severity),
    Cycle(Vec<Severity>),
}

/// Dryden turbulence, low-altitude model (wind.md §2–3). Give exactly one of
/// `severity`, `w20_mps` and `sigma_mps`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TurbulenceSpec {
    /// Height above ground, m: sets the scale lengths and σ_u/σ_w (wind.md §2.3).
    pub altitude_m: f64,
    /// light / moderate / severe (W20 = 15 / 30 / 45 kt), or a list cycled by trial.
    pub severity: Option<SeverityChoice>,
    /// Wind speed at 20 ft, m/s (σ_w = 0.1·W20).
    pub w20_mps: Option<DistSpec>,
    /// σ_u = σ_v directly, m/s.
    pub sigma_mps: Option<DistSpec>,
    /// Overrides L_u = L_v (default from `altitude_m`), m.
    pub length_m: Option<f64>,
}

/// A time-varying mean wind.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum WindScheduleSpec {
    /// Speed and direction re-drawn from `[sample]` every `period_s` (ECC 2013).
    Redraw { period_s: f64 },
    /// The speed ramps linearly from the sampled `[sample]` speed to
    /// `to_speed_mps` between `start_s` and `start_s + duration_s`; the
    /// direction stays the sampled one (PX4 PR #21764: 5 → 20 m/s in 15 s).
    Ramp { to_speed_mps: DistSpec, start_s: DistSpec, duration_s: DistSpec },
}

/// Most re-draw segments per trial (each adds two columns).
pub const MAX_WIND_SEGMENTS: u64 = 64;

/// The estimate the law sees: scale·R(direction_bias)·lag(true wind).
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WindEstimateSpec {
    /// Magnitude factor (default 1).
    pub scale: Option<DistSpec>,
    /// Direction error, degrees CCW (default 0).
    pub direction_bias_deg: Option<DistSpec>,
    /// First-order estimator lag, s (default 0 = none).
    pub lag_s: Option<DistSpec>,
}

/// Gaussian navigation errors (Gauss–Markov when `correlation_s` > 0).
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NavigationSpec {
    /// σ of each horizontal position component, m (default 0).
    pub position_sigma_m: Option<DistSpec>,
    /// σ of each ground-velocity component, m/s (default 0).
    pub velocity_sigma_mps: Option<DistSpec>,
    /// Correlation time of the errors, s (default 0 = white, new every step).
    pub correlation_s: Option<DistSpec>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RollSpec {
    /// Roll time constant τ_φ, s (default 0.5; 0 = no lag).
    #[serde(default = "default_roll_tau")]
    pub time_constant_s: f64,
    /// Bank limit φ_max, degrees (default none).
    pub bank_limit_deg: Option<f64>,
}

fn default_roll_tau() -> f64 {
    RollDynamics::DEFAULT_TIME_CONSTANT_S
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AirspeedDynamicsSpec {
    /// τ_V, s (default 1).
    #[serde(default = "default_airspeed_tau")]
    pub time_constant_s: f64,
    pub min_mps: f64,
    pub max_mps: f64,
    /// Fixed airspeed command, m/s; absent = the law's command (NPFG), else nominal.
    pub command_mps: Option<f64>,
}

fn default_airspeed_tau() -> f64 {
    1.0
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    pub airspeed_mps: f64,
    /// Give exactly one of `min_turn_radius_m` (u_max = v²/r_min) and `u_max_mps2`.
    pub min_turn_radius_m: Option<f64>,
    pub u_max_mps2: Option<f64>,
    /// Roll-lag plant (laws.md §1.1); absent = the paper's ψ̇ = u/v.
    pub roll: Option<RollSpec>,
    /// Airspeed dynamics; absent = constant airspeed.
    pub airspeed_dynamics: Option<AirspeedDynamicsSpec>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathSpec {
    Line {
        #[serde(default)]
        origin_m: [f64; 2],
        /// Direction of travel, degrees counter-clockwise from +x (East).
        angle_deg: f64,
    },
    Orbit {
        #[serde(default)]
        centre_m: [f64; 2],
        radius_m: f64,
        direction: OrbitDirection,
    },
}

/// Reference for sampled directions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DirectionReference {
    /// Degrees counter-clockwise from +x (East), the direction the air moves
    /// *towards* (the paper's ψw).
    #[default]
    Frame,
    /// Degrees counter-clockwise from the path tangent at the start point:
    /// 0 = tailwind, 90 = blowing towards the left of the path, 180 = headwind.
    Path,
}

/// Sampled inputs; anything omitted is zero.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SampleSpec {
    /// Mean wind speed, m/s (exclusive with `wind_fraction`).
    pub wind_speed_mps: Option<DistSpec>,
    /// Mean wind speed as a fraction of airspeed.
    pub wind_fraction: Option<DistSpec>,
    /// Direction the wind blows towards, degrees.
    pub wind_direction_deg: Option<DistSpec>,
    #[serde(default)]
    pub wind_direction_reference: DirectionReference,
    /// Initial cross-track offset, m (positive = left of the path).
    pub offset_cross_m: Option<DistSpec>,
    /// Initial heading error, degrees (positive = turned left of the tangent).
    pub offset_heading_deg: Option<DistSpec>,
    /// Initial along-track position, m.
    pub offset_along_m: Option<DistSpec>,
}

/// Discrete 1 − cos gusts, `count` per trial, each drawn independently.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GustSpec {
    #[serde(default = "one")]
    pub count: u32,
    #[serde(default)]
    pub shape: GustShape,
    pub amplitude_mps: DistSpec,
    pub onset_s: DistSpec,
    pub duration_s: DistSpec,
    pub direction_deg: DistSpec,
    #[serde(default)]
    pub direction_reference: DirectionReference,
}

fn one() -> u32 {
    1
}

/// Most gusts per trial (each adds four columns to the table).
pub const MAX_GUSTS: u32 = 8;

/// A validated law with its label.
#[derive(Debug, Clone)]
pub struct LawEntry {
    pub label: String,
    pub spec: LawSpec,
    pub prototype: LawInstance,
}

/// Validated sampled inputs.
#[derive(Debug, Clone)]
pub struct InputModel {
    /// Speed in m/s, already scaled when the file gave a fraction.
    pub wind_speed: Dist,
    /// Scale applied to the wind-speed draw (airspeed for `wind_fraction`).
    pub wind_speed_scale: f64,
    pub wind_direction_deg: Dist,
    pub wind_direction_reference: DirectionReference,
    pub offset_cross_m: Dist,
    pub offset_heading_deg: Dist,
    pub offset_along_m: Dist,
    pub gust: Option<GustModel>,
    pub turbulence: Option<TurbulenceModel>,
    pub wind_schedule: Option<WindScheduleModel>,
    pub wind_estimate: Option<WindEstimateModel>,
    pub navigation: Option<NavigationModel>,
}

/// How the turbulence intensity is given.
#[derive(Debug, Clone)]
pub enum TurbulenceIntensity {
    Severity(Vec<Severity>),
    W20(Dist),
    Sigma(Dist),
}

#[derive(Debug, Clone)]
pub struct TurbulenceModel {
    pub altitude_m: f64,
    pub intensity: TurbulenceIntensity,
    pub length_m: Option<f64>,
}

#[derive(Debug, Clone)]
pub enum WindScheduleModel {
    /// Number of segments = ceil(duration / period).
    Redraw {
        period_s: f64,
        segments: u64,
    },
    Ramp {
        to_speed_mps: Dist,
        start_s: Dist,
        duration_s: Dist,
    },
}

#[derive(Debug, Clone)]
pub struct WindEstimateModel {
    pub scale: Dist,
    pub direction_bias_deg: Dist,
    pub lag_s: Dist,
}

#[derive(Debug, Clone)]
pub struct NavigationModel {
    pub position_sigma_m: Dist,
    pub velocity_sigma_mps: Dist,
    pub correlation_s: Dist,
}

#[derive(Debug, Clone)]
pub struct GustModel {
    pub count: u32,
    pub shape: GustShape,
    pub amplitude_mps: Dist,
    pub onset_s: Dist,
    pub duration_s: Dist,
    pub direction_deg: Dist,
    pub direction_reference: DirectionReference,
}

/// A campaign ready to run.
#[derive(Debug, Clone)]
pub struct Campaign {
    pub name: String,
    pub description: String,
    pub seed: u64,
    pub trials: u64,
    pub sim: SimConfig,
    pub vehicle: VehicleParams,
    pub path: Path,
    pub laws: Vec<LawEntry>,
    pub inputs: InputModel,
    /// The file's text, stored in every result for replay.
    pub source_text: String,
    /// Where it was read from (for messages).
    pub source_path: PathBuf,
    /// Warnings the run should print (e.g. wind reaching airspeed).
    pub warnings: Vec<String>,
}

impl Campaign {
    /// Reads and validates a campaign file.
    pub fn load(path: &FsPath) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path).map_err(|e| InputError::read(path, e))?;
        Self::from_text(&text, path)
    }

    /// Validates campaign text; `path` is only used in messages.
    pub fn from_text(text: &str, path: &FsPath) -> Result<Self, InputError> {
        let file = parse_toml::<CampaignFile>(text, path)?;
        Self::from_file(file, text, path)
    }

    fn from_file(f: CampaignFile, text: &str, path: &FsPath) -> Result<Self, InputError> {
        let bad = |key: &str, msg: String| InputError::invalid(path, key, msg);
        if f.name.trim().is_empty() {
            return Err(bad("name", "must not be empty".into()));
        }
        if f.name.contains(['/', '\\']) || f.name.starts_with('.') {
            return Err(bad("name", format!("{:?} is used as a folder name: no '/', '\\' or leading '.'", f.name)));
        }
        if f.trials == 0 {
            return Err(bad("trials", "must be at least 1".into()));
        }
        positive(&bad, "dt_s", f.dt_s)?;
        positive(&bad, "duration_s", f.duration_s)?;
        positive(&bad, "band_m", f.band_m)?;
        if f.dt_s > f.duration_s {
            return Err(bad("dt_s", format!("must not exceed duration_s ({} > {})", f.dt_s, f.duration_s)));
        }
        let mut sim = SimConfig::new(f.dt_s, f.duration_s, f.band_m).map_err(|e| bad("duration_s", e.to_string()))?;
        if let Some(l) = f.divergence_limit_m {
            positive(&bad, "divergence_limit_m", l)?;
            sim = sim.with_divergence_limit(l).map_err(|e| bad("divergence_limit_m", e.to_string()))?;
        }

        let v = &f.vehicle;
        positive(&bad, "vehicle.airspeed_mps", v.airspeed_mps)?;
        let vehicle = match (v.min_turn_radius_m, v.u_max_mps2) {
            (Some(r), None) => {
                positive(&bad, "vehicle.min_turn_radius_m", r)?;
                VehicleParams::from_turn_radius(v.airspeed_mps, r)
            }
            (None, Some(u)) => {
                positive(&bad, "vehicle.u_max_mps2", u)?;
                VehicleParams::new(v.airspeed_mps, u)
            }
            _ => return Err(bad("vehicle", "give exactly one of `min_turn_radius_m` and `u_max_mps2`".into())),
        }
        .map_err(|e| bad(&format!("vehicle.{}", e.name), e.to_string()))?;
        let mut vehicle = vehicle;
        if let Some(r) = &v.roll {
            if !(r.time_constant_s.is_finite() && r.time_constant_s >= 0.0) {
                return Err(bad(
                    "vehicle.roll.time_constant_s",
                    format!("must be a finite number >= 0, got {}", r.time_constant_s),
                ));
            }
            if let Some(l) = r.bank_limit_deg
                && !(l.is_finite() && l > 0.0 && l < 90.0)
            {
                return Err(bad("vehicle.roll.bank_limit_deg", format!("must be in (0, 90), got {l}")));
            }
            let roll = RollDynamics {
                time_constant_s: r.time_constant_s,
                bank_limit_rad: r.bank_limit_deg.map(f64::to_radians),
            };
            vehicle = vehicle.with_roll(roll).map_err(|e| bad("vehicle.roll", e.to_string()))?;
        }
        if let Some(a) = &v.airspeed_dynamics {
            let key = "vehicle.airspeed_dynamics";
            if !(a.time_constant_s.is_finite() && a.time_constant_s >= 0.0) {
                return Err(bad(
                    &format!("{key}.time_constant_s"),
                    format!("must be a finite number >= 0, got {}", a.time_constant_s),
                ));
            }
            positive(&bad, &format!("{key}.min_mps"), a.min_mps)?;
            positive(&bad, &format!("{key}.max_mps"), a.max_mps)?;
            if !(a.min_mps <= v.airspeed_mps && v.airspeed_mps <= a.max_mps) {
                return Err(bad(
                    key,
                    format!(
                        "[min_mps, max_mps] = [{}, {}] must contain airspeed_mps = {}",
                        a.min_mps, a.max_mps, v.airspeed_mps
                    ),
                ));
            }
            let command = match a.command_mps {
                None => AirspeedCommand::Law,
                Some(c) => {
                    positive(&bad, &format!("{key}.command_mps"), c)?;
                    AirspeedCommand::Fixed(c)
                }
            };
            let dynamics = AirspeedDynamics {
                time_constant_s: a.time_constant_s,
                min_mps: a.min_mps,
                max_mps: a.max_mps,
                command,
            };
            vehicle = vehicle.with_airspeed_dynamics(dynamics).map_err(|e| bad(key, e.to_string()))?;
        }

        let path_geom = match &f.path {
            PathSpec::Line { origin_m, angle_deg } => {
                Line::new(Vec2::new(origin_m[0], origin_m[1]), angle_deg.to_radians()).map(Path::Line)
            }
            PathSpec::Orbit { centre_m, radius_m, direction } => {
                Orbit::new(Vec2::new(centre_m[0], centre_m[1]), *radius_m, *direction).map(Path::Orbit)
            }
        }
        .map_err(|e| {
            let key = match e.name {
                "angle_rad" => "angle_deg",
                n => n.split('.').next().unwrap_or(n),
            };
            bad(&format!("path.{key}"), e.to_string())
        })?;

        if f.laws.is_empty() {
            return Err(bad("law", "at least one [[law]] table is required".into()));
        }
        let mut laws = Vec::new();
        for (i, spec) in f.laws.iter().enumerate() {
            let prototype = spec.build(f.band_m).map_err(|(key, msg)| bad(&format!("law[{i}].{key}"), msg))?;
            let label = spec.explicit_label().map(str::to_string).unwrap_or_else(|| prototype.name().to_string());
            if label.trim().is_empty() {
                return Err(bad(&format!("law[{i}].label"), "must not be empty".into()));
            }
            if laws.iter().any(|l: &LawEntry| l.label == label) {
                return Err(bad(
                    &format!("law[{i}].label"),
                    format!("label {label:?} is used twice; give each law a distinct `label`"),
                ));
            }
            laws.push(LawEntry { label, spec: spec.clone(), prototype });
        }

        let s = &f.sample;
        let dist = |key: &str, d: &Option<DistSpec>| -> Result<Dist, InputError> {
            match d {
                None => Ok(Dist::Constant(0.0)),
                Some(d) => d.validate().map_err(|e| bad(&format!("{key}.{}", e.key), e.message)),
            }
        };
        let (wind_speed, wind_speed_scale, wind_key) = match (&s.wind_speed_mps, &s.wind_fraction) {
            (Some(_), Some(_)) => {
                return Err(bad("sample", "give `wind_speed_mps` or `wind_fraction`, not both".into()));
            }
            (_, Some(_)) => (dist("sample.wind_fraction", &s.wind_fraction)?, v.airspeed_mps, "sample.wind_fraction"),
            _ => (dist("sample.wind_speed_mps", &s.wind_speed_mps)?, 1.0, "sample.wind_speed_mps"),
        };
        if wind_speed.lower_bound() < 0.0 {
            return Err(bad(wind_key, "a wind speed cannot be negative (use the direction to reverse it)".into()));
        }
        let inputs = InputModel {
            wind_speed,
            wind_speed_scale,
            wind_direction_deg: dist("sample.wind_direction_deg", &s.wind_direction_deg)?,
            wind_direction_reference: s.wind_direction_reference,
            offset_cross_m: dist("sample.offset_cross_m", &s.offset_cross_m)?,
            offset_heading_deg: dist("sample.offset_heading_deg", &s.offset_heading_deg)?,
            offset_along_m: dist("sample.offset_along_m", &s.offset_along_m)?,
            gust: match &f.gust {
                None => None,
                Some(g) => {
                    if g.count > MAX_GUSTS {
                        return Err(bad("gust.count", format!("at most {MAX_GUSTS} gusts per trial, got {}", g.count)));
                    }
                    let gd = |key: &str, d: &DistSpec| {
                        d.validate().map_err(|e| bad(&format!("gust.{key}.{}", e.key), e.message))
                    };
                    let m = GustModel {
                        count: g.count,
                        shape: g.shape,
                        amplitude_mps: gd("amplitude_mps", &g.amplitude_mps)?,
                        onset_s: gd("onset_s", &g.onset_s)?,
                        duration_s: gd("duration_s", &g.duration_s)?,
                        direction_deg: gd("direction_deg", &g.direction_deg)?,
                        direction_reference: g.direction_reference,
                    };
                    if m.duration_s.lower_bound() <= 0.0 {
                        return Err(bad("gust.duration_s", "must be > 0 for every draw".into()));
                    }
                    if m.amplitude_mps.lower_bound() < 0.0 {
                        return Err(bad("gust.amplitude_mps", "must be >= 0 (use the direction to reverse it)".into()));
                    }
                    Some(m)
                }
            },
            turbulence: match &f.turbulence {
                None => None,
                Some(t) => Some(turbulence_model(&bad, t)?),
            },
            wind_schedule: match &f.wind_schedule {
                None => None,
                Some(WindScheduleSpec::Redraw { period_s }) => {
                    positive(&bad, "wind_schedule.period_s", *period_s)?;
                    let segments = (sim.duration_s() / period_s - 1e-9).ceil().max(1.0);
                    if segments > MAX_WIND_SEGMENTS as f64 {
                        return Err(bad(
                            "wind_schedule.period_s",
                            format!("gives {segments} segments over duration_s; at most {MAX_WIND_SEGMENTS}"),
                        ));
                    }
                    Some(WindScheduleModel::Redraw { period_s: *period_s, segments: segments as u64 })
                }
                Some(WindScheduleSpec::Ramp { to_speed_mps, start_s, duration_s }) => {
                    let d = |key: &str, d: &DistSpec| {
                        d.validate().map_err(|e| bad(&format!("wind_schedule.{key}.{}", e.key), e.message))
                    };
                    let m = WindScheduleModel::Ramp {
                        to_speed_mps: d("to_speed_mps", to_speed_mps)?,
                        start_s: d("start_s", start_s)?,
                        duration_s: d("duration_s", duration_s)?,
                    };
                    if let WindScheduleModel::Ramp { to_speed_mps, duration_s, .. } = &m {
                        if to_speed_mps.lower_bound() < 0.0 {
                            return Err(bad("wind_schedule.to_speed_mps", "a wind speed cannot be negative".into()));
                        }
                        if duration_s.lower_bound() < 0.0 {
                            return Err(bad("wind_schedule.duration_s", "must be >= 0 for every draw".into()));
                        }
                    }
                    Some(m)
                }
            },
            wind_estimate: match &f.wind_estimate {
                None => None,
                Some(e) => {
                    let d = |key: &str, d: &Option<DistSpec>, default: f64| match d {
                        None => Ok(Dist::Constant(default)),
                        Some(d) => d.validate().map_err(|x| bad(&format!("wind_estimate.{key}.{}", x.key), x.message)),
                    };
                    let m = WindEstimateModel {
                        scale: d("scale", &e.scale, 1.0)?,
                        direction_bias_deg: d("direction_bias_deg", &e.direction_bias_deg, 0.0)?,
                        lag_s: d("lag_s", &e.lag_s, 0.0)?,
                    };
                    if m.scale.lower_bound() < 0.0 {
                        return Err(bad("wind_estimate.scale", "must be >= 0 for every draw".into()));
                    }
                    if m.lag_s.lower_bound() < 0.0 {
                        return Err(bad("wind_estimate.lag_s", "must be >= 0 for every draw".into()));
                    }
                    Some(m)
                }
            },
            navigation: match &f.navigation {
                None => None,
                Some(n) => {
                    let d = |key: &str, d: &Option<DistSpec>| -> Result<Dist, InputError> {
                        let dist = match d {
                            None => Dist::Constant(0.0),
                            Some(d) => {
                                d.validate().map_err(|x| bad(&format!("navigation.{key}.{}", x.key), x.message))?
                            }
                        };
                        if dist.lower_bound() < 0.0 {
                            return Err(bad(&format!("navigation.{key}"), "must be >= 0 for every draw".into()));
                        }
                        Ok(dist)
                    };
                    Some(NavigationModel {
                        position_sigma_m: d("position_sigma_m", &n.position_sigma_m)?,
                        velocity_sigma_mps: d("velocity_sigma_mps", &n.velocity_sigma_mps)?,
                        correlation_s: d("correlation_s", &n.correlation_s)?,
                    })
                }
            },
        };

        let mut warnings = Vec::new();
        let max_wind = inputs.wind_speed.upper_bound() * inputs.wind_speed_scale;
        let max_gust = inputs.gust.as_ref().map(|g| g.amplitude_mps.upper_bound() * g.count as f64).unwrap_or(0.0);
        let max_wind = match &inputs.wind_schedule {
            Some(WindScheduleModel::Ramp { to_speed_mps, .. }) => max_wind.max(to_speed_mps.upper_bound()),
            _ => max_wind,
        };
        if max_wind + max_gust >= vehicle.airspeed_mps() {
            warnings.push(format!(
                "{}: {wind_key}: the wind (mean up to {max_wind} m/s, plus gusts up to {max_gust} m/s) can reach or exceed \
                 the airspeed ({} m/s); laws without excess-wind logic may be ill-posed there — such trials are kept and \
                 classified by `status`",
                path.display(),
                vehicle.airspeed_mps()
            ));
        }

        Ok(Campaign {
            name: f.name,
            description: f.description,
            seed: f.seed,
            trials: f.trials,
            sim,
            vehicle,
            path: path_geom,
            laws,
            inputs,
            source_text: text.to_string(),
            source_path: path.to_path_buf(),
            warnings,
        })
    }

    /// Tangent angle of the path at the nominal start (along-track 0), rad.
    pub fn start_tangent_rad(&self) -> f64 {
        self.path.locate(self.path.point_at(0.0)).tangent_angle_rad()
    }

    /// The same campaign with another trial count (`--trials`).
    pub fn with_trials(mut self, trials: u64) -> Self {
        self.trials = trials;
        self
    }
}

fn turbulence_model(
    bad: &dyn Fn(&str, String) -> InputError,
    t: &TurbulenceSpec,
) -> Result<TurbulenceModel, InputError> {
    positive(bad, "turbulence.altitude_m", t.altitude_m)?;
    if let Some(l) = t.length_m {
        positive(bad, "turbulence.length_m", l)?;
    }
    let d = |key: &str, d: &DistSpec| -> Result<Dist, InputError> {
        let dist = d.validate().map_err(|e| bad(&format!("turbulence.{key}.{}", e.key), e.message))?;
        if dist.lower_bound() < 0.0 {
            return Err(bad(&format!("turbulence.{key}"), "must be >= 0 for every draw".into()));
        }
        Ok(dist)
    };
    let intensity = match (&t.severity, &t.w20_mps, &t.sigma_mps) {
        (Some(s), None, None) => TurbulenceIntensity::Severity(match s {
            SeverityChoice::One(s) => vec![*s],
            SeverityChoice::Cycle(v) if v.is_empty() => {
                return Err(bad("turbulence.severity", "the list must not be empty".into()));
            }
            SeverityChoice::Cycle(v) => v.clone(),
        }),
        (None, Some(w), None) => TurbulenceIntensity::W20(d("w20_mps", w)?),
        (None, None, Some(s)) => TurbulenceIntensity::Sigma(d("sigma_mps", s)?),
        _ => return Err(bad("turbulence", "give exactly one of `severity`, `w20_mps` and `sigma_mps`".into())),
    };
    Ok(TurbulenceModel { altitude_m: t.altitude_m, intensity, length_m: t.length_m })
}

fn positive(bad: &dyn Fn(&str, String) -> InputError, key: &str, v: f64) -> Result<(), InputError> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(bad(key, format!("must be a finite number > 0, got {v}"))) }
}

/// Parses TOML into `T`, turning serde's error into one message with the key
/// path and the line and column.
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, path: &FsPath) -> Result<T, InputError> {
    let de = toml::Deserializer::parse(text).map_err(|e| InputError::syntax(path, text, &e))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        InputError::toml(path, text, if key == "." { String::new() } else { key }, &inner)
    })
}
