"""A sanity check of the default airship parameters and flight-control gains, in plain Python.

What it checks: docs/model-reference.md §1.2-1.3 (the [DEFAULT] plant of corrected eq. (1) and the
PID loops, mixer and leader law of §1.3) and the fault classes of §6. A leader and two followers
(3 m apart on x) take off to 5 m (z = -5, z down); from t = 10 s the leader's reference moves
along +x at 0.8 m/s. Everything is noise-free, integrated by RK4 at 10 ms, and every controller
sees the true state at the same 100 Hz (no sensors, no eq. (9) estimator, no network). Followers
use a plain PD on the true position error and true velocity difference (k_p 0.15, k_d 0.3), not
the SPR operator with its tracker that idcfd flies. The run is repeated four times: no fault, and
from t = 60 s on vehicle 2 a hard-over (motor 1 at 3.5 N), a float (motor 3 at 0 N), or a total
sudden loss of buoyancy.

It prints, for each case, a snapshot every 5 s at t = 0, 10, 30, 55, 60, 65, 70, 90, 115 s (and
at 75 s for a fault): each vehicle's (x, y, z in m, pitch in degrees) and vehicle 2's four motor
forces in N. Then the cruise figures of the fault-free run at t = 60 s. Expected: cruise pitch
7.7 degrees, motor forces 1.02, 0.74, 0.46, 0.74 N, follower gap 3.90 m (the PD's steady error
0.9 m, decision A7); the hard-over pitches vehicle 2 to 55 degrees within 5 s and it flies away
(abrupt); the float makes it sink (to about 2 m) and surge ahead over about 20 s (nonabrupt); the buoyancy loss makes
it fall (a loss).

    python3 tools/checks/altav_sanity.py

Standard library only; about 2 s. Cross-checks models/src/airship/ (dynamics.rs, mixer.rs,
control.rs, params.rs): the test `cruise_tilt_and_motor_forces_agree_with_altav_sanity_py`
(tests/tests/it/airships.rs) flies the same parameters and follower gains noise-free in idcfd
(10 Hz control) and asserts the pitch, forces and gap above (docs/model.md, "Cross-check").
"""
import math

# Plant defaults (docs/model-reference.md §1.2); z is down.
MASS_KG = 2.0
GRAVITY_MPS2 = 9.81
BUOYANCY_N = 0.85 * MASS_KG * GRAVITY_MPS2
INERTIA_KGM2 = {"yaw": 0.56, "pitch": 0.28, "roll": 0.28}
ARM_M = 0.6
BUOYANCY_ARM_M = 0.15
THRUST_TILT_RAD = math.radians(10)
DRAG_NS_PER_M = {"x": 0.5, "y": 0.5, "z": 1.5}
DRAG_NMS_PER_RAD = {"yaw": 0.2, "pitch": 0.2, "roll": 0.2}
THRUST_N_MAX = 3.5

# Control defaults (§1.3): altitude, attitude, yaw PID; leader and follower PD; tilt limit.
K_PZ, K_DZ, K_IZ = 2.0, 3.0, 0.3
K_PA, K_DA, K_IA = 2.0, 0.8, 1.0
K_PY, K_DY = 0.5, 0.5
K_P, K_D = 0.15, 0.3
TILT_RAD_MAX = 0.25

SPEED_MPS = 0.8
SPACING_M = 3.0
ALTITUDE_Z_M = -5.0
STEP_S = 0.01
FAULT_S = 60.0


def derivative(state, forces, buoyancy_n):
    """Corrected eq. (1): state (x, y, z, yaw, pitch, roll) then their rates."""
    _, _, _, _, pitch, roll, vx, vy, vz, w_yaw, w_pitch, w_roll = state
    f1, f2, f3, f4 = forces
    thrust = sum(forces)
    ax = (thrust * math.sin(pitch) - DRAG_NS_PER_M["x"] * vx) / MASS_KG
    ay = (thrust * math.sin(roll) - DRAG_NS_PER_M["y"] * vy) / MASS_KG
    az = (-thrust * math.cos(pitch) * math.cos(roll) - buoyancy_n + MASS_KG * GRAVITY_MPS2 - DRAG_NS_PER_M["z"] * vz) / MASS_KG
    a_yaw = ((f1 - f2 + f3 - f4) * ARM_M * math.sin(THRUST_TILT_RAD) - DRAG_NMS_PER_RAD["yaw"] * w_yaw) / INERTIA_KGM2["yaw"]
    a_pitch = (f1 * ARM_M - f3 * ARM_M - buoyancy_n * BUOYANCY_ARM_M * math.sin(pitch) - DRAG_NMS_PER_RAD["pitch"] * w_pitch) / INERTIA_KGM2["pitch"]
    a_roll = (-f2 * ARM_M + f4 * ARM_M - buoyancy_n * BUOYANCY_ARM_M * math.sin(roll) - DRAG_NMS_PER_RAD["roll"] * w_roll) / INERTIA_KGM2["roll"]
    return [vx, vy, vz, w_yaw, w_pitch, w_roll, ax, ay, az, a_yaw, a_pitch, a_roll]


def rk4(state, forces, buoyancy_n, h):
    """One classical RK4 step with the forces held over it."""
    def shifted(k, c):
        return [s + c * d for s, d in zip(state, k)]
    k1 = derivative(state, forces, buoyancy_n)
    k2 = derivative(shifted(k1, h / 2), forces, buoyancy_n)
    k3 = derivative(shifted(k2, h / 2), forces, buoyancy_n)
    k4 = derivative(shifted(k3, h), forces, buoyancy_n)
    return [s + h / 6 * (a + 2 * b + 2 * c + d) for s, a, b, c, d in zip(state, k1, k2, k3, k4)]


def clamp(u, limit):
    return max(-limit, min(limit, u))


class Airship:
    """One vehicle: its true state and the integrals of its PID loops."""

    def __init__(self, x0_m):
        self.state = [x0_m, 0.0, 0.0] + [0.0] * 9
        self.integral_z = self.integral_pitch = self.integral_roll = 0.0
        self.buoyancy_n = BUOYANCY_N
        self.fault = None

    def forces(self, pitch_cmd_rad, roll_cmd_rad, h):
        """Altitude, attitude and yaw loops, the exact mixer of §1.3, saturation, then the fault."""
        _, _, z, yaw, pitch, roll, _, _, vz, w_yaw, w_pitch, w_roll = self.state
        error_z = z - ALTITUDE_Z_M
        self.integral_z += error_z * h
        thrust = (MASS_KG * GRAVITY_MPS2 - BUOYANCY_N) + K_PZ * error_z + K_DZ * vz + K_IZ * self.integral_z
        error_pitch = pitch_cmd_rad - pitch
        self.integral_pitch += error_pitch * h
        tau_pitch = K_PA * error_pitch - K_DA * w_pitch + K_IA * self.integral_pitch
        error_roll = roll_cmd_rad - roll
        self.integral_roll += error_roll * h
        tau_roll = K_PA * error_roll - K_DA * w_roll + K_IA * self.integral_roll
        tau_yaw = -K_PY * yaw - K_DY * w_yaw
        q = tau_yaw / (ARM_M * math.sin(THRUST_TILT_RAD))
        s13, s24 = (thrust + q) / 2, (thrust - q) / 2
        forces = [(s13 + tau_pitch / ARM_M) / 2, (s24 - tau_roll / ARM_M) / 2, (s13 - tau_pitch / ARM_M) / 2, (s24 + tau_roll / ARM_M) / 2]
        forces = [min(max(f, 0.0), THRUST_N_MAX) for f in forces]
        if self.fault == "hard-over":
            forces[0] = THRUST_N_MAX
        elif self.fault == "float":
            forces[2] = 0.0
        return forces


def run(fault, duration_s=120.0):
    """Snapshots (t, [(x, y, z, pitch deg) per vehicle], vehicle 2's forces) every 5 s."""
    fleet = [Airship(-SPACING_M * i) for i in range(3)]
    snapshots = []
    for n in range(int(duration_s / STEP_S)):
        t = n * STEP_S
        x_ref = SPEED_MPS * (t - 10) if t > 10 else 0.0
        if fault and t >= FAULT_S:
            if fault == "buoyancy loss":
                fleet[1].buoyancy_n = 0.0
            else:
                fleet[1].fault = fault
        all_forces = []
        for i, v in enumerate(fleet):
            x, y, _, _, _, _, vx, vy, *_ = v.state
            if i == 0:
                pitch_cmd = clamp(K_P * (x_ref - x) - K_D * vx, TILT_RAD_MAX)
                roll_cmd = clamp(K_P * (0.0 - y) - K_D * vy, TILT_RAD_MAX)
            else:
                ahead = fleet[i - 1].state
                pitch_cmd = clamp(K_P * (ahead[0] - x - SPACING_M) + K_D * (ahead[6] - vx), TILT_RAD_MAX)
                roll_cmd = clamp(K_P * (ahead[1] - y) + K_D * (ahead[7] - vy), TILT_RAD_MAX)
            all_forces.append(v.forces(pitch_cmd, roll_cmd, STEP_S))
        for v, forces in zip(fleet, all_forces):
            v.state = rk4(v.state, forces, v.buoyancy_n, STEP_S)
        if n % int(5 / STEP_S) == 0:
            poses = [(round(v.state[0], 2), round(v.state[1], 2), round(v.state[2], 2), round(math.degrees(v.state[4]), 1)) for v in fleet]
            snapshots.append((t, poses, [round(f, 2) for f in all_forces[1]]))
    return snapshots


def main():
    for fault in (None, "hard-over", "float", "buoyancy loss"):
        print(f"=== vehicle 2 from t = {FAULT_S:.0f} s: {fault or 'no fault'}")
        for t, poses, forces in run(fault):
            if t in (0, 10, 30, 55, 60, 65, 70, 90, 115) or (fault and 58 <= t <= 75):
                print(f" t={t:5.1f} (x, y, z, pitch) {poses} F(vehicle 2) {forces}")
    _, poses, forces = next(s for s in run(None) if s[0] == FAULT_S)
    print(
        f"cruise at t = {FAULT_S:.0f} s: leader pitch {poses[0][3]} deg, vehicle 2 forces {forces} N, "
        f"gap leader-vehicle 2 {poses[0][0] - poses[1][0]:.2f} m"
    )


if __name__ == "__main__":
    main()
