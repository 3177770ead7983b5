//! Simulation of crosswind: the vehicle, the wind, the fixed-step loop and
//! the per-trial metrics.
//!
//! Deterministic and allocation-free per step: a trial is a pure function
//! of its configuration, its initial state and its wind model. Randomness
//! (sampling conditions, turbulence seeds) is the campaign crate's business;
//! this crate only consumes what it is given.

pub mod course;
pub mod lanes;
pub mod metrics;
pub mod mission_metrics;
pub mod navigation;
pub mod noise;
pub mod paper;
pub mod record;
pub mod requirement;
pub mod simulate;
pub mod vehicle;
pub mod wind;

pub use course::Course;
pub use metrics::{METRICS, MetricColumn, MetricType, MetricValue, TrialMetrics, TrialStatus};
pub use mission_metrics::MissionMetrics;
pub use navigation::{Navigation, NavigationError, NavigationNoise, NavigationNoiseParams, PerfectNavigation};
pub use noise::GaussianSource;
pub use record::{NoRecord, Observer, Sample, TimeSeries};
pub use simulate::{
    InitialState, SimConfig, SimError, simulate, simulate_course_lanes_observed, simulate_course_with_navigation,
    simulate_lanes, simulate_lanes_observed, simulate_lanes_with_navigation, simulate_mission,
    simulate_mission_lanes_observed, simulate_mission_lanes_with_navigation, simulate_mission_with_navigation,
    simulate_with_navigation,
};
pub use vehicle::{Vehicle, VehicleParams, VehicleState};
pub use wind::{
    ConstantWind, DrydenParams, DrydenTurbulence, GustShape, MeanWind, OneMinusCosineGust, Severity, SteadyWithGusts,
    TrialWind, WindEstimateError, WindModel,
};
