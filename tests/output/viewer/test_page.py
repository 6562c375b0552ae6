"""The page is one self-contained file: vendored three.js as shipped, nothing it could fetch,
and a scene that no text of a result can break out of."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.output.viewer.page import THREE_VERSION, render_page
from tests.output.viewer.reading import parse_page, scene_in
from tests.support.problem_files import ROOT

VENDOR = ROOT / "jerkplan" / "output" / "viewer" / "vendor"


def test_the_vendored_files_are_the_npm_release_s_as_recorded() -> None:
    sums = (VENDOR / "SHA256SUMS").read_text().split()
    recorded = dict(zip(sums[1::2], sums[0::2], strict=True))
    assert sorted(recorded) == ["LICENSE-three", "OrbitControls.js", "three.module.min.js"]
    for name, digest in recorded.items():
        assert hashlib.sha256((VENDOR / name).read_bytes()).hexdigest() == digest, name
    head = (VENDOR / "three.module.min.js").read_text()[:400]
    assert f'const t="{THREE_VERSION.split(".")[1]}"' in head  # REVISION of the pinned release
    assert f"three@{THREE_VERSION}" in (VENDOR / "README.md").read_text()
    assert "MIT License" in (VENDOR / "LICENSE-three").read_text()


def test_no_tag_of_the_page_names_anything_to_fetch(ur5_result: Path, tmp_path: Path) -> None:
    out = tmp_path / "page.html"
    assert CliRunner().invoke(app, ["view", str(ur5_result), "-o", str(out)]).exit_code == 0
    page = parse_page(out.read_text(encoding="utf-8"))
    for tag, attrs in page.tags:
        assert not {"src", "href", "action", "srcset", "poster"} & set(attrs), (tag, attrs)
    policy = [
        a["content"] for t, a in page.tags if a.get("http-equiv") == "Content-Security-Policy"
    ]
    assert policy and (policy[0] or "").startswith("default-src 'none';")
    import_map = [t for t, a in page.tags if a.get("type") == "importmap"]
    assert import_map == ["script"]
    assert out.stat().st_size < 10_000_000  # the issue's budget for a page


def test_a_page_with_the_arm_s_meshes_stays_under_the_issue_s_budget(
    mesh_result: Path, tmp_path: Path
) -> None:
    """The UR5's raw visuals are ~6.4 MB of .dae, the Panda's ~11 MB: decimated to the
    triangle budget their pages must stay under 10 MB (about 2.5 MB each here)."""
    out = tmp_path / "page.html"
    run = CliRunner().invoke(app, ["view", str(mesh_result), "-o", str(out)])
    assert run.exit_code == 0, run.output
    assert scene_in(out)["meshes"]
    assert out.stat().st_size < 10_000_000


def test_text_from_a_result_cannot_end_the_scene_s_script_element() -> None:
    hostile = '</script><script>alert(1)</script><!-- & "quotes" \u2028 é'
    scene = {"robot": hostile, "joint_names": [hostile], "times": [0.0]}
    text = render_page(scene)
    assert text.count("</script>") == render_page(
        {**scene, "robot": "r", "joint_names": ["j"]}
    ).count("</script>")
    page = parse_page(text)

    assert json.loads(page.texts["scene"]) == scene


def test_the_same_result_gives_the_same_page(ur5_result: Path, tmp_path: Path) -> None:
    csv = tmp_path / "r.csv"
    shutil.copy(ur5_result, csv)
    shutil.copy(ur5_result.with_suffix(".json"), csv.with_suffix(".json"))
    first = CliRunner().invoke(app, ["view", str(csv)])
    assert first.exit_code == 0, first.output
    default = tmp_path / "r-motion.html"
    assert first.output.strip() == f"wrote {default}"
    again = CliRunner().invoke(app, ["view", str(csv), "-o", str(tmp_path / "b.html")])
    assert again.exit_code == 0, again.output
    assert (tmp_path / "b.html").read_bytes() == default.read_bytes()
    assert scene_in(default)["robot"] == "ur5"
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "b.html",
        "r-motion.html",
        "r.csv",
        "r.json",
    ]


def test_bad_input_exits_2_naming_the_file_and_writes_nothing(
    ur5_result: Path, tmp_path: Path
) -> None:
    out = tmp_path / "page.html"
    missing = CliRunner().invoke(app, ["view", str(tmp_path / "nowhere.csv"), "-o", str(out)])
    assert missing.exit_code == 2 and "nowhere.csv" in missing.stderr, missing.output
    lonely = tmp_path / "lonely.csv"
    shutil.copy(ur5_result, lonely)
    alone = CliRunner().invoke(app, ["view", str(lonely), "-o", str(out)])
    assert alone.exit_code == 2 and "lonely.json" in alone.stderr, alone.output
    broken = tmp_path / "broken.csv"
    broken.write_text("time,segment\n0,0\n")
    bad = CliRunner().invoke(app, ["view", str(broken), "-o", str(out)])
    assert bad.exit_code == 2 and "broken.csv" in bad.stderr, bad.output
    for run in (missing, alone, bad):
        assert "Traceback" not in run.output
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.csv", "lonely.csv"]


def test_the_result_itself_or_an_unwritable_place_is_refused(
    ur5_result: Path, tmp_path: Path
) -> None:
    csv = tmp_path / "r.csv"
    shutil.copy(ur5_result, csv)
    shutil.copy(ur5_result.with_suffix(".json"), csv.with_suffix(".json"))
    before = (csv.read_bytes(), csv.with_suffix(".json").read_bytes())
    for target in (csv, csv.with_suffix(".json")):
        run = CliRunner().invoke(app, ["view", str(csv), "-o", str(target)])
        assert run.exit_code == 2 and "-o" in run.stderr, run.output
    assert (csv.read_bytes(), csv.with_suffix(".json").read_bytes()) == before
    (tmp_path / "file").write_text("")
    blocked = CliRunner().invoke(app, ["view", str(csv), "-o", str(tmp_path / "file" / "p.html")])
    assert blocked.exit_code == 2 and "p.html" in blocked.stderr, blocked.output
