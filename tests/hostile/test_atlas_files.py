"""Atlas files that cannot lie: 100+ corrupted files, a zip bomb, bit flips, umask, interrupted saves.

Each corruption is written twice where it makes sense: with the checksum recomputed (so that the
validation itself must name what is wrong) and as is (the checksum, or an earlier check, refuses it).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sfplanner as sf
from sfplanner.atlas import storage
from sfplanner.atlas.storage import ALL_MEMBERS, MEMBERS, checksum

from tests.implicit_models import Q_S, make_sinusoid

MECH = make_sinusoid()


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A small complete atlas of the sinusoid, its file and the file's arrays."""
    atlas = sf.build_atlas(MECH, Q_S, b_max=12, r=0.5, epsilon=0.25)
    assert atlas.complete and len(atlas) > 20
    path = tmp_path_factory.mktemp("atlas") / "good.npz"
    atlas.save(path)
    with np.load(path, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    assert set(arrays) == set(ALL_MEMBERS)
    return atlas, path, arrays


def write(path: Path, arrays: dict, fix_checksum: bool = True) -> Path:
    arrays = dict(arrays)
    if fix_checksum and "checksum" in arrays and all(n in arrays for n in ALL_MEMBERS[:-1]):
        try:
            arrays["checksum"] = np.array(checksum(arrays))
        except Exception:  # noqa: BLE001 - a member the checksum cannot read: leave the old one
            pass
    np.savez_compressed(path, **arrays)
    return path


def meta_of(arrays) -> dict:
    return json.loads(str(arrays["meta"]))


def with_meta(arrays, meta) -> dict:
    return {**arrays, "meta": np.array(json.dumps(meta))}


def corruptions(arrays) -> list[tuple[str, dict, str]]:
    """(label, arrays, what the error must say): every one a file that must be refused."""
    out: list[tuple[str, dict, str]] = []
    meta = meta_of(arrays)

    def m(label, change, expect):
        mm = json.loads(json.dumps(meta))
        change(mm)
        out.append((label, with_meta(arrays, mm), expect))

    out.append(("meta list", {**arrays, "meta": np.array(json.dumps([1, 2]))}, "must be a JSON object"))
    out.append(("meta not json", {**arrays, "meta": np.array("{oops")}, "is not JSON"))
    out.append(("meta array", {**arrays, "meta": np.array([1.0, 2.0])}, "text scalar"))
    m("version string", lambda d: d.update(version="1"), "version '1' is not supported")
    m("version 1", lambda d: d.update(version=1), "version 1 is not supported")
    m("version true", lambda d: d.update(version=True), "version True is not supported")
    m("format", lambda d: d.update(format="other"), "meta 'format'")
    m("unknown key", lambda d: d.update(extra=1), "unknown key 'extra'")
    m("unknown option", lambda d: d["options"].update(colour=1), "unknown key 'colour'")
    m("bad option", lambda d: d["options"].update(r=-1), "options' are not valid")
    m("option type", lambda d: d["options"].update(max_charts="many"), "options' are not valid")
    m("avoid type", lambda d: d["options"].update(avoid_singularities="yes"), "avoid_singularities")
    m("status", lambda d: d.update(status="great"), "meta 'status'")
    m("names short", lambda d: d.update(names=["q1"]), "meta 'names'")
    m("names not str", lambda d: d.update(names=[1, 2, 3]), "meta 'names'")
    m("fixed bad", lambda d: d.update(fixed={"x": 1}), "meta 'fixed'")
    m("failed negative", lambda d: d.update(n_failed_expansions=-3), "negative")
    m("d wrong", lambda d: d.update(d=5), "inconsistent")
    for key in storage.META_KEYS:
        if key in ("format", "version"):
            continue
        m(f"meta no {key}", lambda d, k=key: d.pop(k), f"meta has no {key!r}")
        m(f"meta {key} type", lambda d, k=key: d.update({k: {"wrong": [None]} if not isinstance(d[k], dict) else 7}),
          f"meta {key!r} must be")
    for name, dtype in MEMBERS.items():
        a = arrays[name]
        other = {"f": np.float32, "i": np.int32, "b": np.int8, "u": np.int64}[dtype.kind]
        out.append((f"{name} dtype", {**arrays, name: a.astype(other)}, f"member {name!r} has dtype"))
        out.append((f"{name} short", {**arrays, name: a[:-3] if a.ndim else a}, "" if a.ndim else "shape"))
        out.append((f"{name} extra dim", {**arrays, name: a[..., None]}, "shape"))
        if dtype.kind == "f":
            bad = a.copy()
            bad.reshape(-1)[bad.size // 2] = np.nan
            out.append((f"{name} nan", {**arrays, name: bad}, "non-finite" if name != "probe_phi" else ""))
    c = arrays["centers"].copy()
    c[1:] += 1e-3 * np.random.default_rng(0).standard_normal(c[1:].shape)
    out.append(("centers noise", {**arrays, "centers": c}, "off the manifold"))
    out.append(("neighbors negated", {**arrays, "neighbors": -arrays["neighbors"]}, "chart indices outside"))
    nb = arrays["neighbors"].copy()
    nb[0] = len(arrays["centers"]) + 5
    out.append(("neighbor out of range", {**arrays, "neighbors": nb}, "chart indices outside"))
    nb = arrays["neighbors"].copy()
    nb[0] = 0  # chart 0 lists itself
    out.append(("neighbor self", {**arrays, "neighbors": nb}, "own neighbour"))
    nb = arrays["neighbors"].copy()
    first = arrays["n_neighbors"][0]
    nb[1] = nb[0] if first > 1 else nb[1]
    out.append(("neighbor twice", {**arrays, "neighbors": nb}, "twice"))
    nb = arrays["neighbors"].copy()
    cand = [k for k in range(1, len(arrays["centers"])) if k not in set(nb[:first].tolist())]
    nb[0] = cand[-1]
    out.append(("neighbors asymmetric", {**arrays, "neighbors": nb}, "not symmetric"))
    p = arrays["parent"].copy()
    p[3] = -7
    out.append(("parent", {**arrays, "parent": p}, "member 'parent'"))
    o = arrays["owners"].copy()
    o[-1] = 10**6
    out.append(("owner", {**arrays, "owners": o}, "member 'owners'"))
    b = arrays["bases"].copy()
    b[2] *= 1.01
    out.append(("basis scaled", {**arrays, "bases": b}, "not orthonormal"))
    v = arrays["vertices"].copy()
    v[0] *= 10
    out.append(("vertex outside", {**arrays, "vertices": v}, "outside the initial box"))
    mk = arrays["vertex_masks"].copy()
    mk[0, -1] |= np.uint64(1) << np.uint64(63)
    out.append(("mask bit", {**arrays, "vertex_masks": mk}, "face its polytope does not have"))
    mk = np.zeros((arrays["vertex_masks"].shape[0], 9), dtype=np.uint64)
    out.append(("mask words", {**arrays, "vertex_masks": mk}, "words per vertex"))
    dom = arrays["in_domain"].copy()
    dom[4] = not dom[4]
    out.append(("in_domain flipped", {**arrays, "in_domain": dom}, "disagrees with the domain"))
    nv = arrays["n_vertices"].copy()
    nv[0] = 2**62
    out.append(("n_vertices huge", {**arrays, "n_vertices": nv}, "count outside"))
    nv = arrays["n_vertices"].copy()
    nv[0] = -1
    out.append(("n_vertices negative", {**arrays, "n_vertices": nv}, "count outside"))
    off = arrays["offsets"].copy()
    off[0] = 0.0
    out.append(("offset zero", {**arrays, "offsets": off}, "offset <= 0"))
    pp = arrays["probe_phi"] + 0.5
    out.append(("probe", {**arrays, "probe_phi": pp}, "equations differ"))
    out.append(("extra member", {**arrays, "extra": np.zeros(3)}, "unknown member 'extra.npy'"))
    for name in ("centers", "neighbors", "checksum"):
        out.append((f"no {name}", {k: v for k, v in arrays.items() if k != name}, "incomplete"))
    out.append(("checksum changed", {**arrays, "checksum": np.array("0" * 64)}, "checksum mismatch"))
    out.append(("checksum type", {**arrays, "checksum": np.zeros(2)}, "checksum mismatch"))
    return out


def test_more_than_100_corrupted_files_are_refused_naming_what_is_wrong(saved, tmp_path):
    atlas, _, arrays = saved
    cases = corruptions(arrays)
    n = 0
    for k, (label, arr, expect) in enumerate(cases):
        for fix in ((False,) if "checksum" in label else (True, False)):
            f = write(tmp_path / f"c{k}_{fix}.npz", arr, fix_checksum=fix)
            with pytest.raises(sf.QueryError) as exc:
                sf.Atlas.load(f, mechanism=MECH)
            msg = str(exc.value)
            n += 1
            assert str(f) in msg and len(msg) < 600, (label, msg)
            if fix or "checksum" in label:
                assert expect in msg, (label, msg)
            else:  # as is: the same check, or the checksum
                assert expect in msg or "checksum mismatch" in msg, (label, msg)
    assert n >= 200
    # a changed value that every other check accepts: only the checksum sees it
    c = arrays["centers"].copy()
    c[0, 0] = np.nextafter(c[0, 0], 1.0)
    f = write(tmp_path / "tiny.npz", {**arrays, "centers": c}, fix_checksum=False)
    with pytest.raises(sf.QueryError, match="checksum mismatch"):
        sf.Atlas.load(f, mechanism=MECH)
    # the same with its checksum recomputed loads: the checks are not over-strict
    f = write(tmp_path / "tiny_fixed.npz", {**arrays, "centers": c})
    assert len(sf.Atlas.load(f, mechanism=MECH)) == len(atlas)


def test_the_unchanged_file_loads_and_answers(saved):
    atlas, path, _ = saved
    loaded = sf.Atlas.load(path, mechanism=MECH)
    np.testing.assert_array_equal(loaded.centers, atlas.centers)
    assert loaded.status == atlas.status == "complete"


def _zip_with_bomb(src: Path, dst: Path, member: str, size: int) -> None:
    """``src`` plus a member ``member`` whose deflated stream expands to ``size`` zero bytes."""
    comp = zlib.compressobj(9, zlib.DEFLATED, -15)
    chunk = bytes(1 << 20)
    parts = [comp.compress(chunk) for _ in range(size >> 20)] + [comp.flush()]
    data = b"".join(parts)
    crc = 0
    for _ in range(size >> 20):
        crc = zlib.crc32(chunk, crc)
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for info in zin.infolist():
            if info.filename != member:
                zout.writestr(info, zin.read(info))
        # write the pre-compressed member by hand: a local header, the data, a central entry
        info = zipfile.ZipInfo(member)
        info.compress_type = zipfile.ZIP_DEFLATED
        info.file_size, info.compress_size, info.CRC = size, len(data), crc
        info.header_offset = zout.fp.tell()
        zout.fp.write(info.FileHeader())
        zout.fp.write(data)
        zout.filelist.append(info)
        zout.NameToInfo[member] = info
        zout.start_dir = zout.fp.tell()


@pytest.mark.parametrize("member", ["extra.npy", "centers.npy"])
def test_zip_bomb_is_refused_before_decompression(saved, tmp_path, monkeypatch, member):
    _, path, _ = saved
    bomb = tmp_path / "bomb.npz"
    _zip_with_bomb(path, bomb, member, 1 << 28)  # 256 MiB of zeros in about 250 kB (1000x)
    assert bomb.stat().st_size < 3 << 20
    opened = []
    real_open = zipfile.ZipFile.open
    monkeypatch.setattr(zipfile.ZipFile, "open", lambda self, *a, **k: opened.append(a) or real_open(self, *a, **k))
    with pytest.raises(sf.QueryError, match="zip bomb") as exc:
        sf.Atlas.load(bomb, mechanism=MECH)
    assert opened == [], "nothing is decompressed"
    assert "nothing was decompressed" in str(exc.value)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_bit_flips_and_truncations_never_load_a_different_atlas(saved, tmp_path, data):
    atlas, path, _ = saved
    raw = bytearray(path.read_bytes())
    kind = data.draw(st.sampled_from(["flip", "truncate", "byte"]))
    if kind == "truncate":
        raw = raw[: data.draw(st.integers(0, len(raw) - 1))]
    else:
        i = data.draw(st.integers(0, len(raw) - 1))
        raw[i] = raw[i] ^ (1 << data.draw(st.integers(0, 7))) if kind == "flip" else data.draw(st.integers(0, 255))
    f = tmp_path / "mutated.npz"
    f.write_bytes(bytes(raw))
    try:
        loaded = sf.Atlas.load(f, mechanism=MECH)
    except sf.QueryError as exc:
        assert str(f) in str(exc)
        return
    # a byte the format does not read (a timestamp, a name's case): the same atlas, exactly
    np.testing.assert_array_equal(loaded.centers, atlas.centers)
    assert [c.neighbors for c in loaded.charts] == [c.neighbors for c in atlas.charts]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_changed_array_entry_is_refused(saved, tmp_path, data):
    _, _, arrays = saved
    name = data.draw(st.sampled_from(sorted(MEMBERS)))
    a = arrays[name].copy()
    if a.size == 0:
        return
    i = data.draw(st.integers(0, a.size - 1))
    flat = a.reshape(-1)
    if a.dtype == bool:
        flat[i] = not flat[i]
    elif a.dtype.kind == "f":
        flat[i] = data.draw(st.floats(allow_nan=True, allow_infinity=True).filter(lambda v: not v == flat[i]))
    else:
        info = np.iinfo(a.dtype)
        flat[i] = data.draw(st.integers(int(info.min), int(info.max)).filter(lambda v: v != int(flat[i])))
    f = write(tmp_path / "entry.npz", {**arrays, name: a}, fix_checksum=False)
    with pytest.raises(sf.QueryError):
        sf.Atlas.load(f, mechanism=MECH)


def test_saved_file_follows_the_umask(saved, tmp_path):
    atlas = saved[0]
    old = os.umask(0o022)
    try:
        atlas.save(tmp_path / "a.npz")
        os.umask(0o077)
        atlas.save(tmp_path / "b.npz")
    finally:
        os.umask(old)
    assert (tmp_path / "a.npz").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "b.npz").stat().st_mode & 0o777 == 0o600


def test_interrupted_save_leaves_no_tmp_and_the_old_file(saved, tmp_path, monkeypatch):
    atlas = saved[0]
    target = tmp_path / "kept.npz"
    atlas.save(target)
    before = target.read_bytes()

    def interrupted(fh, **arrays):
        fh.write(b"partial")
        raise KeyboardInterrupt

    monkeypatch.setattr(storage.np, "savez_compressed", interrupted)
    with pytest.raises(KeyboardInterrupt):
        atlas.save(target)
    monkeypatch.undo()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept.npz"]
    assert target.read_bytes() == before
    # a temporary file of a killed save (its process gone) is removed by the next save
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    stale = tmp_path / f"kept.npz.sfplanner-{int(dead.stdout)}-0123abcd.tmp"
    stale.write_bytes(b"x" * 1000)
    other = tmp_path / "unrelated.tmp"
    other.write_bytes(b"mine")
    atlas.save(target)
    assert not stale.exists() and other.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept.npz", "unrelated.tmp"]


def test_killed_save_keeps_the_old_file(saved, tmp_path):
    """SIGKILL in the middle of a save (a child saving a large atlas in a loop): the old file loads."""
    atlas, path, _ = saved
    target = tmp_path / "t.npz"
    atlas.save(target)
    code = (f"import sfplanner as sf\nfrom tests.implicit_models import make_sinusoid\n"
            f"m = make_sinusoid()\na = sf.Atlas.load({str(path)!r}, mechanism=m)\nprint('ready', flush=True)\n"
            f"while True:\n    a.save({str(target)!r})\n")
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]))
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert proc.stdout.readline().strip() == "ready"
        import time
        time.sleep(0.3)
    finally:
        proc.kill()
        proc.wait()
    assert len(sf.Atlas.load(target, mechanism=MECH)) == len(atlas)
    leftovers = [p for p in tmp_path.iterdir() if p.suffix == ".tmp"]
    atlas.save(target)  # the next save removes what the killed one left
    assert not [p for p in tmp_path.iterdir() if p.suffix == ".tmp"], leftovers
