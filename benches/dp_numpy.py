"""The exact DP of docs/model.md §7 in vectorized numpy: the reference of the DP's speed.

`cargo bench --bench plan` writes the cells of a design (the arrays the Rust recursion reads)
to a file and runs this script on it, in the same run as its own timing; the script plans,
checks nothing itself, and prints one JSON line: the best time of `--repeats` plans, in
seconds, and the path's value (the Rust bench compares it with its own plan's).

The recursion is the Rust one's, step by step (it is sequential in time) and vectorized over
the n x n moves of each step: candidate = value of the predecessor - P_HD - P_CD, the slew
mask and its override, the first (shallowest) best predecessor, the shallowest best final
depth, then the trace back.

    python benches/dp_numpy.py CELLS.bin [--repeats 5]

CELLS.bin: a little-endian header of u64 steps, u64 depths, f64 hold pump per speed rise
(kW per m/s), f64 slew limit; then the f64 arrays p_oct [K*n], speed [K*n], fill [K*n],
change_pump [n*n, (to, from)], and the u8 arrays allowed [K*n], slew_may_bind [K].
"""

import argparse
import json
import struct
import time

import numpy as np


def read(path):
    with open(path, "rb") as f:
        data = f.read()
    steps, n, hold, limit = struct.unpack_from("<QQdd", data, 0)
    at = 32
    cells = steps * n

    def take(dtype, count):
        nonlocal at
        array = np.frombuffer(data, dtype=dtype, count=count, offset=at)
        at += array.nbytes
        return array

    p_oct = take("<f8", cells).reshape(steps, n)
    speed = take("<f8", cells).reshape(steps, n)
    fill = take("<f8", cells).reshape(steps, n)
    change = take("<f8", n * n).reshape(n, n)
    allowed = take("u1", cells).reshape(steps, n).astype(bool)
    slew = take("u1", steps).astype(bool)
    return p_oct, speed, fill, change, allowed, slew, hold, limit


def plan(p_oct, speed, fill, change, allowed, slew, hold, limit):
    """The optimal path: one depth index per step."""
    steps, n = p_oct.shape
    rows = np.arange(n)
    back = np.zeros((steps, n), dtype=np.int64)
    value = np.where(allowed[0], p_oct[0], -np.inf)
    for k in range(1, steps):
        # [to, from]: what a move from each depth at k-1 to each at k leaves.
        candidate = (
            value[None, :]
            - hold * np.maximum(speed[k][:, None] - speed[k - 1][None, :], 0.0)
            - change
        )
        if slew[k]:
            within = np.abs(fill[k][:, None] - fill[k - 1][None, :]) <= limit
            masked = np.where(within, candidate, -np.inf)
            # The override: without a permitted move into an allowed cell, every move counts.
            if np.any(allowed[k] & (masked.max(axis=1) > -np.inf)):
                candidate = masked
        arg = candidate.argmax(axis=1)
        back[k] = arg
        value = np.where(allowed[k], candidate[rows, arg] + p_oct[k], -np.inf)
    path = np.empty(steps, dtype=np.int64)
    path[-1] = int(value.argmax())
    for k in range(steps - 1, 0, -1):
        path[k - 1] = back[k, path[k]]
    return path


def mean_net_power(p_oct, speed, change, hold, path):
    """P(upsilon) of the path, kW (docs/model.md §7)."""
    k = np.arange(len(path))
    total = p_oct[k, path].sum()
    rise = np.maximum(speed[k[1:], path[1:]] - speed[k[:-1], path[:-1]], 0.0)
    total -= (hold * rise).sum() + change[path[1:], path[:-1]].sum()
    return total / len(path)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("cells")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    p_oct, speed, fill, change, allowed, slew, hold, limit = read(args.cells)
    best = float("inf")
    for _ in range(args.repeats):
        start = time.perf_counter()
        path = plan(p_oct, speed, fill, change, allowed, slew, hold, limit)
        best = min(best, time.perf_counter() - start)
    value = mean_net_power(p_oct, speed, change, hold, path)
    print(json.dumps({"seconds": best, "mean_net_power_kw": value, "numpy": np.__version__}))


if __name__ == "__main__":
    main()
