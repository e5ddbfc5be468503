"""Streaming batch files: fk, jacobian and ik --input/--output in chunks, with progress."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from conftest import random_q
from kinchain import _cli_batch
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
    assert "interrupted after 64 of 300 rows; removed the partial" in capsys.readouterr().err
