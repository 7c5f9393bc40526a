//! World objects from mesh files (STL, OBJ, COLLADA): loading a file once, checking that it
//! is the surface of a solid, and the three colliders it can become.
//!
//! A mesh object's file is read when its spec is loaded ([`ObjectSpec::load_mesh`], which a
//! scenario loader and [`crate::Sim::new`] call), relative to the scenario file's directory as
//! the robot's URDF is. Its triangles, scaled and with duplicate vertices merged, must enclose
//! a solid: every edge shared by exactly two triangles that run it in opposite directions, and
//! a positive enclosed volume (the faces point outwards). That solid is what the spec means:
//! the cell's nominal model ([`ObjectSpec::nearest_surface`]) and a movable object's mass and
//! inertia come from it, whatever the collider approximates it with ([`MeshCollision`]).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{Point3, Vector3};
use rapier3d::geometry::{MeshConverter, SharedShape};
use rapier3d::math::Vector;
use rapier3d::parry::mass_properties::MassProperties;
use rapier3d::parry::query::PointQueryWithLocation;
use rapier3d::parry::shape::{TriMesh, TriMeshFlags};
use serde::Deserialize;

use crate::bounds::{Bounds, number};
use crate::convert::{f32_of, vec_to_na};
use crate::error::SimError;
use crate::spec::{ObjectSpec, ShapeSpec};

/// A shape from a mesh file. In TOML:
/// `shape = { mesh = { file = "hole_block.stl", scale = [0.001, 0.001, 0.001] } }`.
///
/// The file's own origin and axes are the object's frame: `position` and `rpy` place the
/// file's origin, which need not be the mesh's centre.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// The mesh file (`.stl`, `.obj`, `.dae`); a relative path is resolved against the
    /// directory given to [`ObjectSpec::load_mesh`] (the scenario file's).
    pub file: PathBuf,
    /// Scale along the file's x, y, z (a drawing in millimetres: `[0.001, 0.001, 0.001]`).
    /// Default `[1, 1, 1]`.
    #[serde(default = "unit_scale")]
    pub scale: [f64; 3],
    /// The collider the mesh becomes. Default [`MeshCollision::Trimesh`] for a fixed object,
    /// [`MeshCollision::Decomposition`] for a movable one.
    #[serde(default)]
    pub collision: Option<MeshCollision>,
    /// The file's contents once loaded.
    #[serde(skip)]
    pub(crate) loaded: LoadedMesh,
}

fn unit_scale() -> [f64; 3] {
    [1.0; 3]
}

/// How a mesh collides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshCollision {
    /// The triangles themselves: a hole stays a hole. Fixed objects only: rapier gives a
    /// triangle mesh no volume, so two moving ones pass through each other and a falling one
    /// sinks into the table. A robot's links may be meshes (`collision = "mesh"`, which
    /// objects accept too): their masses come from the URDF, not the mesh.
    #[serde(alias = "mesh")]
    Trimesh,
    /// The convex hull: one convex piece, the fastest contacts; a hole is filled in.
    Hull,
    /// Convex pieces (V-HACD with parry's default parameters): a moving object with
    /// concavities, at a few convex pieces' cost per contact.
    Decomposition,
}

impl MeshCollision {
    /// The word a scenario writes.
    pub fn name(self) -> &'static str {
        match self {
            MeshCollision::Trimesh => "trimesh",
            MeshCollision::Hull => "hull",
            MeshCollision::Decomposition => "decomposition",
        }
    }
}

impl MeshCollision {
    /// The converter `rapier3d-urdf` builds a robot link's mesh collider with: the same three
    /// colliders as an object's ([`build_collider`]), the decomposition with the same
    /// parameters (parry's defaults).
    pub(crate) fn converter(self) -> MeshConverter {
        match self {
            MeshCollision::Trimesh => MeshConverter::TriMesh,
            MeshCollision::Hull => MeshConverter::ConvexHull,
            MeshCollision::Decomposition => MeshConverter::ConvexDecomposition,
        }
    }
}

impl MeshSpec {
    /// Each component of a mesh's scale.
    pub const SCALE: Bounds = Bounds::closed(
        1e-6,
        1e3,
        "from a drawing in micrometres (1e-6) to one in kilometres (1e3); a negative scale \
         would mirror the mesh and turn its faces inside out",
    );

    /// A mesh from `file` at scale 1 with the default collider, not yet loaded.
    pub fn new(file: impl Into<PathBuf>) -> MeshSpec {
        MeshSpec {
            file: file.into(),
            scale: unit_scale(),
            collision: None,
            loaded: LoadedMesh::default(),
        }
    }

    /// The collider of a mesh object: the spec's, or the default for a fixed (`trimesh`) or
    /// movable (`decomposition`) object.
    pub fn collision_for(&self, movable: bool) -> MeshCollision {
        self.collision.unwrap_or(if movable {
            MeshCollision::Decomposition
        } else {
            MeshCollision::Trimesh
        })
    }

    /// The loaded mesh, if [`ObjectSpec::load_mesh`] has read the file.
    pub fn loaded(&self) -> Option<&MeshData> {
        self.loaded.0.as_deref()
    }
}

/// The file's contents, shared by every clone of the spec. Equality of specs ignores it: the
/// file, scale and collision say what the object is.
#[derive(Clone, Default)]
pub(crate) struct LoadedMesh(Option<Arc<MeshData>>);

impl PartialEq for LoadedMesh {
    fn eq(&self, _: &LoadedMesh) -> bool {
        true
    }
}

impl std::fmt::Debug for LoadedMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            Some(m) => write!(
                f,
                "{} triangles from {}",
                m.triangles.len(),
                m.path.display()
            ),
            None => f.write_str("not loaded"),
        }
    }
}

/// A mesh file read, scaled, merged and checked to enclose a solid.
pub struct MeshData {
    path: PathBuf,
    vertices_m: Vec<Vector3<f64>>,
    triangles: Vec<[u32; 3]>,
    volume_m3: f64,
    /// The surface with its pseudo-normals, for the nominal model's inside/outside test.
    surface: TriMesh,
    /// The collider built for `collision`.
    collision: MeshCollision,
    collider: SharedShape,
}

impl std::fmt::Debug for MeshData {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshData")
            .field("path", &self.path)
            .field("vertices", &self.vertices_m.len())
            .field("triangles", &self.triangles.len())
            .field("volume_m3", &self.volume_m3)
            .field("collision", &self.collision)
            .finish_non_exhaustive()
    }
}

impl MeshData {
    /// The file the mesh was read from (resolved).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The vertices in the object's frame, scaled, m; duplicates merged.
    pub fn vertices_m(&self) -> &[Vector3<f64>] {
        &self.vertices_m
    }

    /// The triangles, counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The volume the surface encloses, m³.
    pub fn volume_m3(&self) -> f64 {
        self.volume_m3
    }

    /// The mass properties of the enclosed solid with `mass_kg` spread evenly through it, in
    /// the object's frame.
    pub(crate) fn mass_properties(&self, mass_kg: f64) -> MassProperties {
        let vertices: Vec<Vector> = self.vertices_m.iter().map(to_f32).collect();
        let density = f32_of(mass_kg / self.volume_m3);
        MassProperties::from_trimesh(density, &vertices, &self.triangles)
    }

    /// The collider for `collision`: the one built at load time, or a new one if the spec
    /// has changed since (a caller that turned a fixed object movable).
    pub(crate) fn collider(&self, collision: MeshCollision) -> Result<SharedShape, String> {
        if collision == self.collision {
            Ok(self.collider.clone())
        } else {
            build_collider(&self.vertices_m, &self.triangles, collision)
        }
    }

    /// In the object's frame: the surface's point nearest to `p`, the outward normal there,
    /// and how far `p` is outside (negative inside). Off the surface the normal is along the
    /// line to `p` (outwards, or inwards from inside), which on a face is the face's normal;
    /// on the surface, the triangle's normal.
    pub(crate) fn nearest(&self, p: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>, f64) {
        let (projection, (triangle, _)) = self
            .surface
            .project_local_point_and_get_location(to_f32(p), false);
        let q = vec_to_na(projection.point);
        let sign = if projection.is_inside { -1.0 } else { 1.0 };
        let out = p - q;
        let normal = match out.try_normalize(1e-9) {
            Some(n) => n * sign,
            None => self.triangle_normal(triangle as usize),
        };
        (q, normal, sign * out.norm())
    }

    /// The extent along a unit direction of the object's frame, m: the support function's
    /// `h(d) + h(−d)`.
    pub(crate) fn width_along(&self, d: &Vector3<f64>) -> f64 {
        let (lo, hi) = self
            .vertices_m
            .iter()
            .map(|v| v.dot(d))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
        hi - lo
    }

    fn triangle_normal(&self, i: usize) -> Vector3<f64> {
        let Some([a, b, c]) = self.triangles.get(i) else {
            return Vector3::z();
        };
        let v = |k: &u32| self.vertices_m[*k as usize];
        (v(b) - v(a))
            .cross(&(v(c) - v(a)))
            .try_normalize(1e-18)
            .unwrap_or_else(Vector3::z)
    }
}

fn to_f32(v: &Vector3<f64>) -> Vector {
    Vector::new(f32_of(v.x), f32_of(v.y), f32_of(v.z))
}

impl ObjectSpec {
    /// Reads the mesh of a mesh object (relative paths against `base_dir`), once: a spec
    /// already loaded, or not a mesh, is left as it is. The scenario loader calls it for every
    /// object; [`crate::Sim::add_object`] for one it is given unloaded.
    pub fn load_mesh(&mut self, base_dir: &Path) -> Result<(), SimError> {
        let movable = self.movable;
        let name = self.name.clone();
        let ShapeSpec::Mesh(mesh) = &mut self.shape else {
            return Ok(());
        };
        if mesh.loaded.0.is_some() {
            return Ok(());
        }
        let data =
            load(mesh, movable, base_dir).map_err(|(mesh_path, message)| SimError::ObjectMesh {
                object: name,
                file: mesh.file.clone(),
                mesh_path,
                message,
            })?;
        mesh.loaded = LoadedMesh(Some(Arc::new(data)));
        Ok(())
    }
}

/// Reads, scales, merges and checks the file, and builds the collider; an error is the
/// file's resolved path and what is wrong.
fn load(mesh: &MeshSpec, movable: bool, base_dir: &Path) -> Result<MeshData, (PathBuf, String)> {
    let path = if mesh.file.is_absolute() {
        mesh.file.clone()
    } else {
        base_dir.join(&mesh.file)
    };
    let fail = |message: String| (path.clone(), message);
    if !path.is_file() {
        return Err(fail("no such file".into()));
    }
    // mesh-loader reads STL, OBJ and COLLADA by extension (an STL by its content).
    let scene = rapier3d_meshloader::mesh_loader::Loader::default()
        .load(&path)
        .map_err(|e| fail(format!("not a mesh it can read: {e}")))?;
    // Duplicates merged on the file's exact coordinates: STL repeats each vertex for every
    // triangle that uses it, and the closedness check needs the shared edges.
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vertices_m: Vec<Vector3<f64>> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    for m in &scene.meshes {
        let mut merged = |i: u32| -> Option<u32> {
            let v = m.vertices.get(i as usize)?;
            let key = v.map(f32::to_bits);
            Some(*index.entry(key).or_insert_with(|| {
                vertices_m.push(Vector3::new(
                    f64::from(v[0]) * mesh.scale[0],
                    f64::from(v[1]) * mesh.scale[1],
                    f64::from(v[2]) * mesh.scale[2],
                ));
                u32::try_from(vertices_m.len() - 1).unwrap_or(u32::MAX)
            }))
        };
        for face in &m.faces {
            let t = [merged(face[0]), merged(face[1]), merged(face[2])];
            let [Some(a), Some(b), Some(c)] = t else {
                return Err(fail(
                    "a face refers to a vertex the file does not have".into(),
                ));
            };
            // A sliver whose corners coincide bounds nothing; CAD exports have some.
            if a != b && b != c && c != a {
                triangles.push([a, b, c]);
            }
        }
    }
    if vertices_m.iter().any(|v| !v.iter().all(|x| x.is_finite())) {
        return Err(fail("a vertex is not a finite number".into()));
    }
    if triangles.is_empty() {
        return Err(fail("the file holds no triangles".into()));
    }
    check_closed(&vertices_m, &triangles).map_err(&fail)?;
    let volume_m3 = signed_volume(&vertices_m, &triangles);
    if volume_m3 <= 0.0 {
        return Err(fail(format!(
            "its triangles face inwards (the volume they enclose is {volume_m3:.3e} m³): \
             reverse their winding"
        )));
    }
    for (axis, i) in ["x", "y", "z"].iter().zip(0..3) {
        let (lo, hi) = vertices_m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v[i]), hi.max(v[i]))
            });
        ObjectSpec::SIZE_M
            .check(&format!("extent along {axis}"), hi - lo, "m")
            .map_err(|m| fail(format!("scaled by {:?}, {m}", mesh.scale)))?;
    }
    let f32_vertices: Vec<Vector> = vertices_m.iter().map(to_f32).collect();
    let surface = TriMesh::with_flags(f32_vertices, triangles.clone(), TriMeshFlags::ORIENTED)
        .map_err(|e| fail(e.to_string()))?;
    let collision = mesh.collision_for(movable);
    let collider = build_collider(&vertices_m, &triangles, collision).map_err(fail)?;
    Ok(MeshData {
        path,
        vertices_m,
        triangles,
        volume_m3,
        surface,
        collision,
        collider,
    })
}

fn build_collider(
    vertices_m: &[Vector3<f64>],
    triangles: &[[u32; 3]],
    collision: MeshCollision,
) -> Result<SharedShape, String> {
    let vertices: Vec<Vector> = vertices_m.iter().map(to_f32).collect();
    match collision {
        // Internal edges fixed: a peg sliding over the flat bottom of a hole does not catch
        // on the diagonal between the bottom's two triangles.
        MeshCollision::Trimesh => SharedShape::trimesh_with_flags(
            vertices,
            triangles.to_vec(),
            TriMeshFlags::FIX_INTERNAL_EDGES | TriMeshFlags::ORIENTED,
        )
        .map_err(|e| e.to_string()),
        MeshCollision::Hull => SharedShape::convex_hull(&vertices)
            .ok_or_else(|| "its convex hull cannot be computed (are all points coplanar?)".into()),
        MeshCollision::Decomposition => Ok(SharedShape::convex_decomposition(&vertices, triangles)),
    }
}

/// Whether every edge is shared by exactly two triangles running it in opposite directions:
/// a closed, consistently oriented surface.
fn check_closed(vertices_m: &[Vector3<f64>], triangles: &[[u32; 3]]) -> Result<(), String> {
    let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
    for (i, [a, b, c]) in triangles.iter().enumerate() {
        for edge in [(*a, *b), (*b, *c), (*c, *a)] {
            if let Some(first) = edges.insert(edge, i) {
                return Err(format!(
                    "triangles {first} and {i} run the edge {} the same way: its faces are not \
                     consistently oriented, or more than two meet at an edge",
                    describe_edge(vertices_m, edge)
                ));
            }
        }
    }
    // Sorted so that the edge reported is the same on every run.
    let mut open: Vec<(&(u32, u32), &usize)> = edges
        .iter()
        .filter(|((a, b), _)| !edges.contains_key(&(*b, *a)))
        .collect();
    open.sort();
    if let Some((edge, triangle)) = open.first() {
        return Err(format!(
            "it is not a closed surface: the edge {} borders only triangle {triangle} ({} such \
             edges); a world object is a solid",
            describe_edge(vertices_m, **edge),
            open.len()
        ));
    }
    Ok(())
}

fn describe_edge(vertices_m: &[Vector3<f64>], (a, b): (u32, u32)) -> String {
    let p = |i: u32| {
        let v = Point3::from(vertices_m[i as usize]);
        format!("({}, {}, {})", number(v.x), number(v.y), number(v.z))
    };
    format!("from {} to {} m", p(a), p(b))
}

/// The volume a closed surface encloses, positive when its triangles face outwards.
fn signed_volume(vertices_m: &[Vector3<f64>], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|[a, b, c]| {
            let v = |k: &u32| vertices_m[*k as usize];
            v(a).dot(&v(b).cross(&v(c)))
        })
        .sum::<f64>()
        / 6.0
}
