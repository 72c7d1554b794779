"""nedyn size, envelope and loads --payload: outputs that parse, exit 0/1/2, one-line errors, no overwrite."""

import csv
import os
import socket

import numpy as np
import pytest

import nedyn
from nedyn.cli import main


def write_cycle(path, header=None, rows=None):
    t = np.arange(0, 2.0, 0.01)
    q = np.stack([0.8 * np.sin(np.pi * t), 0.5 * np.cos(np.pi * t)], axis=1)
    header = header or "t,q1,q2"
    rows = rows if rows is not None else np.column_stack([t, q])
    path.write_text(header + "\n" + "\n".join(",".join(f"{v:.12g}" for v in row) for row in rows) + "\n")
    return str(path)


def write_ratings(path, peak=100.0, joint="joint1"):
    path.write_text(f"[{joint}.gear]\nratio = 100\nrepeated_peak_torque = {peak}\n"
                    f"[{joint}.bearing]\nstatic_rating = 5000\npitch_diameter = 0.05\n")
    return str(path)


def read_rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def one_line_error(capsys, *needles):
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error:") and err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err


def test_size_writes_parsable_outputs_and_exits_by_the_ratings(tmp_path, capsys):
    cycle = write_cycle(tmp_path / "c.csv")
    out = tmp_path / "o"
    assert main(["size", "2r", "--trajectory", cycle, "--out", str(out)]) == 0
    rows = read_rows(out / "duty.csv")
    t = np.arange(0, 2.0, 0.01)
    q = np.stack([0.8 * np.sin(np.pi * t), 0.5 * np.cos(np.pi * t)], axis=1)
    duty = nedyn.duty_cycle(nedyn.lecture_arm(), t, q)
    assert [r["joint"] for r in rows] == ["joint1", "joint2"]
    assert float(rows[0]["peak_torque"]) == pytest.approx(duty.peak_torque[0], rel=1e-9)
    for name in ("torque_speed.png", "bearing_loads.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    assert "nothing checked" in (out / "report.md").read_text()
    passing = write_ratings(tmp_path / "ok.toml", peak=2 * duty.peak_torque[0])
    assert main(["size", "2r", "--trajectory", cycle, "--ratings", passing, "--out", str(out), "--force"]) == 0
    assert "PASSED" in (out / "report.md").read_text()
    failing = write_ratings(tmp_path / "bad.toml", peak=0.5 * duty.peak_torque[0])
    assert main(["size", "2r", "--trajectory", cycle, "--ratings", failing, "--out", str(out), "--force"]) == 1
    report = (out / "report.md").read_text()
    assert "FAILED" in report and "gear.repeated_peak_torque" in report
    assert "FAILED: joint1 gear.repeated_peak_torque" in capsys.readouterr().out


def test_size_never_overwrites_without_force(tmp_path, capsys):
    cycle = write_cycle(tmp_path / "c.csv")
    out = tmp_path / "o"
    out.mkdir()
    (out / "duty.csv").write_text("keep me")
    assert main(["size", "2r", "--trajectory", cycle, "--out", str(out)]) == 2
    one_line_error(capsys, "duty.csv", "--force")
    assert (out / "duty.csv").read_text() == "keep me" and not (out / "report.md").exists()


@pytest.mark.parametrize("case, needles", [
    ("unknown joint", ["no joint named 'elbow'"]),
    ("zero rating", ["gear.repeated_peak_torque: must be positive"]),
    ("joints do not match", ["column 'q3': robot 'planar_2r' has 2 joints", "c.csv:1:4"]),
    ("no time", ["no 't' column"]),
])
def test_size_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, case, needles):
    cycle = write_cycle(tmp_path / "c.csv")
    ratings = None
    if case == "unknown joint":
        ratings = write_ratings(tmp_path / "r.toml", joint="elbow")
    elif case == "zero rating":
        ratings = write_ratings(tmp_path / "r.toml", peak=0)
    elif case == "joints do not match":
        t = np.arange(0, 1, 0.01)
        cycle = write_cycle(tmp_path / "c.csv", "t,q1,q2,q3", np.column_stack([t, t, t, t]))
    else:
        cycle = write_cycle(tmp_path / "c.csv", "time,q1,q2", np.zeros((100, 3)))
    out = tmp_path / "o"
    argv = ["size", "2r", "--trajectory", cycle, "--out", str(out)] + (["--ratings", ratings] if ratings else [])
    assert main(argv) == 2
    one_line_error(capsys, *needles)
    assert not out.exists()


@pytest.mark.parametrize("existing", [False, True])
def test_size_and_envelope_write_their_files_together_or_none(tmp_path, capsys, monkeypatch, existing):
    """A step failing after the first file is written (here the last figure; in the field an overflow in a
    plot) leaves nothing: the outputs are staged like every other command's."""
    import nedyn.design.envelope
    import nedyn.plotting.design

    def fail(*args, **kwargs):
        raise ValueError("failed half way")

    out = tmp_path / "out"
    if existing:
        out.mkdir()
    monkeypatch.setattr(nedyn.plotting.design, "plot_bearing_loads", fail)
    assert main(["size", "2r", "--trajectory", write_cycle(tmp_path / "c.csv"), "--out", str(out)]) == 2
    one_line_error(capsys, "failed half way")
    monkeypatch.setattr(nedyn.design.envelope.LoadEnvelope, "report", fail)
    assert main(["envelope", "2r", "--samples", "2e3", "--qdd-max", "3", "--qd-max", "1", "--out", str(out)]) == 2
    one_line_error(capsys, "failed half way")
    assert sorted(os.listdir(tmp_path)) == (["c.csv", "out"] if existing else ["c.csv"])
    assert not existing or os.listdir(out) == []


def test_envelope_writes_parsable_outputs(tmp_path, capsys):
    out = tmp_path / "e"
    argv = ["envelope", "2r", "--samples", "2e3", "--qdd-max", "3", "5", "--qd-max", "0", "--out", str(out)]
    assert main(argv) == 0
    rows = read_rows(out / "envelope.csv")
    env = nedyn.load_envelope(nedyn.lecture_arm(), samples=2000, qd_max=0, qdd_max=[3, 5])
    assert [r["joint"] for r in rows] == ["joint1", "joint2"]
    assert float(rows[0]["peak_torque"]) == pytest.approx(env.peak_torque[0], rel=1e-9)
    states = read_rows(out / "worst_states.csv")
    assert len(states) == 10 and states[0]["quantity"] == "torque" and float(states[0]["qdd1"]) == pytest.approx(
        env.worst_state("torque", 0)[2][0], rel=1e-9)
    text = (out / "envelope.md").read_text()
    assert "| joint1 |" in text and text.startswith("# Load envelope of planar_2r\n")
    assert text.index("## Gap between the two streams") < text.index("## Inputs")
    assert main(argv) == 2
    one_line_error(capsys, "exists", "--force")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("extra, needles", [
    ([], ["--qdd-max: required"]),
    (["--qdd-max", "1", "--qd-max", "1", "--q-range", "0,1", "1,1"], ["--q-range: joint 'joint2': lower 1 >= upper 1"]),
    (["--qdd-max", "1"], ["--qd-max: joint 'joint1' has no velocity limit"]),
    (["--qdd-max", "1", "2", "3", "--qd-max", "1"], ["--qdd-max: expected 2"]),
    (["--qdd-max", "1", "--qd-max", "1", "--samples", "lots"], ["--samples: expected a number"]),
])
def test_envelope_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, extra, needles):
    out = tmp_path / "e"
    assert main(["envelope", "2r", "--out", str(out)] + extra) == 2
    one_line_error(capsys, *needles)
    assert not out.exists()


def test_envelope_unreachable_scheduler_times_out(tmp_path, capsys):
    pytest.importorskip("distributed")
    out = tmp_path / "e"
    address = f"tcp://127.0.0.1:{free_port()}"
    argv = ["envelope", "2r", "--qdd-max", "1", "--qd-max", "1", "--scheduler", address, "--timeout", "1",
            "--out", str(out)]
    assert main(argv) == 2
    one_line_error(capsys, address, "within 1 s")
    assert not out.exists()


@pytest.fixture
def fake_scheduler():
    """start(reply) -> address of a server that accepts connections and sends them ``reply`` (b"": nothing)."""
    import threading

    servers, held = [], []

    def start(reply):
        server = socket.socket()
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        servers.append(server)

        def serve():
            while True:
                try:
                    conn, _ = server.accept()
                except OSError:           # closed at the end of the test
                    return
                held.append(conn)         # kept open: a silent server never replies nor hangs up
                if reply:
                    conn.sendall(reply)

        threading.Thread(target=serve, daemon=True).start()
        return f"tcp://127.0.0.1:{server.getsockname()[1]}"

    yield start
    for sock in servers + held:
        sock.close()


ENVELOPE = ["envelope", "2r", "--qdd-max", "1", "--qd-max", "1", "--samples", "1e3"]


@pytest.mark.parametrize("reply, needle", [
    (b"", "no Dask scheduler answered within 1 s"),                                # accepts, never replies
    (b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 4, "something answered, but not as a Dask "
     "scheduler does ("),                                                           # a web server: a 3 EiB frame
    (b"\x01\x00\x00\x00\x00\x00\x00\x00\xff\xff\xff", "something answered, but not as a Dask scheduler does "
     "(error: unpack_from requires"),                                               # a bad frame header
])
def test_a_server_that_is_no_scheduler_is_one_line_within_the_timeout(tmp_path, capsys, fake_scheduler, reply,
                                                                      needle):
    pytest.importorskip("distributed")
    address = fake_scheduler(reply)
    out = tmp_path / "e"
    assert main(ENVELOPE + ["--scheduler", address, "--timeout", "1", "--out", str(out)]) == 2
    one_line_error(capsys, f"--scheduler {address}: {needle}")
    assert not out.exists()


@pytest.mark.parametrize("address", ["foo://bar:1", "127.0.0.1", "tcp://127.0.0.1:99999", "tcp://:8786", "a b:1"])
def test_a_malformed_scheduler_address_is_named_at_once(tmp_path, capsys, address):
    assert main(ENVELOPE + ["--scheduler", address, "--out", str(tmp_path / "e")]) == 2
    one_line_error(capsys, f"--scheduler '{address}': not a scheduler address; expected tcp://HOST:PORT")


def test_more_workers_than_fit_are_refused_naming_the_most_that_do(tmp_path, capsys, monkeypatch):
    from nedyn.design import envelope_dask

    cpus = len(os.sched_getaffinity(0))
    assert main(ENVELOPE + ["--workers", "100000", "--out", str(tmp_path / "e")]) == 2
    one_line_error(capsys, "--workers: 100000 local workers do not fit here: at most ", f"({cpus} CPUs this process")
    monkeypatch.setattr(envelope_dask, "available_memory", lambda: 0.45e9)
    assert main(ENVELOPE + ["--workers", "2", "--out", str(tmp_path / "e")]) == 2
    one_line_error(capsys, "at most 1 (", "0.45 GB of memory available at about 300 MB a worker)")
    monkeypatch.setattr(envelope_dask, "available_memory", lambda: 0.1e9)
    assert main(ENVELOPE + ["--workers", "1", "--out", str(tmp_path / "e")]) == 2
    one_line_error(capsys, "--workers: 1 local workers do not fit here: not even one fits")
    assert not (tmp_path / "e").exists()


def test_an_absurd_sample_count_is_refused_before_any_work(tmp_path, capsys):
    assert main(ENVELOPE[:-2] + ["--samples", "1e15", "--out", str(tmp_path / "e")]) == 2
    one_line_error(capsys, "--samples: 1e+15 states are more than the 1e+11 an envelope samples")
    with pytest.raises(ValueError, match=r"^samples: 1e\+15 states are more than"):
        nedyn.load_envelope(nedyn.planar_2r(), samples=10**15, qd_max=1, qdd_max=1)


def test_loads_with_a_payload_writes_q_beside_the_loads(tmp_path):
    cycle = tmp_path / "t.csv"
    cycle.write_text("t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0.3,-0.2,1,2,0.5,-1\n")
    out = tmp_path / "l.csv"
    assert main(["loads", "2r", "--trajectory", str(cycle), "--payload", "m=2,com=0.1,0,0", "--out", str(out)]) == 0
    row = read_rows(out)[0]
    expected = nedyn.joint_loads(nedyn.lecture_arm().with_payload(2.0, [0.1, 0, 0]), [0.3, -0.2], [1, 2], [0.5, -1])
    assert float(row["q1"]) == 0.3 and float(row["q2"]) == -0.2
    assert float(row["tau1"]) == pytest.approx(expected.tau[0], rel=1e-9)
    assert float(row["f2_y"]) == pytest.approx(expected.force[1, 1], rel=1e-9)
