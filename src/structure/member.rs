//! Members: decks, pylons and cables, each with its nodes, interference lengths and section.

use crate::aero::SectionAero;

/// What kind of member a line of nodes is; it decides the loads (thesis §5.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MemberKind {
    /// A deck girder along the span: drag, lift and moment, self-excited forces.
    Deck,
    /// A pylon leg: vertical, drag only; its separations are vertical.
    Pylon,
    /// A stay or main cable: drag only, lumped to its two end nodes.
    Cable,
}

impl MemberKind {
    /// The name used in case files.
    pub fn name(&self) -> &'static str {
        match self {
            MemberKind::Deck => "deck",
            MemberKind::Pylon => "pylon",
            MemberKind::Cable => "cable",
        }
    }
}

/// A member of the structure.
#[derive(Clone, Debug)]
pub struct Member {
    pub name: String,
    pub kind: MemberKind,
    /// Indices into the model's node list, in order along the member.
    pub nodes: Vec<usize>,
    /// Interference length in m of each node (same order as `nodes`).
    pub interference_m: Vec<f64>,
    /// Section height h (deck) or diameter in m.
    pub depth_m: f64,
    /// Mass per length in kg/m, if given (for modal masses computed from the members).
    pub mass_kg_m: Option<f64>,
    /// Mass moment of inertia per length in kg m²/m, if given.
    pub inertia_kg_m2_m: Option<f64>,
    pub aero: SectionAero,
    /// Vortex-shedding and signature-turbulence data (thesis ch. 3), if the member has them.
    pub viv: Option<crate::aero::vortex::VivSection>,
}
