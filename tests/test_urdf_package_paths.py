"""``package://`` URIs stay inside their package (issue 21, part 4): the sidecar's ``urdf:`` and
the meshes the view reads are refused, in one line naming the file and the URI, when they climb
out of the package folder; plain and ``file://`` paths are taken as written."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import trimesh
from helpers import run_cli, shipped, write_yaml

from legforce import load_robot
from legforce.core.library import data_dir

URDF = data_dir("robots") / "minipod.urdf"


def _package(tmp_path: Path) -> Path:
    """``share/mypkg/urdf/robot.urdf`` (the minipod's) and a copy outside the package, in
    ``secret/``, that an escaping URI would reach; returns the package folder."""
    package = tmp_path / "share" / "mypkg"
    (package / "urdf").mkdir(parents=True)
    (package / "meshes").mkdir()
    shutil.copy(URDF, package / "urdf" / "robot.urdf")
    (tmp_path / "secret").mkdir()
    shutil.copy(URDF, tmp_path / "secret" / "robot.urdf")
    trimesh.creation.box(extents=(0.1, 0.05, 0.02)).export(tmp_path / "secret" / "part.stl")
    return package


def _sidecar(tmp_path: Path, uri: str) -> Path:
    data = shipped("robots", "minipod")
    data.update(urdf=uri, package_dirs=["share"])
    return write_yaml(tmp_path / "robot.yaml", data)


@pytest.mark.parametrize(
    "uri",
    [
        "package://mypkg/../../secret/robot.urdf",
        "package://mypkg/urdf/../../../secret/robot.urdf",
        "package://mypkg/./../secret/robot.urdf",
        "package://..//secret/robot.urdf",
        "package://mypkg//{tmp}/secret/robot.urdf",
    ],
)
def test_a_sidecar_urdf_climbing_out_of_its_package_is_refused(capsys, tmp_path, uri):
    _package(tmp_path)
    uri = uri.replace("{tmp}", str(tmp_path).lstrip("/"))
    sidecar = _sidecar(tmp_path, uri)
    code, out, err = run_cli(capsys, "place", str(sidecar), "--terrain", "flat")
    assert (code, out) == (2, "") and len(err.splitlines()) == 1, err
    assert f"{sidecar}: urdf: {uri}: climbs out of package" in err, err


def test_a_package_path_with_dots_inside_the_package_is_read(tmp_path):
    _package(tmp_path)
    robot = load_robot(_sidecar(tmp_path, "package://mypkg/meshes/../urdf/./robot.urdf"))
    assert robot.mass == pytest.approx(load_robot("minipod").mass)


def test_plain_relative_paths_may_leave_the_sidecar_folder(tmp_path):
    _package(tmp_path)
    (tmp_path / "robots").mkdir()
    data = shipped("robots", "minipod")
    data.update(urdf="../secret/robot.urdf")
    robot = load_robot(write_yaml(tmp_path / "robots" / "robot.yaml", data))
    assert robot.mass == pytest.approx(load_robot("minipod").mass)


def _mesh_robot(tmp_path: Path, mesh_uri: str) -> Path:
    package = _package(tmp_path)
    urdf = package / "urdf" / "robot.urdf"
    text = urdf.read_text()
    visual = f'<visual><geometry><mesh filename="{mesh_uri}"/></geometry></visual>'
    start = text.index('<link name="base">') + len('<link name="base">')
    urdf.write_text(text[:start] + visual + text[start:])
    return _sidecar(tmp_path, "package://mypkg/urdf/robot.urdf")


def test_a_mesh_climbing_out_of_its_package_is_refused_by_the_view(capsys, tmp_path):
    uri = "package://mypkg/../../secret/part.stl"  # an existing mesh Pinocchio would read
    sidecar = _mesh_robot(tmp_path, uri)
    page = tmp_path / "scene.html"
    code, out, err = run_cli(capsys, "view", str(sidecar), "--terrain", "flat", "-o", str(page))
    assert (code, out) == (2, "") and len(err.splitlines()) == 1, err
    assert f"urdf robot.urdf: link base: {uri}: climbs out of package 'mypkg'" in err, err
    assert not page.exists()
    # the model does not read meshes: the other commands place and solve the robot
    code, _, err = run_cli(capsys, "solve", str(sidecar), "--terrain", "flat", "--json")
    assert code == 0, err


def test_a_mesh_inside_its_package_is_drawn(capsys, tmp_path):
    sidecar = _mesh_robot(tmp_path, "package://mypkg/urdf/../meshes/part.stl")
    shutil.copy(tmp_path / "secret" / "part.stl", tmp_path / "share" / "mypkg" / "meshes")
    page = tmp_path / "scene.html"
    code, out, err = run_cli(capsys, "view", str(sidecar), "--terrain", "flat", "-o", str(page))
    assert code == 0 and "wrote" in out and err == "", err
    assert '"mesh_poses"' in page.read_text()
