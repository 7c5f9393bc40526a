//! The start configuration checked before the run: no two robot links that are not joined by
//! a joint (nor disabled by the robot's SRDF, [`crate::srdf`]) overlap, and no link overlaps a
//! world object.
//!
//! Rapier would resolve such an overlap at the first step with a contact impulse (a
//! kilonewton on the UR5e's forearm folded into its base), which a user then sees as a
//! force spike or a jump, not as the bad `initial_joints` or object placement it is.

use rapier3d::geometry::ColliderHandle;
use rapier3d::parry::query;

use crate::error::SimError;
use crate::sim::Sim;

/// Overlaps up to this depth are tolerated at the start, m: a tool resting on a surface or a
/// link modelled flush with its neighbour touches without pushing.
pub const START_OVERLAP_TOLERANCE_M: f64 = 1e-3;

/// One overlap found at the start: `first` is always a robot link.
#[derive(Debug, Clone, PartialEq)]
pub struct StartOverlap {
    /// The robot link.
    pub link: String,
    /// The other link or the object.
    pub other: String,
    /// Whether `other` is a world object (otherwise a robot link).
    pub other_is_object: bool,
    /// How deep the two interpenetrate, m.
    pub depth_m: f64,
}

impl Sim {
    /// Every overlap deeper than [`START_OVERLAP_TOLERANCE_M`] between robot links not joined
    /// by a joint, or between a link and an object, deepest first.
    pub fn start_overlaps(&self) -> Vec<StartOverlap> {
        // Neighbours as the URDF is written: a link fused into its parent's body is still
        // checked against the links it was not joined to.
        let robot: Vec<(usize, ColliderHandle)> = self
            .robot
            .link_bodies
            .iter()
            .enumerate()
            .flat_map(|(i, link)| link.colliders.iter().map(move |c| (i, *c)))
            .collect();
        let objects: Vec<ColliderHandle> = self.objects.values().map(|o| o.collider).collect();

        let mut found = Vec::new();
        let neighbours = &self.robot.link_neighbours;
        for (i, &(link1, c1)) in robot.iter().enumerate() {
            let others = robot[i + 1..]
                .iter()
                .filter(|(link2, _)| *link2 != link1 && !neighbours.contains(&(link1, *link2)))
                .map(|(_, c2)| (*c2, false))
                .chain(objects.iter().map(|c2| (*c2, true)));
            for (c2, other_is_object) in others {
                let Some(depth) = self.penetration(c1, c2) else {
                    continue;
                };
                let name = |c| self.collider_names.get(&c).cloned().unwrap_or_default();
                found.push(StartOverlap {
                    link: name(c1),
                    other: name(c2),
                    other_is_object,
                    depth_m: depth,
                });
            }
        }
        found.sort_by(|a, b| b.depth_m.total_cmp(&a.depth_m));
        found
    }

    /// How deep colliders `a` and `b` interpenetrate, if deeper than the tolerance.
    fn penetration(&self, a: ColliderHandle, b: ColliderHandle) -> Option<f64> {
        let (ca, cb) = (self.world.colliders.get(a)?, self.world.colliders.get(b)?);
        // A pair the SRDF disables never touches in the run either.
        if !ca.collision_groups().test(cb.collision_groups()) {
            return None;
        }
        let contact = query::contact(ca.position(), ca.shape(), cb.position(), cb.shape(), 0.0)
            .ok()
            .flatten()?;
        let depth = -f64::from(contact.dist);
        (depth > START_OVERLAP_TOLERANCE_M).then_some(depth)
    }

    /// [`Sim::start_overlaps`] as the error that refuses the world, if there is any.
    pub(crate) fn check_start_overlaps(&self) -> Result<(), SimError> {
        let overlaps = self.start_overlaps();
        let Some(deepest) = overlaps.first() else {
            return Ok(());
        };
        Err(SimError::StartOverlap {
            link: deepest.link.clone(),
            other: deepest.other.clone(),
            other_is_object: deepest.other_is_object,
            depth_m: deepest.depth_m,
            others: overlaps[1..]
                .iter()
                .map(|o| {
                    let kind = if o.other_is_object { "object" } else { "link" };
                    format!(
                        "link `{}` and {kind} `{}` by {:.1} mm",
                        o.link,
                        o.other,
                        o.depth_m * 1e3
                    )
                })
                .collect(),
        })
    }
}
