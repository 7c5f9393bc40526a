//! The cell's model of an object: its shape at the pose its spec gives, as a real robot's
//! program knows it (from a drawing or a calibration), not where the simulation has it now.
//! Monitors that a real robot could evaluate use it: the wrist force along a surface's normal,
//! a gripper's width against an object's size.

use nalgebra::{Isometry3, Point3, Unit, Vector3};

use crate::convert::iso_from_xyz_rpy;
use crate::spec::{ObjectSpec, ShapeSpec};

/// The point of an object's nominal surface nearest to a point, with the surface's outward
/// normal there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// The nearest point of the surface, world frame, m.
    pub point_world: Point3<f64>,
    /// The outward unit normal of the surface at that point, world frame.
    pub normal_world: Unit<Vector3<f64>>,
    /// How far the query point is outside the surface, m (negative inside).
    pub signed_distance_m: f64,
}

impl ObjectSpec {
    /// Where the spec places the object: `world_from_object`.
    pub fn nominal_pose(&self) -> Isometry3<f64> {
        iso_from_xyz_rpy(self.position, self.rpy)
    }

    /// The point of the nominal surface nearest to `point_world`, and the outward normal
    /// there. Outside the object the normal points from the surface to the query point (on a
    /// face, the face's normal; past an edge, the direction from the edge); inside, it is the
    /// normal of the nearest face. A mesh's surface is the file's triangles
    /// ([`crate::MeshSpec`]), once loaded ([`ObjectSpec::load_mesh`]; before, only its origin).
    pub fn nearest_surface(&self, point_world: &Point3<f64>) -> SurfacePoint {
        let pose = self.nominal_pose();
        let p = pose.inverse_transform_point(point_world).coords;
        let (q, n, d) = match &self.shape {
            ShapeSpec::Box { size } => {
                let h = Vector3::from(*size) / 2.0;
                nearest_on_box(&p, &h)
            }
            ShapeSpec::Cylinder { radius, height } => {
                nearest_on_cylinder(&p, *radius, height / 2.0)
            }
            ShapeSpec::Sphere { radius } => nearest_on_sphere(&p, *radius),
            ShapeSpec::Mesh(mesh) => match mesh.loaded() {
                Some(data) => data.nearest(&p),
                // Not loaded (a spec built in code and never given to a Sim or a scenario
                // loader): all the model knows is where its origin is.
                None => nearest_on_sphere(&p, 0.0),
            },
        };
        SurfacePoint {
            point_world: pose * Point3::from(q),
            normal_world: Unit::new_normalize(pose.rotation * n),
            signed_distance_m: d,
        }
    }

    /// The nominal object's extent along a world direction: the width a parallel gripper
    /// closing along `direction_world` finds it to have, m.
    pub fn width_along(&self, direction_world: &Vector3<f64>) -> f64 {
        let Some(d) = direction_world.try_normalize(1e-12) else {
            return 0.0;
        };
        // The support function of a centrally symmetric shape: width = 2·h(d).
        let local = self.nominal_pose().rotation.inverse() * d;
        match &self.shape {
            ShapeSpec::Box { size } => (0..3).map(|i| local[i].abs() * size[i]).sum(),
            ShapeSpec::Cylinder { radius, height } => {
                let radial = (local.x * local.x + local.y * local.y).sqrt();
                2.0 * radius * radial + height * local.z.abs()
            }
            ShapeSpec::Sphere { radius } => 2.0 * radius,
            // Not centrally symmetric in general: h(d) + h(−d) over the vertices.
            ShapeSpec::Mesh(mesh) => mesh.loaded().map_or(0.0, |data| data.width_along(&local)),
        }
    }
}

/// In the sphere's frame: as [`nearest_on_box`].
fn nearest_on_sphere(p: &Vector3<f64>, radius: f64) -> (Vector3<f64>, Vector3<f64>, f64) {
    let n = p.try_normalize(1e-12).unwrap_or_else(Vector3::z);
    (n * radius, n, p.norm() - radius)
}

/// In the box's frame, half-extents `h`: (nearest surface point, outward normal, signed distance).
fn nearest_on_box(p: &Vector3<f64>, h: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>, f64) {
    let clamped = Vector3::new(
        p.x.clamp(-h.x, h.x),
        p.y.clamp(-h.y, h.y),
        p.z.clamp(-h.z, h.z),
    );
    let out = p - clamped;
    if let Some(n) = out.try_normalize(1e-12) {
        return (clamped, n, out.norm());
    }
    // Inside: the face with the least depth.
    let depth = Vector3::new(h.x - p.x.abs(), h.y - p.y.abs(), h.z - p.z.abs());
    let axis = depth.imin();
    let sign = if p[axis] < 0.0 { -1.0 } else { 1.0 };
    let mut n = Vector3::zeros();
    n[axis] = sign;
    let mut q = *p;
    q[axis] = sign * h[axis];
    (q, n, -depth[axis])
}

/// In the cylinder's frame (axis z, half-height `hh`): as [`nearest_on_box`].
fn nearest_on_cylinder(p: &Vector3<f64>, r: f64, hh: f64) -> (Vector3<f64>, Vector3<f64>, f64) {
    let radial = Vector3::new(p.x, p.y, 0.0);
    let rho = radial.norm();
    let dir = radial.try_normalize(1e-12).unwrap_or_else(Vector3::x);
    let z = p.z.clamp(-hh, hh);
    let rho_c = rho.min(r);
    let clamped = dir * rho_c + Vector3::new(0.0, 0.0, z);
    let out = p - clamped;
    if let Some(n) = out.try_normalize(1e-12) {
        return (clamped, n, out.norm());
    }
    let side = r - rho;
    let cap = hh - p.z.abs();
    if side < cap {
        (dir * r + Vector3::new(0.0, 0.0, p.z), dir, -side)
    } else {
        let sign = if p.z < 0.0 { -1.0 } else { 1.0 };
        (
            Vector3::new(p.x, p.y, sign * hh),
            Vector3::new(0.0, 0.0, sign),
            -cap,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> ObjectSpec {
        ObjectSpec::fixed_box("table", [1.2, 1.2, 0.05], [0.3, 0.0, -0.025])
    }

    #[test]
    fn above_a_table_the_normal_is_up_and_the_distance_the_height() {
        let s = table().nearest_surface(&Point3::new(0.5, 0.1, 0.02));
        assert!((s.normal_world.into_inner() - Vector3::z()).norm() < 1e-12);
        assert!((s.signed_distance_m - 0.02).abs() < 1e-12);
        assert!((s.point_world - Point3::new(0.5, 0.1, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn just_inside_a_table_the_normal_is_still_the_top_faces() {
        let s = table().nearest_surface(&Point3::new(0.5, 0.1, -0.001));
        assert!((s.normal_world.into_inner() - Vector3::z()).norm() < 1e-12);
        assert!((s.signed_distance_m + 0.001).abs() < 1e-12);
    }

    #[test]
    fn a_turned_wall_has_its_face_normal_turned() {
        let mut wall = ObjectSpec::fixed_box("wall", [0.02, 0.4, 0.1], [0.61, 0.0, 0.05]);
        wall.rpy = [0.0, 0.0, std::f64::consts::FRAC_PI_2];
        // Turned 90° about z, the wall's thin side is along y: a point on -y sees normal -y.
        let s = wall.nearest_surface(&Point3::new(0.61, -0.05, 0.05));
        assert!((s.normal_world.into_inner() + Vector3::y()).norm() < 1e-9);
        assert!((s.signed_distance_m - 0.04).abs() < 1e-9);
    }

    #[test]
    fn beside_a_cylinder_the_normal_is_radial_and_above_it_axial() {
        let peg = ObjectSpec {
            shape: ShapeSpec::Cylinder {
                radius: 0.015,
                height: 0.08,
            },
            ..ObjectSpec::fixed_box("peg", [1.0, 1.0, 1.0], [0.4, 0.1, 0.04])
        };
        let side = peg.nearest_surface(&Point3::new(0.42, 0.1, 0.05));
        assert!((side.normal_world.into_inner() - Vector3::x()).norm() < 1e-12);
        assert!((side.signed_distance_m - 0.005).abs() < 1e-12);
        let top = peg.nearest_surface(&Point3::new(0.4, 0.1, 0.1));
        assert!((top.normal_world.into_inner() - Vector3::z()).norm() < 1e-12);
        assert!((top.signed_distance_m - 0.02).abs() < 1e-12);
        assert!((peg.width_along(&Vector3::x()) - 0.03).abs() < 1e-12);
        assert!((peg.width_along(&Vector3::z()) - 0.08).abs() < 1e-12);
    }

    #[test]
    fn a_box_is_as_wide_as_its_side_along_a_direction() {
        assert!((table().width_along(&Vector3::new(0.0, 0.0, -2.0)) - 0.05).abs() < 1e-12);
        assert!((table().width_along(&Vector3::x()) - 1.2).abs() < 1e-12);
    }
}
