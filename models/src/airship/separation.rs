//! Separation with a braking margin ([DEPARTURE], docs/model.md "Separation"): the distance at
//! which a follower starts to keep clear of a sensed vehicle grows with the speed at which it
//! closes on it, by the distance it needs to stop at the tilt limit.
//!
//! [`with_separation`](crate::airship::control::with_separation) keeps a follower `d_s` from every vehicle it senses. A fixed `d_s` is
//! right for one closing speed only: it was sized for the 0.3–0.4 m/s measured at contact
//! without it. A follower chasing a leader that surges forward (a float on a +x leg) closes on
//! the vehicle ahead of that leader at 0.6–0.8 m/s, while that vehicle may be braking itself. The
//! keep distance therefore grows by this vehicle's stopping distance less the other's, at the
//! deceleration `a` the tilt limit gives: the safe longitudinal distance of Shalev-Shwartz,
//! Shammah & Shashua's responsibility-sensitive safety (2017), with its response time: until its
//! tilt has turned (the attitude loop's delay time, [`attitude_delay_s`]) a vehicle keeps closing
//! at its share of the closing speed (issue 16, seventh pass; before, the fixed `d_s` alone stood
//! for the attitude loop's lag). The other's velocity is this vehicle's
//! own (eq. (9)) plus the relative velocity of an α–β tracker per sensed vehicle (its own
//! proximity measurements, not anyone's packets), with the gains of the followed-vehicle
//! trackers.

#[cfg(test)]
use crate::airship::control::with_separation;
use crate::airship::control::{AlphaBeta, yield_to};
use crate::airship::params::{ControlGains, PlantParams};
use crate::geom::Vec2;

/// The trackers of every sensed vehicle and the braking acceleration.
#[derive(Clone, Debug)]
pub struct Separation {
    gains: (f64, f64),
    period_s: f64,
    brake_mps2: f64,
    /// The response time ρ of responsibility-sensitive safety, s: how long the vehicle keeps
    /// closing before its tilt has turned ([`attitude_delay_s`]); 0 without it.
    response_s: f64,
    /// One tracker per sensed vehicle, by vehicle index (kept sorted).
    tracks: Vec<(u32, AlphaBeta)>,
    /// The direction of the net push of the last [`apply`](Separation::apply), if any.
    away: Option<Vec2>,
    /// Whether [`away`](Separation::away) gives it (`control.separation_gives_way`).
    gives_way: bool,
    /// Whether the last [`apply`](Separation::apply) kept clear of any vehicle.
    pushing: bool,
}

impl Separation {
    /// Trackers with gains `gains` at `period_s`; `brake_mps2` the deceleration the follower can
    /// give (hover thrust × sin of the tilt limit over the mass); 0 gives the fixed `d_s`.
    pub fn new(gains: (f64, f64), period_s: f64, brake_mps2: f64) -> Separation {
        Separation {
            gains,
            period_s,
            brake_mps2,
            response_s: 0.0,
            tracks: Vec::new(),
            away: None,
            gives_way: false,
            pushing: false,
        }
    }

    /// A vehicle's separation: the braking deceleration its tilt limit gives on its plant, `(M g
    /// − F_B) sin γ_max / M`, and the response time of its attitude loop ([`attitude_delay_s`],
    /// the larger of the pitch and roll inertias).
    pub fn for_plant(gains: (f64, f64), period_s: f64, p: &PlantParams, g: &ControlGains) -> Separation {
        let brake_mps2 = p.hover_thrust_n() * libm::sin(g.tilt_rad_max) / p.mass_kg;
        let inertia = p.inertia_pitch_kgm2.max(p.inertia_roll_kgm2);
        let mut s = Separation::new(gains, period_s, brake_mps2).with_response(attitude_delay_s(
            g.attitude_kp_nm_per_rad,
            g.attitude_kd_nms_per_rad,
            inertia,
        ));
        s.gives_way = g.separation_gives_way;
        s
    }

    /// The same, with the response time `response_s` (issue 16, seventh pass): a vehicle
    /// closing at `v_c` keeps clear from `v_c · response_s` farther.
    pub fn with_response(mut self, response_s: f64) -> Separation {
        self.response_s = response_s;
        self
    }

    /// The direction of the last [`apply`](Separation::apply)'s net push away from the vehicles
    /// too close (unit), for the tilt clamp to give it priority
    /// ([`clamp_giving_way`](crate::airship::control::clamp_giving_way)); None when there was
    /// none, when the pushes mostly cancel, or without `control.separation_gives_way`.
    pub fn away(&self) -> Option<Vec2> {
        self.away.filter(|_| self.gives_way)
    }

    /// Whether the last [`apply`](Separation::apply) kept clear of any vehicle (one was within
    /// its keep distance).
    pub fn pushing(&self) -> bool {
        self.pushing
    }

    /// Eq. (2)'s error `e` and the plan's trim kept clear of every sensed vehicle `(index,
    /// relative position)`: each one counts as `d_s + (v² − w²) / (2 a)` away from being too
    /// close (0 if negative), v this vehicle's speed towards it (`own_velocity_mps`, the eq. (9)
    /// estimate, 0 when moving away), w the other's speed away from this one (its tracked
    /// relative velocity added, 0 when coming back): this vehicle's stopping distance less the
    /// other's, were the other to brake as hard. Within that distance `e`
    /// changes as [`with_separation`](crate::airship::control::with_separation) says, and the trim (the cruise tilt of the plan, which
    /// would otherwise keep flying the follower on at cruise speed) loses its part towards the
    /// vehicle. Tracks of vehicles no longer sensed are dropped;
    /// `separation_m` = 0 turns it off.
    pub fn apply(
        &mut self,
        e: Vec2,
        trim_rad: Vec2,
        own_velocity_mps: Vec2,
        sensed: impl Iterator<Item = (u32, Vec2, f64)>,
        separation_m: f64,
    ) -> (Vec2, Vec2) {
        self.away = None;
        self.pushing = false;
        if separation_m <= 0.0 {
            return (e, trim_rad);
        }
        let mut trim = trim_rad;
        let mut kept = Vec::with_capacity(self.tracks.len());
        let mut e = e;
        let mut squeeze = Squeeze::default();
        for (vehicle, rel_m, dz_m) in sensed {
            let mut t = match self.tracks.binary_search_by_key(&vehicle, |(v, _)| *v) {
                Ok(i) => self.tracks[i].1,
                Err(_) => AlphaBeta::new(self.gains, self.period_s),
            };
            let p = t.update(rel_m);
            let d = libm::hypot(p[0], p[1]);
            // The horizontal share of the push: whole while the other is more beside than above
            // or below, fading to zero straight above or below it (`d / |dz|` past 45° of
            // elevation). Such a vehicle is passed over or under: the horizontal direction to
            // it turns round as it passes, and a push of full length turning round with it
            // kicked the follower, through the law's derivative, into its neighbour.
            let dz = libm::fabs(dz_m);
            let share = if dz > d { d / dz } else { 1.0 };
            // Its own stopping distance less the other's, if the other braked as hard (the
            // safe distance of responsibility-sensitive safety): v_own² − v_other², their speeds
            // along the line between them (towards the other, away from this one). A vehicle
            // closing from behind (v_own ≤ 0) does not push this one on into the one ahead.
            let w = t.velocity_mps();
            let margin = if d > 1e-9 && self.brake_mps2 > 0.0 && on_collision_course(p, w, separation_m) {
                let u = p / d;
                let v_own = own_velocity_mps.dot(&u).max(0.0);
                let v_other = (own_velocity_mps + w).dot(&u).max(0.0);
                // The response time: until its tilt has turned, the vehicle keeps closing at its
                // own share of the rate the two close now (their tracked relative velocity along
                // the line, at most its own speed towards the other), the term
                // responsibility-sensitive safety adds before braking starts. A vehicle closed
                // on from behind has no share: it is not pushed on into the one ahead.
                let closing = (-w.dot(&u)).max(0.0).min(v_own);
                closing * self.response_s
                    + (v_own * v_own - v_other * v_other).max(0.0) / (2.0 * self.brake_mps2)
            } else {
                0.0
            };
            let keep_m = separation_m + margin;
            // The tracked position, as eq. (2)'s own terms use: the raw one's noise, through
            // the law's derivative term, made the tilt chatter at the limit.
            // [`with_separation`](crate::airship::control::with_separation) for each vehicle too close, its pushes summed after them all:
            // applied one at a time, a later vehicle's "no part towards it" took the earlier
            // one's push away again (a vehicle squeezed between two was pushed into the first).
            // The plan's trim must not fly it into the vehicle either: its part towards it goes.
            //
            // A vehicle steeply above or below (`share` < 1) takes `share`² of that part of e
            // and of the trim and pushes with `share` of its shortfall: both fade to nothing
            // straight above or below, instead of turning round at full length as it passes
            // over (issue 16, sixth pass). In one layer, and beside, the rule is unchanged.
            if d < keep_m && d > 1e-9 {
                let u = p / d;
                let shortfall = keep_m - d;
                if share < 1.0 {
                    let s2 = share * share;
                    e += s2 * (yield_to(e, u, shortfall) - e);
                    trim -= s2 * trim.dot(&u).max(0.0) * u;
                } else {
                    e = yield_to(e, u, shortfall);
                    trim -= trim.dot(&u).max(0.0) * u;
                }
                squeeze.add(p, w, shortfall * share);
            }
            kept.push((vehicle, t));
        }
        kept.sort_by_key(|(v, _)| *v);
        self.tracks = kept;
        // Only a push that is more than half left after the pushes cancel has a direction to
        // give way along; a squeezed vehicle steps aside (`sidestep`) instead.
        let net = libm::hypot(squeeze.net[0], squeeze.net[1]);
        self.away = (net > 1e-9 && 2.0 * net >= squeeze.total).then(|| squeeze.net / net);
        self.pushing = squeeze.total > 0.0;
        (e + squeeze.net + squeeze.sidestep(own_velocity_mps), trim)
    }
}

/// The delay time of the closed attitude loop, s: the time its step response takes to reach
/// half its final value, `(1 + 0.7 ζ) / ω_n` for a second-order loop (Ogata, *Modern Control
/// Engineering*, the delay time of an underdamped step response), with `ω_n = √(K_pa / J)` and
/// `ζ = K_da / (2 √(K_pa J))` from the attitude PD law of docs/model-reference.md §1.3 and the
/// larger of the pitch and roll inertias. A tilt at its limit towards a vehicle has turned
/// through zero about that long after the command reversed: 0.51 s with the defaults.
pub fn attitude_delay_s(kp_nm_per_rad: f64, kd_nms_per_rad: f64, inertia_kgm2: f64) -> f64 {
    if kp_nm_per_rad <= 0.0 || inertia_kgm2 <= 0.0 {
        return 0.0;
    }
    let wn = libm::sqrt(kp_nm_per_rad / inertia_kgm2);
    let zeta = kd_nms_per_rad / (2.0 * libm::sqrt(kp_nm_per_rad * inertia_kgm2));
    (1.0 + 0.7 * zeta.min(1.0)) / wn
}

/// The pushes of the vehicles too close, summed to see whether they cancel: a vehicle pushed
/// from behind into the one ahead (a string compressing behind a vehicle that stopped, or a
/// faulty one closing from behind) is kept where it is by two equal and opposite pushes while
/// both close on it, the local minimum of a potential field (Koren & Borenstein 1991). The
/// part of the pushes that cancels goes sideways instead: out of the line, away from the side
/// the closest pusher already moves to (van den Berg, Lin & Manocha's reciprocal velocity
/// obstacles, 2008, pass on the side the relative velocity favours: two neighbours then do not
/// step aside together), else to the side with more room (away from the pushing vehicles' mean
/// position across it), else to the right of this vehicle's course, as the rules of the air turn
/// an overtaken or head-on aircraft (ICAO Annex 2, 3.2.2).
#[derive(Clone, Copy, Debug, Default)]
struct Squeeze {
    /// Σ of the pushes, shortfall × (away from the vehicle), m.
    net: Vec2,
    /// Σ of their lengths, m.
    total: f64,
    /// The direction to the vehicle with the largest shortfall, its tracked relative velocity,
    /// and that shortfall.
    main: Option<(Vec2, Vec2, f64)>,
    /// Σ of the relative positions of the pushing vehicles, m.
    at: Vec2,
}

impl Squeeze {
    fn add(&mut self, p: Vec2, w: Vec2, shortfall_m: f64) {
        let u = p / libm::hypot(p[0], p[1]);
        self.net -= shortfall_m * u;
        self.total += shortfall_m;
        self.at += p;
        if self.main.is_none_or(|(_, _, s)| shortfall_m > s) {
            self.main = Some((u, w, shortfall_m));
        }
    }

    /// The sideways step: the pushes' cancelled part, half of Σ|push| − |Σ push| (the
    /// shortfall itself when two equal pushes oppose), across the line to the closest one.
    fn sidestep(&self, own_velocity_mps: Vec2) -> Vec2 {
        let Some((u, w, _)) = self.main else {
            return Vec2::zeros();
        };
        let cancelled = (self.total - libm::hypot(self.net[0], self.net[1])) / 2.0;
        if cancelled <= 1e-9 {
            return Vec2::zeros();
        }
        // Across the line: away from the side the closest one is already moving to (as a
        // reciprocal velocity obstacle picks the side the relative motion favours, so that two
        // neighbours do not step the same way), else away from the pushers, else right.
        let n = Vec2::new(-u[1], u[0]);
        let (drift, lateral) = (w.dot(&n), self.at.dot(&n));
        let side = if libm::fabs(drift) > 0.05 {
            -drift.signum()
        } else if libm::fabs(lateral) > 0.05 {
            -lateral.signum()
        } else {
            let right = Vec2::new(own_velocity_mps[1], -own_velocity_mps[0]);
            if right.dot(&n) >= 0.0 { 1.0 } else { -1.0 }
        };
        n * (side * cancelled)
    }
}

/// Whether a vehicle at relative position `p` moving at relative velocity `w` will pass closer
/// than `within_m` if nothing changes: the closest point of approach of the straight-line
/// relative motion (the CPA test of collision-avoidance systems). A vehicle that will pass
/// beside at more than `d_s` gets no margin: two formations crossing at 3 m swerved for each
/// other, and every swerve was a heading change that DNFD's Definition 1 read as a fault
/// (12 of 40 case A Markov runs named a healthy vehicle).
fn on_collision_course(p: Vec2, w: Vec2, within_m: f64) -> bool {
    let ww = w.dot(&w);
    if ww <= 1e-12 {
        return false;
    }
    let t = -p.dot(&w) / ww;
    if t <= 0.0 {
        return false;
    }
    let miss = p + w * t;
    libm::hypot(miss[0], miss[1]) < within_m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closing_vehicle_is_kept_clear_from_farther_away() {
        // Two followers at 2.5 m from a vehicle ahead (beyond d_s = 2.25 m): one holding its
        // distance, one closing at 0.6 m/s. Only the closing one is pushed back, and its error
        // loses its part towards the vehicle.
        let e = Vec2::new(1.0, 0.0);
        let mut still = Separation::new((0.246, 0.0347), 0.1, 0.36);
        let mut closing = Separation::new((0.246, 0.0347), 0.1, 0.36);
        let (mut e_still, mut e_closing) = (e, e);
        for k in 0..40 {
            e_still = still
                .apply(
                    e,
                    Vec2::zeros(),
                    Vec2::new(0.8, 0.0),
                    std::iter::once((3, Vec2::new(2.5, 0.0), 0.0)),
                    2.25,
                )
                .0;
            let d = 2.5 + 0.6 * 0.1 * (40 - k) as f64;
            e_closing = closing
                .apply(
                    e,
                    Vec2::zeros(),
                    Vec2::new(0.8, 0.0),
                    std::iter::once((3, Vec2::new(d, 0.0), 0.0)),
                    2.25,
                )
                .0;
        }
        assert_eq!(e_still, e, "a vehicle at 2.5 m that does not close changes nothing");
        assert!(e_closing[0] < 0.0, "closing at 0.6 m/s from 2.5 m must push back: {e_closing:?}");
        // The same closing speed, made by the other vehicle (this one at rest): no margin.
        let mut rammed = Separation::new((0.246, 0.0347), 0.1, 0.36);
        let mut e_rammed = e;
        for k in 0..40 {
            let d = 2.5 + 0.6 * 0.1 * (40 - k) as f64;
            e_rammed = rammed
                .apply(e, Vec2::zeros(), Vec2::zeros(), std::iter::once((3, Vec2::new(d, 0.0), 0.0)), 2.25)
                .0;
        }
        assert_eq!(e_rammed, e, "braking is the share of the vehicle that closes");
        // Passing beside at 3 m, however fast: no margin.
        let mut passing = Separation::new((0.246, 0.0347), 0.1, 0.36);
        let mut e_passing = e;
        for k in 0..40 {
            let x = 2.0 + 0.06 * (40 - k) as f64;
            e_passing = passing
                .apply(
                    e,
                    Vec2::zeros(),
                    Vec2::new(0.8, 0.0),
                    std::iter::once((3, Vec2::new(x, 3.0), 0.0)),
                    2.25,
                )
                .0;
        }
        assert_eq!(e_passing, e, "a vehicle that will pass at 3 m is no conflict");
    }

    #[test]
    fn it_says_whether_it_kept_clear_of_anybody() {
        // The velocity damping of a follower is off while it keeps clear of a vehicle
        // (onboard.rs): `pushing` says so, for the last `apply` only.
        let mut s = Separation::new((0.246, 0.0347), 0.1, 0.0);
        let far = [(3, Vec2::new(0.0, 3.0), 0.0)];
        s.apply(Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), far.into_iter(), 2.25);
        assert!(!s.pushing(), "3 m away is beyond d_s = 2.25 m");
        // A fresh track starts at its first measurement (the tracker would smooth a jump).
        let mut s = Separation::new((0.246, 0.0347), 0.1, 0.0);
        let near = [(3, Vec2::new(0.0, 2.0), 0.0)];
        s.apply(Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), near.into_iter(), 2.25);
        assert!(s.pushing(), "2 m away is within it");
        s.apply(Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), std::iter::empty(), 2.25);
        assert!(!s.pushing(), "nobody sensed");
        s.apply(Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), near.into_iter(), 0.0);
        assert!(!s.pushing(), "separation off");
    }

    #[test]
    fn a_vehicle_squeezed_between_two_steps_aside_and_one_pushed_from_one_side_does_not() {
        // On a +y course, 1.7 m behind one vehicle and 1.6 m ahead of another: the two pushes
        // nearly cancel along y, and the cancelled part goes sideways, to the right (+x).
        let mut s = Separation::new((0.246, 0.0347), 0.1, 0.0);
        let both = [(3, Vec2::new(0.0, 1.7), 0.0), (5, Vec2::new(0.0, -1.6), 0.0)];
        let (e, _) = s.apply(Vec2::zeros(), Vec2::zeros(), Vec2::new(0.0, 0.8), both.into_iter(), 2.25);
        assert!((e[1] - (0.65 - 0.55)).abs() < 1e-12, "along the line, the net push: {e:?}");
        assert!((e[0] - 0.55).abs() < 1e-12, "sideways, the cancelled part, to the right: {e:?}");
        // Pushers that sit left of the line send it right; right of it, left.
        let mut s = Separation::new((0.246, 0.0347), 0.1, 0.0);
        let right = [(3, Vec2::new(0.5, 1.7), 0.0), (5, Vec2::new(0.5, -1.6), 0.0)];
        let (e, _) = s.apply(Vec2::zeros(), Vec2::zeros(), Vec2::new(0.0, 0.8), right.into_iter(), 2.25);
        assert!(e[0] < -0.3, "away from the pushers' side: {e:?}");
        // One vehicle only, or two on the same side: nothing cancels, no sidestep.
        let mut s = Separation::new((0.246, 0.0347), 0.1, 0.0);
        let one = [(3, Vec2::new(0.0, 1.7), 0.0)];
        let (e, _) = s.apply(Vec2::zeros(), Vec2::zeros(), Vec2::new(0.0, 0.8), one.into_iter(), 2.25);
        assert_eq!(e, Vec2::new(0.0, -(2.25 - 1.7)));
    }

    #[test]
    fn a_vehicle_passing_overhead_pushes_less_the_steeper_it_is_and_not_at_all_straight_above() {
        // A vehicle 1.45 m above passes over this one along +x (the floating vehicle of issue
        // 16's sixth pass): the push's length fades with d / |dz| once it is steeper than 45°,
        // so it goes through zero as it passes instead of turning round at full length.
        let push = |x: f64, dz: f64| {
            let mut s = Separation::new((0.246, 0.0347), 0.1, 0.0);
            s.apply(
                Vec2::zeros(),
                Vec2::zeros(),
                Vec2::zeros(),
                std::iter::once((3, Vec2::new(x, 0.0), dz)),
                2.25,
            )
            .0
        };
        for x in [-1.0, -0.5, -0.1, 0.1, 0.5, 1.0] {
            let p = push(x, 1.45);
            let full = 2.25 - libm::fabs(x);
            assert!((p[0] + x.signum() * full * libm::fabs(x) / 1.45).abs() < 1e-12, "x {x}: {p:?}");
        }
        assert!(libm::fabs(push(0.05, 1.45)[0]) < 0.08, "almost straight above, almost no push");
        // Beside (45° or flatter), or in its layer: the plane rule exactly.
        assert_eq!(push(1.6, 1.45), push(1.6, 0.0));
        assert_eq!(push(1.6, 0.0), Vec2::new(-(2.25 - 1.6), 0.0));
    }

    #[test]
    fn the_attitude_delay_is_the_second_order_delay_time_of_the_default_loop() {
        // K_pa = 2 N·m/rad, K_da = 0.8 N·m·s/rad, J = 0.28 kg·m²: ω_n = 2.673 rad/s, ζ = 0.5345.
        let t = attitude_delay_s(2.0, 0.8, 0.28);
        assert!(
            (t - (1.0 + 0.7 * 0.8 / (2.0 * (2.0f64 * 0.28).sqrt())) / (2.0f64 / 0.28).sqrt()).abs() < 1e-12
        );
        assert!((t - 0.514).abs() < 1e-3, "{t}");
        assert_eq!(attitude_delay_s(0.0, 0.8, 0.28), 0.0);
    }

    #[test]
    fn a_vehicle_closing_keeps_clear_from_its_response_distance_farther_and_a_steady_one_does_not() {
        // A vehicle at rest 2.5 m ahead, this one coming at `own` m/s with `closing` m/s of
        // relative speed (the other moving off at own − closing): with a response time of
        // 0.5 s the keep distance grows by 0.5 × min(closing, own) besides the braking margin.
        let run = |response_s: f64, own: f64, closing: f64| {
            let mut s = Separation::new((0.246, 0.0347), 0.1, 10.0).with_response(response_s);
            let mut e = Vec2::zeros();
            for k in 0..60 {
                let d = 2.5 + closing * 0.1 * f64::from(60 - k);
                let sensed = std::iter::once((3, Vec2::new(d, 0.0), 0.0));
                e = s.apply(Vec2::zeros(), Vec2::zeros(), Vec2::new(own, 0.0), sensed, 2.25).0;
            }
            e
        };
        // A braking deceleration of 10 m/s² makes the braking margin negligible (≤ 0.03 m).
        assert_eq!(run(0.0, 0.7, 0.7), Vec2::zeros(), "without a response time, nothing at 2.5 m");
        let pushed = run(0.5, 0.7, 0.7);
        assert!(pushed[0] < -0.02, "closing at 0.7 m/s: pushed back at 2.5 m (the tracker lags): {pushed:?}");
        assert_eq!(run(0.5, 0.8, 0.0), Vec2::zeros(), "a vehicle holding its distance changes nothing");
        assert_eq!(run(0.5, 0.0, 0.7), Vec2::zeros(), "closed on by the other, this one has no share");
    }

    #[test]
    fn without_braking_it_is_the_fixed_distance_rule() {
        let e = Vec2::new(0.5, 0.2);
        let mut s = Separation::new((0.246, 0.0347), 0.1, 0.0);
        let r = Vec2::new(1.8, 0.3);
        // The first measurement starts the track where it is.
        let (e2, _) = s.apply(e, Vec2::zeros(), Vec2::zeros(), std::iter::once((2, r, 0.0)), 2.25);
        assert_eq!(e2, with_separation(e, std::iter::once(r), 2.25));
    }

    #[test]
    fn the_trim_loses_its_part_towards_a_vehicle_too_close_only() {
        let trim = Vec2::new(0.2, 0.05);
        let mut s = Separation::new((0.246, 0.0347), 0.1, 0.36);
        let (_, near) =
            s.apply(Vec2::zeros(), trim, Vec2::zeros(), std::iter::once((2, Vec2::new(2.0, 0.0), 0.0)), 2.25);
        assert_eq!(near, Vec2::new(0.0, 0.05), "the part towards the vehicle ahead goes, the rest stays");
        let mut s = Separation::new((0.246, 0.0347), 0.1, 0.36);
        let (_, far) =
            s.apply(Vec2::zeros(), trim, Vec2::zeros(), std::iter::once((2, Vec2::new(3.0, 0.0), 0.0)), 2.25);
        assert_eq!(far, trim);
        let mut s = Separation::new((0.246, 0.0347), 0.1, 0.36);
        let (_, behind) = s.apply(
            Vec2::zeros(),
            trim,
            Vec2::zeros(),
            std::iter::once((2, Vec2::new(-2.0, 0.0), 0.0)),
            2.25,
        );
        assert_eq!(behind, trim, "a vehicle behind takes nothing from a forward trim");
    }
}
