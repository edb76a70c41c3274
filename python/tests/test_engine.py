"""The Python package against the command line: the same engine, the same numbers."""

import math
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import orbitscope as ob

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILTINS = ob.scenarios()


def test_the_built_ins_are_the_registry_s():
    table = subprocess.run(
        [str(ROOT / "target" / "release" / "orbitscope"), "methods"],
        capture_output=True, text=True, check=True,
    ).stdout
    rows = [l.split("|")[1].strip() for l in table.splitlines() if l.startswith("| ")]
    assert BUILTINS == rows[1:]  # past the header row


def test_the_lecture_s_compass_gait():
    c = ob.load("compass").cycle()
    assert f"{c.period_s:.10f}" == "0.7324148444"
    assert c.physical is True and c.unphysical == []
    assert c.names == ["q1_rad", "dq1_rad_s", "q2_rad", "dq2_rad_s"]
    assert c.x0.dtype == np.float64 and c.x0.shape == (4,)
    assert c.multipliers.dtype == np.complex128 and c.multipliers.shape == (3,)
    # by decreasing modulus, and the radius is the first's
    mods = np.abs(c.multipliers)
    assert np.all(np.diff(mods) <= 0)
    assert c.spectral_radius == pytest.approx(mods[0], rel=0, abs=1e-15)
    assert "period_s=0.7324148444" in repr(c)


def test_the_rimless_wheel_meets_its_closed_forms_from_a_string():
    # ω* = cot(2α) √(4 (g/l) sin α sin γ) just after a strike, and the multiplier cos²(2α),
    # α = π/k (Coleman; Tedrake ch. "Walking"), at a slope the built-in does not use.
    text = (ROOT / "assets" / "scenarios" / "rimless-wheel.toml").read_text()
    assert "slope_rad = 0.08" in text
    s = ob.load(toml=text.replace("slope_rad = 0.08", "slope_rad = 0.1"))
    assert s.source == "<toml>" and s.kind == "rimless-wheel"
    assert s.params["linkage.slope_rad"] == 0.1
    c = s.cycle()
    alpha, g, l, gamma = math.pi / 8, 9.81, 1.0, 0.1
    omega = 1 / math.tan(2 * alpha) * math.sqrt(4 * g / l * math.sin(alpha) * math.sin(gamma))
    assert abs(c.x0[c.names.index("dq0_rad_s")]) == pytest.approx(omega, abs=1e-9)
    assert c.spectral_radius == pytest.approx(math.cos(2 * alpha) ** 2, abs=1e-9)


def sweepable():
    """(built-in, a named number, two values of it) for every built-in that names numbers and
    reports a cycle."""
    out = []
    for name in BUILTINS:
        s = ob.load(name)
        if not s.params:
            continue
        p, v = next(iter(s.params.items()))
        out.append((name, p, v))
    return out


@pytest.mark.parametrize("name,param,value", sweepable())
def test_every_cycle_is_the_command_line_s(cli, name, param, value):
    # `sweep --param` is the command line's generic route to every system's cycle.
    a, b = value, (value * 1.01 if value else 1e-3)
    got = cli("sweep", "--scenario", name, "--param", f"{param}={a!r}:{b!r}:2", "--json")
    s = ob.load(name)
    for point in got["points"]:
        c = s.with_params({param: point["value"]}).cycle()
        want = point["cycle"]
        assert want is not None, point["error"]
        assert c.period_s == pytest.approx(want["period_s"], rel=0, abs=1e-12)
        assert c.names == [n for n, _ in want["start"]]
        assert np.allclose(c.x0, [v for _, v in want["start"]], rtol=0, atol=1e-12)
        assert np.allclose(c.multipliers, [complex(*m) for m in want["multipliers"]], rtol=0, atol=1e-12)
        assert c.map == want["map"]
        assert c.route == want["route"]
        assert c.unphysical == want["unphysical"]


ROUTES = {"variational", "transverse", "differences", "closed form"}


@pytest.mark.parametrize("name", BUILTINS)
def test_the_multipliers_by_differences_agree_with_the_system_s_own(name):
    # A second route that knows nothing of the system's method: central differences of the
    # return map that simulate() walks (h = 1e-5, returns integrated to 1e-12). Measured here:
    # at most 3e-6 apart (the simplest walker's, whose own two routes differ by 2e-6; the
    # compass LQR's transverse prediction against its nonlinear closed loop, 2e-6).
    c = ob.load(name).cycle()
    assert c.route in ROUTES
    own = c.multipliers
    by_differences = c.multipliers_by("differences")
    assert np.array_equal(c.multipliers_by(c.route), own)
    assert by_differences.dtype == np.complex128
    j = c.jacobian()
    assert j.shape == (len(by_differences),) * 2 and j.dtype == np.float64
    # (numpy's and nalgebra's eigensolvers differ by about 3e-10 on the planned compass's
    # near-zero multipliers, 1.4e-8 and 1.6e-5.)
    assert np.allclose(np.sort_complex(np.linalg.eigvals(j)), np.sort_complex(by_differences), atol=1e-8)
    # Sorted by modulus; compare as sets (each own multiplier has a near one).
    assert len(by_differences) >= len(own)
    for m in own:
        assert np.min(np.abs(by_differences - m)) < 1e-5 * max(1.0, abs(own[0]))


def test_a_route_the_cycle_has_not_says_which_it_has():
    c = ob.load("compass").cycle()
    with pytest.raises(ob.OrbitscopeError, match='"variational" or "differences"'):
        c.multipliers_by("transverse")
    with pytest.raises(ob.OrbitscopeError, match="h_rel"):
        c.jacobian(h_rel=0)
    with pytest.raises(ob.OrbitscopeError, match="tol"):
        c.jacobian(tol=1.0)
    with pytest.raises(ob.OrbitscopeError, match="tol"):
        ob.load("compass").simulate(3, tol=0.5)
    sw = ob.load("compass").sweep("walker.slope_rad", [0.04, 0.05])
    with pytest.raises(ob.OrbitscopeError, match="with_params"):
        sw.cycles[0].multipliers_by("differences")


def test_a_walk_at_another_tolerance_stays_on_the_same_walk():
    s = ob.load("simplest-walker")
    a = s.simulate(8, perturb={"dq1": 0.01})
    b = s.simulate(8, perturb={"dq1": 0.01}, tol=1e-12)
    assert not np.array_equal(a.z, b.z)
    assert np.allclose(a.z, b.z, rtol=0, atol=1e-7)


def test_a_sweep_is_the_command_line_s(cli):
    values = np.linspace(0.02, 0.09, 8)
    sw = ob.load("compass").sweep("walker.slope_rad", values)
    got = cli("sweep", "--scenario", "compass", "--param", "walker.slope_rad=0.02:0.09:8", "--json")
    assert np.allclose(sw.values, [p["value"] for p in got["points"]], rtol=0, atol=1e-15)
    want_rho = [max(math.hypot(*m) for m in p["cycle"]["multipliers"]) for p in got["points"]]
    assert np.allclose(sw.spectral_radius, want_rho, rtol=0, atol=1e-12)
    assert [c["kind"] for c in sw.crossings] == [c["kind"] for c in got["crossings"]]
    assert sw.crossings[0]["kind"] == "period doubling"
    assert sw.crossings[0]["at"] == pytest.approx(got["crossings"][0]["at"], abs=1e-12)
    assert sw.values.dtype == np.float64 and sw.leading.dtype == np.complex128
    assert len(sw) == 8 and all(isinstance(c, ob.Cycle) for c in sw.cycles)


def test_a_walk_of_returns_is_the_command_line_s(cli):
    got = cli("simulate", "--scenario", "bouncing-ball", "--steps", "6", "--perturb", "v=0.01", "--json")
    w = ob.load("bouncing-ball").simulate(6, perturb={"v": 0.01})
    assert w.coords == got["coords"]
    assert w.z.shape == (7, 2) and w.z.dtype == np.float64
    assert np.allclose(w.z, [s["z"] for s in got["steps"]], rtol=0, atol=1e-12)
    assert np.allclose(w.distances, [s["distance"] for s in got["steps"]], rtol=0, atol=1e-12)
    assert w.failed_at is None and len(w) == 7


@pytest.mark.parametrize(
    "name,first,last,rel",
    [
        # a real leading multiplier 0.616 far from the others (1.6e-5, 1.4e-8): the distance
        # shrinks by it from the second step on, until the integration's noise (1e-10)
        ("compass-planned", 4, 12, 1e-4),
        # the closed loop's 0.114 beside a complex pair of modulus 0.026: over three steps
        # the pair still moves the rate by (0.026/0.114)^3 ≈ 1 %
        ("compass-lqr", 3, 6, 1e-2),
    ],
)
def test_a_walk_shrinks_by_the_leading_multiplier(name, first, last, rel):
    # A second route: the multipliers (the linearization) against the simulated returns.
    s = ob.load(name)
    w = s.simulate(last, perturb={"dq1": 1e-4})
    rate = (w.distances[last] / w.distances[first]) ** (1 / (last - first))
    assert rate == pytest.approx(s.cycle().spectral_radius, rel=rel)


# Each system's own `basin` command (its own code: the compass's Taylor-tail exit, the
# linkages' rest and state-plane rules, the stick's closed loop) against the return map every
# caller walks, cell by cell, on the command line's default slice or a narrower one
# (--half-range) where the default holds no converged start.
@pytest.mark.parametrize(
    "name,grid,max_steps,half_range",
    [
        ("compass", 12, 30, None),
        ("simplest-walker", 8, 30, [0.05, 0.05]),
        ("compass-linkage", 8, 30, [0.3, 0.3]),
        ("torso-biped", 6, 20, [0.2, 0.2]),
        ("devil-stick", 6, 20, None),
    ],
)
def test_a_basin_is_the_command_line_s(cli, name, grid, max_steps, half_range):
    args = ["basin", "--scenario", name, "--grid", str(grid), "--max-steps", str(max_steps)]
    if half_range:
        args += ["--half-range", ",".join(map(str, half_range))]
    got = cli(*args, "--json")
    b = ob.load(name).basin(grid=grid, max_steps=max_steps, half_range=half_range)
    names = b.names
    want = np.array([[names.index(f) for f, _ in row] for row in got["fates"]])
    assert b.fates.shape == (grid, grid) and b.fates.dtype == np.int64
    assert np.array_equal(b.fates, want)
    assert np.array_equal(b.steps, np.array([[k for _, k in row] for row in got["fates"]]))
    assert np.allclose(b.x_offsets, got["x_offsets"], rtol=0, atol=1e-15)
    assert np.allclose(b.y_offsets, got["y_offsets"], rtol=0, atol=1e-15)
    assert b.counts == got["counts"]
    assert 0 < b.counts["converged"] < grid * grid


def test_a_one_coordinate_section_has_no_slice_but_walks():
    wheel = ob.load("rimless-wheel")
    with pytest.raises(ob.OrbitscopeError, match="one coordinate"):
        wheel.basin(grid=4)
    w = wheel.simulate(5, perturb={"dq0": 1e-4})
    assert w.coords == ["dq0 (rad/s)"] and w.failed_at is None
    # One coordinate: near the cycle the distance shrinks by |λ| = cos² 2α per strike (the
    # map's curvature moves the ratio by about 2.4e-5 at this distance).
    lam = wheel.cycle().spectral_radius
    assert np.allclose(w.distances[1:] / w.distances[:-1], lam, rtol=1e-4)


def test_writes_a_walk_whole(tmp_path):
    w = ob.load("compass").simulate(3)
    path = tmp_path / "walk.csv"
    w.to_csv(path)
    lines = path.read_text().splitlines()
    assert lines[0] == "step,q1,dq1,dq2,distance" and len(lines) == 5
    with pytest.raises(ob.OrbitscopeError):
        w.to_csv(tmp_path / "no such folder" / "walk.csv")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk.csv"]


@pytest.mark.parametrize(
    "call,words",
    [
        (lambda: ob.load("no-such-scenario"), "no-such-scenario"),
        (lambda: ob.load(), "needs a built-in name"),
        (lambda: ob.load("compass", toml="x"), "not both"),
        (lambda: ob.load(toml="[scenario]\nkind = 'nope'\n"), "kind"),
        (lambda: ob.load(toml="not toml ["), "<toml>"),
        (lambda: ob.load("compass").with_params({"walker.nope": 1.0}), "walker.slope_rad"),
        (lambda: ob.load("compass").with_params({"walker.leg_mass_kg": -1.0}), "leg_mass_kg"),
        (lambda: ob.load("compass").with_params({"walker.a_m": "long"}), "must be a number"),
        (lambda: ob.load("toy").basin(grid=4), "one coordinate"),
        (lambda: ob.load("toy").lqr(), "no input"),
        (lambda: ob.load("toy").sweep("x", [1.0, 2.0]), "no named parameters"),
        (lambda: ob.load("compass").simulate(0), "steps"),
        (lambda: ob.load("compass").simulate(3, perturb={"dq9": 0.1}), "dq1"),
        (lambda: ob.load("compass").simulate(3, perturb={"dq1": float("nan")}), "finite"),
        (lambda: ob.load("compass").sweep("walker.slope_rad", [0.05]), "2..="),
        (lambda: ob.load("compass").sweep("walker.slope_rad", [0.05, float("inf")]), "finite"),
        (lambda: ob.load("compass").sweep("walker.nope", [0.05, 0.06]), "walker.slope_rad"),
        (lambda: ob.load("compass").basin(grid=0), "grid"),
        (lambda: ob.load("compass").basin(max_steps=0), "max_steps"),
        (lambda: ob.load("compass").basin(axes=("dq1", "dq1")), "different"),
        (lambda: ob.load("compass").basin(axes=("dq1", "x")), "not a coordinate"),
        (lambda: ob.load("compass").basin(half_range=(0.1, -1.0)), "half_range"),
    ],
)
def test_errors_are_one_line_value_errors(call, words):
    with pytest.raises(ob.OrbitscopeError) as e:
        call()
    assert isinstance(e.value, ValueError)
    msg = str(e.value)
    assert words in msg and "\n" not in msg.strip(), msg


def test_with_params_keeps_the_original():
    s = ob.load("compass")
    t = s.with_params({"walker.slope_rad": 0.06})
    assert s.params["walker.slope_rad"] == 0.05 and t.params["walker.slope_rad"] == 0.06
    assert t.cycle().period_s != s.cycle().period_s
    assert "walker.slope_rad" in repr(t)


def test_long_calls_release_the_gil():
    s = ob.load("compass-lqr")
    done = threading.Event()
    worker = threading.Thread(target=lambda: (s.basin(grid=64, max_steps=50), done.set()))
    ticks = 0
    started = time.time()
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.time() - started
    # the main thread ran all along: a tick at least every 5 ms of the basin's
    assert elapsed > 0.1 and ticks > elapsed / 0.005, (ticks, elapsed)


def test_ctrl_c_stops_a_long_call():
    script = (
        "import orbitscope as ob, time\n"
        "print('ready', flush=True)\n"
        "t = time.time()\n"
        "try:\n"
        "    ob.load('compass').basin(grid=1024, max_steps=10000)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after', time.time() - t, flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    assert out.startswith("interrupted after"), out
    assert float(out.split()[-1]) < 5  # within a return of each start being walked


def test_the_stubs_name_every_call():
    import ast

    stub = ast.parse((pathlib.Path(ob.__file__).parent / "_native.pyi").read_text())
    stubbed = {
        node.name: {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        for node in stub.body
        if isinstance(node, ast.ClassDef)
    }
    functions = {n.name for n in stub.body if isinstance(n, ast.FunctionDef)}
    assert {"load", "scenarios"} <= functions
    for cls in (ob.Scenario, ob.Cycle, ob.Walk, ob.Sweep, ob.Basin):
        public = {n for n in dir(cls) if not n.startswith("_")}
        assert public <= stubbed[cls.__name__], (cls.__name__, public - stubbed[cls.__name__])
        for name in public:
            assert getattr(cls, name).__doc__, (cls.__name__, name)


def test_the_readme_s_command_prints_what_it_says():
    readme = (ROOT / "README.md").read_text()
    command = 'import orbitscope as ob; print(ob.load(\'compass\').cycle().period_s)'
    assert f'v/bin/python -c "{command}"' in readme
    out = subprocess.run([sys.executable, "-c", command], capture_output=True, text=True, check=True)
    assert f"prints `{out.stdout.strip()}`" in readme
    api = (ROOT / "python" / "README.md").read_text()
    assert f"c.period_s                     # {out.stdout.strip()}" in api


def test_the_api_guide_runs_as_shown(tmp_path, monkeypatch):
    # Every line of python/README.md's API block, run in order in a fresh folder; where a
    # line's comment shows a number of the engine's, the line gives it.
    api = (ROOT / "python" / "README.md").read_text()
    block = api.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)
    env: dict = {}
    for line in block.splitlines():
        code = line.split("  #", 1)[0].rstrip()
        if code:
            exec(code, env)
    assert env["c"].period_s == pytest.approx(0.732414844429073, abs=1e-15)
    assert env["w"].z.shape == (21, 3) and env["b"].fates.shape == (64, 64)
    lin, ctl = env["lin"], env["ctl"]
    assert lin.coords == ["I (rad²/s²)", "y (rad)", "dy (rad/s)"] and lin.inputs == ["hip torque (N·m)"]
    assert (lin.tau.shape, lin.A.shape, lin.B.shape) == ((2001,), (2001, 3, 3), (2001, 3, 1))
    assert (ctl.K.shape, ctl.P.shape) == ((2001, 1, 3), (2001, 3, 3))
    assert f"{ctl.rho:.3f}" == "0.181" and "0.181…" in api
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frame.png", "motion.csv", "walk.csv"]


@pytest.mark.parametrize("name", [n for n in BUILTINS if n not in ("compass-planned", "compass-limping")])
def test_a_walk_gives_the_motion_between_its_points(name, tmp_path):
    s = ob.load(name)
    w = s.simulate(4)
    n = len(w.state_names)
    assert w.x.shape == (len(w.t), n) and w.x.dtype == np.float64 and n >= 2
    assert w.t[0] == 0.0 and np.all(np.diff(w.t) >= 0)
    assert len(w.events) >= 4 and w.events[-1] == w.t[-1] and len(w.event_names) == len(w.events)
    # The start of the motion is the cycle's start (x0 names the same state).
    c = s.cycle()
    if w.state_names == c.names:
        assert np.allclose(w.x[0], c.x0, rtol=0, atol=1e-9)
    # Sampled on a grid: the same walk, dt apart between events.
    g = s.simulate(4, dt=0.005)
    assert np.array_equal(g.z, w.z)
    at_event = np.isin(g.t, g.events)
    inner = ~(at_event[1:] | at_event[:-1])
    assert inner.sum() > 100 and np.allclose(np.diff(g.t)[inner], 0.005, rtol=0, atol=1e-9)
    assert len(g.t) > len(w.t)
    path = tmp_path / "motion.csv"
    g.to_csv(path, motion=True)
    rows = path.read_text().splitlines()
    assert rows[0] == ",".join(["t_s", *g.state_names, "event"]) and len(rows) == len(g.t) + 1
    assert sum(float(r.rsplit(",", 1)[1]) == 1.0 for r in rows[1:]) == 2 * len(g.events)


def test_the_planned_compass_says_it_gives_its_points_only():
    w = ob.load("compass-planned").simulate(2)
    assert w.z.shape == (3, 3)
    with pytest.raises(ob.OrbitscopeError, match="points of its returns only"):
        w.t
    with pytest.raises(ob.OrbitscopeError, match="points of its returns only"):
        w.to_csv("never-written.csv", motion=True)
    with pytest.raises(ob.OrbitscopeError, match="points of its returns only"):
        ob.load("compass-planned").simulate(2, motion=True)
    with pytest.raises(ob.OrbitscopeError, match="not asked"):
        ob.load("compass").simulate(2, motion=False).x
    with pytest.raises(ob.OrbitscopeError, match="dt"):
        ob.load("compass").simulate(2, dt=0)


TRANSVERSE = ["compass", "compass-lqr", "devil-stick", "compass-linkage", "rimless-wheel", "simplest-walker", "torso-biped"]


@pytest.mark.parametrize("name", TRANSVERSE)
def test_the_transverse_linearization_integrates_to_its_monodromy(name):
    c = ob.load(name).cycle()
    tr = c.transverse()
    k, n, m = len(tr.tau), len(tr.coords), len(tr.inputs)
    assert tr.A.shape == (k, n, n) and tr.B.shape == (k, n, m) and tr.L.shape == (n, n)
    assert tr.A0.shape == (n, n) and tr.tau[0] == 0.0 and k >= 801
    assert tr.tau[-1] == pytest.approx(c.period_s, rel=1e-6)
    # A second route to A0 from the sampled A alone: Φ' = A Φ by Crank–Nicolson (second
    # order), then L Φ(T). Measured: 4e-6 (compass) to 9e-5 (the simplest walker's 3.9 s).
    phi = np.eye(n)
    for j in range(k - 1):
        h, a = tr.tau[j + 1] - tr.tau[j], 0.5 * (tr.A[j] + tr.A[j + 1])
        phi = np.linalg.solve(np.eye(n) - 0.5 * h * a, (np.eye(n) + 0.5 * h * a) @ phi)
    assert np.max(np.abs(tr.L @ phi - tr.A0)) < 2e-4 * max(1.0, np.max(np.abs(tr.A0)))
    assert np.allclose(np.sort_complex(np.linalg.eigvals(tr.A0)), np.sort_complex(tr.multipliers), atol=1e-9)
    if name in ("compass", "compass-linkage", "rimless-wheel", "simplest-walker"):
        # Passive cycles (the linearization is of the map whose multipliers the cycle gives):
        # the transverse monodromy's eigenvalues are the return map's multipliers, a third
        # route (the zero ones are the section's extra direction).
        for mu in c.multipliers[np.abs(c.multipliers) > 1e-6]:
            assert np.min(np.abs(tr.multipliers - mu)) < 1e-6


@pytest.mark.parametrize("name", ["compass", "compass-lqr", "devil-stick", "torso-biped"])
def test_an_lqr_s_gains_are_its_riccati_solution_s(name):
    s = ob.load(name)
    l = s.lqr()
    tr = s.cycle().transverse()
    k, n, m = len(l.tau), len(l.coords), len(l.inputs)
    assert l.K.shape == (k, m, n) and l.P.shape == (k, n, n) and m >= 1
    assert np.array_equal(l.tau, tr.tau)
    # K = R⁻¹ Bᵀ P at every sample, from the linearization's own B.
    want = np.einsum("ij,kjl->kil", np.diag(1.0 / l.R), np.einsum("kji,kjl->kil", tr.B, l.P))
    assert np.allclose(l.K, want, rtol=1e-9, atol=1e-9 * np.max(np.abs(want)))
    periods, residual = l.convergence
    assert residual < 1e-10 and periods >= 1
    assert l.rho < 1.0 and l.rho == pytest.approx(max(abs(l.closed_loop_multipliers)))


def test_the_lqr_is_the_one_the_closed_loop_runs():
    # compass-lqr's cycle reports the closed loop's transverse multipliers: the same design.
    c = ob.load("compass-lqr").cycle()
    assert c.route == "transverse"
    assert np.allclose(ob.load("compass-lqr").lqr().closed_loop_multipliers, c.multipliers, rtol=0, atol=1e-12)
    # The torso biped's and the stick's nonlinear closed loops (variational) against the
    # linear prediction: measured 1e-6 apart.
    for name in ["torso-biped", "devil-stick"]:
        s = ob.load(name)
        assert s.lqr().rho == pytest.approx(s.cycle().spectral_radius, rel=1e-4)


def test_a_passive_gait_with_a_motor_has_its_transverse_lqr():
    # The unstable passive gait (ρ = 1.198) stabilized through the hip motor: K = R⁻¹BᵀP with
    # the motor's B, the open loop's multipliers are the gait's, and a dear torque moves the
    # unstable multiplier λ to 1/λ (the expensive-control limit).
    root = pathlib.Path(__file__).resolve().parents[2]
    s = ob.load(str(root / "assets" / "examples" / "compass-linkage-hip-motor.toml"))
    c = s.cycle()
    rho = c.spectral_radius
    assert rho == pytest.approx(1.1984781558, rel=1e-8)
    tr = c.transverse()
    assert tr.inputs == ["u_hip (N·m)"] and tr.B.shape == (len(tr.tau), 3, 1)
    l = s.lqr()
    want = np.einsum("ij,kjl->kil", np.diag(1.0 / l.R), np.einsum("kji,kjl->kil", tr.B, l.P))
    assert np.allclose(l.K, want, rtol=1e-9, atol=1e-9 * np.max(np.abs(want)))
    # (The Riccati's open loop integrates the sampled A(τ): 3.4e-6 off the variational ρ.)
    assert max(abs(l.open_loop_multipliers)) == pytest.approx(rho, rel=1e-5)
    assert l.rho == pytest.approx(0.5738, abs=1e-4)
    assert s.lqr(r=[1e6]).rho == pytest.approx(1.0 / rho, rel=1e-2)


def test_a_dearer_torque_gives_smaller_gains_and_a_slower_closed_loop():
    s = ob.load("compass-lqr")
    cheap, dear = s.lqr(r=[0.01]), s.lqr(r=[10.0])
    assert list(cheap.R) == [0.01] and list(dear.R) == [10.0]
    assert np.max(np.abs(dear.K)) < np.max(np.abs(cheap.K))
    assert dear.rho > cheap.rho
    assert list(s.lqr(q=[2.0, 20.0, 2.0]).Q) == [2.0, 20.0, 2.0]


@pytest.mark.parametrize(
    "call,words",
    [
        (lambda: ob.load("compass").lqr(q=[1.0]), "Q takes 3 numbers"),
        (lambda: ob.load("compass").lqr(r=[-1.0]), "> 0"),
        (lambda: ob.load("devil-stick").lqr(r=[1.0]), "R takes 2 numbers"),
        (lambda: ob.load("simplest-walker").lqr(), "acts through motors"),
        (lambda: ob.load("kneed-walker").lqr(), "no input"),
        (lambda: ob.load("bouncing-ball").cycle().transverse(), "no transverse linearization"),
    ],
)
def test_lqr_and_transverse_errors_say_why(call, words):
    with pytest.raises(ob.OrbitscopeError, match=words):
        call()


def test_the_toy_s_cycle_is_its_closed_form_and_semi_stable():
    # The lecture's toy: v* = 2πn + π/2, T = π, P′(v*) = 1 in closed form; the simulated map
    # (the differences route) agrees, and the cycle attracts from above and repels below.
    s = ob.load("toy")
    c = s.cycle()
    v = 2 * math.pi * 1 + math.pi / 2
    assert (c.route, c.period_s, list(c.x0)) == ("closed form", math.pi, [0.0, v])
    assert c.multipliers[0] == pytest.approx(1.0, abs=1e-12)
    assert abs(c.multipliers_by("differences")[0] - 1.0) < 1e-7
    above, below = s.simulate(30, perturb={"dv": 0.01}), s.simulate(3, perturb={"dv": -0.01})
    assert np.all(np.diff(above.distances) < 0) and np.all(np.diff(below.distances) > 0)
    # Slowly, by the second order: δ ↦ δ + P″(v*)/2 δ² with P″(v*) = 2 cos v* − v* sin v* = −v*.
    assert above.distances[1] - above.distances[0] == pytest.approx(-v / 2 * 0.01**2, rel=2e-2)
    # Each reset is v ↦ v sin v: the simulated walk against the closed form.
    z = above.z[:, 0]
    assert np.allclose(z[1:], z[:-1] * np.sin(z[:-1]), rtol=0, atol=1e-9)
    assert np.allclose(np.diff(above.events), math.pi, atol=1e-9)


def test_a_long_walk_keeps_its_points_and_says_why_not_its_motion():
    # 2 million samples at most: 20 000 bounces of 0.2 s sampled every 1 ms would be 4 million.
    s = ob.load("bouncing-ball")
    w = s.simulate(20000, dt=1e-3)
    assert len(w.z) == 20001
    with pytest.raises(ob.OrbitscopeError, match="passed 2000000 samples"):
        w.t
    with pytest.raises(ob.OrbitscopeError, match="passed 2000000 samples"):
        s.simulate(20000, dt=1e-3, motion=True)
