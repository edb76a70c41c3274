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
