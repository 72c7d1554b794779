"""The generated C (nedyn.codegen) compiled with the system C compiler equals nedyn's generic kernels (themselves
tested against Pinocchio in tests/dynamics) to 1e-12, relative to the largest entry or 1, on every robot of the
suite and on random robots; UR5's torques are also checked against pinocchio.rnea directly.

A small driver (written here) reads the states from stdin and prints every function's outputs; each robot is
compiled once per module. Skipped, with the reason, when no C compiler is installed."""

import os
import shutil
import subprocess

import numpy as np
import pytest
from conftest import GENERATED_URDFS, pin_config, urdf_path
from specialised import TOLERANCE, close, random_dh, random_tree, states

import nedyn

CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler (cc or gcc, or $CC) is installed")

SAMPLES = 3
DRIVER = """
#include <stdio.h>
#include "{p}.h"
#define N {p}_DOF
static void put(const double *x, int count) {{ for (int i = 0; i < count; ++i) printf("%.17g\\n", x[i]); }}
int main(void) {{
    double q[N], qd[N], qdd[N], tau[N], out[N], force[3 * N], moment[3 * N], M[N * N];
    for (int s = 0; s < {samples}; ++s) {{
        for (int i = 0; i < N; ++i) if (scanf("%lf %lf %lf %lf", q + i, qd + i, qdd + i, tau + i) != 4) return 1;
        {p}_inverse_dynamics(q, qd, qdd, out); put(out, N);
        {p}_joint_loads(q, qd, qdd, out, force, moment); put(out, N); put(force, 3 * N); put(moment, 3 * N);
        {p}_mass_matrix(q, M); put(M, N * N);
        {p}_gravity_torques(q, out); put(out, N);
        {p}_nonlinear_effects(q, qd, out); put(out, N);
        {p}_forward_dynamics(q, qd, tau, out); put(out, N);
    }}
    return 0;
}}
"""


def compiled(robot, folder, prefix=None):
    """The path of the driver linked with the robot's generated C."""
    files = nedyn.codegen(robot, "c", prefix=prefix)
    (name,) = [f[:-2] for f in files if f.endswith(".c")]
    for file, text in files.items():
        (folder / file).write_text(text)
    return compiled_files(folder, name)


def compiled_files(folder, name):
    """The driver linked with ``folder/name.c`` (strict C99, warnings are errors)."""
    (folder / "driver.c").write_text(DRIVER.format(p=name, samples=SAMPLES))
    exe = folder / "driver"
    subprocess.run([CC, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O1", "-o", str(exe),
                    str(folder / "driver.c"), str(folder / f"{name}.c"), "-lm"], check=True, capture_output=True)
    return exe


def run_driver(exe, robot, q, qd, qdd, tau):
    """Every function's outputs for the states (SAMPLES x n each), as read back from the driver."""
    text = "\n".join(" ".join(repr(float(x)) for x in row) for s in range(SAMPLES)
                     for row in zip(q[s], qd[s], qdd[s], tau[s], strict=True))
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True).stdout
    values, n = np.array(out.split(), dtype=float), robot.n
    sizes = {"tau": n, "loads_tau": n, "force": 3 * n, "moment": 3 * n, "M": n * n, "g": n, "h": n, "qdd": n}
    per_sample = values.reshape(SAMPLES, sum(sizes.values()))
    result, start = {}, 0
    for key, size in sizes.items():
        result[key] = per_sample[:, start:start + size]
        start += size
    return result


ROBOTS = GENERATED_URDFS + ["random_tree", "random_chain", "random_dh"]


def _robot(name):
    if name == "random_tree":
        return random_tree(21, 6)
    if name == "random_chain":
        return random_tree(22, 5, tree=False)
    if name == "random_dh":
        return random_dh(23, 4)
    return nedyn.from_urdf(urdf_path(name))


@pytest.fixture(scope="module", params=ROBOTS)
def built(request, tmp_path_factory):
    robot = _robot(request.param)
    return robot, compiled(robot, tmp_path_factory.mktemp(f"c_{request.param}"))


def test_the_generated_c_equals_nedyn(built):
    robot, exe = built
    n = robot.n
    q, qd, qdd = states(robot, 3, (SAMPLES,))
    tau = nedyn.inverse_dynamics(robot, *states(robot, 4, (SAMPLES,)))
    got = run_driver(exe, robot, q, qd, qdd, tau)
    expected = nedyn.inverse_dynamics(robot, q, qd, qdd)
    close(got["tau"], expected)
    loads = nedyn.joint_loads(robot, q, qd, qdd, axes="world")
    close(got["loads_tau"], loads.tau)
    close(got["force"], loads.force.reshape(SAMPLES, 3 * n))
    close(got["moment"], loads.moment.reshape(SAMPLES, 3 * n))
    mass = nedyn.mass_matrix(robot, q)
    close(got["M"], mass.reshape(SAMPLES, n * n))
    close(got["g"], nedyn.gravity_torques(robot, q))
    close(got["h"], nedyn.nonlinear_effects(robot, q, qd))
    # forward dynamics amplifies rounding by M's condition number (as tests/specialised.py says)
    close(got["qdd"], nedyn.forward_dynamics(robot, q, qd, tau), TOLERANCE * float(np.max(np.linalg.cond(mass))))


def test_the_ur5s_c_torques_equal_pinocchio(tmp_path):
    pin = pytest.importorskip("pinocchio")
    path = urdf_path("ur5")
    robot, model = nedyn.from_urdf(path), pin.buildModelFromUrdf(path)
    data = model.createData()
    q, qd, qdd = states(robot, 8, (SAMPLES,))
    got = run_driver(compiled(robot, tmp_path, prefix="arm"), robot, q, qd, qdd, np.zeros_like(q))
    expected = [pin.rnea(model, data, pin_config(model, q[s]), qd[s], qdd[s]) for s in range(SAMPLES)]
    close(got["tau"], np.array(expected), 1e-10)


def test_a_singular_mass_matrix_gives_nan_accelerations(tmp_path):
    arm = nedyn.Robot((nedyn.Body(name="a", joint="j0", parent=-1, mass=2.0, com=(0.3, 0, 0),
                                  inertia=np.diag([0.01, 0.02, 0.02])),
                       nedyn.Body(name="b", joint="j1", parent=0, translation=(0.5, 0, 0))))   # massless end
    got = run_driver(compiled(arm, tmp_path), arm, *states(arm, 1, (SAMPLES,)), np.ones((SAMPLES, 2)))
    assert np.isnan(got["qdd"]).all()


def test_the_header_links_from_cpp(tmp_path):
    cxx = os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++")
    if cxx is None:
        pytest.skip("no C++ compiler (c++ or g++, or $CXX) is installed")
    arm = nedyn.planar_2r()
    compiled(arm, tmp_path, prefix="arm")
    (tmp_path / "main.cpp").write_text('#include "arm.h"\n#include <cstdio>\nint main() {\n'
                                       "    double q[arm_DOF] = {0.3, -0.2}, g[arm_DOF];\n"
                                       "    arm_gravity_torques(q, g);\n"
                                       '    std::printf("%.17g %.17g\\n", g[0], g[1]);\n}\n')
    subprocess.run([CC, "-std=c99", "-c", "-o", str(tmp_path / "arm.o"), str(tmp_path / "arm.c")], check=True)
    subprocess.run([cxx, "-Wall", "-Werror", "-o", str(tmp_path / "main"), str(tmp_path / "main.cpp"),
                    str(tmp_path / "arm.o"), "-lm"], check=True, capture_output=True)
    out = subprocess.run([str(tmp_path / "main")], check=True, capture_output=True, text=True).stdout
    close(np.array(out.split(), dtype=float), nedyn.gravity_torques(arm, [0.3, -0.2]))
