"""The page in a real browser (headless Chromium, software WebGL): it shows the instant of its
``#t=`` fragment with the end effector where the result has it, reports no error, fetches
nothing, and draws the arm where it is at that instant."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread
from numpy.typing import NDArray
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.output.result_reader import read_result
from jerkplan.output.viewer.page import render_page
from tests.output.viewer.conftest import bound
from tests.output.viewer.reading import parse_page, scene_in

CHROMIUM = Path("/usr/bin/chromium")
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        not CHROMIUM.exists(),
        reason="/usr/bin/chromium is absent (Debian package chromium; .ci/run installs it)",
    ),
]
FLAGS = (
    "--headless=new",
    "--no-sandbox",  # CI runs as root
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--hide-scrollbars",
    "--no-first-run",
    "--disable-extensions",
    "--virtual-time-budget=5000",
)
WIDTH, HEIGHT, BAR = 900, 650, 64
"""The window [px] and page.html's control bar at its bottom (#bar, px)."""
TOL = 1e-9
"""m: at a sample the page shows the scene's own numbers, and between two samples the same
linear interpolation in double precision (differences ~1e-16 m)."""


def _browse(url: str, tmp: Path, *args: str) -> str:
    run = subprocess.run(
        [str(CHROMIUM), *FLAGS, f"--user-data-dir={tmp / 'profile'}",
         f"--window-size={WIDTH},{HEIGHT}", *args, url],
        capture_output=True, text=True, timeout=180, check=False,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    return run.stdout


def _shown(page: Path, fragment: str, tmp: Path) -> tuple[dict[str, str | None], str]:
    """The attributes of <output id="state"> and the text of <pre id="errors"> once
    ``page#fragment`` has loaded."""
    dom = parse_page(_browse(f"{page.as_uri()}#{fragment}", tmp, "--dump-dom"))
    state = dom.attributes("output", "state")
    assert state.get("data-ready") == "1", state  # the module ran to its end
    return state, dom.texts.get("errors", "")


def _page(csv: Path, tmp: Path) -> Path:
    out = tmp / f"{csv.stem}.html"
    run = CliRunner().invoke(app, ["view", str(csv), "-o", str(out)])
    assert run.exit_code == 0, run.output
    return out


def _ee(state: dict[str, str | None]) -> NDArray[np.float64]:
    return np.array([float(v) for v in (state.get("data-ee") or "").split(",")])


def test_the_fragment_sets_the_instant_and_the_end_effector_is_the_result_s(
    view_result: Path, tmp_path: Path
) -> None:
    page = _page(view_result, tmp_path)
    data = read_result(view_result)
    assert data.ee_position is not None
    k = data.time.size // 3
    at_sample = float(data.time[k])
    state, errors = _shown(page, f"t={at_sample!r}", tmp_path)
    assert errors == "" and state.get("data-requests") == ""
    assert state.get("data-webgl") == "1"  # swiftshader gives it WebGL: the robot was drawn
    # the planar robot's URDF has no <visual>: cylinders; the example robots' meshes
    assert state.get("data-arm") == ("links" if view_result.stem == "planar" else "meshes")
    assert float(state["data-time"] or "nan") == at_sample
    np.testing.assert_allclose(_ee(state), data.ee_position[k], rtol=0, atol=TOL)
    # between two samples: the linear interpolation of the scene's end-effector points
    scene = scene_in(page)
    times, ee = np.asarray(scene["times"]), np.asarray(scene["points"])[:, -1]
    between = float(0.3 * times[k] + 0.7 * times[k + 1])
    state, errors = _shown(page, f"t={between!r}", tmp_path)
    assert errors == "" and float(state["data-time"] or "nan") == between
    expected = [np.interp(between, times, ee[:, c]) for c in range(3)]
    np.testing.assert_allclose(_ee(state), expected, rtol=0, atol=TOL)


def test_an_instant_out_of_range_or_not_a_number_is_clamped_or_the_start(
    ur5_result: Path, tmp_path: Path
) -> None:
    page = _page(ur5_result, tmp_path)
    times = read_result(ur5_result).time
    late, _ = _shown(page, "t=1e6", tmp_path)
    assert float(late["data-time"] or "nan") == times[-1]
    early, _ = _shown(page, "t=-3", tmp_path)
    assert float(early["data-time"] or "nan") == times[0]
    garbled, errors = _shown(page, "t=soon", tmp_path)
    assert float(garbled["data-time"] or "nan") == times[0] and errors == ""


def test_a_request_the_page_tried_would_be_refused_and_reported(
    ur5_result: Path, tmp_path: Path
) -> None:
    """The check above can fail: the same page with a fetch and an image added."""
    page = _page(ur5_result, tmp_path)
    text = page.read_text(encoding="utf-8")
    probe = (
        '<script>fetch("https://example.invalid/a.json").catch(() => {});'
        'new Image().src = "http://example.invalid/b.png";</script>'
    )
    page.write_text(text.replace("</body>", probe + "</body>"), encoding="utf-8")
    state, errors = _shown(page, "t=1", tmp_path)
    assert "refused: https://example.invalid/a.json" in errors
    assert "refused: http://example.invalid/b.png" in errors
    assert "http://example.invalid/b.png" in (state.get("data-requests") or "")


def _blue(image: NDArray[np.float32]) -> NDArray[np.bool_]:
    """Pixels of the links' blue (#1f5fa8, shaded): blue well above red."""
    return np.asarray(image[..., 2] - image[..., 0] > 0.25)


MAGENTA = [1.0, 0.0, 1.0, 1.0]
"""The colour the mesh test paints the arm's meshes (scene ``meshes[].color``): nothing else
in the page is near it."""


def _magenta(image: NDArray[np.float32]) -> NDArray[np.bool_]:
    """Pixels of the meshes painted MAGENTA (shaded): red and blue well above green."""
    return np.asarray(np.minimum(image[..., 0], image[..., 2]) - image[..., 1] > 0.15)


def _shots(page: Path, times: NDArray[np.float64], tmp: Path) -> list[NDArray[np.float32]]:
    """The 3-D view (not the bar and its clock) at the first and the last instant."""
    shots = []
    for name, t in (("start", float(times[0])), ("end", float(times[-1]))):
        path = tmp / f"{page.stem}-{name}.png"
        _browse(f"{page.as_uri()}#t={t!r}", tmp, f"--screenshot={path}")
        image = imread(path)[: HEIGHT - BAR, :, :3]
        assert image.shape[:2] == (HEIGHT - BAR, WIDTH)
        shots.append(image)
    return shots


def _moved_where_the_arm_is(
    shots: list[NDArray[np.float32]], arms: list[NDArray[np.bool_]]
) -> None:
    assert all(arm.sum() > 2000 for arm in arms), [int(a.sum()) for a in arms]  # arm drawn
    moved = arms[0] ^ arms[1]
    assert moved.sum() > 0.3 * (arms[0] | arms[1]).sum()  # the arm is elsewhere at the end
    changed = np.abs(shots[0] - shots[1]).max(axis=2) > 0.05
    assert changed[~(arms[0] | arms[1])].mean() < 0.05  # and little else changed


def test_screenshots_at_two_instants_differ_where_the_arm_is(
    ur5_result: Path, tmp_path: Path
) -> None:
    """The cylinders (forced: the meshes taken out of the scene) and the end-effector ball."""
    page = _page(ur5_result, tmp_path)
    scene = scene_in(page)
    del scene["meshes"], scene["frame_rotations"]
    page.write_text(render_page(scene), encoding="utf-8")
    shots = _shots(page, read_result(ur5_result).time, tmp_path)
    _moved_where_the_arm_is(shots, [_blue(image) for image in shots])


def test_the_planar_robot_is_drawn_with_cylinders_that_move(tmp_path: Path) -> None:
    csv = bound("planar", tmp_path)
    page = _page(csv, tmp_path)
    state, errors = _shown(page, "t=0", tmp_path)
    assert state.get("data-arm") == "links" and errors == ""
    shots = _shots(page, read_result(csv).time, tmp_path)
    _moved_where_the_arm_is(shots, [_blue(image) for image in shots])


def test_the_meshes_are_drawn_and_move_with_the_arm(mesh_result: Path, tmp_path: Path) -> None:
    """The page as written, its meshes painted MAGENTA through the scene's colours (grey
    meshes are not told apart from the grey spacecraft): the change is where they are."""
    page = _page(mesh_result, tmp_path)
    times = read_result(mesh_result).time
    scene = scene_in(page)
    for mesh in scene["meshes"]:
        mesh["color"] = MAGENTA
    painted = tmp_path / "painted.html"
    painted.write_text(render_page(scene), encoding="utf-8")
    state, errors = _shown(painted, "t=0", tmp_path)
    assert state.get("data-arm") == "meshes" and errors == "" and state.get("data-requests") == ""
    shots = _shots(painted, times, tmp_path)
    _moved_where_the_arm_is(shots, [_magenta(image) for image in shots])
