"""The robot's own kernels: generated from its compiled model, cached on disk by content, and
:func:`specialize`, which gives a robot that runs them.

A specialised robot is an ordinary :class:`~nedyn.Robot` whose ``generated`` attribute holds a
:class:`GeneratedKernels`: data, not behaviour -- the generated :class:`~nedyn.kernels.spec.KernelSpec`
of each kernel that has one (inverse dynamics, joint loads, mass matrix, forward dynamics, the
envelope's worst loads).  The dynamics wrappers look it up (:class:`nedyn.dynamics.batch.Kernel`)
and run the generated entry points with the same arguments as the generic ones; every other
kernel (external wrenches, kinematics, Coriolis, regressor) stays generic.

Generation (:mod:`nedyn.unrolled.tracing`, :mod:`nedyn.unrolled.template`) takes tenths of a second;
the module is written once into the cache folder (:func:`cache_dir`) as ``g_<key>.py``, where
the key hashes the model array, the snap tolerance and the generator: nedyn's, numba's and llvmlite's
versions and the bytes of every file that decides the module's text (:func:`generator_files`: the modules
of :mod:`nedyn.unrolled`, and each file of nedyn whose code ran while the programs were traced).  A generated
module runs as the user who imports it, so the cache is trusted only when it is nedyn's
(:mod:`nedyn.unrolled.cache_files` keeps the rules): the folder, and each parent nedyn creates, is
made 0700 whatever the umask, and one another user owns or group or others may write is not used;
each module is a 0600 file whose first line carries its key and the SHA-256 of the rest, read
without following a link, checked (a regular file of this user, that key, that hash) and executed
from the bytes checked.  A module that fails the check (planted, damaged, cut short, a folder or a
link in its place) is never imported but generated again and renamed over it; a folder that cannot
be used or written (another user's, a file, no permission, a read-only or full disk) is replaced by
a private temporary folder of this process.  Either way one :class:`~nedyn.errors.CacheWarning`
names the path and the rule, and the kernels are the same.

A new module is written to a temporary file of the folder and linked into place, so that when two
processes generate the same model at once, the first link wins and the other process uses that
file; numba's own cache, beside it, holds the compiled entry points (numba writes its files
atomically too).  Entry points compile on their first call, as the generic ones do; a later
process loads them from the cache (``__file__`` is the module's real path, which numba's cache
keys on).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import os
import pathlib
import sys
import threading
import warnings
from collections.abc import Callable
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.checks import non_negative
from nedyn.errors import CacheWarning
from nedyn.kernels import spec
from nedyn.kernels.spec import KernelSpec
from nedyn.kernels.worst_loads import WORST
from nedyn.unrolled import cache_files
from nedyn.unrolled.python_source import read_programs

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

GENERATOR = 4       # the generated text's meaning; the generator's and the traced files are hashed into the key too
_LOCK = threading.Lock()
_LOADED: dict[str, GeneratedKernels] = {}


def cache_dir() -> str:
    """The folder of the generated modules: ``$NEDYN_CACHE_DIR``, else ``$NUMBA_CACHE_DIR/nedyn-generated``,
    else ``nedyn/generated`` in the user's cache folder (``$XDG_CACHE_HOME`` or ``~/.cache``)."""
    own = os.environ.get("NEDYN_CACHE_DIR")
    if own:
        return own
    numba_dir = os.environ.get("NUMBA_CACHE_DIR")
    if numba_dir:
        return os.path.join(numba_dir, "nedyn-generated")
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(home, "nedyn", "generated")


@functools.lru_cache(maxsize=1)
def generator_files() -> tuple[str, ...]:
    """The source files that decide a generated module (absolute paths, sorted): every module of
    :mod:`nedyn.unrolled` (the tracer, the program, the printers, the LLVM emitter, the module's template, the
    cache), and every file of nedyn whose code runs while the programs are traced -- recorded by tracing
    :func:`~nedyn.unrolled.tracing.probe_model`'s, whose tracing runs every path that a robot's does (a
    robot's generation checks that it ran no other file, :func:`_generate`)."""
    from nedyn.unrolled.tracing import executed_files, kernel_programs, probe_model

    model = probe_model()       # built outside the recording: building a Robot is no part of the generator
    _, traced = executed_files(lambda: kernel_programs(model))
    own = {str(path) for path in pathlib.Path(__file__).parent.glob("*.py")}
    own.add(os.path.abspath(str(spec.__file__)))     # the entry points' declarations the template reads
    return tuple(sorted(traced | own))


def _file_bytes(path: str) -> bytes:
    return pathlib.Path(path).read_bytes()


@functools.lru_cache(maxsize=1)
def generator_digest() -> str:
    """A hash of everything that decides a generated module's text and compiled code: nedyn's version, the
    generator's meaning (GENERATOR), numba's and llvmlite's versions, and the bytes of
    :func:`generator_files` (each under its path inside the package)."""
    import llvmlite
    import numba

    import nedyn

    digest = hashlib.sha256(f"{nedyn.__version__} {GENERATOR} {numba.__version__} {llvmlite.__version__}".encode())
    package = pathlib.Path(nedyn.__file__).parent
    for path in generator_files():
        data = _file_bytes(path)
        digest.update(f"\0{pathlib.Path(path).relative_to(package).as_posix()} {len(data)}\0".encode())
        digest.update(data)
    return digest.hexdigest()


def content_key(model: np.ndarray, snap: float) -> str:
    """The cache key of a model array and snap tolerance (32 hex digits)."""
    digest = hashlib.sha256(generator_digest().encode())
    digest.update(repr((model.shape, float(snap))).encode())
    digest.update(np.ascontiguousarray(model, dtype=np.float64).tobytes())
    return digest.hexdigest()[:32]


def traced_programs(model: np.ndarray, snap: float) -> list[Any]:
    """The kernel programs of a model array (snapped first), checked to have run no source file outside
    :func:`generator_files`: the cache key, computed before, hashes those (RuntimeError otherwise)."""
    from nedyn.unrolled.tracing import executed_files, kernel_programs, snapped

    folded = snapped(model, snap)
    programs, files = executed_files(lambda: kernel_programs(folded))
    outside = sorted(files - set(generator_files()))
    if outside:
        raise RuntimeError(f"nedyn: tracing this robot ran {', '.join(outside)}, which the generated kernels' "
                           "cache key does not hash (nedyn.unrolled.tracing.probe_model must run it too)")
    return programs


def _generate(model: np.ndarray, snap: float, name: str, key: str, made: dict[str, Any] | None = None) -> str:
    """The module's text; its programs' Listings into ``made`` (when given)."""
    from nedyn.unrolled.template import module_text

    programs = traced_programs(model, snap)
    if made is not None:
        made.update((listing.name, listing) for listing in programs)
    return module_text(programs, model.shape[0] - 1, key, snap, name)


class GeneratedKernels:
    """The generated kernels of one model content (see the module docstring).

    Attributes
    ----------
    key : str
        The content hash (the module is ``g_<key>.py`` in :func:`cache_dir`).
    snap : float
        The snap tolerance the module was generated with.
    path : str
        The generated module's file.
    calls : dict
        The dynamics layer's fast paths for these kernels, filled on first use (by kernel).
    """

    def __init__(self, module: ModuleType, key: str, model: np.ndarray, snap: float, name: str) -> None:
        self.module, self.key, self.snap, self.name = module, key, snap, name
        self.model = model
        self.path = str(module.__file__)
        self.calls: dict[int, Any] = {}
        from nedyn.unrolled.tracing import GENERATED

        # the generic specs with the module's entry points (which take no external wrenches)
        self._specs: dict[int, KernelSpec] = {
            id(spec): dataclasses.replace(spec, single=getattr(module, f"{spec.entry}_single"),
                                          block=getattr(module, f"{spec.entry}_block"), wrenches=False)
            for spec in GENERATED}
        self._blocks = {id(WORST.block): getattr(module, f"{WORST.entry}_block")}

    def spec_for(self, generic: KernelSpec) -> KernelSpec | None:
        """The generated spec that replaces ``generic``, or None (then the generic kernel runs)."""
        return self._specs.get(id(generic))

    def block_for(self, generic: Any) -> Any:
        """The generated block function with ``generic``'s signature, or ``generic`` itself."""
        return self._blocks.get(id(generic), generic)

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        # pickled (a specialised robot sent to a Dask worker) as what it is generated from
        return load, (self.model, self.snap, self.name)

    def __repr__(self) -> str:
        return f"GeneratedKernels({self.name!r}, key={self.key!r}, snap={self.snap!r})"


def _module_text(folder: str, key: str, generate: Callable[[], str]) -> tuple[str, str | None]:
    """The checked text of the module of ``key`` in ``folder``, written first when missing or not nedyn's,
    and a note for the warning when a file there was refused (None when none was).

    Raises Refused when the folder is not the user's own, OSError when it cannot be made or written."""
    cache_files.make_folder(folder)
    problem = cache_files.folder_problem(folder)
    if problem:
        raise cache_files.Refused(problem)
    path = os.path.join(folder, f"g_{key}.py")
    data = b""
    try:
        return cache_files.read_sealed(path, key), None
    except FileNotFoundError:
        data = cache_files.seal(key, generate())
        if cache_files.write_sealed(path, data, replace=False):
            return data.decode("utf-8"), None
        try:        # another process linked its module first: used when it checks
            return cache_files.read_sealed(path, key), None
        except (FileNotFoundError, cache_files.Refused) as exc:
            refused: Exception = exc
    except cache_files.Refused as exc:
        refused = exc
    data = data or cache_files.seal(key, generate())
    with contextlib.suppress(OSError):      # earlier versions' staging name, never read now
        os.unlink(path + ".new")
    cache_files.write_sealed(path, data, replace=True)
    note = f"{path}: {refused}; not imported, generated again" if isinstance(refused, cache_files.Refused) else None
    return data.decode("utf-8"), note


def _cached_module(key: str, generate: Callable[[], str]) -> tuple[str, str]:
    """(path, checked text) of the module of ``key``: from :func:`cache_dir`, or, when that cannot be used
    or written, from this process's private folder; at most one CacheWarning says what was not used."""
    folder = cache_dir()
    try:
        text, note = _module_text(folder, key, generate)
        if note:
            warnings.warn(f"nedyn: generated-kernel cache: {note}", CacheWarning, stacklevel=4)
        return os.path.join(folder, f"g_{key}.py"), text
    except cache_files.Refused as exc:
        why = f"{folder} {exc}, so another user could put code there that would run as this user"
    except OSError as exc:      # no permission, a read-only or full disk, a file in the folder's place
        why = f"{folder} cannot be written ({exc.strerror or type(exc).__name__})"
    private = cache_files.private_folder()
    warnings.warn(f"nedyn: the generated-kernel cache {why}; the kernels are generated into {private}, a "
                  "temporary folder of this process, instead (make the cache a folder of your own, mode 700, "
                  "or set NEDYN_CACHE_DIR to one)", CacheWarning, stacklevel=4)
    path = os.path.join(private, f"g_{key}.py")
    data = cache_files.seal(key, generate())
    cache_files.write_sealed(path, data, replace=True)
    return path, data.decode("utf-8")


def load(model: np.ndarray, snap: float, name: str = "robot") -> GeneratedKernels:
    """The generated kernels of a model array (generated and written if the cache lacks them or holds a
    module that is not nedyn's; see the module docstring)."""
    key = content_key(model, snap)
    with _LOCK:
        kernels = _LOADED.get(key)
        if kernels is not None:
            return kernels
        module = sys.modules.get(f"nedyn_generated_{key}")     # checked when it was executed
        if module is None:
            made: dict[str, Any] = {}
            path, text = _cached_module(key, lambda: _generate(model, snap, name, key, made))
            module = cache_files.execute(path, text, f"nedyn_generated_{key}")
            # the programs the intrinsics compile: as traced, or, for a module from the cache, read back
            # from its printouts once (what is compiled is then what the file says)
            module.LISTINGS.update(made or read_programs(text, module.UNIFORM))
        kernels = _LOADED[key] = GeneratedKernels(module, key, np.array(model), float(snap), name)
        return kernels


def check_snap(snap: float) -> float:
    """``snap`` as a float when it is a tolerance in [0, 0.1); ValueError otherwise."""
    value = non_negative(snap, "snap")
    if value >= 0.1:
        raise ValueError(f"snap: expected a tolerance below 0.1 (how near 0 and +-1 a rotation's entry is snapped), "
                         f"got {snap!r}")
    return value


def specialize(robot: Robot, snap: float = 1e-12) -> Robot:
    """An equivalent robot whose dynamics run code generated for it: the recursion unrolled over its
    bodies, joint kinds fixed, its numbers folded in, structural zeros and ones removed.

    Parameters
    ----------
    robot : nedyn.Robot
        A numeric robot (friction, armature, payloads included: they are part of the model).
    snap : float
        Entries of the fixed rotations and joint axes within ``snap`` of 0, 1 or -1 are taken as
        exactly that (URDF rotations of +-pi/2 give entries of 6e-17); 0 snaps nothing.  Each
        result moves by at most about ``snap`` times its largest term.

    Returns
    -------
    nedyn.Robot
        The same model; :func:`nedyn.inverse_dynamics`, :func:`nedyn.joint_loads` (without external
        wrenches), :func:`nedyn.mass_matrix`, :func:`nedyn.gravity_torques`,
        :func:`nedyn.nonlinear_effects`, :func:`nedyn.forward_dynamics` and
        :func:`nedyn.load_envelope` run the generated kernels on it, single and batched; every
        other function runs as for ``robot``.  Copies made from it (``replace``, ``with_payload``,
        ``with_joint_params``) are not specialised: specialise the final model.

    The kernels are generated on this call (or read from the cache, :func:`cache_dir`) and each
    compiles on its first call (or loads from numba's cache).
    """
    from nedyn.errors import ModelError
    from nedyn.model.robot import Robot

    if not isinstance(robot, Robot):
        raise ValueError(f"robot: expected a nedyn.Robot, got {type(robot).__name__}")
    if robot.mimic:     # the generated kernels are the tree's; the mimic mapping is the generic path's
        raise ModelError(f"robot '{robot.name}': specialize: the mimic joints "
                         f"({', '.join(m.joint for m in robot.mimic)}) are not specialised; run the robot as it is")
    kernels = load(robot.compiled.array, check_snap(snap), robot.name)
    out = robot.replace()
    object.__setattr__(out, "generated", kernels)
    return out
