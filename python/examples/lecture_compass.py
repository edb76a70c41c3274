"""The lecture's compass gait: its period, its start just after the heel strike, its
multipliers, and which slope reproduces the lecture's Te ≈ 0.7324 s (0.05 rad, not 2.87°).

Run: python lecture_compass.py
"""

import math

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
    return c, at_287, sweep


if __name__ == "__main__":
    main()
