//! The lab's camera: the landing is seen through a real lens (radial distortion) by a camera
//! that is not quite where its calibration says, and mapped back onto the bin's plane with the
//! calibration.
//!
//! How it differs from the catalogue's `vision_bias` (`ballistic_fwd::VisionBias`): the
//! catalogue's camera is an ideal pinhole whose pose is wrong; here the lens also bends the image
//! (`r' = r (1 + k₁ r² + k₂ r⁴)` in normalised coordinates, which the calibration does not undo),
//! the pixel is read with Gaussian noise, and the pose error is given as where the real camera
//! is and how it is turned, not as the catalogue's `pose_error` vector.

use serde::{Deserialize, Serialize};

use crate::error::{Error, check_range};

/// The camera over the bin's plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LabCamera {
    /// Where the calibration says the camera's centre is, in the world \[m\]. Default:
    /// `[2, 0, 3.5]`, above the middle of a throwbot's operating range.
    pub position: [f64; 3],
    /// Where the calibration says its optical axis meets the bin's plane, in the world (x, y)
    /// \[m\]. Default: `[2, 0]`.
    pub looks_at: [f64; 2],
    /// Focal length \[px\], in `[100, 10000]`. Default: 900.
    pub focal_px: f64,
    /// Where the real camera's centre is, relative to the calibrated one \[m\], each in
    /// `[−0.2, 0.2]`. Default: 0.
    pub position_error: [f64; 3],
    /// How the real camera is turned relative to the calibrated one: a rotation vector in the
    /// camera's frame (x right, y down, z along the axis) \[rad\], each in `[−0.1, 0.1]`.
    /// Default: 0.
    pub rotation_error: [f64; 3],
    /// The real lens's radial distortion `[k₁, k₂]` that the calibration leaves out, each in
    /// `[−0.5, 0.5]`. Default: none.
    pub distortion: [f64; 2],
}

impl Default for LabCamera {
    fn default() -> Self {
        LabCamera {
            position: [2.0, 0.0, 3.5],
            looks_at: [2.0, 0.0],
            focal_px: 900.0,
            position_error: [0.0; 3],
            rotation_error: [0.0; 3],
            distortion: [0.0; 2],
        }
    }
}

type M3 = [[f64; 3]; 3];

fn mul(m: &M3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn mul_t(m: &M3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2])
}

fn matmul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Rodrigues' rotation matrix of rotation vector `r`.
fn rotation(r: [f64; 3]) -> M3 {
    let t = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    if t < 1e-15 {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    let k = [r[0] / t, r[1] / t, r[2] / t];
    let (s, c) = t.sin_cos();
    let v = 1.0 - c;
    [
        [
            c + k[0] * k[0] * v,
            k[0] * k[1] * v - k[2] * s,
            k[0] * k[2] * v + k[1] * s,
        ],
        [
            k[1] * k[0] * v + k[2] * s,
            c + k[1] * k[1] * v,
            k[1] * k[2] * v - k[0] * s,
        ],
        [
            k[2] * k[0] * v - k[1] * s,
            k[2] * k[1] * v + k[0] * s,
            c + k[2] * k[2] * v,
        ],
    ]
}

impl LabCamera {
    /// Checks every setting's range and that the camera sees the plane at `height`.
    pub fn validate(&self, height: f64) -> Result<(), Error> {
        check_range("camera.focal_px", self.focal_px, (100.0, 10_000.0))?;
        for v in self.position.iter().chain(&self.looks_at) {
            check_range("camera position", *v, (-100.0, 100.0))?;
        }
        for v in self.position_error {
            check_range("camera.position_error", v, (-0.2, 0.2))?;
        }
        for v in self.rotation_error {
            check_range("camera.rotation_error", v, (-0.1, 0.1))?;
        }
        for v in self.distortion {
            check_range("camera.distortion", v, (-0.5, 0.5))?;
        }
        if self.position[2] <= height + 0.5 {
            return Err(Error::CameraBelowPlane {
                camera_height: self.position[2],
                plane_height: height,
            });
        }
        Ok(())
    }

    /// The calibrated camera's orientation (columns: the camera's x, y, z in the world).
    fn calibrated_frame(&self, height: f64) -> M3 {
        let target = [self.looks_at[0], self.looks_at[1], height];
        let z = unit([
            target[0] - self.position[0],
            target[1] - self.position[1],
            target[2] - self.position[2],
        ]);
        // Image x horizontal; when looking straight down, along world −y.
        let h = cross(z, [0.0, 0.0, 1.0]);
        let hn = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let x = if hn > 1e-9 {
            [h[0] / hn, h[1] / hn, h[2] / hn]
        } else {
            [0.0, -1.0, 0.0]
        };
        let y = cross(z, x);
        [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
    }

    /// True when the camera is exactly where its calibration says and its lens is ideal.
    pub fn is_ideal(&self) -> bool {
        self.position_error == [0.0; 3]
            && self.rotation_error == [0.0; 3]
            && self.distortion == [0.0; 2]
    }

    /// Where the lab reports a point of the plane at `height` that the real camera sees, with
    /// `pixel_noise` \[px\] added to the pixel read (a pair of standard normal draws).
    pub(crate) fn report(&self, point: [f64; 3], height: f64, pixel_noise: [f64; 2]) -> [f64; 2] {
        if self.is_ideal() && pixel_noise == [0.0; 2] {
            return [point[0], point[1]];
        }
        let calibrated = self.calibrated_frame(height);
        // The real camera.
        let real = matmul(&calibrated, &rotation(self.rotation_error));
        let centre = [
            self.position[0] + self.position_error[0],
            self.position[1] + self.position_error[1],
            self.position[2] + self.position_error[2],
        ];
        let p = mul_t(
            &real,
            [
                point[0] - centre[0],
                point[1] - centre[1],
                point[2] - centre[2],
            ],
        );
        let (x, y) = (p[0] / p[2], p[1] / p[2]);
        let r2 = x * x + y * y;
        let bend = 1.0 + self.distortion[0] * r2 + self.distortion[1] * r2 * r2;
        let f = self.focal_px;
        let (u, v) = (f * x * bend + pixel_noise[0], f * y * bend + pixel_noise[1]);
        // Back through the calibrated (ideal) camera onto the plane.
        let ray = mul(&calibrated, [u / f, v / f, 1.0]);
        let s = (height - self.position[2]) / ray[2];
        [self.position[0] + s * ray[0], self.position[1] + s * ray[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_ideal_camera_reports_the_point_itself() {
        let cam = LabCamera::default();
        let p = [1.7, -0.3, 0.34];
        let r = cam.report(p, 0.34, [0.0; 2]);
        assert_eq!(r, [1.7, -0.3]);
        // The long way round (a zero pixel noise of the general path) agrees.
        let tilted = LabCamera {
            position: [0.5, -1.0, 2.5],
            ..LabCamera::default()
        };
        let r = tilted.report(p, 0.34, [1e-300, 0.0]);
        assert!(
            (r[0] - 1.7).abs() < 1e-12 && (r[1] + 0.3).abs() < 1e-12,
            "{r:?}"
        );
    }

    #[test]
    fn a_moved_camera_looking_down_shifts_the_report_by_the_parallax() {
        // Straight down over the plane: a point is seen from the moved camera at the angle it has
        // from there and put back from the calibrated centre, so a real camera 1 cm along +x
        // reports every point 1 cm along −x (a pure translation of the plane).
        let cam = LabCamera {
            position: [2.0, 0.0, 3.5],
            looks_at: [2.0, 0.0],
            position_error: [0.01, 0.0, 0.0],
            ..LabCamera::default()
        };
        let r = cam.report([2.3, 0.2, 0.5], 0.5, [0.0; 2]);
        assert!(
            (r[0] - 2.29).abs() < 1e-12 && (r[1] - 0.2).abs() < 1e-12,
            "{r:?}"
        );
    }

    #[test]
    fn distortion_moves_points_radially_from_the_axis() {
        let cam = LabCamera {
            distortion: [0.1, 0.0],
            ..LabCamera::default()
        };
        let h = 0.34;
        let axis = cam.report([2.0, 0.0, h], h, [0.0; 2]);
        assert!((axis[0] - 2.0).abs() < 1e-12 && axis[1].abs() < 1e-12);
        let off = cam.report([2.5, 0.0, h], h, [0.0; 2]);
        // Barrel (k₁ > 0 here pushes outwards): 0.5 m out at 3.16 m depth, r² = 0.025.
        let d = 3.5 - h;
        let r2 = (0.5 / d) * (0.5 / d);
        assert!(
            (off[0] - (2.0 + 0.5 * (1.0 + 0.1 * r2))).abs() < 1e-9,
            "{off:?}"
        );
    }
}
