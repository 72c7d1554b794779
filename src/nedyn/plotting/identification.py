"""Figures of payload identification: measured against predicted load torques."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from nedyn.identification.report import markdown
from nedyn.io import atomic_write, check_writable, save_figure
from nedyn.plotting.core import pyplot

if TYPE_CHECKING:
    from collections.abc import Sequence

    from matplotlib.figure import Figure

    from nedyn.identification.estimate import PayloadEstimate
    from nedyn.identification.load_data import LoadData


def plot_torque_fit(estimate: PayloadEstimate, which: str = "fit", joints: Sequence[int] | None = None,
                    title: str | None = None) -> Figure:
    """The load's joint torques, measured and predicted by the identified payload, with the error.

    Parameters
    ----------
    estimate : nedyn.PayloadEstimate
    which : {"fit", "validation"}
        The identification data or the validation trajectory (after :meth:`PayloadEstimate.validate`).
    joints : sequence of int, optional
        0-based joints to show; default those the load's torque reaches.
    """
    if which == "validation":
        if estimate.validation is None:
            raise ValueError("which='validation': call estimate.validate(...) first")
        v = estimate.validation
        t, meas, pred = v["t"], v["measured"], v["predicted"]
    elif which == "fit":
        t, meas, pred = estimate.t, estimate.measured, estimate.predicted
    else:
        raise ValueError(f"which: expected 'fit' or 'validation', got {which!r}")
    if joints is None:
        joints = [j for j in range(meas.shape[1]) if np.any(pred[:, j] != 0) or np.any(meas[:, j] != 0)]
    plt = pyplot()
    fig, axes = plt.subplots(len(joints), 1, figsize=(8, 1.7 * len(joints) + 0.8), sharex=True, squeeze=False)
    for ax, j in zip(axes[:, 0], joints, strict=True):
        ax.plot(t, meas[:, j], color="0.6", lw=0.8, label="measured")
        ax.plot(t, pred[:, j], color="C0", lw=1.2, label="predicted")
        ax.plot(t, meas[:, j] - pred[:, j], color="C3", lw=0.6, label="error")
        ax.set_ylabel(f"joint {j + 1}\n[N m]")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize="small", ncol=3, loc="upper right")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title or f"Payload torques on {estimate.body_name}: "
                          f"{'identification data' if which == 'fit' else 'validation trajectory'}")
    fig.tight_layout()
    return fig


def write_report(est: PayloadEstimate, directory: str, force: bool = False, extra_lines: Sequence[str] = (),
                 load_data: LoadData | None = None, configured: LoadData | None = None,
                 inputs: Sequence[str] = ()) -> list[str]:
    """Write ``report.md`` (the sign-off report of :mod:`nedyn.identification.report`), ``torques.png`` (and
    ``validation.png``) into ``directory``; returns the paths.

    ``load_data``: the load data written for the controller; ``configured``: those on the controller now
    (shown beside the estimate); ``inputs``: the files read (listed with their sha256).  Nothing is
    written when any of the outputs exists and ``force`` is false.
    """
    names = ["torques.png"] + (["validation.png"] if est.validation is not None else [])
    paths = [os.path.join(directory, n) for n in names]
    report = os.path.join(directory, "report.md")
    check_writable(paths + [report], force)
    import matplotlib.pyplot as plt

    for path, which in zip(paths, ("fit", "validation"), strict=False):     # validation.png only after validate()
        fig = plot_torque_fit(est, which)
        save_figure(fig, path, force=force, dpi=100)
        plt.close(fig)
    text = markdown(est, paths, load_data=load_data, configured=configured, inputs=inputs)
    if extra_lines:
        text += "\n" + "\n".join(extra_lines) + "\n"
    atomic_write(report, text, force)
    return [report] + paths
