"""Bad terrain input through the CLI: exit code 2, one line naming file, key and problem."""

from __future__ import annotations

from helpers import run_installed, write_yaml


def check_exit_2(result, *needles):
    assert result.returncode == 2, result.stderr
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr, result.stderr
    for needle in needles:
        assert needle in result.stderr, result.stderr


def test_forbidden_expression_name(tmp_path):
    terrain = write_yaml(
        tmp_path / "evil.yaml", {"kind": "explicit", "z": "__import__('os').system('touch pwned')"}
    )
    result = run_installed("place", "hexapod", "--terrain", str(terrain))
    check_exit_2(result, str(terrain), "z:")
    assert not (tmp_path / "pwned").exists()


def test_parametric_normal_vanishes_at_contact(tmp_path):
    # xi = u^3 has xi_u = 0 at u = 0, so A = B = C = 0 along the line x = 0, where the hexapod's
    # middle feet stand.
    terrain = write_yaml(
        tmp_path / "cusp.yaml",
        {"kind": "parametric", "xi": "u**3", "eta": "v", "zeta": "0", "u": [-2, 2], "v": [-2, 2]},
    )
    result = run_installed("place", "hexapod", "--terrain", str(terrain))
    check_exit_2(result, "normal vanishes")


def test_file_that_is_not_a_mesh(tmp_path):
    (tmp_path / "junk.stl").write_text("this is not a mesh\n")
    terrain = write_yaml(tmp_path / "junk.yaml", {"kind": "mesh", "file": "junk.stl"})
    result = run_installed("place", "hexapod", "--terrain", str(terrain))
    check_exit_2(result, str(terrain), "file:", "not a triangle mesh")


def test_point_outside_height_map():
    result = run_installed("place", "hexapod", "--terrain", "heightmap", "--at", "100,100")
    check_exit_2(result, "heightmap", "outside")


def test_non_positive_terrain_mu(tmp_path):
    terrain = write_yaml(tmp_path / "ice.yaml", {"kind": "plane", "mu": 0})
    result = run_installed("place", "hexapod", "--terrain", str(terrain))
    check_exit_2(result, f"{terrain}: mu: must be greater than 0, got 0")


def test_unknown_terrain_kind_and_key(tmp_path):
    terrain = write_yaml(tmp_path / "lava.yaml", {"kind": "lava"})
    check_exit_2(
        run_installed("place", "hexapod", "--terrain", str(terrain)), "unknown terrain kind 'lava'"
    )
    terrain = write_yaml(tmp_path / "typo.yaml", {"kind": "plane", "slope": 10})
    check_exit_2(
        run_installed("place", "hexapod", "--terrain", str(terrain)),
        "slope: unknown key (expected one of:",
    )
