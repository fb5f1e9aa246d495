//! A pinhole camera over the bin's plane (§7.2): pixel → point on a horizontal plane and back.

use kinematics::Pose;
use kinematics::nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, check_finite};

/// Pinhole intrinsics (no distortion) \[px\].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Intrinsics {
    /// Focal length along the image's x axis \[px\], > 0.
    pub fx: f64,
    /// Focal length along the image's y axis \[px\], > 0.
    pub fy: f64,
    /// Principal point, x \[px\].
    pub cx: f64,
    /// Principal point, y \[px\].
    pub cy: f64,
}

/// A calibrated pinhole camera: intrinsics and the camera's pose in the world frame.
///
/// The camera frame is the computer-vision one: `x` to the right of the image, `y` down, `z`
/// along the optical axis. A world point `p` is seen at the pixel
/// `(fx·x/z + cx, fy·y/z + cy)` with `(x, y, z) = Rᵀ(p − c)`, `c` the camera centre and `R` its
/// orientation. Distortion is not modelled: undistort pixels before [`Camera::pixel_to_plane`].
///
/// In JSON: `{"intrinsics": {"fx": .., "fy": .., "cx": .., "cy": ..}, "position": [x, y, z],
/// "rpy": [roll, pitch, yaw]}` with `rpy` the URDF convention (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`)
/// for the camera frame; [`Camera::looking_at`] builds one from where it looks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Intrinsics.
    pub intrinsics: Intrinsics,
    /// Camera centre in the world frame \[m\].
    pub position: [f64; 3],
    /// Orientation of the camera frame in the world frame, URDF roll-pitch-yaw \[rad\].
    pub rpy: [f64; 3],
}

impl Camera {
    /// A camera at `position` whose optical axis points at `target` (world frame \[m\]), with the
    /// image's x axis horizontal (to the right when looking along the axis). Fails when the two
    /// points coincide or the axis is vertical (the image's "right" is then undefined).
    pub fn looking_at(
        intrinsics: Intrinsics,
        position: [f64; 3],
        target: [f64; 3],
    ) -> Result<Camera, Error> {
        let d = Vector3::from(target) - Vector3::from(position);
        // Scaled first (kinematics::unit_vector), so that far-apart points do not overflow.
        let z = kinematics::unit_vector([d.x, d.y, d.z]).filter(|_| {
            let scale = d.amax();
            scale * (d / scale).norm() >= 1e-9
        });
        let x = z
            .map(|z| z.cross(&Vector3::z()))
            .filter(|x| x.norm() >= 1e-9)
            .map(|x| x.normalize());
        let (Some(z), Some(x)) = (z, x) else {
            return Err(Error::InvalidCamera {
                reason: "the optical axis must be non-zero and not vertical",
            });
        };
        let y = z.cross(&x);
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        let (roll, pitch, yaw) = r.euler_angles();
        let camera = Camera {
            intrinsics,
            position,
            rpy: [roll, pitch, yaw],
        };
        camera.validate()?;
        Ok(camera)
    }

    /// Checks that every number is finite and the focal lengths are positive.
    pub fn validate(&self) -> Result<(), Error> {
        let i = &self.intrinsics;
        for v in [i.fx, i.fy, i.cx, i.cy]
            .into_iter()
            .chain(self.position)
            .chain(self.rpy)
        {
            check_finite("camera parameter", v)?;
        }
        if i.fx <= 0.0 || i.fy <= 0.0 {
            return Err(Error::InvalidCamera {
                reason: "focal lengths must be > 0 px",
            });
        }
        Ok(())
    }

    /// `world_from_camera`.
    pub fn pose(&self) -> Pose {
        Pose::from_xyz_rpy(self.position, self.rpy)
    }

    /// The camera moved by `camera_from_moved = [x, y, z, roll, pitch, yaw]` (m, rad) in its own
    /// frame: `world_from_moved = world_from_camera · camera_from_moved`.
    pub fn with_pose_error(&self, error: [f64; 6]) -> Camera {
        let moved = Pose::from_xyz_rpy(
            [error[0], error[1], error[2]],
            [error[3], error[4], error[5]],
        );
        let pose = self.pose().compose(&moved);
        let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(pose.rotation).euler_angles();
        Camera {
            intrinsics: self.intrinsics,
            position: pose.translation.into(),
            rpy: [roll, pitch, yaw],
        }
    }

    /// The pixel `[u, v]` at which the world point `point` \[m\] is seen; an error for a point
    /// on or behind the camera's image plane.
    pub fn project(&self, point: [f64; 3]) -> Result<[f64; 2], Error> {
        let pose = self.pose();
        let p = pose.rotation.transpose() * (Vector3::from(point) - pose.translation);
        if p.z.is_nan() || p.z <= 0.0 {
            return Err(Error::BehindCamera { depth: p.z });
        }
        let i = &self.intrinsics;
        Ok([i.fx * p.x / p.z + i.cx, i.fy * p.y / p.z + i.cy])
    }

    /// The point of the horizontal plane `z = height` \[m\] seen at `pixel`: the viewing ray
    /// through the pixel intersected with the plane. An error when the ray is parallel to the
    /// plane or meets it behind the camera.
    pub fn pixel_to_plane(&self, pixel: [f64; 2], height: f64) -> Result<[f64; 3], Error> {
        check_finite("pixel", pixel[0])?;
        check_finite("pixel", pixel[1])?;
        check_finite("plane height", height)?;
        let i = &self.intrinsics;
        let pose = self.pose();
        let ray =
            pose.rotation * Vector3::new((pixel[0] - i.cx) / i.fx, (pixel[1] - i.cy) / i.fy, 1.0);
        let t = (height - pose.translation.z) / ray.z;
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::PlaneNotVisible { height });
        }
        Ok((pose.translation + ray * t).into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const INTRINSICS: Intrinsics = Intrinsics {
        fx: 600.0,
        fy: 610.0,
        cx: 320.0,
        cy: 240.0,
    };

    /// A head camera 1.6 m up, looking at a point 1.8 m ahead on the floor.
    fn head() -> Camera {
        Camera::looking_at(INTRINSICS, [0.1, 0.0, 1.6], [1.8, 0.0, 0.0]).unwrap()
    }

    #[test]
    fn pixel_to_plane_and_back_round_trip() {
        let cam = head();
        for p in [
            [1.8, 0.0, 0.34],
            [1.2, 0.6, 0.34],
            [2.4, -0.9, 0.0],
            [1.0, 0.3, 0.8],
        ] {
            let px = cam.project(p).unwrap();
            let back = cam.pixel_to_plane(px, p[2]).unwrap();
            for k in 0..3 {
                assert_relative_eq!(back[k], p[k], epsilon = 1e-12);
            }
        }
        // The target is on the optical axis: the principal point.
        let px = cam.project([1.8, 0.0, 0.0]).unwrap();
        assert_relative_eq!(px[0], INTRINSICS.cx, epsilon = 1e-9);
        assert_relative_eq!(px[1], INTRINSICS.cy, epsilon = 1e-9);
    }

    #[test]
    fn reprojection_matches_the_closed_form_of_a_camera_looking_straight_down() {
        // Straight down is vertical, so build the pose by hand: x → world −y, y → world −x,
        // z → world −z (roll π about x after yaw −π/2), at height H above the origin.
        let h = 2.0;
        let cam = Camera {
            intrinsics: INTRINSICS,
            position: [0.0, 0.0, h],
            rpy: [std::f64::consts::PI, 0.0, -std::f64::consts::FRAC_PI_2],
        };
        // A floor point (x, y, 0) is at depth H; image x = −y·f/H, image y = −x·f/H.
        let (x, y) = (0.4, -0.25);
        let px = cam.project([x, y, 0.0]).unwrap();
        assert_relative_eq!(
            px[0],
            INTRINSICS.fx * (-y) / h + INTRINSICS.cx,
            epsilon = 1e-9
        );
        assert_relative_eq!(
            px[1],
            INTRINSICS.fy * (-x) / h + INTRINSICS.cy,
            epsilon = 1e-9
        );
        // A pixel at (cx + fx, cy) is one focal length right: the floor point y = −H.
        let p = cam
            .pixel_to_plane([INTRINSICS.cx + INTRINSICS.fx, INTRINSICS.cy], 0.0)
            .unwrap();
        assert_relative_eq!(p[1], -h, epsilon = 1e-12);
        assert_relative_eq!(p[0], 0.0, epsilon = 1e-12);
    }

    #[test]
    fn a_camera_that_does_not_see_the_plane_is_an_error() {
        // Looking horizontally: the principal ray never meets a plane below it ahead, and the
        // upper half of the image looks above the horizon.
        let cam = Camera::looking_at(INTRINSICS, [0.0, 0.0, 1.5], [5.0, 0.0, 1.5]).unwrap();
        assert!(matches!(
            cam.pixel_to_plane([320.0, 240.0], 0.0),
            Err(Error::PlaneNotVisible { .. })
        ));
        assert!(matches!(
            cam.pixel_to_plane([320.0, 100.0], 0.0),
            Err(Error::PlaneNotVisible { .. })
        ));
        assert!(cam.pixel_to_plane([320.0, 400.0], 0.0).is_ok());
        // A point behind the camera has no pixel.
        assert!(matches!(
            cam.project([-1.0, 0.0, 1.0]),
            Err(Error::BehindCamera { .. })
        ));
        // Bad cameras.
        assert!(Camera::looking_at(INTRINSICS, [0.0, 0.0, 2.0], [0.0, 0.0, 0.0]).is_err());
        let bad = Intrinsics {
            fx: 0.0,
            ..INTRINSICS
        };
        assert!(matches!(
            Camera::looking_at(bad, [0.0, 0.0, 2.0], [1.0, 0.0, 0.0]),
            Err(Error::InvalidCamera { .. })
        ));
        assert!(cam.pixel_to_plane([f64::NAN, 0.0], 0.0).is_err());
    }

    #[test]
    fn a_pose_error_moves_the_camera_in_its_own_frame() {
        let cam = head();
        let moved = cam.with_pose_error([0.0, 0.0, 0.1, 0.0, 0.0, 0.0]);
        // 0.1 m along the optical axis.
        let axis = cam.pose().rotation * Vector3::z();
        for k in 0..3 {
            assert_relative_eq!(
                moved.position[k],
                cam.position[k] + 0.1 * axis[k],
                epsilon = 1e-12
            );
        }
        // No error: the same camera, up to the rounding of the rpy round trip.
        let (p, q) = (
            cam.project([1.5, 0.2, 0.3]).unwrap(),
            cam.with_pose_error([0.0; 6])
                .project([1.5, 0.2, 0.3])
                .unwrap(),
        );
        assert_relative_eq!(p[0], q[0], epsilon = 1e-9);
        assert_relative_eq!(p[1], q[1], epsilon = 1e-9);
    }
}
