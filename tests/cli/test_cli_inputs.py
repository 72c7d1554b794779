"""Command-line values the parser or a reader used to take the wrong way (exit 2, one line, nothing written)."""

import csv

import numpy as np
import pytest

from nedyn.cli import main


def _cycle(path, t=None):
    t = np.arange(0, 2.0, 0.01) if t is None else np.asarray(t, dtype=float)
    q = np.stack([0.8 * np.sin(np.pi * t), 0.5 * np.cos(np.pi * t)], axis=1)
    rows = np.column_stack([t, q]).tolist()          # Python floats: their repr is plain decimal
    path.write_text("t,q1,q2\n" + "".join(",".join(repr(v) for v in row) + "\n" for row in rows))
    return str(path)


def _one_line_error(capsys, message):
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error: ") and err.count("\n") == 1 and message in err, err


@pytest.mark.parametrize("command", [
    ["loads", "2r", "--trajectory", "{cycle}", "--out", "{out}/o.csv"],
    ["size", "2r", "--trajectory", "{cycle}", "--out", "{out}"],
    ["trajectory", "2r", "--to", "1,1", "--duration", "1", "--out", "{out}/t.csv"],
    ["simulate", "2r", "--q0", "0,0", "--duration", "0.1", "--out", "{out}"],
])
def test_an_empty_payload_spec_is_an_error_not_no_payload(tmp_path, capsys, command):
    cycle = _cycle(tmp_path / "c.csv")
    out = tmp_path / "out"
    args = [a.format(cycle=cycle, out=out) for a in command] + ["--payload", ""]
    assert main(args) == 2
    _one_line_error(capsys, "--payload: an empty payload spec; give m=KG[,com=X,Y,Z][,inertia=...][,frame=NAME], "
                            "or leave the payload out for none")
    assert not out.exists()


def test_negative_bounds_for_two_joints_can_be_given(tmp_path, capsys):
    out = tmp_path / "env"
    assert main(["envelope", "2r", "--qdd-max", "1", "--qd-max", "1", "--q-range", "-1,1", "-0.5,0.25",
                 "--samples", "300", "--out", str(out)]) == 0
    with open(out / "worst_states.csv") as fh:
        rows = list(csv.DictReader(fh))
    q1 = [float(r[k]) for r in rows for k in r if k.startswith("q1")]
    q2 = [float(r[k]) for r in rows for k in r if k.startswith("q2")]
    assert q1 and min(q1) >= -1 and max(q1) <= 1 and min(q2) >= -0.5 and max(q2) <= 0.25
    assert "[-1, 1]" in (out / "envelope.md").read_text() and "[-0.5, 0.25]" in (out / "envelope.md").read_text()


def test_an_absurd_offset_is_named_and_nothing_leaks_to_stderr(tmp_path, capsys):
    cycle = _cycle(tmp_path / "c.csv")
    assert main(["size", "2r", "--trajectory", cycle, "--offset", "1e300", "--out", str(tmp_path / "o")]) == 2
    _one_line_error(capsys, "--offset: a bearing centre 1e+300 m along the joint axis; at most 1000 m either way")
    assert main(["envelope", "2r", "--qdd-max", "1", "--qd-max", "1", "--offset", "0", "1e300",
                 "--out", str(tmp_path / "e")]) == 2
    _one_line_error(capsys, "--offset: a bearing centre 1e+300 m")
    assert not (tmp_path / "o").exists() and not (tmp_path / "e").exists()


@pytest.mark.parametrize("ratings, message", [
    ("[joint1.gear]\nratio = 1e-320\nmax_input_speed = 3000\n",
     "r.toml: joint 'joint1': gear.ratio: 1e-320 is outside 1e-06 .. 1e+09, the range a rating can have"),
    ("[joint1.bearing]\nstatic_rating = 5000\npitch_diameter = 1e308\n",
     "r.toml: joint 'joint1': bearing.pitch_diameter: 1e+308 is outside 1e-06 .. 1e+09"),
])
def test_absurd_ratings_are_named_before_anything_is_written(tmp_path, capsys, ratings, message):
    path = tmp_path / "r.toml"
    path.write_text(ratings)
    out = tmp_path / "o"
    assert main(["size", "2r", "--trajectory", _cycle(tmp_path / "c.csv"), "--ratings", str(path),
                 "--out", str(out)]) == 2
    _one_line_error(capsys, message)
    assert not out.exists()


@pytest.mark.parametrize("t, message", [
    # stamps that do not increase are the table reader's error, located at their line
    (np.zeros(50), "c.csv:3:1: column 't': time stamp 0 does not follow 0 (stamps must increase)"),
    (1.0 - 0.01 * np.arange(50), "c.csv:3:1: column 't': time stamp 0.99 does not follow 1 (stamps must increase)"),
    # stamps that increase but cannot give rates are the rate estimate's
    ([0.0], "c.csv: estimating the rates from q: t: 1 sample cannot give qd and qdd"),
    (np.linspace(1e300, 2e300, 50), "c.csv: estimating the rates from q: t: time stamps 2.04e+298 s apart; "
                                    "a sampling period from 1e-09 to 1e+06 s"),
])
def test_stamps_that_cannot_give_rates_are_one_line(tmp_path, capsys, t, message):
    assert main(["loads", "2r", "--trajectory", _cycle(tmp_path / "c.csv", t), "--out", str(tmp_path / "o.csv")]) == 2
    _one_line_error(capsys, message)
    assert not (tmp_path / "o.csv").exists()
