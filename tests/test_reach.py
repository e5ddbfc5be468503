"""Reachability maps: the orientation grid, the voxels, verified reachability, resume, Dask."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from kinchain import reach
from kinchain.cli import main
from kinchain.ik.numeric import reach as reach_ball


@pytest.fixture(scope="module")
def robot():
    return kinchain.load("minibot7r")


@pytest.fixture(scope="module")
def small_map(robot):
    return reach.reachability_map(robot, 0.3, 6, chunk=40)


def test_orientations_are_rotations_spread_evenly_over_so3():
    R = reach.orientations(512)
    assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(R), 1.0)
    assert np.abs(R.mean(axis=0)).max() < 0.02  # E[R] = 0 under the uniform (Haar) measure
    angles = np.arccos(np.clip((np.einsum("nii->n", R[1:] @ R[0].T) - 1) / 2, -1, 1))
    assert angles.min() > 0.05  # no two the same
    assert np.array_equal(reach.orientations(512), R)  # deterministic


def test_voxels_are_the_lattice_within_the_reach_ball(robot):
    C = reach.voxel_centers(robot, 0.25)
    center, radius = reach_ball(robot.chain)
    assert (np.linalg.norm(C - center, axis=1) <= radius + 1e-12).all()
    k = int(radius // 0.25)
    assert len(C) < (2 * k + 1) ** 3  # the corners of the cube are skipped
    assert np.allclose(np.rint((C - center) / 0.25) * 0.25, C - center)


def test_reachability_is_verified_by_fk(robot, small_map):
    m = small_map
    assert m.complete and m.reachability.shape == (len(m.centers),)
    assert ((0 <= m.reachability) & (m.reachability <= 1)).all()
    assert 0 < m.reachability.mean() < 1
    assert ((m.manipulability > 0) == (m.reachability > 0)).all()
    v = int(np.argmax(m.reachability))
    R = reach.orientations(6)
    T = np.tile(np.eye(4), (6, 1, 1))
    T[:, :3, :3], T[:, :3, 3] = R, m.centers[v]
    res = robot.ik(T, seed=0, restarts=reach.RESTARTS)
    assert res.success.mean() == m.reachability[v]
    assert np.allclose(robot.fk(res.q[res.success]), T[res.success], atol=1e-5)
    far = np.argmax(np.linalg.norm(m.centers, axis=1))
    assert m.reachability[far] == 0


def test_reachability_map_resumes_where_it_was_interrupted(robot, small_map, tmp_path):
    calls = []

    def stop_after_two(rmap, n):
        rmap.save(tmp_path / "m.npz")
        calls.append(n)
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        reach.reachability_map(robot, 0.3, 6, chunk=40, on_chunk=stop_after_two)
    part = reach.ReachabilityMap.load(tmp_path / "m.npz")
    assert part.done.sum() == 80 and not part.complete
    done = reach.reachability_map(robot, 0.3, 6, chunk=40, resume=part)
    assert part.done.sum() == 80  # the map resumed from is not changed
    assert np.array_equal(done.reachability, small_map.reachability)
    assert np.array_equal(done.manipulability, small_map.manipulability)
    with pytest.raises(kinchain.InputError, match="orientations 6 \\(now 8\\)"):
        reach.reachability_map(robot, 0.3, 8, chunk=40, resume=part)


def test_reachability_map_on_a_dask_cluster_equals_the_local_one(robot, small_map, dask_client):
    m = reach.reachability_map(robot, 0.3, 6, chunk=40, client=dask_client)
    assert np.array_equal(m.reachability, small_map.reachability)
    assert np.array_equal(m.manipulability, small_map.manipulability)


def test_cli_reachability_writes_the_map_and_a_picture(tmp_path, capsys):
    out, pic = tmp_path / "map.npz", tmp_path / "map.png"
    args = ["reachability", "minibot7r", "--resolution", "0.4", "--orientations", "4"]
    assert main([*args, "-o", str(out), "--plot", str(pic)]) == 0
    with np.load(out) as z:
        assert z["centers"].shape == (len(z["reachability"]), 3)
        assert float(z["resolution"]) == 0.4 and int(z["orientations"]) == 4
        assert str(z["robot"]) == "minibot7r"
    assert pic.stat().st_size > 1000
    captured = capsys.readouterr()
    assert "100.0%" in captured.err and "voxels/s" in captured.err
    assert main([*args, "-o", str(out), "--resume"]) == 0  # complete: nothing left to do


def test_cli_reachability_runs_on_the_scheduler_it_is_given(tmp_path, dask_client, small_map):
    out = tmp_path / "map.npz"
    address = dask_client.scheduler.address
    args = ["reachability", "minibot7r", "--resolution", "0.3", "--orientations", "6"]
    assert main([*args, "--chunk", "40", "-o", str(out), "--scheduler", address]) == 0
    assert np.array_equal(reach.ReachabilityMap.load(out).reachability, small_map.reachability)


def test_cli_reachability_resume_needs_the_map(tmp_path):
    with pytest.raises(SystemExit):
        main(["reachability", "planar2r", "-o", str(tmp_path / "none.npz"), "--resume"])
