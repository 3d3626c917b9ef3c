//! `[thrusters]`: the two on-off thrusters and their valves.

use std::fmt;

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The on-off thrusters: thruster1 pushes +x (on the left robot), thruster2 pushes -x (on the
/// right robot). Thruster i is on while its command passes `trigger` (paper eq. 4 and 9), with
/// the valve effects below.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThrustersConfig {
    /// Force f_m of an open thruster, in N: one number for both or `[thruster1, thruster2]`
    /// (default: `50.0`; each > 0).
    pub force: PerThruster,
    /// Trigger level f_t of the commanded force, in N: one number for both or
    /// `[thruster1, thruster2]` (default: `40.0`; each > 0).
    pub trigger: PerThruster,
    /// Schmitt-trigger half-width h, in N: on at `trigger + h`, off at `trigger - h`
    /// (default: `0.0`; >= 0 and < `trigger`).
    pub hysteresis: f64,
    /// Shortest time a thruster stays on once fired, in s; the minimum impulse bit is
    /// `force * min_on_time` (default: `0.0`; >= 0).
    pub min_on_time: f64,
    /// Delays [thruster1, thruster2] between command and thrust, in s (default: `[0.0, 0.0]`;
    /// >= 0).
    pub lag: [f64; 2],
    /// Specific impulse, in s, to convert impulse to propellant mass = impulse / (isp g0)
    /// (default: none, no propellant mass is reported; > 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub isp: Option<f64>,
    /// What the valves switch on: `"relay"`, the commands themselves (paper eq. 4, 9), or
    /// `"pwpf"`, the output of a pulse-width pulse-frequency modulator per thruster (default:
    /// `"relay"`).
    pub modulator: Modulator,
    /// PWPF filter gain km, 1 (default: `1.0`; > 0; `"pwpf"` only).
    pub km: f64,
    /// PWPF filter time constant tau, in s (default: `0.5`; > 0; `"pwpf"` only).
    pub tau: f64,
    /// PWPF Schmitt on-threshold u_on on the filter output, in N (default: `40.0`; > `u_off`;
    /// `"pwpf"` only).
    pub u_on: f64,
    /// PWPF Schmitt off-threshold u_off, in N (default: `10.0`; > 0; `"pwpf"` only).
    pub u_off: f64,
}

/// `[thrusters] modulator`: what the valves switch on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Modulator {
    /// The valve compares the command with its trigger (and hysteresis).
    #[default]
    Relay,
    /// The valve's Schmitt trigger (on at `u_on`, off at `u_off`) acts on the output `f` of
    /// the filter `tau f' = km (c - u) - f` of the command minus the delivered force.
    Pwpf,
}

impl ThrustersConfig {
    /// The PWPF modulator's default parameters `[km, tau (s), u_on (N), u_off (N)]`.
    pub const PWPF_DEFAULTS: [f64; 4] = [1.0, 0.5, 40.0, 10.0];
}

impl Default for ThrustersConfig {
    fn default() -> Self {
        Self {
            force: PerThruster::Both(50.0),
            trigger: PerThruster::Both(40.0),
            hysteresis: 0.0,
            min_on_time: 0.0,
            lag: [0.0, 0.0],
            isp: None,
            modulator: Modulator::Relay,
            km: Self::PWPF_DEFAULTS[0],
            tau: Self::PWPF_DEFAULTS[1],
            u_on: Self::PWPF_DEFAULTS[2],
            u_off: Self::PWPF_DEFAULTS[3],
        }
    }
}

/// A thruster parameter given once for both thrusters (a number) or per thruster
/// (`[thruster1, thruster2]`), in the parameter's unit. Written back as it was read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PerThruster {
    /// One value for both thrusters.
    Both(f64),
    /// `[thruster1, thruster2]`.
    Each([f64; 2]),
}

impl PerThruster {
    /// The values `[thruster1, thruster2]`.
    pub fn each(&self) -> [f64; 2] {
        match *self {
            PerThruster::Both(v) => [v, v],
            PerThruster::Each(a) => a,
        }
    }

    /// Thruster `i`'s value (`i` = 0 for thruster1, 1 for thruster2).
    pub fn get(&self, i: usize) -> f64 {
        self.each()[i]
    }

    /// The one value both thrusters share, if they do.
    pub fn uniform(&self) -> Option<f64> {
        let [a, b] = self.each();
        (a == b).then_some(a)
    }

    /// The key path of thruster `i`'s value under `key` (`"thrusters.force"`): the key itself
    /// when one value is given, `key[i]` when two are.
    pub fn path(&self, key: &str, i: usize) -> String {
        match self {
            PerThruster::Both(_) => key.to_owned(),
            PerThruster::Each(_) => format!("{key}[{i}]"),
        }
    }

    /// Indices of the distinct values to check: `[0]` for one value, `[0, 1]` for two.
    pub fn indices(&self) -> std::ops::Range<usize> {
        match self {
            PerThruster::Both(_) => 0..1,
            PerThruster::Each(_) => 0..2,
        }
    }
}

/// Equal to a number when both thrusters have that value.
impl PartialEq<f64> for PerThruster {
    fn eq(&self, other: &f64) -> bool {
        self.uniform() == Some(*other)
    }
}

impl From<f64> for PerThruster {
    fn from(v: f64) -> Self {
        PerThruster::Both(v)
    }
}

impl Serialize for PerThruster {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            PerThruster::Both(v) => s.serialize_f64(*v),
            PerThruster::Each(a) => a.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for PerThruster {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PerThruster;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number (both thrusters) or an array of length 2 of numbers ([thruster1, thruster2])")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<PerThruster, E> {
                Ok(PerThruster::Both(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<PerThruster, E> {
                Ok(PerThruster::Both(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<PerThruster, E> {
                Ok(PerThruster::Both(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<PerThruster, A::Error> {
                let mut a = [0.0; 2];
                for (i, slot) in a.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| de::Error::invalid_length(i, &"an array of length 2"))?;
                }
                Ok(PerThruster::Each(a))
            }
        }
        d.deserialize_any(V)
    }
}
