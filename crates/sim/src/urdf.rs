//! Loading a URDF into rapier: path and `package://` resolution, mesh checks, link frames.
//!
//! `rapier3d-urdf` does the conversion to bodies and multibody joints; this module adds what a
//! user with a vendor's file needs: mesh URIs resolved through a package search path, a clear
//! error for every missing or unloadable mesh, and the frame of every URDF link, including the
//! empty frame-only links (`tool0`, `ft_sensor`) that the converter merges into their neighbours.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use nalgebra::Isometry3;
use rapier3d::geometry::MeshConverter;
use rapier3d::math::Vector;
use rapier3d_urdf::urdf_rs::{self, Geometry, JointType, Robot};

use crate::convert::iso_from_xyz_rpy;
use crate::error::SimError;
use crate::mesh::MeshCollision;
use crate::spec::{ShapeSpec, ToolMountSpec};

/// A parsed URDF whose mesh filenames have been replaced by existing absolute paths.
pub(crate) struct ResolvedUrdf {
    pub path: PathBuf,
    pub robot: Robot,
}

/// Resolves `urdf` against `base_dir`, reads it, parses it, resolves every collision mesh and
/// checks that each becomes a `collision` collider (the robot's: [`crate::RobotSpec::collision`]).
pub(crate) fn load(
    urdf: &Path,
    base_dir: &Path,
    package_paths: &[PathBuf],
    collision: MeshCollision,
    tool: Option<&ToolMountSpec>,
) -> Result<ResolvedUrdf, SimError> {
    let mut resolved = parse(urdf, base_dir, package_paths)?;
    if let Some(tool) = tool {
        mount(&mut resolved, tool)?;
    }
    let converter = collision.converter();
    for link in &resolved.robot.links {
        for c in &link.collision {
            if let Geometry::Mesh { filename, scale } = &c.geometry {
                let scale = scale.map_or([1.0; 3], |s| s.0);
                check_mesh(
                    &resolved.path,
                    &link.name,
                    Path::new(filename),
                    scale,
                    &converter,
                )?;
            }
        }
    }
    Ok(resolved)
}

/// Adds `[world.robot.tool]` to the parsed URDF: a link joined to its parent by a fixed joint,
/// with the tool's shape as its collision and a solid's inertia for its mass, so that the
/// converter, the sensor's subtree and the recording treat it as any link of the file.
fn mount(resolved: &mut ResolvedUrdf, tool: &ToolMountSpec) -> Result<(), SimError> {
    let robot = &mut resolved.robot;
    let err = |key, message| SimError::ToolMount {
        path: resolved.path.clone(),
        key,
        message,
    };
    if !robot.links.iter().any(|l| l.name == tool.parent) {
        return Err(err(
            "parent",
            format!(
                "the tool is mounted on `{}`, which is not a link of the URDF",
                tool.parent
            ),
        ));
    }
    if robot.links.iter().any(|l| l.name == tool.name) {
        return Err(err(
            "name",
            format!(
                "the tool's name `{}` is a link of the URDF already: give it another `name`",
                tool.name
            ),
        ));
    }
    let zero = urdf_rs::Pose::default();
    let (collision, inertial) = match &tool.shape {
        None => (Vec::new(), urdf_rs::Inertial::default()),
        Some(shape) => {
            let m = tool.mass_kg.unwrap_or(ToolMountSpec::DEFAULT_MASS_KG);
            // Solid bodies' inertia about their centre.
            let (geometry, [ixx, iyy, izz]) = match *shape {
                ShapeSpec::Box { size: [x, y, z] } => (
                    Geometry::Box {
                        size: urdf_rs::Vec3([x, y, z]),
                    },
                    [
                        m * (y * y + z * z) / 12.0,
                        m * (x * x + z * z) / 12.0,
                        m * (x * x + y * y) / 12.0,
                    ],
                ),
                ShapeSpec::Cylinder { radius, height } => {
                    let side = m * (3.0 * radius * radius + height * height) / 12.0;
                    (
                        Geometry::Cylinder {
                            radius,
                            length: height,
                        },
                        [side, side, m * radius * radius / 2.0],
                    )
                }
                ShapeSpec::Sphere { radius } => {
                    (Geometry::Sphere { radius }, [0.4 * m * radius * radius; 3])
                }
                // Refused by the spec's check.
                ShapeSpec::Mesh(_) => {
                    return Err(err(
                        "shape",
                        "a mounted tool's shape cannot be a mesh".into(),
                    ));
                }
            };
            let collision = vec![urdf_rs::Collision {
                name: None,
                origin: zero.clone(),
                geometry,
            }];
            let inertial = urdf_rs::Inertial {
                origin: zero.clone(),
                mass: urdf_rs::Mass { value: m },
                inertia: urdf_rs::Inertia {
                    ixx,
                    ixy: 0.0,
                    ixz: 0.0,
                    iyy,
                    iyz: 0.0,
                    izz,
                },
            };
            (collision, inertial)
        }
    };
    robot.links.push(urdf_rs::Link {
        name: tool.name.clone(),
        inertial,
        visual: Vec::new(),
        collision,
    });
    robot.joints.push(urdf_rs::Joint {
        name: format!("{}_mount", tool.name),
        joint_type: JointType::Fixed,
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3(tool.xyz),
            rpy: urdf_rs::Vec3(tool.rpy),
        },
        parent: urdf_rs::LinkName {
            link: tool.parent.clone(),
        },
        child: urdf_rs::LinkName {
            link: tool.name.clone(),
        },
        axis: urdf_rs::Axis::default(),
        limit: urdf_rs::JointLimit::default(),
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    });
    Ok(())
}

/// Resolves `urdf` against `base_dir`, reads it, refuses xacro, parses it, checks that its
/// links are a tree and replaces every collision mesh's filename with the existing file it
/// resolves to; the meshes are not read. What a robot ([`load`]) and a fixture
/// ([`crate::FixtureSpec`]) share.
pub(crate) fn parse(
    urdf: &Path,
    base_dir: &Path,
    package_paths: &[PathBuf],
) -> Result<ResolvedUrdf, SimError> {
    let path = if urdf.is_absolute() {
        urdf.to_path_buf()
    } else {
        base_dir.join(urdf)
    };
    let text = std::fs::read_to_string(&path).map_err(|source| SimError::UrdfRead {
        path: path.clone(),
        source,
    })?;
    if let Some((line, column, construct)) = find_xacro(&text) {
        return Err(SimError::UrdfXacro {
            path,
            line,
            column,
            construct: construct.to_string(),
        });
    }
    let mut robot = urdf_rs::read_from_string(&text).map_err(|e| SimError::UrdfParse {
        path: path.clone(),
        message: e.to_string(),
    })?;
    check_tree(&path, &robot)?;
    check_collision_sizes(&path, &robot)?;

    let search = search_path(&path, base_dir, package_paths);
    let urdf_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    for link in &mut robot.links {
        for collision in &mut link.collision {
            if let Geometry::Mesh { filename, .. } = &mut collision.geometry {
                let mesh_path = resolve_mesh(&path, &link.name, filename, &urdf_dir, &search)?;
                *filename = mesh_path.to_string_lossy().into_owned();
            }
        }
    }
    Ok(ResolvedUrdf { path, robot })
}

/// The first xacro construct outside XML comments, as `(line, column, construct)`, 1-based.
///
/// An `xmlns:xacro` declaration alone is not one: xacro's own output often keeps it on
/// `<robot>`, and many vendors ship such expanded files. What still needs xacro is an element
/// of its namespace (`<xacro:macro>`, `<xacro:include>`, `<xacro:property>`) or a
/// substitution (`${…}`, `$(find …)`, `$(arg …)`), which no URDF parser expands.
pub(crate) fn find_xacro(text: &str) -> Option<(usize, usize, &'static str)> {
    const CONSTRUCTS: [&str; 4] = ["<xacro:", "</xacro:", "${", "$("];
    let mut i = 0;
    while i < text.len() {
        let rest = &text[i..];
        if rest.starts_with("<!--") {
            i += rest.find("-->").map_or(rest.len(), |end| end + 3);
            continue;
        }
        if let Some(construct) = CONSTRUCTS.iter().find(|c| rest.starts_with(**c)) {
            let before = &text[..i];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            return Some((line, column, construct));
        }
        i += rest.chars().next().map_or(1, char::len_utf8);
    }
    None
}

/// What urdf-rs accepts but the simulator cannot build: joints naming links that do not exist
/// (the converter would panic), links that are not a tree, impossible masses and inertias.
fn check_tree(path: &Path, robot: &Robot) -> Result<(), SimError> {
    let names: BTreeSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    for joint in &robot.joints {
        for link in [&joint.parent.link, &joint.child.link] {
            if !names.contains(link.as_str()) {
                return Err(SimError::UrdfParse {
                    path: path.to_path_buf(),
                    message: format!("joint `{}` refers to unknown link `{link}`", joint.name),
                });
            }
        }
    }
    let invalid = |element: String, message: String| SimError::UrdfInvalid {
        path: path.to_path_buf(),
        element,
        message,
    };
    if robot.links.is_empty() {
        return Err(invalid(
            "`<robot>`".into(),
            "no `<link>` at all: is this a URDF file?".into(),
        ));
    }
    // Every link has at most one parent joint, and following parents ends at a root: the
    // later passes (chains, frames, the converter) walk the tree and would loop forever.
    let mut parent_joint: BTreeMap<&str, &urdf_rs::Joint> = BTreeMap::new();
    for joint in &robot.joints {
        if let Some(first) = parent_joint.insert(joint.child.link.as_str(), joint) {
            return Err(invalid(
                format!("link `{}`", joint.child.link),
                format!(
                    "has two parent joints, `{}` and `{}`; a URDF robot is a tree",
                    first.name, joint.name
                ),
            ));
        }
    }
    for joint in &robot.joints {
        // Walk up from the joint; coming back to it means its links form a loop.
        let mut links = vec![joint.child.link.as_str(), joint.parent.link.as_str()];
        while let Some(up) = parent_joint.get(links[links.len() - 1]) {
            if up.name == joint.name {
                links.reverse();
                let names: Vec<String> = links.iter().map(|l| format!("`{l}`")).collect();
                return Err(invalid(
                    format!("joint `{}`", joint.name),
                    format!(
                        "closes a cycle of links {}; a URDF robot is a tree",
                        names.join(" → ")
                    ),
                ));
            }
            if links.len() > robot.joints.len() + 1 {
                break; // a cycle above this joint, reported from one of its own joints
            }
            links.push(up.parent.link.as_str());
        }
    }
    // Rapier builds a moving body from these numbers; a negative or zero inertia makes the
    // multibody's mass matrix singular and the simulation diverges at the first step.
    for link in &robot.links {
        let m = link.inertial.mass.value;
        let i = &link.inertial.inertia;
        let element = || format!("link `{}`", link.name);
        if !(m.is_finite() && m >= 0.0) {
            return Err(invalid(
                element(),
                format!("mass must be a finite number of at least 0 kg, not {m}"),
            ));
        }
        let all = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        if all.iter().any(|x| !x.is_finite()) {
            return Err(invalid(
                element(),
                "inertia has a value that is not a finite number".into(),
            ));
        }
        for (name, v) in [("ixx", i.ixx), ("iyy", i.iyy), ("izz", i.izz)] {
            if v < 0.0 || (m > 0.0 && v == 0.0) {
                return Err(invalid(
                    element(),
                    format!(
                        "inertia `{name}` must be positive for a link of {m} kg, not {v} (kg·m²)"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// parry asserts that a box's, cylinder's, capsule's or sphere's sizes are not negative (a
/// panic inside the converter), `-0` included; a non-finite size is no solid either.
fn check_collision_sizes(path: &Path, robot: &Robot) -> Result<(), SimError> {
    for link in &robot.links {
        for c in &link.collision {
            let sizes: Vec<(&str, f64)> = match &c.geometry {
                Geometry::Box { size } => vec![
                    ("box size", size[0]),
                    ("box size", size[1]),
                    ("box size", size[2]),
                ],
                Geometry::Cylinder { radius, length } => {
                    vec![("cylinder radius", *radius), ("cylinder length", *length)]
                }
                Geometry::Capsule { radius, length } => {
                    vec![("capsule radius", *radius), ("capsule length", *length)]
                }
                Geometry::Sphere { radius } => vec![("sphere radius", *radius)],
                Geometry::Mesh { .. } => Vec::new(),
            };
            if let Some((what, v)) = sizes
                .into_iter()
                .find(|(_, v)| !(v.is_finite() && v.is_sign_positive()))
            {
                return Err(SimError::UrdfInvalid {
                    path: path.to_path_buf(),
                    element: format!("link `{}`", link.name),
                    message: format!(
                        "collision {what} must be a finite number of metres, not negative: {v}"
                    ),
                });
            }
        }
    }
    Ok(())
}

/// The `package://` search path, most specific first: the spec's directories, then
/// `ROS_PACKAGE_PATH`, then the URDF file's ancestors (a URDF at `pkg/urdf/x.urdf` that refers to
/// `package://pkg/meshes/...` works without any configuration).
fn search_path(urdf_path: &Path, base_dir: &Path, package_paths: &[PathBuf]) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = package_paths
        .iter()
        .map(|p| {
            if p.is_absolute() {
                p.clone()
            } else {
                base_dir.join(p)
            }
        })
        .collect();
    if let Some(env) = std::env::var_os("ROS_PACKAGE_PATH") {
        dirs.extend(std::env::split_paths(&env).filter(|p| !p.as_os_str().is_empty()));
    }
    dirs.extend(urdf_path.ancestors().skip(1).map(Path::to_path_buf));
    dirs
}

fn resolve_mesh(
    urdf_path: &Path,
    link_name: &str,
    uri: &str,
    urdf_dir: &Path,
    search: &[PathBuf],
) -> Result<PathBuf, SimError> {
    let not_found = |mesh_path: PathBuf, searched: String| SimError::MeshNotFound {
        path: urdf_path.to_path_buf(),
        link_name: link_name.to_string(),
        uri: uri.to_string(),
        mesh_path,
        searched,
    };
    if let Some(rest) = uri.strip_prefix("package://") {
        let (package, relative) = rest.split_once('/').unwrap_or((rest, ""));
        let mut candidates = Vec::new();
        for dir in search {
            // ROS 1 lays packages out as `<dir>/<package>`, ROS 2 installs as
            // `<prefix>/share/<package>`, and a search entry may be the package itself.
            candidates.push(dir.join(package).join(relative));
            candidates.push(dir.join("share").join(package).join(relative));
            if dir.file_name().is_some_and(|n| n == package) {
                candidates.push(dir.join(relative));
            }
        }
        if let Some(found) = candidates.iter().find(|c| c.is_file()) {
            return Ok(found.clone());
        }
        let searched = search
            .iter()
            .map(|d| d.display().to_string())
            .collect::<Vec<_>>()
            .join(":");
        let first = candidates
            .into_iter()
            .next()
            .unwrap_or_else(|| PathBuf::from(relative));
        return Err(not_found(first, searched));
    }
    let plain = uri.strip_prefix("file://").unwrap_or(uri);
    let candidate = if Path::new(plain).is_absolute() {
        PathBuf::from(plain)
    } else {
        urdf_dir.join(plain)
    };
    if candidate.is_file() {
        Ok(candidate)
    } else {
        Err(not_found(candidate, urdf_dir.display().to_string()))
    }
}

#[allow(clippy::cast_possible_truncation)]
fn check_mesh(
    urdf_path: &Path,
    link_name: &str,
    mesh_path: &Path,
    scale: [f64; 3],
    converter: &MeshConverter,
) -> Result<(), SimError> {
    let fail = |message: String| SimError::MeshLoad {
        path: urdf_path.to_path_buf(),
        link_name: link_name.to_string(),
        mesh_path: mesh_path.to_path_buf(),
        message,
    };
    let scale = Vector::new(scale[0] as f32, scale[1] as f32, scale[2] as f32);
    let shapes = rapier3d_meshloader::load_from_path(mesh_path, converter, scale)
        .map_err(|e| fail(e.to_string()))?;
    if shapes.is_empty() {
        return Err(fail("the file holds no mesh".into()));
    }
    for shape in shapes {
        shape.map_err(|e| fail(e.to_string()))?;
    }
    Ok(())
}

/// The pose of every URDF link in the root frame with all joints at zero.
///
/// Used to place the links the converter removed (frame-only links) relative to a body that
/// is rigidly attached to them.
pub(crate) fn zero_config_frames(robot: &Robot) -> BTreeMap<String, Isometry3<f64>> {
    let mut frames = BTreeMap::new();
    let children: BTreeSet<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let mut stack: Vec<(String, Isometry3<f64>)> = robot
        .links
        .iter()
        .filter(|l| !children.contains(l.name.as_str()))
        .map(|l| (l.name.clone(), Isometry3::identity()))
        .collect();
    while let Some((name, pose)) = stack.pop() {
        for joint in robot.joints.iter().filter(|j| j.parent.link == name) {
            if !frames.contains_key(&joint.child.link) {
                let origin = iso_from_xyz_rpy(joint.origin.xyz.0, joint.origin.rpy.0);
                stack.push((joint.child.link.clone(), pose * origin));
            }
        }
        frames.insert(name, pose);
    }
    frames
}

/// Every link's index in `robot.links`, by name.
pub(crate) fn link_index(robot: &Robot) -> BTreeMap<&str, usize> {
    robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect()
}

/// Groups of links welded together by fixed joints, as a map from link to group id.
pub(crate) fn fixed_clusters(robot: &Robot) -> BTreeMap<String, usize> {
    let index = link_index(robot);
    let mut parent: Vec<usize> = (0..robot.links.len()).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for joint in robot
        .joints
        .iter()
        .filter(|j| j.joint_type == JointType::Fixed)
    {
        let a = find(&mut parent, index[joint.parent.link.as_str()]);
        let b = find(&mut parent, index[joint.child.link.as_str()]);
        parent[a] = b;
    }
    robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.clone(), find(&mut parent, i)))
        .collect()
}

/// The links from a root to `link`, root first.
pub(crate) fn chain_to(robot: &Robot, link: &str) -> Vec<String> {
    let mut chain = vec![link.to_string()];
    let mut current = link.to_string();
    while let Some(joint) = robot.joints.iter().find(|j| j.child.link == current) {
        current = joint.parent.link.clone();
        chain.push(current.clone());
    }
    chain.reverse();
    chain
}

/// `link` and every link below it.
pub(crate) fn subtree(robot: &Robot, link: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut stack = vec![link.to_string()];
    while let Some(name) = stack.pop() {
        for joint in robot.joints.iter().filter(|j| j.parent.link == name) {
            stack.push(joint.child.link.clone());
        }
        out.insert(name);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("taskgram-sim-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    #[test]
    fn xacro_is_found_with_its_place_and_comments_are_skipped() {
        let text = "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n\
                    <!-- ${not_this} <xacro:nor_this/> -->\n\
                    <link name=\"a\"/>\n  <xacro:include filename=\"arm.xacro\"/>\n</robot>\n";
        assert_eq!(find_xacro(text), Some((4, 3, "<xacro:")));
        let subst = "<robot name=\"r\">\n<link name=\"${prefix}base\"/>\n</robot>";
        assert_eq!(find_xacro(subst), Some((2, 13, "${")));
        let find = "<robot>\n<mesh filename=\"$(find pkg)/m.stl\"/>";
        assert_eq!(find_xacro(find), Some((2, 17, "$(")));
        // Expanded xacro output keeps the namespace declaration: that is a plain URDF.
        let expanded = "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n\
                        <link name=\"a\"/>\n</robot>";
        assert_eq!(find_xacro(expanded), None);
    }

    #[test]
    fn package_uri_resolves_through_the_search_path() {
        let root = tmp_dir("pkg");
        let mesh_dir = root.join("my_robot_description/meshes");
        std::fs::create_dir_all(&mesh_dir).expect("mesh dir");
        std::fs::write(mesh_dir.join("link.stl"), b"solid x\nendsolid x\n").expect("write");
        let found = resolve_mesh(
            Path::new("r.urdf"),
            "link",
            "package://my_robot_description/meshes/link.stl",
            Path::new("/nonexistent"),
            std::slice::from_ref(&root),
        )
        .expect("found");
        assert_eq!(found, mesh_dir.join("link.stl"));
    }

    #[test]
    fn missing_package_lists_the_search_path() {
        let err = resolve_mesh(
            Path::new("r.urdf"),
            "wrist",
            "package://nowhere/meshes/w.dae",
            Path::new("/nonexistent"),
            &[PathBuf::from("/some/dir")],
        )
        .unwrap_err();
        let text = err.to_string();
        assert!(text.contains("package://nowhere/meshes/w.dae"), "{text}");
        assert!(text.contains("/some/dir"), "{text}");
        assert!(text.contains("wrist"), "{text}");
    }
}
