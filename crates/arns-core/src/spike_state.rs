//! The generalized pain spiking state s = [p, r, r_v, ξ] (Eq. (14)) and its channels: the
//! spiking stage's output, the interpretation's input, and the type of every gain vector and
//! threshold of the configuration. A leaf module (it imports no other module of the crate),
//! so that `config`, `spiking`, `interpretation` and `control` can all use it without an
//! import cycle; `spiking` re-exports it.

use serde::{Deserialize, Serialize};
use std::ops::{Index, IndexMut};

/// A channel of the spiking state s (Eq. (14)).
///
/// The state is extensible: add a variant here (e.g. temperature); [`Channel::COUNT`],
/// [`Channel::ALL`] and the names follow from the variants, and every gain vector and
/// threshold follows, since they are all [`SpikeState`]s. The JSON name (serde) and the
/// display name (strum) are the same; a test checks every variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
#[derive(strum::Display, strum::IntoStaticStr, strum::EnumCount, strum::VariantArray)]
#[strum(serialize_all = "snake_case")]
pub enum Channel {
    /// Compressive-stress spiking p(σ), Eq. (4). Counts.
    P,
    /// Penetration-depth spiking r(δ), Eq. (1). Counts.
    R,
    /// Penetration-velocity spiking r_v = |ṙ|, Eq. (3). Counts per second.
    #[serde(rename = "r_v")]
    #[strum(serialize = "r_v")]
    Rv,
    /// Repetitiveness ξ, Eq. (7). Dimensionless.
    Xi,
}

impl Channel {
    /// Number of channels.
    pub const COUNT: usize = <Channel as strum::EnumCount>::COUNT;
    /// All channels in the order of Eq. (14): [p, r, r_v, ξ].
    pub const ALL: &'static [Channel] = <Channel as strum::VariantArray>::VARIANTS;

    /// Index in the state vector (Eq. (14) order).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// JSON / display name (`p`, `r`, `r_v`, `xi`).
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// The generalized pain spiking state s = [p(σ), r(δ), r_v, ξ]ᵀ ≥ 0 (Eq. (14)), indexed by
/// [`Channel`]. Gain vectors (k_q, k_K, k_τ) and thresholds (s1, s2, s3) use the same type.
///
/// JSON: an object with the channel names, missing channels are 0:
/// `{"p": 0.05}` is k_q = [0.05, 0, 0, 0].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(from = "SpikeStateRepr", into = "SpikeStateRepr")]
pub struct SpikeState {
    values: [f64; Channel::COUNT],
}

#[derive(Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
struct SpikeStateRepr {
    #[serde(default)]
    #[cfg_attr(feature = "schema", schemars(range(min = 0.0)))]
    p: f64,
    #[serde(default)]
    #[cfg_attr(feature = "schema", schemars(range(min = 0.0)))]
    r: f64,
    #[serde(default)]
    #[cfg_attr(feature = "schema", schemars(range(min = 0.0)))]
    r_v: f64,
    #[serde(default)]
    #[cfg_attr(feature = "schema", schemars(range(min = 0.0)))]
    xi: f64,
}

impl From<SpikeStateRepr> for SpikeState {
    fn from(r: SpikeStateRepr) -> Self {
        SpikeState {
            values: [r.p, r.r, r.r_v, r.xi],
        }
    }
}
impl From<SpikeState> for SpikeStateRepr {
    fn from(s: SpikeState) -> Self {
        let [p, r, r_v, xi] = s.values;
        SpikeStateRepr { p, r, r_v, xi }
    }
}

impl SpikeState {
    /// All channels zero.
    pub const ZERO: SpikeState = SpikeState {
        values: [0.0; Channel::COUNT],
    };

    /// From values in Eq. (14) order [p, r, r_v, ξ].
    pub const fn new(values: [f64; Channel::COUNT]) -> Self {
        SpikeState { values }
    }

    /// One channel set, the others zero.
    pub fn from_channel(c: Channel, v: f64) -> Self {
        let mut s = Self::ZERO;
        s[c] = v;
        s
    }

    /// Values in Eq. (14) order.
    pub fn as_array(&self) -> &[f64; Channel::COUNT] {
        &self.values
    }

    /// Scalar product k·s (the scalar gains of Eqs. (17), (20), (22)).
    pub fn dot(&self, other: &SpikeState) -> f64 {
        self.values
            .iter()
            .zip(other.values.iter())
            .map(|(a, b)| a * b)
            .sum()
    }

    /// True when every channel is exactly zero (the paper's "s = 0").
    pub fn is_zero(&self) -> bool {
        self.values.iter().all(|v| *v == 0.0)
    }
}

impl Index<Channel> for SpikeState {
    type Output = f64;
    fn index(&self, c: Channel) -> &f64 {
        &self.values[c.index()]
    }
}
impl IndexMut<Channel> for SpikeState {
    fn index_mut(&mut self, c: Channel) -> &mut f64 {
        &mut self.values[c.index()]
    }
}
