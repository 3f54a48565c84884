"""No output overwrites a file the run read (issue 21, part 3): every output option of every
command, found by walking the CLI's parser, pointed at every file the run reads (the robot
description, its URDF, a visual mesh, a terrain description, its mesh, a height-map grid, a
stances file, a catalogue, a stair-WMR design, a stair, a leg mechanism and the terrains it
names), directly, by a relative path through ``..``, by a symbolic link and by a hard link:
exit 2, one stderr line naming the file, nothing written. Then the record of reads itself
(:mod:`legforce.core.reads`), the symbolic-link policy of the atomic writers, and a scan of the
source for file reads that bypass the record."""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import importlib
import json
import os
import re
import shutil
import threading
from pathlib import Path

import pytest
from helpers import ROOT, run_cli

from legforce.cli.app import build_parser
from legforce.cli.gait import GAIT_FILES
from legforce.cli.leg import SOLE_FILES, STEP_FILES
from legforce.cli.size import SIZE_FILES
from legforce.cli.stance import REPORT_FILES
from legforce.cli.wmr import OPTIMIZE_FILES
from legforce.core.io import OutputError, save_figure_atomic, write_atomic
from legforce.core.reads import (
    ReadFileOverwriteError,
    current_reads,
    note_input,
    note_input_folder,
    plan_output,
    read_input_text,
    reading,
)
from legforce.leg.cam_outputs import CAM_FILES
from legforce.wmr.sim_outputs import SIMULATE_FILES

# -- the files a run reads ------------------------------------------------------------------------
#: role -> file name in the world folder (the references between the files follow a rename)
NAMES = {
    "robot": "pod.yaml",
    "urdf": "pod.urdf",
    "visual_mesh": "meshes/body.stl",
    "terrain": "rock.yaml",
    "terrain_mesh": "rock.stl",
    "hill": "hill.yaml",
    "grid": "hill.csv",
    "stances": "stances.json",
    "catalogue": "tubes.yaml",
    "design": "design.yaml",
    "stairs": "stairs.yaml",
    "leg": "leg.yaml",
    "ground": "ground.yaml",
}
#: roles whose file is read whatever its name (the others are read by their suffix)
ANY_NAME = {"robot", "urdf", "terrain", "hill", "stances", "catalogue", "design", "stairs"}
ANY_NAME |= {"leg", "ground"}
_VISUAL = '<visual><geometry><mesh filename="{mesh}"/></geometry></visual>\n  </link>'


def _replace(text: str, old: str, new: str) -> str:
    assert old in text, old  # the shipped file still has what the world rewrites
    return text.replace(old, new, 1)


def build_world(folder: Path, **renamed: str) -> dict[str, Path]:
    """Copies of shipped robots, terrains and files in ``folder``, each role's file named as in
    :data:`NAMES` unless ``renamed``; returns role -> resolved path."""
    names = {**NAMES, **renamed}
    path = {role: Path(os.path.realpath(folder / name)) for role, name in names.items()}
    for p in path.values():
        p.parent.mkdir(parents=True, exist_ok=True)
    robots, terrains = ROOT / "robots", ROOT / "terrain"
    sidecar = (robots / "minipod.yaml").read_text()
    path["robot"].write_text(_replace(sidecar, "urdf: minipod.urdf", f"urdf: {names['urdf']}"))
    urdf = (robots / "minipod.urdf").read_text()
    mesh = os.path.relpath(path["visual_mesh"], path["urdf"].parent)
    path["urdf"].write_text(_replace(urdf, "</link>", _VISUAL.format(mesh=mesh)))
    import trimesh

    trimesh.creation.box(extents=(0.2, 0.1, 0.04)).export(path["visual_mesh"], file_type="stl")
    rubble = (terrains / "rubble.yaml").read_text()
    path["terrain"].write_text(
        _replace(rubble, "file: rubble.stl", f"file: {names['terrain_mesh']}")
    )
    shutil.copy(terrains / "rubble.stl", path["terrain_mesh"])
    hill = (terrains / "heightmap.yaml").read_text()
    path["hill"].write_text(_replace(hill, "file: heightmap_grid.csv", f"file: {names['grid']}"))
    shutil.copy(terrains / "heightmap_grid.csv", path["grid"])
    path["stances"].write_text(json.dumps({"stances": [{"name": "centre"}]}))
    shutil.copy(ROOT / "legforce" / "sections" / "data" / "round_tubes.yaml", path["catalogue"])
    shutil.copy(robots / "stair_wmr.yaml", path["design"])
    shutil.copy(terrains / "stairs.yaml", path["stairs"])
    shutil.copy(terrains / "flat.yaml", path["ground"])
    leg = (robots / "leg_mechanism.yaml").read_text()
    terrain_list = f"terrains: [{json.dumps(str(path['ground']))}]"
    path["leg"].write_text(_replace(leg, "terrains: [flat, slope-10deg, stairs]", terrain_list))
    return path


# -- the commands: how to run each cheaply, what it reads, what it writes -------------------------
STANCE_READS = ("robot", "urdf", "terrain", "terrain_mesh", "grid")
STANCE = ("{robot}", "--terrain", "{terrain}")
WMR = ("{design}", "--stair", "{stairs}")
SIZE = ("--material", "aluminium-6061-t6", "--safety", "2")
SIZE += ("--stances", "{stances}", "--catalogue", "{catalogue}")
#: command -> (argument template, roles read, output option -> names of a folder output, None
#: for a file output)
RECIPES: dict[str, tuple[tuple[str, ...], tuple[str, ...], dict[str, tuple[str, ...] | None]]] = {
    "place": (STANCE, STANCE_READS, {"-o": None}),
    "solve": (STANCE, STANCE_READS, {"-o": None}),
    "stability": (STANCE, STANCE_READS, {"-o": None}),
    "capacity": (STANCE, STANCE_READS, {"-o": None}),
    "overturn": (STANCE, STANCE_READS, {"-o": None}),
    "report": (STANCE, (*STANCE_READS, "visual_mesh"), {"-o": REPORT_FILES}),
    "gait": (
        (*STANCE, "--gait", "wave", "--instants", "4"),
        STANCE_READS,
        {"-o": GAIT_FILES},
    ),
    "size": ((*STANCE, *SIZE), (*STANCE_READS, "stances", "catalogue"), {"-o": SIZE_FILES}),
    "envelope": (STANCE, STANCE_READS, {"-o": None}),
    "view": (STANCE, (*STANCE_READS, "visual_mesh"), {"-o": None}),
    "export-urdf": (("{robot}",), ("robot", "urdf"), {"-o": None}),
    "schema": (("robot",), (), {"-o": None}),
    "wmr forces": (
        (*WMR, "--state", "1", "--theta1", "0:10:5"),
        ("design", "stairs"),
        {"-o": None, "--plot": None},
    ),
    "wmr climb": (WMR, ("design", "stairs"), {"-o": None}),
    "wmr max-step": (WMR, ("design", "stairs"), {"-o": None}),
    "wmr optimize": (WMR, ("design", "stairs"), {"-o": OPTIMIZE_FILES}),
    "wmr robust": (("{design}",), ("design",), {"-o": None}),
    "wmr simulate": (WMR, ("design", "stairs"), {"-o": SIMULATE_FILES}),
    "leg step": (
        ("{leg}", "--terrain", "{ground}", "--instants", "5"),
        ("leg", "ground"),
        {"-o": STEP_FILES},
    ),
    "leg sole-design": (("{leg}",), ("leg", "ground"), {"-o": SOLE_FILES}),
    "leg cam": (("{leg}",), ("leg",), {"-o": CAM_FILES}),
}
#: file outputs that must end so (the input is then reached by a link of that name, or renamed)
SUFFIX = {("view", "-o"): ".html"}
#: string options that name an input, or are not paths: every other string option is an output
INPUT_OPTIONS = {"robot", "--terrain", "--stair", "--stances", "--catalogue"}
TEXT_OPTIONS = {"--at", "--support", "--joints", "--load", "--load-module", "--foothold-error"}
TEXT_OPTIONS |= {"--terrain-stiffness", "--solver", "--estimate-sections", "--material"}
TEXT_OPTIONS |= {"--gait", "--state", "--theta1", "--risers", "--treads", "--mus", "--scheduler"}
TEXT_OPTIONS |= {"--diameter-range", "--limits"}
WAYS = ("direct", "dotdot", "symlink", "hardlink")


def _string_options(parser: argparse.ArgumentParser, command: tuple[str, ...] = ()):
    """(command, option name) of every option of the parser tree that takes a string (no type
    converter, no choices: a path or a text)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                yield from _string_options(child, (*command, name))
        elif (
            action.nargs != 0
            and action.type is None
            and action.choices is None
            and not isinstance(action, argparse._HelpAction | argparse._VersionAction)
        ):
            yield " ".join(command), (action.option_strings or [action.dest])[0]


def output_options() -> list[tuple[str, str]]:
    """Every (command, option) of the parser that names an output."""
    found = _string_options(build_parser())
    return sorted({(c, o) for c, o in found if o not in INPUT_OPTIONS | TEXT_OPTIONS})


def _cases() -> list[tuple[str, str, str, str]]:
    """(command, option, role, way) for every output option of the parser, every role its
    command reads and every way of reaching it; a command without a recipe gets one case,
    which fails naming it."""
    cases = []
    for command, option in output_options():
        if command not in RECIPES or option not in RECIPES[command][2]:
            cases.append((command, option, "?", "?"))
            continue
        _, reads, outputs = RECIPES[command]
        for role in reads:
            for way in WAYS:
                if _rename(command, option, outputs[option], role, way) is not False:
                    cases.append((command, option, role, way))
    return cases


def _rename(command: str, option: str, names, role: str, way: str) -> str | bool | None:
    """The name the role's file takes for a direct or ``..`` case (None: as it is; False: not
    possible, the file is read by its suffix)."""
    if way in ("symlink", "hardlink"):
        return None
    if names is not None:  # a folder output: the input under a name the command writes
        fits = [n for n in names if "*" not in n]
        if role not in ANY_NAME:
            fits = [n for n in fits if Path(n).suffix == Path(NAMES[role]).suffix]
        return fits[0] if fits else False
    suffix = SUFFIX.get((command, option))
    if suffix is None:
        return None
    return str(Path(NAMES[role]).with_suffix(suffix)) if role in ANY_NAME else False


def _snapshot(root: Path) -> dict[str, str]:
    """Every entry under ``root``: a link's target, a file's sha256, a folder's mark."""
    out = {}
    for p in sorted(root.rglob("*")):
        key = str(p.relative_to(root))
        if p.is_symlink():
            out[key] = "-> " + os.readlink(p)
        elif p.is_file():
            out[key] = hashlib.sha256(p.read_bytes()).hexdigest()
        else:
            out[key] = "folder"
    return out


def _argv(command: str, role: str, world: dict[str, Path]) -> list[str]:
    template = RECIPES[command][0]
    terrain = world["hill" if role == "grid" else "terrain"]
    values = {**{k: str(v) for k, v in world.items()}, "terrain": str(terrain)}
    return [*command.split(), *(word.format(**values) for word in template)]


def _output_path(command, option, role, way, tmp_path: Path) -> tuple[str, Path]:
    """(the output path to give, the input file it reaches), the world built for the case."""
    names = RECIPES[command][2][option]
    renamed = _rename(command, option, names, role, way)
    world = build_world(tmp_path / "in", **({role: renamed} if renamed else {}))
    target = world[role]
    if way in ("direct", "dotdot"):
        given = target.parent if names is not None else target
        shown = str(given) if way == "direct" else os.path.relpath(given, tmp_path / "work")
        return shown, world
    out = tmp_path / "out"
    out.mkdir()
    link = out / (next(n for n in names if "*" not in n) if names else "x")
    if names is None:
        link = link.with_suffix(SUFFIX.get((command, option), ".json"))
    if way == "symlink":
        link.symlink_to(target)
    else:
        os.link(target, link)
    return str(out if names is not None else link), world


@pytest.mark.parametrize("command, option, role, way", _cases())
def test_no_output_overwrites_a_file_the_run_reads(
    capsys, tmp_path, monkeypatch, command, option, role, way
):
    assert role != "?", f"legforce {command} {option}: an output with no recipe in RECIPES"
    (tmp_path / "work").mkdir()
    monkeypatch.chdir(tmp_path / "work")
    shown, world = _output_path(command, option, role, way, tmp_path)
    before = _snapshot(tmp_path)
    code, out, err = run_cli(capsys, *_argv(command, role, world), option, shown)
    assert (code, out) == (2, ""), err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert "overwrite the input file" in err and str(world[role]) in err, err
    assert _snapshot(tmp_path) == before  # nothing written, replaced or left behind


def test_every_output_option_has_a_recipe_and_every_recipe_an_option():
    found = output_options()
    assert ("view", "-o") in found and ("wmr forces", "--plot") in found
    listed = {(c, o) for c, (_, _, outputs) in RECIPES.items() for o in outputs}
    assert set(found) == listed  # a new output option, or a stale recipe, fails here by name


#: commands cheap enough to run whole, each on the rock (terrain mesh) or the hill (grid); the
#: others take 10 s to minutes, and their reads are those of the loaders these share
WHOLE = [("place", "terrain"), ("place", "grid"), ("solve", "terrain"), ("stability", "grid")]
WHOLE += [("overturn", "terrain"), ("report", "grid"), ("view", "terrain"), ("gait", "grid")]
WHOLE += [("size", "terrain"), ("export-urdf", ""), ("wmr forces", ""), ("wmr climb", "")]
WHOLE += [("leg step", ""), ("leg cam", ""), ("envelope", "terrain"), ("capacity", "grid")]


@pytest.mark.parametrize("command, variant", WHOLE)
def test_each_recipe_names_every_file_its_command_reads(
    capsys, tmp_path, monkeypatch, command, variant
):
    """Run the command whole, output elsewhere: the files of the world it noted as read are
    the recipe's roles (a role missing from a recipe would leave a read file out of the
    matrix above)."""
    cli_main = importlib.import_module("legforce.cli.app")
    _, roles, outputs = RECIPES[command]
    world = build_world(tmp_path / "in")
    records = []
    real = cli_main.reading

    @contextlib.contextmanager
    def kept():
        with real() as record:
            records.append(record)
            yield record

    monkeypatch.setattr(cli_main, "reading", kept)
    option, names = next(iter(outputs.items()))
    given = tmp_path / "out" / ("scene.html" if names is None else "folder")
    run_cli(capsys, *_argv(command, variant, world), option, str(given))  # exit 1 is fine
    noted = {r.path for r in records[0].reads if r.path.is_relative_to(tmp_path)}
    if variant == "grid":
        claimed = set(roles) - {"terrain", "terrain_mesh"} | {"hill"}
    else:
        claimed = set(roles) - {"grid"}
    assert noted == {world[r] for r in claimed}


# -- the command line: links that lead nowhere, a mesh's own files --------------------------------
LINKED = [
    ["place", "hexapod", "--terrain", "flat", "-o"],
    ["report", "hexapod", "--terrain", "flat", "-o"],
    ["wmr", "forces", "stair_wmr", "--stair", "stairs", "--state", "3-1", "--plot"],
    ["export-urdf", "hexapod", "-o"],
]


@pytest.mark.parametrize("argv", LINKED, ids=lambda a: " ".join(a[:2]))
@pytest.mark.parametrize(
    "given, needle",
    [
        ("loop", "a loop of symbolic links"),
        ("nowhere", "a symbolic link to missing, which does not exist"),
        ("loop/x.json", "is a loop of symbolic links"),
        ("x/../loop/y", "is a loop of symbolic links"),
    ],
)
def test_a_link_loop_or_a_link_to_nowhere_is_one_line(
    capsys, tmp_path, monkeypatch, argv, given, needle
):
    monkeypatch.chdir(tmp_path)
    Path("loop").symlink_to("loop2")
    Path("loop2").symlink_to("loop")
    Path("nowhere").symlink_to("missing")
    before = _snapshot(tmp_path)
    code, out, err = run_cli(capsys, *argv, given)
    assert (code, out, err.count("\n")) == (2, "", 1), err
    assert "Traceback" not in err and given in err and needle in err, err
    assert _snapshot(tmp_path) == before


def test_the_files_an_obj_terrain_mesh_names_are_inputs(capsys, tmp_path):
    """trimesh reads an OBJ's material file itself: it is noted as read, and refused as -o."""
    (tmp_path / "ground.mtl").write_text("newmtl stone\nKd 0.5 0.5 0.5\n")
    corners = "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\n"
    faces = "usemtl stone\nf 1 2 3\nf 1 3 4\n"
    (tmp_path / "ground.obj").write_text(f"mtllib ground.mtl\n{corners}{faces}")
    terrain = tmp_path / "ground.yaml"
    terrain.write_text("kind: mesh\nmu: 0.6\nfile: ground.obj\n")
    material = Path(os.path.realpath(tmp_path / "ground.mtl"))
    before = _snapshot(tmp_path)
    code, out, err = run_cli(
        capsys, "place", "hexapod", "--terrain", str(terrain), "-o", str(material)
    )
    assert (code, out, err.count("\n")) == (2, "", 1), err
    assert f"input file {material} (a file the terrain mesh names" in err
    assert _snapshot(tmp_path) == before
    code, out, err = run_cli(capsys, "place", "hexapod", "--terrain", str(terrain), "--json")
    assert code == 0, err  # the mesh itself loads


# -- the record of reads --------------------------------------------------------------------------
def test_outside_a_run_nothing_is_recorded_or_refused(tmp_path):
    source = tmp_path / "robot.yaml"
    source.write_text("a: 1\n")
    assert current_reads() is None
    assert read_input_text(source, "the robot description") == "a: 1\n"
    note_input(source, "the robot description")
    write_atomic(source, "a: 2\n")  # the library writes where it is told, as it always did
    assert source.read_text() == "a: 2\n"


def _ways(source: Path, folder: Path) -> dict[str, Path]:
    """Paths that reach ``source``: itself, through ``..``, a symbolic and a hard link."""
    (folder / "sub").mkdir()
    soft, hard = folder / "soft.png", folder / "hard.png"
    soft.symlink_to(source)
    os.link(source, hard)
    return {
        "same": source,
        "dotdot": folder / "sub" / ".." / source.name,
        "soft": soft,
        "hard": hard,
    }


@pytest.mark.parametrize("way", ["same", "dotdot", "soft", "hard"])
def test_a_run_refuses_to_write_a_file_it_read(tmp_path, way):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    source = tmp_path / "mesh.stl"
    source.write_bytes(b"solid x\nendsolid x\n")
    paths = _ways(source, tmp_path)
    before = _snapshot(tmp_path)
    with reading() as record:
        note_input(source, "the terrain mesh")
        text = (
            f"it is the input file {os.path.realpath(source)} (the terrain mesh, read by this run)"
        )
        with pytest.raises(ReadFileOverwriteError, match=re.escape(text)):
            write_atomic(paths[way], "{}")
        fig = plt.figure()
        with pytest.raises(ReadFileOverwriteError, match="the terrain mesh"):
            save_figure_atomic(fig, paths[way])
        assert not plt.fignum_exists(fig.number)
        assert [r.what for r in record.reads] == ["the terrain mesh"]
    assert current_reads() is None  # the run ended with its block
    assert _snapshot(tmp_path) == before


def test_a_planned_output_is_refused_the_moment_the_run_reads_it(tmp_path):
    grid = tmp_path / "grid.csv"
    grid.write_text("1,2\n3,4\n")
    real = os.path.realpath(grid)
    with reading():
        plan_output("-o", "out.json", tmp_path / "x" / ".." / "grid.csv")
        with pytest.raises(ReadFileOverwriteError) as info:
            read_input_text(grid, "the height-map grid")
    assert str(info.value) == (
        f"-o out.json: refusing to overwrite the input file {real} (the height-map grid, read by "
        "this run)"
    )
    (tmp_path / "a.png").write_text("texture")
    with reading():
        plan_output("-o", "rep", tmp_path, ["report.json", "*.png"])
        note_input(grid, "the height-map grid")  # not a name the folder output writes
        with pytest.raises(ReadFileOverwriteError, match="-o rep: would overwrite the input file"):
            note_input(tmp_path / "a.png", "a texture")
    with reading():  # read first, planned after: refused when planned
        note_input(grid, "the height-map grid")
        with pytest.raises(ReadFileOverwriteError, match="refusing to overwrite"):
            plan_output("--plot", "g.png", grid)


def test_a_folder_read_as_a_whole_covers_its_files_of_those_suffixes(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    (folder / "skin.png").write_text("texture")
    with reading():
        note_input_folder(folder, "the folder of a mesh (its textures)", [".PNG"])
        with pytest.raises(ReadFileOverwriteError, match=r"skin\.png \(a file of .*meshes, the "):
            write_atomic(folder / "skin.png", "x")
        write_atomic(folder / "new.png", "x")  # not there when read: written
        write_atomic(folder / "notes.txt", "x")  # not a suffix read there
        write_atomic(tmp_path / "skin.png", "x")  # outside the folder
    assert (folder / "skin.png").read_text() == "texture"


def test_each_thread_keeps_its_own_run(tmp_path):
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text("a")
    second.write_text("b")
    seen: list = []

    def other() -> None:
        seen.append(current_reads())
        with reading() as theirs:
            note_input(second, "b")
            seen.append([r.path.name for r in theirs.reads])

    with reading() as mine:
        note_input(first, "a")
        thread = threading.Thread(target=other)
        thread.start()
        thread.join()
        write_atomic(second, "written")  # the other thread's read is not this run's
    assert seen == [None, ["b.yaml"]]
    assert [r.path.name for r in mine.reads] == ["a.yaml"]


# -- symbolic links: written through, or refused when they lead nowhere ---------------------------
def test_an_output_through_a_symbolic_link_replaces_its_target_and_keeps_the_link(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = tmp_path / "runs"
    runs.mkdir()
    (runs / "run-42.json").write_text("old")
    latest = tmp_path / "latest.json"
    latest.symlink_to("runs/run-42.json")
    write_atomic(latest, "new")
    assert latest.is_symlink() and os.readlink(latest) == "runs/run-42.json"
    assert (runs / "run-42.json").read_text() == "new"
    (runs / "plot.png").write_text("old")
    (tmp_path / "plot.png").symlink_to(runs / "plot.png")
    save_figure_atomic(plt.figure(), tmp_path / "plot.png")
    assert (tmp_path / "plot.png").is_symlink()
    assert (runs / "plot.png").read_bytes().startswith(b"\x89PNG")
    assert sorted(p.name for p in runs.iterdir()) == ["plot.png", "run-42.json"]  # no temp


def test_write_atomic_writes_bytes_as_given(tmp_path):
    target = tmp_path / "animation.gif"
    write_atomic(target, b"GIF89a\x00\r\n\xff")  # the GIF of wmr simulate
    assert target.read_bytes() == b"GIF89a\x00\r\n\xff"
    write_atomic(target, "text, é\n")
    assert target.read_bytes() == "text, é\n".encode()


def test_links_that_lead_nowhere_are_output_errors(tmp_path):
    (tmp_path / "a").symlink_to("b")
    (tmp_path / "b").symlink_to("a")
    (tmp_path / "gone").symlink_to(tmp_path / "missing")
    before = _snapshot(tmp_path)
    for given, needle in (
        ("a", "a loop of symbolic links"),
        ("a/x.json", "its folder .*a is a loop of symbolic links"),
        ("gone", "a symbolic link to .*missing, which does not exist"),
        ("gone/x.json", "its folder .*gone is a symbolic link to .*missing"),
    ):
        with pytest.raises(OutputError, match=f"cannot write .*{given}: {needle}"):
            write_atomic(tmp_path / given, "{}")
    assert _snapshot(tmp_path) == before


# -- every file legforce opens goes through the record --------------------------------------------
#: calls that read a file, by (owner, function); "" matches any owner
_READERS = {("", "read_text"), ("", "read_bytes"), ("np", "load"), ("np", "loadtxt")}
_READERS |= {("np", "genfromtxt"), ("trimesh", "load"), ("ElementTree", "parse"), ("json", "load")}
_READERS |= {
    ("pin", "buildModel"),
    ("pin", "buildGeomFromUrdf"),
    ("pin", "buildGeomFromUrdfString"),
}
_READERS |= {("Image", "open"), ("mujoco.MjModel", "from_xml_path"), ("imageio", "imread")}
#: the reads left in legforce/ that do not go through read_input_text / read_input_bytes
RAW_READS = {
    "legforce/core/reads.py": 2,  # read_input_text and read_input_bytes themselves
    "legforce/core/io.py": 1,  # /proc/self/status for the umask: not an input
    "legforce/terrain/heightmap.py": 2,  # np.load of the grid read_grid has just noted
    "legforce/terrain/mesh.py": 1,  # trimesh.load: the mesh noted, its own files by the resolver
    "legforce/view/meshes.py": 1,  # Pinocchio reads the meshes note_visual_meshes has noted
    "legforce/view/html.py": 1,  # a page asset inside a zip: no file to note
}


def _raw_reads(source: str) -> int:
    import ast

    count = 0
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        if isinstance(func, ast.Name):
            count += func.id == "open"
        elif isinstance(func, ast.Attribute):
            owner = ast.unparse(func.value)
            count += ("", func.attr) in _READERS or (owner, func.attr) in _READERS
    return count


def test_every_file_legforce_reads_is_noted_for_the_output_guard():
    found = {}
    for path in sorted((ROOT / "legforce").rglob("*.py")):
        count = _raw_reads(path.read_text(encoding="utf-8"))
        if count:
            found[str(path.relative_to(ROOT))] = count
    assert found == RAW_READS  # a new read of a file: read_input_text/bytes, or note_input first
