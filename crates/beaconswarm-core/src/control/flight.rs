//! The flight computer: turns the translation vector T into pitch/roll forces
//! and holds altitude with a PD controller plus an a-priori weight command
//! (Appendix B, Eq. 2). It sees only the robot's own velocity and altimeter.

use crate::geom::{Vec2, Vec3};

/// Gains and limits of the flight computer: the parameter tree's `flight` section.
pub use crate::params::Flight as FlightParams;

/// The control force F_c = (f_p, f_r, f_a) for translation `t` and target altitude.
pub fn control_force(
    p: &FlightParams,
    t: Vec2,
    velocity: Vec3,
    altitude_reading: f64,
    target_altitude: f64,
    weight_n: f64,
) -> Vec3 {
    let h = (t * p.kp_xy - velocity.xy() * p.kd_xy).clamp_norm(p.max_xy_n);
    let fa = weight_n + p.kp_z * (target_altitude - altitude_reading) - p.kd_z * velocity.z;
    Vec3::new(h.x, h.y, fa.clamp(0.0, 2.0 * weight_n))
}
