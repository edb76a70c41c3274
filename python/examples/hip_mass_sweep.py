"""The compass gait's multipliers as the hip mass grows: a sweep over `walker.hip_mass_kg`
from 6 to 18 kg, plotted with matplotlib when it is installed (`pip install matplotlib`),
printed otherwise. (Each value is solved from the scenario's own start: below about 5 kg and
above about 19 kg that Newton shooting finds no gait, or another, unstable one.)

Run: python hip_mass_sweep.py [out.png]
"""

import sys

import numpy as np

import orbitscope as ob


def sweep(points=25):
    return ob.load("compass").sweep("walker.hip_mass_kg", np.linspace(6.0, 18.0, points))


def main(out=None):
    sw = sweep()
    for mh, rho, m in zip(sw.values, sw.spectral_radius, sw.leading):
        print(f"m_H = {mh:6.2f} kg  ρ = {rho:.6f}  leading {m.real:+.6f}{m.imag:+.6f}i")
    for x in sw.crossings:
        print(f"{x['kind']} at m_H = {x['at']:.6f} kg")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib is not installed: no plot)")
        return sw
    fig, ax = plt.subplots(figsize=(6, 4))
    multipliers = [c.multipliers if c else np.array([]) for c in sw.cycles]
    for mh, ms in zip(sw.values, multipliers):
        ax.plot([mh] * len(ms), np.abs(ms), "k.", ms=4)
    ax.axhline(1.0, color="r", lw=0.8)
    ax.set_xlabel("hip mass m_H (kg)")
    ax.set_ylabel("|λ| of the step's return map")
    fig.tight_layout()
    fig.savefig(out or "hip_mass_sweep.png", dpi=120)
    return sw


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
