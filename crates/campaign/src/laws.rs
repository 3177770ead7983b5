//! The law registry: campaign-file law tables → core law instances.
//!
//! Each law is one file in `crosswind-core/src/guidance/`; this module only
//! maps a `law = "name"` table to its constructor and dispatches statically
//! through [`LawInstance`], so the step loop has no virtual calls.
//! Adding a law: a variant in [`LawSpec`], one in [`LawInstance`], and its
//! block in `crosswind laws`.

use crosswind_core::guidance::{
    Aogl, Carrot, HeadingReference, L1, L1Preset, Lqr, Nlgl, Npfg, NpfgParams, Plos, PlosGains, Q11Form,
    RegulationReference, SpeedReference, VectorField, aogl, carrot, nlgl, plos, vector_field,
};
use crosswind_core::{GuidanceInput, GuidanceLaw};
use serde::{Deserialize, Serialize};

/// A `[[law]]` table of a campaign file (read in two steps by
/// `spec::tagged`, so that errors name the key inside the table).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "law", rename_all = "snake_case")]
pub enum LawSpec {
    Aogl(AoglSpec),
    Nlgl(NlglSpec),
    Lqr(LqrSpec),
    Carrot(CarrotSpec),
    Plos(PlosSpec),
    #[serde(alias = "vector-field")]
    VectorField(VectorFieldSpec),
    L1(L1Spec),
    Npfg(NpfgSpec),
}

/// Parameters of AOGL (seed paper eq. 29). Omitted values take the paper's.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AoglSpec {
    pub label: Option<String>,
    /// Error band d_b, m; defaults to the campaign's `band_m`.
    pub band_m: Option<f64>,
    /// q2 (paper eq. 28: 1).
    pub q2: Option<f64>,
    /// `ratnoo2011` (paper, default), `symmetric` or `symmetric_squared`.
    pub q11_form: Option<Q11Form>,
    /// Cap on the adaptive weight q1² (default 1e8).
    pub q11_max: Option<f64>,
}

/// Parameters of NLGL (Park 2007 eq. 1).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NlglSpec {
    pub label: Option<String>,
    /// Look-ahead distance L1, m (default 150).
    pub l1_m: Option<f64>,
    /// `ground` (default, Park) or `air`.
    pub speed_reference: Option<SpeedReference>,
}

/// Parameters of the fixed-gain LQR.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LqrSpec {
    pub label: Option<String>,
    /// Q11, weight on d² (default 1).
    pub q11: Option<f64>,
    /// Q22, weight on ḋ² (default 1; the survey uses 5 on lines, 10 on orbits).
    pub q22: Option<f64>,
    /// R, weight on u² (default 1).
    pub r: Option<f64>,
}

/// Parameters of carrot-chasing (ECC 2013 Algorithm 1, misprints fixed).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarrotSpec {
    pub label: Option<String>,
    /// Line look-ahead δ, m (default 100).
    pub delta_m: Option<f64>,
    /// Orbit lead angle λ, rad (default 0.2).
    pub lambda_rad: Option<f64>,
    /// Heading-error gain κ, 1/s (default 0.42).
    pub kappa_per_s: Option<f64>,
    /// `ground` (default) or `air`.
    pub speed_reference: Option<SpeedReference>,
}

/// Parameters of pure pursuit + line-of-sight (a reconstruction).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlosSpec {
    pub label: Option<String>,
    pub line_k1_per_s: Option<f64>,
    pub line_k2_per_m_s: Option<f64>,
    pub orbit_k1_per_s: Option<f64>,
    pub orbit_k2_per_m_s: Option<f64>,
    /// Distance of the pursuit point ahead on a line, m (default 500).
    pub pursuit_m: Option<f64>,
    pub speed_reference: Option<SpeedReference>,
}

/// Parameters of the Beard & McLain vector field with its course loop.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VectorFieldSpec {
    pub label: Option<String>,
    /// χ_∞, degrees (default 60).
    pub chi_inf_deg: Option<f64>,
    /// k_path, 1/m (default 0.05).
    pub k_path_per_m: Option<f64>,
    /// k_orbit (default 10).
    pub k_orbit: Option<f64>,
    /// Course-loop gain, 1/s (default 1).
    pub k_chi_per_s: Option<f64>,
}

/// Parameters of the L1 controller (PX4 ECL / ArduPilot).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct L1Spec {
    pub label: Option<String>,
    /// `px4` (default: period 20 s, damping 0.75) or `ardupilot` (17 s, 0.75, integrator).
    pub preset: Option<L1Preset>,
    pub period_s: Option<f64>,
    pub damping: Option<f64>,
    /// Cross-track integrator gain, 1/s (ArduPilot NAVL1_XTRACK_I; 0 disables).
    pub xtrack_i_gain: Option<f64>,
    /// PX4 `get_nav_speed_2d` fallback to the air velocity (default off).
    pub air_velocity_fallback: Option<bool>,
    /// ArduPilot "moving forwards" fallback on lines (default off).
    pub moving_forwards_fallback: Option<bool>,
}

/// Parameters of PX4's NPFG; omitted values are PX4's defaults.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NpfgSpec {
    pub label: Option<String>,
    pub period_s: Option<f64>,
    pub damping: Option<f64>,
    pub roll_time_constant_s: Option<f64>,
    pub period_safety_factor: Option<f64>,
    pub enable_period_lower_bound: Option<bool>,
    pub enable_period_upper_bound: Option<bool>,
    pub enable_min_ground_speed: Option<bool>,
    pub enable_track_keeping: Option<bool>,
    pub enable_wind_excess_regulation: Option<bool>,
    pub min_ground_speed_mps: Option<f64>,
    pub track_keeping_max_ground_speed_mps: Option<f64>,
    pub nominal_airspeed_mps: Option<f64>,
    pub max_airspeed_mps: Option<f64>,
    pub heading_reference: Option<HeadingReference>,
    pub regulation_reference: Option<RegulationReference>,
}

impl LawSpec {
    /// The registry name (`aogl`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            LawSpec::Aogl(_) => "aogl",
            LawSpec::Nlgl(_) => "nlgl",
            LawSpec::Lqr(_) => "lqr",
            LawSpec::Carrot(_) => "carrot",
            LawSpec::Plos(_) => "plos",
            LawSpec::VectorField(_) => "vector_field",
            LawSpec::L1(_) => "l1",
            LawSpec::Npfg(_) => "npfg",
        }
    }

    /// The label given in the file, if any.
    pub fn explicit_label(&self) -> Option<&str> {
        match self {
            LawSpec::Aogl(s) => s.label.as_deref(),
            LawSpec::Nlgl(s) => s.label.as_deref(),
            LawSpec::Lqr(s) => s.label.as_deref(),
            LawSpec::Carrot(s) => s.label.as_deref(),
            LawSpec::Plos(s) => s.label.as_deref(),
            LawSpec::VectorField(s) => s.label.as_deref(),
            LawSpec::L1(s) => s.label.as_deref(),
            LawSpec::Npfg(s) => s.label.as_deref(),
        }
    }

    /// Builds the law; `band_m` is the campaign's band. Errors name the
    /// parameter key.
    pub fn build(&self, band_m: f64) -> Result<LawInstance, (String, String)> {
        let bad = |e: &dyn std::fmt::Display, key: &str| (key.to_string(), e.to_string());
        Ok(match self {
            LawSpec::Aogl(s) => {
                let mut a = Aogl::new(
                    s.band_m.unwrap_or(band_m),
                    s.q2.unwrap_or(aogl::DEFAULT_Q2),
                    s.q11_form.unwrap_or_default(),
                )
                .map_err(|e| bad(&e, e.name))?;
                if let Some(m) = s.q11_max {
                    a = a.with_q11_max(m).map_err(|e| bad(&e, e.name))?;
                }
                LawInstance::Aogl(a)
            }
            LawSpec::Nlgl(s) => LawInstance::Nlgl(
                Nlgl::new(s.l1_m.unwrap_or(nlgl::DEFAULT_L1_M), s.speed_reference.unwrap_or_default())
                    .map_err(|e| bad(&e, e.name))?,
            ),
            LawSpec::Lqr(s) => {
                let l = Lqr::new(s.q11.unwrap_or(1.0), s.q22.unwrap_or(1.0), s.r.unwrap_or(1.0));
                LawInstance::Lqr(l.map_err(|e| {
                    let key = match &e {
                        crosswind_core::guidance::lqr::LqrError::Parameter(p) => p.name,
                        crosswind_core::guidance::lqr::LqrError::Riccati(_) => "q11",
                    };
                    bad(&e, key)
                })?)
            }
            LawSpec::Carrot(s) => LawInstance::Carrot(
                Carrot::new(
                    s.delta_m.unwrap_or(carrot::DEFAULT_DELTA_M),
                    s.lambda_rad.unwrap_or(carrot::DEFAULT_LAMBDA_RAD),
                    s.kappa_per_s.unwrap_or(carrot::DEFAULT_KAPPA_PER_S),
                    s.speed_reference.unwrap_or_default(),
                )
                .map_err(|e| bad(&e, e.name))?,
            ),
            LawSpec::Plos(s) => LawInstance::Plos(
                Plos::new(
                    PlosGains {
                        k1_per_s: s.line_k1_per_s.unwrap_or(plos::DEFAULT_LINE_K1_PER_S),
                        k2_per_m_s: s.line_k2_per_m_s.unwrap_or(plos::DEFAULT_LINE_K2_PER_M_S),
                    },
                    PlosGains {
                        k1_per_s: s.orbit_k1_per_s.unwrap_or(plos::DEFAULT_ORBIT_K1_PER_S),
                        k2_per_m_s: s.orbit_k2_per_m_s.unwrap_or(plos::DEFAULT_ORBIT_K2_PER_M_S),
                    },
                    s.pursuit_m.unwrap_or(plos::DEFAULT_PURSUIT_M),
                    s.speed_reference.unwrap_or_default(),
                )
                .map_err(|e| bad(&e, e.name))?,
            ),
            LawSpec::VectorField(s) => LawInstance::VectorField(
                VectorField::new(
                    s.chi_inf_deg.map(f64::to_radians).unwrap_or(vector_field::DEFAULT_CHI_INF_RAD),
                    s.k_path_per_m.unwrap_or(vector_field::DEFAULT_K_PATH_PER_M),
                    s.k_orbit.unwrap_or(vector_field::DEFAULT_K_ORBIT),
                    s.k_chi_per_s.unwrap_or(vector_field::DEFAULT_K_CHI_PER_S),
                )
                .map_err(|e| bad(&e, if e.name == "chi_inf_rad" { "chi_inf_deg" } else { e.name }))?,
            ),
            LawSpec::L1(s) => {
                let mut l =
                    L1::new(s.preset.unwrap_or_default(), s.period_s, s.damping).map_err(|e| bad(&e, e.name))?;
                if let Some(g) = s.xtrack_i_gain {
                    l = l.with_xtrack_i_gain(g).map_err(|e| bad(&e, e.name))?;
                }
                if let Some(on) = s.air_velocity_fallback {
                    l = l.with_air_velocity_fallback(on);
                }
                if let Some(on) = s.moving_forwards_fallback {
                    l = l.with_moving_forwards_fallback(on);
                }
                LawInstance::L1(l)
            }
            LawSpec::Npfg(s) => {
                let d = NpfgParams::default();
                let p = NpfgParams {
                    period_s: s.period_s.unwrap_or(d.period_s),
                    damping: s.damping.unwrap_or(d.damping),
                    roll_time_constant_s: s.roll_time_constant_s.unwrap_or(d.roll_time_constant_s),
                    period_safety_factor: s.period_safety_factor.unwrap_or(d.period_safety_factor),
                    enable_period_lower_bound: s.enable_period_lower_bound.unwrap_or(d.enable_period_lower_bound),
                    enable_period_upper_bound: s.enable_period_upper_bound.unwrap_or(d.enable_period_upper_bound),
                    enable_min_ground_speed: s.enable_min_ground_speed.unwrap_or(d.enable_min_ground_speed),
                    enable_track_keeping: s.enable_track_keeping.unwrap_or(d.enable_track_keeping),
                    enable_wind_excess_regulation: s
                        .enable_wind_excess_regulation
                        .unwrap_or(d.enable_wind_excess_regulation),
                    min_ground_speed_mps: s.min_ground_speed_mps.unwrap_or(d.min_ground_speed_mps),
                    track_keeping_max_ground_speed_mps: s
                        .track_keeping_max_ground_speed_mps
                        .unwrap_or(d.track_keeping_max_ground_speed_mps),
                    nominal_airspeed_mps: s.nominal_airspeed_mps.or(d.nominal_airspeed_mps),
                    max_airspeed_mps: s.max_airspeed_mps.or(d.max_airspeed_mps),
                    heading_reference: s.heading_reference.unwrap_or(d.heading_reference),
                    regulation_reference: s.regulation_reference.unwrap_or(d.regulation_reference),
                };
                LawInstance::Npfg(Npfg::new(p).map_err(|e| bad(&e, e.name))?)
            }
        })
    }
}

/// A built law, dispatched by `match` (no allocation, no virtual call).
#[derive(Debug, Clone)]
pub enum LawInstance {
    Aogl(Aogl),
    Nlgl(Nlgl),
    Lqr(Lqr),
    Carrot(Carrot),
    Plos(Plos),
    VectorField(VectorField),
    L1(L1),
    Npfg(Npfg),
}

/// Expands `$body` once per variant with `$l` bound to the inner law.
macro_rules! each_law {
    ($self:expr, $l:ident => $body:expr) => {
        match $self {
            LawInstance::Aogl($l) => $body,
            LawInstance::Nlgl($l) => $body,
            LawInstance::Lqr($l) => $body,
            LawInstance::Carrot($l) => $body,
            LawInstance::Plos($l) => $body,
            LawInstance::VectorField($l) => $body,
            LawInstance::L1($l) => $body,
            LawInstance::Npfg($l) => $body,
        }
    };
}

impl GuidanceLaw for LawInstance {
    fn name(&self) -> &'static str {
        each_law!(self, l => l.name())
    }

    #[inline(always)]
    fn command(&mut self, input: &GuidanceInput<'_>) -> f64 {
        each_law!(self, l => l.command(input))
    }

    fn reset(&mut self) {
        each_law!(self, l => l.reset())
    }

    fn airspeed_command_mps(&self) -> Option<f64> {
        each_law!(self, l => l.airspeed_command_mps())
    }
}
