"""The derivative calls on a robot with mimic joints: refused by name (the reduced system's derivatives are not
a contraction of the tree's), single samples, batches and external wrenches alike."""

import numpy as np
import pytest

import nedyn


@pytest.fixture(scope="module")
def constrained():
    arm = nedyn.from_dh([nedyn.DHLink(a=0.5, mass=1.0, com=(-0.2, 0, 0)), nedyn.DHLink(a=0.4, mass=2.0),
                         nedyn.DHLink(a=0.3, mass=0.5, com=(-0.1, 0, 0))])
    names = arm.joint_names
    return arm.replace(mimic=(nedyn.Mimic(names[2], names[1], multiplier=-1.0),))


CALLS = {
    "inverse_dynamics_derivatives": lambda r, x, w: nedyn.inverse_dynamics_derivatives(r, x, x, x, f_ext=w),
    "forward_dynamics_derivatives": lambda r, x, w: nedyn.forward_dynamics_derivatives(r, x, x, x, f_ext=w),
    "joint_loads_derivatives": lambda r, x, w: nedyn.joint_loads_derivatives(r, x, x, x, f_ext=w),
    "payload_sensitivity": lambda r, x, w: nedyn.payload_sensitivity(r, x, x, x),
    "linearize": lambda r, x, w: nedyn.linearize(r, x, x),
}


@pytest.mark.parametrize("name", sorted(CALLS))
@pytest.mark.parametrize("batch", [(), (4,)])
@pytest.mark.parametrize("wrenches", [False, True])
def test_a_constrained_robot_is_refused_by_name(constrained, name, batch, wrenches):
    x = np.zeros(batch + (constrained.n,))
    w = np.zeros(batch + (3, 6)) if wrenches else None
    expected = "forward_dynamics_derivatives" if name == "linearize" else name
    with pytest.raises(nedyn.ModelError, match=rf"^{expected}: robot '.*' is constrained \(mimic joints"):
        CALLS[name](constrained, x, w)
