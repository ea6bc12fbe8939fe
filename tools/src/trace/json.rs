//! The frequent JSON messages (`/airship/{id}/state`, `/airship/{id}/detector`, `/tf`, `/scene`)
//! written by hand: the same JSON values serde gives for the structures of `foxglove.rs`, without
//! its key escaping and shortest-float search (a third of the JSON time of a case B trace; for
//! `/scene`, 17.7 MB of JSON in case B, 6 % of a traced run's time through serde,
//! docs/benchmarks.md, "Traces").
//!
//! Numbers: a value rounded to `1 / 10^k` (`foxglove.rs`, [`super::foxglove::round_to`]) is
//! written as its integer count of steps with the decimal point put in (`123.4567`, trailing
//! zeros dropped), which parses to the same f64: both the text and the value are the nearest
//! double to the same rational `n / 10^k`. A value that is not such a multiple goes through
//! serde_json unchanged; a value that is not finite is `null`, as serde_json writes it.

use serde::Serialize;

use super::foxglove::{
    AirshipState, Color, Cylinder, DEGREE_DECIMALS, DetectorState, Entity, FrameTransforms, LENGTH_DECIMALS,
    Line, Pose, Quat, RESIDUAL_DECIMALS, SceneUpdate, Sphere, Stamp, Text, UNIT_DECIMALS, Vec3,
};

/// A message the writer formats by hand.
pub trait HandJson {
    /// Appends the message's JSON to `out`.
    fn write_json(&self, out: &mut Vec<u8>);
}

/// "00" to "99".
const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// Writes `n` in decimal at the end of `digits`, two digits a step; returns where it starts
/// (the bytes before are left as they were).
fn decimal(digits: &mut [u8; 24], mut n: u64) -> usize {
    let mut at = digits.len();
    while n >= 100 {
        let k = (n % 100) as usize * 2;
        n /= 100;
        at -= 2;
        digits[at..at + 2].copy_from_slice(&PAIRS[k..k + 2]);
    }
    if n >= 10 {
        let k = n as usize * 2;
        at -= 2;
        digits[at..at + 2].copy_from_slice(&PAIRS[k..k + 2]);
    } else {
        at -= 1;
        digits[at] = b'0' + n as u8;
    }
    at
}

/// Appends `n` in decimal.
fn uint(out: &mut Vec<u8>, n: u64) {
    let mut digits = [0u8; 24];
    let at = decimal(&mut digits, n);
    out.extend_from_slice(&digits[at..]);
}

/// Powers of ten up to the largest step count used.
const TENS: [f64; 8] = [1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7];

/// Appends `x`, a multiple of `10^-decimals` if rounded by `foxglove.rs` (module docs).
fn num(out: &mut Vec<u8>, x: f64, decimals: usize) {
    let scale = TENS[decimals];
    let steps = libm::round(x * scale);
    if !x.is_finite() || steps.abs() >= 9.0e15 || steps / scale != x {
        // serde_json writes what it always did (null when not finite).
        let _ = serde_json::to_writer(&mut *out, &x);
        return;
    }
    if steps < 0.0 || (steps == 0.0 && x.is_sign_negative()) {
        out.push(b'-');
    }
    // The step count's digits, zero-padded to one more than `decimals`; the point goes before
    // the last `decimals`, and trailing zeros after it go, down to one.
    let mut digits = [b'0'; 24];
    let start = decimal(&mut digits, steps.abs() as u64).min(digits.len() - decimals - 1);
    let point = digits.len() - decimals;
    let mut end = digits.len();
    while end > point + 1 && digits[end - 1] == b'0' {
        end -= 1;
    }
    out.extend_from_slice(&digits[start..point]);
    out.push(b'.');
    out.extend_from_slice(&digits[point..end]);
}

fn stamp(out: &mut Vec<u8>, s: &Stamp) {
    out.extend_from_slice(b"{\"sec\":");
    uint(out, s.sec);
    out.extend_from_slice(b",\"nsec\":");
    uint(out, s.nsec);
    out.push(b'}');
}

/// Appends a string as serde_json does: quoted as it is when no byte needs escaping (printable
/// ASCII other than `"` and `\`, as frame names, ids and statuses are), else through serde_json.
fn text(out: &mut Vec<u8>, s: &str) {
    if s.bytes().all(|b| (b' '..=b'~').contains(&b) && b != b'"' && b != b'\\') {
        out.push(b'"');
        out.extend_from_slice(s.as_bytes());
        out.push(b'"');
    } else {
        let _ = s.serialize(&mut serde_json::Serializer::new(&mut *out));
    }
}

fn bool(out: &mut Vec<u8>, b: bool) {
    out.extend_from_slice(if b { b"true" } else { b"false" });
}

/// Appends each `(key bytes, number, decimals)`: the key (with its comma and colon), then the
/// number.
fn numbers(out: &mut Vec<u8>, fields: &[(&[u8], f64, usize)]) {
    for &(key, x, d) in fields {
        out.extend_from_slice(key);
        num(out, x, d);
    }
}

/// Appends `key` and `x` when there is an `x`.
fn some_num(out: &mut Vec<u8>, key: &[u8], x: Option<f64>, decimals: usize) {
    if let Some(x) = x {
        out.extend_from_slice(key);
        num(out, x, decimals);
    }
}

/// Appends `key` and `n` when there is an `n`.
fn some_uint(out: &mut Vec<u8>, key: &[u8], n: Option<u64>) {
    if let Some(n) = n {
        out.extend_from_slice(key);
        uint(out, n);
    }
}

/// Appends `key` and `b` when there is a `b`.
fn some_bool(out: &mut Vec<u8>, key: &[u8], b: Option<bool>) {
    if let Some(b) = b {
        out.extend_from_slice(key);
        bool(out, b);
    }
}

impl HandJson for AirshipState<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(b"{\"timestamp\":");
        stamp(out, &self.timestamp);
        numbers(
            out,
            &[
                (b",\"x_m\":", self.x_m, LENGTH_DECIMALS),
                (b",\"y_m\":", self.y_m, LENGTH_DECIMALS),
                (b",\"altitude_m\":", self.altitude_m, LENGTH_DECIMALS),
                (b",\"speed_mps\":", self.speed_mps, LENGTH_DECIMALS),
                (b",\"yaw_deg\":", self.yaw_deg, DEGREE_DECIMALS),
                (b",\"pitch_deg\":", self.pitch_deg, DEGREE_DECIMALS),
                (b",\"roll_deg\":", self.roll_deg, DEGREE_DECIMALS),
            ],
        );
        out.extend_from_slice(b",\"status\":");
        text(out, self.status);
        out.push(b'}');
    }
}

impl HandJson for DetectorState {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(b"{\"timestamp\":");
        stamp(out, &self.timestamp);
        some_num(out, b",\"dafd_residual_m\":", self.dafd_residual_m, RESIDUAL_DECIMALS);
        some_num(out, b",\"dafd_threshold_m\":", self.dafd_threshold_m, RESIDUAL_DECIMALS);
        some_uint(out, b",\"own_inside\":", self.own_inside);
        some_uint(out, b",\"own_samples\":", self.own_samples);
        some_uint(out, b",\"own_ns\":", self.own_ns);
        some_num(out, b",\"own_nu_deg\":", self.own_nu_deg, DEGREE_DECIMALS);
        some_bool(out, b",\"own_changed\":", self.own_changed);
        some_uint(out, b",\"k_inside\":", self.k_inside);
        some_uint(out, b",\"k_samples\":", self.k_samples);
        some_uint(out, b",\"k_ns\":", self.k_ns);
        some_bool(out, b",\"k_changed\":", self.k_changed);
        out.extend_from_slice(b",\"f\":");
        bool(out, self.f);
        out.push(b'}');
    }
}

impl HandJson for FrameTransforms<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(b"{\"transforms\":[");
        for (i, t) in self.transforms.iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            out.extend_from_slice(b"{\"timestamp\":");
            stamp(out, &t.timestamp);
            out.extend_from_slice(b",\"parent_frame_id\":");
            text(out, t.parent_frame_id);
            out.extend_from_slice(b",\"child_frame_id\":");
            text(out, t.child_frame_id);
            let (p, q) = (&t.translation, &t.rotation);
            numbers(
                out,
                &[
                    (b",\"translation\":{\"x\":", p.x, LENGTH_DECIMALS),
                    (b",\"y\":", p.y, LENGTH_DECIMALS),
                    (b",\"z\":", p.z, LENGTH_DECIMALS),
                    (b"},\"rotation\":{\"x\":", q.x, UNIT_DECIMALS),
                    (b",\"y\":", q.y, UNIT_DECIMALS),
                    (b",\"z\":", q.z, UNIT_DECIMALS),
                    (b",\"w\":", q.w, UNIT_DECIMALS),
                ],
            );
            out.extend_from_slice(b"}}");
        }
        out.extend_from_slice(b"]}");
    }
}

/// Appends `{"x":..,"y":..,"z":..}` (lengths).
fn vec3(out: &mut Vec<u8>, v: &Vec3) {
    numbers(
        out,
        &[
            (b"{\"x\":", v.x, LENGTH_DECIMALS),
            (b",\"y\":", v.y, LENGTH_DECIMALS),
            (b",\"z\":", v.z, LENGTH_DECIMALS),
        ],
    );
    out.push(b'}');
}

/// Appends `{k0 x0, k1 x1, k2 x2, k3 x3}` (keys with their quotes, commas and colons), numbers
/// of [`UNIT_DECIMALS`].
fn four(out: &mut Vec<u8>, keys: [&[u8]; 4], xs: [f64; 4]) {
    for (key, x) in keys.into_iter().zip(xs) {
        out.extend_from_slice(key);
        num(out, x, UNIT_DECIMALS);
    }
    out.push(b'}');
}

fn quat(out: &mut Vec<u8>, q: &Quat) {
    four(out, [b"{\"x\":", b",\"y\":", b",\"z\":", b",\"w\":"], [q.x, q.y, q.z, q.w]);
}

fn pose(out: &mut Vec<u8>, p: &Pose) {
    out.extend_from_slice(b"{\"position\":");
    vec3(out, &p.position);
    out.extend_from_slice(b",\"orientation\":");
    quat(out, &p.orientation);
    out.push(b'}');
}

/// Colour components (multiples of 1e-7 where idcfd sets them; any other value is written as
/// serde writes it, [`num`]).
fn color(out: &mut Vec<u8>, c: &Color) {
    four(out, [b"{\"r\":", b",\"g\":", b",\"b\":", b",\"a\":"], [c.r, c.g, c.b, c.a]);
}

/// Appends `[item, item, ...]`, each written by `each`.
fn list<T>(out: &mut Vec<u8>, items: &[T], each: impl Fn(&mut Vec<u8>, &T)) {
    out.push(b'[');
    for (i, x) in items.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        each(out, x);
    }
    out.push(b']');
}

/// Appends `{"pose":..,"size":..` (the start of a sphere or a cylinder).
fn pose_and_size(out: &mut Vec<u8>, p: &Pose, size: &Vec3) {
    out.extend_from_slice(b"{\"pose\":");
    pose(out, p);
    out.extend_from_slice(b",\"size\":");
    vec3(out, size);
}

fn sphere(out: &mut Vec<u8>, s: &Sphere) {
    pose_and_size(out, &s.pose, &s.size);
    out.extend_from_slice(b",\"color\":");
    color(out, &s.color);
    out.push(b'}');
}

fn cylinder(out: &mut Vec<u8>, c: &Cylinder) {
    pose_and_size(out, &c.pose, &c.size);
    numbers(
        out,
        &[
            (b",\"bottom_scale\":", c.bottom_scale, UNIT_DECIMALS),
            (b",\"top_scale\":", c.top_scale, UNIT_DECIMALS),
        ],
    );
    out.extend_from_slice(b",\"color\":");
    color(out, &c.color);
    out.push(b'}');
}

fn line(out: &mut Vec<u8>, l: &Line) {
    out.extend_from_slice(b"{\"type\":");
    uint(out, u64::from(l.kind));
    out.extend_from_slice(b",\"pose\":");
    pose(out, &l.pose);
    out.extend_from_slice(b",\"thickness\":");
    num(out, l.thickness, LENGTH_DECIMALS);
    out.extend_from_slice(b",\"scale_invariant\":");
    bool(out, l.scale_invariant);
    out.extend_from_slice(b",\"points\":");
    list(out, &l.points, vec3);
    out.extend_from_slice(b",\"color\":");
    color(out, &l.color);
    out.extend_from_slice(b",\"colors\":[],\"indices\":[]}");
}

fn label(out: &mut Vec<u8>, t: &Text) {
    out.extend_from_slice(b"{\"pose\":");
    pose(out, &t.pose);
    out.extend_from_slice(b",\"billboard\":");
    bool(out, t.billboard);
    out.extend_from_slice(b",\"font_size\":");
    num(out, t.font_size, LENGTH_DECIMALS);
    out.extend_from_slice(b",\"scale_invariant\":");
    bool(out, t.scale_invariant);
    out.extend_from_slice(b",\"color\":");
    color(out, &t.color);
    out.extend_from_slice(b",\"text\":");
    text(out, &t.text);
    out.push(b'}');
}

fn entity(out: &mut Vec<u8>, e: &Entity<'_>) {
    out.extend_from_slice(b"{\"timestamp\":");
    stamp(out, &e.timestamp);
    out.extend_from_slice(b",\"frame_id\":");
    text(out, e.frame_id);
    out.extend_from_slice(b",\"id\":");
    text(out, &e.id);
    out.extend_from_slice(b",\"lifetime\":");
    stamp(out, &e.lifetime);
    out.extend_from_slice(b",\"frame_locked\":");
    bool(out, e.frame_locked);
    out.extend_from_slice(b",\"metadata\":[],\"arrows\":[],\"cubes\":[],\"spheres\":");
    list(out, &e.spheres, sphere);
    out.extend_from_slice(b",\"cylinders\":");
    list(out, &e.cylinders, cylinder);
    out.extend_from_slice(b",\"lines\":");
    list(out, &e.lines, line);
    out.extend_from_slice(b",\"triangles\":[],\"texts\":");
    list(out, &e.texts, label);
    out.extend_from_slice(b",\"models\":[]}");
}

impl HandJson for SceneUpdate<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(b"{\"deletions\":");
        list(out, &self.deletions, |out, d| {
            out.extend_from_slice(b"{\"timestamp\":");
            stamp(out, &d.timestamp);
            out.extend_from_slice(b",\"type\":");
            uint(out, u64::from(d.kind));
            out.extend_from_slice(b",\"id\":");
            text(out, d.id);
            out.push(b'}');
        });
        out.extend_from_slice(b",\"entities\":");
        list(out, self.entities, entity);
        out.push(b'}');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value_of(bytes: &[u8]) -> serde_json::Value {
        serde_json::from_slice(bytes).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(bytes)))
    }

    #[test]
    fn integers_print_as_decimal() {
        for n in [0, 7, 10, 99, 100, 101, 999_999_999, u64::MAX] {
            let mut out = Vec::new();
            uint(&mut out, n);
            assert_eq!(String::from_utf8(out).unwrap(), n.to_string());
        }
    }

    #[test]
    fn a_rounded_number_reads_back_as_the_same_f64_and_others_as_serde_writes_them() {
        let mut k = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            k ^= k << 13;
            k ^= k >> 7;
            k ^= k << 17;
            k
        };
        for d in [LENGTH_DECIMALS, DEGREE_DECIMALS, RESIDUAL_DECIMALS, UNIT_DECIMALS] {
            for i in 0..20_000 {
                let mag = TENS[(next() % 8) as usize] * 1e3;
                let raw = (next() as f64 / u64::MAX as f64 - 0.5) * mag;
                let x = if i % 2 == 0 { super::super::foxglove::round_to(raw, TENS[d]) } else { raw };
                let mut out = Vec::new();
                num(&mut out, x, d);
                let back: f64 = serde_json::from_slice(&out).unwrap();
                assert_eq!(back.to_bits(), x.to_bits(), "{x} as {}", String::from_utf8_lossy(&out));
            }
        }
        for (x, want) in [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (2.0, "2.0"),
            (-1.25, "-1.25"),
            (1e-7, "0.0000001"),
            (f64::NAN, "null"),
            (f64::INFINITY, "null"),
        ] {
            let mut out = Vec::new();
            num(&mut out, x, UNIT_DECIMALS);
            assert_eq!(String::from_utf8(out).unwrap(), want);
        }
    }

    #[test]
    fn the_hand_written_messages_are_the_values_serde_writes() {
        use models::detect::change::ChangeEval;
        use models::detect::monitor::Telemetry;

        use super::super::foxglove::{self, Quat, Vec3, stamp};
        let state = AirshipState {
            timestamp: stamp(1_234_500_000_001),
            x_m: -12.3457,
            y_m: f64::NAN,
            altitude_m: 5.0,
            speed_mps: 0.1 + 0.2,
            yaw_deg: -179.9999,
            pitch_deg: 57.0001,
            roll_deg: -0.0,
            status: "faulty",
        };
        let mut out = Vec::new();
        state.write_json(&mut out);
        assert_eq!(value_of(&out), serde_json::to_value(&state).unwrap());
        let eval = ChangeEval { n: 20, m: 40, k: 3, ns: 17, nu_rad: 0.0123, shift_rad: 0.2, changed: true };
        for (tm, thr) in [
            (Telemetry::default(), None),
            (
                Telemetry {
                    dafd_residual_m: Some(0.012_345_678),
                    own_test: Some(eval),
                    k_test: None,
                    f: true,
                },
                Some(0.3057),
            ),
            (Telemetry { dafd_residual_m: None, own_test: None, k_test: Some(eval), f: false }, None),
        ] {
            let msg = foxglove::detector_state(7, &tm, thr);
            let mut out = Vec::new();
            msg.write_json(&mut out);
            assert_eq!(value_of(&out), serde_json::to_value(&msg).unwrap());
        }
        let tf = [
            foxglove::FrameTransform {
                timestamp: stamp(0),
                parent_frame_id: "world",
                child_frame_id: "airship_1",
                translation: Vec3 { x: 108.0792, y: -36.7926, z: 5.0 },
                rotation: Quat { x: -0.0787738, y: -0.0002823, z: 1e-7, w: 0.9968901 },
            },
            foxglove::FrameTransform {
                timestamp: stamp(999_999_999),
                parent_frame_id: "world",
                child_frame_id: "airship_\"2\"",
                translation: Vec3 { x: 0.0, y: 1.0 / 3.0, z: f64::INFINITY },
                rotation: Quat { x: 0.0, y: 0.0, z: 0.0, w: 1.0 },
            },
        ];
        let msg = foxglove::frame_transforms(&tf);
        let mut out = Vec::new();
        msg.write_json(&mut out);
        assert_eq!(value_of(&out), serde_json::to_value(&msg).unwrap());
    }

    #[test]
    fn the_hand_written_scene_is_the_value_serde_writes() {
        use super::super::foxglove::{self, Status, Vec3};
        let entities = [
            foxglove::airship_entity(1_500_000_000, 3, "airship_3", 0.748_35, Status::Healthy, false),
            foxglove::airship_entity(7, 12, "airship_\"12\"", 1.0 / 3.0, Status::Faulty, true),
            foxglove::airship_entity(7, 4, "airship_4", 0.7, Status::Lost, false),
            foxglove::disc(9, "threat_1".to_owned(), [120.123_456_789, -0.1], 25.0, [1.0, 0.2, 0.2, 0.3]),
            foxglove::label(
                9,
                "collision_1".to_owned(),
                Vec3 { x: 1.0, y: -2.5, z: 3.0 },
                "1–2 at 9 s".to_owned(),
            ),
            foxglove::path_entity(
                11,
                8,
                vec![Vec3 { x: 0.0, y: 0.0, z: 5.0 }, Vec3 { x: 1e-9, y: f64::NAN, z: 123_456.789_1 }],
            ),
        ];
        for n in [0, 1, entities.len()] {
            let msg = foxglove::scene_update(1_234_567_890_123, &entities[..n]);
            let mut out = Vec::new();
            msg.write_json(&mut out);
            assert_eq!(
                value_of(&out),
                serde_json::to_value(&msg).unwrap(),
                "{}",
                String::from_utf8_lossy(&out)
            );
        }
    }

    #[test]
    fn a_string_is_written_as_serde_writes_it() {
        for t in ["", "world", "airship_12", "a \"quoted\" \\ name", "tab\there", "é–ü", "\u{7f}", "~ }"]
        {
            let mut out = Vec::new();
            text(&mut out, t);
            assert_eq!(out, serde_json::to_vec(t).unwrap(), "{t:?}");
        }
    }
}
