"""orbitscope from Python: hybrid cycles of mechanical systems, numpy in and out.

Every registered system and every scenario file is reached the same way::

    import orbitscope as ob
    s = ob.load("compass")              # a built-in, a path, or ob.load(toml="...")
    c = s.cycle()                       # period_s, x0, multipliers, spectral_radius, physical
    w = s.simulate(steps=20, perturb={"dq1": 0.05})
    sw = s.sweep("walker.slope_rad", numpy.linspace(0.01, 0.1, 50))
    b = s.basin(grid=64, max_steps=50)

Errors raise :class:`OrbitscopeError` (a :class:`ValueError`) with the command line's
one-line message. Long calls release the GIL; Ctrl-C stops them.
"""

from ._native import (
    Basin,
    Cycle,
    OrbitscopeError,
    Scenario,
    Sweep,
    Walk,
    __version__,
    load,
    scenarios,
)

__all__ = [
    "Basin",
    "Cycle",
    "OrbitscopeError",
    "Scenario",
    "Sweep",
    "Walk",
    "__version__",
    "load",
    "scenarios",
]
