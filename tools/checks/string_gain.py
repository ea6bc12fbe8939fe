#!/usr/bin/env python3
"""The lateral string gain of predecessor following, with and without velocity damping.

docs/model.md, "Velocity damping against the plan": how much of a lateral swing of vehicle
i - 1 reaches its follower i, |Y_i / Y_{i-1}|(j w), for the follower law of eq. (2) (the SPR
operator h(s) = k_p + k_d s / (tau s + 1) on the error) plus the damping -k_v (v_i - v*) of the
follower's own velocity against the plan's, on the linearised eq. (1) of the nominal plant,
M y'' + C_y y' = T phi (T = M g - F_B, the hover thrust), with or without the roll loop
(J phi'' = -C_phi phi' - l_B F_B phi + tau, tau = K_p e_phi - K_d phi' + K_i int e_phi, the
PID of docs/model-reference.md section 1.3 with the rate from the gyro).

A string is string stable when the gain is at most 1 at every frequency (Swaroop and Hedrick,
IEEE TAC 41(3), 1996); with k_v = 0 no such law exists on relative measurements alone (Seiler,
Pant and Hedrick, IEEE TAC 49(10), 2004). Without the roll loop the condition is
(C' + k_d + k_v)^2 >= k_d^2 + 2 k_p M', with M' = M / T and C' = C_y / T.

Usage: python3 tools/checks/string_gain.py [k_v ...]
"""
import sys

M, G, BUOY = 2.0, 9.81, 0.85  # kg, m/s^2, F_B / (M g)
T = M * G * (1.0 - BUOY)  # hover thrust, N
C = 0.5  # C_y, N s/m
J, C_PHI, L_B = 0.28, 0.2, 0.15  # roll inertia, roll drag, buoyancy arm
K_B = L_B * BUOY * M * G  # buoyancy's restoring torque per radian, N m/rad
KP, KD, TAU = 0.3, 0.6, 0.2  # follower law
AKP, AKD, AKI = 2.0, 0.8, 1.0  # roll PID


def gain(w, kv, roll_loop=True):
    s = 1j * w
    loop = (AKP + AKI / s) / (J * s * s + (C_PHI + AKD) * s + K_B + AKP + AKI / s) if roll_loop else 1.0
    h = KP + KD * s / (TAU * s + 1.0)
    return abs(loop * h * T / (M * s * s + C * s + loop * T * (h + kv * s)))


def peak(kv, roll_loop=True):
    grid = [10 ** (e / 200.0) for e in range(-600, 200)]
    return max((gain(w, kv, roll_loop), w) for w in grid)


def main():
    kvs = [float(a) for a in sys.argv[1:]] or [0.0, 0.1, 0.3, 0.5, 0.8, 1.2]
    m1, c1 = M / T, C / T
    bound = (KD * KD + 2.0 * KP * m1) ** 0.5 - c1 - KD
    print(f"without the roll loop, string stable for k_v >= {bound:.3f} rad per m/s")
    print("k_v     peak (no roll loop)   peak (roll loop)    |G(0.45 rad/s)|  its 6th power")
    for kv in kvs:
        (p0, w0), (p1, w1) = peak(kv, False), peak(kv, True)
        g = gain(0.45, kv)
        print(f"{kv:<6.2f}  {p0:.3f} at {w0:.3f} rad/s   {p1:.3f} at {w1:.3f} rad/s   {g:.3f}            {g ** 6:.3f}")


if __name__ == "__main__":
    main()
