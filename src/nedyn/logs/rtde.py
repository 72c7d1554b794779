"""UR's RTDE recorder files: which columns hold the positions, the torques and the wrench.

UR's ``record.py`` (RTDE client library) writes a space-separated header of field names, a
vector field ``name`` becoming ``name_0 .. name_5``, and one row per sample (CRLF line ends, as
Python's csv module writes them).  Its default recipe (``record_configuration.xml``) records
``timestamp``, ``target_q/qd/qdd``, ``target_current``, ``target_moment``, ``actual_q``,
``actual_qd``, ``actual_current``, ``actual_TCP_pose/speed/force`` and more -- but no
``actual_current_as_torque``: its only torque is ``target_moment``, the controller's model
torque, which nedyn refuses by default (:mod:`nedyn.logs.torques`).

* Positions ``actual_q``, velocities ``actual_qd``, time ``timestamp`` (s since the controller
  started).
* Torques, by preference: ``actual_current_as_torque`` (measured, software 5.23+),
  ``actual_joint_torques``, ``actual_current`` (A; with torque constants), ``target_moment``
  (the model's; only with ``torque_source="model"``).
* Wrench: ``actual_TCP_force`` -- the force (N) and moment (N m) at the TCP in the base's axes,
  compensated by the controller for the payload it is configured with and zeroed when that
  payload is set (so configure no payload while recording for an F/T identification; the
  constant offset left is estimated as the sensor's bias).
"""

from __future__ import annotations

from typing import Any

from nedyn.errors import DataFileError
from nedyn.logs.torques import RTDE_FIELDS, refusal

COLUMNS = {"t": "timestamp", "q": "actual_q_*", "qd": "actual_qd_*"}
WRENCH = "actual_TCP_force_*"


def torque_pattern(path: Any, header: list[str], source: str | None, has_constants: bool) -> tuple[str | None, str]:
    """(the torque columns' pattern, their kind) of an RTDE header for the declared ``source``; DataFileError
    naming what the file has when nothing fits (a model torque refused unless ``source == "model"``)."""
    present = [(pattern, kind) for pattern, kind in RTDE_FIELDS if pattern.replace("*", "0") in header]
    if source == "none":
        return None, "none"
    if source is not None:
        found = [(p, k) for p, k in present if k == source]
        if found:
            return found[0]
        has = ", ".join(p for p, _ in present) or "no torque or current columns"
        raise DataFileError(f"{path}:1: torque_source={source!r}: the recording has no {source} torque columns "
                            f"(it has {has})")
    for pattern, kind in present:
        if kind == "measured" or (kind == "current" and has_constants):
            return pattern, kind
    if present:
        first = {kind: pattern for pattern, kind in reversed(present)}      # the preferred pattern of each kind
        reasons = [refusal(first[kind], kind, None, has_constants) for kind in ("model", "current") if kind in first]
        raise DataFileError(f"{path}:1: no measured joint torques (actual_current_as_torque_*): "
                            + "; ".join(r for r in reasons if r))
    raise DataFileError(f"{path}:1: no joint torques (actual_current_as_torque_*, actual_current_*, target_moment_*); "
                        "add them to the recorder's output recipe")
