"""What a call from Python costs beyond the engine's own work."""

import statistics
import time
import timeit

import orbitscope as ob


def test_a_call_costs_microseconds():
    s = ob.load("compass")
    n = 20000
    per_call_s = min(timeit.repeat(lambda: s.kind, number=n, repeat=5)) / n
    assert per_call_s < 5e-6, per_call_s


def test_a_cycle_costs_what_the_engine_takes():
    s = ob.load("compass")
    s.cycle()  # warm: the first call pays for the page faults
    walls, inside = [], []
    for _ in range(30):
        t = time.perf_counter()
        c = s.cycle()
        walls.append(time.perf_counter() - t)
        inside.append(c.seconds)
    wall, engine = statistics.median(walls), statistics.median(inside)
    print(f"cycle(): {wall * 1e3:.3f} ms from Python, {engine * 1e3:.3f} ms in the engine")
    assert wall <= 1.1 * engine, (wall, engine)


def test_a_basin_runs_on_every_core_as_the_command_line_s(cli):
    # The same return map, the same rayon rows: from Python the basin takes what the command
    # line's own timing says (measured on 2 cores: 0.43–0.44 s against 0.42 s for 32 × 32;
    # with one thread 0.78 s against 0.84 s). Best of three each way, a 1.3× margin for a
    # busy machine.
    s = ob.load("kneed-walker")
    args = ["basin", "--scenario", "kneed-walker", "--grid", "24", "--max-steps", "30", "--json"]
    engine = min(cli(*args)["seconds"] for _ in range(3))
    walls = []
    for _ in range(3):
        t = time.perf_counter()
        s.basin(grid=24, max_steps=30)
        walls.append(time.perf_counter() - t)
    print(f"basin 24x24: {min(walls):.3f} s from Python, {engine:.3f} s in the command line")
    assert min(walls) <= 1.3 * engine, (walls, engine)
