"""orbitscope's compass walk against a walker written here with scipy's solve_ivp from the
equations of the lecture (Goswami–Espiau–Keramane): the same start, step after step, in one
process — the largest deviation of the post-strike points and the steps per second both ways.

Run: python scipy_walker.py   (needs scipy)
"""

import math
import time

import numpy as np

import orbitscope as ob

M, MH, A, B, G = 5.0, 10.0, 0.5, 0.5, 9.81
L = A + B


def field(t, x):
    """(q̇1, q̈1, q̇2, q̈2) of the passive compass, x = (q1, q̇1, q2, q̇2)."""
    q1, dq1, q2, dq2 = x
    p1 = (MH + M) * L**2 + M * A**2
    p2, p3 = M * L * B, M * B**2
    p4, p5 = (MH * L + M * A + M * L) * G, M * B * G
    c, s = math.cos(q1 - q2), math.sin(q1 - q2)
    mass = np.array([[p1, -p2 * c], [-p2 * c, p3]])
    rhs = np.array([p2 * s * dq2**2 + p4 * math.sin(q1), -p2 * s * dq1**2 - p5 * math.sin(q2)])
    ddq = np.linalg.solve(mass, rhs)
    return [dq1, ddq[0], dq2, ddq[1]]


def impact(x):
    """The heel strike: the legs swap, the rates by angular momentum about the new foot and
    the hip."""
    q1, dq1, q2, dq2 = x
    c = math.cos(q1 - q2)
    qm = np.array([[-M * A * B, -M * A * B + (MH * L**2 + 2 * M * A * L) * c], [0.0, -M * A * B]])
    qp = np.array([[M * B * (B - L * c), M * L * (L - B * c) + M * A**2 + MH * L**2],
                   [M * B**2, -M * B * L * c]])
    swap = np.array([[0.0, 1.0], [1.0, 0.0]])
    f2 = swap @ np.linalg.solve(qp, qm) @ swap
    dq = f2 @ np.array([dq1, dq2])
    return np.array([q2, dq[0], q1, dq[1]])


def scipy_walk(z0, slope_rad, steps):
    """Post-strike section points z = (q1, q̇1, q̇2), start first."""
    from scipy.integrate import solve_ivp

    def strike(t, x):
        return x[0] + x[2] + 2 * slope_rad

    strike.terminal = True
    strike.direction = -1
    out = [np.array(z0)]
    x = np.array([z0[0], z0[1], -z0[0] - 2 * slope_rad, z0[2]])
    for _ in range(steps):
        t0 = 0.0
        while True:  # the mid-stance crossing (scuffing) is not a heel strike: go on past it
            r = solve_ivp(field, (t0, t0 + 3.0), x, method="DOP853", events=strike,
                          rtol=1e-12, atol=1e-12)
            x = r.y_events[0][0]
            t0 = r.t_events[0][0]
            if x[2] > x[0]:  # the legs have passed each other
                break
            x = r.y[:, -1] if r.status == 0 else x + 1e-9 * np.array(field(t0, x))
        x = impact(x)
        out.append(np.array([x[0], x[1], x[3]]))
    return np.array(out)


def main(steps=10, perturb=0.02):
    s = ob.load("compass")
    slope = s.params["walker.slope_rad"]
    t = time.perf_counter()
    w = s.simulate(steps, perturb={"dq1": perturb})
    ours_s = time.perf_counter() - t
    t = time.perf_counter()
    theirs = scipy_walk(w.z[0], slope, steps)
    scipy_s = time.perf_counter() - t
    deviation = float(np.max(np.abs(theirs - w.z)))
    print(f"{steps} steps from the gait + δq̇1 = {perturb}:")
    print(f"  orbitscope {steps / ours_s:10.1f} steps/s, scipy solve_ivp (DOP853) {steps / scipy_s:8.1f} steps/s")
    print(f"  largest deviation of the post-strike points: {deviation:.3e}")
    return deviation, steps / ours_s, steps / scipy_s


if __name__ == "__main__":
    main()
