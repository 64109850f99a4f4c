//! Engine control: the throttle for a torque, the least-squares fit of the transmission speed and
//! the inertia-phase speed controller.

use super::super::params::Strategy;
use super::Controller;
use super::Inputs;
use crate::engine_map::EngineMap;

/// Largest throttle (0..1) whose map torque at `omega` does not exceed `torque` (bisection;
/// the map is non-decreasing in throttle).
pub fn throttle_for_torque(map: &EngineMap, torque: f64, omega: f64) -> f64 {
    if torque <= map.torque(0.0, omega) {
        return 0.0;
    }
    if torque >= map.torque(1.0, omega) {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if map.torque(mid, omega) < torque {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Least-squares slope of equally spaced samples `y` (spacing `dt`); 0 for fewer than 2.
fn least_squares_slope(y: &[f64], dt: f64) -> f64 {
    least_squares_line(y, dt).0
}

/// Least-squares line through equally spaced samples `y`: (slope, value at the last sample);
/// (0, last or 0) for fewer than 2.
pub(super) fn least_squares_line(y: &[f64], dt: f64) -> (f64, f64) {
    let n = y.len();
    if n < 2 {
        return (0.0, y.last().copied().unwrap_or(0.0));
    }
    let mean_i = (n as f64 - 1.0) / 2.0;
    let mean_y = y.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, &v) in y.iter().enumerate() {
        let di = i as f64 - mean_i;
        sxy += di * (v - mean_y);
        sxx += di * di;
    }
    let slope_per_sample = sxy / sxx;
    (slope_per_sample / dt, mean_y + slope_per_sample * mean_i)
}

impl Controller {
    /// Inertia-phase engine control: PI on the engine speed around a reference that ramps the
    /// slip to 0 in `inertia_phase_time`, with feed-forward of the clutch torque and the
    /// reference deceleration; `speed_torque` tapers the slip-reference rate inside the balancing
    /// window, which drives the engine torque to the clutch torque before lock-up.
    pub(super) fn speed_control(&mut self, u: &Inputs, slip: f64, ts: f64) -> f64 {
        let p = self.params;
        let map: &EngineMap = &self.map;
        let s = self.shift.as_mut().unwrap();
        // Transmission acceleration: least-squares slope over the window (averages out the
        // 38 Hz transmission-vehicle ripple that a difference quotient would amplify).
        let alpha_t = least_squares_slope(&self.history, ts);
        let sync_raw = p.gear_ratio(s.on) * u.transmission_speed;
        let a = if p.sync_speed_filter_time > 0.0 { ts / (p.sync_speed_filter_time + ts) } else { 1.0 };
        s.sync_speed += a * (sync_raw - s.sync_speed);
        let ramp_rate = s.slip_start / p.inertia_phase_time;
        if p.strategy == Strategy::SpeedTorque && slip < p.balancing_slip_threshold {
            s.balancing = true;
        }
        let rate = if s.balancing && p.balancing_slip_threshold > 0.0 {
            // Smoothstep from ramp_rate at the threshold down to the floor at zero slip: the
            // engine torque rises to the clutch torque without a kink at either end.
            let y = (s.slip_reference / p.balancing_slip_threshold).min(1.0);
            let g = y * y * (3.0 - 2.0 * y);
            let floor = p.balancing_min_slip_rate.min(ramp_rate);
            floor + (ramp_rate - floor) * g
        } else {
            ramp_rate
        };
        // Past the end of the reference the planned deceleration stays in the feed-forward while
        // the clutch still slips (an engine held back by its drag torque lags the reference):
        // dropping it there would step the engine torque up by (I_E + I_D) x rate before lock-up.
        let rate = if s.slip_reference > 0.0 || slip > p.lockup_slip_threshold { rate } else { 0.0 };
        let reference = s.sync_speed + s.slip_reference;
        let error = reference - u.engine_speed;
        // Clutch torque the engine works against: the on-coming clutch's torque estimate (W2011
        // Eqs. 11-13, from the plant), which holds whatever the hydraulic tolerances.
        let clutch_torque = u.torque_estimate(s.on);
        let feed_forward = clutch_torque + p.input_inertia() * (p.gear_ratio(s.on) * alpha_t - rate);
        let unclamped = feed_forward + p.speed_controller_gain * error + p.speed_controller_integral_gain * s.integral;
        let throttle = throttle_for_torque(map, unclamped, u.engine_speed);
        // Anti-windup: integrate only while the throttle is not saturated against the error.
        let saturated = (throttle <= 0.0 && error < 0.0) || (throttle >= 1.0 && error > 0.0);
        if !saturated {
            s.integral += error * ts;
        }
        s.slip_reference = (s.slip_reference - rate * ts).max(0.0);
        self.out.engine_speed_reference = reference;
        self.out.engine_torque_demand = unclamped;
        self.out.torque_balancing_active = s.balancing;
        throttle
    }
}
