"""The viewer through viser's Python API: drawing at q, the IK target gizmo, URDF meshes,
trees and the command line. The browser itself: test_viewer_browser.py; the missing extra:
test_viewer_extra.py."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import kinchain

pytest.importorskip("viser")
pytest.importorskip("trimesh")

from kinchain.viewer import app, tree_app  # noqa: E402
from kinchain.viewer.urdf_visuals import resolve, urdf_parts  # noqa: E402

SRC = str(Path(kinchain.__file__).parents[1])
Q_DEG = [20.0, -30.0, 40.0, 60.0, -20.0, 45.0, 10.0]


@pytest.fixture(scope="module")
def viewer():
    v = kinchain.view(kinchain.load("minibot7r"))
    yield v
    v.close()


def test_set_q_poses_every_frame_node_and_slider(viewer):
    q = np.deg2rad(Q_DEG)
    viewer.set_q(q)
    Ts = viewer.robot.frames(q)
    for handle, T in zip(viewer.frames, Ts):
        np.testing.assert_allclose(handle.position, T[:3, 3], atol=1e-6)
    np.testing.assert_allclose([s.value for s in viewer.sliders], Q_DEG, atol=1e-9)
    assert viewer.url.startswith("http://127.0.0.1:")


def test_moving_a_slider_moves_the_robot(viewer):
    viewer.set_q(viewer.robot.home)
    viewer.sliders[1].value = 30.0  # as the browser sets it; its callback runs set_q
    deadline = time.monotonic() + 5
    while abs(viewer.q[1] - np.deg2rad(30.0)) > 1e-9 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert viewer.q[1] == pytest.approx(np.deg2rad(30.0))


def test_singular_home_is_reported(viewer):
    viewer.set_q(viewer.robot.home)  # minibot7r's home has rank 5
    assert "near a singularity" in viewer.measures.content


@pytest.mark.parametrize("method", ["auto", "dls", "decoupled"])
def test_dragging_the_gizmo_moves_the_arm_by_ik(viewer, method):
    robot = viewer.robot
    viewer.set_q(robot.home)
    target = robot.fk(np.deg2rad(Q_DEG))
    viewer.method.value = method
    viewer.target.position = target[:3, 3]  # as a drag in the browser sets it
    viewer.target.wxyz = kinchain.rotations.quat_from_matrix(target[:3, :3])
    res = viewer.follow_target()  # the gizmo's update callback
    assert res is not None and res.success
    np.testing.assert_allclose(robot.fk(viewer.q), target, atol=1e-6)
    assert viewer.marker.color == app.REACHED
    assert "**reached**" in viewer.ik_status.content and "iterations" in viewer.ik_status.content


def test_unreachable_target_turns_red_and_keeps_the_best_answer(viewer):
    viewer.method.value = "auto"
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.0]  # minibot7r reaches about 0.77 m
    res = viewer.show_target(T)
    assert res is not None and not res.success
    np.testing.assert_array_equal(viewer.q, res.q)
    assert viewer.marker.color == app.MISSED
    assert "**not reached**" in viewer.ik_status.content


def test_a_method_that_does_not_apply_shows_its_error(viewer):
    viewer.method.value = "analytic"  # minibot7r has no closed form of that kind
    q_before = viewer.q.copy()
    assert viewer.show_target(viewer.robot.fk(np.deg2rad(Q_DEG))) is None
    assert viewer.ik_status.content.startswith("**error**")
    np.testing.assert_array_equal(viewer.q, q_before)
    viewer.method.value = "auto"


def test_a_notebook_shows_the_page_in_a_frame(viewer):
    assert f'src="{viewer.url}"' in viewer._repr_html_()


def test_view_checks_q():
    robot = kinchain.load("planar2r")
    with pytest.raises(kinchain.InputError, match=r"got shape \(3,\)"):
        kinchain.view(robot, [0.0, 0.0, 0.0])
    with pytest.raises(kinchain.InputError, match=r"q must have shape \(2,\)"):
        kinchain.view(robot, np.zeros((4, 2)))


@pytest.mark.parametrize("port", [True, 0, -1, 65536, 8080.0, "8080"])
def test_view_refuses_ports_that_are_not_an_int_in_1_to_65535(port):
    with pytest.raises(kinchain.InputError, match=r"port must be an integer in \[1, 65535\]"):
        kinchain.view(kinchain.load("planar2r"), port=port)


@pytest.fixture
def busy_port():
    """A port something listens on (for as long as the test runs)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        yield s.getsockname()[1]


def test_a_busy_port_is_an_error_naming_it_not_the_next_port(busy_port, monkeypatch):
    robot = kinchain.load("planar2r")
    with pytest.raises(kinchain.InputError, match=f"port {busy_port} is not free"):
        kinchain.view(robot, port=busy_port)
    # taken between the check and the start: viser would move to the next port
    monkeypatch.setattr(kinchain.viewer, "_check_free", lambda port: None)
    with pytest.raises(kinchain.InputError, match=f"port {busy_port} is not free"):
        kinchain.view(robot, port=busy_port)


def test_cli_view_on_a_busy_port_prints_one_line_and_exits_2(busy_port):
    out = subprocess.run(
        [sys.executable, "-m", "kinchain", "view", "planar2r", "--port", str(busy_port)],
        capture_output=True, text=True, timeout=60, env={**os.environ, "PYTHONPATH": SRC},
    )  # fmt: skip
    assert out.returncode == 2
    (line,) = out.stderr.splitlines()
    assert line.startswith(f"kinchain: error: port {busy_port} is not free")


def test_a_port_asked_for_is_the_port_served():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    v = kinchain.view(kinchain.load("planar2r"), port=port)
    try:
        assert v.url == f"http://127.0.0.1:{port}"
    finally:
        v.close()


@pytest.mark.parametrize(
    ("name", "kind"), [("ur5", app.Viewer), ("quadruped", tree_app.TreeViewer)]
)
def test_view_takes_a_name_as_kinchain_view_does(name, kind):
    v = kinchain.view(name)
    try:
        assert isinstance(v, kind)
        assert (v.tree if isinstance(v, tree_app.TreeViewer) else v.robot).name == name
    finally:
        v.close()


def test_view_takes_a_path(tmp_path):
    path = urdf_with_mesh(tmp_path, "x.stl")
    v = kinchain.view(path)
    try:
        assert isinstance(v, app.Viewer) and v.robot.joint_names == ("j1",)
    finally:
        v.close()


def test_view_refuses_what_is_neither_a_model_nor_a_name():
    with pytest.raises(kinchain.InputError, match="a robot or tree name or path.*got int 5"):
        kinchain.view(5)
    with pytest.raises(kinchain.UnknownRobotError):
        kinchain.view("no_such_robot")


@pytest.mark.parametrize("args", [["planar2r", "30", "45", "--deg"], ["quadruped"]])
def test_cli_view_serves_until_ctrl_c_and_exits_0(args):
    env = {**os.environ, "PYTHONPATH": SRC}
    cmd = [sys.executable, "-m", "kinchain", "view", *args]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        url = ""
        deadline = time.monotonic() + 30
        while not url and time.monotonic() < deadline:
            line = p.stdout.readline()
            if "serving http://127.0.0.1:" in line:
                url = line.split("serving ")[1].split()[0]
        assert url, "no 'serving URL' line"
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=15)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 0, err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["quadruped", "--tip-link", "FR_foot"], "pick its chains with --tips"),
        (["planar2r", "--tips", "a"], "--tips picks the chains of a tree; planar2r is one"),
    ],
)
def test_cli_view_refuses_chain_options_on_trees_and_tree_options_on_chains(args, message):
    out = subprocess.run(
        [sys.executable, "-m", "kinchain", "view", *args],
        capture_output=True, text=True, timeout=60, env={**os.environ, "PYTHONPATH": SRC},
    )  # fmt: skip
    assert out.returncode == 2 and message in out.stderr


def test_a_tree_stands_on_its_feet_and_keeps_them_when_the_body_moves():
    tree = kinchain.load_tree("quadruped")
    v = kinchain.view(tree)
    try:
        assert v.feet[:, 2] == pytest.approx(0.0)  # the lowest foot on the ground
        B = v.body.copy()
        B[:3, 3] += [0.03, -0.02, -0.05]  # crouch and lean
        res = v.set_body(B)
        assert res is not None and res.success
        np.testing.assert_allclose(tree.fk(v.q, base=B)[:, :3, 3], v.feet, atol=1e-6)
        np.testing.assert_allclose(v.body_node.position, B[:3, 3])
        assert all(m.color == app.REACHED for m in v.foot_markers)
        B[2, 3] += 1.0  # far above the legs' reach
        res = v.set_body(B)
        assert res is not None and not res.success
        assert all(m.color == app.MISSED for m in v.foot_markers)
        assert "**not reached**" in v.status.content
        np.testing.assert_array_equal(v.q, res.q)
    finally:
        v.close()


def urdf_with_mesh(tmp: Path, filename: str) -> Path:
    """A one-joint URDF whose child link has a visual mesh ``filename``."""
    path = tmp / "robots" / "arm_description" / "urdf" / "arm.urdf"
    path.parent.mkdir(parents=True)
    path.write_text(
        textwrap.dedent(f"""\
        <robot name="arm">
          <link name="base"/>
          <link name="arm"><visual><geometry><mesh filename="{filename}"/></geometry>
            <material name="red"><color rgba="1 0 0 1"/></material></visual></link>
          <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
            <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
        </robot>""")
    )
    return path


def test_package_urls_resolve_next_to_the_urdf_and_on_ros_package_path(tmp_path, monkeypatch):
    import trimesh

    urdf = urdf_with_mesh(tmp_path, "package://arm_description/meshes/arm.stl")
    mesh = urdf.parents[1] / "meshes" / "arm.stl"
    mesh.parent.mkdir()
    trimesh.creation.box(extents=[0.1, 0.2, 0.3]).export(mesh)
    assert resolve("package://arm_description/meshes/arm.stl", urdf) == mesh
    other = tmp_path / "elsewhere" / "tools_pkg" / "m.stl"
    other.parent.mkdir(parents=True)
    other.write_bytes(mesh.read_bytes())
    assert resolve("package://tools_pkg/m.stl", urdf) is None
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "elsewhere"))
    assert resolve("package://tools_pkg/m.stl", urdf) == other
    parts, notes = urdf_parts(kinchain.load(urdf))
    assert notes == [] and [p.name for p in parts] == ["arm_visual0"]
    (p,) = parts
    assert p.frame == 1 and p.color == (255, 0, 0)
    np.testing.assert_allclose(np.ptp(p.vertices, axis=0), [0.1, 0.2, 0.3], atol=1e-6)


def box_stl(path: Path, extents) -> Path:
    import trimesh

    path.parent.mkdir(parents=True, exist_ok=True)
    trimesh.creation.box(extents=extents).export(path)
    return path


def test_mesh_names_that_leave_their_package_name_nothing(tmp_path):
    urdf = urdf_with_mesh(tmp_path, "x.stl")  # robots/arm_description/urdf/arm.urdf
    secret = box_stl(tmp_path / "secret.stl", [1.0, 2.0, 3.0])
    box_stl(tmp_path / "robots" / "arm_description" / "meshes" / "arm.stl", [0.1, 0.2, 0.3])
    for name in [
        "package://../secret.stl",
        "package://../../../../secret.stl",
        "package://arm_description/../../secret.stl",
        f"file://{secret}",
        str(secret),
        "../../../secret.stl",
        "../meshes/arm.stl",  # above the URDF's folder, and no package.xml says it is a package
    ]:
        assert resolve(name, urdf) is None, name
    parts, notes = urdf_parts(kinchain.load(urdf_with_mesh(tmp_path / "b", f"file://{secret}")))
    assert notes == ["link 'arm': visual 0 not read; a box stands in"]
    np.testing.assert_allclose(np.ptp(parts[0].vertices, axis=0), [0.04] * 3, atol=1e-6)


def test_in_a_ros_package_names_may_go_up_within_it(tmp_path):
    urdf = urdf_with_mesh(tmp_path, "../meshes/arm.stl")
    package = urdf.parents[1]
    (package / "package.xml").write_text("<package><name>arm_description</name></package>")
    mesh = box_stl(package / "meshes" / "arm.stl", [0.1, 0.2, 0.3])
    assert resolve("../meshes/arm.stl", urdf) == mesh
    assert resolve(f"file://{mesh}", urdf) == mesh
    assert resolve("../../secret.stl", urdf) is None
    (p,) = urdf_parts(kinchain.load(urdf))[0]
    np.testing.assert_allclose(np.ptp(p.vertices, axis=0), [0.1, 0.2, 0.3], atol=1e-6)


def tip_first_urdf(path: Path, n: int) -> Path:
    """A chain of ``n`` revolute joints 1 cm apart, its links and joints listed tip first,
    a 2 cm box on the tip link."""
    links = [f'<link name="l{i}"/>' for i in range(n)]
    links.append(f'<link name="l{n}"><visual><geometry><box size="0.02 0.02 0.02"/>'
                 "</geometry></visual></link>")  # fmt: skip
    joints = [
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        '<origin xyz="0 0 0.01"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>'
        for i in range(n)
    ]
    path.write_text(f'<robot name="deep">{"".join(links[::-1])}{"".join(joints[::-1])}</robot>')
    return path


def test_a_urdf_listed_tip_first_1500_deep_is_drawn(tmp_path):
    robot = kinchain.load(tip_first_urdf(tmp_path / "deep.urdf", 1500))
    parts, notes = urdf_parts(robot)
    (p,) = parts
    assert notes == [] and p.frame == 1500
    np.testing.assert_allclose(p.vertices.mean(axis=0), 0.0, atol=1e-6)  # on the tip's frame


def test_a_missing_mesh_gets_a_box_and_a_note(tmp_path):
    urdf = urdf_with_mesh(tmp_path, "package://nowhere/arm.stl")
    parts, notes = urdf_parts(kinchain.load(urdf))
    assert notes == ["link 'arm': visual 0 not read; a box stands in"]
    assert len(parts) == 1 and parts[0].frame == 1


def test_urdf_meshes_of_example_robot_data_move_with_their_links():
    from test_urdf import erd_robots_dir

    robot = kinchain.load(
        erd_robots_dir() / "panda_description/urdf/panda.urdf", tip_link="panda_hand"
    )
    parts, notes = urdf_parts(robot)
    frames = {p.frame for p in parts}
    assert frames == set(range(robot.dof + 1))  # every link drawn, on its own frame
    # the mesh of link 4 sits around the origin of joint 4's frame (its parent link)
    p4 = next(p for p in parts if p.name == "panda_link4_visual0")
    assert np.linalg.norm(p4.vertices.mean(axis=0)) < 0.15


def test_dae_meshes_of_example_robot_data_are_read_in_their_own_colours():
    from kinchain.viewer.parts import LINK
    from kinchain.viewer.urdf_visuals import MISSING
    from test_urdf import erd_robots_dir

    robots = erd_robots_dir()
    panda = kinchain.load(robots / "panda_description/urdf/panda.urdf", tip_link="panda_hand")
    parts, notes = urdf_parts(panda)
    assert notes == [], "no .dae read: is pycollada (the viewer extra) installed?"
    colors = {p.color for p in parts}
    assert MISSING not in colors and LINK not in colors  # the URDF names no colour
    assert {(255, 255, 255), (64, 64, 64)} <= colors  # Panda's white shells, black joints
    link0 = [p for p in parts if p.name.startswith("panda_link0_visual0")]
    assert len(link0) == len({p.color for p in link0}) > 1  # one part per colour
    a1 = kinchain.load_tree(robots / "a1_description/urdf/a1.urdf", tips=["FR_foot"])
    parts, notes = urdf_parts(a1.robots[0])
    assert notes == []
    trunk = next(p for p in parts if p.name == "trunk_visual0")
    assert trunk.color == (114, 134, 171)  # trunk.dae's material, not the URDF's "silver"
    assert len(trunk.faces) > 10_000  # the visual mesh, not its collision box


def test_a_urdf_tree_draws_its_meshes_and_its_body_once():
    from test_urdf import erd_robots_dir

    path = erd_robots_dir() / "a1_description/urdf/a1.urdf"
    feet = ["FR_foot", "FL_foot", "RR_foot", "RL_foot"]
    tree = kinchain.load_tree(path, tips=feet)
    v = kinchain.view(tree)
    try:
        names = [p.name for k, r in enumerate(tree.robots) for p in v._parts(k, r)]
        assert names.count("trunk_visual0") == 1
        for leg in ("FR", "FL", "RR", "RL"):  # each leg's links once, on its own chain
            assert names.count(f"{leg}_calf_visual0") == 1
            assert names.count(f"{leg}_thigh_visual0") == 1
        B = v.body.copy()
        B[2, 3] -= 0.04
        res = v.set_body(B)
        assert res is not None and res.success
        np.testing.assert_allclose(tree.fk(v.q, base=B)[:, :3, 3], v.feet, atol=1e-6)
    finally:
        v.close()
