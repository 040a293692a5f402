"""What a call from Python costs beyond the Rust work it runs (README "Speed", docs/python.md).

    python python/bench/overhead.py            # after pip install ./python (release profile)

For `plan` on the embedded 720-step record at 17 depths (DP and MPC), and for `soft`, it times
many calls and compares the wall time of each with the seconds the extension measured around
the command's own work (reading the field from its cache, the planning grid, cells, planner,
evaluation: what the command line's `timing_s` covers), and for `soft` with the plan's work.
The overhead is what is left: flag building and parsing, numpy arrays, JSON, dataclasses.
"""

import statistics
import sys
import time

import octcd


def timed(call, repeats):
    walls, works = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        result = call()
        walls.append(time.perf_counter() - start)
        works.append(getattr(result, "work_s", None))
    return walls, works


def main(repeats=2000):
    field = octcd.default_field()
    for planner in ("dp", "mpc"):
        call = lambda: octcd.plan(field, planner=planner)  # noqa: E731
        raw = lambda: octcd._octcd.plan(field._field, ["--planner", planner], False)  # noqa: E731
        timed(call, 100)  # warm up: the field's resampling is cached after the first call
        walls, works = timed(call, repeats)
        raws, _ = timed(raw, repeats)
        wall, work, ext = statistics.median(walls), statistics.median(works), statistics.median(raws)
        print(f"plan --planner {planner}, 720 x 17: wall {1e6 * wall:.1f} us; the extension's call "
              f"{1e6 * ext:.1f} us, of which the command's work {1e6 * work:.1f} us; overhead "
              f"{1e6 * (wall - work):.1f} us = {100 * (wall - work) / work:.1f}% of the work "
              f"(Python's part {1e6 * (wall - ext):.1f} us, the extension's "
              f"{1e6 * (ext - work):.1f} us)")
    call = lambda: octcd.soft(field, octcd.Design.base())  # noqa: E731
    timed(call, 100)
    walls, _ = timed(call, repeats)
    print(f"soft, 720 x 17: wall {1e6 * statistics.median(walls):.1f} us per (value, gradient)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
