//! The contacts rapier hands its solver but cannot push in the coming step, left out of it.
//!
//! rapier 0.36 keeps a contact point for the solver while the two surfaces are within its
//! prediction distance (2 cm at a length unit of 1 m): a *speculative* contact, whose normal
//! constraint lets the surfaces close that gap within the step and pushes only if they would
//! close more. A probe's shaft 15 mm above the table it slides on, or a ball tip approaching a
//! wall, so gets constraint rows in every step: for a contact with a link of the arm, three LU
//! solves with the multibody's mass matrix and three rows in every solver iteration, with
//! impulses that stay zero. [`InertContacts`] drops such a point before the solver sees it when
//! it is more than [`INERT_GAP_M`] apart, stays so at twice its approach speed over the step,
//! and has no impulse to warm-start from (rapier marks it new: its last impulse is zero): its
//! rows could not have pushed, so the solve is the same without them, up to the order in which
//! the solver applies the other rows (its colouring and batches depend on which rows there are;
//! BENCHMARKS.md, "Constraints that cannot act"). The narrow phase is untouched: the manifold
//! keeps the point, and the next step judges it again.

use rapier3d::dynamics::RigidBodySet;
use rapier3d::geometry::{ContactId, NEW_CONTACT_BIT, SolverContact};
use rapier3d::math::Vector;
use rapier3d::pipeline::{
    ActiveHooks, ContactModificationContext, ModifiableContacts, PhysicsHooks,
};
use rapier3d::prelude::RigidBodyHandle;

/// A speculative contact point farther apart than this (m) may be left out of the solve.
pub(crate) const INERT_GAP_M: f32 = 0.002;

/// A point is left out only if it stays [`INERT_GAP_M`] apart at this many times the speed
/// its surfaces approach each other at the step's start.
pub(crate) const APPROACH_MARGIN: f32 = 2.0;

/// The hooks every collider of the world activates (robot links and objects).
pub(crate) const HOOKS: ActiveHooks = ActiveHooks::MODIFY_SOLVER_CONTACTS;

/// The hook that leaves inert speculative contacts out of the solve (see the module docs).
pub(crate) struct InertContacts {
    /// The step, s (the world's `dt`; zero for a step that only refreshes the queries).
    pub(crate) dt: f32,
}

impl PhysicsHooks for InertContacts {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let ModifiableContacts::Rigid(manifold) = &mut context.contacts else {
            return;
        };
        let normal = *manifold.normal;
        let bodies = context.bodies;
        let (body1, body2) = (context.rigid_body1, context.rigid_body2);
        manifold
            .solver_contacts
            .retain(|contact| !is_inert(contact, normal, bodies, body1, body2, self.dt));
    }
}

/// Whether `contact` (world-space anchors, as inside the hook) can be left out of this step's
/// solve: never pushed before (no warm start), more than [`INERT_GAP_M`] apart, and still so
/// after the step at twice the speed the surfaces approach each other along `normal` now.
fn is_inert(
    contact: &SolverContact,
    normal: Vector,
    bodies: &RigidBodySet,
    body1: Option<RigidBodyHandle>,
    body2: Option<RigidBodyHandle>,
    dt: f32,
) -> bool {
    let never_pushed = contact.contact_id[0] & NEW_CONTACT_BIT as ContactId != 0;
    if !never_pushed || contact.dist.is_nan() || contact.dist <= INERT_GAP_M {
        return false;
    }
    let velocity = |body: Option<RigidBodyHandle>, at: Vector| {
        body.and_then(|b| bodies.get(b))
            .map_or(Vector::ZERO, |rb| rb.velocity_at_point(at))
    };
    // Negative while they approach, as rapier's own speculative test reads it.
    let separating =
        (velocity(body2, contact.anchor2) - velocity(body1, contact.anchor1)).dot(normal);
    !separating.is_nan() && contact.dist + APPROACH_MARGIN * separating.min(0.0) * dt > INERT_GAP_M
}

#[cfg(test)]
mod tests {
    use crate::{Sim, WorldSpec};
    use nalgebra::Vector3;
    use std::path::Path;

    /// Solver contact points between the world's colliders after the last step.
    fn solver_points(sim: &Sim) -> usize {
        let pairs = sim.world.narrow_phase.contact_pairs();
        pairs
            .flat_map(|p| {
                p.solver_manifolds()
                    .iter()
                    .map(|m| m.data.solver_contacts.len())
            })
            .sum()
    }

    /// The bundled probe lowered onto the table at 5 cm/s and pressed on it, then slid along
    /// it: the wrench, the joints and the number of solver contact points after every step.
    fn press_and_slide(every_speculative_contact: bool) -> Vec<([f64; 3], Vec<f64>, usize)> {
        let spec = WorldSpec::ur5e_probe_over_table();
        let mut sim = Sim::new(&spec, Path::new(".")).expect("the bundled world loads");
        sim.every_speculative_contact = every_speculative_contact;
        let mut out = Vec::new();
        sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.05), Vector3::zeros());
        for step in 0..5000 {
            if step == 4000 {
                sim.command_tool_twist(Vector3::new(0.05, 0.0, -0.002), Vector3::zeros());
            }
            sim.step();
            let f = sim.wrench().force_world_n;
            out.push(([f.x, f.y, f.z], sim.joint_positions(), solver_points(&sim)));
        }
        out
    }

    #[test]
    fn leaving_out_inert_speculative_contacts_changes_no_bit_of_a_multibody_press() {
        let hooked = press_and_slide(false);
        let every = press_and_slide(true);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (step, (a, b)) in hooked.iter().zip(&every).enumerate() {
            assert_eq!(bits(&a.0), bits(&b.0), "the wrench at step {step}");
            assert_eq!(bits(&a.1), bits(&b.1), "the joints at step {step}");
            assert!(a.2 <= b.2, "step {step}: more points with the hook");
        }
        // It touched and pressed, and the solver had fewer points to solve on the way.
        let pressed = hooked.iter().filter(|s| s.0[2] > 1.0).count();
        assert!(pressed > 1000, "pressed in {pressed} steps");
        let left_out: usize = every.iter().zip(&hooked).map(|(b, a)| b.2 - a.2).sum();
        assert!(left_out > 1000, "{left_out} points left out over the run");
    }
}
