//! Fixtures from URDF files: a jig, a hole block, a table with its parts, described as a URDF
//! whose links become fixed world objects.
//!
//! A `[[world.fixtures]]` entry names a URDF and where its root stands. The file is read as a
//! robot's is ([`crate::urdf::parse`]: xacro refused, `package://` resolved, the links checked
//! to be a tree), each link is placed by the URDF's kinematics, and each link with a
//! `<collision>` becomes one fixed [`ObjectSpec`], named after the link (with the entry's
//! `name` as a prefix: `jig_base`), its shape the collision's box, cylinder, sphere or mesh
//! (read as a mesh object's is, [`ObjectSpec::load_mesh`]). From then on a fixture's objects
//! are objects like any other: goals and invariants name them, contacts are reported with
//! them, recorders draw them, the start-overlap check sees them.
//!
//! What a fixture may not hold, each refused with the element at fault: a joint that moves
//! (a fixture is fixed; a drawer that slides is a movable object with its own joint), a link
//! with more than one `<collision>` (one link is one object; give each part its own link,
//! joined by a fixed joint), a capsule (world objects have none), and a URDF with no
//! `<collision>` at all.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rapier3d_urdf::urdf_rs::{Geometry, JointType};
use serde::Deserialize;

use crate::convert::iso_from_xyz_rpy;
use crate::error::SimError;
use crate::mesh::{MeshCollision, MeshSpec};
use crate::spec::{ObjectSpec, ShapeSpec, SpecProblem, WorldSpec};
use crate::urdf;

/// A fixed fixture read from a URDF. In TOML:
///
/// ```toml
/// [[world.fixtures]]
/// urdf = "fixture/hole_fixture.urdf"
/// position = [0.55, 0.133, 0.0]
/// ```
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixtureSpec {
    /// The URDF file; a relative path is resolved against the scenario file's directory, as
    /// the robot's is.
    pub urdf: PathBuf,
    /// A prefix for the objects' names: `name = "jig"` names link `base`'s object `jig_base`
    /// (an underscore, so that a program can name it: object names are identifiers). Default
    /// none: each object is named as its link.
    #[serde(default)]
    pub name: Option<String>,
    /// Where the URDF's root link stands in the world, m.
    pub position: [f64; 3],
    /// Orientation of the root link (roll, pitch, yaw), rad. Default 0.
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Extra directories for `package://` mesh URIs, as the robot's `package_paths`.
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
    /// The friction of every object of the fixture. Default [`crate::DEFAULT_FRICTION`].
    #[serde(default)]
    pub friction: Option<f64>,
    /// The collider of every mesh of the fixture, as a fixed mesh object's. Default
    /// [`MeshCollision::Trimesh`].
    #[serde(default)]
    pub collision: Option<MeshCollision>,
    /// The objects once loaded.
    #[serde(skip)]
    loaded: LoadedFixture,
}

/// A fixture's objects, shared by every clone of its spec. Equality ignores them: the file
/// and the placement say what the fixture is.
#[derive(Clone, Default)]
struct LoadedFixture(Option<Arc<Vec<ObjectSpec>>>);

impl PartialEq for LoadedFixture {
    fn eq(&self, _: &LoadedFixture) -> bool {
        true
    }
}

impl std::fmt::Debug for LoadedFixture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            Some(objects) => write!(f, "{} objects", objects.len()),
            None => f.write_str("not loaded"),
        }
    }
}

impl FixtureSpec {
    /// A fixture from `urdf` with its root at `position`, not yet loaded.
    pub fn new(urdf: impl Into<PathBuf>, position: [f64; 3]) -> FixtureSpec {
        FixtureSpec {
            urdf: urdf.into(),
            name: None,
            position,
            rpy: [0.0; 3],
            package_paths: Vec::new(),
            friction: None,
            collision: None,
            loaded: LoadedFixture::default(),
        }
    }

    /// Reads the URDF and its meshes once (relative paths against `base_dir`) and keeps the
    /// objects it describes; a fixture already loaded is left as it is. The scenario loader
    /// calls it for every fixture, [`crate::Sim::new`] for one it is given unloaded.
    pub fn load(&mut self, base_dir: &Path) -> Result<(), SimError> {
        if self.loaded.0.is_none() {
            self.loaded = LoadedFixture(Some(Arc::new(self.build(base_dir)?)));
        }
        Ok(())
    }

    /// The objects of a loaded fixture, in the URDF's order of links; none before
    /// [`FixtureSpec::load`].
    pub fn objects(&self) -> &[ObjectSpec] {
        self.loaded.0.as_deref().map_or(&[], Vec::as_slice)
    }

    /// The name of link `link`'s object.
    pub fn object_name(&self, link: &str) -> String {
        match &self.name {
            Some(prefix) => format!("{prefix}_{link}"),
            None => link.to_string(),
        }
    }

    /// The objects of the fixture, read now.
    fn build(&self, base_dir: &Path) -> Result<Vec<ObjectSpec>, SimError> {
        let resolved = urdf::parse(&self.urdf, base_dir, &self.package_paths)?;
        let (path, robot) = (&resolved.path, &resolved.robot);
        let invalid = |element: String, message: String| SimError::UrdfInvalid {
            path: path.clone(),
            element,
            message,
        };
        if let Some(j) = robot
            .joints
            .iter()
            .find(|j| j.joint_type != JointType::Fixed)
        {
            return Err(invalid(
                format!("joint `{}`", j.name),
                format!(
                    "is {:?}: a fixture's joints are all fixed (a part that moves is a movable \
                     object of the world, with its own `joint`)",
                    j.joint_type
                )
                .to_lowercase(),
            ));
        }
        let frames = urdf::zero_config_frames(robot);
        let world_from_root = iso_from_xyz_rpy(self.position, self.rpy);
        let mut objects = Vec::new();
        for link in robot.links.iter().filter(|l| !l.collision.is_empty()) {
            let element = || format!("link `{}`", link.name);
            if link.collision.len() > 1 {
                return Err(invalid(
                    element(),
                    format!(
                        "has {} `<collision>` elements: a fixture's link is one object; give \
                         each part a link of its own, joined by a fixed joint",
                        link.collision.len()
                    ),
                ));
            }
            let collision = &link.collision[0];
            let shape = match &collision.geometry {
                Geometry::Box { size } => ShapeSpec::Box { size: size.0 },
                Geometry::Cylinder { radius, length } => ShapeSpec::Cylinder {
                    radius: *radius,
                    height: *length,
                },
                Geometry::Sphere { radius } => ShapeSpec::Sphere { radius: *radius },
                Geometry::Mesh { filename, scale } => ShapeSpec::Mesh(MeshSpec {
                    scale: scale.map_or([1.0; 3], |s| s.0),
                    collision: self.collision,
                    ..MeshSpec::new(filename)
                }),
                other => {
                    return Err(invalid(
                        element(),
                        format!(
                            "has a {other:?} collision: a fixture's shapes are boxes, \
                             cylinders, spheres and meshes"
                        ),
                    ));
                }
            };
            let frame = frames.get(&link.name).copied().unwrap_or_default();
            let origin = iso_from_xyz_rpy(collision.origin.xyz.0, collision.origin.rpy.0);
            let pose = world_from_root * frame * origin;
            let (roll, pitch, yaw) = pose.rotation.euler_angles();
            let mut object = ObjectSpec {
                shape,
                rpy: [roll, pitch, yaw],
                friction: self.friction,
                ..ObjectSpec::fixed_box(
                    &self.object_name(&link.name),
                    [0.0; 3],
                    pose.translation.vector.into(),
                )
            };
            if let Some(SpecProblem {
                path: keys,
                message,
            }) = object.check().into_iter().next()
            {
                return Err(invalid(element(), format!("{}: {message}", keys.join("."))));
            }
            // The mesh's filename is absolute once resolved.
            object.load_mesh(base_dir)?;
            objects.push(object);
        }
        if objects.is_empty() {
            return Err(invalid(
                "`<robot>`".into(),
                "no link has a `<collision>`: the fixture would add nothing to the world".into(),
            ));
        }
        Ok(objects)
    }

    /// Every number of the entry outside its bounds; paths are relative to the entry (the
    /// objects' own are checked when the URDF is read).
    pub fn check(&self) -> Vec<SpecProblem> {
        let mut found = Vec::new();
        let mut push = |key: String, r: Result<(), String>| {
            if let Err(message) = r {
                found.push(SpecProblem {
                    path: key.split('.').map(String::from).collect(),
                    message,
                });
            }
        };
        for (i, x) in self.position.iter().enumerate() {
            push(
                format!("position.{i}"),
                ObjectSpec::POSITION_M.check("position", *x, "m"),
            );
        }
        for (i, x) in self.rpy.iter().enumerate() {
            push(
                format!("rpy.{i}"),
                ObjectSpec::ANGLE_RAD.check("rpy", *x, "rad"),
            );
        }
        if let Some(f) = self.friction {
            push(
                "friction".into(),
                ObjectSpec::FRICTION.check("friction", f, ""),
            );
        }
        found
    }
}

impl WorldSpec {
    /// Every object of the world: the spec's own, then each loaded fixture's
    /// ([`FixtureSpec::objects`]).
    pub fn all_objects(&self) -> impl Iterator<Item = &ObjectSpec> {
        self.objects
            .iter()
            .chain(self.fixtures.iter().flat_map(FixtureSpec::objects))
    }
}
