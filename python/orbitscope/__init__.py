"""orbitscope from Python: hybrid cycles of mechanical systems, numpy in and out.

Every registered system and every scenario file is reached the same way::

    import orbitscope as ob
    s = ob.load("compass")              # a built-in, a path, or ob.load(toml="...")
    c = s.cycle()                       # period_s, x0, multipliers, spectral_radius, physical
    w = s.simulate(steps=20, perturb={"dq1": 0.05})
    sw = s.sweep("walker.slope_rad", numpy.linspace(0.01, 0.1, 50))
    b = s.basin(grid=64, max_steps=50)
    lin = c.transverse()                # tau, A, B, L, A0: the hybrid transverse linearization
    ctl = s.lqr(q=[1, 10, 1], r=[0.1])  # K(τ), P(τ), closed-loop multipliers, rho
    img = ob.render(s, time_s=2.3, size=(1280, 720), view="phase")   # (H, W, 4) uint8

Errors raise :class:`OrbitscopeError` (a :class:`ValueError`) with the command line's
one-line message. Long calls release the GIL; Ctrl-C stops them.
"""

import struct
import zlib

import numpy as np

from . import _native
from ._native import (
    Basin,
    Cycle,
    Lqr,
    OrbitscopeError,
    Scenario,
    Sweep,
    Transverse,
    Walk,
    __version__,
    load,
    scenarios,
)

__all__ = [
    "Basin",
    "Cycle",
    "Lqr",
    "OrbitscopeError",
    "Scenario",
    "Sweep",
    "Transverse",
    "Walk",
    "__version__",
    "Image",
    "load",
    "render",
    "scenarios",
]


class Image(np.ndarray):
    """An (H, W, 4) uint8 RGBA frame that Jupyter shows inline (``_repr_png_``) and
    :meth:`save` writes as PNG; otherwise a plain numpy array."""

    def png(self) -> bytes:
        """The frame as PNG bytes (8-bit RGBA, no filter, zlib level 6)."""
        pixels = np.ascontiguousarray(self, dtype=np.uint8)
        if pixels.ndim != 3 or pixels.shape[2] != 4:
            raise OrbitscopeError(f"an image is (H, W, 4), got shape {pixels.shape}")
        h, w, _ = pixels.shape
        rows = np.zeros((h, 1 + 4 * w), dtype=np.uint8)
        rows[:, 1:] = pixels.reshape(h, 4 * w)

        def chunk(kind: bytes, data: bytes) -> bytes:
            return (struct.pack(">I", len(data)) + kind + data
                    + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

        return (b"\x89PNG\r\n\x1a\n"
                + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
                + chunk(b"IEND", b""))

    def _repr_png_(self) -> bytes:
        return self.png()

    def save(self, path) -> None:
        """Writes the frame as PNG, whole or not at all (a temporary file renamed)."""
        import os
        import tempfile

        data = self.png()
        folder = os.path.dirname(os.path.abspath(path))
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".orbitscope-", suffix=".png")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise


def render(scenario, time_s=1.0, size=(1280, 720), view=None, picture=None, perturb=None) -> Image:
    """The app's frame of `scenario` at `time_s`, rendered offscreen (the pixels of
    ``orbitscope screenshot``): every view, or the one `view` names filling the frame
    ("mechanism", "phase", "3d", "multipliers", "bottom-right"); `picture` is the bottom-right
    view's ("basin", "diagram", …; computed first); `perturb` the start's offset in the
    scenario's own words ("q1=0.01,dq1=0.1" for the compass). An (H, W, 4) uint8
    :class:`Image`."""
    return _native.render(scenario, time_s, tuple(size), view, picture, perturb).view(Image)
