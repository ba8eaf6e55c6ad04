//! Walls in motion: where a wall is at a time, how fast its surface moves, and how far it has moved.
//!
//! A wall's shape lives in its local frame (`crate::geometry`); its pose at time t maps local points
//! to the world: x = R(t) x_local + T(t). The pose at t = 0 comes from the scene (centre, axis,
//! rotation); motions then add a translation D(t) (constant velocity, sinusoidal oscillation) and
//! one rotation Q(t) about an axis through a pivot p: x(t) = D(t) + p + Q(t) (x(0) − p).

use crate::math::{DQuat, V3};

/// Placement of a local frame in the world: x = rotation · x_local + translation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// Rotation local → world (unit quaternion).
    pub rotation: DQuat,
    /// Position of the local origin in the world, m.
    pub translation: V3,
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Pose = Pose { rotation: DQuat::IDENTITY, translation: V3::ZERO };

    /// World point of local point `x`, m.
    #[inline(always)]
    pub fn to_world(&self, x: V3) -> V3 {
        self.rotation * x + self.translation
    }

    /// Local point of world point `x`, m.
    #[inline(always)]
    pub fn to_local(&self, x: V3) -> V3 {
        self.rotation.inverse() * (x - self.translation)
    }
}

/// What a motion does while it is on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotionKind {
    /// Constant velocity, m/s.
    Translate {
        /// Velocity, m/s.
        velocity: V3,
    },
    /// Rotation at a constant angular velocity about the unit `axis` through `pivot` (m).
    Rotate {
        /// Unit axis (right-handed).
        axis: V3,
        /// A point of the axis at t = 0, m.
        pivot: V3,
        /// Angular speed, rad/s (signed, about `axis`).
        omega: f64,
    },
    /// Displacement A sin(2π f τ) along the unit `direction` (τ = time since the motion started).
    Oscillate {
        /// Amplitude A, m.
        amplitude: f64,
        /// Frequency f, Hz.
        frequency: f64,
        /// Unit direction.
        direction: V3,
    },
}

/// One motion of a wall, on from `start` to `stop` (s); before it, nothing; after it, the wall stays
/// where the motion left it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// What it does.
    pub kind: MotionKind,
    /// Time it starts, s.
    pub start: f64,
    /// Time it stops, s (∞: never).
    pub stop: f64,
}

impl Motion {
    /// Time the motion has been on at time `t`, s (0 before it starts, frozen after it stops).
    fn elapsed(&self, t: f64) -> f64 {
        (t.min(self.stop) - self.start).max(0.0)
    }

    fn on(&self, t: f64) -> bool {
        t >= self.start && t < self.stop
    }
}

/// A wall's state at one time: its pose, and its surface velocity field.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallPose {
    /// Local → world.
    pub pose: Pose,
    /// Translational velocity Ḋ, m/s.
    pub velocity: V3,
    /// Angular velocity Ω, rad/s.
    pub angular_velocity: V3,
    /// The point the rotation is about, at this time, m.
    pub centre: V3,
}

impl WallPose {
    /// Velocity of the wall's material at world point `x`, m/s: Ḋ + Ω × (x − c).
    #[inline(always)]
    pub fn velocity_at(&self, x: V3) -> V3 {
        self.velocity + self.angular_velocity.cross(x - self.centre)
    }
}

/// Pose at time `t` (s) of a wall placed at `base` at t = 0 and moved by `motions` (at most one
/// rotation: the scene checks it).
pub fn pose_at(base: &Pose, motions: &[Motion], t: f64) -> WallPose {
    let mut d = V3::ZERO;
    let mut v = V3::ZERO;
    let mut q = DQuat::IDENTITY;
    let mut omega = V3::ZERO;
    let mut pivot = base.translation;
    for m in motions {
        let tau = m.elapsed(t);
        match m.kind {
            MotionKind::Translate { velocity } => {
                d += velocity * tau;
                if m.on(t) {
                    v += velocity;
                }
            }
            MotionKind::Oscillate { amplitude, frequency, direction } => {
                let w = 2.0 * std::f64::consts::PI * frequency;
                d += direction * (amplitude * (w * tau).sin());
                if m.on(t) {
                    v += direction * (amplitude * w * (w * tau).cos());
                }
            }
            MotionKind::Rotate { axis, pivot: p, omega: w } => {
                q = DQuat::from_axis_angle(axis, w * tau) * q;
                pivot = p;
                if m.on(t) {
                    omega += axis * w;
                }
            }
        }
    }
    let rotation = (q * base.rotation).normalize();
    let translation = d + pivot + q * (base.translation - pivot);
    WallPose { pose: Pose { rotation, translation }, velocity: v, angular_velocity: omega, centre: d + pivot }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_carries_points_on_circles_and_velocity_is_tangential() {
        // A point 0.1 m from the z axis turned by ω t = 0.3 rad: analytic (0.1 cos 0.3, 0.1 sin 0.3).
        let base = Pose { rotation: DQuat::IDENTITY, translation: V3::new(0.1, 0.0, 0.0) };
        let m =
            [Motion { kind: MotionKind::Rotate { axis: V3::Z, pivot: V3::ZERO, omega: 3.0 }, start: 0.0, stop: 1e9 }];
        let s = pose_at(&base, &m, 0.1);
        let x = s.pose.to_world(V3::ZERO);
        assert!((x - V3::new(0.1 * 0.3f64.cos(), 0.1 * 0.3f64.sin(), 0.0)).length() < 1e-15);
        let v = s.velocity_at(x);
        // |v| = ω r = 0.3 m/s, perpendicular to x.
        assert!((v.length() - 0.3).abs() < 1e-14 && v.dot(x).abs() < 1e-15);
        assert!((s.pose.to_local(x)).length() < 1e-15);
    }

    #[test]
    fn oscillation_and_translation_switch_on_and_off() {
        let m = [
            Motion {
                kind: MotionKind::Oscillate { amplitude: 0.002, frequency: 5.0, direction: V3::Y },
                start: 0.1,
                stop: f64::INFINITY,
            },
            Motion { kind: MotionKind::Translate { velocity: V3::X }, start: 0.0, stop: 0.5 },
        ];
        let at = |t| pose_at(&Pose::IDENTITY, &m, t);
        // Before 0.1 s: no oscillation; at 0.15 s: A sin(2π·5·0.05) = A sin(π/2) = A.
        assert_eq!(at(0.05).pose.translation.y, 0.0);
        assert!((at(0.15).pose.translation.y - 0.002).abs() < 1e-15);
        // The translation stops at 0.5 s, 0.5 m from where it began, and its velocity is gone.
        assert!((at(0.7).pose.translation.x - 0.5).abs() < 1e-15);
        assert_eq!(at(0.7).velocity.x, 0.0);
        assert_eq!(at(0.3).velocity.x, 1.0);
    }
}
