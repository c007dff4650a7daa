//! Planar frames: the vision model's frame, the robot's global frame (REP 103),
//! and the thesis's configuration algebra (compose, inverse). Every pose type
//! of the crate lives here.
//!
//! A *configuration* (the thesis's and MML's word) is a planar pose
//! `(x, y, theta)`. The world file declares how its vision frame sits in the
//! robot's global frame ([`FrameTransform`]); [`VisionFrame`] combines that with
//! the world's units and converts poses both ways. Robot-frame values are metres
//! and radians, heading counter-clockwise from +x.
//!
//! The pose types:
//!
//! | type | frame and units | where |
//! |---|---|---|
//! | [`Pose2`] | any frame (the context says), radians | all computation; in files through `deg` (`x`, `y`, `theta_deg`) |
//! | [`StampedPose`] | a [`Pose2`] with its message's stamp | poses read from a log |
//! | [`FramedPose`] | vision (world units) or robot (metres), as [`PoseFrame`] says; degrees | a pose as a person gives or reads it: the CLI, image lists, reports |
//!
//! Degrees appear only at those edges; `FramedPose::body_in` turns a given
//! pose into the [`Pose2`] the model is built in (the vision frame's own
//! axes, metres and radians), and `FramedPose::from_body` goes back.

pub mod csv;

use serde::{Deserialize, Serialize};

use crate::units::Units;

/// A planar configuration `(x, y, theta)`, theta in radians counter-clockwise.
/// The length unit is whatever the context says (metres in the robot frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// Position along the frame's x axis (forward in the robot frame), in
    /// the context's length unit (metres in the robot frame).
    pub x: f64,
    /// Position along the frame's y axis (left in the robot frame), same unit.
    pub y: f64,
    /// Heading, radians counter-clockwise from the frame's +x axis.
    pub theta: f64,
}

/// A [`Pose2`] with the time its message gives (the header stamp of a ROS 2
/// message, the `timestamp` of a Foxglove one), which need not be the log time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StampedPose {
    /// The message's stamp, nanoseconds.
    pub stamp_ns: i64,
    /// The pose (in the robot's global frame where a log gives it: metres, radians).
    pub pose: Pose2,
}

/// A [`Pose2`] in files as a person reads it: `x`, `y` and `theta_deg`, the
/// heading in degrees (`#[serde(with = "crate::frames::deg")]`; [`deg::option`]
/// for an `Option<Pose2>`). Radians stay inside: a pose is converted here,
/// once on the way out and once on the way in.
pub(crate) mod deg {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::Pose2;

    /// The written form.
    #[derive(Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Degrees {
        x: f64,
        y: f64,
        theta_deg: f64,
    }

    impl From<&Pose2> for Degrees {
        fn from(p: &Pose2) -> Degrees {
            Degrees {
                x: p.x,
                y: p.y,
                theta_deg: p.theta_deg(),
            }
        }
    }

    impl From<Degrees> for Pose2 {
        fn from(p: Degrees) -> Pose2 {
            Pose2::new(p.x, p.y, radians_of_degrees(p.theta_deg))
        }
    }

    /// Write `p` as `x`, `y`, `theta_deg`.
    pub(crate) fn serialize<S: Serializer>(p: &Pose2, s: S) -> Result<S::Ok, S::Error> {
        Degrees::from(p).serialize(s)
    }

    /// Read what [`serialize`] wrote: the heading in radians that gives the
    /// degrees read (so a record read back writes the same bytes).
    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Pose2, D::Error> {
        Degrees::deserialize(d).map(Pose2::from)
    }

    /// The same for an `Option<Pose2>` (`None` as the format's none).
    pub(crate) mod option {
        use serde::{Deserialize, Deserializer, Serialize, Serializer};

        use super::{Degrees, Pose2};

        /// Write `p` as `x`, `y`, `theta_deg`, or none.
        pub(crate) fn serialize<S: Serializer>(p: &Option<Pose2>, s: S) -> Result<S::Ok, S::Error> {
            p.as_ref().map(Degrees::from).serialize(s)
        }

        /// Read what [`serialize`] wrote.
        pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
            d: D,
        ) -> Result<Option<Pose2>, D::Error> {
            Ok(Option::<Degrees>::deserialize(d)?.map(Pose2::from))
        }
    }

    /// The radians whose `to_degrees` is `deg`, where one of the nearest few
    /// does (`to_radians` alone can be one unit in the last place off).
    pub(crate) fn radians_of_degrees(deg: f64) -> f64 {
        let r = deg.to_radians();
        [r, r.next_up(), r.next_down()]
            .into_iter()
            .find(|c| c.to_degrees() == deg)
            .unwrap_or(r)
    }
}

impl Pose2 {
    /// The origin, heading 0: the neutral element of [`Pose2::compose`].
    pub const IDENTITY: Pose2 = Pose2 {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };

    /// A pose from its parts, `theta` in radians.
    pub fn new(x: f64, y: f64, theta: f64) -> Pose2 {
        Pose2 { x, y, theta }
    }

    /// Build from a heading in degrees.
    pub fn from_deg(x: f64, y: f64, theta_deg: f64) -> Pose2 {
        Pose2 {
            x,
            y,
            theta: theta_deg.to_radians(),
        }
    }

    /// The heading in degrees, as files and people give it.
    pub fn theta_deg(&self) -> f64 {
        self.theta.to_degrees()
    }

    /// The thesis's compose, `q = q0 o q1` (chapter IV.A.3): `q1` is given in the
    /// local frame of `q0`; the result is `q1` in `q0`'s parent frame.
    pub fn compose(&self, q1: &Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2 {
            x: self.x + q1.x * c - q1.y * s,
            y: self.y + q1.x * s + q1.y * c,
            theta: normalize_angle(self.theta + q1.theta),
        }
    }

    /// The inverse configuration: `q.compose(&q.inverse())` is the identity.
    pub fn inverse(&self) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2 {
            x: -self.x * c - self.y * s,
            y: self.x * s - self.y * c,
            theta: normalize_angle(-self.theta),
        }
    }

    /// Every component finite?
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }
}

/// Largest coordinate a pose may have, metres: ten thousand kilometres
/// (UTM northings fit; 1e308 is a typo or a unit mistake, and no digits
/// would be left for where in a building the robot is).
pub(crate) const MAX_COORDINATE_M: f64 = 1e7;

/// Largest heading accepted, degrees (a thousand turns and more:
/// accumulated odometry headings fit; absurd values do not).
pub(crate) const MAX_HEADING_DEG: f64 = 1e6;

/// Whether a pose's numbers are plausible: coordinates within
/// `MAX_COORDINATE_M` once in metres (`metres` per unit of `x` and `y`,
/// named `unit`), the heading within `MAX_HEADING_DEG`. `Err` says which
/// is not, in words.
pub fn check_pose_numbers(
    x: f64,
    y: f64,
    theta_deg: f64,
    metres: f64,
    unit: &str,
) -> Result<(), String> {
    // Huge numbers in exponent form, not 300 digits.
    let shown = |v: f64| {
        if v.abs() >= 1e9 {
            format!("{v:e}")
        } else {
            format!("{v}")
        }
    };
    let with_unit = |v: f64| {
        if unit.is_empty() {
            shown(v)
        } else {
            format!("{} {unit}", shown(v))
        }
    };
    let limit = |v: f64| {
        let n = if v.fract() == 0.0 {
            format!("{v}")
        } else {
            format!("{v:.4e}")
        };
        if unit.is_empty() {
            n
        } else {
            format!("{n} {unit}")
        }
    };
    for (name, v) in [("x", x), ("y", y)] {
        let m = v * metres;
        if !m.is_finite() || m.abs() > MAX_COORDINATE_M {
            return Err(format!(
                "{name} = {} is beyond +-{}: a typo or a unit mistake",
                with_unit(v),
                limit(MAX_COORDINATE_M / metres)
            ));
        }
    }
    if !theta_deg.is_finite() || theta_deg.abs() > MAX_HEADING_DEG {
        return Err(format!(
            "heading {} deg is outside +-{MAX_HEADING_DEG} deg",
            shown(theta_deg)
        ));
    }
    Ok(())
}

/// Wrap an angle to (-pi, pi].
pub(crate) fn normalize_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// The axis of the vision frame from which its headings are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeadingZero {
    /// Heading 0 points along +x (the REP 103 convention).
    PlusX,
    /// Heading 0 points along +y (the Spanagel vision model: 0 looks down the hall).
    PlusY,
}

impl HeadingZero {
    fn offset(self) -> f64 {
        match self {
            HeadingZero::PlusX => 0.0,
            HeadingZero::PlusY => std::f64::consts::FRAC_PI_2,
        }
    }
}

/// How a world's vision frame maps into the robot's global frame, as declared
/// in the world file:
/// `robot_xy = rotate(vision_xy, rotation_deg) + translation` (in the world's
/// units, then scaled to metres), and robot heading = vision heading measured
/// from `heading_zero`, plus `rotation_deg`. All angles counter-clockwise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameTransform {
    /// Rotation of the vision axes into the robot axes, degrees, counter-clockwise.
    pub rotation_deg: f64,
    /// Where the vision origin lies in the robot frame, in the world's units.
    pub translation: (f64, f64),
    /// The vision-frame axis from which vision headings are measured.
    pub heading_zero: HeadingZero,
}

impl FrameTransform {
    /// The vision frame is the robot frame: no rotation, no translation, headings from +x.
    pub const IDENTITY: FrameTransform = FrameTransform {
        rotation_deg: 0.0,
        translation: (0.0, 0.0),
        heading_zero: HeadingZero::PlusX,
    };
}

/// A world's vision frame: its declared transform and its units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisionFrame {
    /// How the vision frame sits in the robot's global frame (the world file's `vision_to_robot`).
    pub transform: FrameTransform,
    /// The world's length unit, which vision-frame coordinates are in.
    pub units: Units,
}

impl VisionFrame {
    /// The vision frame's origin and axes as a configuration in the robot frame (metres).
    fn origin_in_robot(&self) -> Pose2 {
        let m = self.units.metres();
        Pose2 {
            x: self.transform.translation.0 * m,
            y: self.transform.translation.1 * m,
            theta: self.transform.rotation_deg.to_radians(),
        }
    }

    /// A pose given in this world's frames (a vision pose: world units,
    /// degrees from `heading_zero`; a robot pose: metres, degrees) -> robot
    /// global pose (metres, radians).
    pub fn vision_to_robot(&self, v: FramedPose) -> Pose2 {
        match v.frame {
            PoseFrame::Vision => {
                self.origin_in_robot()
                    .compose(&self.vision_local(v.x, v.y, v.theta_deg))
            }
            PoseFrame::Robot => Pose2::from_deg(v.x, v.y, v.theta_deg),
        }
    }

    /// A vision pose (world units, degrees from `heading_zero`) as a
    /// configuration of the vision frame's own axes, in metres and radians
    /// counter-clockwise from the vision frame's +x axis: the coordinates the
    /// world geometry ([`crate::world::World`]) is built in.
    fn vision_local(&self, x: f64, y: f64, theta_deg: f64) -> Pose2 {
        let m = self.units.metres();
        Pose2 {
            x: x * m,
            y: y * m,
            theta: theta_deg.to_radians() + self.transform.heading_zero.offset(),
        }
    }

    /// A robot global pose (metres, radians) in the vision frame's own axes
    /// (metres, radians from the vision +x axis), the coordinates the world
    /// geometry is built in.
    pub(crate) fn robot_to_vision_local(&self, r: Pose2) -> Pose2 {
        self.origin_in_robot().inverse().compose(&r)
    }

    /// The inverse of `VisionFrame::robot_to_vision_local`: a pose in the
    /// vision frame's own axes (metres, radians from vision +x) in the robot's
    /// global frame.
    pub fn vision_local_to_robot(&self, local: Pose2) -> Pose2 {
        self.origin_in_robot().compose(&local)
    }

    /// A point of the world geometry (the vision frame's own axes, metres;
    /// z up from the floor) in the robot's global frame (REP 103: x forward,
    /// y left, z up; metres): the planar transform applied to `(x, y)`, `z`
    /// unchanged. Rotations by a whole multiple of 90 degrees are exact (no
    /// `6e-17` where a sine should be zero), so exported coordinates of axis-aligned
    /// worlds stay round.
    pub fn vision_local_point_to_robot(&self, p: [f64; 3]) -> [f64; 3] {
        let m = self.units.metres();
        let (s, c) = sin_cos_deg(self.transform.rotation_deg);
        [
            c * p[0] - s * p[1] + self.transform.translation.0 * m,
            s * p[0] + c * p[1] + self.transform.translation.1 * m,
            p[2],
        ]
    }

    /// A direction (a normal, an axis) of the vision frame's own axes in the
    /// robot's global frame: [`VisionFrame::vision_local_point_to_robot`] without the
    /// translation. (Only the export's normals need it.)
    #[cfg(any(feature = "export", test))]
    pub(crate) fn vision_local_vector_to_robot(&self, v: [f64; 3]) -> [f64; 3] {
        let (s, c) = sin_cos_deg(self.transform.rotation_deg);
        [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]
    }

    /// Robot global pose (metres, radians) -> vision pose (world units,
    /// degrees from `heading_zero`).
    pub fn robot_to_vision(&self, r: Pose2) -> FramedPose {
        let m = self.units.metres();
        let local = self.origin_in_robot().inverse().compose(&r);
        FramedPose::vision(
            local.x / m,
            local.y / m,
            normalize_angle(local.theta - self.transform.heading_zero.offset()).to_degrees(),
        )
    }
}

/// `(sin, cos)` of an angle in degrees, exact at whole multiples of 90.
fn sin_cos_deg(deg: f64) -> (f64, f64) {
    let quarter = deg / 90.0;
    if quarter == quarter.round() && quarter.abs() < 1e15 {
        match (quarter as i64).rem_euclid(4) {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        deg.to_radians().sin_cos()
    }
}

/// The frame a pose is given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum PoseFrame {
    /// The world's vision frame: x, y in the world's units, heading in degrees
    /// from the world's `heading_zero` axis.
    #[default]
    Vision,
    /// The robot's global frame: metres, heading degrees counter-clockwise from +x.
    Robot,
}

/// A robot pose as a person gives it: in either frame, heading in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FramedPose {
    /// The frame `x`, `y` and `theta_deg` are in.
    pub frame: PoseFrame,
    /// Vision frame: world units; robot frame: metres.
    pub x: f64,
    /// Vision frame: world units; robot frame: metres.
    pub y: f64,
    /// Heading, degrees counter-clockwise: from the world's `heading_zero` axis in the vision
    /// frame, from +x in the robot frame.
    pub theta_deg: f64,
}

/// Why a pose cannot be used.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum PoseError {
    /// A number of the pose is NaN or infinite.
    #[error("pose ({x}, {y}, {theta_deg} deg) is not finite")]
    #[diagnostic(
        code(view::pose),
        help("give the pose as three finite numbers X,Y,THETA_DEG")
    )]
    NonFinite {
        /// The x given.
        x: f64,
        /// The y given.
        y: f64,
        /// The heading given, degrees.
        theta_deg: f64,
    },
}

impl FramedPose {
    /// A pose in the world's vision frame: world units, heading degrees from `heading_zero`.
    pub fn vision(x: f64, y: f64, theta_deg: f64) -> FramedPose {
        FramedPose {
            frame: PoseFrame::Vision,
            x,
            y,
            theta_deg,
        }
    }

    /// A pose in the robot's global frame: metres, heading degrees counter-clockwise from +x.
    pub fn robot(x: f64, y: f64, theta_deg: f64) -> FramedPose {
        FramedPose {
            frame: PoseFrame::Robot,
            x,
            y,
            theta_deg,
        }
    }

    /// The robot's pose in the vision frame's own axes (metres, radians from
    /// vision +x), the frame the world geometry is built in.
    pub(crate) fn body_in(&self, vision: &VisionFrame) -> Result<Pose2, PoseError> {
        if !(self.x.is_finite() && self.y.is_finite() && self.theta_deg.is_finite()) {
            return Err(PoseError::NonFinite {
                x: self.x,
                y: self.y,
                theta_deg: self.theta_deg,
            });
        }
        Ok(match self.frame {
            PoseFrame::Vision => vision.vision_local(self.x, self.y, self.theta_deg),
            PoseFrame::Robot => {
                vision.robot_to_vision_local(Pose2::from_deg(self.x, self.y, self.theta_deg))
            }
        })
    }

    /// `FramedPose::body_in` of a world (anything that has a vision frame).
    pub fn body_in_world(&self, world: &impl AsRef<VisionFrame>) -> Result<Pose2, PoseError> {
        self.body_in(world.as_ref())
    }

    /// A body pose (the vision frame's own axes, metres, radians) as a pose
    /// in `frame`: the inverse of [`FramedPose::body_in`].
    pub(crate) fn from_body(vision: &VisionFrame, body: Pose2, frame: PoseFrame) -> FramedPose {
        let robot = vision.vision_local_to_robot(body);
        match frame {
            PoseFrame::Robot => FramedPose::robot(robot.x, robot.y, robot.theta_deg()),
            PoseFrame::Vision => vision.robot_to_vision(robot),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spanagel() -> VisionFrame {
        VisionFrame {
            transform: FrameTransform {
                rotation_deg: -90.0,
                translation: (0.0, 98.0),
                heading_zero: HeadingZero::PlusY,
            },
            units: Units::Inch,
        }
    }

    #[test]
    fn spanagel_matches_thesis_formula() {
        // Thesis IV.A.3: (x1, y1, theta1) -> (y1, w - x1, theta1), w = 98.0 in.
        let f = spanagel();
        let r = f.vision_to_robot(FramedPose::vision(49.0, 1000.0, 10.0));
        assert!((r.x - 1000.0 * 0.0254).abs() < 1e-12);
        assert!((r.y - (98.0 - 49.0) * 0.0254).abs() < 1e-12);
        assert!((r.theta_deg() - 10.0).abs() < 1e-9);
    }

    #[test]
    fn spanagel_points_go_to_the_robot_frame() {
        // Robot (X, Y, Z) = (y1, 98 in - x1, z1), all in metres.
        let f = spanagel();
        let m = 0.0254;
        let r = f.vision_local_point_to_robot([0.0, 0.0, 0.0]);
        assert_eq!(r, [0.0, 98.0 * m, 0.0]);
        let r = f.vision_local_point_to_robot([98.0 * m, 2351.2 * m, 102.0 * m]);
        assert!((r[0] - 59.72048).abs() < 1e-12, "{r:?}");
        assert!(r[1].abs() < 1e-12, "{r:?}");
        assert!((r[2] - 2.5908).abs() < 1e-12, "{r:?}");
        // The point transform agrees with the pose transform.
        let p = f.vision_to_robot(FramedPose::vision(30.0, 700.0, 0.0));
        let q = f.vision_local_point_to_robot([30.0 * m, 700.0 * m, 1.0]);
        assert!((p.x - q[0]).abs() < 1e-12 && (p.y - q[1]).abs() < 1e-12);
        assert_eq!(q[2], 1.0);
        // Vision +x (across the hall) is robot -y; vision +y (down the hall) robot +x.
        assert_eq!(
            f.vision_local_vector_to_robot([1.0, 0.0, 0.0]),
            [0.0, -1.0, 0.0]
        );
        assert_eq!(
            f.vision_local_vector_to_robot([0.0, 1.0, 0.0]),
            [1.0, 0.0, 0.0]
        );
    }

    #[test]
    fn point_transform_at_any_angle_matches_the_pose_transform() {
        let f = VisionFrame {
            transform: FrameTransform {
                rotation_deg: 33.0,
                translation: (2.0, -1.0),
                heading_zero: HeadingZero::PlusX,
            },
            units: Units::M,
        };
        let p = f.vision_local_to_robot(Pose2::new(1.5, -0.25, 0.0));
        let q = f.vision_local_point_to_robot([1.5, -0.25, 0.7]);
        assert!((p.x - q[0]).abs() < 1e-12 && (p.y - q[1]).abs() < 1e-12);
        assert_eq!(sin_cos_deg(-90.0), (-1.0, 0.0));
        assert_eq!(sin_cos_deg(180.0), (0.0, -1.0));
        assert_eq!(sin_cos_deg(450.0), (1.0, 0.0));
    }

    #[test]
    fn the_degree_form_writes_what_it_reads_and_refuses_strange_fields() {
        #[derive(Debug, PartialEq, Serialize, Deserialize)]
        struct Record {
            #[serde(with = "deg")]
            pose: Pose2,
            #[serde(with = "deg::option")]
            more: Option<Pose2>,
        }
        let r = Record {
            pose: Pose2::from_deg(1.5, -2.0, 90.0),
            more: None,
        };
        let json = serde_json::to_string(&r).unwrap();
        assert_eq!(
            json,
            r#"{"pose":{"x":1.5,"y":-2.0,"theta_deg":90.0},"more":null}"#
        );
        assert_eq!(serde_json::from_str::<Record>(&json).unwrap(), r);
        // Headings computed in radians, as reports hold them: read back,
        // each writes the same bytes again.
        let mut t = 0.123_f64;
        for _ in 0..10_000 {
            t = (t * 7.77 + 0.31).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            let r = Record {
                pose: Pose2::new(t, -t, t),
                more: Some(Pose2::new(0.0, 0.0, t / 3.0)),
            };
            let json = serde_json::to_string(&r).unwrap();
            let back: Record = serde_json::from_str(&json).unwrap();
            assert_eq!(serde_json::to_string(&back).unwrap(), json);
        }
        let e = serde_json::from_str::<Record>(
            r#"{"pose":{"x":1,"y":2,"theta":0.5,"theta_deg":3},"more":null}"#,
        )
        .unwrap_err();
        assert!(e.to_string().contains("unknown field `theta`"), "{e}");
    }

    #[test]
    fn compose_example() {
        let q0 = Pose2::from_deg(1.0, 2.0, 90.0);
        let q1 = Pose2::from_deg(1.0, 0.0, 0.0);
        let q = q0.compose(&q1);
        assert!((q.x - 1.0).abs() < 1e-12 && (q.y - 3.0).abs() < 1e-12);
        assert!((q.theta_deg() - 90.0).abs() < 1e-12);
    }
}
