#!/usr/bin/python3
"""FITPACK peers of bench_fit (scipy): LSQBivariateSpline on the uniform knots of a size x size
bicubic grid over the data's bounding box (the same spline space as mercator's fit), and
SmoothBivariateSpline asked for the residual sum N * rms^2 of mercator's least-squares fit at the
automatic mu (TARGET_RMS; it picks its own knots). Errors |s(x_i, y_i) - z_i| at the data points;
time is the median of `runs`; peak memory is this interpreter's (numpy and scipy loaded).
With `x y z u v` lines (a parameterized mesh, MESH names it in the rows) each coordinate is
fitted over (u, v) and the error is the distance |S(u_i, v_i) - P_i|; SmoothBivariateSpline gets
s = N rms^2 / 3 per coordinate, and its control points are given as x/y/z counts.
Last line `# equal-count M N`: the grid for mercator's fit at SmoothBivariateSpline's count, its
own (nx - 4) x (ny - 4) for heights; for meshes the grid of most control points, M <= N <= M + 2,
at most the mean count of the three coordinates.
Usage: fit_peers.py POINTS.txt SIZE TARGET_RMS [runs=5] [MESH]
       (POINTS: one `x y z` or `x y z u v` per line)"""
import resource
import statistics
import sys
import time
import warnings

import numpy as np
from scipy.interpolate import LSQBivariateSpline, SmoothBivariateSpline


def errors(spline, x, y, z):
    e = np.abs(spline.ev(x, y) - z)
    return e.max(), np.sqrt(np.mean(e * e))


def timed(runs, make):
    times, result = [], None
    for _ in range(runs):
        start = time.perf_counter()
        result = make()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def grid_at_most(count):
    """The M x N grid (4 <= M <= N <= M + 2) of most control points not above count."""
    best = (4, 4)
    for m in range(4, int(np.sqrt(count)) + 1):
        for n in range(m, m + 3):
            if best[0] * best[1] < m * n <= count:
                best = (m, n)
    return best


def mesh_rows(data, size, target_rms, runs, name):
    x, y, z, u, v = data
    n = len(u)
    box = [u.min(), u.max(), v.min(), v.max()]
    inner = np.arange(1, size - 3) / (size - 3)
    tu = box[0] + (box[1] - box[0]) * inner
    tv = box[2] + (box[3] - box[2]) * inner
    label = f"| {name} | {size} x {size}"
    for title, make in (
            ("scipy LSQBivariateSpline (same knots), per coordinate",
             lambda c: LSQBivariateSpline(u, v, c, tu, tv, bbox=box, kx=3, ky=3)),
            ("scipy SmoothBivariateSpline (s = N rms^2 / 3), per coordinate",
             lambda c: SmoothBivariateSpline(u, v, c, bbox=box, kx=3, ky=3,
                                             s=n * target_rms ** 2 / 3))):
        t, splines = timed(runs, lambda: [make(c) for c in (x, y, z)])
        d = np.sqrt(sum((s.ev(u, v) - c) ** 2 for s, c in zip(splines, (x, y, z))))
        counts = [len(s.get_coeffs()) for s in splines]
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"{label} | {title} | {'/'.join(map(str, counts))} | {1e3 * t:.1f} | {peak:.0f} |"
              f" {d.max():.4g} | {np.sqrt(np.mean(d * d)):.4g} |")
    m, n = grid_at_most(sum(counts) / 3)
    print(f"# equal-count {m} {n}")


def main():
    path, size, target_rms = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    runs = int(sys.argv[4]) if len(sys.argv) > 4 else 5
    data = np.loadtxt(path, unpack=True)
    if len(data) == 5:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mesh_rows(data, size, target_rms, runs, sys.argv[5] if len(sys.argv) > 5 else path)
        sys.stdout.flush()
        return
    x, y, z = data
    n = len(x)
    box = [x.min(), x.max(), y.min(), y.max()]
    inner = np.arange(1, size - 3) / (size - 3)
    tx = box[0] + (box[1] - box[0]) * inner
    ty = box[2] + (box[3] - box[2]) * inner
    label = f"| {n} | {size} x {size}"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t, s = timed(runs, lambda: LSQBivariateSpline(x, y, z, tx, ty, bbox=box, kx=3, ky=3))
        mx, rms = errors(s, x, y, z)
        coefficients = len(s.get_coeffs())
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"{label} | scipy LSQBivariateSpline (same knots) | {coefficients} | {1e3 * t:.1f} |"
              f" {peak:.0f} | {mx:.4g} | {rms:.4g} |")
        t, s = timed(runs, lambda: SmoothBivariateSpline(x, y, z, bbox=box, kx=3, ky=3,
                                                         s=n * target_rms ** 2))
        mx, rms = errors(s, x, y, z)
        coefficients = len(s.get_coeffs())
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"{label} | scipy SmoothBivariateSpline (s = N rms^2) | {coefficients} |"
              f" {1e3 * t:.1f} | {peak:.0f} | {mx:.4g} | {rms:.4g} |")
        knots_x, knots_y = s.get_knots()
        print(f"# equal-count {len(knots_x) - 4} {len(knots_y) - 4}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
