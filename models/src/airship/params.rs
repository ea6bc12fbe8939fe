//! Physical parameters of one airship and the gains of its flight control.
//!
//! No public ALTAV data exist (docs/model-reference.md §0); every default below is the [DEFAULT] of
//! docs/model-reference.md §1.2 (plant) and §1.3/§3 (control), verified stable by `tools/checks/altav_sanity.py`.
//! Units are in the names; angles are radians, z points down.

use core::f64::consts::PI;

use serde::{Deserialize, Serialize};

/// Physical parameters of an airship (docs/model-reference.md §1.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams {
    /// M, kg. Default 2.0.
    pub mass_kg: f64,
    /// g, m/s². Default 9.81.
    pub gravity_mps2: f64,
    /// F_B, N. Default 0.85·M·g = 16.677 ("almost lighter than air").
    pub buoyancy_n: f64,
    /// Thrust limit of each motor, N; thrust ∈ [0, max]. Default 3.5 (the paper's hard-over value).
    pub thrust_n_max: f64,
    /// Moment arms l₁..l₄ of the motors, m. Default 0.6 each.
    pub arm_m: [f64; 4],
    /// l_B, height of the centre of buoyancy above the centre of gravity, m. Default 0.15.
    pub buoyancy_arm_m: f64,
    /// ρ, tilt of each thrust line from the vertical (gives the yaw torque), rad. Default 10°.
    pub thrust_tilt_rad: f64,
    /// J_θ, yaw inertia, kg·m². Default 0.56.
    pub inertia_yaw_kgm2: f64,
    /// J_γ, pitch inertia, kg·m². Default 0.28.
    pub inertia_pitch_kgm2: f64,
    /// J_φ, roll inertia, kg·m². Default 0.28.
    pub inertia_roll_kgm2: f64,
    /// C_x, C_y, C_z, linear drag, N·s/m. Default 0.5, 0.5, 1.5.
    pub drag_ns_per_m: [f64; 3],
    /// C_θ, C_γ, C_φ, angular drag, N·m·s/rad. Default 0.2 each.
    pub drag_nms_per_rad: [f64; 3],
}

impl Default for PlantParams {
    fn default() -> PlantParams {
        PlantParams {
            mass_kg: 2.0,
            gravity_mps2: 9.81,
            buoyancy_n: 0.85 * 2.0 * 9.81,
            thrust_n_max: 3.5,
            arm_m: [0.6; 4],
            buoyancy_arm_m: 0.15,
            thrust_tilt_rad: 10.0 * PI / 180.0,
            inertia_yaw_kgm2: 0.56,
            inertia_pitch_kgm2: 0.28,
            inertia_roll_kgm2: 0.28,
            drag_ns_per_m: [0.5, 0.5, 1.5],
            drag_nms_per_rad: [0.2; 3],
        }
    }
}

impl PlantParams {
    /// M g − F_B: the thrust that holds a level hover, N.
    pub fn hover_thrust_n(&self) -> f64 {
        self.mass_kg * self.gravity_mps2 - self.buoyancy_n
    }
}

/// Gains of the onboard flight control and guidance (docs/model-reference.md §1.3, §3). Also the schema of
/// a scenario's `control` section: any field left out takes its default.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlGains {
    /// K_pz, N/m. Default 2.
    pub altitude_kp_n_per_m: f64,
    /// K_dz, N·s/m. Default 3.
    pub altitude_kd_ns_per_m: f64,
    /// K_iz, N/(m·s). Default 0.3.
    pub altitude_ki_n_per_ms: f64,
    /// Bound on the altitude integral term K_iz ∫(z − z*), N (anti-windup, [DEFAULT]). Default 2.
    pub altitude_integral_n_max: f64,
    /// K_pa, N·m/rad (pitch and roll). Default 2.
    pub attitude_kp_nm_per_rad: f64,
    /// K_da, N·m·s/rad. Default 0.8.
    pub attitude_kd_nms_per_rad: f64,
    /// K_ia, N·m/(rad·s). Default 1.
    pub attitude_ki_nm_per_rads: f64,
    /// Bound on the attitude integral terms, N·m (anti-windup, [DEFAULT]). Default 1.
    pub attitude_integral_nm_max: f64,
    /// K_py, N·m/rad. Default 0.5.
    pub yaw_kp_nm_per_rad: f64,
    /// K_dy, N·m·s/rad. Default 0.5.
    pub yaw_kd_nms_per_rad: f64,
    /// Leader outer loop k_p, rad/m. Default 0.15.
    pub leader_kp_rad_per_m: f64,
    /// Leader outer loop k_d, rad·s/m. Default 0.3.
    pub leader_kd_rads_per_m: f64,
    /// Leader velocity feed-forward k_d ẋ* (docs/model-reference.md A8; not in the paper). Default true
    /// (with the plan's trim the leader then holds its reference; docs/model.md "The plan's trim").
    pub leader_velocity_feedforward: bool,
    /// Follower SPR operator h(s) = k_p + k_d s/(τ s + 1): k_p, rad/m. Default 0.3 (docs/model-reference.md
    /// A7's alternative to 0.15: halves the drag bias γ_ss/k_p; docs/model.md).
    pub follower_kp_rad_per_m: f64,
    /// Follower k_d, rad·s/m. Default 0.6: a single follower's damping ratio ζ = 0.85 at
    /// k_p = 0.3 (the reference pair 0.15/0.3 of docs/model-reference.md §3 has ζ = 0.74).
    pub follower_kd_rads_per_m: f64,
    /// Follower τ, s. Default 0.2.
    pub follower_tau_s: f64,
    /// Whether each measured relative position passes an α–β tracker before eq. (2). Default
    /// true ([DEPARTURE]: without it the derivative of h turns proximity noise into tilt noise).
    pub proximity_tracker: bool,
    /// σ of the relative acceleration of two vehicles, the tracker's process noise, m/s².
    /// Default 0.4 (about the acceleration at the tilt limit, T sin 0.25 / M).
    pub proximity_tracker_accel_mps2: f64,
    /// Bound on each tilt command |γ*|, |φ*|, rad. Default 0.25.
    pub tilt_rad_max: f64,
    /// Below this speed the heading ψ that rotates a follower's formation offsets is held, m/s:
    /// its own eq. (9) speed estimate (docs/model-reference.md A5), or, with
    /// `slot_heading_from_plan`, the planned speed of the formation's reference at its slot.
    /// Default 0.2.
    pub heading_speed_mps_min: f64,
    /// 1/a_γ = 1/a_φ, the attitude filter time constant of the heading estimator, eq. (9), s
    /// (docs/model-reference.md A22). Default 0.3.
    pub heading_filter_tau_s: f64,
    /// A follower keeps every sensed vehicle at least this far, centre to centre, m: closer, eq.
    /// (2)'s error gains the shortfall, pointing away from it ([DEPARTURE], docs/model.md
    /// "Separation"). Default 2.25 (1.5 × the 1.5 m contact distance of two envelopes); 0 turns
    /// it off.
    pub separation_m: f64,
    /// Whether a follower lays its slot out along the planned course of the formation's
    /// reference at its slot instead of its own eq. (9) course (docs/model.md, "The heading
    /// that lays out the slots"). Default true: with the own course (the paper's eq. (2)) the
    /// string cuts the turns of curved paths and collides (the PH loop, the serpentine); the
    /// plan's course costs DNFD part of case B's float (measured in docs/model.md).
    pub slot_heading_from_plan: bool,
    /// After a re-attachment a follower's slot moves from where the new leader is to the new
    /// slot at this speed, m/s, instead of jumping there ([DEPARTURE], docs/model.md
    /// "Re-attachment at a bounded speed"). Default 0.4 (half the cruise speed); a large
    /// value is the paper's jump.
    pub reattach_speed_mps: f64,
    /// Whether every vehicle adds the plan's trim to its tilt: the tilt that flies the formation
    /// reference's velocity and acceleration at its slot on the nominal plant (a leader: its own
    /// reference's) ([DEPARTURE], docs/model.md "The plan's trim"). Default true; false is the
    /// paper's eq. (2) and leader law alone.
    pub plan_trim: bool,
    /// Whether a follower keeping clear of a vehicle clamps its tilt giving the push away room
    /// first ([`clamp_giving_way`](crate::airship::control::clamp_giving_way); docs/model.md
    /// "Separation", eighth pass). Default false: it halved the runs in which a faulty vehicle
    /// touches a healthy one and raised those naming a healthy vehicle 3 to 7 times (measured in
    /// docs/detection-benchmark.md, "Eighth pass").
    pub separation_gives_way: bool,
    /// A follower's damping of its own velocity against the plan's at its slot, k_v, rad per
    /// m/s: its tilt gains `−k_v (v̂ − v*)`, v̂ its eq. (9) velocity estimate and v* the formation
    /// reference's velocity at its slot, as the leader law damps `v̂ − ẋ*`, except while it
    /// keeps clear of a vehicle ([DEPARTURE], docs/model.md "Velocity damping against the
    /// plan"). Default 0.8, chosen on calibration seeds (the smallest of 0.5, 0.8, 1.2 that
    /// named no more healthy vehicles than 0 did); from about 0.3 on, the lateral string gain
    /// of predecessor following is at most 1 at every frequency (`tools/checks/string_gain.py`).
    /// 0 is the paper's eq. (2).
    pub follower_velocity_damping_rad_per_mps: f64,
}

impl Default for ControlGains {
    fn default() -> ControlGains {
        ControlGains {
            altitude_kp_n_per_m: 2.0,
            altitude_kd_ns_per_m: 3.0,
            altitude_ki_n_per_ms: 0.3,
            altitude_integral_n_max: 2.0,
            attitude_kp_nm_per_rad: 2.0,
            attitude_kd_nms_per_rad: 0.8,
            attitude_ki_nm_per_rads: 1.0,
            attitude_integral_nm_max: 1.0,
            yaw_kp_nm_per_rad: 0.5,
            yaw_kd_nms_per_rad: 0.5,
            leader_kp_rad_per_m: 0.15,
            leader_kd_rads_per_m: 0.3,
            leader_velocity_feedforward: true,
            follower_kp_rad_per_m: 0.3,
            follower_kd_rads_per_m: 0.6,
            follower_tau_s: 0.2,
            proximity_tracker: true,
            proximity_tracker_accel_mps2: 0.4,
            tilt_rad_max: 0.25,
            heading_speed_mps_min: 0.2,
            heading_filter_tau_s: 0.3,
            separation_m: 2.25,
            slot_heading_from_plan: true,
            reattach_speed_mps: 0.4,
            plan_trim: true,
            separation_gives_way: false,
            follower_velocity_damping_rad_per_mps: 0.8,
        }
    }
}

/// Standard deviations of the onboard sensors (docs/model-reference.md §1.2 and A4). Also the schema of a
/// scenario's `sensors` section: any field left out takes its default.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorNoise {
    /// GPS x and y, m. Default 0.3 (the paper: "poor standard deviation").
    pub gps_m: f64,
    /// Altitude (sonar/baro), m. Default 0.1 ([DEFAULT], not in the paper).
    pub altitude_m: f64,
    /// Attitude θ, γ, φ, rad. Default 0.01.
    pub attitude_rad: f64,
    /// Gyro rates θ̇, γ̇, φ̇ for the PID D-terms, rad/s ([DEFAULT]: docs/model-reference.md §10). Default 0.01.
    pub gyro_radps: f64,
    /// Vertical speed ż for the altitude D-term, m/s ([DEFAULT]: docs/model-reference.md §10). Default 0.05.
    pub vertical_speed_mps: f64,
    /// Relative position of a sensed neighbour (proximity: video/sonar), m, per axis. Default 0.1.
    pub proximity_m: f64,
    /// Range within which the proximity sensor also sees vehicles its computer does not follow,
    /// m (centre to centre). They are used for separation only, never by a detector
    /// (docs/model.md, "Separation"). Default 5 (3.3 envelope diameters); 0: only the vehicles of
    /// the formation graph are seen, as before.
    pub proximity_range_m: f64,
}

impl Default for SensorNoise {
    fn default() -> SensorNoise {
        SensorNoise {
            gps_m: 0.3,
            altitude_m: 0.1,
            attitude_rad: 0.01,
            gyro_radps: 0.01,
            vertical_speed_mps: 0.05,
            proximity_m: 0.1,
            proximity_range_m: 5.0,
        }
    }
}
