"""What a call from Python costs beyond the Rust work it runs (README "Speed", docs/python.md).

    python python/bench/overhead.py [CALLS]     # after pip install ./python (release profile)

On the embedded 720-step record at 17 depths, for :meth:`octcd.Planner.plan` (DP and MPC),
:meth:`octcd.Planner.soft` and the functions :func:`octcd.plan` and :func:`octcd.soft` (which
keep their planner between calls), it runs CALLS calls of each (default 3000) in a loop, as an
optimizer would, and compares the loop's time with the seconds the extension measured around
the library's work in each call (``Planner.last_work_s``: cells, planner, exact evaluation and
the path's rows; for ``soft``, cells and the soft DP). What is left is the calls' overhead:
the Python layer, the arguments, the numpy arrays, the result's objects, and freeing the last
result. The loops run in blocks of 100 calls that take turns, so that a slow moment of the
machine falls on all of them, after 200 calls of each as warm-up.

Last, ``Planner.plan(design, report=True)`` (the whole ``plan --json`` as Python objects)
against a plain ``Planner.plan(design)``: the ratio of their walls, which issue 28 bounds by 2.
"""

import argparse
import time

import octcd

BLOCK = 100


def timed(calls, repeats):
    """For each call: the seconds per call of the loop and of the work in it."""
    walls = [0.0] * len(calls)
    works = [0.0] * len(calls)
    for _ in range(max(1, repeats // BLOCK)):
        for i, (call, planner) in enumerate(calls):
            work = 0.0
            start = time.perf_counter()
            for _ in range(BLOCK):
                call()
                work += planner.last_work_s
            walls[i] += time.perf_counter() - start
            works[i] += work
    n = max(1, repeats // BLOCK) * BLOCK
    return [(wall / n, work / n) for wall, work in zip(walls, works)]


def main(repeats=3000):
    field = octcd.default_field()
    design = octcd.Design(19.0, 650.0, 28.0)
    x = design.to_array(octcd.PAPER_VARS)
    dp, mpc = octcd.Planner(field, planner="dp"), octcd.Planner(field, planner="mpc")
    octcd.plan(field, design, planner="dp")
    octcd.soft(field, x)
    # the planners the functions keep, whose last_work_s their calls set
    kept = field._planners
    plan_fn = next(p for key, p in kept.items() if key[0] == "dp")
    soft_fn = next(p for key, p in kept.items() if key[0] == "soft")
    calls = {
        "Planner.plan, DP": (lambda: dp.plan(design), dp),
        "Planner.plan, MPC T = 2": (lambda: mpc.plan(design), mpc),
        "Planner.soft": (lambda: dp.soft(x), dp),
        "octcd.plan(field, design, planner='dp')": (lambda: octcd.plan(field, design, planner="dp"), plan_fn),
        "octcd.soft(field, x)": (lambda: octcd.soft(field, x), soft_fn),
    }
    timed(list(calls.values()), 200)
    print(f"720 x 17, {repeats} calls each, per call")
    for name, (wall, work) in zip(calls, timed(list(calls.values()), repeats)):
        overhead = wall - work
        print(f"{name:42s} wall {1e6 * wall:7.1f} us, work {1e6 * work:7.1f} us: overhead "
              f"{1e6 * overhead:5.1f} us = {100 * overhead / work:4.1f}% of the work")
    pair = [(lambda: dp.plan(design), dp), (lambda: dp.plan(design, report=True), dp)]
    (plain, _), (whole, _) = timed(pair, max(100, repeats // 3))
    print(f"{'Planner.plan, DP, report=True':42s} wall {1e6 * whole:7.1f} us: "
          f"{whole / plain:4.2f} x the plain plan's {1e6 * plain:7.1f} us")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="What a call from Python costs beyond its work.")
    parser.add_argument("calls", nargs="?", type=int, default=3000, help="calls of each (default 3000)")
    main(parser.parse_args().calls)
