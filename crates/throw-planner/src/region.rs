//! The region of the floor a robot can throw into: a counter-clockwise polygon in the world
//! frame, saved beside the robot's source throw ([`crate::first_throw`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::DataError;
use crate::files;

/// Version of the region file format ([`Region::save`]).
pub const REGION_VERSION: u32 = 1;

/// Largest coordinate a region may have \[m\] (as `kinematics::MAX_REACH`: no throw comes near
/// it, and squaring such distances must not overflow).
pub const MAX_REGION_EXTENT: f64 = 1e6;

/// Where on the bin's plane a robot can throw: a simple polygon, counter-clockwise seen from
/// above, in the world frame \[m\]. [`crate::PlannerConfig::region`] makes it the planner's
/// operating range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// The vertices `[x, y]`, counter-clockwise, the last not repeating the first (≥ 3).
    pub polygon: Vec<[f64; 2]>,
    /// The height of the plane the region lies in (the bin's rim) \[m\].
    pub bin_height: f64,
    /// The point the region's rays start from (below the aiming joint's axis) \[m\].
    pub origin: [f64; 2],
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RegionFile {
    version: u32,
    #[serde(flatten)]
    region: Region,
}

impl Region {
    /// Checks the polygon: at least three finite vertices, counter-clockwise (positive area).
    pub fn validate(&self) -> Result<(), String> {
        if self.polygon.len() < 3 {
            return Err(format!(
                "a region needs at least 3 vertices, this one has {}",
                self.polygon.len()
            ));
        }
        if let Some(i) = self
            .polygon
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(format!("vertex {i} is not finite"));
        }
        if !(self.bin_height.is_finite() && self.origin.iter().all(|v| v.is_finite())) {
            return Err("bin_height and origin must be finite".into());
        }
        let extent = self.extent().max(self.bin_height.abs());
        if extent > MAX_REGION_EXTENT {
            return Err(format!(
                "a coordinate of {extent} m is beyond {MAX_REGION_EXTENT} m (a unit error?)"
            ));
        }
        if self.area().is_nan() || self.area() <= 0.0 {
            return Err(format!(
                "the vertices must run counter-clockwise around a positive area (signed area {} m²)",
                self.area()
            ));
        }
        Ok(())
    }

    /// Signed area (shoelace formula): positive for a counter-clockwise polygon \[m²\].
    pub fn area(&self) -> f64 {
        let n = self.polygon.len();
        (0..n)
            .map(|i| {
                let (a, b) = (self.polygon[i], self.polygon[(i + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            / 2.0
    }

    /// The polygon's bounding box: `([x_min, y_min], [x_max, y_max])` \[m\].
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &self.polygon {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// The largest absolute coordinate of the polygon and its origin \[m\].
    fn extent(&self) -> f64 {
        self.polygon
            .iter()
            .chain(std::iter::once(&self.origin))
            .flat_map(|p| p.iter())
            .fold(0.0, |m: f64, v| m.max(v.abs()))
    }

    /// True when `p` lies inside the polygon or on its boundary (within rounding: 10⁻¹² of the
    /// region's extent).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let n = self.polygon.len();
        let tolerance = 1e-12 * (1.0 + self.extent());
        let mut inside = false;
        for i in 0..n {
            let (a, b) = (self.polygon[i], self.polygon[(i + 1) % n]);
            if distance_to_segment(p, a, b) <= tolerance {
                return true;
            }
            // Even-odd rule: count crossings of the ray from `p` towards +x.
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if x > p[0] {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// The point of the region nearest to `p` (`p` itself when inside).
    pub fn nearest(&self, p: [f64; 2]) -> [f64; 2] {
        if self.contains(p) {
            return p;
        }
        let n = self.polygon.len();
        let mut best = (f64::INFINITY, p);
        for i in 0..n {
            let (a, b) = (self.polygon[i], self.polygon[(i + 1) % n]);
            let c = closest_on_segment(p, a, b);
            let d = (c[0] - p[0]).hypot(c[1] - p[1]);
            if d < best.0 {
                best = (d, c);
            }
        }
        best.1
    }

    /// The region as JSON (`{"version": 1, "polygon": [[x, y], …], "bin_height": h, "origin":
    /// [x, y]}`).
    pub fn to_json(&self) -> Result<String, DataError> {
        Ok(serde_json::to_string_pretty(&RegionFile {
            version: REGION_VERSION,
            region: self.clone(),
        })?)
    }

    /// Reads a region from JSON (checked as in [`Self::validate`]).
    pub fn from_json(text: &str) -> Result<Region, DataError> {
        let f: RegionFile = serde_json::from_str(text)?;
        if f.version != REGION_VERSION {
            return Err(DataError::UnsupportedFileVersion {
                what: "region",
                version: f.version,
                supported: REGION_VERSION,
            });
        }
        f.region
            .validate()
            .map_err(|reason| DataError::InvalidRegion { reason })?;
        Ok(f.region)
    }

    /// Writes the region to `path` as JSON.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        files::write_atomically(path.as_ref(), self.to_json()?.as_bytes())
    }

    /// Reads a region written by [`Self::save`].
    pub fn load(path: impl AsRef<Path>) -> Result<Region, DataError> {
        Region::from_json(&files::read_to_string(path.as_ref())?)
    }
}

fn closest_on_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [a[0] + t * dx, a[1] + t * dy]
}

fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let c = closest_on_segment(p, a, b);
    (c[0] - p[0]).hypot(c[1] - p[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Region {
        Region {
            polygon: vec![[1.0, -1.0], [2.0, -1.0], [2.0, 1.0], [1.0, 1.0]],
            bin_height: 0.0,
            origin: [0.0; 2],
        }
    }

    #[test]
    fn a_square_contains_its_inside_and_boundary_only() {
        let r = square();
        assert_eq!(r.area(), 2.0);
        assert!(r.validate().is_ok());
        assert!(r.contains([1.5, 0.0]));
        assert!(r.contains([1.0, 0.3]));
        assert!(r.contains([2.0, 1.0]));
        assert!(!r.contains([0.99, 0.0]));
        assert!(!r.contains([1.5, 1.01]));
        assert_eq!(r.nearest([1.5, 0.5]), [1.5, 0.5]);
        assert_eq!(r.nearest([3.0, 0.0]), [2.0, 0.0]);
        assert_eq!(r.nearest([0.0, 2.0]), [1.0, 1.0]);
    }

    #[test]
    fn a_clockwise_or_degenerate_polygon_is_refused() {
        let mut r = square();
        r.polygon.reverse();
        assert!(r.validate().unwrap_err().contains("counter-clockwise"));
        r.polygon.truncate(2);
        assert!(r.validate().unwrap_err().contains("at least 3"));
        let mut r = square();
        r.polygon[1][0] = f64::NAN;
        assert!(r.validate().unwrap_err().contains("vertex 1"));
        let mut r = square();
        r.polygon[2][1] = 1e7;
        assert!(r.validate().unwrap_err().contains("beyond"));
    }

    #[test]
    fn a_region_round_trips_through_json() {
        let r = square();
        let back = Region::from_json(&r.to_json().unwrap()).unwrap();
        assert_eq!(back, r);
        let bad = r
            .to_json()
            .unwrap()
            .replace("\"version\": 1", "\"version\": 7");
        assert!(matches!(
            Region::from_json(&bad),
            Err(DataError::UnsupportedFileVersion { version: 7, .. })
        ));
    }
}
