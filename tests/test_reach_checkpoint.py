"""The checkpoint of a reachability map: a chunk costs the chunk, a torn record is redone,
Ctrl-C and --resume on the command line, old .npz maps still read."""

from __future__ import annotations

import json
import zlib

import numpy as np
import pytest

import kinchain
from kinchain import reach
from kinchain.cli import main
from kinchain.io import checkpoint as checkpoints

CLI = ["reachability", "minibot7r", "--resolution", "0.3", "--orientations", "6", "--chunk", "40"]


@pytest.fixture(scope="module")
def robot():
    return kinchain.load("minibot7r")


@pytest.fixture(scope="module")
def small_map(robot):
    return reach.reachability_map(robot, 0.3, 6, chunk=40)  # 251 voxels, 7 chunks


def fake_solve(robot, centers, rotations, seed, options):
    """A solver of no IK, for the bookkeeping alone: a value per voxel from its centre."""
    return (centers[:, 0] > 0).astype(float), np.abs(centers[:, 2])


def stop_at_call(n, solve=reach.solve_voxels):
    """``solve`` that raises KeyboardInterrupt (a Ctrl-C) at its n-th call (1-based)."""
    calls = []

    def solve_or_stop(*args):
        calls.append(1)
        if len(calls) == n:
            raise KeyboardInterrupt
        return solve(*args)

    return solve_or_stop


def record_size(voxels: int) -> int:
    return checkpoints.RECORD.size + 16 * voxels + checkpoints.TAIL.size


@pytest.mark.parametrize("resolution", [0.1, 0.05])  # 6,043 and 48,693 voxels
def test_checkpoint_writes_each_chunk_alone_whatever_the_map_size(
    robot, tmp_path, monkeypatch, resolution
):
    """Before: the whole .npz was rewritten after every chunk (84 MB a chunk at 2.1 M
    voxels). Now each chunk appends its own record, the same bytes at any map size."""
    monkeypatch.setattr(reach, "solve_voxels", fake_solve)
    path = tmp_path / "map.partial"
    grew = []

    def size_after(rmap, n):
        grew.append((path.stat().st_size, n))

    m = reach.reachability_map(robot, resolution, 1, chunk=64, checkpoint=path, on_chunk=size_after)
    base = grew[0][0] - record_size(grew[0][1])
    _, header = checkpoints.HEAD.unpack(path.read_bytes()[: checkpoints.HEAD.size])
    assert base == checkpoints.HEAD.size + header + 40 * len(m.centers)  # written once
    sizes = [base] + [s for s, _ in grew]
    assert [b - a for a, b in zip(sizes, sizes[1:])] == [record_size(n) for _, n in grew]
    back = reach.ReachabilityMap.load(path)
    assert back.complete and np.array_equal(back.reachability, m.reachability)
    assert np.array_equal(back.manipulability, m.manipulability)
    assert np.array_equal(back.centers, m.centers)


def test_the_todo_list_scans_the_map_once_not_once_per_chunk(robot, monkeypatch):
    """Before: ``state.done`` (a pass over every voxel) was evaluated for each chunk, so
    16.8 M voxels took 533 s before the first chunk."""
    monkeypatch.setattr(reach, "solve_voxels", fake_solve)
    scans = []
    done = reach.ReachabilityMap.done

    def counted(self):
        scans.append(1)
        return done.fget(self)

    monkeypatch.setattr(reach.ReachabilityMap, "done", property(counted))
    reach.reachability_map(robot, 0.1, 1, chunk=8)  # 756 chunks
    assert len(scans) == 1


def test_cli_scans_and_writes_the_whole_map_once_not_once_per_chunk(
    robot, tmp_path, monkeypatch, capsys
):
    """Before: the progress line counted the done voxels of the whole map (``done.sum()``)
    and the .npz was rewritten whole after every chunk; now the count is kept as the
    chunks come, each chunk goes to the checkpoint alone, and the .npz is written once."""
    monkeypatch.setattr(reach, "solve_voxels", fake_solve)
    scans, saves, appended = [], [], []
    done, save = reach.ReachabilityMap.done, reach.ReachabilityMap.save
    append = checkpoints.Checkpoint.append

    def counted_done(self):
        scans.append(1)
        return done.fget(self)

    def counted_save(self, path):
        saves.append(path)
        return save(self, path)

    def counted_append(self, start, r, w):
        appended.append(len(r))
        return append(self, start, r, w)

    monkeypatch.setattr(reach.ReachabilityMap, "done", property(counted_done))
    monkeypatch.setattr(reach.ReachabilityMap, "save", counted_save)
    monkeypatch.setattr(checkpoints.Checkpoint, "append", counted_append)
    out = tmp_path / "m.npz"
    args = ["reachability", "minibot7r", "--orientations", "1", "--chunk", "8"]
    assert main([*args, "--resolution", "0.1", "-o", str(out)]) == 0
    assert "100.0% (6,043/6,043 voxels)" in capsys.readouterr().err
    assert len(scans) == 1 and saves == [out]
    assert len(appended) == 756 and sum(appended) == 6043 and max(appended) == 8


def test_a_torn_last_record_is_detected_and_redone(robot, small_map, tmp_path):
    path = tmp_path / "map.partial"
    with pytest.raises(KeyboardInterrupt):
        reach.reachability_map(robot, 0.3, 6, chunk=40, checkpoint=path, on_chunk=_stop_after(3))
    assert reach.ReachabilityMap.load(path).done.sum() == 120
    whole = path.read_bytes()
    for torn in (whole[:-5], whole[:-20] + bytes([whole[-20] ^ 1]) + whole[-19:]):
        path.write_bytes(torn)  # cut short by a crash; a bit flipped in its values
        part = reach.ReachabilityMap.load(path)
        assert part.done.sum() == 80 and part.done[:80].all()
    done = reach.reachability_map(robot, 0.3, 6, chunk=40, resume=part, checkpoint=path)
    assert np.array_equal(done.reachability, small_map.reachability)
    assert np.array_equal(done.manipulability, small_map.manipulability)
    again = reach.ReachabilityMap.load(path)  # rewritten whole, then appended: complete
    assert again.complete and np.array_equal(again.reachability, small_map.reachability)


def _stop_after(n):
    calls = []

    def stop(rmap, voxels):
        calls.append(voxels)
        if len(calls) == n:
            raise KeyboardInterrupt

    return stop


def test_load_names_a_file_that_is_not_a_map(tmp_path):
    bad = tmp_path / "bad.partial"
    bad.write_bytes(checkpoints.MAGIC + b"\x05" + b"\0" * 7 + b"[1,2]")
    with pytest.raises(kinchain.InputError, match="not a kinchain reachability map"):
        reach.ReachabilityMap.load(bad)
    header = b'{"robot": "r", "resolution": 0.1, "orientations": 1, "seed": 0, "chunk": 1, '
    for voxels in (b"null", b"-3", b"1e9", b"2"):  # 2: the base is cut short
        body = header + b'"voxels": ' + voxels + b"}"
        bad.write_bytes(checkpoints.HEAD.pack(checkpoints.MAGIC, len(body)) + body + b"\0" * 24)
        with pytest.raises(kinchain.InputError, match="not a kinchain reachability map"):
            reach.ReachabilityMap.load(bad)
    bad.write_bytes(b"neither a zip nor a checkpoint")
    with pytest.raises(kinchain.InputError, match="not a kinchain reachability map"):
        reach.ReachabilityMap.load(bad)


def test_cli_ctrl_c_before_the_first_chunk_says_nothing_was_saved(tmp_path, monkeypatch, capsys):
    """Before: it said to run again with --resume, about a file never written."""
    monkeypatch.setattr(reach, "solve_voxels", stop_at_call(1))
    out = tmp_path / "map.npz"
    assert main([*CLI, "-o", str(out)]) == 130
    err = capsys.readouterr().err
    assert "interrupted: before the first chunk was done; nothing was saved" in err
    assert "--resume" not in err
    assert list(tmp_path.iterdir()) == []


def test_cli_ctrl_c_keeps_the_chunks_done_and_resume_finishes_the_same_map(
    tmp_path, monkeypatch, capsys, small_map
):
    out, partial = tmp_path / "map.npz", tmp_path / "map.npz.partial"
    monkeypatch.setattr(reach, "solve_voxels", stop_at_call(4))
    assert main([*CLI, "-o", str(out)]) == 130
    err = capsys.readouterr().err
    assert f"interrupted: 120 voxels done are in {partial}; run again with --resume" in err
    assert not out.exists() and reach.ReachabilityMap.load(partial).done.sum() == 120
    monkeypatch.undo()
    assert main([*CLI, "-o", str(out), "--resume"]) == 0
    assert "100.0% (251/251 voxels)" in capsys.readouterr().err
    assert not partial.exists()  # the finished map is the .npz alone
    m = reach.ReachabilityMap.load(out)
    assert np.array_equal(m.reachability, small_map.reachability)


def test_cli_resumes_a_partial_npz_of_an_older_kinchain(tmp_path, capsys, small_map):
    """Maps saved whole after every chunk (before checkpoints) still read and resume."""
    out = tmp_path / "map.npz"
    r = small_map.reachability.copy()
    r[100:] = np.nan
    w = np.where(np.isnan(r), np.nan, small_map.manipulability)
    old = reach.ReachabilityMap("minibot7r", small_map.centers, r, w, 0.3, 6, 0, 40)
    old.save(out)
    assert main([*CLI, "-o", str(out), "--resume"]) == 0
    err = capsys.readouterr().err
    assert "(251/251 voxels)" in err and "replaced" not in err
    m = reach.ReachabilityMap.load(out)
    assert np.array_equal(m.reachability, small_map.reachability)
    assert not (tmp_path / "map.npz.partial").exists()


def test_cli_without_resume_says_it_replaces_an_interrupted_run(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(reach, "solve_voxels", stop_at_call(3))
    out = tmp_path / "map.npz"
    assert main([*CLI, "-o", str(out)]) == 130
    monkeypatch.setattr(reach, "solve_voxels", fake_solve)
    assert main([*CLI, "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"{out}.partial exists and is replaced (use --resume to continue it)" in err


def test_the_checkpoint_layout_is_the_one_docs_scale_md_describes(robot, tmp_path, monkeypatch):
    """An independent reader, written from the prose of docs/scale.md."""
    monkeypatch.setattr(reach, "solve_voxels", fake_solve)
    path = tmp_path / "map.partial"
    with pytest.raises(KeyboardInterrupt):
        reach.reachability_map(robot, 0.4, 2, chunk=30, checkpoint=path, on_chunk=_stop_after(2))
    data = path.read_bytes()
    assert data[:8] == b"KCRMAP\0\1"
    n = int(np.frombuffer(data, "<u8", 1, 8)[0])
    header = json.loads(data[16 : 16 + n])
    assert n % 8 == 0 and data[16 : 16 + n].rstrip(b" ").endswith(b"}")  # padded with spaces
    v = header["voxels"]
    assert header == {"robot": "minibot7r", "resolution": 0.4, "orientations": 2, "seed": 0,
                      "chunk": 30, "voxels": 93}  # fmt: skip
    at = 16 + n
    centers = np.frombuffer(data, "<f8", 3 * v, at).reshape(v, 3)
    r = np.frombuffer(data, "<f8", v, at + 24 * v).copy()
    assert np.isnan(r).all()  # a fresh run: nothing done when the file was written
    at += 40 * v
    starts = []
    while at < len(data):
        start, count = np.frombuffer(data, "<i8", 2, at)
        values = np.frombuffer(data, "<f8", 2 * count, at + 16)
        end = at + 16 + 16 * count
        crc, pad = np.frombuffer(data, "<u4", 2, end)
        assert crc == zlib.crc32(data[at:end]) and pad == 0
        r[start : start + count] = values[:count]
        starts.append(int(start))
        at = end + 8
    assert at == len(data) and starts == [0, 30]
    want = reach.ReachabilityMap.load(path)
    assert np.array_equal(centers, want.centers)
    assert np.array_equal(r, want.reachability, equal_nan=True)
