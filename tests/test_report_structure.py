"""The report's moment diagrams and utilisation table, and the gait's worst utilisation per
instant (issue 11, deliverable 7): every number against a hand calculation from the foot forces
(the moment ``(p - s) x f`` of the foot force about a section point in the segment's axes, the
normal stress ``|N| / A`` plus bending (``|M| c / I`` on a round section, the corner's
``|M_y| c_z / I_y + |M_z| c_y / I_z`` otherwise), the shear ``|T| / W_t``, von Mises), not
against the code that draws or tabulates it."""

from __future__ import annotations

import json
import re

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from helpers import run_cli, shipped, write_yaml
from test_plots import assert_legends_outside, assert_units, heading

from legforce import load_terrain
from legforce.beams.internal import segment_forces
from legforce.beams.structure import Segment, build_structure
from legforce.beams.utilisation import segment_utilisation, segment_utilisation_many
from legforce.forces import solve
from legforce.gait import GaitParameters, analyse_gait, instant_flags
from legforce.report.stance import Comparison, write_report
from legforce.report.structure import moments_figure
from legforce.sections.shapes import section_from_shape
from legforce.stance.placement import place

STATIONS = np.linspace(0.0, 1.0, 5)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def by_hand(structure, forces) -> dict[str, dict[str, float]]:
    """Per ``foot.segment``: largest |N|, |T|, |M| over five stations, and for a section the
    largest von Mises stress, its station and the utilisation, from ``(p - s) x f``."""
    out = {}
    for leg in structure.legs:
        f = np.asarray(forces[leg.foot], dtype=float)
        for seg in leg.segments:
            x = (seg.end - seg.start) / np.linalg.norm(seg.end - seg.start)
            y = seg.y_axis
            z = np.cross(x, y)
            rows = []
            for w in STATIONS:
                moment = np.cross(leg.foot_point - (seg.start + w * (seg.end - seg.start)), f)
                rows.append((abs(f @ x), abs(moment @ x), abs(moment @ y), abs(moment @ z)))
            rows = np.array(rows)
            bending = np.hypot(rows[:, 2], rows[:, 3])
            entry = dict(N=rows[:, 0].max(), T=rows[:, 1].max(), M=bending.max())
            sec, mat = seg.section, seg.material
            if sec is not None:
                if sec.round:  # one fibre
                    stress = bending * sec.c_y_m / sec.I_y_m4
                else:  # the corner (the shipped direct sections)
                    stress = rows[:, 2] * sec.c_z_m / sec.I_y_m4
                    stress = stress + rows[:, 3] * sec.c_y_m / sec.I_z_m4
                sigma = rows[:, 0] / sec.A_m2 + stress
                vm = np.sqrt(sigma**2 + 3 * (rows[:, 1] / sec.W_t_m3) ** 2)
                k = int(np.argmax(vm))
                entry.update(sigma=vm[k], s=STATIONS[k] * seg.length, use=vm[k] / mat.allowable_Pa)
            out[f"{leg.foot}.{seg.name}"] = entry
    return out


@pytest.fixture(scope="module")
def rubble(hexapod, tmp_path_factory):
    """The hexapod's report on rubble (the flexibility method alone: the other methods' parts
    are tested elsewhere)."""
    placement = place(hexapod, load_terrain("rubble"))
    main = solve(placement)
    comparison = Comparison(placement, {"flexibility": main}, {})
    folder = tmp_path_factory.mktemp("report")
    write_report(comparison, folder)
    structure = build_structure(placement)
    return comparison, main, structure, folder, by_hand(structure, main.forces_world_by_foot)


def table_rows(markdown: str) -> dict[str, list[str]]:
    """The utilisation table's cells by ``foot.segment``."""
    section = markdown.split("## Leg segments", 1)[1].split("## Plots", 1)[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip("|").split(" | ")]
        if len(cells) == 9 and cells[0] not in ("leg", "---"):
            rows[f"{cells[0]}.{cells[1]}"] = cells
    return rows


def close_to_printed(printed: str, value: float) -> bool:
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return abs(float(printed) - value) <= 0.5 * 10.0**-decimals * (1 + 1e-9)


def test_report_writes_the_moments_figure_and_the_utilisation_table(rubble):
    _, _, _, folder, hand = rubble
    assert (folder / "moments.png").stat().st_size > 10_000
    markdown = (folder / "report.md").read_text()
    assert "![moments.png](moments.png)" in markdown
    rows = table_rows(markdown)
    assert set(rows) == set(hand) and len(rows) == 18
    for label, cells in rows.items():
        h = hand[label]
        for printed, value in zip(cells[2:5], (h["N"], h["T"], h["M"]), strict=True):
            assert close_to_printed(printed, value), (label, printed, value)
        if "sigma" not in h:  # the coxa: stiffnesses only
            assert label.endswith(".upper") and cells[5:] == ["no section"] * 4
            continue
        assert close_to_printed(cells[5], h["sigma"] / 1e6), (label, cells[5])
        assert close_to_printed(cells[6], 1 / h["use"]), (label, cells[6])
        assert close_to_printed(cells[7], 100 * h["use"]), (label, cells[7])
        assert close_to_printed(cells[8], h["s"]), (label, cells[8])
    worst = max((k for k in hand if "use" in hand[k]), key=lambda k: hand[k]["use"])
    assert f"Critical segment of the stance: **{worst}**" in markdown


def test_report_json_carries_the_same_utilisation_finite(rubble):
    _, _, _, folder, hand = rubble
    text = (folder / "report.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    doc = json.loads(text)["utilisation"]
    assert doc["units"]["max_sigma_vm"] == "Pa"
    scale = max(h["sigma"] for h in hand.values() if "sigma" in h)
    for entry in doc["segments"]:
        h = hand[f"{entry['foot']}.{entry['segment']}"]
        assert entry["max_M"] == pytest.approx(h["M"], rel=1e-9, abs=1e-12 * h["M"] + 1e-12)
        if "sigma" in h:
            assert entry["max_sigma_vm"] == pytest.approx(h["sigma"], abs=1e-9 * scale)
            assert entry["safety"] == pytest.approx(1 / h["use"], rel=1e-9)
            assert entry["utilisation"] == pytest.approx(h["use"], rel=1e-9)
        else:
            assert entry["max_sigma_vm"] is entry["safety"] is entry["utilisation"] is None
    worst = max((k for k in hand if "use" in hand[k]), key=lambda k: hand[k]["use"])
    assert f"{doc['critical']['foot']}.{doc['critical']['segment']}" == worst


def _figure(rubble):
    _, main, structure, _, _ = rubble
    from legforce.beams.internal import internal_forces
    from legforce.beams.utilisation import utilisation_table

    rows = utilisation_table(internal_forces(structure, main.forces_world_by_foot))
    title = "hexapod on rubble: bending moments, flexibility method"
    return moments_figure(title, structure, rows, main.forces_world_by_foot), rows


def test_plotted_moment_at_each_segment_root_is_r_cross_f(rubble):
    """The diagram's offset at a segment's root, read through the drawn scale bar, is the
    bending part of ``(p - hip or joint) x f``, perpendicular to the segment in the view."""
    _, main, structure, _, _ = rubble
    fig, _ = _figure(rubble)
    forces = main.forces_world_by_foot
    views = {"side": (0, 2), "front": (1, 2), "top": (0, 1)}
    checked = 0
    for ax in fig.axes:
        artists = {a.get_gid(): a for a in ax.get_children() if a.get_gid()}
        if "scale-bar" not in artists:
            continue  # the colour bar
        (bx0, _), (bx1, _) = artists["scale-bar"].get_xydata()
        reference_Nm, length_mm = map(
            float,
            re.findall(
                r"moment scale: ([\d.]+) N m = ([\d.]+) mm", artists["scale-text"].get_text()
            )[0],
        )
        assert (bx1 - bx0) * 1e3 == pytest.approx(length_mm, rel=5e-3)
        scale_m_per_Nm = (bx1 - bx0) / reference_Nm
        for leg in structure.legs:
            f = forces[leg.foot]
            for seg in leg.segments:
                for view, (i, j) in views.items():
                    line = artists.get(f"moment|{leg.foot}.{seg.name}|{view}")
                    if line is None:
                        continue
                    x = (seg.end - seg.start) / seg.length
                    moment = np.cross(leg.foot_point - seg.start, f)
                    bending = np.linalg.norm(moment - (moment @ x) * x)
                    offset = line.get_xydata()[0] - seg.start[[i, j]]
                    assert np.linalg.norm(offset) / scale_m_per_Nm == pytest.approx(
                        bending, rel=1e-9, abs=1e-9 * np.abs(moment).max()
                    )
                    along = seg.end[[i, j]] - seg.start[[i, j]]
                    assert abs(offset @ along) <= 1e-9 * np.linalg.norm(offset) * seg.length
                    checked += 1
    assert checked >= 18 * 2  # every segment in at least two of the three views


def test_moments_figure_colours_keys_units_and_title(rubble):
    fig, rows = _figure(rubble)
    assert_units(fig)
    assert "hexapod" in heading(fig) and "rubble" in heading(fig)
    assert "flexibility" in heading(fig)
    assert_legends_outside(fig)
    bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert len(bars) == 1 and "utilisation sigma_vm / allowable [-]" in bars[0].get_ylabel()
    top = bars[0].get_ylim()[1]
    cmap, norm = plt.get_cmap("plasma"), plt.Normalize(0.0, top)
    use = {r.label: r.utilisation for r in rows}
    for ax in fig.axes:
        for line in ax.get_lines():
            gid = line.get_gid() or ""
            if gid.startswith("leg|"):
                u = use[gid.split("|")[1]]
                expected = "0.65" if u is None else cmap(norm(u))
                assert matplotlib.colors.same_color(line.get_color(), expected), gid
    labels = (
        [t.get_text() for t in fig.legends[0].get_texts()]
        if fig.legends
        else [
            t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()
        ]
    )
    assert any("without section" in t for t in labels)
    assert any("|M|" in t and "[N m]" in t for t in labels)


def test_a_robot_without_sections_reports_no_section(minipod, tmp_path):
    placement = place(minipod, load_terrain("flat"))
    write_report(Comparison(placement, {"flexibility": solve(placement)}, {}), tmp_path)
    markdown = (tmp_path / "report.md").read_text()
    rows = table_rows(markdown)
    assert len(rows) == 4 * 3  # four support legs of three segments
    assert all(cells[5:] == ["no section"] * 4 for cells in rows.values())
    assert "Critical segment: none" in markdown
    assert (tmp_path / "moments.png").stat().st_size > 0
    doc = json.loads((tmp_path / "report.json").read_text())["utilisation"]
    assert doc["critical"] is None
    assert all(e["utilisation"] is None for e in doc["segments"]) and doc["segments"]


# -- the gait ------------------------------------------------------------------------------------
def hand_worst(placement, method="flexibility") -> tuple[float, str]:
    structure = build_structure(placement)
    hand = by_hand(structure, solve(placement, method, structure=structure).forces_world_by_foot)
    label = max((k for k in hand if "use" in hand[k]), key=lambda k: hand[k]["use"])
    return hand[label]["use"], label


@pytest.mark.parametrize(("method", "batched"), [("flexibility", True), ("flexibility", False),
                                                  ("least-norm", False)])  # fmt: skip
def test_gait_worst_utilisation_per_instant(hexapod, method, batched):
    instants = analyse_gait(hexapod, load_terrain("wavy"), "tripod",
                            GaitParameters(instants=6), method, batched=batched)  # fmt: skip
    for instant in instants:
        use, label = hand_worst(instant.placement, method)
        assert instant.utilisation == pytest.approx(use, rel=1e-9)
        assert instant.critical_segment == label
        row = instant.to_row()
        assert row["utilisation"] == instant.utilisation and row["critical_segment"] == label


def test_gait_files_and_summary_carry_the_utilisation(tmp_path, capsys):
    code, out, err = run_cli(capsys, "gait", "hexapod", "--terrain", "flat", "--gait", "tripod",
                             "--instants", "6", "-o", str(tmp_path))  # fmt: skip
    assert code == 0, err
    rows = json.loads((tmp_path / "gait.json").read_text())["instants"]
    worst = max(rows, key=lambda r: r["utilisation"])
    assert f"worst utilisation {worst['utilisation']:.4g} ({worst['critical_segment']} at" in out
    header, *lines = (tmp_path / "gait.csv").read_text().splitlines()
    columns = header.split(",")
    k = columns.index("utilisation")
    assert columns[k + 1] == "critical_segment"
    for line, row in zip(lines, rows, strict=True):
        cells = line.split(",")
        assert float(cells[k]) == pytest.approx(row["utilisation"], rel=1e-5)
        assert cells[k + 1] == row["critical_segment"]


def test_gait_without_sections_has_no_utilisation(tmp_path, capsys):
    data = shipped("robots", "hexapod")
    for leg in data["legs"]:
        for seg in leg.get("segments", []):
            for key in ("section", "material"):
                seg.pop(key, None)
            seg.update(EI_y=300.0, EI_z=300.0, GI_x=240.0)
    robot = write_yaml(tmp_path / "plain_hexapod.yaml", data)
    folder = tmp_path / "gait"
    code, out, err = run_cli(capsys, "gait", str(robot), "--terrain", "flat", "--gait", "tripod",
                             "--instants", "4", "-o", str(folder))  # fmt: skip
    assert code == 0, err
    assert "worst utilisation: none" in out
    text = (folder / "gait.json").read_text()
    assert "NaN" not in text
    assert all(r["utilisation"] is None and r["critical_segment"] is None
               for r in json.loads(text)["instants"])  # fmt: skip
    header, *lines = (folder / "gait.csv").read_text().splitlines()
    k = header.split(",").index("utilisation")
    assert all(line.split(",")[k : k + 2] == ["", ""] for line in lines)


def test_failed_instants_keep_their_reason_and_no_utilisation(hexapod):
    flagged = analyse_gait(
        hexapod, load_terrain("flat"), "tripod", GaitParameters(body_height=0.5, instants=4),
        strict_reach=False,
    )  # fmt: skip
    for instant in flagged:
        assert any("cannot reach" in f for f in instant.flags)
        assert instant.utilisation is None and instant.critical_segment is None


def test_a_segment_over_its_allowable_stress_is_flagged():
    assert instant_flags(0.1, {}, 0.0, None, (1.25, "LF.middle")) == [
        "segment LF.middle at 1.25 x its allowable stress"
    ]
    assert instant_flags(0.1, {}, 0.0, None, (0.99, "LF.middle")) == []
    assert instant_flags(0.1, {}, 0.0, None, (None, None)) == []


@pytest.mark.parametrize(
    "shape",
    [
        {"shape": "rect_tube", "b": 0.02, "h": 0.03, "wall": 0.002},  # the corner stress
        {"shape": "tube", "outer_diameter": 0.02, "wall": 0.002},  # one fibre
    ],
)
def test_batched_utilisation_equals_the_segment_forces(shape):
    """The batched kernel (the gait's) against one segment at a time, on random geometry and
    forces."""
    rng = np.random.default_rng(3)
    section = section_from_shape(shape)
    starts, ends = rng.normal(size=(7, 3)) * 0.1, rng.normal(size=(7, 3)) * 0.1
    feet, forces = rng.normal(size=(7, 3)) * 0.2, rng.normal(size=(7, 3)) * 30
    y_axes = []
    for a, b in zip(starts, ends, strict=True):
        x = (b - a) / np.linalg.norm(b - a)
        y = rng.normal(size=3)
        y_axes.append((y - (y @ x) * x) / np.linalg.norm(y - (y @ x) * x))
    y_axes = np.array(y_axes)
    many = segment_utilisation_many(section, 2.0e8, starts, ends, y_axes, feet, forces)
    for k in range(7):
        seg = Segment("s", starts[k], ends[k], y_axes[k], 1.0, 1.0, 1.0, None, section)
        one = segment_forces("F", seg, feet[k], forces[k])
        expected = one.sigma_vm_Pa.max() / 2.0e8
        assert many[k] == pytest.approx(expected, rel=1e-12)
        assert segment_utilisation(one).utilisation is None  # no material, no utilisation
