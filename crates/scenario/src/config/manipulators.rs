//! `[manipulators]`: how the arms touch the body, and whether the stroke ends are stops.

use serde::{Deserialize, Serialize};

/// How an arm holds the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Contact {
    /// A firm grasp: the arm pulls and pushes; at full extension it holds (default).
    #[default]
    Grasp,
    /// The arm can only press on the body; a tensile command gives zero force, and at full
    /// extension the contact opens when the body moves away.
    Push,
}

impl Contact {
    /// The name written in TOML.
    pub fn name(self) -> &'static str {
        match self {
            Contact::Grasp => "grasp",
            Contact::Push => "push",
        }
    }
}

/// `[manipulators]` (free flyers only): the contact model of both arms (docs/contacts.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ManipulatorsConfig {
    /// `"grasp"` or `"push"` (default: `"grasp"`).
    pub contact: Contact,
    /// Newton's coefficient of restitution at the stops, `d' after = -e d' before`
    /// (default: `0.0`; in [0, 1]).
    pub restitution: f64,
    /// Whether the stroke ends are physical stops (`d = 0`: the robot meets the body; with a
    /// grasp `d = reach`: the arm holds at full extension). `false` keeps the flag-only model:
    /// the distances may leave `[0, reach]`, which is reported as a violation (default: `true`).
    pub stops: bool,
}

impl Default for ManipulatorsConfig {
    fn default() -> Self {
        Self {
            contact: Contact::Grasp,
            restitution: 0.0,
            stops: true,
        }
    }
}
