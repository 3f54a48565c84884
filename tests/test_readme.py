"""The README and the docs pages are tests: every command their fenced code blocks show runs
here, as a user would.

What is extracted (`parse_readme`): every fenced code block of README.md and of every
``docs/**/*.md`` page (the same rules and tables for all; a docs command's test id starts with
its page).

* Shell blocks (no language, or sh/bash/shell/console): each logical line (``\\`` continuations
  joined, trailing ``# comments`` stripped, a ``$ `` prompt dropped) that starts with
  ``legforce``, ``python`` or ``pip``. A ``pip install ... && rest`` line is the README's set-up:
  the package is installed already, so only ``rest`` runs. A block none of whose lines starts with
  one of those words is text (the Layout tree); a block mixing commands with other lines fails
  `test_readme_shell_blocks_hold_only_commands`, so a command the parser would not recognise
  cannot slip through.
* ``python`` blocks run as scripts; yaml/json/toml blocks are data excerpts and do not run.

How each runs: in a fresh interpreter (``sys.executable -m legforce ...``) inside a fresh
temporary working directory holding copies of the repository's ``robots/`` and ``terrain/``
folders, so that the README's relative input paths (``robots/quadruped.yaml``,
``terrain/wavy.yaml``) resolve while its outputs (``-o report/``, ``stance.json``, ...) land in
the temporary directory and never in the checkout. The commands import the legforce this test
imports (`same_legforce`). Checks: the exit code (0, or the code the
command's comment states, e.g. ``# exit 1 when the design does not climb``), no traceback on
stderr, every file and folder the command promises (``-o``, ``--plot``, the folder contents of
``report``, ``gait`` and ``wmr optimize``), JSON where JSON is promised, and the numbers a comment
states (``# N = 20.33, 24.06, 20.36 N``, checked on a second run with ``--json``) or the prose
states about a python block's output (`PYTHON_CLAIMS`), to half a unit of the last printed digit,
and the output a page shows: a ``text`` block right after a command's block is what the command
prints (`_check_shown_output`: every shown line in order, numbers to half a unit of the shown
digit, measured durations and rounding-sized residuals free, ``...`` eliding lines or a line's
end).

Two explicit tables keep the test honest about what it does not run as printed: `NOT_RUN` (the
test suite itself) and `SHRUNK` (long commands run with smaller budgets, each with its reason).
A table entry that matches no README command fails `test_tables_name_only_readme_commands`, and
any README command not in `NOT_RUN` runs, so the README and this test cannot drift apart.

Cost (2-core machine, shared): about 80 s of CPU, 2.5 min wall; each command pays ~1.5 s of
imports. The slowest are ``wmr max-step`` (25-60 s; it has no budget options and runs as
printed) and the shrunk ``wmr optimize`` (10-20 s).
"""

from __future__ import annotations

import ast
import dataclasses
import importlib.metadata
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import pytest

import legforce

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: tomli, a dependency of pytest there
    import tomli as tomllib

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
INPUT_FOLDERS = ("robots", "terrain")  # copied into each working directory (relative inputs)
TIMEOUT_S = 300  # per command; a README command slower than this is a failure, not a hang

COMMAND_WORDS = ("legforce", "python", "pip")
SHELL_LANGUAGES = ("", "sh", "bash", "shell", "console")
PYTHON_LANGUAGES = ("python", "py", "python3")

# README commands (as extracted: continuations joined, comment and `pip install ... &&` removed)
# that this test does not run, with the reason.
NOT_RUN = {
    "python -m pytest -q": "the test suite itself (it contains this test): it would recurse",
    "python -m pytest -q -m slow or not slow": "the whole suite, slow sweeps included: the "
    "suite itself, it would recurse",
    "python -m pytest -q tests/test_layering.py": "docs/architecture.md: a test of this suite, "
    "run there (the working directory here holds no tests/)",
    "python -m mkdocs build --strict": "docs/index.md: the site's build, which .ci/run runs in "
    "the checkout (the working directory here holds no mkdocs.yml)",
}

# README commands that need an optional extra's package, not in the test extra: README text ->
# (the distribution, the extra). Skipped, with the reason, when the distribution is missing.
NEEDS_EXTRA = {
    "legforce solve go1 --terrain wavy": ("example-robot-data", "robots"),  # ~130 MB of URDFs
    "legforce gait centauro --terrain slope-10deg --gait wave --method qp -o gait-centauro/": (
        "example-robot-data",
        "robots",
    ),
    "legforce gait solo8 --gait wave --terrain wavy --instants 8 -o gait-solo8/": (
        "example-robot-data",
        "robots",
    ),
    "legforce solve anymal_b --terrain stairs --at 0.56,0 --method qp": (
        "example-robot-data",
        "robots",
    ),
}

# README commands run with smaller budgets: README text -> (the command run instead, reason).
# Same command words, inputs and outputs; only budget options differ (checked). `wmr max-step`
# is not here: it has no budget options (a fixed grid of riser heights, then bisection).
SHRUNK = {
    "legforce wmr optimize stair_wmr --stair stairs -o opt/ --weights 4 --population 10 "
    "--generations 8": (
        "legforce wmr optimize stair_wmr --stair stairs -o opt/ --weights 1 --population 5 "
        "--generations 1 --initial 5 --workers 1",
        "each design costs a whole climb (~0.5 s): the README's budget, hundreds of designs, takes "
        "minutes on 2 cores; one DE run of one generation (5 is the smallest population "
        "allowed; 16 designs, ~10 s) in one worker process runs the same code and writes the "
        "same files",
    ),
}

# Files a command writes into its `-o` folder (the folder is the output whatever its spelling).
FOLDER_OUTPUTS = {
    ("report",): (
        "report.md",
        "report.json",
        "forces.csv",
    ),  # + PNGs, see legforce/report/stance.py
    ("gait",): (  # legforce/report/gait.py write_gait_report
        "gait.json",
        "gait.csv",
        "gait_time_series.png",
        "gait_top_view.png",
        "gait_joint_torques.png",
    ),
    ("wmr", "optimize"): ("pareto.json", "pareto.csv"),  # cli/wmr.py; the rest if a front exists
    ("size",): ("sizing.md", "sizing.json"),  # cli/size.py, and <robot>_sized.yaml
    ("leg", "step"): ("step.json", "step.csv", "step.png"),  # cli/leg.py STEP_FILES
    ("leg", "sole-design"): ("sole_design.json", "sole_ranking.csv", "sole_margins.png"),
    ("leg", "cam"): (
        "cam_profile.csv",
        "cam.json",
        "cam.png",
    ),  # legforce/leg/cam_outputs.py CAM_FILES
}
FOLDERS_WITH_PLOTS = {
    ("report",),
    ("gait",),
    ("leg", "step"),
    ("leg", "sole-design"),
    ("leg", "cam"),
}

# Numbers the README's prose states about a python block's output: (a line identifying the
# block, a pattern of the prose sentence with the numbers, the columns of each printed
# `k [N, ...]` row they are, why). Both must still match the README (`test_tables_...`).
PYTHON_CLAIMS = (
    (
        "for k in (1e2, 1e3, 1e4, 1e5, 1e6):",
        r"give\s+the\s+middle\s+pair\s+((?:\d+\.\d+,\s+)+\d+\.\d+)\s+N",
        (2, 3),  # solve(stance).feet is LF, RF, LM, RM, LH, RH: the middle pair LM, RM
        "the compliant-joint sweep: the middle pair's normal force per stiffness",
    ),
)

EXIT_COMMENT = re.compile(r"\bexit(?:s)?(?: code)?\s+(\d+)\b")
NORMAL_FORCES_COMMENT = re.compile(r"\bN\s*=\s*((?:-?\d+\.\d+\s*,\s*)*-?\d+\.\d+)\s*N\b")


@dataclass(frozen=True)
class ReadmeCommand:
    """One command of the README: ``kind`` "shell" or "python"."""

    kind: str
    text: str  # shell: the command as shown (joined, no comment); python: the block's source
    comment: str = ""  # the shell line's trailing comment, without "#"
    line: int = 0  # README line where the command (or the python block) starts
    setup_prefix: str = ""  # the `pip install ...` part dropped before `&&`
    page: str = "README"  # the page that shows it: README or docs/<page>.md
    #: the ``text`` block right after the command's block (nothing but blank lines between):
    #: what the page says the command prints (`_check_shown_output`)
    shown_output: str | None = None

    @property
    def ident(self) -> str:
        """Pytest id: the command text, shortened."""
        text = self.text if self.kind == "shell" else f"python block @ {self.page}:{self.line}"
        if self.page != "README":
            text = f"{self.page}: {text}"
        return text if len(text) <= 80 else f"{text[:50]} ... {text[-25:]}"


@dataclass
class ParsedReadme:
    commands: list[ReadmeCommand] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)  # unrecognised lines in shell blocks
    skipped_blocks: list[tuple[int, str]] = field(default_factory=list)  # (line, language)


def _fenced_blocks(text: str) -> list[tuple[str, int, list[str]]]:
    """(language, line number of the first content line, content lines) of every fenced block."""
    blocks, lines = [], text.splitlines()
    opening = re.compile(r"^ {0,3}(`{3,}|~{3,})\s*([^\s`]*)")
    k = 0
    while k < len(lines):
        match = opening.match(lines[k])
        if not match:
            k += 1
            continue
        fence, language = match.group(1), match.group(2).lower()
        closing = re.compile(rf"^ {{0,3}}{re.escape(fence[0])}{{{len(fence)},}}\s*$")
        end = k + 1
        while end < len(lines) and not closing.match(lines[end]):
            end += 1
        blocks.append((language, k + 2, lines[k + 1 : end]))
        k = end + 1
    return blocks


def _split_comment(line: str) -> tuple[str, str]:
    """(command, comment) of a shell line: a ``#`` outside quotes, at a word start, begins it."""
    quote = ""
    for k, char in enumerate(line):
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char == "#" and (k == 0 or line[k - 1].isspace()):
            return line[:k].rstrip(), line[k + 1 :].strip()
    return line.rstrip(), ""


def _logical_lines(lines: list[str], first: int) -> list[tuple[int, str]]:
    """Lines with backslash continuations joined: (README line number, text)."""
    joined, current, start = [], "", first
    for offset, raw in enumerate(lines):
        if not current:
            start = first + offset
        stripped = raw.rstrip()
        if stripped.endswith("\\"):
            current += stripped[:-1].rstrip() + " "
            continue
        joined.append((start, (current + stripped.strip()).strip()))
        current = ""
    if current:
        joined.append((start, current.strip()))
    return joined


def _shell_commands(lines: list[str], first: int, parsed: ParsedReadme, page: str) -> None:
    logical = [(n, line[2:] if line.startswith("$ ") else line) for n, line in
               _logical_lines(lines, first)]  # fmt: skip
    if not any(line.split(" ", 1)[0] in COMMAND_WORDS for _, line in logical):
        parsed.skipped_blocks.append((first, "text"))  # e.g. the Layout tree
        return
    for number, line in logical:
        command, comment = _split_comment(line)
        if not command:
            continue  # blank or comment-only
        words = command.split(" ", 1)[0]
        if words not in COMMAND_WORDS:
            parsed.problems.append(f"{page}:{number}: not a recognised command: {line!r}")
            continue
        setup = ""
        if "&&" in shlex.split(command):
            head, _, tail = command.partition("&&")
            if not head.strip().startswith("pip install"):
                parsed.problems.append(f"{page}:{number}: '&&' after other than pip: {line!r}")
                continue
            setup, command = head.strip(), tail.strip()
        elif command.startswith("pip install"):
            continue  # a bare set-up line: the package under test is installed already
        text = " ".join(shlex.split(command))  # one space between words, as the tables spell it
        parsed.commands.append(ReadmeCommand("shell", text, comment, number, setup, page))


def parse_readme(
    text: str, page: str = "README", parsed: ParsedReadme | None = None
) -> ParsedReadme:
    """Every command of a page's fenced code blocks (see the module docstring), added to
    ``parsed`` when given."""
    parsed = ParsedReadme() if parsed is None else parsed
    page_lines = text.splitlines()
    previous_end, previous_commands = -1, 0  # the last block's closing line; commands before it
    for language, first, lines in _fenced_blocks(text):
        between = page_lines[previous_end + 1 : first - 2] if previous_end >= 0 else ["-"]
        follows = previous_commands < len(parsed.commands) and not any(
            line.strip() for line in between
        )
        if language == "text" and follows:  # the output of the block just before
            last = parsed.commands[-1]
            parsed.commands[-1] = dataclasses.replace(last, shown_output="\n".join(lines))
        count = len(parsed.commands)
        if language in PYTHON_LANGUAGES:
            source = "\n".join(lines) + "\n"
            parsed.commands.append(ReadmeCommand("python", source, "", first, "", page))
        elif language in SHELL_LANGUAGES:
            _shell_commands(lines, first, parsed, page)
        else:
            parsed.skipped_blocks.append((first, language))  # yaml, json, ...: data excerpts
        previous_end, previous_commands = first - 1 + len(lines), count
    return parsed


README_TEXT = README.read_text(encoding="utf-8")
# The docs pages are tests too: their commands run exactly as the README's (same tables).
DOC_PAGES = sorted((ROOT / "docs").rglob("*.md"))
PARSED = parse_readme(README_TEXT)
for _page in DOC_PAGES:
    parse_readme(_page.read_text(encoding="utf-8"), _page.relative_to(ROOT).as_posix(), PARSED)
PAGES_TEXT = "\n".join([README_TEXT, *(p.read_text(encoding="utf-8") for p in DOC_PAGES)])


# --- the parser itself, on a README-like sample --------------------------------------------------


def test_parser_on_a_sample():
    sample = "\n".join(
        [
            "text `legforce inline` is not a command",
            "```",
            "pip install . && legforce solve hexapod --terrain flat",
            "legforce wmr climb stair_wmr --stair stairs   # exit 1 when it fails",
            "legforce overturn quadruped --support RF,LH,RH \\",
            "    --step 0.2   # seed 001",
            "```",
            "```yaml",
            "a: 1",
            "```",
            "```",
            "legforce/          the library",
            "```",
            "````python",
            "print('# not a comment')",
            "````",
            "```",
            "legforce robots",
            "cd somewhere",
            "```",
        ]
    )
    parsed = parse_readme(sample)
    shell = [(c.text, c.comment, c.line, c.setup_prefix) for c in parsed.commands[:3]]
    assert shell == [
        ("legforce solve hexapod --terrain flat", "", 3, "pip install ."),
        ("legforce wmr climb stair_wmr --stair stairs", "exit 1 when it fails", 4, ""),
        ("legforce overturn quadruped --support RF,LH,RH --step 0.2", "seed 001", 5, ""),
    ]
    assert parsed.commands[3].kind == "python"
    assert parsed.commands[3].text == "print('# not a comment')\n"
    assert parsed.commands[4].text == "legforce robots"
    assert parsed.skipped_blocks == [(9, "yaml"), (12, "text")]
    assert parsed.problems == ["README:19: not a recognised command: 'cd somewhere'"]
    assert _expected_exit(parsed.commands[1]) == 1 and _expected_exit(parsed.commands[0]) == 0


# --- the README's own structure -------------------------------------------------------------------


def test_readme_has_commands():
    shell = [c for c in PARSED.commands if c.kind == "shell"]
    python = [c for c in PARSED.commands if c.kind == "python"]
    assert len(shell) >= 20 and len(python) >= 1, (len(shell), len(python))
    assert any(c.setup_prefix.startswith("pip install") for c in shell)  # the set-up line


def test_readme_shell_blocks_hold_only_commands():
    assert PARSED.problems == []


def test_tables_name_only_readme_commands():
    texts = {c.text for c in PARSED.commands if c.kind == "shell"}
    stale = sorted((set(NOT_RUN) | set(SHRUNK) | set(NEEDS_EXTRA)) - texts)
    assert stale == [], f"table entries for commands the README no longer shows: {stale}"
    blocks = [c.text for c in PARSED.commands if c.kind == "python"]
    for marker, pattern, _, why in PYTHON_CLAIMS:
        assert sum(marker in b for b in blocks) == 1, f"{why}: no single block has {marker!r}"
        assert re.search(pattern, PAGES_TEXT), f"{why}: the README no longer says {pattern!r}"
    for shown, (run, _) in SHRUNK.items():  # the same command and outputs, smaller budgets
        shown_words, run_words = shlex.split(shown), shlex.split(run)
        head = next(k for k, w in enumerate(shown_words) if w.startswith("-"))
        assert run_words[:head] == shown_words[:head], (shown, run)
        for option in ("-o", "--output", "--plot", "--stair", "--terrain"):
            assert _option_values(run_words, option) == _option_values(shown_words, option)


def test_readme_setup_installs_what_the_quick_tour_needs():
    """The README's set-up is ``pip install .``: what its commands need must be a default
    dependency, not an extra (``--cone exact`` needs clarabel, ``--solver daqp`` daqp)."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    names = {re.split(r"[\s<>=!~;\[]", d, maxsplit=1)[0].lower() for d in project["dependencies"]}
    shown = " ".join(c.text for c in PARSED.commands)
    needs = {"clarabel": "--cone exact", "daqp": "--solver daqp"}
    assert "--cone exact" in shown  # the README shows it (a quick-tour command)
    missing = {pkg: opt for pkg, opt in needs.items() if pkg not in names}
    assert missing == {}, f"README options whose backend is not a default dependency: {missing}"


IMAGE_LINK = re.compile(r"!\[[^\]]*\]\(([^)\s]+)\)")
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".gif", ".svg")


def test_pages_show_only_images_that_exist():
    """Every image the README or a docs page shows exists (relative to its page), and every
    image in ``docs/`` is shown by some docs page (no orphaned figure)."""
    missing, shown = [], set()
    for page in [README, *DOC_PAGES]:
        for target in IMAGE_LINK.findall(page.read_text(encoding="utf-8")):
            if "://" in target:
                continue
            path = (page.parent / target).resolve()
            if not path.is_file():
                missing.append(f"{page.relative_to(ROOT)}: {target}")
            if page != README:
                shown.add(path)
    assert missing == [], f"images shown but missing: {missing}"
    images = {p.resolve() for p in (ROOT / "docs").rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES}
    orphans = sorted(p.relative_to(ROOT).as_posix() for p in images - shown)
    assert orphans == [], f"images in docs/ that no docs page shows: {orphans}"


# --- running the commands -------------------------------------------------------------------------


def _expected_exit(command: ReadmeCommand) -> int:
    match = EXIT_COMMENT.search(command.comment)
    return int(match.group(1)) if match else 0


LEGFORCE_HOME = Path(legforce.__file__).resolve().parent.parent


def _environment() -> dict[str, str]:
    """The user's environment; when this test imports legforce from a checkout (``python -m
    pytest`` puts the working directory first on the path; in CI the checkout is the source of
    the README's ``pip install``), that checkout goes first on the commands' path too, so that
    they never run another installed tree (`same_legforce` checks it)."""
    env = dict(os.environ)
    if (LEGFORCE_HOME / "pyproject.toml").is_file():
        env["PYTHONPATH"] = os.pathsep.join(
            p for p in (str(LEGFORCE_HOME), env.get("PYTHONPATH", "")) if p
        )
    env["MPLBACKEND"] = "Agg"  # headless plots
    env.pop("PYTHONSTARTUP", None)
    return env


@pytest.fixture(scope="module")
def inputs_dir(tmp_path_factory) -> Path:
    """The README's relative inputs, copied once; each command gets its own copy of this."""
    folder = tmp_path_factory.mktemp("readme_inputs")
    for name in INPUT_FOLDERS:
        shutil.copytree(ROOT / name, folder / name)
    return folder


@pytest.fixture(scope="module")
def same_legforce(inputs_dir) -> None:
    """The subprocesses import the legforce under test (not another installed tree)."""
    done = subprocess.run(
        [sys.executable, "-c", "import legforce; print(legforce.__file__)"],
        cwd=inputs_dir,
        env=_environment(),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert Path(done.stdout.strip()).resolve() == Path(legforce.__file__).resolve(), (
        f"a fresh interpreter imports {done.stdout.strip()}, not the legforce under test"
    )


def _workdir(inputs_dir: Path, tmp_path: Path) -> Path:
    work = tmp_path / "work"
    shutil.copytree(inputs_dir, work)
    return work


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    try:
        done = subprocess.run(
            argv, cwd=cwd, env=_environment(), capture_output=True, text=True, timeout=TIMEOUT_S
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"timed out after {TIMEOUT_S} s: {shlex.join(argv)}")
    return done


def _argv(text: str) -> list[str]:
    words = shlex.split(text)
    if words[0] == "legforce":
        return [sys.executable, "-m", "legforce", *words[1:]]
    if words[0] == "python":
        return [sys.executable, *words[1:]]
    raise AssertionError(f"no way to run {text!r}")


def _subcommand(words: list[str]) -> tuple[str, ...]:
    """('report',), ('wmr', 'optimize'), ...: the command words after ``legforce``."""
    names = []
    for word in words[1:]:
        if word.startswith("-") or len(names) == 2:
            break
        names.append(word)
    for length in (2, 1):
        if tuple(names[:length]) in FOLDER_OUTPUTS:
            return tuple(names[:length])
    return tuple(names[:1])


def _option_values(words: list[str], *names: str) -> list[str]:
    values = []
    for k, word in enumerate(words):
        if word in names and k + 1 < len(words):
            values.append(words[k + 1])
        for name in names:
            if name.startswith("--") and word.startswith(name + "="):
                values.append(word.split("=", 1)[1])
    return values


def _check_file(path: Path, what: str) -> None:
    assert path.is_file() and path.stat().st_size > 0, f"{what}: {path.name} not written"
    suffix = path.suffix.lower()
    if suffix == ".json":
        json.loads(path.read_text(encoding="utf-8"))
    elif suffix == ".png":
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{path.name} is not a PNG"
    elif suffix == ".urdf":
        assert ET.parse(path).getroot().tag == "robot", f"{path.name} is not a URDF"


def _check_outputs(words: list[str], work: Path) -> None:
    """Every file the command promises exists and reads back as what it claims to be."""
    sub = _subcommand(words)
    for value in _option_values(words, "-o", "--output"):
        target = work / value
        if sub in FOLDER_OUTPUTS or value.endswith("/"):
            assert target.is_dir(), f"-o {value}: folder not written"
            for name in FOLDER_OUTPUTS.get(sub, ()):
                _check_file(target / name, f"-o {value}")
            if sub in FOLDERS_WITH_PLOTS:
                assert list(target.glob("*.png")), f"-o {value}: no plots"
            assert any(target.iterdir()), f"-o {value}: empty folder"
        else:
            _check_file(target, f"-o {value}")
    if sub == ("report",):
        for value in _option_values(words, "-o", "--output"):
            markdown = (work / value / "report.md").read_text(encoding="utf-8")
            for image in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", markdown):
                _check_file(work / value / image, "report.md image")
    for value in _option_values(words, "--plot"):
        _check_file(work / value, f"--plot {value}")


def _decimals(number: str) -> int:
    return len(number.split(".", 1)[1]) if "." in number else 0


def _check_normal_forces(command: ReadmeCommand, work: Path) -> None:
    """``# N = a, b, c N``: the feet's normal forces, front to rear, in equal groups (pairs of a
    hexapod), each foot within half a unit of the last printed digit."""
    match = NORMAL_FORCES_COMMENT.search(command.comment)
    if not match:
        return
    assert shlex.split(command.text)[:2] == ["legforce", "solve"], "N = ... only on solve"
    printed = [s.strip() for s in match.group(1).split(",")]
    argv = _argv(command.text)
    if "--json" not in argv:
        argv.append("--json")
    done = _run(argv, work)
    assert done.returncode == 0, done.stderr
    feet = json.loads(done.stdout)["feet"]
    assert len(feet) % len(printed) == 0, (len(feet), printed)
    per_group = len(feet) // len(printed)
    front_to_rear = sorted(feet, key=lambda f: -f["point"][0])
    for k, value in enumerate(printed):
        group = front_to_rear[k * per_group : (k + 1) * per_group]
        tolerance = 0.5 * 10.0 ** -_decimals(value) * (1 + 1e-9) + 1e-9 * abs(float(value))
        got = [f["N"] for f in group]
        names = [f["name"] for f in group]
        assert all(abs(n - float(value)) <= tolerance for n in got), (
            f"README says N = {value} for {names}; the solver gives {got}"
        )


def _check_python_claims(command: ReadmeCommand, stdout: str) -> None:
    """The prose's numbers against the block's printed ``k [N, ...]`` rows (`PYTHON_CLAIMS`)."""
    for marker, pattern, columns, why in PYTHON_CLAIMS:
        if marker not in command.text:
            continue
        stated = [s.strip() for s in re.search(pattern, PAGES_TEXT).group(1).split(",")]
        rows = [ast.literal_eval(line.split(" ", 1)[1]) for line in stdout.splitlines() if line]
        assert len(rows) == len(stated), f"{why}: {len(rows)} rows printed, {len(stated)} stated"
        for value, row in zip(stated, rows, strict=True):
            tolerance = 0.5 * 10.0 ** -_decimals(value) * (1 + 1e-9)
            got = [row[k] for k in columns]
            assert all(abs(g - float(value)) <= tolerance for g in got), (
                f"{why}: the README says {value}, the block prints {got}"
            )


SHOWN_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")
#: printed numbers below this are rounding (equilibrium residuals): any such value matches
ROUNDING = 1e-9


def _same_number(shown: str, printed: str, unit: str) -> bool:
    """A printed number against the page's, to half a unit of the page's last digit; wall
    times (a number of seconds, ``9.60 s``) and rounding-sized values match any of their kind."""
    a, b = float(shown), float(printed)
    if unit.startswith(" s") and (unit[2:3] in ("", " ", ";", ",", ")")):
        return True  # a duration the run measured
    if abs(a) < ROUNDING and abs(b) < ROUNDING:
        return True
    mantissa, _, exponent = shown.lower().partition("e")
    tolerance = 0.5 * 10.0 ** (int(exponent or 0) - _decimals(mantissa))
    return abs(a - b) <= tolerance * (1 + 1e-9) + 1e-12 * abs(a)


def _same_line(shown: str, printed: str) -> bool:
    """Equal words and spacing-insensitive, numbers by :func:`_same_number`; a shown line that
    ends in ``...`` is the printed line's beginning, word for word."""
    if shown.rstrip().endswith("...") and shown.strip() != "...":
        prefix = " ".join(shown.rstrip()[:-3].split())
        return " ".join(printed.split()).startswith(prefix)
    a, b = SHOWN_NUMBER.split(shown.strip()), SHOWN_NUMBER.split(printed.strip())
    n_a, n_b = SHOWN_NUMBER.findall(shown.strip()), SHOWN_NUMBER.findall(printed.strip())
    if len(n_a) != len(n_b) or [" ".join(t.split()) for t in a] != [" ".join(t.split()) for t in b]:
        return False
    return all(_same_number(x, y, a[k + 1]) for k, (x, y) in enumerate(zip(n_a, n_b, strict=True)))


def _check_shown_output(command: ReadmeCommand, stdout: str) -> None:
    """The page's ``text`` block after a command is what it prints: every shown line, in
    order, matches a printed line (a shown ``...`` line elides; numbers by
    :func:`_same_number`)."""
    if command.shown_output is None:
        return
    printed = [line for line in stdout.splitlines() if line.strip()]
    k = 0
    for line in command.shown_output.splitlines():
        if not line.strip() or line.strip() == "...":
            continue
        while k < len(printed) and not _same_line(line, printed[k]):
            k += 1
        assert k < len(printed), (
            f"{command.page}:{command.line}: the page shows {line!r}, which the command does "
            f"not print (in that order); it prints:\n{stdout[-3000:]}"
        )
        k += 1


def test_shown_output_check_on_a_sample():
    shown = ReadmeCommand("shell", "legforce x", shown_output="a 1.50 b\n...\nresidual 2e-17")
    _check_shown_output(shown, "head\na 1.504 b\nmiddle\nresidual 7.3e-16\n")
    for wrong in ("a 1.51 b\nresidual 2e-17\n", "residual 2e-17\na 1.50 b\n", "a 1.50 c\n"):
        with pytest.raises(AssertionError):
            _check_shown_output(shown, wrong)
    timed = ReadmeCommand("shell", "legforce x", shown_output="converged in 9.60 s; mass 13.2 kg")
    _check_shown_output(timed, "converged in 7.10 s; mass 13.2 kg\n")
    with pytest.raises(AssertionError):
        _check_shown_output(timed, "converged in 7.10 s; mass 13.3 kg\n")
    elided = ReadmeCommand("shell", "legforce x", shown_output="flat   plane   Flat ...")
    _check_shown_output(elided, "flat   plane   Flat horizontal ground.\n")
    with pytest.raises(AssertionError):
        _check_shown_output(elided, "flat   plane   Level ground.\n")
    parsed = parse_readme("```\nlegforce a\n```\n\n```text\nout\n```\nprose\n```text\nno\n```\n")
    assert parsed.commands[0].shown_output == "out"


RUNNABLE = [c for c in PARSED.commands if not (c.kind == "shell" and c.text in NOT_RUN)]


@pytest.mark.parametrize("command", RUNNABLE, ids=[c.ident for c in RUNNABLE])
def test_readme_command_runs(command, inputs_dir, same_legforce, tmp_path):
    if command.kind == "shell" and command.text in NEEDS_EXTRA:
        distribution, extra = NEEDS_EXTRA[command.text]
        try:
            importlib.metadata.distribution(distribution)
        except importlib.metadata.PackageNotFoundError:
            pytest.skip(f"{distribution} is not installed (pip install legforce[{extra}])")
    work = _workdir(inputs_dir, tmp_path)
    if command.kind == "python":
        script = work / "readme_block.py"
        script.write_text(command.text, encoding="utf-8")
        argv, text = [sys.executable, str(script)], f"python block at {command.page}:{command.line}"
    else:
        text = SHRUNK[command.text][0] if command.text in SHRUNK else command.text
        argv = _argv(text)
    done = _run(argv, work)
    expected = _expected_exit(command)
    assert "Traceback" not in done.stderr, done.stderr
    assert done.returncode == expected, (
        f"{command.page}:{command.line}: {text}\nexit {done.returncode}, expected {expected}\n"
        f"stderr: {done.stderr[-2000:]}"
    )
    if command.kind == "python" or command.text not in SHRUNK:  # a shrunk run prints otherwise
        _check_shown_output(command, done.stdout)
    if command.kind == "python":
        _check_python_claims(command, done.stdout)
        return
    words = shlex.split(text)
    if "--json" in words and not _option_values(words, "-o", "--output"):
        json.loads(done.stdout)  # JSON promised on stdout
    _check_outputs(words, work)
    _check_normal_forces(command, work)
