//! Flight control and guidance laws (docs/model-reference.md §1.3 and §3), as small stateful filters.
//!
//! All run at the sensor period T_s on measured quantities; commands are held (ZOH) until the
//! next update. Integrals are forward-Euler sums, bounded (anti-windup, [DEFAULT]).
//!
//! - Altitude: `T = (M g − F_B) + K_pz (z' − z*) + K_dz ż' + K_iz ∫(z' − z*)` (z down).
//! - Pitch/roll: `τ_γ = K_pa (γ* − γ') − K_da γ̇' + K_ia ∫(γ* − γ')`, likewise φ.
//! - Yaw: `τ_θ = −K_py θ' − K_dy θ̇'` (θ held at 0).
//! - Leader: `u = k_p (x* − x') − k_d v̂` with v̂ the eq. (9) velocity estimate
//!   (+ `k_d ẋ*` when the A8 feed-forward flag is set), u = (γ*, φ*).
//! - Follower, eq. (2): `u = h(Σ_j k (r'_ij − ρ*_ij [cos(λ*_ij + ψ), sin(λ*_ij + ψ)]))` with the
//!   measured relative position `r'_ij = x'_j − x'_i` (proximity sensing) and the SPR operator
//!   `h(s) = k_p + k_d s/(τ s + 1)`, discretised exactly under ZOH: with `w` the state of
//!   `1/(τ s + 1)`, `s/(τ s + 1) e = (e − w)/τ` and `w_{k+1} = a w_k + (1 − a) e_k`,
//!   `a = e^{−T_s/τ}`. No integrator: h stays strictly positive real (docs/model-reference.md A7).
//!
//! Each tilt command is clamped to ±`tilt_rad_max`.

use super::mixer::{mix, saturate};
use super::params::{ControlGains, PlantParams};
use crate::geom::Vec2;
use crate::reference::Reference;

/// What the flight controller reads of its own vehicle at a sample (already noisy).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct OwnMeasurement {
    /// x', y', z', m (z down).
    pub pos_m: [f64; 3],
    /// θ', γ', φ', rad.
    pub att_rad: [f64; 3],
    /// θ̇', γ̇', φ̇' from the gyro, rad/s.
    pub rates_radps: [f64; 3],
    /// ż' from the vertical-speed sensor, m/s.
    pub vz_mps: f64,
}

/// Clamps each tilt command to ±max.
fn clamp_tilt(u: Vec2, max: f64) -> Vec2 {
    u.map(|v| v.clamp(-max, max))
}

/// Clamps the tilt command `u` to the box ±max giving way first (issue 16, eighth pass;
/// docs/model.md "Separation"): with `away` (a unit vector away from the vehicles a follower
/// keeps clear of, [`Separation::away`](crate::airship::separation::Separation::away)), the
/// part of `u` along `away` is clamped first, to the longest tilt the box allows in that
/// direction, and the rest of `u` keeps only what room the box has left. Clamping each axis on
/// its own turns a command that is not along an axis: a push away from a vehicle met diagonally
/// lost most of its braking to the slot's sideways pull (seed 313 of the lock-in-place of
/// motor 2 on vehicle 2: braking at the tilt limit fell to a sixth of it and two healthy
/// vehicles touched). The acceleration is spent in order of priority (Reynolds 1987,
/// prioritised acceleration allocation). Without `away`, or when `u` does not point away from
/// the vehicles, each axis is clamped.
pub fn clamp_giving_way(u: Vec2, max: f64, away: Option<Vec2>) -> Vec2 {
    let Some(a) = away else { return clamp_tilt(u, max) };
    let along = u.dot(&a);
    if along <= 0.0 {
        return clamp_tilt(u, max);
    }
    let reach = max / libm::fabs(a[0]).max(libm::fabs(a[1])).max(1e-12);
    let p = a * along.min(reach);
    let rest = u - a * along;
    // The largest share λ ∈ [0, 1] of the rest that stays in the box from p.
    let mut share: f64 = 1.0;
    for i in 0..2 {
        if rest[i] > 1e-15 {
            share = share.min((max - p[i]) / rest[i]);
        } else if rest[i] < -1e-15 {
            share = share.min((-max - p[i]) / rest[i]);
        }
    }
    clamp_tilt(p + rest * share.max(0.0), max)
}

/// The leader's outer loop: tilt commands toward the reference, plus the reference's trim
/// `trim_rad` ([`plan_trim`]), clamped giving way along `away` ([`clamp_giving_way`]).
pub fn leader_tilt(
    g: &ControlGains,
    ref_pos_m: Vec2,
    ref_vel_mps: Vec2,
    pos_meas_m: Vec2,
    vel_est_mps: Vec2,
    trim_rad: Vec2,
    away: Option<Vec2>,
) -> Vec2 {
    let ff = if g.leader_velocity_feedforward { 1.0 } else { 0.0 };
    let u = Vec2::from_fn(|i, _| {
        trim_rad[i] + g.leader_kp_rad_per_m * (ref_pos_m[i] - pos_meas_m[i])
            - g.leader_kd_rads_per_m * (vel_est_mps[i] - ff * ref_vel_mps[i])
    });
    clamp_giving_way(u, g.tilt_rad_max, away)
}

/// One sensed neighbour's term of eq. (2): its measured relative position and the prescribed
/// range ρ* and line-of-sight angle λ* (from the heading) to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FormationTerm {
    /// r'_ij = (x'_j − x'_i, y'_j − y'_i), m.
    pub rel_meas_m: Vec2,
    /// ρ*_ij, m.
    pub range_m: f64,
    /// λ*_ij, rad.
    pub los_rad: f64,
    /// k_i, the weight of this neighbour.
    pub weight: f64,
}

/// The formation error of eq. (2): `Σ k (r'_ij − ρ* [cos(λ* + ψ), sin(λ* + ψ)])`.
pub fn formation_error(terms: &[FormationTerm], heading_rad: f64) -> Vec2 {
    let mut e = Vec2::zeros();
    for t in terms {
        let (s, c) = libm::sincos(t.los_rad + heading_rad);
        e[0] += t.weight * (t.rel_meas_m[0] - t.range_m * c);
        e[1] += t.weight * (t.rel_meas_m[1] - t.range_m * s);
    }
    e
}

/// The separation term added to eq. (2)'s error ([DEPARTURE], docs/model.md "Separation"): for
/// every sensed vehicle closer than `separation_m` (centre to centre, from its measured relative
/// position `rel_m` = x_n − x_i), the shortfall, pointing away from it. Two envelopes touch at
/// 1.5 m; the formation law alone has no notion of size, and a vehicle closing on another at
/// 0.3–0.4 m/s (measured when a re-attachment or a faulty leader compresses a string) needs
/// about 0.6 m to stop at the tilt limit (the attitude loop's lag and v²/2a with a ≈ 0.4 m/s²).
/// Zero when every sensed vehicle is farther, so a formation at its slots is unchanged.
///
/// Applied to the formation error `e` itself: for each such vehicle, the part of `e` that points
/// towards it is removed first (a slot on the far side of a neighbour must not pull the follower
/// through it, however far the slot), its part across the line to it is bounded by the
/// shortfall (the part away from it, braking, is kept whole), then the shortfall is added. The bound gives keeping clear the tilt first (Reynolds 1987, prioritised
/// acceleration allocation): a slot metres away across the neighbour otherwise kept the tilt at
/// its limit along the neighbour's envelope, and the push away, clamped with it, did not brake.
pub fn with_separation(mut e: Vec2, rel_m: impl Iterator<Item = Vec2>, separation_m: f64) -> Vec2 {
    for r in rel_m {
        let d = libm::hypot(r[0], r[1]);
        if d < separation_m && d > 1e-9 {
            let u = r / d;
            let shortfall = separation_m - d;
            e = yield_to(e, u, shortfall) - shortfall * u;
        }
    }
    e
}

/// [`with_separation`]'s first half for one vehicle in direction `u` (unit), `shortfall_m` too
/// close: `e` loses its part towards it, and its part across the line to it is bounded by the
/// shortfall; the push away is not added.
pub fn yield_to(mut e: Vec2, u: Vec2, shortfall_m: f64) -> Vec2 {
    let towards = e.dot(&u);
    if towards > 0.0 {
        e -= towards * u;
    }
    let along = e.dot(&u) * u;
    let beside = e - along;
    let len = libm::hypot(beside[0], beside[1]);
    if len > shortfall_m {
        e = along + beside * (shortfall_m / len);
    }
    e
}

/// A re-attachment's ramp under way ([`ramp_slot`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp {
    /// The offset (ρ cos λ, ρ sin λ) the follower is steered to, in the heading's frame, m.
    pub offset_m: Vec2,
    /// The ramp comes no closer to the new leader than this, m.
    pub clear_m: f64,
}

/// Re-attachment at a bounded speed ([DEPARTURE], docs/model.md): the first followed edge's
/// offset (ρ cos λ, ρ sin λ) moves from `ramp` towards the edge's own offset by at most
/// `step_m` this tick, and `first` is steered to it. On the tick after a re-attachment
/// (`start`), the ramp starts where the new leader is, in the heading's frame. It never comes
/// closer to the new leader than it starts or ends: where the straight way would, it goes round
/// the leader at that distance. Returns the ramp still to go (None: at the slot).
pub fn ramp_slot(
    first: &mut FormationTerm,
    ramp: Option<Ramp>,
    start: bool,
    heading_rad: f64,
    step_m: f64,
) -> Option<Ramp> {
    let (sn, cs) = libm::sincos(heading_rad);
    let (ls, lc) = libm::sincos(first.los_rad);
    let target = first.range_m * Vec2::new(lc, ls);
    let r = first.rel_meas_m;
    let ramp = if start {
        let d = Vec2::new(cs * r[0] + sn * r[1], -sn * r[0] + cs * r[1]);
        let near = libm::hypot(d[0], d[1]).min(libm::hypot(target[0], target[1]));
        Some(Ramp { offset_m: d, clear_m: near })
    } else {
        ramp
    };
    let Ramp { offset_m: d, clear_m: clear } = ramp?;
    let gap = target - d;
    let len = libm::hypot(gap[0], gap[1]);
    if len <= step_m {
        return None;
    }
    let mut d = d + gap * (step_m / len);
    // Round the leader, not through it: a follower re-attached from beside or ahead of its new
    // leader (the vehicle it followed was expelled while the string was bunched) had its slot
    // moved straight through the leader, 1.5 m from its centre, and flew into it (lock-in-place
    // of motor 4 on 5, seed 120: 6 into 4).
    let at = libm::hypot(d[0], d[1]);
    if at < clear && at > 1e-9 {
        d *= clear / at;
    }
    first.range_m = libm::hypot(d[0], d[1]);
    first.los_rad = libm::atan2(d[1], d[0]);
    Some(Ramp { offset_m: d, clear_m: clear })
}

/// The plan's trim ([DEPARTURE], docs/model.md "The plan's trim"): the tilt that flies the
/// formation reference's velocity v and acceleration a at the follower's slot on the nominal
/// plant, from eq. (1)'s `M ẍ = T sin γ − C_x ẋ` at hover thrust: `sin γ = (M a + C v)/(M g − F_B)`
/// per axis. v is the velocity of reference `r` at the slot, `delay_s` behind it at `now_s`
/// (`Reference::sample_behind`: the slot stops its delay short of an open end), the mean of its
/// samples at ±`h_s` (a relative error of (V κ h)²/2 ≈ 5·10⁻⁵ in case B's corners, for one
/// sample less: reference samples are the run's largest cost), and a their central difference,
/// bounded by what the tilt limit gives (a plan that starts at full speed asks a step). Every vehicle carries the reference, so this is what the formation
/// knows, not a faulty vehicle's word: a follower no longer has to be out of its slot to hold
/// the cruise tilt (eq. (2) alone flies `γ_ss/k_p` behind, per link), and the followers no longer
/// learn of a turn only from their leader's error, which is what amplified a turn down a string
/// (the leader information of Swaroop and Hedrick 1996). Zero unless `plan_trim`.
pub fn plan_trim(
    p: &PlantParams,
    g: &ControlGains,
    r: &Reference,
    now_s: f64,
    delay_s: f64,
    h_s: f64,
) -> Vec2 {
    if !g.plan_trim {
        return Vec2::zeros();
    }
    let (before, after) =
        (r.sample_behind(now_s - h_s, delay_s).vel_mps, r.sample_behind(now_s + h_s, delay_s).vel_mps);
    let v = (before + after) / 2.0;
    let a = (after - before) / (2.0 * h_s);
    let thrust = p.hover_thrust_n();
    let a_max = thrust * libm::sin(g.tilt_rad_max) / p.mass_kg;
    let a_len = libm::hypot(a[0], a[1]);
    let a = if a_len > a_max { a * (a_max / a_len) } else { a };
    let u = Vec2::from_fn(|i, _| {
        let f = p.mass_kg * a[i] + p.drag_ns_per_m[i] * v[i];
        libm::asin((f / thrust).clamp(-1.0, 1.0))
    });
    clamp_tilt(u, g.tilt_rad_max)
}

/// A follower's velocity damping against the plan ([DEPARTURE], docs/model.md "Velocity damping
/// against the plan"): `−k_v (v̂ − v*)`, v̂ its eq. (9) velocity estimate `vel_est_mps` and v* the
/// velocity of reference `r` at its slot, `delay_s` behind it at `now_s`, as [`plan_trim`] has it
/// (an open reference's end stops every slot at once). It is the leader law's damping of `v̂ −
/// ẋ*` given to the followers: with it the lateral string gain of predecessor following stays
/// below 1 (`tools/checks/string_gain.py`). The caller leaves it out while the follower keeps
/// clear of a vehicle: leaving the plan's velocity is then the point (damped, a healthy vehicle
/// pressed by a locked follower was held back into its way). Zero when k_v is 0.
pub fn velocity_damping(
    g: &ControlGains,
    r: &Reference,
    now_s: f64,
    delay_s: f64,
    vel_est_mps: Vec2,
) -> Vec2 {
    let kv = g.follower_velocity_damping_rad_per_mps;
    if kv <= 0.0 {
        return Vec2::zeros();
    }
    -kv * (vel_est_mps - r.sample_behind(now_s, delay_s).vel_mps)
}

/// The follower's SPR operator h(s) = k_p + k_d s/(τ s + 1), per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowerLaw {
    lowpass: Option<Vec2>,
    decay: f64,
}

impl FollowerLaw {
    /// A fresh operator for period `period_s`.
    pub fn new(g: &ControlGains, period_s: f64) -> FollowerLaw {
        FollowerLaw { lowpass: None, decay: libm::exp(-period_s / g.follower_tau_s) }
    }

    /// Restarts the filter (after a re-attachment), so the derivative does not kick.
    pub fn reset(&mut self) {
        self.lowpass = None;
    }

    /// Tilt commands from the formation error of this sample, plus the plan's trim `trim_rad`
    /// (zero without [`plan_trim`]), clamped giving way along `away` ([`clamp_giving_way`]).
    pub fn tilt(&mut self, g: &ControlGains, error_m: Vec2, trim_rad: Vec2, away: Option<Vec2>) -> Vec2 {
        let w = self.lowpass.unwrap_or(error_m);
        let u = Vec2::from_fn(|i, _| {
            trim_rad[i]
                + g.follower_kp_rad_per_m * error_m[i]
                + g.follower_kd_rads_per_m * (error_m[i] - w[i]) / g.follower_tau_s
        });
        let a = self.decay;
        self.lowpass = Some(Vec2::from_fn(|i, _| a * w[i] + (1.0 - a) * error_m[i]));
        clamp_giving_way(u, g.tilt_rad_max, away)
    }
}

/// The steady-state gains (α, β) of the α–β tracker for white measurement noise `sigma_meas`
/// and white process acceleration `sigma_accel` at period `period_s` (Kalata 1984): with the
/// tracking index λ = σ_a T²/σ_n, r = √(λ² + 8λ),
/// `α = −(λ² + 8λ − (λ + 4) r)/8` and `β = (λ² + 4λ − λ r)/4`. A noise-free sensor (σ_n = 0)
/// gives α = 1: the measurement is taken as it is.
pub fn alpha_beta_gains(sigma_accel: f64, sigma_meas: f64, period_s: f64) -> (f64, f64) {
    if sigma_meas <= 0.0 {
        return (1.0, 0.0);
    }
    let l = sigma_accel * period_s * period_s / sigma_meas;
    let r = (l * l + 8.0 * l).sqrt();
    (-(l * l + 8.0 * l - (l + 4.0) * r) / 8.0, (l * l + 4.0 * l - l * r) / 4.0)
}

/// An α–β tracker of a relative position (constant-velocity model): it smooths the noisy
/// proximity measurement without a steady lag on a constant relative velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlphaBeta {
    alpha: f64,
    beta: f64,
    period_s: f64,
    state: Option<(Vec2, Vec2)>,
}

impl AlphaBeta {
    /// A tracker with gains (α, β) at period `period_s`.
    pub fn new((alpha, beta): (f64, f64), period_s: f64) -> AlphaBeta {
        AlphaBeta { alpha, beta, period_s, state: None }
    }

    /// Forgets the track (the next measurement starts it again).
    pub fn reset(&mut self) {
        self.state = None;
    }

    /// Takes a measurement; returns the filtered position.
    pub fn update(&mut self, meas: Vec2) -> Vec2 {
        let (pos, vel) = match self.state {
            None => (meas, Vec2::zeros()),
            Some((p, v)) => {
                let t = self.period_s;
                let pred = p + v * t;
                let res = meas - pred;
                (pred + res * self.alpha, v + res * (self.beta / t))
            }
        };
        self.state = Some((pos, vel));
        pos
    }

    /// The tracked velocity (zero before the second measurement), m/s.
    pub fn velocity_mps(&self) -> Vec2 {
        self.state.map_or(Vec2::zeros(), |(_, v)| v)
    }
}

/// The heading ψ that rotates formation offsets: the estimated course, frozen below a minimum
/// speed (atan2 is ill-conditioned at hover and take-off; docs/model-reference.md A5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadingHold {
    heading_rad: f64,
}

impl HeadingHold {
    /// Starts at `initial_rad` (the formation's initial heading).
    pub fn new(initial_rad: f64) -> HeadingHold {
        HeadingHold { heading_rad: initial_rad }
    }

    /// Follows `course_rad` while `speed_mps ≥ min`, else holds the last value.
    pub fn update(&mut self, speed_mps: f64, course_rad: f64, speed_mps_min: f64) -> f64 {
        if speed_mps >= speed_mps_min {
            self.heading_rad = course_rad;
        }
        self.heading_rad
    }
}

/// Altitude, attitude and yaw PID loops and the mixer of one vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightControl {
    period_s: f64,
    altitude_integral_ms: f64,
    attitude_integral_rads: [f64; 2],
}

impl FlightControl {
    /// A controller at rest for period `period_s`.
    pub fn new(period_s: f64) -> FlightControl {
        FlightControl { period_s, altitude_integral_ms: 0.0, attitude_integral_rads: [0.0; 2] }
    }

    /// Motor force commands (saturated to [0, F_max]) that hold altitude `z_ref_m` (z down) and
    /// track the tilt commands `(γ*, φ*)`.
    pub fn forces(
        &mut self,
        p: &PlantParams,
        g: &ControlGains,
        m: &OwnMeasurement,
        z_ref_m: f64,
        tilt_cmd_rad: Vec2,
    ) -> [f64; 4] {
        let ez = m.pos_m[2] - z_ref_m;
        let iz_max = g.altitude_integral_n_max / g.altitude_ki_n_per_ms.max(f64::MIN_POSITIVE);
        self.altitude_integral_ms = (self.altitude_integral_ms + ez * self.period_s).clamp(-iz_max, iz_max);
        let thrust = p.hover_thrust_n()
            + g.altitude_kp_n_per_m * ez
            + g.altitude_kd_ns_per_m * m.vz_mps
            + g.altitude_ki_n_per_ms * self.altitude_integral_ms;
        let ia_max = g.attitude_integral_nm_max / g.attitude_ki_nm_per_rads.max(f64::MIN_POSITIVE);
        let mut tau = [0.0; 2];
        for (axis, tau_axis) in tau.iter_mut().enumerate() {
            let e = tilt_cmd_rad[axis] - m.att_rad[1 + axis];
            let integral = &mut self.attitude_integral_rads[axis];
            *integral = (*integral + e * self.period_s).clamp(-ia_max, ia_max);
            *tau_axis = g.attitude_kp_nm_per_rad * e - g.attitude_kd_nms_per_rad * m.rates_radps[1 + axis]
                + g.attitude_ki_nm_per_rads * *integral;
        }
        let tau_yaw = -g.yaw_kp_nm_per_rad * m.att_rad[0] - g.yaw_kd_nms_per_rad * m.rates_radps[0];
        saturate(&mix(&[thrust, tau_yaw, tau[0], tau[1]], p), p.thrust_n_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_follower_error_vanishes_in_its_slot() {
        // Leader 3 m ahead along a heading of 30°, LOS 0: error zero.
        let psi = 30f64.to_radians();
        let t = FormationTerm {
            rel_meas_m: Vec2::new(3.0 * libm::cos(psi), 3.0 * libm::sin(psi)),
            range_m: 3.0,
            los_rad: 0.0,
            weight: 1.0,
        };
        let e = formation_error(&[t], psi);
        assert!(e[0].abs() < 1e-12 && e[1].abs() < 1e-12, "{e:?}");
    }

    #[test]
    fn the_spr_operator_is_proportional_at_rest_and_damps_a_step() {
        let g = ControlGains {
            follower_kp_rad_per_m: 0.15,
            follower_kd_rads_per_m: 0.3,
            follower_tau_s: 0.2,
            ..ControlGains::default()
        };
        let mut h = FollowerLaw::new(&g, 0.1);
        // A constant error gives exactly k_p e (no derivative kick at the first sample).
        assert!((h.tilt(&g, Vec2::new(1.0, 0.0), Vec2::zeros(), None)[0] - 0.15).abs() < 1e-12);
        assert!((h.tilt(&g, Vec2::new(1.0, 0.0), Vec2::zeros(), None)[0] - 0.15).abs() < 1e-12);
        // A step adds k_d/τ on its first sample, then decays geometrically by e^{−T/τ}.
        let u1 = h.tilt(&g, Vec2::new(1.05, 0.0), Vec2::zeros(), None)[0];
        let u2 = h.tilt(&g, Vec2::new(1.05, 0.0), Vec2::zeros(), None)[0];
        let a = libm::exp(-0.1 / 0.2);
        assert!((u1 - (0.15 * 1.05 + 0.3 * 0.05 / 0.2)).abs() < 1e-12, "{u1}");
        assert!((u2 - (0.15 * 1.05 + 0.3 * 0.05 * a / 0.2)).abs() < 1e-12, "{u2}");
        // and the command is clamped to the tilt bound
        assert_eq!(h.tilt(&g, Vec2::new(9.0, -9.0), Vec2::zeros(), None), Vec2::new(0.25, -0.25));
    }

    #[test]
    fn giving_way_keeps_the_push_away_whole_and_the_rest_in_what_room_is_left() {
        let max = 0.25;
        let away = Vec2::new(-1.0, -1.0) / libm::sqrt(2.0);
        // A command braking diagonally at 0.4 rad with 0.5 rad of sideways pull: clamping each
        // axis gives (0.071, -0.25) (the sideways pull's x and the brake's y), braking 0.13 rad
        // along `away`; giving way brakes at the box's corner, 0.354 rad, with no room left.
        let beside = Vec2::new(1.0, -1.0) / libm::sqrt(2.0);
        let u = away * 0.4 + beside * 0.5;
        let boxed = clamp_tilt(u, max);
        let given = clamp_giving_way(u, max, Some(away));
        assert!(boxed.dot(&away) < 0.14, "{boxed:?}");
        assert!((given - Vec2::new(-0.25, -0.25)).norm() < 1e-12, "{given:?}");
        // Inside the box nothing changes; without `away`, or pointing towards the vehicle, it is
        // the box clamp.
        for small in [Vec2::new(0.1, -0.05), Vec2::new(-0.1, -0.05)] {
            assert!((clamp_giving_way(small, max, Some(away)) - small).norm() < 1e-15, "{small:?}");
        }
        assert_eq!(clamp_giving_way(u, max, None), boxed);
        assert_eq!(clamp_giving_way(-away * 0.5, max, Some(away)), clamp_tilt(-away * 0.5, max));
        // Along an axis, the rest fills the room left on the other one.
        let given = clamp_giving_way(Vec2::new(-0.6, 0.4), max, Some(Vec2::new(-1.0, 0.0)));
        assert_eq!(given, Vec2::new(-0.25, 0.25));
    }

    #[test]
    fn a_re_attachment_ramp_goes_round_the_new_leader() {
        // The new leader 2.6 m behind and 2.1 m to the left of the follower (heading 0, so the
        // heading frame is the world's), its slot 6 m straight behind it: the straight ramp
        // would pass 1.5 m from the leader's centre; it keeps the 3.34 m it starts at instead.
        // The edge is rebuilt every tick, as the onboard computer does.
        let edge = |rel: Vec2| FormationTerm { rel_meas_m: rel, range_m: 6.0, los_rad: 0.0, weight: 1.0 };
        let start = libm::hypot(2.6, 2.1);
        let mut ramp = ramp_slot(&mut edge(Vec2::new(-2.6, 2.1)), None, true, 0.0, 0.04);
        let mut closest = f64::INFINITY;
        let mut ticks = 0;
        while let Some(r) = ramp {
            closest = closest.min(libm::hypot(r.offset_m[0], r.offset_m[1]));
            ramp = ramp_slot(&mut edge(Vec2::new(-2.6, 2.1)), ramp, false, 0.0, 0.04);
            ticks += 1;
            assert!(ticks < 2000, "the ramp must reach the slot");
        }
        assert!(closest >= start - 1e-9, "closest {closest}, started at {start}");
        assert!(f64::from(ticks) > (6.0 + 2.6) / 0.04, "round, not straight: {ticks} ticks");
        // Straight behind, 3 m to 6 m: the straight ramp, untouched (0.04 m a tick).
        let mut ramp = ramp_slot(&mut edge(Vec2::new(3.0, 0.0)), None, true, 0.0, 0.04);
        let mut last = 3.0;
        while let Some(r) = ramp {
            assert!((r.offset_m[0] - last - 0.04).abs() < 1e-9 && r.offset_m[1] == 0.0, "{r:?}");
            last = r.offset_m[0];
            ramp = ramp_slot(&mut edge(Vec2::new(3.0, 0.0)), ramp, false, 0.0, 0.04);
        }
        assert!((last - 6.0).abs() < 0.041, "{last}");
    }

    #[test]
    fn alpha_beta_gains_follow_kalata_and_track_a_ramp_without_lag() {
        // λ = 0.4 · 0.01 / 0.1 = 0.04, r = √(0.0016 + 0.32) = 0.567098:
        // α = −(0.3216 − 4.04 r)/8 = 0.246184, β = (0.1616 − 0.04 r)/4 = 0.034729.
        let (a, b) = alpha_beta_gains(0.4, 0.1, 0.1);
        assert!((a - 0.246184).abs() < 1e-6 && (b - 0.034729).abs() < 1e-6, "{a} {b}");
        assert_eq!(alpha_beta_gains(0.4, 0.0, 0.1), (1.0, 0.0));
        let mut t = AlphaBeta::new((a, b), 0.1);
        let mut out = Vec2::zeros();
        for k in 0..400 {
            out = t.update(Vec2::new(3.0 + 0.05 * k as f64, -1.0));
        }
        assert!((out[0] - (3.0 + 0.05 * 399.0)).abs() < 1e-9, "{out:?}");
        assert!((out[1] + 1.0).abs() < 1e-12);
    }

    #[test]
    fn heading_hold_freezes_below_the_speed_floor() {
        let mut h = HeadingHold::new(0.5);
        assert_eq!(h.update(0.1, 2.0, 0.2), 0.5);
        assert_eq!(h.update(0.3, 2.0, 0.2), 2.0);
        assert_eq!(h.update(0.0, -1.0, 0.2), 2.0);
    }

    #[test]
    fn at_hover_on_target_the_controller_commands_hover_thrust_evenly() {
        let p = PlantParams::default();
        let g = ControlGains::default();
        let mut fc = FlightControl::new(0.1);
        let m = OwnMeasurement { pos_m: [0.0, 0.0, -5.0], ..OwnMeasurement::default() };
        let f = fc.forces(&p, &g, &m, -5.0, Vec2::new(0.0, 0.0));
        for fi in f {
            assert!((fi - p.hover_thrust_n() / 4.0).abs() < 1e-12, "{f:?}");
        }
    }
}
