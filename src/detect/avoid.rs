//! Obstacle avoidance (thesis VI, `avoid_object` L5861-5908): the lateral
//! shift of the robot's straight path that keeps every obstacle at least the
//! clearance L away, as MML commands and as the new path's configuration.
//!
//! Sign: a shift to the right is positive (thesis VI.A). Lateral positions are
//! robot-frame y (left positive), so a shift `s` moves the path to `y = -s`.
//!
//! The five cases of chapter VI, per obstacle with edges `y_r < y_l`:
//! 1. [`AvoidanceCase::ClearLeft`]: wholly left by more than L (`y_r >= L`): no change.
//! 2. [`AvoidanceCase::ClearRight`]: wholly right by more than L (`y_l <= -L`): no change.
//! 3. [`AvoidanceCase::Bisects`]: the path runs through its middle
//!    (`|centre| <= bisect_share * width`; the thesis gives no number, ours
//!    is a quarter: its middle half).
//!    The smaller shift wins unless walls or other obstacles leave less than
//!    L on that side; then the other side.
//! 4. [`AvoidanceCase::ExtendsLeft`]: it blocks the path but lies more to the
//!    left: shift right by `L - y_r`, the smaller move (the prose's `L +- D`).
//! 5. [`AvoidanceCase::ExtendsRight`]: likewise, shift left by `y_l + L`.
//!
//! With several obstacles (and walls), the path must avoid every open interval
//! `(y_r - L, y_l + L)` and stay within `[wall_right + L, wall_left - L]`; the
//! allowed position nearest the current path is chosen (ties: to the right,
//! as the code's case 3), or [`Decision::NoShiftExists`]. Unlike the code,
//! which compared pixels with L = 100 "cm", everything is in metres.

use serde::{Deserialize, Serialize};

use super::measure::Obstacle;
use crate::frames::Pose2;
use crate::thresholds::AvoidanceThresholds;

/// Walls (or other hard limits) beside the path, robot-frame lateral positions, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LateralLimits {
    /// The wall on the left (positive y).
    pub left_m: f64,
    /// The wall on the right (negative y).
    pub right_m: f64,
}

/// An obstacle's case among the thesis's five (chapter VI), by its edges `y_r < y_l` and the
/// clearance L.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AvoidanceCase {
    /// Wholly left of the path by more than L (`y_r >= L`): no change.
    ClearLeft,
    /// Wholly right of the path by more than L (`y_l <= -L`): no change.
    ClearRight,
    /// The path runs through its middle (`|centre| <= bisect_share * width`).
    Bisects,
    /// It blocks the path but lies more to the left: passed on its right.
    ExtendsLeft,
    /// It blocks the path but lies more to the right: passed on its left.
    ExtendsRight,
}

/// One obstacle's case and the shifts that would clear it alone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObstacleCase {
    /// Which of the five cases.
    pub case: AvoidanceCase,
    /// Shift right that passes it on its right, metres (>= 0).
    pub(crate) shift_right_m: f64,
    /// Shift left that passes it on its left, metres (<= 0).
    pub(crate) shift_left_m: f64,
}

/// What the frame's obstacles call for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Decision {
    /// The current path already clears everything.
    NoChange,
    /// Shift by `shift_m`.
    Shift,
    /// No lateral shift clears every obstacle (and the walls).
    NoShiftExists,
    /// The frame cannot be trusted (see [`crate::pipeline::FrameTrust`]):
    /// nothing is decided, not even "clear".
    Unknown,
}

impl Avoidance {
    /// No decision: the frame cannot be trusted, for `why`.
    pub(crate) fn unknown(clearance_m: f64, why: &str) -> Avoidance {
        Avoidance {
            clearance_m,
            cases: Vec::new(),
            decision: Decision::Unknown,
            shift_m: None,
            message: format!("Unknown: {why}; do not act on this frame"),
            mml: Vec::new(),
            new_path: None,
        }
    }
}

/// The avoidance outcome for one frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Avoidance {
    pub(crate) clearance_m: f64,
    /// Each avoided obstacle's case, in the order of `obstacles`.
    pub cases: Vec<ObstacleCase>,
    /// What to do: no change, shift, no shift exists, or unknown.
    pub decision: Decision,
    /// The lateral shift of the path, metres, **left positive** (REP 103's
    /// y, like `lateral_*_m`): a controller adds it to its lateral offset
    /// as it is. `Some(0.0)` for no change, `None` when no shift exists.
    /// (The thesis printed right-positive shifts, "shift 70.1 cm to right";
    /// only `message` speaks that way, in words. Before issue 12 this field
    /// was right positive.)
    pub shift_m: Option<f64>,
    /// What the thesis's code printed, in words.
    pub message: String,
    /// The MML commands (lengths in cm, MML's unit); empty unless shifting.
    pub mml: Vec<String>,
    /// The new path's configuration in the robot's global frame, when the
    /// robot's pose was given and a shift is made. Metres and radians here;
    /// in JSON `x`, `y` (metres) and `theta_deg`, like `robot_pose`.
    #[serde(with = "crate::frames::deg::option")]
    pub new_path: Option<Pose2>,
}

/// Classify one obstacle (lateral edges, left positive) against clearance
/// `l`; `bisect_share` is [`AvoidanceThresholds::bisect_share`].
pub(crate) fn case_of(
    lateral_left_m: f64,
    lateral_right_m: f64,
    l: f64,
    bisect_share: f64,
) -> ObstacleCase {
    let (yl, yr) = (
        lateral_left_m.max(lateral_right_m),
        lateral_left_m.min(lateral_right_m),
    );
    let shift_right_m = (l - yr).max(0.0);
    let shift_left_m = -(yl + l).max(0.0);
    let centre = 0.5 * (yl + yr);
    let case = if yr >= l {
        AvoidanceCase::ClearLeft
    } else if yl <= -l {
        AvoidanceCase::ClearRight
    } else if yr < 0.0 && yl > 0.0 && centre.abs() <= bisect_share * (yl - yr) {
        AvoidanceCase::Bisects
    } else if centre > 0.0 {
        AvoidanceCase::ExtendsLeft
    } else {
        AvoidanceCase::ExtendsRight
    };
    ObstacleCase {
        case,
        shift_right_m,
        shift_left_m,
    }
}

/// One shift that clears every obstacle by `t.clearance_m`, within the walls.
pub fn avoid(
    obstacles: &[Obstacle],
    t: &AvoidanceThresholds,
    walls: Option<LateralLimits>,
    robot_pose: Option<Pose2>,
) -> Avoidance {
    let l = t.clearance_m;
    let cases: Vec<ObstacleCase> = obstacles
        .iter()
        .map(|o| case_of(o.lateral_left_m, o.lateral_right_m, l, t.bisect_share))
        .collect();
    let forbidden: Vec<(f64, f64)> = obstacles
        .iter()
        .map(|o| {
            (
                o.lateral_left_m.min(o.lateral_right_m) - l,
                o.lateral_left_m.max(o.lateral_right_m) + l,
            )
        })
        .collect();
    let (lo, hi) = walls.map_or((f64::NEG_INFINITY, f64::INFINITY), |w| {
        (w.right_m + l, w.left_m - l)
    });
    let allowed = |y: f64| y >= lo && y <= hi && forbidden.iter().all(|&(a, b)| !(y > a && y < b));
    // The best position is the current path or the edge of some forbidden
    // interval or wall limit; take the nearest allowed one, preferring the
    // right (negative y) on a tie.
    let mut candidates = vec![0.0];
    for &(a, b) in &forbidden {
        candidates.push(a);
        candidates.push(b);
    }
    candidates.extend([lo, hi].into_iter().filter(|v| v.is_finite()));
    let best = candidates
        .into_iter()
        .filter(|&y| y.is_finite() && allowed(y))
        .min_by(|&a, &b| a.abs().total_cmp(&b.abs()).then(a.total_cmp(&b)));
    let (decision, shift_m) = match best {
        // "If no object is detected, continue on the current path" (VI.B),
        // even where the path runs closer than L to a wall.
        _ if obstacles.is_empty() => (Decision::NoChange, Some(0.0)),
        None => (Decision::NoShiftExists, None),
        Some(y) => {
            if y == 0.0 {
                (Decision::NoChange, Some(0.0))
            } else {
                (Decision::Shift, Some(y))
            }
        }
    };
    let message = match (decision, shift_m) {
        (Decision::NoChange, _) => "No path alteration necessary".to_string(),
        // 100: centimetres, as the thesis printed.
        (Decision::Shift, Some(s)) if s < 0.0 => format!("shift {:.1} cm to right", -s * 100.0),
        (Decision::Shift, Some(s)) => format!("shift {:.1} cm to left", s * 100.0),
        _ => "No lateral shift clears every obstacle; stop or replan".to_string(),
    };
    let (mml, new_path) = match (decision, shift_m) {
        (Decision::Shift, Some(s)) => (mml_commands(s), robot_pose.map(|p| new_path(p, s))),
        _ => (Vec::new(), None),
    };
    Avoidance {
        clearance_m: l,
        cases,
        decision,
        shift_m,
        message,
        mml,
        new_path,
    }
}

/// The thesis's three MML calls for a shift of `shift_m` metres (left
/// positive) (VI.B): the local configuration is `(0, shift)`, in cm as MML
/// takes it (MML's y is left positive too: the thesis's shift of 70.1 cm to
/// the right is `def_configuration(0, -70.1, 0, 0, &local)`).
pub(crate) fn mml_commands(shift_m: f64) -> Vec<String> {
    let y_cm = shift_m * 100.0;
    // Avoid printing "-0.0".
    let y_cm = if y_cm == 0.0 { 0.0 } else { y_cm };
    vec![
        format!("def_configuration(0, {y_cm:.1}, 0, 0, &local)"),
        "get_rob0(&config)".to_string(),
        "line(compose(&config, &local, &config))".to_string(),
    ]
}

/// The new path's configuration: `config o local` with `local = (0,
/// shift, 0)` (left positive).
pub(crate) fn new_path(robot: Pose2, shift_m: f64) -> Pose2 {
    robot.compose(&Pose2::new(0.0, shift_m, 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An obstacle at 5 m with the given lateral edges.
    fn ob(left: f64, right: f64) -> Obstacle {
        Obstacle {
            range_m: 5.0,
            width_m: left - right,
            height_m: 0.4,
            lateral_left_m: left,
            lateral_right_m: right,
            left: 0.0,
            right: 0.0,
            top: 0.0,
            bottom: 0.0,
            beyond_trusted_range: false,
            near: false,
            yaw_deg: None,
            side_width_m: None,
            pixel_box: crate::detect::testutil::pixel_box(0.0, 0.0, 0.0, 0.0),
        }
    }

    const L: f64 = 0.5;

    /// The shipped avoidance thresholds, with clearance `L`.
    fn at_l() -> AvoidanceThresholds {
        AvoidanceThresholds {
            clearance_m: L,
            ..crate::thresholds::Thresholds::yamabico().avoidance
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn case_1_wholly_left_by_more_than_l() {
        let a = avoid(&[ob(1.2, 0.6)], &at_l(), None, None);
        assert_eq!(a.cases[0].case, AvoidanceCase::ClearLeft);
        assert_eq!((a.decision, a.shift_m), (Decision::NoChange, Some(0.0)));
        assert!(a.mml.is_empty());
        assert_eq!(a.message, "No path alteration necessary");
    }

    #[test]
    fn case_2_wholly_right_by_more_than_l() {
        let a = avoid(&[ob(-0.5, -1.0)], &at_l(), None, None);
        assert_eq!(a.cases[0].case, AvoidanceCase::ClearRight);
        assert_eq!(a.decision, Decision::NoChange);
    }

    #[test]
    fn case_3_bisected_takes_the_smaller_shift_unless_a_wall_forbids_it() {
        // Centre 0.05 m left of the path, 0.6 m wide: right needs 0.5 + 0.25 = 0.75,
        // left needs 0.35 + 0.5 = 0.85.
        let o = ob(0.35, -0.25);
        let a = avoid(std::slice::from_ref(&o), &at_l(), None, None);
        assert_eq!(a.cases[0].case, AvoidanceCase::Bisects);
        assert!(close(a.cases[0].shift_right_m, 0.75) && close(a.cases[0].shift_left_m, -0.85));
        // REP 103: a shift to the right is negative.
        assert!(close(a.shift_m.unwrap(), -0.75));
        // A wall 1.0 m to the right leaves only 0.25 m for the path past L: go left.
        let walls = LateralLimits {
            left_m: 2.0,
            right_m: -1.0,
        };
        let a = avoid(std::slice::from_ref(&o), &at_l(), Some(walls), None);
        assert!(close(a.shift_m.unwrap(), 0.85), "{a:?}");
        assert!(a.message.contains("to left"));
        // Walls close on both sides: no shift exists.
        let a = avoid(
            &[o],
            &at_l(),
            Some(LateralLimits {
                left_m: 1.0,
                right_m: -1.0,
            }),
            None,
        );
        assert_eq!((a.decision, a.shift_m), (Decision::NoShiftExists, None));
        assert!(a.mml.is_empty());
    }

    #[test]
    fn case_4_extends_more_to_the_left_shifts_right() {
        // From 0.1 m right of the path to 0.9 m left of it: right by L + 0.1.
        let a = avoid(&[ob(0.9, -0.1)], &at_l(), None, None);
        assert_eq!(a.cases[0].case, AvoidanceCase::ExtendsLeft);
        assert!(close(a.shift_m.unwrap(), -0.6));
        // Wholly left but within L (D = 0.3 < L): shift right by L - D.
        let a = avoid(&[ob(1.0, 0.3)], &at_l(), None, None);
        assert_eq!(a.cases[0].case, AvoidanceCase::ExtendsLeft);
        assert!(close(a.shift_m.unwrap(), -0.2));
        assert_eq!(a.message, "shift 20.0 cm to right");
    }

    #[test]
    fn case_5_extends_more_to_the_right_shifts_left() {
        let a = avoid(&[ob(0.2, -0.7)], &at_l(), None, None);
        assert_eq!(a.cases[0].case, AvoidanceCase::ExtendsRight);
        assert!(close(a.shift_m.unwrap(), 0.7));
        assert_eq!(a.mml[0], "def_configuration(0, 70.0, 0, 0, &local)");
    }

    #[test]
    fn several_obstacles_get_one_shift_that_clears_all() {
        // One blocks the path on the left (shift right 0.6 would do), but a
        // second sits 1.0-1.4 m to the right: right is closed up to 1.9 m, so
        // the nearest clear position is left, past the first one's left edge.
        let obs = [ob(0.9, -0.1), ob(-1.0, -1.4)];
        let a = avoid(&obs, &at_l(), None, None);
        assert_eq!(a.decision, Decision::Shift);
        // Right of the first: y = -0.6, inside the second's (-1.9, -0.5): not allowed.
        // Left: y = 1.4 vs right past the second: y = -1.9; the shift is the new y.
        assert!(close(a.shift_m.unwrap(), 1.4), "{a:?}");
        for o in &obs {
            let y = a.shift_m.unwrap();
            assert!(y >= o.lateral_left_m + L - 1e-12 || y <= o.lateral_right_m - L + 1e-12);
        }
    }

    #[test]
    fn mml_and_new_path_follow_the_thesis() {
        let pose = Pose2::new(10.0, 2.0, std::f64::consts::FRAC_PI_2);
        let a = avoid(&[ob(0.9, -0.1)], &at_l(), None, Some(pose));
        // A 0.6 m shift right: local (0, -0.6) in cm.
        assert_eq!(
            a.mml,
            vec![
                "def_configuration(0, -60.0, 0, 0, &local)",
                "get_rob0(&config)",
                "line(compose(&config, &local, &config))"
            ]
        );
        // Heading +y: the robot's right is +x, so the new path runs through (10.6, 2).
        let p = a.new_path.unwrap();
        assert!(
            close(p.x, 10.6) && close(p.y, 2.0) && close(p.theta, pose.theta),
            "{p:?}"
        );
    }

    #[test]
    fn no_obstacles_no_change() {
        let a = avoid(&[], &at_l(), None, None);
        assert_eq!(a.decision, Decision::NoChange);
        assert!(a.cases.is_empty());
        // Even running closer than L to a wall: with nothing detected the
        // thesis continues on the current path (VI.B), and issues no MML.
        let near_wall = LateralLimits {
            left_m: 0.3,
            right_m: -2.0,
        };
        let a = avoid(&[], &at_l(), Some(near_wall), None);
        assert_eq!((a.decision, a.shift_m), (Decision::NoChange, Some(0.0)));
        assert!(a.mml.is_empty());
    }
}
