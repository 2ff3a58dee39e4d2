//! The structural model: nodes, members (deck, pylon, cable), mode shapes with mass
//! normalisation, interference lengths and the load-lumping correction (thesis §2.3.4, app. A).
//!
//! Nodal DOFs are (ξ, η, θ): along-wind, vertical positive down, rotation positive nose-up
//! (SPEC-NOTES §1). Mode-shape rows are `3·node + dof`.

pub mod frame;
pub mod geometry;
pub mod lumping;
pub mod member;
pub mod modes;

pub use frame::WindFrame;
pub use member::{Member, MemberKind};
pub use modes::{ModalMass, Modes};

/// A node of the model, with its coordinates in m in the case's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub id: i64,
    pub position: [f64; 3],
}

/// The whole structural model of a case.
#[derive(Clone, Debug)]
pub struct Model {
    pub nodes: Vec<Node>,
    pub members: Vec<Member>,
    pub modes: Modes,
    pub frame: WindFrame,
}

impl Model {
    /// Index of the node with id `id`.
    pub fn node_index(&self, id: i64) -> Option<usize> {
        self.nodes.iter().position(|n| n.id == id)
    }
}
