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


def test_reachability_map_on_a_dask_cluster_equals_the_local_one(
    robot, small_map, dask_client, tmp_path
):
    path = tmp_path / "map.partial"  # its records in the order the chunks came back
    m = reach.reachability_map(robot, 0.3, 6, chunk=40, client=dask_client, checkpoint=path)
    assert np.array_equal(m.reachability, small_map.reachability)
    assert np.array_equal(m.manipulability, small_map.manipulability)
    assert np.array_equal(reach.ReachabilityMap.load(path).reachability, small_map.reachability)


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
    assert not (tmp_path / "map.npz.partial").exists()


def test_cli_reachability_resume_needs_the_map(tmp_path):
    with pytest.raises(SystemExit):
        main(["reachability", "planar2r", "-o", str(tmp_path / "none.npz"), "--resume"])


def test_orientations_refuses_a_count_beyond_the_limit_before_allocating():
    tracemalloc = pytest.importorskip("tracemalloc")
    tracemalloc.start()
    try:
        with pytest.raises(
            kinchain.InputError, match=r"at most 1,000,000, got 1,000,000,000.*72 GB"
        ):
            reach.orientations(10**9)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1_000_000  # bytes: nothing of the 72 GB was asked for
    assert reach.orientations(reach.MAX_ORIENTATIONS // 1000).shape == (1000, 3, 3)


@pytest.mark.parametrize("resolution", [1e-300, 5e-324, 1e-5])
def test_voxel_centers_refuses_a_resolution_too_fine_naming_the_finest_allowed(robot, resolution):
    """1e-300 made an int too large for a float, 5e-324 an infinite voxel count."""
    _, radius = reach_ball(robot.chain)
    with pytest.raises(kinchain.InputError, match="too fine .* use a resolution above") as exc:
        reach.voxel_centers(robot, resolution)
    finest = float(str(exc.value).split("above ")[1].split(" m")[0])
    assert finest == pytest.approx(radius / (reach.K_MAX + 1), rel=1e-3)


def test_the_voxel_limit_is_the_largest_lattice_cube_within_max_voxels():
    side = 2 * reach.K_MAX + 1
    assert side**3 <= reach.MAX_VOXELS < (side + 2) ** 3


def test_cli_reachability_too_fine_a_resolution_exits_2_in_one_line(tmp_path, capsys):
    out = tmp_path / "map.npz"
    with pytest.raises(SystemExit) as exc:
        main(["reachability", "planar2r", "--resolution", "1e-300", "-o", str(out)])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1
    assert err.startswith("kinchain: error: resolution 1e-300 m is too fine")
    assert not out.exists() and not (tmp_path / "map.npz.partial").exists()


@pytest.mark.parametrize("address", ["http://127.0.0.1:8786", "garbage://"])
def test_cli_reachability_refuses_what_is_not_a_scheduler_address(tmp_path, capsys, address):
    pytest.importorskip("distributed")
    with pytest.raises(SystemExit) as exc:
        main(["reachability", "planar2r", "-o", str(tmp_path / "m.npz"), "--scheduler", address])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1
    assert err.startswith(f"kinchain: error: --scheduler {address}: not a scheduler address")
    assert "tcp://host:8786" in err


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"resume": "x"}, "resume must be None or a ReachabilityMap .* got str"),
        ({"client": "tcp://host:8786"}, "client must be None or a dask.distributed.Client"),
        ({"checkpoint": 3}, "checkpoint must be None or a path, got int"),
        ({"on_chunk": "print"}, "on_chunk must be None or callable"),
    ],
)
def test_reachability_map_names_an_argument_of_the_wrong_type(robot, kwargs, message):
    with pytest.raises(kinchain.InputError, match=message):
        reach.reachability_map(robot, 0.5, 2, **kwargs)


def test_reachability_map_refuses_chunks_too_large_to_solve_in_one_call(robot):
    with pytest.raises(kinchain.InputError, match=r"chunk 256 x 100,000 .* at most 1,000,000"):
        reach.reachability_map(robot, 0.5, 100_000)
