//! The signals a requirement can read: one table, so a new signal is one line.

/// The unit of a signal, hence of a predicate's robustness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    Second,
    Metre,
    MetrePerSecond,
    MetrePerSecond2,
    Degree,
    /// A pure number (an index, a 0/1 flag).
    Dimensionless,
}

impl Unit {
    /// The symbol for messages and reports.
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Second => "s",
            Unit::Metre => "m",
            Unit::MetrePerSecond => "m/s",
            Unit::MetrePerSecond2 => "m/s²",
            Unit::Degree => "deg",
            Unit::Dimensionless => "",
        }
    }

    /// The suffix of a column name, as the crate's metric columns spell
    /// units (`_m`, `_mps`, …).
    pub fn suffix(self) -> &'static str {
        match self {
            Unit::Second => "s",
            Unit::Metre => "m",
            Unit::MetrePerSecond => "mps",
            Unit::MetrePerSecond2 => "mps2",
            Unit::Degree => "deg",
            Unit::Dimensionless => "",
        }
    }
}

macro_rules! signals {
    ($($variant:ident $field:ident $unit:ident $doc:literal;)*) => {
        /// A signal a requirement can name.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Signal {
            $(#[doc = $doc] $variant,)*
        }

        impl Signal {
            /// Every signal, in the order of the table.
            pub const ALL: &'static [Signal] = &[$(Signal::$variant,)*];

            /// The name a requirement uses.
            pub fn name(self) -> &'static str {
                match self {
                    $(Signal::$variant => stringify!($field),)*
                }
            }

            pub fn unit(self) -> Unit {
                match self {
                    $(Signal::$variant => Unit::$unit,)*
                }
            }

            /// What the signal is, for documentation and messages.
            pub fn description(self) -> &'static str {
                match self {
                    $(Signal::$variant => $doc,)*
                }
            }

            /// The signal named `name`.
            pub fn from_name(name: &str) -> Option<Signal> {
                Self::ALL.iter().copied().find(|s| s.name() == name)
            }
        }

        /// The value of every signal at one sample (what [`super::Monitor::push`] takes).
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct SignalSample {
            $(#[doc = $doc] pub $field: f64,)*
        }

        impl SignalSample {
            // Not inlined: inlined into the monitor's loop over operators,
            // the compiler loads every field of the sample before the loop,
            // on every step, whichever the operators read.
            #[inline(never)]
            pub fn get(&self, signal: Signal) -> f64 {
                match signal {
                    $(Signal::$variant => self.$field,)*
                }
            }

            /// `signal` of each sample of `run` into `out`: the field picked
            /// once per run, not once per sample.
            pub fn read_run(signal: Signal, run: &[SignalSample], out: &mut [f64]) {
                match signal {
                    $(Signal::$variant => {
                        for (o, s) in out.iter_mut().zip(run) {
                            *o = s.$field;
                        }
                    })*
                }
            }
        }

        /// Whole recorded signals, one slice per signal, all of the same length
        /// (what [`super::evaluate`] takes, e.g. a replay's columns).
        #[derive(Debug, Clone, Copy, Default)]
        pub struct Signals<'a> {
            $(#[doc = $doc] pub $field: &'a [f64],)*
        }

        impl<'a> Signals<'a> {
            pub fn get(&self, signal: Signal) -> &'a [f64] {
                match signal {
                    $(Signal::$variant => self.$field,)*
                }
            }
        }
    };
}

signals! {
    T t Second "Time since the start of the trial, s.";
    D d Metre "Cross-track error, m, positive left of the path.";
    DDot d_dot MetrePerSecond "Rate of the cross-track error, m/s.";
    U u MetrePerSecond2 "The law's lateral-acceleration command before saturation, m/s² (positive left).";
    UApplied u_applied MetrePerSecond2 "The command after clipping to ±u_max (before any roll lag), m/s².";
    UMax u_max MetrePerSecond2 "The vehicle's saturation limit, m/s².";
    HeadingErrorDeg heading_error_deg Degree "Air-relative heading minus the path's direction of travel, deg, in (−180, 180], positive = nose left of the path.";
    GroundSpeed ground_speed_mps MetrePerSecond "Ground speed |v_g|, m/s.";
    Airspeed airspeed_mps MetrePerSecond "Current airspeed, m/s (constant without airspeed dynamics).";
    WindSpeed wind_speed_mps MetrePerSecond "Speed of the true wind at the vehicle (mean, gusts and turbulence), m/s.";
    Gust gust MetrePerSecond "Speed of the discrete gusts (the magnitude of their summed velocity), m/s; 0 outside gusts, turbulence excluded.";
    Band band Metre "The campaign's band half-width, m.";
    Leg leg Dimensionless "Index of the mission leg being flown, from 0 (0 on a plain path).";
    OnLoiter on_loiter Dimensionless "1 while the segment followed is a loiter (an orbit: a loiter leg or an orbit path), 0 on a line.";
}

/// Where the offline evaluator reads sample `k` of a signal: recorded
/// columns ([`Signals`]) or an array of samples.
pub trait SignalSource {
    /// The number of samples of `signal` (a signal the formula does not read
    /// may be left empty).
    fn len(&self, signal: Signal) -> usize;
    fn value(&self, signal: Signal, k: usize) -> f64;
}

impl SignalSource for Signals<'_> {
    fn len(&self, signal: Signal) -> usize {
        self.get(signal).len()
    }
    fn value(&self, signal: Signal, k: usize) -> f64 {
        self.get(signal)[k]
    }
}

impl SignalSource for [SignalSample] {
    fn len(&self, _signal: Signal) -> usize {
        <[SignalSample]>::len(self)
    }
    fn value(&self, signal: Signal, k: usize) -> f64 {
        self[k].get(signal)
    }
}
