"""Output sets appear whole; SIGINT, SIGTERM and SIGKILL during a run leave nothing a rerun trips over."""

import os
import signal
import subprocess
import sys
import time

import pytest

from nedyn.cli import main
from nedyn.cli.staging import PREFIX, staged

RUN = ["simulate", "2r", "--duration", "3", "--q0", "0.5,0"]


# The child runs the command with one change: the GIF writer, after its first frame, announces that it got
# there (the file MARK) and then waits for the test's signal.  The signal so always arrives while the GIF is
# being written -- the run's frame folder and staging folder exist, nothing is in place yet -- instead of
# racing a run that may have finished by the time it is sent.
CHILD = """
import os, sys, time
from matplotlib import animation
grab = animation.PillowWriter.grab_frame
def grab_then_wait(self, **kw):
    grab(self, **kw)
    open(os.environ["MARK"], "w").close()
    while True:
        time.sleep(0.01)               # the signal's handler raises here
animation.PillowWriter.grab_frame = grab_then_wait
from nedyn.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _start(out, tmpdir):
    env = dict(os.environ, TMPDIR=str(tmpdir), MARK=str(tmpdir.parent / "mark"))
    return subprocess.Popen([sys.executable, "-c", CHILD, *RUN, "--out", str(out)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _hidden(root):
    """Every .nedyn-* file or folder under root (glob skips hidden folders, so walk)."""
    found = []
    for folder, dirs, files in os.walk(str(root)):
        found += [os.path.join(folder, n) for n in dirs + files if n.startswith(".nedyn-")]
    return found


def _wait_for_animation(proc, root, timeout=120):
    """Block until the run is writing its GIF (its first frame grabbed, MARK written), then return."""
    mark = root.parent / "mark"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if mark.exists():
            assert any(os.path.basename(p).startswith(".nedyn-anim-") for p in _hidden(root))
            return
        if proc.poll() is not None:
            pytest.fail(f"the run ended before writing its animation: {proc.communicate()}")
        time.sleep(0.005)
    proc.kill()
    pytest.fail("the run never reached its animation")


@pytest.mark.parametrize("signum, status", [(signal.SIGTERM, 128 + signal.SIGTERM), (signal.SIGINT, 130)])
def test_a_signal_during_the_gif_leaves_nothing_and_the_rerun_needs_no_force(tmp_path, signum, status):
    work, tmpdir = tmp_path / "work", tmp_path / "tmp"
    work.mkdir()
    tmpdir.mkdir()
    out = work / "run"
    proc = _start(out, tmpdir)
    _wait_for_animation(proc, work)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    assert "no output was written" in err, err
    assert not out.exists()                      # nothing of the set appeared
    assert _hidden(work) == [] and os.listdir(tmpdir) == []    # no staging or frame folders anywhere
    assert main([*RUN, "--out", str(out), "--no-animation"]) == 0   # the rerun needs no --force


def test_sigkill_leaves_only_a_hidden_folder_that_the_rerun_ignores_and_removes(tmp_path):
    work, tmpdir = tmp_path / "work", tmp_path / "tmp"
    work.mkdir()
    tmpdir.mkdir()
    out = work / "run"
    proc = _start(out, tmpdir)
    _wait_for_animation(proc, work)
    proc.kill()
    proc.communicate(timeout=60)
    assert os.listdir(tmpdir) == [] and not out.exists()
    stale = _hidden(work)
    assert stale and all(os.path.basename(p).startswith(".nedyn-") for p in stale)
    assert main([*RUN, "--out", str(out), "--no-animation"]) == 0
    assert [p for p in os.listdir(work) if p.startswith(PREFIX)] == []    # the dead run's folder is swept
    # passive: the energy is drawn, not the zero torques
    assert sorted(os.listdir(out)) == ["energy.png", "motion.png", "simulation.csv"]


def test_staged_set_appears_whole_or_not_at_all(tmp_path):
    out = tmp_path / "set"
    with pytest.raises(RuntimeError):
        with staged(str(out)) as stage:
            open(os.path.join(stage, "a.csv"), "w").write("1\n")
            raise RuntimeError("failed half way")
    assert not out.exists() and os.listdir(tmp_path) == []
    with staged(str(out)) as stage:
        for name in ("a.csv", "b.png"):
            open(os.path.join(stage, name), "w").write("x")
        assert not out.exists()                  # nothing visible until the end
    assert sorted(os.listdir(out)) == ["a.csv", "b.png"] and os.listdir(tmp_path) == ["set"]
    # into an existing folder: a file that appeared meanwhile is not overwritten without force
    with pytest.raises(FileExistsError, match=r"a\.csv: exists"):
        with staged(str(out)) as stage:
            open(os.path.join(stage, "a.csv"), "w").write("new")
    assert open(out / "a.csv").read() == "1\n" or open(out / "a.csv").read() == "x"
    assert [p for p in os.listdir(out) if p.startswith(".")] == []
