//! Keep-out geometry (beyond the paper): planes the arm stays clear of over the whole throw —
//! above all the table a mounted arm stands on.
//!
//! Every link that a moving joint can lower towards a plane is checked at its frame (a sphere of
//! [`KeepOutConfig::frame_radius`]) and by the capsules of its URDF collision (or visual)
//! primitives ([`kinematics::ChainLink::capsules`]); the ball in the hand likewise. The search
//! scores a candidate by how deep its worst point goes into a plane's margin over the throw
//! (sampled at [`KeepOutConfig::search_samples`] instants and refined about the worst one: a
//! penalty of Eq. 10's kind, in metres), and a plan is accepted only when every tick of the
//! control rate keeps clear.

use bezier_traj::JointMotion;
use kinematics::nalgebra::{Point3, Vector3};
use kinematics::{Capsule, JointKind, Model, forward_with_jacobian, link_poses};
use serde::{Deserialize, Serialize};

use crate::config::invalid;
use crate::error::PlanError;
use crate::first_throw::rest_posture;

/// The most planes a configuration may list.
pub const MAX_KEEP_OUT_PLANES: usize = 16;

/// The most instants the search may check per candidate.
pub const MAX_KEEP_OUT_SAMPLES: usize = 1000;

/// A plane the arm keeps to one side of: the allowed side is `normal · p ≥ offset` (world
/// frame, metres), e.g. a wall at `x = 0.6` in front of the robot is `normal: [-1, 0, 0]`,
/// `offset: -0.6`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepOutPlane {
    /// The plane's normal, pointing to the side the arm keeps to (need not be unit length).
    pub normal: [f64; 3],
    /// `normal · p` on the plane, for the normal made unit length \[m\].
    pub offset: f64,
    /// A name for messages (default: `plane k`).
    #[serde(default)]
    pub name: Option<String>,
}

/// What the arm keeps clear of over the whole throw (beyond the paper). Default: the table of
/// a mounted arm, 2 cm clear, each link frame a 5 cm sphere.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KeepOutConfig {
    /// Keep the arm above the surface it is mounted on: when the chain is mounted
    /// (`kinematics::Model::with_base` with any placement other than the identity) the base
    /// link's x-y plane through its origin, the arm on its +z side — for an arm on a table, the
    /// table top. An unmounted chain (base at the world's origin) has no table unless
    /// [`Self::table_height`] says where. Default: true.
    pub table: bool,
    /// A horizontal table top at this height in the world frame \[m\], instead of the mount's
    /// plane: for a base link whose origin is not on the surface it stands on, or a chain whose
    /// URDF already places it (then the base placement is the identity). Needs
    /// [`Self::table`]. Default: none.
    pub table_height: Option<f64>,
    /// Further planes to keep clear of (walls, a shelf), at most [`MAX_KEEP_OUT_PLANES`].
    /// Default: none.
    pub planes: Vec<KeepOutPlane>,
    /// Clearance every checked point keeps from every plane \[m\], in `[0, 1]`. Default: 0.02.
    pub margin: f64,
    /// Radius of the sphere checked about each link's frame and the ball's centre \[m\], in
    /// `[0, 1]`: a link known only by its frame (no primitive geometry in the URDF; meshes are
    /// not read) is assumed this thick. Default: 0.05.
    pub frame_radius: f64,
    /// Instants of the throw the search checks per candidate, in `[4, 1000]` (the worst one is
    /// then refined; a plan is checked at every control tick). Default: 24.
    pub search_samples: usize,
}

impl Default for KeepOutConfig {
    fn default() -> Self {
        KeepOutConfig {
            table: true,
            table_height: None,
            planes: Vec::new(),
            margin: 0.02,
            frame_radius: 0.05,
            search_samples: 24,
        }
    }
}

impl KeepOutConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), PlanError> {
        if let Some(h) = self.table_height
            && !h.is_finite()
        {
            return Err(invalid(
                "keep_out.table_height",
                format!("{h} must be finite"),
            ));
        }
        if self.table_height.is_some() && !self.table {
            return Err(invalid(
                "keep_out.table_height",
                "is set while keep_out.table is false: set table to true to use it",
            ));
        }
        if self.planes.len() > MAX_KEEP_OUT_PLANES {
            return Err(invalid(
                "keep_out.planes",
                format!(
                    "{} planes: at most {MAX_KEEP_OUT_PLANES}",
                    self.planes.len()
                ),
            ));
        }
        for (k, p) in self.planes.iter().enumerate() {
            if kinematics::unit_vector(p.normal).is_none() || !p.offset.is_finite() {
                return Err(invalid(
                    "keep_out.planes",
                    format!(
                        "plane {k}: normal {:?} must be finite and non-zero, offset {} finite",
                        p.normal, p.offset
                    ),
                ));
            }
        }
        for (what, v) in [
            ("keep_out.margin", self.margin),
            ("keep_out.frame_radius", self.frame_radius),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(invalid(what, format!("{v} m must be in [0, 1]")));
            }
        }
        if !(4..=MAX_KEEP_OUT_SAMPLES).contains(&self.search_samples) {
            return Err(invalid(
                "keep_out.search_samples",
                format!(
                    "{} must be in [4, {MAX_KEEP_OUT_SAMPLES}]",
                    self.search_samples
                ),
            ));
        }
        Ok(())
    }
}

/// How close a throw's lowest point comes to a keep-out plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clearance {
    /// The signed distance of the point nearest to a plane from it, over the whole throw \[m\]
    /// (negative: on the wrong side).
    pub distance: f64,
    /// The clearance required ([`KeepOutConfig::margin`]) \[m\]; the throw keeps clear when
    /// `distance ≥ margin`.
    pub margin: f64,
    /// Which link (or `"ball"`) comes nearest.
    pub link: String,
    /// Which plane (`"table"`, or a [`KeepOutPlane::name`]).
    pub plane: String,
    /// When, from the trajectory's start \[s\].
    pub time: f64,
}

impl Clearance {
    /// True when the throw keeps the required clearance.
    pub fn is_clear(&self) -> bool {
        self.distance >= self.margin
    }
}

#[derive(Clone, Debug)]
struct Plane {
    normal: Vector3<f64>,
    offset: f64,
    name: String,
}

/// One checked shape: a capsule on a link (or the ball on the tip), and the planes it is checked
/// against (a bit each).
#[derive(Clone, Debug)]
struct Item {
    link: usize,
    capsule: Capsule,
    planes: u32,
    name: String,
}

/// The keep-out geometry of one chain, ready to check (built by [`KeepOut::new`]).
#[derive(Clone, Debug)]
pub(crate) struct KeepOut {
    planes: Vec<Plane>,
    items: Vec<Item>,
    margin: f64,
    samples: usize,
}

/// Scratch space of [`KeepOut`]: a kinematics workspace and a joint vector.
#[derive(Clone, Debug)]
pub(crate) struct KeepOutData {
    kin: kinematics::Data,
    q: Vec<f64>,
}

/// The worst point found: its clearance beyond the margin \[m\], when, and which item and plane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Worst {
    pub(crate) excess: f64,
    time: f64,
    item: usize,
    plane: usize,
}

impl KeepOut {
    /// The keep-out of `model` under `config`; `None` when there is nothing to keep clear of (an
    /// unmounted chain without planes).
    pub(crate) fn new(model: &Model, config: &KeepOutConfig) -> Result<Option<KeepOut>, PlanError> {
        config.validate()?;
        let mut planes = Vec::new();
        if config.table {
            let mount = model.base_placement();
            if let Some(h) = config.table_height {
                planes.push(Plane {
                    normal: Vector3::z(),
                    offset: h,
                    name: "table".into(),
                });
            } else if *mount != kinematics::Pose::IDENTITY {
                let normal = mount.rotation.column(2).into_owned();
                planes.push(Plane {
                    offset: normal.dot(&mount.translation),
                    normal,
                    name: "table".into(),
                });
            }
        }
        for (k, p) in config.planes.iter().enumerate() {
            // Validated above: every normal is finite and non-zero.
            let Some(normal) = kinematics::unit_vector(p.normal) else {
                continue;
            };
            planes.push(Plane {
                normal,
                offset: p.offset,
                name: p.name.clone().unwrap_or_else(|| format!("plane {k}")),
            });
        }
        if planes.is_empty() {
            return Ok(None);
        }
        let first = planes
            .iter()
            .map(|p| first_lowering_joint(model, &p.normal))
            .collect::<Result<Vec<_>, _>>()?;
        let mut items = Vec::new();
        let links = model.links();
        for (li, link) in links.iter().enumerate() {
            // The planes a joint can move this link towards.
            let mask = first
                .iter()
                .enumerate()
                .filter(|&(_, f)| link.carrying_joint().is_some_and(|b| b >= *f))
                .fold(0u32, |m, (k, _)| m | 1 << k);
            if mask == 0 {
                continue;
            }
            let frame = Capsule {
                a: Point3::origin(),
                b: Point3::origin(),
                radius: config.frame_radius,
            };
            for capsule in std::iter::once(frame).chain(link.capsules().iter().copied()) {
                items.push(Item {
                    link: li,
                    capsule,
                    planes: mask,
                    name: link.name().to_owned(),
                });
            }
            if li + 1 == links.len() {
                let ball = Point3::from(model.tool().translation);
                items.push(Item {
                    link: li,
                    capsule: Capsule {
                        a: ball,
                        b: ball,
                        radius: config.frame_radius,
                    },
                    planes: mask,
                    name: "ball".into(),
                });
            }
        }
        Ok(Some(KeepOut {
            planes,
            items,
            margin: config.margin,
            samples: config.search_samples,
        }))
    }

    pub(crate) fn make_data(&self, model: &Model) -> KeepOutData {
        KeepOutData {
            kin: model.make_data(),
            q: vec![0.0; model.dof()],
        }
    }

    /// The worst clearance beyond the margin at the joint positions in `data.q`.
    fn at(&self, model: &Model, data: &mut KeepOutData, time: f64) -> Result<Worst, PlanError> {
        let poses = link_poses(model, &mut data.kin, &data.q)?;
        let mut worst = Worst {
            excess: f64::INFINITY,
            time,
            item: 0,
            plane: 0,
        };
        for (i, item) in self.items.iter().enumerate() {
            for (k, plane) in self.planes.iter().enumerate() {
                if item.planes & (1 << k) == 0 {
                    continue;
                }
                let excess = item.capsule.lowest_along(&poses[item.link], &plane.normal)
                    - plane.offset
                    - self.margin;
                if excess < worst.excess {
                    worst = Worst {
                        excess,
                        time,
                        item: i,
                        plane: k,
                    };
                }
            }
        }
        Ok(worst)
    }

    /// The worst clearance of the motions at `time`.
    fn at_time(
        &self,
        model: &Model,
        data: &mut KeepOutData,
        motions: &[JointMotion],
        time: f64,
    ) -> Result<Worst, PlanError> {
        for (q, m) in data.q.iter_mut().zip(motions) {
            *q = m.state_at(time).q;
        }
        self.at(model, data, time)
    }

    /// How deep the throw's motions go into the margin, for the search: the worst of
    /// [`KeepOutConfig::search_samples`] evenly spaced instants, refined by golden-section search
    /// between its neighbours (0 when clear) \[m\]. No allocation.
    pub(crate) fn violation(
        &self,
        model: &Model,
        data: &mut KeepOutData,
        motions: &[JointMotion],
    ) -> Result<f64, PlanError> {
        let duration = duration_of(motions);
        let n = self.samples;
        let dt = duration / (n - 1) as f64;
        let mut worst = self.at_time(model, data, motions, 0.0)?;
        let mut worst_k = 0;
        for k in 1..n {
            let w = self.at_time(model, data, motions, k as f64 * dt)?;
            if w.excess < worst.excess {
                (worst, worst_k) = (w, k);
            }
        }
        if dt > 0.0 {
            // Golden-section search for the minimum between the worst sample's neighbours.
            const INV_PHI: f64 = 0.618_033_988_749_894_8;
            let mut lo = worst_k.saturating_sub(1) as f64 * dt;
            let mut hi = ((worst_k + 1).min(n - 1)) as f64 * dt;
            let mut c = hi - INV_PHI * (hi - lo);
            let mut d = lo + INV_PHI * (hi - lo);
            let mut fc = self.at_time(model, data, motions, c)?.excess;
            let mut fd = self.at_time(model, data, motions, d)?.excess;
            for _ in 0..10 {
                if fc < fd {
                    (hi, d, fd) = (d, c, fc);
                    c = hi - INV_PHI * (hi - lo);
                    fc = self.at_time(model, data, motions, c)?.excess;
                } else {
                    (lo, c, fc) = (c, d, fd);
                    d = lo + INV_PHI * (hi - lo);
                    fd = self.at_time(model, data, motions, d)?.excess;
                }
            }
            worst.excess = worst.excess.min(fc).min(fd);
        }
        Ok((-worst.excess).max(0.0))
    }

    /// The worst clearance over every tick `k / rate_hz` of the throw (the trajectory the
    /// controller is sent), as a report.
    pub(crate) fn at_ticks(
        &self,
        model: &Model,
        data: &mut KeepOutData,
        motions: &[JointMotion],
        rate_hz: f64,
    ) -> Result<Clearance, PlanError> {
        let duration = duration_of(motions);
        let ticks = (duration * rate_hz * (1.0 - 1e-12)).ceil() as usize + 1;
        let mut worst = self.at_time(model, data, motions, 0.0)?;
        for k in 1..ticks {
            let w = self.at_time(model, data, motions, k as f64 / rate_hz)?;
            if w.excess < worst.excess {
                worst = w;
            }
        }
        Ok(self.report(&worst))
    }

    /// The clearance at the throw's first instant (where the arm stands before it moves).
    pub(crate) fn at_start(
        &self,
        model: &Model,
        data: &mut KeepOutData,
        motions: &[JointMotion],
    ) -> Result<Clearance, PlanError> {
        let w = self.at_time(model, data, motions, 0.0)?;
        Ok(self.report(&w))
    }

    fn report(&self, w: &Worst) -> Clearance {
        Clearance {
            distance: w.excess + self.margin,
            margin: self.margin,
            link: self.items[w.item].name.clone(),
            plane: self.planes[w.plane].name.clone(),
            time: w.time,
        }
    }
}

/// The last instant any joint moves \[s\] (0 when none does).
fn duration_of(motions: &[JointMotion]) -> f64 {
    motions
        .iter()
        .map(|m| match m {
            JointMotion::Curve(c) => c.end_time(),
            JointMotion::Constant(_) => 0.0,
        })
        .fold(0.0, f64::max)
}

/// The first moving joint that can move a link towards or away from the plane of unit `normal`:
/// the joints before it turn about axes along the normal (or slide across it), which keeps every
/// point's height above the plane, so links they carry are not checked (an arm's base and
/// shoulder sit on its table by construction).
fn first_lowering_joint(model: &Model, normal: &Vector3<f64>) -> Result<usize, PlanError> {
    // Axes in the world at the middle of the limits: the joints before the first lowering one
    // turn about the normal, which keeps the later axes' angle to it.
    let q = rest_posture(model);
    let mut data = model.make_data();
    let (_, jacobian) = forward_with_jacobian(model, &mut data, &q)?;
    for (i, joint) in model.joints().iter().enumerate() {
        let col = jacobian.column(i);
        let keeps = match joint.kind() {
            JointKind::Prismatic => {
                let v = Vector3::new(col[0], col[1], col[2]);
                v.dot(normal).abs() < 1e-9
            }
            _ => {
                let w = Vector3::new(col[3], col[4], col[5]);
                w.cross(normal).norm() < 1e-9
            }
        };
        if !keeps {
            return Ok(i);
        }
    }
    Ok(model.dof())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use ballistic_fwd::ActiveCurve;
    use kinematics::{Pose, Urdf};
    use proptest::prelude::*;

    use super::*;

    /// A pitch joint 0.3 m above its base, swinging a 0.5 m link.
    const PENDULUM: &str = r#"<robot name="p"><link name="base"/><link name="arm"/>
        <joint name="pitch" type="revolute"><parent link="base"/><child link="arm"/>
          <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
          <limit lower="-3" upper="3" velocity="8" effort="1"/></joint></robot>"#;

    /// [`PENDULUM`] on a table at z = 1, the ball at the link's end.
    fn pendulum() -> Model {
        Urdf::from_text(PENDULUM)
            .unwrap()
            .chain("base", "arm")
            .unwrap()
            .with_tool(Pose::from_xyz_rpy([0.0, 0.0, 0.5], [0.0; 3]))
            .unwrap()
            .with_base(Pose::from_xyz_rpy([0.0, 0.0, 1.0], [0.0; 3]))
            .unwrap()
    }

    fn swing(start: f64, end: f64, p2: f64, p3: f64, duration: f64) -> Vec<JointMotion> {
        let c = ActiveCurve {
            start,
            end,
            t1: 0.2,
            t2: 0.4,
            p2,
            t3: 0.6,
            p3,
            t4: 0.8,
            duration,
        };
        vec![JointMotion::Curve(c.curve().unwrap())]
    }

    /// The deepest point into the margin at 20 kHz \[m\] (0 when clear).
    fn dense_depth(k: &KeepOut, model: &Model, motions: &[JointMotion]) -> f64 {
        let mut data = k.make_data(model);
        let c = k.at_ticks(model, &mut data, motions, 20_000.0).unwrap();
        (c.margin - c.distance).max(0.0)
    }

    #[test]
    fn a_swing_through_the_table_is_measured_by_its_deepest_point() {
        let model = pendulum();
        let k = KeepOut::new(&model, &KeepOutConfig::default())
            .unwrap()
            .unwrap();
        // Through the bottom (π): the ball 0.5 m below the pivot, 0.3 m above the table: 0.2 m
        // deep, less its 5 cm sphere and the 2 cm margin — 0.27 m into the margin.
        let motions = swing(1.0, 4.0_f64.min(2.9), 2.0, 2.9, 0.8);
        let mut data = k.make_data(&model);
        let depth = k.violation(&model, &mut data, &motions).unwrap();
        let dense = dense_depth(&k, &model, &motions);
        let bottom = 0.5 * (2.9f64).cos().abs() - 0.3 + 0.05 + 0.02;
        assert!((dense - bottom).abs() < 1e-6, "{dense} vs {bottom}");
        assert!((depth - dense).abs() < 1e-4, "{depth} vs {dense}");
        // Upright the whole time: clear.
        let motions = swing(-0.5, 0.5, -0.2, 0.2, 0.6);
        assert_eq!(k.violation(&model, &mut data, &motions).unwrap(), 0.0);
        assert_eq!(dense_depth(&k, &model, &motions), 0.0);
    }

    proptest! {
        /// The search's depth is a depth the throw reaches, and within a millimetre of the
        /// deepest point at 20 kHz. The 20 kHz samples are no exact maximum either: between two
        /// ticks 50 µs apart the depth can exceed theirs by ⅛·|z̈|·(50 µs)² < 10⁻⁶ m, so the
        /// search, which evaluates times between ticks, may find up to that much more.
        #[test]
        fn the_search_finds_the_deepest_point(
            start in -2.8f64..2.8, end in -2.8f64..2.8, p2 in -2.8f64..2.8, p3 in -2.8f64..2.8,
            duration in 0.4f64..1.5,
        ) {
            let model = pendulum();
            let k = KeepOut::new(&model, &KeepOutConfig::default()).unwrap().unwrap();
            let motions = swing(start, end, p2, p3, duration);
            let mut data = k.make_data(&model);
            let depth = k.violation(&model, &mut data, &motions).unwrap();
            let dense = dense_depth(&k, &model, &motions);
            prop_assert!(depth <= dense + 1e-6, "{} > {}", depth, dense);
            prop_assert!(dense - depth < 1e-3, "{} vs {}", depth, dense);
        }
    }

    #[test]
    fn an_unmounted_arm_has_nothing_to_keep_clear_of_unless_told() {
        let model = Urdf::from_text(PENDULUM)
            .unwrap()
            .chain("base", "arm")
            .unwrap();
        assert!(
            KeepOut::new(&model, &KeepOutConfig::default())
                .unwrap()
                .is_none()
        );
        let floor = KeepOutConfig {
            table_height: Some(0.0),
            ..KeepOutConfig::default()
        };
        assert!(KeepOut::new(&model, &floor).unwrap().is_some());
    }
}
