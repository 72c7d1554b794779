"""Resampling a log onto a uniform grid, and saying how far the stamps moved.

Controllers and middleware stamp samples unevenly: a ROS node's messages carry the time they
were read (jitter of a fraction of the period), a recorder drops a packet now and then, a bag
may hold messages out of order.  The derivative filter of the identification needs a fixed
step, so the log is interpolated onto ``t0 + k / rate``.  How far the original stamps lay from
the grid points (``max_shift``, ``rms_shift``) tells how much the interpolation had to bridge;
a gap of many periods is bridged too, but reported, because a spline across it is a guess.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

# A gap longer than this many median steps is reported in the notes.
GAP_STEPS = 5.0
# Samples a resampled log may hold: as many as a simulation records (2 million: 33 min at 1 kHz, some
# 100 MB per six-joint quantity; the identification of that many takes a minute)
MAX_SAMPLES = 2_000_000


def sorted_unique(t, arrays):
    """(t, arrays, number out of order, number of repeated stamps dropped).

    Stamps are sorted (stable), and of equal stamps the first is kept."""
    order = np.argsort(t, kind="stable")
    moved = int(np.count_nonzero(order != np.arange(t.size)))
    ts = t[order]
    keep = np.concatenate([[True], np.diff(ts) > 0])
    idx = order[keep]
    return ts[keep], {k: (None if v is None else v[idx]) for k, v in arrays.items()}, moved, int(t.size - idx.size)


def common_span(grid, ts):
    """(the part of ``grid`` inside the stamps ``ts``, points cut before, points cut after): no extrapolation.

    The one rule for two time bases (another log's grid, an aligned run): what lies beyond a log's
    first or last stamp is left out, within a slack of 1e-9 of the stamps' magnitude."""
    slack = 1e-9 * max(1.0, abs(ts[-1]))
    inside = (grid >= ts[0] - slack) & (grid <= ts[-1] + slack)
    before, after = int(np.count_nonzero(grid < ts[0] - slack)), int(np.count_nonzero(grid > ts[-1] + slack))
    return np.clip(grid[inside], ts[0], ts[-1]), before, after


def _grid(ts, rate, t):
    if t is not None:
        grid = np.asarray(t, dtype=float)
        if grid.ndim != 1 or grid.size < 2 or np.any(np.diff(grid) <= 0):
            raise ValueError("t: expected increasing time stamps (samples,) to resample onto")
        kept, before, after = common_span(grid, ts)
        if kept.size < 2:
            raise ValueError(f"t: the grid [{grid[0]:.6g}, {grid[-1]:.6g}] s and the log's stamps "
                             f"[{ts[0]:.6g}, {ts[-1]:.6g}] s have fewer than two points in common (no extrapolation)")
        return kept, float(1.0 / np.median(np.diff(grid))), (before, after)
    rate = float(rate)
    if not np.isfinite(rate) or rate <= 0:
        raise ValueError(f"resample: the rate must be a positive number of Hz, got {rate!r}")
    span = ts[-1] - ts[0]
    wanted = np.floor(span * rate * (1 + 1e-12)) + 1          # a float: a rate of 1e300 gives inf, not an error
    if wanted > MAX_SAMPLES:
        raise ValueError(f"resample: {rate:g} Hz over the log's {span:.6g} s is {wanted:.3g} samples, more than the "
                         f"{MAX_SAMPLES:,} a resampled log holds; resample at a lower rate")
    count = int(wanted)
    if count < 2:
        raise ValueError(f"resample: {rate:g} Hz gives fewer than two samples over the log's "
                         f"{ts[-1] - ts[0]:.6g} s")
    return ts[0] + np.arange(count) / rate, rate, (0, 0)


def _shifts(ts, grid):
    """Distance of every original stamp within the grid's span to its nearest grid point (s).

    (Stamps after the last grid point, less than a step of the log's tail, are dropped, not moved.)"""
    ts = ts[(ts >= grid[0]) & (ts <= grid[-1])]
    right = np.clip(np.searchsorted(grid, ts), 1, grid.size - 1)
    return np.minimum(np.abs(ts - grid[right - 1]), np.abs(grid[right] - ts))


def resample_log(log, rate=None, t=None):
    """The body of :meth:`nedyn.Log.resample` (see there)."""
    from scipy.interpolate import CubicSpline

    if (rate is None) == (t is None):
        raise ValueError("resample: give either rate (Hz) or t (the stamps to resample onto)")
    ts, arrays, moved, dropped = sorted_unique(np.asarray(log.t, dtype=float), {**log.arrays(), "wrench": log.wrench})
    if ts.size < 4:
        raise ValueError(f"resample: {ts.size} distinct stamps are too few to interpolate")
    grid, rate, cut = _grid(ts, rate, t)
    out = {}
    for name, x in arrays.items():
        if x is None:
            out[name] = None
        elif name in ("tau", "wrench"):
            out[name] = np.column_stack([np.interp(grid, ts, x[:, j]) for j in range(x.shape[1])])
        else:
            out[name] = CubicSpline(ts, x, axis=0)(grid)
    shift = _shifts(ts, grid)
    dt = np.diff(ts)
    step = float(np.median(dt))
    info = dict(rate=rate, max_shift=float(shift.max()), rms_shift=float(np.sqrt(np.mean(shift ** 2))),
                step=step, largest_gap=float(dt.max()), sorted=moved, dropped=dropped,
                samples_in=int(log.t.size), samples_out=int(grid.size), cut=cut)
    note = (f"resampled {log.t.size} samples onto {grid.size} at {rate:g} Hz (positions and rates by cubic "
            f"splines, torques linearly): stamps moved by up to {1e3 * info['max_shift']:.3g} ms "
            f"(rms {1e3 * info['rms_shift']:.3g} ms; original step {1e3 * step:.3g} ms)")
    if any(cut):
        note += (f"; {cut[0]} grid points before and {cut[1]} after the log's stamps [{ts[0]:.6g}, {ts[-1]:.6g}] s "
                 "left out (the common span; no extrapolation)")
    if moved:
        note += f"; {moved} samples out of order were sorted"
    if dropped:
        note += f"; {dropped} repeated stamps dropped (the first kept)"
    if info["largest_gap"] > GAP_STEPS * step:
        k = int(np.argmax(dt))
        note += (f"; a gap of {1e3 * info['largest_gap']:.3g} ms after t = {ts[k]:.6g} s was bridged by "
                 "interpolation (check the log there)")
    return replace(log, t=grid, notes=log.notes + (note,), resampling=info, **out)
