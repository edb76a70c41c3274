"""ob.render: the pixels of `orbitscope screenshot`, as a numpy array that Jupyter shows."""

import pathlib
import struct
import subprocess
import zlib

import numpy as np
import pytest

import orbitscope as ob

ROOT = pathlib.Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "release" / "orbitscope"


def decode_png(data: bytes) -> np.ndarray:
    """An 8-bit RGBA, non-interlaced PNG as an (H, W, 4) array (every filter type)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        assert struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0] == zlib.crc32(kind + body)
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, colour, _, _, interlace = header
    assert (depth, colour, interlace) == (8, 6, 0)
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, 1 + 4 * w)
    out = np.zeros((h, 4 * w), dtype=np.int32)
    for y in range(h):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        up = out[y - 1] if y else np.zeros(4 * w, dtype=np.int32)
        if f in (0, 2):
            out[y] = (line + (up if f == 2 else 0)) % 256
            continue
        row = np.zeros(4 * w, dtype=np.int32)
        for x in range(4 * w):
            a = row[x - 4] if x >= 4 else 0
            c = up[x - 4] if x >= 4 else 0
            if f == 1:
                p = a
            elif f == 3:
                p = (a + up[x]) // 2
            else:  # Paeth
                b = up[x]
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            row[x] = (line[x] + p) % 256
        out[y] = row
    return out.astype(np.uint8).reshape(h, w, 4)


def screenshot(tmp_path, *args):
    out = tmp_path / "shot.png"
    subprocess.run([str(BINARY), "screenshot", *args, "--out", str(out)], check=True,
                   capture_output=True)
    return decode_png(out.read_bytes())


@pytest.mark.parametrize("view", [None, "phase"])
def test_render_is_the_screenshot(tmp_path, view):
    s = ob.load("compass")
    img = ob.render(s, time_s=2.3, size=(320, 200), view=view)
    args = ["--scenario", "compass", "--time-s", "2.3", "--size", "320x200"]
    if view:
        args += ["--maximize", view]
    want = screenshot(tmp_path, *args)
    assert isinstance(img, ob.Image) and isinstance(img, np.ndarray)
    assert img.shape == (200, 320, 4) and img.dtype == np.uint8
    assert np.array_equal(img, want)
    assert len(np.unique(img.reshape(-1, 4), axis=0)) > 50  # a drawn frame, not a blank one


def test_one_view_fills_the_frame():
    s = ob.load("compass")
    whole = ob.render(s, time_s=1.0, size=(320, 200))
    phase = ob.render(s, time_s=1.0, size=(320, 200), view="phase")
    assert not np.array_equal(whole, phase)


def test_a_render_shows_inline_and_saves_whole(tmp_path):
    img = ob.render(ob.load("bouncing-ball"), time_s=0.5, size=(160, 100))
    png = img._repr_png_()
    assert np.array_equal(decode_png(png), img)
    img.save(tmp_path / "frame.png")
    assert (tmp_path / "frame.png").read_bytes() == png
    with pytest.raises(OSError):
        img.save(tmp_path / "no such folder" / "frame.png")
    assert [p.name for p in tmp_path.iterdir()] == ["frame.png"]


@pytest.mark.parametrize(
    "kwargs,words",
    [
        ({"size": (8, 100)}, "16..=8192"),
        ({"view": "nope"}, "mechanism"),
        ({"picture": "nope"}, "pictures"),
        ({"time_s": -1.0}, "[0, 3600]"),
        ({"perturb": "dq9=1"}, "dq9"),
    ],
)
def test_render_errors(kwargs, words):
    with pytest.raises(ob.OrbitscopeError) as e:
        ob.render(ob.load("compass"), **kwargs)
    assert words in str(e.value)
