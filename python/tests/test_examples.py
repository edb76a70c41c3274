"""The examples in python/examples, run as a user runs them."""

import importlib.util
import pathlib

import numpy as np
import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def example(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_lecture_s_period_is_the_slope_in_radians(capsys):
    c, at_287, sweep, lin, ctl = example("lecture_compass").main()
    # the lecture's Te ≈ 0.7324 s is ψ = 0.05 rad; its stated 2.87° gives 0.7325 s
    assert f"{c.period_s:.4f}" == "0.7324"
    assert f"{at_287.period_s:.4f}" == "0.7325"
    assert [x["kind"] for x in sweep.crossings] == ["period doubling"]
    out = capsys.readouterr().out
    assert "period 0.7324148444 s" in out
    # A0's invariants are its eigenvalues', which are the step's multipliers (a third route).
    lam = np.sort_complex(lin.multipliers)
    assert np.trace(lin.A0) == pytest.approx(lam.sum().real, abs=1e-12)
    assert np.allclose(lam, np.sort_complex(c.multipliers), atol=1e-6)
    assert ctl.rho < c.spectral_radius and "closed-loop ρ = 0.181" in out


def test_the_hip_mass_sweep_follows_one_stable_branch():
    sw = example("hip_mass_sweep").sweep(points=7)
    rho = sw.spectral_radius
    assert np.all(np.isfinite(rho)) and np.all(rho < 1)
    assert np.all(np.diff(rho) < 0)  # a heavier hip, a more stable gait over 6–18 kg
    assert sw.crossings == []


def test_the_hip_mass_plot(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "hip.png"
    example("hip_mass_sweep").main(str(out))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scipy_walks_the_same_steps():
    pytest.importorskip("scipy")
    deviation, ours, theirs = example("scipy_walker").main(steps=6)
    assert deviation < 1e-8
    assert ours > 20 * theirs
