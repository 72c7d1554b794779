"""The generated-kernel cache is trusted only when it is nedyn's (issue 24): a module planted, forged, damaged,
replaced by a folder or a link is never imported but generated again; a cache folder another user owns or may
write, or one that cannot be written, is replaced by a private temporary folder; each with exactly one
CacheWarning naming the path and the rule, and the specialised robot's torques equal the generic ones.

Every test starts with nothing of the generated modules in memory (``_LOADED`` and ``sys.modules`` emptied of
them, restored afterwards), so each really reads and writes the disk.  The tests run as root, where permission
bits do not stop a write: an unwritable cache is simulated by making the write fail."""

import errno
import os
import stat
import sys
import warnings

import numpy as np
import pytest

import nedyn
from nedyn import CacheWarning
from nedyn.unrolled import cache_files, generated

ARM = nedyn.planar_2r(m1=2.5, m2=1.25, l1=0.9, l2=0.7)
KEY = generated.content_key(ARM.compiled.array, 1e-12)
NAME = f"g_{KEY}.py"
STATE = np.array([0.3, -0.7]), np.array([1.0, 2.0]), np.array([0.5, -1.5])


@pytest.fixture
def fresh(monkeypatch):
    """No generated module in memory: each specialize goes to the disk."""
    monkeypatch.setattr(generated, "_LOADED", {})
    kept = {name: sys.modules.pop(name) for name in list(sys.modules) if name.startswith("nedyn_generated_")}
    yield
    for name in [n for n in sys.modules if n.startswith("nedyn_generated_")]:
        del sys.modules[name]
    sys.modules.update(kept)


@pytest.fixture
def cache(tmp_path, monkeypatch, fresh):
    """An empty cache folder of this user, mode 0700, as NEDYN_CACHE_DIR."""
    folder = tmp_path / "cache"
    folder.mkdir(mode=0o700)
    monkeypatch.setenv("NEDYN_CACHE_DIR", str(folder))
    return folder


def specialised(expect):
    """The specialised ARM, checked against the generic torques; ``expect`` CacheWarning messages must each
    contain one of the given strings (none: no CacheWarning)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fast = nedyn.specialize(ARM)
        tau = nedyn.inverse_dynamics(fast, *STATE)
    texts = [str(w.message) for w in caught if issubclass(w.category, CacheWarning)]
    assert len(texts) == len(expect), texts
    for text, part in zip(texts, expect, strict=True):
        assert part in text, text
    assert fast.generated is not None and fast.generated.key == KEY
    np.testing.assert_allclose(tau, nedyn.inverse_dynamics(ARM, *STATE), rtol=0, atol=1e-12)
    return fast


def sealed_text():
    """The module nedyn writes for ARM (generated here, not through the cache)."""
    return cache_files.seal(KEY, generated._generate(ARM.compiled.array, 1e-12, ARM.name, KEY))


def assert_good_module(path):
    """``path`` is a regular file of this user, mode 0600, that checks."""
    info = os.lstat(path)
    assert stat.S_ISREG(info.st_mode) and stat.S_IMODE(info.st_mode) == 0o600 and info.st_uid == os.getuid()
    cache_files.read_sealed(str(path), KEY)


def in_private_folder(fast):
    assert os.path.dirname(fast.generated.path) == cache_files.private_folder()
    assert_good_module(fast.generated.path)


def test_a_clean_cache_is_written_and_a_second_load_reads_it_without_a_warning(cache):
    fast = specialised([])
    assert fast.generated.path == str(cache / NAME)
    assert_good_module(cache / NAME)
    before = os.stat(cache / NAME).st_mtime_ns
    generated._LOADED.clear()
    del sys.modules[f"nedyn_generated_{KEY}"]
    specialised([])
    assert os.stat(cache / NAME).st_mtime_ns == before        # read, not written again


def test_a_planted_module_is_never_imported(cache, tmp_path):
    marker = tmp_path / "marker"
    (cache / NAME).write_text(f"open({str(marker)!r}, 'w').write('ran')\n")
    os.chmod(cache / NAME, 0o600)
    fast = specialised([f"{cache / NAME}: does not start with nedyn's header line"])
    assert not marker.exists()
    assert fast.generated.path == str(cache / NAME)
    assert_good_module(cache / NAME)
    assert not marker.exists()


def test_a_forged_header_with_the_wrong_hash_is_never_imported(cache, tmp_path):
    marker = tmp_path / "marker"
    payload = f"open({str(marker)!r}, 'w').write('ran')\n"
    (cache / NAME).write_text(f"# nedyn generated module key={KEY} sha256={'0' * 64}\n{payload}")
    os.chmod(cache / NAME, 0o600)
    specialised(["does not match the SHA-256 of its header"])
    assert not marker.exists()
    assert_good_module(cache / NAME)


def test_a_module_sealed_for_another_key_is_refused(cache, tmp_path):
    marker = tmp_path / "marker"
    other = "f" * 32
    (cache / NAME).write_bytes(cache_files.seal(other, f"open({str(marker)!r}, 'w').write('ran')\n"))
    os.chmod(cache / NAME, 0o600)
    specialised([f"is sealed for key {other}, not for its own key {KEY}"])
    assert not marker.exists()
    assert_good_module(cache / NAME)


def test_an_empty_module_is_generated_again(cache):
    (cache / NAME).touch(mode=0o600)
    specialised([f"{cache / NAME}: is empty; not imported, generated again"])
    assert_good_module(cache / NAME)


def test_a_truncated_module_is_generated_again(cache):
    text = sealed_text()
    (cache / NAME).write_bytes(text[: len(text) // 2])
    os.chmod(cache / NAME, 0o600)
    specialised(["does not match the SHA-256"])
    assert (cache / NAME).read_bytes() == text


def test_a_good_module_another_user_may_write_is_refused(cache, tmp_path):
    (cache / NAME).write_bytes(sealed_text())
    os.chmod(cache / NAME, 0o666)
    specialised(["is writable by group and others (mode 0666)"])
    assert_good_module(cache / NAME)


def test_a_good_module_another_user_owns_is_refused(cache):
    (cache / NAME).write_bytes(sealed_text())
    os.chmod(cache / NAME, 0o600)
    os.chown(cache / NAME, 12345, 12345)
    specialised([f"is owned by uid 12345, not by this user (uid {os.getuid()})"])
    assert_good_module(cache / NAME)


@pytest.mark.parametrize("empty", [True, False], ids=["empty", "with-a-file"])
def test_a_folder_at_the_module_path_is_moved_aside(cache, empty):
    (cache / NAME).mkdir()
    if not empty:
        (cache / NAME / "kept").write_text("someone's file")
    specialised([f"{cache / NAME}: is a folder; not imported, generated again"])
    assert_good_module(cache / NAME)
    aside = [p for p in cache.iterdir() if p.name.startswith(NAME + ".aside-")]
    assert len(aside) == (0 if empty else 1)
    assert empty or (aside[0] / "kept").read_text() == "someone's file"


def test_a_dangling_symlink_is_replaced(cache):
    os.symlink(cache / "nowhere.py", cache / NAME)
    specialised(["is a symbolic link"])
    assert_good_module(cache / NAME)
    assert not (cache / "nowhere.py").exists()


def test_a_symlink_to_a_good_module_elsewhere_is_not_followed(cache, tmp_path):
    elsewhere = tmp_path / "elsewhere.py"
    elsewhere.write_bytes(sealed_text())
    os.chmod(elsewhere, 0o600)
    os.symlink(elsewhere, cache / NAME)
    fast = specialised([f"{cache / NAME}: is a symbolic link"])
    assert fast.generated.path == str(cache / NAME)
    assert_good_module(cache / NAME)                         # a file of its own now
    assert elsewhere.read_bytes() == sealed_text()           # the link's target untouched


def test_a_damaged_module_with_a_stale_new_file_is_generated_again(cache, tmp_path):
    marker = tmp_path / "marker"
    (cache / NAME).write_text("def tau_single(:\n")            # the SyntaxError case of nedyn before issue 24
    (cache / (NAME + ".new")).write_text(f"open({str(marker)!r}, 'w').write('ran')\n")
    specialised([f"{cache / NAME}:"])
    assert not marker.exists() and not (cache / (NAME + ".new")).exists()
    assert (cache / NAME).read_bytes() == sealed_text()


def test_a_stale_new_file_beside_a_good_module_is_never_read(cache, tmp_path):
    marker = tmp_path / "marker"
    (cache / NAME).write_bytes(sealed_text())
    os.chmod(cache / NAME, 0o600)
    (cache / (NAME + ".new")).write_text(f"open({str(marker)!r}, 'w').write('ran')\n")
    specialised([])
    assert not marker.exists()


@pytest.mark.parametrize("below", [False, True], ids=["the-file", "below-the-file"])
def test_a_cache_path_that_is_a_file_falls_back_to_the_private_folder(tmp_path, monkeypatch, fresh, below):
    (tmp_path / "file").write_text("not a folder")
    folder = tmp_path / "file" / "sub" if below else tmp_path / "file"
    monkeypatch.setenv("NEDYN_CACHE_DIR", str(folder))
    why = "Not a directory" if below else "it is a file, not a folder"
    fast = specialised([f"the generated-kernel cache {folder} cannot be written ({why}); the kernels are "
                        f"generated into {cache_files.private_folder()}"])
    in_private_folder(fast)
    assert (tmp_path / "file").read_text() == "not a folder"


@pytest.mark.parametrize("error", [errno.EACCES, errno.EROFS, errno.ENOSPC, errno.EDQUOT])
def test_an_unwritable_cache_falls_back_to_the_private_folder(cache, monkeypatch, error):
    # root writes through permission bits: the cache's writes fail instead, the private folder's do not
    real = cache_files.write_staged

    def failing(folder, *args, **kwargs):
        if os.path.samefile(folder, cache):
            raise OSError(error, os.strerror(error), str(folder))
        return real(folder, *args, **kwargs)

    monkeypatch.setattr(cache_files, "write_staged", failing)
    fast = specialised([f"the generated-kernel cache {cache} cannot be written ({os.strerror(error)})"])
    in_private_folder(fast)
    assert list(cache.iterdir()) == []


def test_a_damaged_module_in_an_unwritable_cache_gives_one_warning(cache, monkeypatch):
    (cache / NAME).touch(mode=0o600)

    def failing(folder, *args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied", str(folder))

    real = cache_files.write_staged
    monkeypatch.setattr(cache_files, "write_staged",
                        lambda folder, *a, **k: (failing if os.path.samefile(folder, cache) else real)(folder, *a, **k))
    in_private_folder(specialised([f"{cache} cannot be written (Permission denied)"]))


def test_a_cache_folder_others_may_write_is_not_used(cache):
    os.chmod(cache, 0o777)
    fast = specialised([f"the generated-kernel cache {cache} is writable by group and others (mode 0777), not only "
                        "by its owner, so another user could put code there"])
    in_private_folder(fast)
    assert list(cache.iterdir()) == []
    assert stat.S_IMODE(os.stat(cache).st_mode) == 0o777      # refused, not changed


def test_a_cache_folder_another_user_owns_is_not_used(cache):
    os.chown(cache, 12345, 12345)
    fast = specialised([f"the generated-kernel cache {cache} is owned by uid 12345, not by this user"])
    in_private_folder(fast)
    assert list(cache.iterdir()) == []


def test_a_shared_numba_cache_folder_planted_by_another_user_is_not_used(tmp_path, monkeypatch, fresh):
    # NUMBA_CACHE_DIR shared: another user made nedyn-generated in it first and planted a module
    monkeypatch.delenv("NEDYN_CACHE_DIR")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    planted = tmp_path / "numba" / "nedyn-generated"
    planted.mkdir(parents=True)
    marker = tmp_path / "marker"
    (planted / NAME).write_bytes(cache_files.seal(KEY, f"open({str(marker)!r}, 'w').write('ran')\n"))
    os.chown(planted, 12345, 12345)
    in_private_folder(specialised([f"{planted} is owned by uid 12345"]))
    assert not marker.exists()


@pytest.mark.parametrize("umask", [0o000, 0o022, 0o277], ids=["umask-000", "umask-022", "umask-277"])
def test_folders_are_0700_and_modules_0600_whatever_the_umask(tmp_path, monkeypatch, fresh, umask):
    monkeypatch.setenv("NEDYN_CACHE_DIR", str(tmp_path / "a" / "b" / "c"))
    old = os.umask(umask)
    try:
        fast = specialised([])
    finally:
        os.umask(old)
    for folder in ("a", "a/b", "a/b/c"):
        assert stat.S_IMODE(os.stat(tmp_path / folder).st_mode) == 0o700, folder
    assert fast.generated.path == str(tmp_path / "a" / "b" / "c" / NAME)
    assert_good_module(fast.generated.path)


def test_the_private_folder_is_one_per_process_and_private():
    folder = cache_files.private_folder()
    assert cache_files.private_folder() == folder
    info = os.stat(folder)
    assert stat.S_IMODE(info.st_mode) == 0o700 and info.st_uid == os.getuid()


def test_the_module_runs_from_the_bytes_checked_not_from_the_file_again(tmp_path):
    # the file changed after the check (time of check, time of use): what runs is what was checked
    path = tmp_path / "g.py"
    path.write_text("VALUE = 'checked'\n")
    text = path.read_text()
    path.write_text("VALUE = 'swapped'\n")
    module = cache_files.execute(str(path), text, "nedyn_generated_toctou_probe")
    try:
        assert module.VALUE == "checked" and module.__file__ == str(path)
    finally:
        del sys.modules["nedyn_generated_toctou_probe"]
