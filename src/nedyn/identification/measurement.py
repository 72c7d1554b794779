"""What a payload identification measures: the torque the load causes along a logged motion, and the
payload's columns of the regressor that explain it.

The load's torque is the loaded run's torque minus the unloaded run's (``tau_unloaded``: the
same motion recorded without the payload, which cancels friction and model errors), or minus
the model's inverse dynamics when no unloaded run is given.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nedyn.dynamics.inverse import inverse_dynamics
from nedyn.identification import guards
from nedyn.identification.plausibility import check_effort
from nedyn.identification.regressor import regressor
from nedyn.logs.align import align_runs
from nedyn.logs.log import Log
from nedyn.logs.signals import check_log, derivatives


def carrying_joints(robot, body):
    """Joints that carry body index ``body`` (the ones whose torque a payload on it changes), in order."""
    out, i = [], body
    while i >= 0:
        out.append(i)
        i = robot.bodies[i].parent
    return sorted(out)


def payload_columns(robot, q, qd, qdd, body, friction):
    """The payload's columns of the regressor (N, n, 10 [+ 2 n]): those of body index ``body`` [and friction]."""
    Y = regressor(robot, q, qd, qdd, friction=friction)
    cols = list(range(10 * body, 10 * body + 10))
    if friction:
        cols += list(range(10 * robot.n, 12 * robot.n))
    return Y[..., cols]


def from_logs(robot, t, q, tau, qd, qdd, tau_unloaded, notes=None):
    """Arrays of the arguments, a :class:`nedyn.Log` given as ``t`` (and as ``tau_unloaded``) unpacked, and a
    context dict: ``alignment`` (the info of :func:`nedyn.logs.align.align_runs` when the unloaded run is a
    Log, aligned onto the loaded one's stamps over their common span), ``torque_source`` (of each run),
    ``sources`` (the files read)."""
    notes = [] if notes is None else notes
    context = dict(alignment=None, torque_source={}, sources=[])
    loaded = None
    if isinstance(t, Log):
        if q is not None or tau is not None:
            raise ValueError("q, tau: give them as arrays with t, or a nedyn.Log alone in place of t")
        loaded = t.for_robot(robot)
        qd, qdd = (loaded.qd, loaded.qdd) if qd is None and qdd is None else (qd, qdd)
        loaded = replace(loaded, qd=None if qd is None else np.asarray(qd, dtype=float),
                         qdd=None if qdd is None else np.asarray(qdd, dtype=float))
        notes.extend(loaded.notes)
        context["torque_source"]["loaded"] = loaded.torque_source
        context["sources"].append(loaded.source)
    if isinstance(tau_unloaded, Log):
        unloaded = tau_unloaded.for_robot(robot)
        if loaded is None:
            if q is None or tau is None:
                raise ValueError("q, tau: joint positions and torques are needed (or a nedyn.Log in place of t)")
            loaded = Log(t=np.asarray(t, dtype=float), q=np.asarray(q, dtype=float), tau=np.asarray(tau, float),
                         qd=None if qd is None else np.asarray(qd, float),
                         qdd=None if qdd is None else np.asarray(qdd, float), joint_names=tuple(robot.joint_names))
        loaded, unloaded, context["alignment"] = align_runs(loaded, unloaded)
        notes.append(context["alignment"]["note"])
        notes.extend(n for n in unloaded.notes if n.startswith("read "))
        context["torque_source"]["unloaded"] = unloaded.torque_source
        context["sources"].append(unloaded.source)
        tau_unloaded = unloaded.tau
    if loaded is not None:
        t, q, tau, qd, qdd = loaded.t, loaded.q, loaded.tau, loaded.qd, loaded.qdd
    if q is None or tau is None:
        raise ValueError("q, tau: joint positions and torques are needed (or a nedyn.Log in place of t)")
    return t, q, tau, qd, qdd, tau_unloaded, context


def measured_load(robot, t, q, tau, qd, qdd, tau_unloaded, smoothing):
    """Checked arrays, estimated rates, and the torque the load causes (see the module docstring)."""
    t, a = check_log(robot, t, dict(q=q, tau=tau, qd=qd, qdd=qdd, tau_unloaded=tau_unloaded))
    guards.check_limits(robot, t, a["q"])
    for name in ("tau", "tau_unloaded"):
        if a[name] is not None:
            check_effort(robot, a[name], name)
    q, qd, qdd = a["q"], a["qd"], a["qdd"]
    if qdd is None:
        q, qd, qdd = derivatives(t, q, smoothing, qd=qd)
    elif qd is None:
        raise ValueError("qd: give qd together with qdd (or neither, to estimate both from q)")
    if a["tau_unloaded"] is not None:
        meas = a["tau"] - a["tau_unloaded"]
    else:
        meas = a["tau"] - inverse_dynamics(robot, q, qd, qdd)
    return t, q, qd, qdd, meas
