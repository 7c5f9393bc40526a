//! World objects from mesh files: a mesh cube behaves as the box of its size (in the physics
//! and in the cell's nominal model), a movable mesh takes its mass from `mass_kg` or its
//! volume, recorders get its triangles, and a file that is not a solid's surface is refused
//! with the object, the file and the reason.

use std::path::{Path, PathBuf};

use taskgram_sim::nalgebra::{Point3, Vector3};
use taskgram_sim::{
    MeshCollision, MeshSpec, ObjectSpec, ShapeKind, ShapeSpec, Sim, SimError, WorldSpec,
};

/// A fresh directory for this test's files.
fn tmp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskgram-mesh-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The 12 triangles of a cube of side `side_m` centred on the origin, outward, as corners.
fn cube_triangles(side_m: f64) -> Vec<[[f64; 3]; 3]> {
    let h = side_m / 2.0;
    let mut out = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            // Two more axes, ordered so that (u, v, axis) is right-handed; on the negative
            // face swap them, so both faces wind counter-clockwise seen from outside.
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let (u, v) = if sign > 0.0 { (u, v) } else { (v, u) };
            let corner = |a: f64, b: f64| {
                let mut p = [0.0; 3];
                p[axis] = sign * h;
                p[u] = a * h;
                p[v] = b * h;
                p
            };
            let [p0, p1, p2, p3] = [
                corner(-1.0, -1.0),
                corner(1.0, -1.0),
                corner(1.0, 1.0),
                corner(-1.0, 1.0),
            ];
            out.push([p0, p1, p2]);
            out.push([p0, p2, p3]);
        }
    }
    out
}

fn ascii_stl(triangles: &[[[f64; 3]; 3]]) -> String {
    let mut s = String::from("solid t\n");
    for t in triangles {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for v in t {
            s.push_str(&format!("vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid t\n");
    s
}

fn write(dir: &Path, name: &str, contents: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, contents).expect("write");
    path
}

fn mesh_object(name: &str, file: &Path, position: [f64; 3], movable: bool) -> ObjectSpec {
    ObjectSpec {
        shape: ShapeSpec::Mesh(mesh_spec(file, None)),
        movable,
        ..ObjectSpec::fixed_box(name, [1.0; 3], position)
    }
}

fn mesh_spec(file: &Path, collision: Option<MeshCollision>) -> MeshSpec {
    let mut mesh = MeshSpec::new(file);
    mesh.collision = collision;
    mesh
}

fn ball(position: [f64; 3]) -> ObjectSpec {
    ObjectSpec {
        shape: ShapeSpec::Sphere { radius: 0.02 },
        movable: true,
        mass_kg: Some(0.1),
        ..ObjectSpec::fixed_box("ball", [1.0; 3], position)
    }
}

/// Where the ball comes to rest on a 10 cm block standing on the table at (0.7, −0.4), away
/// from the arm: its centre's height after 1 s.
fn ball_rests_at(block: ObjectSpec) -> f64 {
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.objects.push(block);
    spec.objects.push(ball([0.7, -0.4, 0.125]));
    let mut sim = Sim::new(&spec, Path::new(".")).expect("the world loads");
    for _ in 0..1000 {
        sim.step();
    }
    sim.object_pose("ball").expect("ball").translation.z
}

#[test]
fn a_ball_rests_on_a_mesh_cube_where_it_rests_on_the_box_of_its_size() {
    let dir = tmp_dir("rest");
    let file = write(&dir, "cube.stl", &ascii_stl(&cube_triangles(0.1)));
    let on_box = ball_rests_at(ObjectSpec::fixed_box("block", [0.1; 3], [0.7, -0.4, 0.05]));
    // Resting on the top face at z = 0.1, the centre is at 0.12 less the contact's depth.
    assert!((on_box - 0.12).abs() < 1e-3, "on the box: {on_box}");
    for collision in [
        MeshCollision::Trimesh,
        MeshCollision::Hull,
        MeshCollision::Decomposition,
    ] {
        let mut block = mesh_object("block", &file, [0.7, -0.4, 0.05], false);
        block.shape = ShapeSpec::Mesh(mesh_spec(&file, Some(collision)));
        let on_mesh = ball_rests_at(block);
        // The same plane, the same solver: only the contact's generation differs (a triangle
        // against the box's face), and the ball settles to the same depth within 10 µm,
        // a hundredth of rapier's allowed penetration of 1 mm.
        assert!(
            (on_mesh - on_box).abs() < 1e-5,
            "{}: on the mesh {on_mesh}, on the box {on_box}",
            collision.name()
        );
    }
}

/// The table's push on a block resting on it, N.
fn weight_on_table(block: ObjectSpec) -> f64 {
    let name = block.name.clone();
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.objects.push(block);
    let mut sim = Sim::new(&spec, Path::new(".")).expect("the world loads");
    for _ in 0..500 {
        sim.step();
    }
    sim.object_contacts(&name)
        .expect("in the world")
        .iter()
        .filter(|c| c.other == "table")
        .map(|c| c.normal_force_n)
        .sum()
}

#[test]
fn a_movable_mesh_weighs_its_mass_kg_or_its_volume_of_water() {
    let dir = tmp_dir("mass");
    let file = write(&dir, "cube.stl", &ascii_stl(&cube_triangles(0.05)));
    let mut block = mesh_object("block", &file, [0.7, -0.4, 0.025], true);
    block.mass_kg = Some(0.25);
    let force = weight_on_table(block.clone());
    assert!(
        (force - 0.25 * 9.81).abs() < 0.02,
        "0.25 kg rests with {force} N"
    );
    block.mass_kg = None;
    let force = weight_on_table(block);
    // 125 cm³ at 1000 kg/m³.
    assert!(
        (force - 0.125 * 9.81).abs() < 0.02,
        "0.125 kg rests with {force} N"
    );
}

#[test]
fn the_nominal_surface_and_width_of_a_mesh_cube_are_the_boxes() {
    let dir = tmp_dir("nominal");
    let file = write(&dir, "cube.stl", &ascii_stl(&cube_triangles(0.1)));
    let mut boxed = ObjectSpec::fixed_box("block", [0.1; 3], [0.5, 0.1, 0.05]);
    boxed.rpy = [0.1, -0.2, 0.7];
    let mut mesh = mesh_object("block", &file, boxed.position, false);
    mesh.rpy = boxed.rpy;
    mesh.load_mesh(&dir).expect("loads");
    let points = [
        [0.5, 0.1, 0.2],      // above the top face
        [0.62, 0.1, 0.05],    // beside a face
        [0.6, 0.2, 0.15],     // past an edge or a corner
        [0.5, 0.1, 0.09],     // inside, near the top
        [0.53, 0.08, 0.05],   // inside, near a side
        [0.45, 0.16, 0.1001], // just above the top, off-centre
    ];
    for p in points {
        let p = Point3::from(p);
        let a = boxed.nearest_surface(&p);
        let b = mesh.nearest_surface(&p);
        // f32 inside the mesh: micrometres at most.
        assert!(
            (a.point_world - b.point_world).norm() < 1e-6,
            "{p}: {a:?} vs {b:?}"
        );
        assert!(
            (a.normal_world.into_inner() - b.normal_world.into_inner()).norm() < 1e-5,
            "{p}: {a:?} vs {b:?}"
        );
        assert!(
            (a.signed_distance_m - b.signed_distance_m).abs() < 1e-6,
            "{p}: {a:?} vs {b:?}"
        );
    }
    for d in [Vector3::x(), Vector3::new(1.0, 2.0, -0.5), Vector3::z()] {
        let (a, b) = (boxed.width_along(&d), mesh.width_along(&d));
        assert!((a - b).abs() < 1e-6, "{d}: {a} vs {b}");
    }
}

#[test]
fn recorders_get_a_mesh_objects_triangles() {
    let dir = tmp_dir("record");
    let file = write(&dir, "cube.stl", &ascii_stl(&cube_triangles(0.1)));
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.objects
        .push(mesh_object("block", &file, [0.7, -0.4, 0.05], false));
    let sim = Sim::new(&spec, Path::new(".")).expect("loads");
    let bodies = sim.bodies();
    let block = bodies.iter().find(|b| b.name == "block").expect("drawn");
    let [shape] = block.shapes.as_slice() else {
        panic!("one shape: {:?}", block.shapes);
    };
    let ShapeKind::Mesh {
        vertices,
        triangles,
    } = &shape.shape
    else {
        panic!("a mesh: {:?}", shape.shape);
    };
    // The STL's 36 corners merged into the cube's 8.
    assert_eq!((vertices.len(), triangles.len()), (8, 12));
}

#[test]
fn an_obj_file_loads_and_a_relative_file_is_found_from_the_base_dir() {
    let dir = tmp_dir("obj");
    let mut obj = String::new();
    let tris = cube_triangles(0.1);
    for t in &tris {
        for v in t {
            obj.push_str(&format!("v {} {} {}\n", v[0], v[1], v[2]));
        }
    }
    for i in 0..tris.len() {
        obj.push_str(&format!("f {} {} {}\n", 3 * i + 1, 3 * i + 2, 3 * i + 3));
    }
    write(&dir, "cube.obj", &obj);
    let mut spec = WorldSpec::ur5e_probe_over_table();
    let mut block = mesh_object("block", Path::new("cube.obj"), [0.7, -0.4, 0.05], false);
    spec.objects.push(block.clone());
    Sim::new(&spec, &dir).expect("found from the base dir");
    block.load_mesh(&dir).expect("loads");
    let ShapeSpec::Mesh(m) = &block.shape else {
        unreachable!()
    };
    let volume = m.loaded().expect("loaded").volume_m3();
    assert!((volume - 1e-3).abs() < 1e-9, "{volume}");
}

/// The error for a mesh object whose file holds `contents`.
fn error_for(name: &str, contents: &[u8]) -> String {
    let dir = tmp_dir("bad");
    let path = dir.join(name);
    std::fs::write(&path, contents).expect("write");
    let mut o = mesh_object("fixture", &path, [0.7, -0.4, 0.05], false);
    let e = o.load_mesh(&dir).expect_err("refused");
    assert!(matches!(e, SimError::ObjectMesh { .. }), "{e:?}");
    e.to_string()
}

#[test]
fn a_file_that_is_not_a_solids_surface_is_refused_with_the_object_the_file_and_why() {
    let dir = tmp_dir("missing");
    let mut o = mesh_object("fixture", Path::new("nowhere.stl"), [0.0; 3], false);
    let e = o.load_mesh(&dir).expect_err("missing").to_string();
    assert!(
        e.starts_with("object `fixture`: cannot use mesh `nowhere.stl` (")
            && e.ends_with("nowhere.stl): no such file"),
        "{e}"
    );
    let text = error_for("notes.stl", b"this is not a mesh, it is a note\n");
    assert!(text.contains("notes.stl"), "{text}");
    assert!(text.contains(": not a mesh it can read: "), "{text}");
    let text = error_for("empty.stl", b"");
    assert!(
        text.contains(": not a mesh it can read: ")
            || text.ends_with(": the file holds no triangles"),
        "{text}"
    );
    let text = error_for("empty.obj", b"# nothing\n");
    assert!(text.ends_with(": the file holds no triangles"), "{text}");
    let open = cube_triangles(0.1)[2..].to_vec();
    let text = error_for("open.stl", ascii_stl(&open).as_bytes());
    assert!(
        text.contains(": it is not a closed surface: the edge from ("),
        "{text}"
    );
    let mut flipped = cube_triangles(0.1);
    flipped[0].swap(1, 2);
    let text = error_for("flipped.stl", ascii_stl(&flipped).as_bytes());
    assert!(
        text.contains("the same way: its faces are not consistently oriented"),
        "{text}"
    );
    let inside_out: Vec<_> = cube_triangles(0.1)
        .into_iter()
        .map(|[a, b, c]| [a, c, b])
        .collect();
    let text = error_for("inside_out.stl", ascii_stl(&inside_out).as_bytes());
    assert!(
        text.contains(": its triangles face inwards (the volume they enclose is -1.000e-3 m³)"),
        "{text}"
    );
}

#[test]
fn a_moving_trimesh_and_a_negative_scale_are_refused_at_their_place() {
    let mut o = mesh_object("peg", Path::new("peg.stl"), [0.0; 3], true);
    let ShapeSpec::Mesh(m) = &mut o.shape else {
        unreachable!()
    };
    m.collision = Some(MeshCollision::Trimesh);
    m.scale = [0.001, -0.001, 0.001];
    let problems: Vec<(String, String)> = o
        .check()
        .into_iter()
        .map(|p| (p.path.join("."), p.message))
        .collect();
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert_eq!(problems[0].0, "shape.mesh.scale.1");
    assert!(
        problems[0]
            .1
            .starts_with("`scale` must be from 1e-6 to 1000, not -0.001"),
        "{}",
        problems[0].1
    );
    assert_eq!(problems[1].0, "shape.mesh.collision");
    assert!(
        problems[1]
            .1
            .starts_with("`collision = \"trimesh\"` is for fixed objects")
    );
}
