//! State and input layout (docs/model-format.md, "Coordinates and state").

use super::types::*;

/// Where one joint's coordinates and inputs sit in `q`, `v` and `u`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JointSlots {
    /// Index of this joint's first position coordinate in `q`.
    pub q: usize,
    /// Index of this joint's first velocity coordinate in `v`.
    pub v: usize,
    /// Index of this joint's input in `u`, if it is actuated.
    pub u: Option<usize>,
}

impl Model {
    /// Number of position coordinates (length of `q`).
    pub fn nq(&self) -> usize {
        self.joints.iter().map(|j| j.kind.nq()).sum()
    }

    /// Number of velocity coordinates (length of `v`).
    pub fn nv(&self) -> usize {
        self.joints.iter().map(|j| j.kind.nv()).sum()
    }

    /// Number of inputs (length of `u`): actuated joints, then loads.
    pub fn nu(&self) -> usize {
        self.joints.iter().filter(|j| j.is_actuated()).count()
            + self.loads.iter().map(|l| l.kind.nu()).sum::<usize>()
    }

    /// Offsets of every joint's coordinates, in joint order.
    pub fn joint_slots(&self) -> Vec<JointSlots> {
        let (mut q, mut v, mut u) = (0, 0, 0);
        self.joints
            .iter()
            .map(|j| {
                let slots = JointSlots { q, v, u: j.is_actuated().then_some(u) };
                q += j.kind.nq();
                v += j.kind.nv();
                if j.is_actuated() {
                    u += 1;
                }
                slots
            })
            .collect()
    }

    /// Offset in `u` of each load's first input, in load order.
    pub fn load_input_offsets(&self) -> Vec<usize> {
        let mut u = self.joints.iter().filter(|j| j.is_actuated()).count();
        self.loads
            .iter()
            .map(|l| {
                let at = u;
                u += l.kind.nu();
                at
            })
            .collect()
    }

    /// `<joint>.<coordinate>` for every entry of `q`.
    pub fn q_names(&self) -> Vec<String> {
        self.joints
            .iter()
            .flat_map(|j| j.kind.q_names().iter().map(move |c| format!("{}.{c}", j.name)))
            .collect()
    }

    /// `<joint>.<coordinate>` for every entry of `v`.
    pub fn v_names(&self) -> Vec<String> {
        self.joints
            .iter()
            .flat_map(|j| j.kind.v_names().iter().map(move |c| format!("{}.{c}", j.name)))
            .collect()
    }

    /// Input names in `u` order: `<joint>.torque` / `<joint>.force` for actuated
    /// joints, then `<load>` for force loads and `<load>.x|y|z` for torque loads.
    pub fn u_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .joints
            .iter()
            .filter(|j| j.is_actuated())
            .filter_map(|j| Some(format!("{}.{}", j.name, j.kind.model().input_name()?)))
            .collect();
        for l in &self.loads {
            match l.kind {
                LoadKind::Force { .. } => names.push(l.name.clone()),
                LoadKind::Torque => {
                    names.extend(["x", "y", "z"].iter().map(|c| format!("{}.{c}", l.name)))
                }
            }
        }
        names
    }

    /// Index of the joint whose child is `body` (every body has exactly one).
    pub fn joint_of(&self, body: BodyId) -> usize {
        self.joints
            .iter()
            .position(|j| j.child == body)
            .expect("validated model: every body is the child of one joint")
    }

    /// Bodies from the root to `body` inclusive (the body's ancestry, thesis §4.1).
    pub fn chain_to(&self, body: BodyId) -> Vec<BodyId> {
        let mut chain = vec![body];
        let mut at = body;
        while let Parent::Body(p) = self.joints[self.joint_of(at)].parent {
            chain.push(p);
            at = p;
        }
        chain.reverse();
        chain
    }

    /// The neutral configuration: zero displacements, identity attitudes.
    pub fn neutral_q(&self) -> Vec<f64> {
        self.joints.iter().flat_map(|j| j.kind.model().neutral_q().iter().copied()).collect()
    }

    /// Per quaternion of the state: `(index in q of its first entry, index in
    /// v of the angular velocity that drives it)` (the contract's quaternion slots).
    pub fn quaternion_slots(&self) -> Vec<(usize, usize)> {
        self.joints
            .iter()
            .zip(self.joint_slots())
            .filter_map(|(j, s)| {
                let m = j.kind.model();
                Some((s.q + m.quaternion_at()?, s.v + m.quaternion_rate_at()?))
            })
            .collect()
    }

    /// Index in `q` of the first entry of every quaternion.
    pub fn quaternion_offsets(&self) -> Vec<usize> {
        self.quaternion_slots().into_iter().map(|(q, _)| q).collect()
    }

    /// Initial state `(q, v)` from `[initial]`; neutral / zero elsewhere.
    pub fn initial_state(&self) -> (Vec<f64>, Vec<f64>) {
        let slots = self.joint_slots();
        let mut q = self.neutral_q();
        let mut v = vec![0.0; self.nv()];
        for init in &self.initial {
            let s = slots[init.joint];
            q[s.q..s.q + init.q.len()].copy_from_slice(&init.q);
            v[s.v..s.v + init.v.len()].copy_from_slice(&init.v);
        }
        (q, v)
    }

    /// The body named `name`.
    pub fn body_index(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Index in [`Model::joints`] of the joint named `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}

impl Joint {
    /// Whether the joint has an input: actuated and revolute or prismatic.
    pub fn is_actuated(&self) -> bool {
        self.actuated && self.kind.model().input_name().is_some()
    }
}
