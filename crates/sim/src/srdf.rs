//! The robot's SRDF (MoveIt's semantic robot description), as far as the simulator needs it:
//! its `<disable_collisions link1="…" link2="…"/>` pairs, which rapier then never tests.
//!
//! A vendor (or MoveIt's setup assistant, from thousands of sampled configurations) lists there
//! the link pairs that are joined, that can never reach each other, or whose collision shapes
//! overlap by construction (`reason="Default"`: the Panda's `panda_link5` and `panda_link7`,
//! whose hulls touch at rest though the real links do not). Testing such a pair costs a convex
//! contact query every step and, for the overlapping ones, applies forces no real arm feels.
//! Pinocchio's `removeCollisionPairs` and MoveIt's planning scene read the same elements.
//!
//! The pairs become rapier collision groups: each link named in a pair gets a membership bit
//! of its own and a filter without its partners' bits; every other collider keeps the default
//! groups (all bits), so links and world objects still collide as before.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use rapier3d::geometry::{Group, InteractionGroups, InteractionTestMode};
use rapier3d::pipeline::PhysicsWorld;

use crate::error::SimError;

/// How many distinct links `<disable_collisions>` may name: one collision-group bit each.
pub const MAX_SRDF_LINKS: usize = 32;

/// One `<disable_collisions>` element: two link names and where the element starts.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DisabledPair {
    pub(crate) link1: String,
    pub(crate) link2: String,
    line: u32,
    column: u32,
}

/// Reads the SRDF at `srdf` (relative to `base_dir`) and returns its disabled pairs.
pub(crate) fn read(srdf: &Path, base_dir: &Path) -> Result<(PathBuf, Vec<DisabledPair>), SimError> {
    let path = if srdf.is_absolute() {
        srdf.to_path_buf()
    } else {
        base_dir.join(srdf)
    };
    let error = |line: u32, column: u32, message: String| SimError::Srdf {
        path: path.clone(),
        line,
        column,
        message,
    };
    let text =
        std::fs::read_to_string(&path).map_err(|e| error(0, 0, format!("cannot read it: {e}")))?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| {
        let pos = e.pos();
        error(pos.row, pos.col, format!("not well-formed XML: {e}"))
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        let pos = doc.text_pos_at(root.range().start);
        return Err(error(
            pos.row,
            pos.col,
            format!(
                "the root element is `<{}>`; an SRDF's is `<robot>`",
                root.tag_name().name()
            ),
        ));
    }
    let mut pairs = Vec::new();
    for node in root
        .children()
        .filter(|n| n.has_tag_name("disable_collisions"))
    {
        let pos = doc.text_pos_at(node.range().start);
        let attribute = |name: &str| {
            node.attribute(name).map(str::to_string).ok_or_else(|| {
                error(
                    pos.row,
                    pos.col,
                    format!("`<disable_collisions>` without its `{name}` attribute"),
                )
            })
        };
        pairs.push(DisabledPair {
            link1: attribute("link1")?,
            link2: attribute("link2")?,
            line: pos.row,
            column: pos.col,
        });
    }
    Ok((path, pairs))
}

/// Gives the robot's colliders the collision groups that keep rapier from testing each pair
/// of `pairs`. `collider_links` names each robot collider's link; `urdf_links` is every link
/// of the URDF (a pair may name a link without a collider: there is nothing to filter then).
pub(crate) fn apply(
    world: &mut PhysicsWorld,
    path: &Path,
    pairs: &[DisabledPair],
    collider_links: &crate::sim::ColliderNames,
    urdf_links: &BTreeSet<&str>,
) -> Result<(), SimError> {
    let error = |pair: &DisabledPair, message: String| SimError::Srdf {
        path: path.to_path_buf(),
        line: pair.line,
        column: pair.column,
        message,
    };
    for pair in pairs {
        for link in [&pair.link1, &pair.link2] {
            if !urdf_links.contains(link.as_str()) {
                return Err(error(
                    pair,
                    format!(
                        "`<disable_collisions>` names link `{link}`, which the URDF does not have"
                    ),
                ));
            }
        }
    }
    let with_colliders: BTreeSet<&str> = collider_links.values().map(String::as_str).collect();
    let named: BTreeSet<&str> = pairs
        .iter()
        .flat_map(|p| [p.link1.as_str(), p.link2.as_str()])
        .filter(|l| with_colliders.contains(l))
        .collect();
    if named.len() > MAX_SRDF_LINKS
        && let Some(pair) = pairs.first()
    {
        return Err(error(
            pair,
            format!(
                "`<disable_collisions>` names {} links with colliders; at most {MAX_SRDF_LINKS} are supported",
                named.len()
            ),
        ));
    }
    let bit: BTreeMap<&str, u32> = named
        .iter()
        .enumerate()
        .map(|(i, l)| (*l, 1u32 << i))
        .collect();
    let mut filter: BTreeMap<&str, u32> = named.iter().map(|l| (*l, u32::MAX)).collect();
    for pair in pairs {
        let (a, b) = (pair.link1.as_str(), pair.link2.as_str());
        if let (Some(&bit_a), Some(&bit_b)) = (bit.get(a), bit.get(b)) {
            *filter.get_mut(a).expect("every named link has a filter") &= !bit_b;
            *filter.get_mut(b).expect("every named link has a filter") &= !bit_a;
        }
    }
    for (collider, link) in collider_links {
        let (Some(&memberships), Some(&filter)) =
            (bit.get(link.as_str()), filter.get(link.as_str()))
        else {
            continue;
        };
        if let Some(co) = world.colliders.get_mut(*collider) {
            co.set_collision_groups(InteractionGroups::new(
                Group::from_bits_retain(memberships),
                Group::from_bits_retain(filter),
                InteractionTestMode::And,
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;
    use std::path::{Path, PathBuf};

    use crate::spec::{InitialJoints, ObjectSpec};
    use crate::{MeshCollision, RobotSpec, Sim, WorldSpec};

    fn panda_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../robots/vendor/example-robot-data/robots/panda_description")
    }

    /// The vendor Panda as `scenarios/vendor-fig1/panda-nominal.toml` places it, over a table.
    fn panda(srdf: Option<PathBuf>) -> Sim {
        let joints: BTreeMap<String, f64> = [
            ("panda_joint1", 0.1604),
            ("panda_joint2", 0.0791),
            ("panda_joint3", 0.125),
            ("panda_joint4", -2.5018),
            ("panda_joint5", -0.0185),
            ("panda_joint6", 2.5802),
            ("panda_joint7", 1.0861),
            ("panda_finger_joint1", 0.02),
        ]
        .into_iter()
        .map(|(n, q)| (n.to_string(), q))
        .collect();
        let mut spec = WorldSpec::with_robot(RobotSpec {
            urdf: panda_dir().join("urdf/panda.urdf"),
            collision: MeshCollision::Hull,
            fuse_fixed_links: true,
            base_position: [0.0; 3],
            base_rpy: [0.0; 3],
            initial_joints: InitialJoints::Named(joints),
            posture: None,
            tool_link: "panda_hand_tcp".into(),
            sensor_link: "panda_hand".into(),
            package_paths: Vec::new(),
            srdf,
            tool: None,
        });
        spec.objects.push(ObjectSpec::fixed_box(
            "table",
            [1.2, 1.2, 0.05],
            [0.3, 0.0, -0.025],
        ));
        Sim::new(&spec, Path::new(".")).expect("the vendor Panda loads")
    }

    /// Every pair of robot colliders on different links, with their links, and whether rapier
    /// would test them; then every robot collider against the table.
    fn tested_pairs(sim: &Sim) -> (Vec<(String, String, bool)>, Vec<bool>) {
        let robot: Vec<_> = sim
            .collider_names
            .iter()
            .filter(|(_, name)| !sim.objects.contains_key(name.as_str()))
            .collect();
        let groups = |c| {
            sim.world
                .colliders
                .get(c)
                .expect("collider")
                .collision_groups()
        };
        let mut pairs = Vec::new();
        for (i, (c1, l1)) in robot.iter().enumerate() {
            for (c2, l2) in &robot[i + 1..] {
                if l1 != l2 {
                    let tested = groups(**c1).test(groups(**c2));
                    pairs.push(((*l1).clone(), (*l2).clone(), tested));
                }
            }
        }
        let table = sim.objects["table"].collider;
        let with_table = robot
            .iter()
            .map(|(c, _)| groups(**c).test(groups(table)))
            .collect();
        (pairs, with_table)
    }

    #[test]
    fn the_pairs_the_vendor_srdf_disables_and_no_others_are_left_untested() {
        let path = panda_dir().join("srdf/panda.srdf");
        let (_, listed) = super::read(&path, Path::new(".")).expect("the vendor SRDF reads");
        assert_eq!(listed.len(), 35, "panda.srdf has 35 <disable_collisions>");
        let disabled = |a: &str, b: &str| {
            listed
                .iter()
                .any(|p| (p.link1 == a && p.link2 == b) || (p.link1 == b && p.link2 == a))
        };
        let sim = panda(Some(path));
        let (pairs, with_table) = tested_pairs(&sim);
        assert!(pairs.iter().any(|(a, b, _)| disabled(a, b)));
        for (a, b, tested) in &pairs {
            assert_eq!(*tested, !disabled(a, b), "{a} – {b}");
        }
        assert!(
            pairs.iter().any(|(_, _, tested)| *tested),
            "some pairs stay"
        );
        assert!(
            with_table.iter().all(|t| *t),
            "every link still meets the table"
        );
    }

    #[test]
    fn without_an_srdf_every_pair_of_links_is_tested() {
        let (pairs, with_table) = tested_pairs(&panda(None));
        assert!(!pairs.is_empty());
        assert!(pairs.iter().all(|(_, _, tested)| *tested));
        assert!(with_table.iter().all(|t| *t));
    }
}
