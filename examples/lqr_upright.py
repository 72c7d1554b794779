"""Hold the lecture's arm upright with an LQR gain on its linearisation, from a 5 degree disturbance.

Run: python examples/lqr_upright.py
Upright (q = (90, 0) degrees: both links straight above the shoulder, gravity along -y) is an
unstable equilibrium: left alone the arm falls.  nedyn.linearize gives (A, B) there,
nedyn.LinearQuadratic the gain from SciPy's Riccati solver, and nedyn.simulate the closed loop
on the full nonlinear arm, started 5 degrees off at each joint.
"""

import numpy as np

import nedyn

UPRIGHT = np.array([np.pi / 2, 0.0])
DISTURBANCE = np.radians([5.0, 5.0])
Q = [100.0, 100.0, 1.0, 1.0]       # per rad^2 and (rad/s)^2: position errors weigh most
R = 1.0                            # per (N m)^2
DURATION = 5.0


def run():
    """(the controller, the simulated run) of the disturbed arm, 5 s."""
    arm = nedyn.lecture_arm()
    lqr = nedyn.LinearQuadratic(arm, UPRIGHT, Q, R)
    result = nedyn.simulate(arm, UPRIGHT + DISTURBANCE, None, DURATION, controller=lqr, reference=UPRIGHT,
                            output_dt=0.01)
    return lqr, result


def deviation_degrees(result):
    """The largest joint deviation from upright at each sample (degrees)."""
    return np.degrees(np.abs(result.q - UPRIGHT).max(axis=1))


def main():
    a, b = nedyn.linearize(nedyn.lecture_arm(), UPRIGHT, np.zeros(2))
    print("open-loop eigenvalues (1/s):", np.round(np.linalg.eigvals(a), 3))
    lqr, result = run()
    print("LQR gain K (N m/rad, N m s/rad):\n", np.round(lqr.K, 2))
    print("closed-loop eigenvalues (1/s):", np.round(np.linalg.eigvals(a - b @ lqr.K), 3))
    dev = deviation_degrees(result)
    late = result.t >= 2.0
    print(f"largest deviation {dev.max():.2f} deg; from t = 2 s on {dev[late].max():.4f} deg; "
          f"peak torque {np.abs(result.tau).max():.1f} N m")


if __name__ == "__main__":
    main()
