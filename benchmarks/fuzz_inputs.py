"""Fuzzing of the readers users feed text to: URDF, DH tables (TOML and YAML), CSV logs, expressions,
ratings files, payload specs, Dask scheduler addresses and ROS 2 bags.

Each generated input must end in a result or in the reader's documented error; anything else
(another exception, a hang) is a finding, printed with the input that caused it.

    python benchmarks/fuzz_inputs.py                 # 100,000 inputs (about 11,000 per reader), seed 0
    python benchmarks/fuzz_inputs.py --count 2000    # a quick run

Inputs are mutations of valid seeds (bytes flipped, inserted, deleted; numbers replaced by hostile
tokens such as ``nan``, ``1e999``, ``1_000``, ``true``, ``"2"``; elements duplicated, nested, cut;
DOCTYPEs, entities, XIncludes and YAML aliases injected) and, for expressions, random syntax trees
mixing the allowed grammar with what must be refused (attributes, calls, imports, huge powers).
CSV inputs are read by both table readers (numpy's fast path and the exact row-by-row one): a
difference between them is a finding too.  An address the scheduler check accepts must be one
distributed parses.  Bags are written once with ``rosbags`` (an ``.mcap`` and a ``.db3``) and
their bytes mutated.  The test suite runs a small sample of the same generators (tests/test_fuzz.py).
"""

from __future__ import annotations

import argparse
import atexit
import os
import random
import shutil
import tempfile
import time
import warnings

import numpy as np

import nedyn
from nedyn.cli.common import CLIError
from nedyn.cli.design import check_address
from nedyn.design.ratings import parse_ratings
from nedyn.errors import DataFileError
from nedyn.expressions import ExpressionError, parse_expression
from nedyn.logs import tables
from nedyn.model.dh_files import from_dh_file

try:                 # imported here, not in the first input's time
    from distributed.comm.addressing import parse_address, parse_host_port
except ImportError:  # without distributed, addresses get the CLI's check alone
    parse_address = parse_host_port = None

HOSTILE_NUMBERS = ["nan", "NaN", "inf", "-inf", "1e999", "-1e999", "1_000", "0x10", "", " ", "a", "true",
                   "'2'", '"2"', "1e-400", "-0", "1.2.3", "1e", "--1", "+", "9" * 400, "1,5", "∞", "\x00"]

URDF_SEED = """<?xml version="1.0"?>
<robot name="fuzz">
  <link name="base"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="5"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
    <visual><geometry><box size="0.4 0.05 0.05"/></geometry></visual></link>
  <link name="fore"><inertial><origin xyz="0.1 0 0" rpy="0 0.3 0"/><mass value="1"/>
    <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="2"/><dynamics damping="0.1" friction="0.05"/></joint>
  <joint name="elbow" type="prismatic"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" effort="20" velocity="1"/></joint>
  <joint name="flange" type="fixed"><parent link="fore"/><child link="tool"/><origin xyz="0.2 0 0"/></joint>
</robot>
"""

URDF_INSERTS = ['<!DOCTYPE robot [<!ENTITY a "aaaa">]>', '<!DOCTYPE robot SYSTEM "http://example.invalid/x.dtd">',
                '<xi:include xmlns:xi="http://www.w3.org/2001/XInclude" href="/etc/passwd"/>', "&a;",
                '<link name="base"/>', '<joint name="elbow" type="fixed"><parent link="a"/><child link="b"/></joint>',
                "<inertia/>", "<x>" * 40 + "</x>" * 40, '<joint name="j" type="planar"/>', "<![CDATA[x]]>",
                "<!-- c -->", '<?pi x?>', "</robot>", "<robot>", '<mass value="-1"/>']

TOML_SEED = """name = "fuzz"
convention = "standard"
gravity = [0.0, 0.0, -9.81]
[[links]]
a = 0.4
alpha = 1.5707963267948966
d = 0.1
mass = 2.0
com = [-0.2, 0.0, 0.0]
inertia = [0.01, 0.07, 0.07, 0.0, 0.0, 0.0]
qlim = [-2.0, 2.0]
[[links]]
a = 0.3
kind = "prismatic"
mass = 1.0
com = [0.0, 0.0, 0.1]
inertia = [[0.02, 0, 0], [0, 0.02, 0], [0, 0, 0.01]]
viscous = 0.1
"""

YAML_SEED = """name: fuzz
convention: modified
gravity: [0, 0, -9.81]
links:
  - {a: 0.0, alpha: 0.0, d: 0.3, mass: 2.0, com: [0, 0, -0.1], inertia: [0.02, 0.02, 0.01, 0, 0, 0]}
  - a: 0.4
    alpha: -1.5707963267948966
    mass: 1.5
    com: [0.2, 0, 0]
    inertia: [0.005, 0.03, 0.03, 0, 0, 0]
    qlim: [-1.5, 1.5]
"""

DH_INSERTS = {"toml": ["gravity = [nan, 0, 0]", "d = true", 'mass = "2"', "com = 0.5", "qlim = [1, 2, 3]",
                       "[[links]]", "inertia_check = \"warn\"", "tool = [[1,0,0,0]]", "a = 1e999", "name = 3"],
              "yaml": ["x: &a [1, 2, 3]", "name: *a", "links: *a", "gravity: [.nan, 0, 0]", "  - {d: yes}",
                       "mass: '2'", "!!python/object:os.system", "com: 0.5", "? [a, b]\n: 1", "%YAML 1.1"]}

CSV_SEED = "t,q1,q2,qd1,qd2,qdd1,qdd2\n" + "".join(
    f"{k * 0.01:.2f},{0.1 * k:.3f},{-0.05 * k:.3f},0.1,-0.05,0,0\n" for k in range(8))

CSV_INSERTS = ["t,t", ",,,", '"a,b"', "\x00", "1_000", "nan", "inf", "1e999", "\r\n", '"', "\ufeff", "q1"]

RATINGS_SEED = """[joint1.gear]
ratio = 100
efficiency = 0.8
rated_torque = 51
rated_input_speed = 2000
rated_life_h = 7000
repeated_peak_torque = 100
max_input_speed = 6500
[joint1.bearing]
dynamic_rating = 21800
static_rating = 5000
pitch_diameter = 0.05
allowable_tilting_moment = 400
[joint2.motor]
rated_torque = 1.3
peak_torque = 3.8
max_speed = 6000
"""

RATINGS_INSERTS = ["ratio = 0", "ratio = 1e-320", "[joint3.gear]", "[joint1.gear]", "efficiency = 2", "x = 1",
                   "pitch_diameter = 1e308", "peak_torque = nan", "[joint1.brake]", "ratio = true", 'ratio = "2"',
                   "load_factor = 0.5", "offset = inf", "[[joint1]]", "joint1 = 3", "required_life_h = -1"]

PAYLOAD_SEED = "m=2.5,com=0.01,0,0.1,inertia=0.2,0.25,0.3,0.01,0.02,0.03,frame=link2"
PAYLOAD_INSERTS = ["link=tool", "frame=", "m=", "m=-1", "com=1,2", "inertia=1,2,3,4", ",,", "=", "@", "frame=99",
                   "m=nan", "m=1e999", "frame=-1", "frame=True", "inertia=0,0,1", "# c\n", "\n", "frame=link1"]

ADDRESS_SEEDS = ["tcp://127.0.0.1:8786", "tls://scheduler.example.org:8786", "127.0.0.1:8786", "[::1]:8786",
                 "ws://h:1", "ucx://10.0.0.2:13337"]
ADDRESS_INSERTS = ["://", ":", "99999", "0", "-1", " ", "[", "]", "ucx://", "foo://", "\x00", "é", "%", "@", "/",
                   "tcp://", ":8786", "localhost", "::"]

EXPR_ATOMS = ["m1", "m2", "l1", "lc2", "theta1", "qd2", "I1", "g", "pi", "0.5", "2", "1e3", "3/4", "1e400",
              "9" * 500, "x_unknown", "__import__", "os", "True", "None", "'s'", "1j", "...", "[]", "{}"]
EXPR_BINARY = ["+", "-", "*", "/", "**", "^", "//", "%", "@", "&", "<<", "==", " and ", " if 1 else "]
EXPR_FUNCS = ["sin", "cos", "tan", "sqrt", "exp", "log", "abs", "eval", "exec", "getattr", "open", "lambda x:"]


def _number(rng):
    """A hostile token, or (as often) a plain number that keeps the input meaningful."""
    if rng.random() < 0.5:
        return rng.choice(HOSTILE_NUMBERS)
    return rng.choice([f"{rng.uniform(-2, 2):.4g}", str(rng.randint(0, 9)), f"{rng.uniform(0, 1):.2e}"])


def mutate(text, rng, inserts, numbers=True):
    """One to four random edits of ``text`` (a third of the inputs get a single, milder one)."""
    mild = rng.random() < 0.35
    for _ in range(1 if mild else rng.randint(1, 4)):
        choice = rng.random() * (0.25 if mild else 1.0)
        pos = rng.randrange(len(text) + 1) if text else 0
        if choice < 0.25 and numbers:              # a number replaced by a hostile token
            starts = [i for i, c in enumerate(text) if c.isdigit() and (i == 0 or not text[i - 1].isalnum())]
            if starts:
                i = rng.choice(starts)
                j = i
                while j < len(text) and (text[j].isdigit() or text[j] in ".e-"):
                    j += 1
                text = text[:i] + (_number(rng) if not mild else f"{rng.uniform(0.01, 2):.3g}") + text[j:]
        elif choice < 0.45:                        # a known troublemaker inserted
            text = text[:pos] + rng.choice(inserts) + text[pos:]
        elif choice < 0.6:                         # a span deleted
            text = text[:pos] + text[pos + rng.randint(1, 40):]
        elif choice < 0.7:                         # a span duplicated
            end = min(len(text), pos + rng.randint(1, 200))
            text = text[:end] + text[pos:end] + text[end:]
        elif choice < 0.8:                         # truncated
            text = text[:pos]
        elif choice < 0.92:                        # random characters
            text = text[:pos] + "".join(chr(rng.choice([rng.randint(32, 126), rng.randint(0, 0x2fff)]))
                                        for _ in range(rng.randint(1, 8))) + text[pos:]
        else:                                      # a line swapped with another
            lines = text.split("\n")
            if len(lines) > 2:
                a, b = rng.randrange(len(lines)), rng.randrange(len(lines))
                lines[a], lines[b] = lines[b], lines[a]
                text = "\n".join(lines)
    return text


def random_expression(rng, depth=0):
    """A random expression: mostly the allowed grammar, sometimes what the parser must refuse."""
    roll = rng.random()
    if depth > 4 or roll < 0.3:
        return rng.choice(EXPR_ATOMS)
    if roll < 0.65:
        return f"({random_expression(rng, depth + 1)}{rng.choice(EXPR_BINARY)}{random_expression(rng, depth + 1)})"
    if roll < 0.85:
        return f"{rng.choice(EXPR_FUNCS)}({random_expression(rng, depth + 1)})"
    if roll < 0.9:
        return f"-{random_expression(rng, depth + 1)}"
    if roll < 0.95:
        return f"{random_expression(rng, depth + 1)}.{rng.choice(['real', '__class__', 'subs'])}"
    return f"{random_expression(rng, depth + 1)}[{rng.randint(0, 3)}]"


def _urdf(text, folder):
    return nedyn.from_urdf(text.encode("utf-8", "surrogatepass"))


def _write(folder, name, text):
    path = os.path.join(folder, name)
    with open(path, "w", encoding="utf-8", errors="surrogatepass") as fh:
        fh.write(text)
    return path


def _toml(text, folder):
    return from_dh_file(_write(folder, "t.toml", text))


def _yaml(text, folder):
    return from_dh_file(_write(folder, "t.yaml", text))


def _csv(text, folder):
    """Both table readers: numpy's fast path (read_table) and the exact one must give the same outcome."""
    path = _write(folder, "t.csv", text)

    def outcome(read):
        try:
            header, data, lines = read()
            return header, data.tolist(), lines.tolist()
        except DataFileError as exc:
            return exc

    fast = outcome(lambda: tables.read_table(path))
    with open(path, "rb") as fh:
        exact = outcome(lambda: tables._exact(path, fh, None))
    if isinstance(fast, DataFileError) and isinstance(exact, DataFileError):
        if str(fast) != str(exact):
            raise AssertionError(f"the two table readers disagree: {fast} / {exact}")
        raise fast
    if fast != exact:
        raise AssertionError(f"the two table readers disagree: {str(fast)[:200]} / {str(exact)[:200]}")
    return fast


_ARMS = []


def _arm():
    if not _ARMS:
        _ARMS.append(nedyn.planar_2r())
    return _ARMS[0]


def _ratings(text, folder):
    return parse_ratings(_arm(), _write(folder, "r.toml", text))


def _payload(text, folder):
    """A spec as text, or (one in five) written to a file and given as @FILE; then put on the arm."""
    if text.startswith("@file:"):
        text = "@" + _write(folder, "p.txt", text[len("@file:"):])
    return _arm().with_payload(**nedyn.parse_payload(text))


def _address(text, folder):
    """The CLI's check; an address it accepts must be one distributed can parse (else the user would wait for
    a connection that cannot be made and hear that no scheduler answered)."""
    check_address(text)
    if parse_address is None:
        return text
    _, location = parse_address(text)
    return parse_host_port(location)


_BAGS = {}


def _bag_seeds(folder):
    """{storage: (bag folder, storage file name, its bytes)}: one valid JointState bag of each storage, made once."""
    if not _BAGS:
        import importlib.util

        spec = importlib.util.spec_from_file_location(
            "bags", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "bags.py"))
        bags = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(bags)
        t = np.arange(12) * 0.01
        q = np.column_stack([np.sin(t), np.cos(t)])
        for storage in ("mcap", "sqlite3"):
            seed_dir = os.path.join(folder, f"seed-{storage}")
            bags.write_joint_states(seed_dir, 1_700_000_000_000_000_000 + (t * 1e9).astype(np.int64),
                                    [["joint1", "joint2"]] * t.size, q, q, q, storage=storage)
            name = next(n for n in os.listdir(seed_dir) if n != "metadata.yaml")
            with open(os.path.join(seed_dir, name), "rb") as fh:
                _BAGS[storage] = (seed_dir, name, fh.read())
    return _BAGS


def mutate_bytes(data, rng):
    """One to four byte edits: flipped, inserted, deleted, a span duplicated, truncated, a length field maxed."""
    data = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        pos = rng.randrange(len(data) + 1) if data else 0
        choice = rng.random()
        if choice < 0.3 and data:
            data[min(pos, len(data) - 1)] = rng.randrange(256)
        elif choice < 0.45:
            data[pos:pos] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
        elif choice < 0.6:
            del data[pos:pos + rng.randint(1, 64)]
        elif choice < 0.7:
            end = min(len(data), pos + rng.randint(1, 256))
            data[end:end] = data[pos:end]
        elif choice < 0.8:
            del data[pos:]
        else:                                       # an 8-byte field set to a huge or a negative length
            data[pos:pos + 8] = rng.choice([b"\xff" * 8, b"\x00" * 7 + b"\x80", (2 ** 40).to_bytes(8, "little")])
    return bytes(data)


def _bag(text, folder):
    storage, data = text
    seed_dir, name, _ = _bag_seeds(folder)[storage]
    bag = os.path.join(folder, f"bag-{storage}")
    os.makedirs(bag, exist_ok=True)
    with open(os.path.join(seed_dir, "metadata.yaml"), "rb") as src, open(os.path.join(bag, "metadata.yaml"),
                                                                            "wb") as dst:
        dst.write(src.read())
    with open(os.path.join(bag, name), "wb") as fh:
        fh.write(data)
    return nedyn.read_log(bag, robot=_arm())


_BAG_FOLDER = []


def _bag_input(rng):
    """(storage, mutated bytes) of one of the two seed bags."""
    if not _BAG_FOLDER:
        _BAG_FOLDER.append(tempfile.mkdtemp(prefix="nedyn-fuzz-bags-"))
        atexit.register(shutil.rmtree, _BAG_FOLDER[0], True)
    storage = rng.choice(["mcap", "sqlite3"])
    return storage, mutate_bytes(_bag_seeds(_BAG_FOLDER[0])[storage][2], rng)


_SYMBOLS = None


def _expr(text, folder):
    global _SYMBOLS
    if _SYMBOLS is None:
        import sympy as sp

        _SYMBOLS = {name: sp.Symbol(name) for name in ("m1", "m2", "l1", "lc2", "theta1", "qd2", "I1", "g")}
    return parse_expression(text, _SYMBOLS)


# reader name -> (function, documented errors, input generator)
READERS = {
    "urdf": (_urdf, (nedyn.ModelError,), lambda rng: mutate(URDF_SEED, rng, URDF_INSERTS)),
    "dh-toml": (_toml, (nedyn.ModelError,), lambda rng: mutate(TOML_SEED, rng, DH_INSERTS["toml"])),
    "dh-yaml": (_yaml, (nedyn.ModelError,), lambda rng: mutate(YAML_SEED, rng, DH_INSERTS["yaml"])),
    "csv": (_csv, (DataFileError,), lambda rng: mutate(CSV_SEED, rng, CSV_INSERTS)),
    "expression": (_expr, (ExpressionError,), lambda rng: random_expression(rng) if rng.random() < 0.8
                   else mutate("m1*lc2**2 + I1 + m2*(l1**2 + 2*l1*lc2*cos(theta1))", rng, EXPR_ATOMS)),
    "ratings": (_ratings, (ValueError,), lambda rng: mutate(RATINGS_SEED, rng, RATINGS_INSERTS)),
    "payload": (_payload, (nedyn.ModelError,), lambda rng: ("@file:" if rng.random() < 0.2 else "")
                + mutate(PAYLOAD_SEED, rng, PAYLOAD_INSERTS)),
    "scheduler": (_address, (CLIError,), lambda rng: mutate(rng.choice(ADDRESS_SEEDS), rng, ADDRESS_INSERTS)),
    "bag": (_bag, (DataFileError,), _bag_input),
}


def fuzz(reader, count, seed=0, folder=None):
    """Run ``count`` generated inputs through one reader.

    Returns ``(results, documented errors, findings, slowest seconds, slowest input)``; each finding is
    ``(input, exception)`` for an input that ended in anything but a result or a documented error."""
    fn, documented, generate = READERS[reader]
    rng = random.Random(f"{reader}-{seed}")
    ok = errors = 0
    findings = []
    slowest, slowest_input = 0.0, None
    with tempfile.TemporaryDirectory(prefix="nedyn-fuzz-") as tmp:
        folder = folder or tmp
        try:            # one input first, neither timed nor counted: the reader's imports are not the input's time
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                fn(generate(random.Random("warm-up")), folder)
        except Exception:       # whatever it ends in, the counted inputs below decide
            pass
        for _ in range(count):
            text = generate(rng)
            start = time.perf_counter()
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    fn(text, folder)
                ok += 1
            except documented:
                errors += 1
            except Exception as exc:               # anything else is what we look for
                findings.append((text, exc))
            elapsed = time.perf_counter() - start
            if elapsed > slowest:
                slowest, slowest_input = elapsed, text
    return ok, errors, findings, slowest, slowest_input


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100_000, help="total inputs, split evenly over the readers")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    per = max(1, -(-args.count // len(READERS)))
    total_start = time.perf_counter()
    print("| reader | inputs | results | documented errors | other | slowest input | time |")
    print("|---|---|---|---|---|---|---|")
    bad = []
    totals = [0, 0, 0]
    for reader in READERS:
        start = time.perf_counter()
        ok, errors, findings, slowest, _ = fuzz(reader, per, args.seed)
        bad += [(reader, text, exc) for text, exc in findings]
        totals = [totals[0] + ok, totals[1] + errors, totals[2] + len(findings)]
        print(f"| {reader} | {per:,} | {ok:,} | {errors:,} | {len(findings)} | {slowest * 1e3:.1f} ms | "
              f"{time.perf_counter() - start:.1f} s |")
    print(f"| all | {per * len(READERS):,} | {totals[0]:,} | {totals[1]:,} | {totals[2]} | | "
          f"{time.perf_counter() - total_start:.1f} s |")
    for reader, text, exc in bad[:20]:
        print(f"\n{reader}: {type(exc).__name__}: {exc}\n--- input ---\n{str(text)[:2000]!r}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
