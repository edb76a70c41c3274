"""The passive compass biped walked with scipy's DOP853 — the peer orbitscope's walking bench
is compared with (issue 18). Same walker (m = 5, m_H = 10, a = b = 0.5, g = 9.81, psi = 0.05
rad), same equations (orbitscope's src/systems/compass/model.rs), same tolerance (rtol = atol =
1e-10), exact event location of the heel strike by solve_ivp's events, the impact map, a fresh
solve_ivp per step as orbitscope's walk_step. Prints the loop-only rate and the last state.

    pip install scipy numpy && python3 benches/peers/scipy_compass.py [STEPS]
"""
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

M, MH, A, B, G, PSI = 5.0, 10.0, 0.5, 0.5, 9.81, 0.05
L = A + B
P1 = (MH + M) * L * L + M * A * A
P2 = M * L * B
P3 = M * B * B
P4 = (MH * L + M * A + M * L) * G
P5 = M * B * G


def field(_t, x):
    q1, dq1, q2, dq2 = x
    s12, c12 = math.sin(q1 - q2), math.cos(q1 - q2)
    r1 = s12 * dq2 * dq2 * P2 + math.sin(q1) * P4
    r2 = -(s12 * dq1 * dq1 * P2 + math.sin(q2) * P5)
    m12 = -P2 * c12
    det = P1 * P3 - m12 * m12
    return [dq1, (r1 * P3 - m12 * r2) / det, dq2, (r2 * P1 - m12 * r1) / det]


def strike(_t, x):
    # q1 + q2 + 2 psi, only once the swing foot is ahead (q2 > q1).
    return x[0] + x[2] + 2.0 * PSI if x[2] > x[0] else 1.0


strike.terminal = True
strike.direction = -1


def impact(x):
    q1, dq1, q2, dq2 = x
    c = math.cos(q1 - q2)
    mab = -M * A * B
    qm = np.array([[mab, mab + c * (MH * L * L + 2.0 * M * A * L)], [0.0, mab]])
    qp = np.array(
        [
            [-c * M * B * L + M * B * B, -c * M * L * B + (M * L * L + M * A * A + MH * L * L)],
            [M * B * B, -c * M * B * L],
        ]
    )
    h = np.linalg.solve(qp, qm)  # swing/stance order
    v = np.array([[h[1, 1], h[1, 0]], [h[0, 1], h[0, 0]]]) @ np.array([dq1, dq2])
    return [q2, v[0], q1, v[1]]


def main():
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    x = [0.21682122236904627, -1.0839401305290184, -0.3168212223690463, -0.3980684049034731]
    start = time.perf_counter()
    for _ in range(steps):
        sol = solve_ivp(field, (0.0, 5.0), x, method="DOP853", rtol=1e-10, atol=1e-10,
                        events=strike)
        if sol.status != 1:
            sys.exit("no heel strike")
        x = impact(sol.y_events[0][0])
    loop_s = time.perf_counter() - start
    print(f"scipy DOP853, tol 1e-10: {steps} steps in {loop_s:.3f} s = {steps / loop_s:.0f} "
          f"steps/s (loop only); x after: {x}")


if __name__ == "__main__":
    main()
