"""Two runs of the same motion brought onto one time base: the loaded and the unloaded run of a calibration.

Two recordings of one programmed motion never start at the same instant: a recorder is started
by hand, RTDE's ``timestamp`` counts from the controller's start, a bag's first message comes
when it comes.  So the runs are aligned, not assumed aligned:

1. Each run's time counts from its own first stamp.
2. A constant shift ``s`` (unloaded(t + s) = loaded(t)) is estimated from the joint positions:
   first to a sample, as the lag of least mean squared difference over the overlap (computed
   for every lag at once with FFTs; lags leaving less than half of the shorter run are not
   considered), then to a fraction of a sample by minimising the same mean square over a
   continuous shift, the unloaded positions interpolated by cubic splines.
3. The common time span of the two runs (in the loaded run's time) is kept: loaded samples
   outside it are dropped, and the unloaded run is interpolated onto the loaded run's stamps
   inside it (:func:`nedyn.logs.resample.resample_log`: positions by splines, torques linearly).
4. The residual mismatch of the positions after alignment is measured per joint; a run that is
   not the same motion (rms difference above :data:`SAME_MOTION` on any joint) is refused.

A shift below 1 % of a step between runs with the same stamps is taken as none (nothing
interpolated).  Everything done is said in the notes and in :func:`align_runs`'s info.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from nedyn.logs.log import Log
from nedyn.logs.resample import resample_log

SAME_MOTION = 0.01          # rad (or m): rms position difference per joint allowed after alignment
MIN_OVERLAP = 0.5           # fraction of the shorter run a candidate lag must leave overlapping
NO_SHIFT = 0.01             # fraction of a step below which a shift between equal stamps is none


def _uniform(t, q, step):
    grid = np.arange(int(np.floor((t[-1] - t[0]) / step)) + 1) * step
    return np.column_stack([np.interp(grid + t[0], t, q[:, j]) for j in range(q.shape[1])])


def coarse_shift(x: np.ndarray, y: np.ndarray) -> int:
    """The lag k (samples) minimising the mean of |x[i] - y[i + k]|^2 over the overlap of two series (N, J), (M, J)."""
    N, M = x.shape[0], y.shape[0]
    size = 1
    while size < N + M:
        size *= 2
    corr = np.zeros(size)
    for j in range(x.shape[1]):          # sum_i x[i] y[i + k] for every k, by FFT
        corr += np.fft.irfft(np.conj(np.fft.rfft(x[:, j], size)) * np.fft.rfft(y[:, j], size), size)
    lags = np.arange(-(N - 1), M)
    cross = corr[lags % size]
    sx = np.concatenate([[0.0], np.cumsum(np.sum(x ** 2, axis=1))])
    sy = np.concatenate([[0.0], np.cumsum(np.sum(y ** 2, axis=1))])
    lo, hi = np.maximum(0, -lags), np.minimum(N, M - lags)      # overlap i in [lo, hi)
    count = hi - lo
    score = (sx[hi] - sx[lo] + sy[hi + lags] - sy[lo + lags] - 2.0 * cross) / np.maximum(count, 1)
    score[count < max(MIN_OVERLAP * min(N, M), 2)] = np.inf
    return int(lags[int(np.argmin(score))])


def estimate_shift(t_a: np.ndarray, q_a: np.ndarray, t_b: np.ndarray, q_b: np.ndarray) -> float:
    """s (s) with run b at t + s matching run a at t, both times counted from their first stamps (see the module
    docstring: to a sample by least squares over all lags, then to a fraction of one)."""
    import scipy.optimize
    from scipy.interpolate import CubicSpline

    step = float(np.median(np.diff(t_a)))
    lag = coarse_shift(_uniform(t_a, q_a, step), _uniform(t_b, q_b, step)) * step
    spline = CubicSpline(t_b, q_b, axis=0)

    def mismatch(s):
        inside = (t_a + s >= t_b[0]) & (t_a + s <= t_b[-1])
        return float(np.mean((q_a[inside] - spline(t_a[inside] + s)) ** 2)) if inside.sum() > 1 else np.inf

    res = scipy.optimize.minimize_scalar(mismatch, bounds=(lag - 1.5 * step, lag + 1.5 * step), method="bounded",
                                         options=dict(xatol=1e-6 * step))
    return float(res.x)


def _same_stamps(a, b):
    return a.size == b.size and np.allclose(a - a[0], b - b[0], rtol=0, atol=1e-9 + 1e-9 * abs(a[-1] - a[0]))


def align_runs(loaded: Log, unloaded: Log, tolerance: float = SAME_MOTION) -> tuple[Log, Log, dict[str, Any]]:
    """(loaded, unloaded, info): the two runs on the loaded run's stamps over their common span (module docstring).

    Both logs hold the same joints in the same order (:meth:`Log.for_robot`).  ``info``: ``shift``
    (s, unloaded(t + shift) = loaded(t), times from each run's first stamp), ``span`` (s, in the
    loaded run's time), ``dropped`` (loaded samples outside the span, at the start and the end),
    ``rms`` and ``peak`` (the position difference per joint after alignment, rad or m), ``note``.
    ValueError when the runs are not the same motion after alignment.
    """
    ta, tb = np.asarray(loaded.t, dtype=float), np.asarray(unloaded.t, dtype=float)
    step = float(np.median(np.diff(ta)))
    shift = estimate_shift(ta - ta[0], loaded.q, tb - tb[0], unloaded.q)
    exact = abs(shift) < NO_SHIFT * step and _same_stamps(ta, tb)
    if exact:
        shift, moved = 0.0, replace(unloaded, t=ta.copy())
    else:
        moved = replace(unloaded, t=tb - tb[0] - shift + ta[0])
    start, stop = max(ta[0], moved.t[0]), min(ta[-1], moved.t[-1])
    keep = (ta >= start - 1e-9 * step) & (ta <= stop + 1e-9 * step)
    if keep.sum() < 2:
        raise ValueError("tau_unloaded: the loaded and unloaded runs do not overlap in time after aligning them")
    trimmed = loaded if keep.all() else loaded.take(keep)
    if not exact:
        moved = resample_log(moved, t=trimmed.t)
    diff = trimmed.q - moved.q
    rms, peak = np.sqrt(np.mean(diff ** 2, axis=0)), np.max(np.abs(diff), axis=0)
    first = np.flatnonzero(keep)
    dropped = (int(first[0]), int(ta.size - 1 - first[-1]))
    info = dict(shift=shift, span=(float(trimmed.t[0]), float(trimmed.t[-1])), dropped=dropped, rms=rms, peak=peak,
                tolerance=tolerance)
    worst = int(np.argmax(rms))
    names = loaded.joint_names or tuple(f"{j + 1}" for j in range(loaded.n))
    if rms[worst] > tolerance:
        raise ValueError(f"tau_unloaded: the loaded and unloaded runs are not the same motion: joint "
                         f"'{names[worst]}' differs by {rms[worst]:.3g} rad (or m) rms, {peak[worst]:.3g} peak, after "
                         f"aligning them (shift {1e3 * shift:.4g} ms); the same motion agrees within "
                         f"{tolerance:g} rms")
    info["note"] = (f"runs aligned: the unloaded run shifted by {1e3 * shift:.4g} ms (estimated from the joint "
                    f"positions to a fraction of a sample), common span {info['span'][0]:.6g} to "
                    f"{info['span'][1]:.6g} s ({dropped[0]} + {dropped[1]} loaded samples outside it dropped); "
                    f"positions then differ by at most {1e3 * rms.max():.3g} mrad rms ({1e3 * peak.max():.3g} peak, "
                    f"joint '{names[worst]}'; tolerance {1e3 * tolerance:g} mrad)")
    trimmed = replace(trimmed, notes=trimmed.notes + (info["note"],))
    return trimmed, replace(moved, t=trimmed.t), info
