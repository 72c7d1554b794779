"""The sign-off report of a payload identification (Markdown): what was found, how sure, against what.

Sections: the verdict; the estimate with its standard deviations (beside the load data configured
on the controller now, when given); the load data for the controller with each field's standard
deviation in the vendor's units; the rated payload and the margins; the fit checks; the torque
source; the alignment of the two runs; the residuals; the validation on a second run (residual rms
before -- no payload, or the configured one -- and after, with the estimate); the files read with
their sha256 and nedyn's version; the method.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from nedyn import __version__
from nedyn.io import file_sha256

_UNITS = {"mass": "kg", "com_x": "m", "com_y": "m", "com_z": "m"}


def _fmt(x):
    return "—" if x is None or not np.isfinite(x) else f"{x:.6g}"


def _verdict(est):
    d = est.diagnostics or {}
    if "systematic" not in d:
        return []
    if est.fit_ok:
        return [f"**Fit check: passed** (the residual that follows the motion is {100 * d['systematic']:.3g} % of the "
                f"load's torque, limit {100 * d['threshold']:.3g} %; within the rated payload and a body's bounds)."]
    return ["**Fit check: FAILED — do not use these numbers.**", ""] + [f"- {w}" for w in est.warnings]


def _configured_values(est, configured):
    """The configured load data's ten quantities in the estimate's frame (or None when they cannot be compared)."""
    from nedyn.identification.frames import vector
    from nedyn.identification.load_data import load_data_inertia

    frame = configured.frame if configured.frame not in (None, "") else est.frame
    mass, com, inertia = load_data_inertia(configured)
    note = ""
    if frame not in (None, est.frame):      # both frames are on the carrying body: a rigid change of frame
        try:
            _, pose = est._pose(frame)
        except ValueError as exc:
            return None, f"configured load data are in frame '{frame}', the estimate in '{est.frame}': not compared " \
                         f"({exc})"
        rel = np.linalg.solve(est.frame_pose, pose)            # the configured frame in the estimate's
        com, inertia = rel[:3, :3] @ com + rel[:3, 3], rel[:3, :3] @ inertia @ rel[:3, :3].T
        note = f"configured load data written in frame '{frame}', compared here in frame '{est.frame}'"
    return dict(zip(est.values, vector(mass, com, inertia), strict=True)), note


def _estimate_table(est, configured):
    values, std = est.values, est.std
    conf, why = _configured_values(est, configured) if configured is not None else (None, "")
    head = "| quantity | estimate | std | unit |" if conf is None else \
        "| quantity | estimate | std | configured | difference / std | unit |"
    lines = ["## Estimate", "", head, "|---" * (4 if conf is None else 6) + "|"]
    for name in values:
        unit = _UNITS.get(name, "kg m^2")
        if name not in est.identifiable:
            lines.append(f"| {name} | not identifiable | — |" + (" — | — |" if conf is not None else "") + f" {unit} |")
            continue
        row = f"| {name} | {_fmt(values[name])} | {_fmt(std[name])} |"
        if conf is not None:
            z = (values[name] - conf[name]) / std[name] if std[name] > 0 else np.nan
            row += f" {_fmt(conf[name])} | {_fmt(z)} |"
        lines.append(row + f" {unit} |")
    frame = est.frame or est.body_name
    lines += ["", f"Centre of mass in frame '{frame}'; inertia about the centre of mass, that frame's axes. "
              "Standard deviations from a HAC covariance (they hold for residuals correlated in time)."]
    if why:
        lines.append(why + ".")
    if configured is not None:
        lines.append(f"Configured load data ({configured.vendor}): the text read from the controller"
                     + (f"; {configured.note}" if configured.note else "") + ".")
    return lines + [""]


def _load_data_section(load):
    if load is None:
        return []
    lines = [f"## Load data for the controller ({load.vendor})", "", "```", load.text().rstrip(), "```", "",
             "| field | value | std |", "|---|---|---|"]
    for key, value in load.fields.items():
        if key in ("frame", "rpy"):
            continue
        std = (load.std or {}).get(key)
        show = (lambda v: ", ".join(_fmt(x) for x in v)) if isinstance(value, list) else _fmt
        lines.append(f"| {key} | {show(value)} | {show(std) if std is not None else '—'} |")
    lines += ["", "Units as the controller takes them (kg; mm for KUKA and ABB, m for UR, URDF and nedyn; degrees "
              "for A, B, C; kg m^2); ABB's aom std: the principal axes' turn about the frame's x, y, z in degrees.", ""]
    return lines


def _margins(est):
    d = est.diagnostics or {}
    lines = ["## Rated payload and margins", ""]
    rated = d.get("rated_payload")
    if rated is not None:
        lines.append(f"- rated payload {rated:g} kg ({d.get('rated_source', '')}); estimated mass {est.mass:.4g} kg: "
                     f"margin {rated - est.mass:.4g} kg ({100 * est.mass / rated:.3g} % of the rating used)")
    else:
        lines.append("- rated payload: not known (give --rated-payload KG / rated_payload=)")
    radius = d.get("payload_radius")
    if radius is not None and np.all(np.isfinite(est.com)):
        distance = float(np.linalg.norm(est.com))
        lines.append(f"- centre of mass {1e3 * distance:.4g} mm from the frame's origin, within a stated payload "
                     f"radius of {1e3 * radius:g} mm: margin {1e3 * (radius - distance):.4g} mm")
    return lines + [""]


def _fit_checks(est):
    d = est.diagnostics or {}
    lines = ["## Fit checks", ""]
    if "systematic" in d:
        ok = d["systematic"] <= d["threshold"] or d.get("significance", np.inf) < 3
        lines.append(f"- systematic residual {100 * d['systematic']:.3g} % of the load torque (limit "
                     f"{100 * d['threshold']:.3g} %, {d.get('significance', np.nan):.3g} standard deviations above "
                     f"noise): {'passed' if ok else 'FAILED'}")
    found = [w for w in est.warnings if w.startswith("implausible")]
    lines.append("- rated payload and physical bounds: " + ("passed" if not found else "FAILED: " + "; ".join(found)))
    lines.append(f"- condition number of the payload regressor: {est.condition:.4g}")
    if est.not_identifiable:
        lines.append("- not identifiable from these data (not guessed): " + ", ".join(est.not_identifiable))
    if est.constrained:
        lines.append("- the physical-consistency constraint was active (constrained solve)")
    return lines + [""]


def _sources(est):
    d = est.diagnostics or {}
    lines = ["## Torque source", ""]
    for run, source in (d.get("torque_source") or {"loaded": "arrays given"}).items():
        flag = (" — **MODEL torque**: the controller's own computed torque, which holds the payload configured on "
                "the controller; the estimate echoes that configuration rather than measuring the load"
                if source == "model" else "")
        lines.append(f"- {run} run: {source}{flag}")
    lines += [f"- {n}" for n in est.notes if n.startswith("torques:")]
    align = d.get("alignment")
    if align is not None:
        lines += ["", "## Alignment of the loaded and unloaded runs", "", f"- {align['note']}", "",
                  "| joint | rms position difference [mrad] | peak [mrad] |", "|---|---|---|"]
        lines += [f"| {j + 1} | {1e3 * r:.3g} | {1e3 * p:.3g} |" for j, (r, p) in
                  enumerate(zip(align["rms"], align["peak"], strict=True))]
    return lines + [""]


def _validation(est):
    v = est.validation
    if v is None:
        return []
    both = "configured_rms" in v
    lines = ["## Validation on a second run", "",
             f"Relative rms error over all joints: {100 * v['overall']:.3g} % with the estimate"
             + (f", {100 * v['configured_overall']:.3g} % with the configured load data" if both else "")
             + " (100 % is a model without the payload).", "",
             "| joint | before: no payload [N m] |" + (" configured [N m] |" if both else "")
             + " after: estimate [N m] | relative |", "|---|---|" + ("---|" if both else "") + "---|---|"]
    for j, (before, r, rel) in enumerate(zip(v["before"], v["rms"], v["relative"], strict=True)):
        if np.isfinite(rel):
            lines.append(f"| {j + 1} | {before:.4g} |" + (f" {v['configured_rms'][j]:.4g} |" if both else "")
                         + f" {r:.4g} | {100 * rel:.3g} % |")
    return lines + [""]


def _files(est, inputs):
    paths = [p for p in dict.fromkeys(list(inputs) + list((est.diagnostics or {}).get("sources", []))) if p]
    lines = ["## Files and software", "", "| file | sha256 |", "|---|---|"]
    for path in paths:
        if os.path.isdir(path):             # a ROS 2 bag folder: each of its files
            for root, _, names in sorted(os.walk(path)):
                lines += [f"| {os.path.join(root, n)} | {file_sha256(os.path.join(root, n))} |" for n in sorted(names)]
        elif os.path.isfile(path):
            lines.append(f"| {path} | {file_sha256(path)} |")
    return lines + ["", f"nedyn {__version__}.", ""]


def markdown(est: Any, figures: Any = (), load_data: Any = None, configured: Any = None, inputs: Any = ()) -> str:
    """Markdown text of a :class:`PayloadEstimate` (the sign-off report of the module docstring).

    ``figures``: image paths to link; ``load_data``: the :class:`LoadData` written for the controller;
    ``configured``: the load data on the controller now; ``inputs``: files read (hashed)."""
    frame = est.frame or est.body_name
    where = f"body '{est.body_name}'" + (f", frame '{frame}'" if frame != est.body_name else "")
    lines = [f"# Payload identification on {where}", ""] + _verdict(est) + [""]
    lines += _estimate_table(est, configured) + _load_data_section(load_data) + _margins(est) + _fit_checks(est)
    lines += _sources(est)
    lines += ["## Residual torques (identification data)", "",
              "| joint | rms residual [N m] | rms load torque [N m] |", "|---|---|---|"]
    for j in range(est.measured.shape[1]):
        if np.any(est.measured[:, j] != 0):
            lines.append(f"| {j + 1} | {np.sqrt(np.mean(est.residual[:, j] ** 2)):.4g} | "
                         f"{np.sqrt(np.mean(est.measured[:, j] ** 2)):.4g} |")
    lines += [""] + _validation(est)
    if est.friction is not None:
        n = est.friction.size // 2
        lines += ["Friction corrections (viscous N m s/rad, Coulomb N m): "
                  + ", ".join(f"joint {j + 1}: {est.friction[j]:.3g}, {est.friction[n + j]:.3g}" for j in range(n)), ""]
    lines += _files(est, inputs) + ["## Method", ""] + [f"- {note}" for note in est.notes]
    for path in figures:
        lines += ["", f"![{os.path.basename(path)}]({os.path.basename(path)})"]
    return "\n".join(lines) + "\n"


def static_markdown(est: Any, configured: Any = None, inputs: Any = (), spans: Any = ()) -> str:
    """Markdown text of a :class:`StaticEstimate` (a mass check from static poses): the verdict, mass and centre
    of mass beside the configured load data, the poses and their conditioning, the margins, the files."""
    lines = [f"# Static mass check on body '{est.body_name}', frame '{est.frame}'", ""]
    lines += (["**Check: passed.**"] if est.fit_ok else
              ["**Check: FAILED — do not use these numbers.**", ""] + [f"- {w}" for w in est.warnings])
    conf = None
    if configured is not None:
        from nedyn.identification.load_data import load_data_inertia

        mass, com, _ = load_data_inertia(configured)
        conf = dict(zip(("mass", "com_x", "com_y", "com_z"), [mass, *map(float, com)], strict=True))
    lines += ["", "| quantity | estimate | std |" + (" configured |" if conf else "") + " unit |",
              "|---|---|---|" + ("---|" if conf else "") + "---|"]
    for name, value in est.values.items():
        lines.append(f"| {name} | {_fmt(value)} | {_fmt(est.std[name])} |" + (f" {_fmt(conf[name])} |" if conf else "")
                     + f" {_UNITS[name]} |")
    rated = est.diagnostics.get("rated_payload")
    lines += ["", f"Centre of mass in frame '{est.frame}'. The inertia does not act at rest and is not estimated.",
              f"{est.poses.shape[0]} poses; condition number of the scaled regressor {est.condition:.3g}."]
    if rated is not None:
        lines.append(f"Rated payload {rated:g} kg ({est.diagnostics.get('rated_source', '')}): margin "
                     f"{rated - est.mass:.4g} kg.")
    lines += ["", "| pose | " + " | ".join(f"q{j + 1}" for j in range(est.poses.shape[1])) + " | held [s] |",
              "|---" * (est.poses.shape[1] + 2) + "|"]
    for k, q in enumerate(est.poses):
        held = f"{spans[k][0]:.4g}–{spans[k][1]:.4g}" if k < len(spans) else "—"
        lines.append(f"| {k + 1} | " + " | ".join(f"{x:.4g}" for x in q) + f" | {held} |")
    lines += [""] + _files(est, inputs) + ["## Method", ""] + [f"- {n}" for n in est.notes]
    return "\n".join(lines) + "\n"
