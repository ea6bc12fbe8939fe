//! Onboard sensors: what each vehicle measures at T_s, drawn from its own random streams.
//!
//! Each vehicle has three streams, named after it so that adding a vehicle or a sensor never
//! shifts another's draws: `airship/{id}/gps` (x, y), `airship/{id}/imu` (z, attitude, gyro
//! rates, vertical speed) and `airship/{id}/proximity` (relative positions of the neighbours it
//! senses), and `airship/{id}/nearby` for the other vehicles within the proximity sensor's range
//! (separation only), so that those never shift the draws the detectors see, and
//! `airship/{id}/elevation` for the relative altitude of every vehicle it senses (separation only). Noise is zero-mean Gaussian with the σ of [`SensorNoise`].

use engine::Stream;

use crate::airship::control::OwnMeasurement;
use crate::airship::dynamics::{PITCH, PITCH_RATE, ROLL, ROLL_RATE, State, VZ, X, Y, YAW, YAW_RATE, Z};
use crate::airship::params::SensorNoise;
use crate::geom::Vec2;

/// Whether the proximity sensor of a vehicle at `me` (envelope radius `r_me`) sees one at `other`
/// (radius `r_other`) that its computer does not follow: closer than `range_m` horizontally and in
/// its own layer, closer in altitude than two envelopes can touch. The sensor measures no
/// relative altitude, and a vehicle of another layer is no conflict: formations stacked on one
/// route (case A) swerved for each other, and DNFD read the swerves as faults.
pub fn in_sensor_layer(me: &State, r_me: f64, other: &State, r_other: f64, range_m: f64) -> bool {
    libm::hypot(other[X] - me[X], other[Y] - me[Y]) < range_m && libm::fabs(other[Z] - me[Z]) < r_me + r_other
}

/// The random streams of one vehicle's sensors.
#[derive(Clone, Debug)]
pub struct SensorStreams {
    gps: Stream,
    imu: Stream,
    proximity: Stream,
    nearby: Stream,
    elevation: Stream,
}

impl SensorStreams {
    /// The streams of vehicle `id` under the master seed.
    pub fn new(seed: u64, id: u32) -> SensorStreams {
        SensorStreams {
            gps: Stream::new(seed, &format!("airship/{id}/gps")),
            imu: Stream::new(seed, &format!("airship/{id}/imu")),
            proximity: Stream::new(seed, &format!("airship/{id}/proximity")),
            nearby: Stream::new(seed, &format!("airship/{id}/nearby")),
            elevation: Stream::new(seed, &format!("airship/{id}/elevation")),
        }
    }

    /// A noisy reading of the vehicle's own state.
    pub fn own(&mut self, s: &State, n: &SensorNoise) -> OwnMeasurement {
        OwnMeasurement {
            pos_m: [
                self.gps.normal(s[X], n.gps_m),
                self.gps.normal(s[Y], n.gps_m),
                self.imu.normal(s[Z], n.altitude_m),
            ],
            att_rad: [
                self.imu.normal(s[YAW], n.attitude_rad),
                self.imu.normal(s[PITCH], n.attitude_rad),
                self.imu.normal(s[ROLL], n.attitude_rad),
            ],
            rates_radps: [
                self.imu.normal(s[YAW_RATE], n.gyro_radps),
                self.imu.normal(s[PITCH_RATE], n.gyro_radps),
                self.imu.normal(s[ROLL_RATE], n.gyro_radps),
            ],
            vz_mps: self.imu.normal(s[VZ], n.vertical_speed_mps),
        }
    }

    /// A noisy relative position of neighbour state `other` seen from `me`.
    pub fn relative(&mut self, me: &State, other: &State, n: &SensorNoise) -> Vec2 {
        // Arguments are evaluated in order: x is drawn before y, as always.
        Vec2::new(
            self.proximity.normal(other[X] - me[X], n.proximity_m),
            self.proximity.normal(other[Y] - me[Y], n.proximity_m),
        )
    }

    /// The same for a vehicle the computer does not follow, within the sensor's range, from
    /// its own stream.
    pub fn nearby(&mut self, me: &State, other: &State, n: &SensorNoise) -> Vec2 {
        Vec2::new(
            self.nearby.normal(other[X] - me[X], n.proximity_m),
            self.nearby.normal(other[Y] - me[Y], n.proximity_m),
        )
    }

    /// A noisy altitude of sensed vehicle `other` relative to `me`, from its own stream (for
    /// separation only: the envelopes are three-dimensional), with the proximity sensor's σ.
    pub fn elevation(&mut self, me: &State, other: &State, n: &SensorNoise) -> f64 {
        self.elevation.normal(other[Z] - me[Z], n.proximity_m)
    }
}
