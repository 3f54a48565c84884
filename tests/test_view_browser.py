"""``legforce view`` pages rendered by a real browser: headless Chromium (Debian's ``chromium``
package; ``.ci/run`` installs it) opens the page from ``file://`` offline, takes a screenshot,
and the test finds the robot's platform and the force arrows where the scene's own camera
puts them (projected here with the pinhole model of a three.js ``PerspectiveCamera``).

Skipped, with the reason, where no Chromium is installed.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from helpers import run_cli

from legforce.view import browser

pytestmark = pytest.mark.skipif(
    browser.chromium() is None,
    reason="no headless Chromium (apt-get install chromium; .ci/run installs it)",
)

WIDTH, HEIGHT = 960, 680
BACKGROUND = np.array([0xF3, 0xF5, 0xF8])


def screenshot(page: Path, out: Path, fragment: str = "clean") -> np.ndarray:
    """(H, W, 3) RGB screenshot of ``page`` in headless Chromium (software WebGL)."""
    from PIL import Image

    browser.screenshot(page, out, (WIDTH, HEIGHT), fragment)
    image = np.asarray(Image.open(out).convert("RGB")).astype(int)
    assert image.shape == (HEIGHT, WIDTH, 3)
    return image


def page_scene(page: Path) -> dict:
    text = page.read_text()
    match = re.search(r'id="legforce-scene">(.*?)</script>', text, re.S)
    assert match
    return json.loads(match.group(1).replace("<\\/", "</"))


def project(camera: dict, points: np.ndarray) -> np.ndarray:
    """Pixel (column, row) of world points seen by the scene's camera (three.js
    ``PerspectiveCamera`` with ``lookAt``, vertical field of view, aspect ``WIDTH / HEIGHT``)."""
    eye, target, up = (np.asarray(camera[k], dtype=float) for k in ("position", "target", "up"))
    back = (eye - target) / np.linalg.norm(eye - target)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    true_up = np.cross(back, right)
    rel = np.atleast_2d(points) - eye
    x, y, z = rel @ right, rel @ true_up, rel @ back
    f = 1.0 / np.tan(np.radians(camera["fov_deg"]) / 2)
    ndc_x, ndc_y = f / (WIDTH / HEIGHT) * x / -z, f * y / -z
    return np.column_stack([(ndc_x + 1) / 2 * WIDTH, (1 - ndc_y) / 2 * HEIGHT])


def near(image: np.ndarray, pixel: np.ndarray, radius: int = 3) -> np.ndarray:
    """The pixels within ``radius`` of ``pixel`` (column, row), (k, 3)."""
    c, r = (round(float(v)) for v in pixel)
    patch = image[max(r - radius, 0) : r + radius + 1, max(c - radius, 0) : c + radius + 1]
    return patch.reshape(-1, 3)


def is_red(pixels: np.ndarray) -> np.ndarray:
    """The arrows' unlit red (#d62020), allowing for antialiasing."""
    r, g, b = pixels[:, 0], pixels[:, 1], pixels[:, 2]
    return (r > 150) & (r - g > 90) & (r - b > 90)


def is_body_blue(pixels: np.ndarray) -> np.ndarray:
    """The platform's lit blue (#2f6db5 under the lights)."""
    r, b = pixels[:, 0], pixels[:, 2]
    return (b - r > 60) & (b > 110)


def platform_point(frame: dict) -> np.ndarray:
    """A point on the platform's top face, halfway from its centre (where the centre of mass,
    drawn over everything, usually is) to its front edge."""
    vertices = np.asarray(frame["robot"]["body"]["vertices"])
    top = vertices[vertices[:, 2] >= vertices[:, 2].max() - 1e-9]
    centre = top.mean(axis=0)
    front = top[np.argmax(top[:, 0])]
    return 0.5 * (centre + front)


def is_com_black(pixels: np.ndarray) -> np.ndarray:
    return np.all(pixels < 40, axis=1)


def view_page(tmp_path_factory, robot: str, terrain: str) -> Path:
    """``legforce view ROBOT --terrain TERRAIN``'s page, in a folder of its own."""
    from legforce.cli import main

    page = tmp_path_factory.mktemp(f"view_{terrain}") / "scene.html"
    assert main(["view", robot, "--terrain", terrain, "-o", str(page)]) == 0
    return page


@pytest.fixture(scope="module")
def rubble_page(tmp_path_factory) -> Path:
    return view_page(tmp_path_factory, "hexapod", "rubble")


def test_the_scene_renders(rubble_page):
    image = screenshot(rubble_page, rubble_page.with_name("shot.png"))
    background = np.all(np.abs(image - BACKGROUND) <= 3, axis=2)
    assert 0.05 < background.mean() < 0.9, "the page is blank or has no background"
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 500  # shaded solids, not flat fills


def test_the_platform_and_arrows_are_where_the_camera_puts_them(rubble_page):
    image = screenshot(rubble_page, rubble_page.with_name("shot2.png"))
    scene = page_scene(rubble_page)
    camera, frame = scene["camera"], scene["frames"][0]
    # the platform, and the centre of mass drawn over it
    assert is_body_blue(near(image, project(camera, platform_point(frame))[0])).mean() > 0.8
    assert is_com_black(near(image, project(camera, np.asarray(frame["com"]))[0], 1)).all()
    found = arrows_seen(image, scene)
    assert found >= len(frame["contacts"]) - 1, f"{found} of {len(frame['contacts'])} arrows seen"
    # and the background where nothing is: the top-left corner is above the terrain's far edge
    assert np.all(np.abs(image[2, 2] - BACKGROUND) <= 3)


def zoomed(camera: dict, zoom: float) -> dict:
    """The scene's camera ``zoom`` times farther from its target (the page's ``#zoom=K``)."""
    eye, target = np.asarray(camera["position"]), np.asarray(camera["target"])
    return {**camera, "position": target + zoom * (eye - target)}


def pixels_per_newton(camera: dict, m_per_N: float) -> float:
    """On-screen length [px] of one newton's arrow at the camera's target, perpendicular to the
    line of sight: the two ends projected by :func:`project`."""
    eye, target = np.asarray(camera["position"]), np.asarray(camera["target"])
    across = np.cross(eye - target, camera["up"])
    across *= m_per_N / np.linalg.norm(across)
    ends = project(camera, np.array([target, target + across]))
    return float(np.linalg.norm(ends[1] - ends[0]))


def scale_bar_px(image: np.ndarray) -> int:
    """The longest horizontal run of the arrows' red in the lower right corner, where the viewer
    puts its scale bar (on a white box, so nothing behind it shows red)."""
    corner = image[HEIGHT - 160 :, WIDTH - 320 :]
    red = is_red(corner.reshape(-1, 3)).reshape(corner.shape[:2])
    longest = 0
    for row in red:
        edges = np.flatnonzero(np.diff(np.concatenate([[0], row.astype(int), [0]])))
        longest = max([longest, *(edges[1::2] - edges[0::2])])
    return int(longest)


@pytest.mark.parametrize("zoom", [1.0, 3.0, 9.0])
def test_the_scale_bar_reads_at_any_zoom(rubble_page, zoom):
    """Near or far, the scale bar is 56 to 140 pixels of a round force (1, 2 or 5 times a power
    of ten), and as long as that force's arrow at the orbit centre, projected here."""
    fragment = f"zoom={zoom:g}"
    image = screenshot(rubble_page, rubble_page.with_name(f"zoom{zoom:g}.png"), fragment)
    dom = browser.dump_dom(rubble_page, (WIDTH, HEIGHT), fragment)
    shown = re.search(r'id="scalebar" data-force-n="([0-9.e+-]+)"', dom)
    assert shown, "no scale bar in the page"
    force_N = float(shown.group(1))
    mantissa = force_N / 10 ** np.floor(np.log10(force_N))
    assert min(abs(mantissa - m) for m in (1, 2, 5)) < 1e-9, force_N
    scene = page_scene(rubble_page)
    camera = zoomed(scene["camera"], zoom)
    expected_px = force_N * pixels_per_newton(camera, scene["scale"]["m_per_N"])
    assert 56 <= expected_px <= 140
    assert scale_bar_px(image) == pytest.approx(expected_px, abs=2.0)
    assert f"{shown.group(1)} N</span>" in dom


def test_the_panel_shows_the_notes_and_the_legend(tmp_path_factory):
    """The note on the 10 degree slope's friction use shows under the table, as text, with the
    key that names each drawn thing and the scale bar."""
    import html

    page = view_page(tmp_path_factory, "hexapod", "slope-10deg")
    notes = page_scene(page)["frames"][0]["notes"]
    dom = browser.dump_dom(page, (WIDTH, HEIGHT))
    assert notes
    for note in notes:
        assert f'<div class="note">{html.escape(note, quote=False)}</div>' in dom
    for drawn in ("foot force on the foot (scale bar", "friction cone", "support polygon"):
        assert drawn in dom


def arrows_seen(image: np.ndarray, scene: dict) -> int:
    """How many of the first frame's force arrows show red pixels along their stretch from 20
    to 95 % of their length (a leg may hide part of one; the hidden part shows faintly, and
    where two faint layers overlap it counts as red too)."""
    camera, frame = scene["camera"], scene["frames"][0]
    found = 0
    for contact in frame["contacts"]:
        tail = np.asarray(contact["point"])
        tip = tail + scene["scale"]["m_per_N"] * np.asarray(contact["force_N"])
        samples = tail + np.linspace(0.2, 0.95, 12)[:, None] * (tip - tail)
        found += any(is_red(near(image, p, 2)).any() for p in project(camera, samples))
    return found


def test_the_arrow_check_sees_no_arrow_where_none_is_drawn(rubble_page):
    """The check above can fail: the same page with its force arrows (solid and faint) left
    out finds none of them."""
    text = rubble_page.read_text()
    solid = "current.add(arrow(v3(c.point), f, materials.force));"
    faint = "current.add(ghost);"
    assert solid in text and faint in text
    bare = rubble_page.with_name("no_arrows.html")
    bare.write_text(text.replace(solid, "").replace(faint, ""))
    image = screenshot(bare, rubble_page.with_name("no_arrows.png"))
    assert arrows_seen(image, page_scene(rubble_page)) == 0


def test_a_gait_frame_renders(tmp_path, capsys):
    page = tmp_path / "gait.html"
    code, _, stderr = run_cli(
        capsys,
        "view",
        "quadruped",
        "--terrain",
        "flat",
        "--gait",
        "wave",
        "--instants",
        "8",
        "-o",
        str(page),
    )
    assert code == 0, stderr
    scene = page_scene(page)
    frame = scene["frames"][5]
    image = screenshot(page, tmp_path / "gait.png", "frame=5&clean")
    camera = scene["camera"]
    assert is_body_blue(near(image, project(camera, platform_point(frame))[0])).mean() > 0.8
    assert is_com_black(near(image, project(camera, np.asarray(frame["com"]))[0], 1)).all()
    # the instant stands on three feet: the swing foot has no contact, hence no arrow
    assert len(frame["contacts"]) == 3


def test_urdf_visuals_render_in_their_colour(tmp_path, capsys):
    """The dressed minipod's base box (green in its URDF) is drawn where its pose puts it."""
    from view_fixtures import VISUALS, dress_minipod

    sidecar = dress_minipod(tmp_path)
    page = tmp_path / "minipod.html"
    code, _, stderr = run_cli(
        capsys, "view", str(sidecar), "--terrain", "flat", "--method", "qp", "-o", str(page)
    )
    assert code == 0, stderr
    scene = page_scene(page)
    base = next(k for k, m in enumerate(scene["meshes"]) if m["name"].startswith("base"))
    pose = np.asarray(scene["frames"][0]["robot"]["mesh_poses"][base])
    import pinocchio as pin

    rotation = pin.Quaternion(pose[3:]).toRotationMatrix()
    half_height = 0.5 * float(VISUALS["base"][0].split('"')[1].split()[2])
    # a point on the box's top face, off its centre (where the centre of mass is drawn)
    top = pose[:3] + rotation @ np.array([0.08, -0.03, half_height])
    image = screenshot(page, tmp_path / "minipod.png")
    pixels = near(image, project(scene["camera"], top)[0])
    r, g, b = pixels[:, 0], pixels[:, 1], pixels[:, 2]
    assert ((g - r > 60) & (g - b > 40)).mean() > 0.8, pixels[:5]


# -- names from a user's file are text, never markup (issue 21) ---------------------------------

#: Would mark the page if any part of it ran as markup: the body's id set to "P" by a handler or
#: a script, or an element of id "PI" or "PS" made (the payload of every text field below).
MARK = "document.body.id='P'"
PAYLOAD = (
    f'<img id=PI src=x onerror="{MARK}">"><svg id=PS onload="{MARK}">'
    f"<!--<script>{MARK}</script></script><script>{MARK}</script>"
)


def marked(dom: str) -> bool:
    """Whether a payload ran or became an element."""
    return bool(re.search(r"<body[^>]*\sid=\"P\"", dom)) or 'id="PI"' in dom or 'id="PS"' in dom


def rendered(dom: str) -> bool:
    """Whether the viewer ran to its end (it marks the body with its frame count)."""
    return bool(re.search(r"<body[^>]*\sdata-rendered=\"\d+\"", dom))


@pytest.fixture(scope="module")
def hostile_page(tmp_path_factory) -> Path:
    """A gait page whose every text comes with PAYLOAD: the robot's, terrain's and feet's names
    (from the files, tests/hostile_fixtures.py), and each frame's caption, friction states and,
    on frame 1, the reason it was not analysed (written into the scene, as a failed instant's
    message with a foot name would be)."""
    import hostile_fixtures as hf

    from legforce.cli import main
    from legforce.view.html import write_scene_html

    folder = tmp_path_factory.mktemp("hostile")
    robot = hf.modular_robot(folder, PAYLOAD)
    terrain = hf.terrain(folder, PAYLOAD)
    page = folder / "gait.html"
    argv = ["view", str(robot.path), "--terrain", str(terrain.path), "--gait", "wave",
            "--instants", "4", "-o", str(page)]  # fmt: skip
    assert main(argv) == 0
    scene = page_scene(page)
    for k, frame in enumerate(scene["frames"]):
        frame["label"] = hf.name(PAYLOAD, f"label {k}")
        for contact in frame["contacts"]:
            contact["state"] = hf.name(PAYLOAD, "state")
    scene["frames"][1]["failure"] = hf.name(PAYLOAD, "failure")
    write_scene_html(scene, page)
    return page


def test_hostile_names_show_as_text_and_run_nothing(hostile_page):
    """Every text of the panel (title, caption, feet, states; the failure of frame 1) and the
    labels by the feet are the names as literal text; no handler ran, no element was made, and
    the viewer ran to its end. (With the panel built by innerHTML, the viewer.js of commit
    9cb2a5a put back, this test fails: marked() is true.)"""
    import html

    scene = page_scene(hostile_page)
    for k in (0, 1):
        frame = scene["frames"][k]
        dom = browser.dump_dom(hostile_page, (WIDTH, HEIGHT), f"frame={k}")
        assert rendered(dom) and not marked(dom)
        texts = [scene["title"], frame["label"], *(c["foot"] for c in frame["contacts"])]
        texts += [frame["failure"]] if k == 1 else [c["state"] for c in frame["contacts"]]
        for text in texts:
            assert html.escape(text, quote=False) in dom, text[-20:]
        assert PAYLOAD in scene["title"] and all(PAYLOAD in t for t in texts)


def test_the_hostile_page_renders(hostile_page):
    scene = page_scene(hostile_page)
    frame = scene["frames"][0]
    image = screenshot(hostile_page, hostile_page.with_name("hostile.png"), "frame=0&clean")
    camera = scene["camera"]
    assert is_body_blue(near(image, project(camera, platform_point(frame))[0])).mean() > 0.8
    assert is_com_black(near(image, project(camera, np.asarray(frame["com"]))[0], 1)).all()


def test_the_payload_runs_where_it_is_markup(tmp_path):
    """The checks above can fail: PAYLOAD put into a page as markup (innerHTML, as the panel
    once was) runs its handler in this browser and makes its elements."""
    page = tmp_path / "markup.html"
    text = json.dumps(PAYLOAD).replace("<", "\\u003c")
    page.write_text(
        '<!DOCTYPE html><html><head><meta charset="utf-8"></head><body><div id="panel"></div>'
        f'<script>document.getElementById("panel").innerHTML = {text};</script></body></html>'
    )
    assert marked(browser.dump_dom(page, (WIDTH, HEIGHT)))


def test_a_comment_opener_blanked_the_page_when_only_close_tags_were_escaped(tmp_path, monkeypatch):
    """The data once escaped only ``</``: a name with ``<!--<script>`` then swallowed the
    viewer's script (the page stayed blank); with ``<`` escaped it renders."""
    from legforce.cli import main
    from legforce.view import html as page_module

    page = tmp_path / "scene.html"
    assert main(["view", "quadruped", "--terrain", "flat", "-o", str(page)]) == 0
    scene = page_scene(page)
    scene["title"] = "<!--<script>"
    old = tmp_path / "old.html"
    monkeypatch.setattr(page_module, "script_json", lambda text: text.replace("</", "<\\/"))
    page_module.write_scene_html(scene, old)
    assert not rendered(browser.dump_dom(old, (WIDTH, HEIGHT)))
    monkeypatch.undo()
    page_module.write_scene_html(scene, page)
    assert rendered(browser.dump_dom(page, (WIDTH, HEIGHT)))


def is_polygon_blue(pixels: np.ndarray) -> np.ndarray:
    """The support polygon's unlit edge colour (#1f3fbf), allowing for antialiasing."""
    return np.all(np.abs(pixels - np.array([0x1F, 0x3F, 0xBF])) <= 40, axis=1)


def polygon_edges_seen(image: np.ndarray, scene: dict) -> float:
    """The share of points along the first frame's support-polygon edges (five per edge, from
    10 to 90 % of each) that show the polygon's blue within 2 pixels."""
    camera, ring = scene["camera"], np.asarray(scene["frames"][0]["polygon"], dtype=float)
    seen = []
    for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):
        for p in project(camera, a + np.linspace(0.1, 0.9, 5)[:, None] * (b - a)):
            seen.append(bool(is_polygon_blue(near(image, p, 2)).any()))
    return float(np.mean(seen))


@pytest.fixture(scope="module")
def wavy_page(tmp_path_factory) -> Path:
    return view_page(tmp_path_factory, "quadruped", "wavy")


def test_the_support_polygon_shows_over_wavy_ground(wavy_page):
    """On wavy ground the polygon's plane runs below the crests: drawn over the terrain, its
    edges show along their length (the platform and legs may hide a few points); drawn with
    the depth test, as before, the terrain hides them."""
    scene = page_scene(wavy_page)
    shown = polygon_edges_seen(screenshot(wavy_page, wavy_page.with_name("shot.png")), scene)
    assert shown >= 0.85, shown
    text = wavy_page.read_text()
    edge = "polygonEdge: new THREE.LineBasicMaterial({ color: COLORS.polygon, depthTest: false })"
    fill = "depthWrite: false, depthTest: false,\n    }),\n    polygonEdge"
    assert edge in text and fill in text
    sunk = wavy_page.with_name("sunk.html")
    before = text.replace(fill, "depthWrite: false,\n    }),\n    polygonEdge")
    sunk.write_text(before.replace(edge, edge.replace(", depthTest: false", "")))
    hidden = polygon_edges_seen(screenshot(sunk, wavy_page.with_name("sunk.png")), scene)
    assert hidden <= shown - 0.15, (hidden, shown)
