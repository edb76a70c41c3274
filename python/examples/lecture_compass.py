"""The lecture's compass gait: its period, its start just after the heel strike, its
multipliers, and which slope reproduces the lecture's Te ≈ 0.7324 s (0.05 rad, not 2.87°);
then its hybrid transverse linearization (the monodromy A0 the lecture prints, with its
invariants) and the hip-torque LQR designed on it.

Run: python lecture_compass.py
"""

import math

import numpy as np

import orbitscope as ob


def main():
    s = ob.load("compass")
    c = s.cycle()
    print(f"compass at ψ = {s.params['walker.slope_rad']} rad: period {c.period_s:.10f} s")
    for name, v in zip(c.names, c.x0):
        print(f"  {name:10} = {v:+.10f}")
    print(f"  multipliers of {c.map}:")
    for m in c.multipliers:
        print(f"    {m.real:+.10f} {m.imag:+.10f}i  |λ| = {abs(m):.10f}")
    print(f"  spectral radius {c.spectral_radius:.10f}, physical: {c.physical}")

    at_287 = s.with_params({"walker.slope_rad": math.radians(2.87)}).cycle()
    print(f"at ψ = 2.87°: period {at_287.period_s:.10f} s (the lecture's 0.7324 s is ψ = 0.05 rad)")

    sweep = s.sweep("walker.slope_rad", [0.02 + 0.01 * k for k in range(8)])
    for x in sweep.crossings:
        print(f"{x['kind']} at ψ = {x['at']:.8f} rad ({math.degrees(x['at']):.5f}°)")

    lin = c.transverse()
    print(f"A0 = L Φ⊥(T) on x⊥ = {lin.coords} just after the impact:")
    for row in lin.A0:
        print("   " + "  ".join(f"{v:+.6e}" for v in row))
    lam = lin.multipliers
    print(f"  trace {np.trace(lin.A0):+.8f} (Σλ = {lam.sum().real:+.8f}),"
          f" det {np.linalg.det(lin.A0):+.6e} (Πλ = {np.prod(lam).real:+.6e})")
    ctl = s.lqr()
    print(f"hip-torque LQR, Q = diag{ctl.Q.tolist()}, R = {ctl.R.tolist()}:"
          f" closed-loop ρ = {ctl.rho:.6f} (the passive step's {c.spectral_radius:.6f})")
    return c, at_287, sweep, lin, ctl


if __name__ == "__main__":
    main()
