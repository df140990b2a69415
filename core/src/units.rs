//! Unit conversions at the config and output edges. Inside whirl everything is SI.

use std::f64::consts::PI;

/// rpm to rad/s.
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * 2.0 * PI / 60.0
}
/// rad/s to rpm.
pub fn rad_s_to_rpm(w: f64) -> f64 {
    w * 60.0 / (2.0 * PI)
}
/// Hz to rad/s.
pub fn hz_to_rad_s(hz: f64) -> f64 {
    hz * 2.0 * PI
}
/// rad/s to Hz.
pub fn rad_s_to_hz(w: f64) -> f64 {
    w / (2.0 * PI)
}
