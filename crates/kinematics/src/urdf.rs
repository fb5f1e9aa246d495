//! URDF loading and validation: the only module that sees the parser.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use nalgebra::Vector3;

use crate::error::Error;
use crate::geometry::link_capsules;
use crate::model::{ChainJoint, ChainLink, JointKind, JointLimits, Model};
use crate::pose::Pose;

/// A parsed URDF whose link/joint tree has been checked: every joint names declared links, every
/// link has at most one parent joint, and there is exactly one root. Build chains from it with
/// [`Urdf::chain`].
///
/// Everything a kinematic chain does not need is ignored: meshes and `package://` paths,
/// `<transmission>`, `<gazebo>`, materials, and links and joints off the chain. Joint-level
/// checks (type, axis, limits, mimic) apply only to joints on the chain asked for.
#[derive(Debug, Clone)]
pub struct Urdf {
    robot: urdf_rs::Robot,
    /// Link name -> index into `robot.links`.
    links: HashMap<String, usize>,
    /// Child link index -> index into `robot.joints` of its parent joint.
    parent_joint: HashMap<usize, usize>,
    /// Joint name -> index.
    joints: HashMap<String, usize>,
    root: usize,
    /// Joints with a `<limit>` element, when read from text (urdf-rs fills an absent one with
    /// zeros); `None` for a robot parsed elsewhere, where all-zero limits mean absent.
    joints_with_limit: Option<HashSet<String>>,
}

impl Urdf {
    /// Parses URDF text (a leading byte-order mark and CRLF line ends are fine).
    ///
    /// Before the parser sees it, the text is checked: at most [`crate::MAX_URDF_BYTES`] long
    /// and [`crate::MAX_URDF_DEPTH`] deep, no element in the xacro namespace and no `${...}` or
    /// `$(...)` in an attribute value (comments are not looked at), and every `xyz`, `rpy`,
    /// `size`, `scale` and `rgba` holding exactly its count of numbers.
    pub fn from_text(text: &str) -> Result<Urdf, Error> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let scan = crate::scan::scan(text)?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| Error::Parse {
            message: e.to_string(),
        })?;
        let mut urdf = Urdf::from_robot(robot)?;
        urdf.joints_with_limit = Some(scan.joints_with_limit);
        Ok(urdf)
    }

    /// Reads and parses a URDF file (never runs `xacro`: an unexpanded file is an error).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Urdf, Error> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        Urdf::from_text(&text)
    }

    /// Validates the tree of an already-parsed `urdf_rs::Robot`.
    pub fn from_robot(robot: urdf_rs::Robot) -> Result<Urdf, Error> {
        let mut links = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if links.insert(l.name.clone(), i).is_some() {
                return Err(Error::DuplicateLink {
                    link: l.name.clone(),
                });
            }
        }
        let mut joints = HashMap::new();
        let mut parent_joint: HashMap<usize, usize> = HashMap::new();
        for (ji, j) in robot.joints.iter().enumerate() {
            if joints.insert(j.name.clone(), ji).is_some() {
                return Err(Error::DuplicateJoint {
                    joint: j.name.clone(),
                });
            }
            for (role, name) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !links.contains_key(name) {
                    return Err(Error::UndeclaredLink {
                        joint: j.name.clone(),
                        role,
                        link: name.clone(),
                    });
                }
            }
            let child = links[&j.child.link];
            if let Some(&other) = parent_joint.get(&child) {
                return Err(Error::MultipleParents {
                    link: j.child.link.clone(),
                    first: robot.joints[other].name.clone(),
                    second: j.name.clone(),
                });
            }
            parent_joint.insert(child, ji);
        }
        if robot.links.is_empty() {
            return Err(Error::EmptyRobot);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|i| !parent_joint.contains_key(i))
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(Error::Cycle {
                    link: robot.links[0].name.clone(),
                });
            }
            _ => {
                return Err(Error::MultipleRoots {
                    roots: roots.iter().map(|&i| robot.links[i].name.clone()).collect(),
                });
            }
        };
        // With one parent per link and one root, a link not reachable from the root lies on a
        // cycle. One walk down from the root (linear in the links) finds them.
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        for (&child, &j) in &parent_joint {
            children[links[&robot.joints[j].parent.link]].push(child);
        }
        let mut reached = vec![false; robot.links.len()];
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            reached[l] = true;
            stack.extend(children[l].iter().copied().filter(|&c| !reached[c]));
        }
        if let Some(i) = reached.iter().position(|r| !r) {
            return Err(Error::Cycle {
                link: robot.links[i].name.clone(),
            });
        }
        let urdf = Urdf {
            robot,
            links,
            parent_joint,
            joints,
            root,
            joints_with_limit: None,
        };
        Ok(urdf)
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.robot.name
    }

    /// The root link (the one without a parent joint).
    pub fn root_link(&self) -> &str {
        &self.robot.links[self.root].name
    }

    /// Every link's name, in file order.
    pub fn link_names(&self) -> impl Iterator<Item = &str> {
        self.robot.links.iter().map(|l| l.name.as_str())
    }

    /// The parsed robot, for data this crate does not model (inertia, geometry).
    pub fn robot(&self) -> &urdf_rs::Robot {
        &self.robot
    }

    /// The index of link `name`, or [`Error::UnknownLink`] with the closest names.
    fn link_index(&self, role: &'static str, name: &str) -> Result<usize, Error> {
        if let Some(&i) = self.links.get(name) {
            return Ok(i);
        }
        Err(Error::UnknownLink {
            role,
            link: name.to_owned(),
            suggestions: closest_names(name, self.link_names()),
        })
    }

    /// The serial chain from `base` down to `tip`, as a validated [`Model`] whose poses are in the
    /// base link's frame (whether or not the base is the URDF's root).
    pub fn chain(&self, base: &str, tip: &str) -> Result<Model, Error> {
        let base_i = self.link_index("base", base)?;
        let tip_i = self.link_index("tip", tip)?;
        // Walk up from the tip to the base, collecting joints.
        let mut path = Vec::new();
        let mut cur = tip_i;
        while cur != base_i {
            let Some(&j) = self.parent_joint.get(&cur) else {
                return Err(Error::NoPath {
                    base: base.to_owned(),
                    tip: tip.to_owned(),
                });
            };
            path.push(j);
            cur = self.links[&self.robot.joints[j].parent.link];
        }
        path.reverse();

        let mut joints: Vec<ChainJoint> = Vec::new();
        let (capsules, geometry) = link_capsules(&self.robot.links[base_i])?;
        let mut links = vec![ChainLink {
            name: base.to_owned(),
            body: None,
            body_from_link: Pose::IDENTITY,
            capsules,
            geometry,
        }];
        // Fixed offset accumulated since the last moving joint's body frame (or the base).
        let mut pending = Pose::IDENTITY;
        for &ji in &path {
            let j = &self.robot.joints[ji];
            let element = format!("joint {:?}", j.name);
            let origin = origin_pose(j, &element)?;
            pending = pending.compose(&origin);
            if !pending.is_finite() {
                return Err(Error::NonFinite {
                    element,
                    field: "origin composed with the fixed joints before it",
                });
            }
            let kind = match j.joint_type {
                urdf_rs::JointType::Fixed => None,
                urdf_rs::JointType::Revolute => Some(JointKind::Revolute),
                urdf_rs::JointType::Continuous => Some(JointKind::Continuous),
                urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
                urdf_rs::JointType::Floating => return Err(unsupported(j, "floating")),
                urdf_rs::JointType::Planar => return Err(unsupported(j, "planar")),
                urdf_rs::JointType::Spherical => return Err(unsupported(j, "spherical")),
            };
            if let Some(kind) = kind {
                if let Some(m) = &j.mimic {
                    return Err(Error::MimicInChain {
                        joint: j.name.clone(),
                        mimicked: m.joint.clone(),
                        mimicked_exists: self.joints.contains_key(&m.joint),
                    });
                }
                let axis = Vector3::from(*j.axis.xyz);
                if !axis.iter().all(|v| v.is_finite()) {
                    return Err(Error::NonFinite {
                        element,
                        field: "axis",
                    });
                }
                // Scaled first, so that an axis of huge numbers does not overflow its norm.
                let scale = axis.amax();
                if scale == 0.0 || scale * (axis / scale).norm() < 1e-12 {
                    return Err(Error::ZeroAxis {
                        joint: j.name.clone(),
                    });
                }
                let axis = (axis / scale).normalize();
                let has_limit = match &self.joints_with_limit {
                    Some(set) => set.contains(&j.name),
                    None => !limits_all_zero(&j.limit),
                };
                let limits = limits(j, kind, has_limit)?;
                joints.push(ChainJoint {
                    name: j.name.clone(),
                    kind,
                    parent_from_joint: pending,
                    axis,
                    limits,
                });
                pending = Pose::IDENTITY;
            }
            let (capsules, geometry) = link_capsules(&self.robot.links[self.links[&j.child.link]])?;
            links.push(ChainLink {
                name: j.child.link.clone(),
                body: joints.len().checked_sub(1),
                body_from_link: pending,
                capsules,
                geometry,
            });
        }
        Model::new(
            self.robot.name.clone(),
            base.to_owned(),
            tip.to_owned(),
            joints,
            links,
            pending,
        )
    }
}

/// Up to five of `names` closest to `wanted` by edit distance (case-insensitive), keeping
/// plausible ones: within half the longer name's length, or containing it or contained in it.
fn closest_names<'a>(wanted: &str, names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let w = wanted.to_lowercase();
    let mut scored: Vec<(usize, &str)> = names
        .filter_map(|n| {
            let l = n.to_lowercase();
            let d = edit_distance(&w, &l);
            let plausible = l.contains(&w)
                || w.contains(&l)
                || d <= w.chars().count().max(l.chars().count()) / 2;
            plausible.then_some((d, n))
        })
        .collect();
    scored.sort();
    scored
        .into_iter()
        .take(5)
        .map(|(_, n)| n.to_owned())
        .collect()
}

/// Levenshtein distance between two strings, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

fn unsupported(j: &urdf_rs::Joint, kind: &'static str) -> Error {
    Error::UnsupportedJoint {
        joint: j.name.clone(),
        kind,
    }
}

fn origin_pose(j: &urdf_rs::Joint, element: &str) -> Result<Pose, Error> {
    let xyz = *j.origin.xyz;
    let rpy = *j.origin.rpy;
    if !xyz.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite {
            element: element.to_owned(),
            field: "origin xyz",
        });
    }
    if !rpy.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite {
            element: element.to_owned(),
            field: "origin rpy",
        });
    }
    Ok(Pose::from_xyz_rpy(xyz, rpy))
}

/// Whether urdf-rs's limits are its fill for an absent `<limit>` (URDF < 1.2).
fn limits_all_zero(l: &urdf_rs::JointLimit) -> bool {
    l.lower == 0.0 && l.upper == 0.0 && l.velocity == 0.0 && l.effort == 0.0
}

fn limits(j: &urdf_rs::Joint, kind: JointKind, has_limit: bool) -> Result<JointLimits, Error> {
    let l = &j.limit;
    let element = format!("joint {:?}", j.name);
    for (field, v) in [
        ("limit lower", l.lower),
        ("limit upper", l.upper),
        ("limit velocity", l.velocity),
        ("limit effort", l.effort),
    ] {
        if v.is_nan() {
            return Err(Error::NonFinite {
                element: element.clone(),
                field,
            });
        }
    }
    let absent = !has_limit;
    let kind_name = match kind {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
        JointKind::Continuous => "continuous",
    };
    let (lower, upper) = match kind {
        JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        _ => {
            if absent || !l.lower.is_finite() || !l.upper.is_finite() {
                return Err(Error::MissingLimits {
                    joint: j.name.clone(),
                    kind: kind_name,
                });
            }
            if l.lower > l.upper {
                return Err(Error::InvalidPositionLimits {
                    joint: j.name.clone(),
                    lower: l.lower,
                    upper: l.upper,
                });
            }
            (l.lower, l.upper)
        }
    };
    // A continuous joint may omit <limit>: then it has no velocity or effort limit either.
    let (velocity, effort) = if absent {
        (f64::INFINITY, f64::INFINITY)
    } else {
        (l.velocity, l.effort)
    };
    if velocity <= 0.0 {
        return Err(Error::InvalidRateLimit {
            joint: j.name.clone(),
            which: "velocity",
            value: velocity,
        });
    }
    if effort < 0.0 {
        return Err(Error::InvalidRateLimit {
            joint: j.name.clone(),
            which: "effort",
            value: effort,
        });
    }
    Ok(JointLimits {
        lower,
        upper,
        velocity,
        effort,
    })
}
