"""The house keeps its shape (docs/architecture.md): packages by role whose imports only point
down, no import circles, package faces that name their public API, a thin top level, files
under 800 lines, and a command line that loads only what its command runs.

The layers themselves are the import-linter contracts in pyproject.toml ([tool.importlinter]);
this test runs them, then checks what import-linter does not: circles between modules (Tarjan's
strongly connected components over grimp's import graph, every import statement counted, those
inside functions too), the faces, the sizes, and the modules a fresh interpreter holds after
building the CLI's parser.
"""

from __future__ import annotations

import ast
import importlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

grimp = pytest.importorskip("grimp", reason="import-linter (the test extra) brings grimp")
pytest.importorskip("importlinter", reason="import-linter: the test extra")

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "legforce"
MAX_LINES = 800
MAX_FLAT_MODULES = 4  # at the top of legforce/, besides __init__ and __main__
#: the packages by role, each with a face (__init__.py naming its public API in __all__)
PACKAGES = ("core", "sections", "planar", "robot", "terrain", "stance", "beams", "forces",
            "stability", "carry", "design", "gait", "view", "report", "leg", "wmr",
            "cli")  # fmt: skip


def test_import_linter_contracts_are_kept():
    """In a fresh interpreter: import-linter configures logging (it would disable the loggers
    of the legforce modules this process has imported)."""
    code = "from importlinter.cli import lint_imports; raise SystemExit(lint_imports())"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "0 broken" in done.stdout


def _strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's algorithm (iterative): the components of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def _module_graph() -> dict[str, set[str]]:
    """Module -> the legforce modules it imports directly (a package's face is the package's
    own name), every import counted: a module importing its package's face, which imports
    the module back, is a circle like any other."""
    graph = grimp.build_graph("legforce", include_external_packages=False)
    return {m: set(graph.find_modules_directly_imported_by(m)) for m in graph.modules}


def test_tarjan_finds_a_planted_circle():
    assert _strongly_connected({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [
        ["a", "b", "c"]
    ]
    assert _strongly_connected({"a": {"b"}, "b": set()}) == []


def test_no_import_circles():
    assert _strongly_connected(_module_graph()) == []


def test_the_top_level_is_thin():
    flat = sorted(p.name for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert len(flat) <= MAX_FLAT_MODULES, flat
    folders = sorted(p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file())
    assert folders == sorted(PACKAGES)


def test_no_source_file_over_800_lines():
    long = {
        str(p.relative_to(ROOT)): n
        for p in PACKAGE.rglob("*.py")
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert long == {}


@pytest.mark.parametrize("name", PACKAGES)
def test_each_face_names_its_public_api(name):
    """``__all__`` names what the package offers; every name resolves; none is also the name
    of one of its submodules (importing that submodule would replace the name on the package,
    a lazy face's trap)."""
    package = importlib.import_module(f"legforce.{name}")
    folder = PACKAGE / name
    tree = ast.parse((folder / "__init__.py").read_text(encoding="utf-8"))
    assert ast.get_docstring(tree), f"legforce/{name}/__init__.py has no docstring"
    public = list(package.__all__)
    assert public == sorted(set(public)) or name == "cli", public
    submodules = {p.stem for p in folder.glob("*.py")} | {
        p.name for p in folder.iterdir() if (p / "__init__.py").is_file()
    }
    # a public name that is also a submodule's would be rebound to the module when the
    # submodule is first imported (the CLI's ``main`` runs ``legforce.cli.app``)
    shadowed = set(public) & submodules
    assert not shadowed, shadowed
    for exported in public:
        assert getattr(package, exported) is not None


def test_the_public_apis_three_lists_agree():
    """legforce/__init__.py names its API three times (the lazy ``EXPORTS``, ``__all__``, and
    the imports under ``TYPE_CHECKING`` that type checkers read): the same names, each from the
    same module."""
    tree = ast.parse((PACKAGE / "__init__.py").read_text(encoding="utf-8"))
    exports = all_names = None
    typed: dict[str, str] = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name):
            if node.targets[0].id == "EXPORTS":
                exports = ast.literal_eval(node.value)
            elif node.targets[0].id == "__all__":
                all_names = ast.literal_eval(node.value)
        elif isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING":
            for statement in node.body:
                assert isinstance(statement, ast.ImportFrom)
                typed.update({alias.name: statement.module for alias in statement.names})
    assert exports and all_names
    assert typed == exports
    assert sorted(all_names) == sorted([*exports, "__version__"])


def test_the_public_api_resolves_lazily():
    """``import legforce`` is cheap (no Pinocchio, no QP back end), and every name of
    ``legforce.__all__`` resolves to the object its module defines."""
    code = (
        "import json, sys, legforce; loaded = set(sys.modules); "
        "names = {n: type(getattr(legforce, n)).__name__ for n in legforce.__all__}; "
        "print(json.dumps({'heavy': sorted(m for m in ('pinocchio', 'scipy', 'daqp', 'qpsolvers',"
        " 'clarabel', 'pydantic', 'matplotlib') if m in loaded), 'names': names}))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, cwd=ROOT)  # fmt: skip
    found = json.loads(done.stdout)
    assert found["heavy"] == []
    assert found["names"]["solve"] == "function" and found["names"]["Placement"] == "type"


#: what building the CLI's parser may not import: it needs the commands' options, not their work
NOT_FOR_THE_PARSER = ("pinocchio", "scipy", "daqp", "qpsolvers", "clarabel", "osqp", "pydantic",
                      "matplotlib", "trimesh", "sympy", "yaml")  # fmt: skip


def test_building_the_parser_loads_no_work():
    code = (
        "import json, sys; from legforce.cli.app import build_parser; build_parser(); "
        f"print(json.dumps(sorted(m for m in {NOT_FOR_THE_PARSER!r} if m in sys.modules)))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, cwd=ROOT)  # fmt: skip
    assert json.loads(done.stdout) == []
