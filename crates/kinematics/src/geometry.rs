//! Links' shapes as capsules: what a clearance check (a table, a wall) needs of the URDF's
//! `<collision>` and `<visual>` geometry.

use nalgebra::{Point3, Vector3};

use crate::error::Error;
use crate::pose::Pose;

/// The points within `radius` of the segment from `a` to `b`, in the frame of the link that
/// carries it \[m\]. A sphere is a capsule whose ends coincide.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    /// One end of the axis segment.
    pub a: Point3<f64>,
    /// The other end.
    pub b: Point3<f64>,
    /// Radius about the segment (≥ 0).
    pub radius: f64,
}

impl Capsule {
    /// The lowest value of `n·p` over the capsule's points, for a unit `normal` `n`, with the
    /// capsule placed at `world_from_link`: its signed distance along `n` from the plane
    /// `n·p = 0`.
    pub fn lowest_along(&self, world_from_link: &Pose, normal: &Vector3<f64>) -> f64 {
        let a = world_from_link.transform_point(&self.a);
        let b = world_from_link.transform_point(&self.b);
        normal.dot(&a.coords).min(normal.dot(&b.coords)) - self.radius
    }
}

/// Where a link's capsules came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeometrySource {
    /// The link's `<collision>` elements (preferred: they are meant for clearance).
    Collision,
    /// Its `<visual>` elements (when it has no collision primitive).
    Visual,
    /// Neither has a primitive (no geometry, or meshes only, which are not read): the link is
    /// known by its frame alone.
    FrameOnly,
}

/// The capsules bounding a URDF link's primitive geometry (box, cylinder, capsule, sphere) in
/// the link's frame: from its `<collision>` elements when any is a primitive, else from its
/// `<visual>` elements. Meshes are not read (their files live outside the URDF).
///
/// Each capsule contains its shape: a cylinder of radius `r` and length `l` becomes the capsule
/// of radius `r` about its axis's `l` long segment; a box the capsule about the segment through
/// its longest extent whose radius reaches the corners; a sphere a capsule of zero length.
pub(crate) fn link_capsules(link: &urdf_rs::Link) -> Result<(Vec<Capsule>, GeometrySource), Error> {
    let element = |kind: &str| format!("link {:?} {kind}", link.name);
    let mut capsules = Vec::new();
    for c in &link.collision {
        if let Some(capsule) = capsule_of(&c.geometry, &c.origin, &element("collision"))? {
            capsules.push(capsule);
        }
    }
    if !capsules.is_empty() {
        return Ok((capsules, GeometrySource::Collision));
    }
    for v in &link.visual {
        if let Some(capsule) = capsule_of(&v.geometry, &v.origin, &element("visual"))? {
            capsules.push(capsule);
        }
    }
    let source = if capsules.is_empty() {
        GeometrySource::FrameOnly
    } else {
        GeometrySource::Visual
    };
    Ok((capsules, source))
}

/// One primitive as a capsule in its link's frame (`None` for a mesh).
fn capsule_of(
    geometry: &urdf_rs::Geometry,
    origin: &urdf_rs::Pose,
    element: &str,
) -> Result<Option<Capsule>, Error> {
    let nonneg = |field: &'static str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(Error::InvalidGeometry {
                element: element.to_owned(),
                field,
                value: v,
            })
        }
    };
    // (half-length along the shape's own z or longest axis, that axis, radius)
    let (half, axis, radius) = match *geometry {
        urdf_rs::Geometry::Mesh { .. } => return Ok(None),
        urdf_rs::Geometry::Sphere { radius } => (0.0, Vector3::z(), nonneg("radius", radius)?),
        urdf_rs::Geometry::Cylinder { radius, length }
        | urdf_rs::Geometry::Capsule { radius, length } => (
            0.5 * nonneg("length", length)?,
            Vector3::z(),
            nonneg("radius", radius)?,
        ),
        urdf_rs::Geometry::Box { size } => {
            let mut s = [0.0; 3];
            for (i, v) in size.iter().enumerate() {
                s[i] = 0.5 * nonneg("size", *v)?;
            }
            let long = if s[0] >= s[1] && s[0] >= s[2] {
                0
            } else if s[1] >= s[2] {
                1
            } else {
                2
            };
            let [o1, o2] = [(long + 1) % 3, (long + 2) % 3];
            let mut axis = Vector3::zeros();
            axis[long] = 1.0;
            (s[long], axis, s[o1].hypot(s[o2]))
        }
    };
    let xyz = *origin.xyz;
    let rpy = *origin.rpy;
    if !xyz.iter().chain(&rpy).all(|v| v.is_finite()) {
        return Err(Error::NonFinite {
            element: element.to_owned(),
            field: "origin",
        });
    }
    let link_from_shape = Pose::from_xyz_rpy(xyz, rpy);
    let end = Point3::from(axis * half);
    Ok(Some(Capsule {
        a: link_from_shape.transform_point(&(-end.coords).into()),
        b: link_from_shape.transform_point(&end),
        radius,
    }))
}
