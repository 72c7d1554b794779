"""Payload identification: the issue's accuracy cases with fixed seeds, the time for 5,000 samples,
and the regressor's speed beside Pinocchio's computeJointTorqueRegressor (one run, same inputs).

Run: python benchmarks/bench_identification.py
Targets (issue "Load data calibration"), UR5 URDF, 3 kg payload, 10 s excitation at 500 Hz:
  clean      mass within 0.1 %, centre of mass within 0.5 mm, inertia entries within 5 % of the largest principal moment
  realistic  mass within 0.5 %, centre of mass within 1 mm, inertia entries within 10 %
  planar 2R  identifiable exactly mass, com_x, com_y, izz; recovered from noiseless data to 1e-6
  time       identification of 5,000 samples <= 2 s
"""

import os
import sys
import time

import numpy as np
import pinocchio as pin

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "identification"))

import payload_cases as cases
from common import FIGURES, per_call, row, ur5_path, value
from results import write_results

import nedyn
from nedyn.identification import experiment

SEEDS = (0, 1, 2)


def verdict(ok):
    return "ok" if ok else "MISSED"


def accuracy(robot):
    for name, build, limits in (("clean", cases.clean, (1e-3, 0.5e-3, 0.05)),
                                ("realistic", cases.realistic, (5e-3, 1e-3, 0.10))):
        for seed in SEEDS:
            est = nedyn.identify_payload(**build(robot, seed=seed))
            mass, com, inertia = cases.errors(est)
            ok = mass <= limits[0] and com <= limits[1] and inertia <= limits[2]
            value(f"{name} seed {seed}: mass error", 100 * mass, "%", 100 * limits[0])
            value(f"{name} seed {seed}: centre of mass error", 1e3 * com, "mm", 1e3 * limits[1])
            value(f"{name} seed {seed}: inertia error (of the largest principal moment)", 100 * inertia, "%",
                  100 * limits[2])
            print(f"{name:<10} seed {seed}: mass {100 * mass:6.3f} % (<= {100 * limits[0]:.1f})   "
                  f"com {1e3 * com:6.3f} mm (<= {1e3 * limits[1]:.1f})   inertia {100 * inertia:6.2f} % "
                  f"(<= {100 * limits[2]:.0f})   cond {est.condition:6.2f}  {verdict(ok)}")


def planar():
    robot = nedyn.planar_2r(m1=2.0, m2=1.5, l1=0.7, l2=0.5)
    mass, com, inertia = 0.8, np.array([0.12, -0.04, 0.03]), np.diag([0.004, 0.005, 0.006])
    traj = nedyn.excitation_trajectory(robot, 5.0, seed=0)
    t, q, qd, qdd, tau = experiment.measure(robot.with_payload(mass, com, inertia), traj, 500)
    est = nedyn.identify_payload(robot, t, q, tau, qd=qd, qdd=qdd)
    err = max(abs(est.mass - mass), *np.abs(est.com[:2] - com[:2]), abs(est.inertia[2, 2] - inertia[2, 2]))
    ok = est.identifiable == ("mass", "com_x", "com_y", "izz") and err <= 1e-6
    value(f"planar 2R ({', '.join(est.identifiable)} identifiable): worst error", err, "", 1e-6)
    print(f"planar 2R : identifiable {', '.join(est.identifiable)}; worst error {err:.2e} (<= 1e-6)  {verdict(ok)}")


def timing(robot):
    data = cases.clean(robot, seed=0)
    keep = slice(0, 5000)
    args = dict(robot=robot, t=data["t"][keep], q=data["q"][keep], tau=data["tau"][keep])
    for label, extra in (("qd, qdd given", dict(qd=data["qd"][keep], qdd=data["qdd"][keep])),
                         ("positions only", {})):
        nedyn.identify_payload(**args, **extra)
        best = value(f"identify_payload, 5,000 samples, {label}",
                     min(_seconds(lambda extra=extra: nedyn.identify_payload(**args, **extra)) for _ in range(5)),
                     "s", 2.0)
        print(f"identify_payload, 5,000 samples, {label:<15}: {best:.3f} s (<= 2 s)  {verdict(best <= 2.0)}")
    start = time.perf_counter()
    nedyn.excitation_trajectory(robot, 10.0, seed=0)
    seconds = value("excitation_trajectory (UR5, 10 s, 5 harmonics, 40 iterations)", time.perf_counter() - start, "s")
    print(f"excitation_trajectory (UR5, 10 s, 5 harmonics, 40 iterations): {seconds:.2f} s")


def _seconds(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def regressor_speed(robot):
    model = pin.buildModelFromUrdf(ur5_path())
    data = model.createData()
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-np.pi, np.pi, (5000, robot.n)) for _ in range(3))
    ours_one = per_call(lambda: nedyn.regressor(robot, q[0], qd[0], qdd[0]), number=2000)
    pin_one = per_call(lambda: pin.computeJointTorqueRegressor(model, data, q[0], qd[0], qdd[0]), number=2000)
    row("regressor, one call", ours_one, pin_one)

    def loop():
        for k in range(q.shape[0]):
            pin.computeJointTorqueRegressor(model, data, q[k], qd[k], qdd[k])

    ours = per_call(lambda: nedyn.regressor(robot, q, qd, qdd), number=3, repeat=5) / q.shape[0]
    theirs = per_call(loop, number=1, repeat=3) / q.shape[0]
    row("regressor, batch of 5,000 (per sample)", ours, theirs)


def main():
    robot = nedyn.from_urdf(ur5_path())
    print("UR5, 3 kg payload, 10 s excitation at 500 Hz")
    accuracy(robot)
    planar()
    timing(robot)
    regressor_speed(robot)
    write_results("identification", FIGURES)


if __name__ == "__main__":
    main()
