"""Streaming batch files: fk, jacobian and ik --input/--output in chunks, with progress."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from conftest import random_q
from kinchain.cli import batch as _cli_batch
from kinchain.cli import main


@pytest.fixture
def small_chunks(monkeypatch):
    monkeypatch.setattr(_cli_batch, "CHUNK", 64)  # many chunks from a small file


@pytest.fixture(scope="module")
def robot():
    return kinchain.load("minibot7r")


def test_npy_input_is_memory_mapped(tmp_path, robot):
    np.save(tmp_path / "q.npy", random_q(robot, 10, 0))
    X = _cli_batch.read(str(tmp_path / "q.npy"), "joint values", {7: (7,)})
    assert isinstance(X, np.memmap)


def test_fk_streams_npy_in_chunks_with_progress(tmp_path, robot, small_chunks, capsys):
    Q = random_q(robot, 1000, 1)
    np.save(tmp_path / "q.npy", Q)
    assert (
        main(
            [
                "fk",
                "minibot7r",
                "--input",
                str(tmp_path / "q.npy"),
                "--output",
                str(tmp_path / "T.npy"),
            ]
        )
        == 0
    )
    assert np.array_equal(np.load(tmp_path / "T.npy"), robot.fk(Q))
    out, err = capsys.readouterr()
    assert "1000 poses (1000, 4, 4)" in out and "fk: 100% (1,000/1,000)" in err


def test_jacobian_batch_npy_and_csv(tmp_path, robot, small_chunks, capsys):
    Q = random_q(robot, 300, 2)
    np.save(tmp_path / "q.npy", Q)
    for ext in ("npy", "csv"):
        dest = tmp_path / f"J.{ext}"
        args = ["jacobian", "minibot7r", "--input", str(tmp_path / "q.npy"), "--output", str(dest)]
        assert main([*args, "--frame", "local"]) == 0
        J = np.load(dest) if ext == "npy" else np.loadtxt(dest, delimiter=",").reshape(-1, 6, 7)
        np.testing.assert_allclose(J, robot.jacobian(Q, frame="local"), rtol=0, atol=1e-15)


def test_ik_batch_writes_records_equal_to_robot_ik_per_chunk(tmp_path, robot, small_chunks):
    T = robot.fk(random_q(robot, 200, 3))
    np.save(tmp_path / "T.npy", T)
    out = tmp_path / "res.npy"
    assert (
        main(
            [
                "ik",
                "minibot7r",
                "--input",
                str(tmp_path / "T.npy"),
                "--output",
                str(out),
                "--seed",
                "4",
            ]
        )
        == 0
    )
    rec = np.load(out)
    parts = [robot.ik(T[i : i + 64], seed=4) for i in range(0, 200, 64)]
    assert np.array_equal(rec["q"], np.concatenate([p.q for p in parts]))
    assert rec["success"].all() and (rec["position_error"] <= 1e-6).all()


def test_ik_batch_csv_of_positions_reports_the_unreached(tmp_path, capsys):
    src = tmp_path / "p.csv"
    src.write_text("# x, y, z\n0.6, 0.3, 0\n5, 0, 0\n")
    assert main(["ik", "planar2r", "--input", str(src), "--deg"]) == 1
    out, err = capsys.readouterr()
    rows = np.loadtxt(out.splitlines(), delimiter=",")
    assert rows.shape == (2, 2 + 5) and rows[0, 2] == 1 and rows[1, 2] == 0
    assert "did not reach 1 of 2" in err


def test_batch_nan_is_reported_at_its_row_in_the_file(tmp_path, robot, small_chunks, capsys):
    Q = random_q(robot, 200, 5)
    Q[150, 2] = np.nan
    np.save(tmp_path / "q.npy", Q)
    with pytest.raises(SystemExit):
        main(["fk", "minibot7r", "--input", str(tmp_path / "q.npy")])
    assert "joint values must be finite, got nan at row 150" in capsys.readouterr().err


def test_ik_batch_refuses_position_with_input(tmp_path, capsys):
    np.save(tmp_path / "p.npy", np.zeros((2, 3)))
    with pytest.raises(SystemExit):
        main(["ik", "planar2r", "--input", str(tmp_path / "p.npy"), "--position", "1", "0", "0"])
    assert "--input takes no --position: the targets are in the file" in capsys.readouterr().err


def test_interrupted_batch_leaves_no_partial_output(
    tmp_path, robot, small_chunks, monkeypatch, capsys
):
    np.save(tmp_path / "q.npy", random_q(robot, 300, 6))

    def ctrl_c(self, done):
        raise KeyboardInterrupt

    monkeypatch.setattr(_cli_batch.Progress, "__call__", ctrl_c)
    out = tmp_path / "T.npy"
    with pytest.raises(SystemExit) as exit_:
        main(["fk", "minibot7r", "--input", str(tmp_path / "q.npy"), "--output", str(out)])
    assert exit_.value.code == 130 and not out.exists()
    assert f"interrupted after 64 of 300 rows; {out} not written" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["q.npy"]  # nothing staged is left
    out.write_text("the old contents\n")
    with pytest.raises(SystemExit):
        main(["fk", "minibot7r", "--input", str(tmp_path / "q.npy"), "--output", str(out)])
    assert out.read_text() == "the old contents\n"  # an interrupted run keeps the old file
    assert f"{out} left as it was" in capsys.readouterr().err


@pytest.mark.parametrize("ext", ["npy", "csv"])
@pytest.mark.parametrize("command", ["fk", "jacobian", "ik"])
def test_an_output_onto_its_own_input_is_written_from_the_whole_input(
    tmp_path, robot, small_chunks, command, ext, capsys
):
    """The output replaces the input only when whole: every row computed from the input as
    it was (before: wrong rows from fk and jacobian, SIGBUS from ik, on a memory-mapped
    .npy read while it was overwritten)."""
    Q = random_q(robot, 300, 7)
    data = robot.fk(Q) if command == "ik" else Q
    path = tmp_path / f"in.{ext}"
    if ext == "npy":
        np.save(path, data)
    else:
        np.savetxt(path, data.reshape(len(data), -1), delimiter=",", fmt="%.17g")
    ref = tmp_path / f"ref.{ext}"
    main([command, "minibot7r", "--input", str(path), "--output", str(ref)])
    main([command, "minibot7r", "--input", str(path), "--output", str(path)])
    assert f"replaced {path}" in capsys.readouterr().out
    if ext == "npy":
        a, b = np.load(path), np.load(ref)
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes()
    else:
        assert path.read_text().splitlines()[1:] == ref.read_text().splitlines()[1:]


def test_a_0d_npy_input_is_an_input_error(tmp_path, capsys):
    np.save(tmp_path / "q.npy", np.float64(1.0))
    with pytest.raises(SystemExit) as exit_:
        main(["fk", "minibot7r", "--input", str(tmp_path / "q.npy")])
    assert exit_.value.code == 2
    assert "need 7 values per row, got shape ()" in capsys.readouterr().err


@pytest.mark.parametrize("where", ["first", "later", "last, no newline"])
def test_an_overlong_csv_line_is_refused_by_its_number_before_parsing(
    tmp_path, monkeypatch, capsys, where
):
    monkeypatch.setattr(_cli_batch, "MAX_LINE", 100)
    good = ",".join(["0.1"] * 7) + "\n"
    bad = ",".join(["0.1"] * 40)  # 159 bytes
    lines = {"first": bad + "\n" + good, "later": good * 3 + bad + "\n" + good}
    lines["last, no newline"] = good * 2 + bad
    path = tmp_path / "q.csv"
    path.write_text(lines[where])
    spy = []
    monkeypatch.setattr(np, "loadtxt", lambda *a, **k: spy.append(a))
    with pytest.raises(SystemExit) as exit_:
        main(["fk", "minibot7r", "--input", str(path)])
    line = {"first": 1, "later": 4, "last, no newline": 3}[where]
    assert exit_.value.code == 2 and not spy  # refused before the parser saw it
    assert f"q.csv: line {line} is longer than 100 bytes" in capsys.readouterr().err


def test_csv_lines_just_under_the_limit_across_read_blocks_are_read(tmp_path, monkeypatch):
    monkeypatch.setattr(_cli_batch, "MAX_LINE", 1 << 21)  # lines longer than a read block
    path = tmp_path / "q.csv"
    row = ",".join(["0.25"] * 7)
    path.write_text((" " * (1 << 20) + row + "\n") * 3)
    _cli_batch._check_lines(path)  # no error: each line is under the limit
