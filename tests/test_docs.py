"""The documentation stays the user's: a README guide of at most 250 lines that links every docs page, whose
set-up commands are the ones CI runs and whose printed numbers are what the code prints; links that resolve;
generated pages and tables that are current; and no pointer to a document outside the repository."""

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").rglob("*.md"))]


def test_the_mission_reference_is_generated_from_the_current_schema():
    made = subprocess.run([sys.executable, str(ROOT / "tools" / "mission_reference.py")], capture_output=True,
                          text=True, check=True, env={"PYTHONPATH": str(ROOT)}).stdout
    assert made == (ROOT / "docs" / "mission-reference.md").read_text(), \
        "docs/mission-reference.md is stale: rerun tools/mission_reference.py"


def test_the_recipe_reference_is_generated_from_the_current_settings():
    made = subprocess.run([sys.executable, str(ROOT / "tools" / "recipe_reference.py")], capture_output=True,
                          text=True, check=True, env={"PYTHONPATH": str(ROOT)}).stdout
    assert made == (ROOT / "docs" / "recipe-reference.md").read_text(), \
        "docs/recipe-reference.md is stale: rerun tools/recipe_reference.py"


def test_the_shipped_missions_tables_are_what_their_records_give():
    done = subprocess.run([sys.executable, str(ROOT / "tools" / "shipped_missions.py"), "--check"],
                          capture_output=True, text=True, env={"PYTHONPATH": str(ROOT)})
    assert done.returncode == 0, done.stderr


def test_a_record_of_another_controller_is_not_shown_as_the_missions():
    spec = importlib.util.spec_from_file_location("shipped_missions", ROOT / "tools" / "shipped_missions.py")
    tool = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(ROOT))
    try:
        spec.loader.exec_module(tool)
    finally:
        sys.path.remove(str(ROOT))
    names = tool.yaml.safe_load((ROOT / "missions" / "quickstart.yaml").read_text()).get("policy", "mpc")
    assert tool.mismatched([{"mission": "quickstart", "policy": names, "runs": []}]) == []
    wrong = tool.mismatched([{"mission": "quickstart", "policy": "not-" + names, "runs": []}])
    assert len(wrong) == 1 and "quickstart.runs.json" in wrong[0] and names in wrong[0]


def test_the_readme_is_a_guide_that_links_every_docs_page():
    readme = README.read_text()
    assert len(readme.splitlines()) <= 250
    linked = set(re.findall(r"\(docs/([\w-]+\.md)", readme))
    assert {p.name for p in (ROOT / "docs").glob("*.md")} <= linked


def test_ci_runs_the_readme_set_up_commands_verbatim():
    readme = README.read_text()
    commands = [line for line in (ROOT / ".ci" / "run").read_text().splitlines()
                if line.startswith(("python3 -m venv", ".venv/bin/pip"))]
    assert len(commands) == 2
    for command in commands:
        assert f"    {command}\n" in readme, f"README lacks the CI command: {command}"


def anchors(page: Path) -> set[str]:
    """The anchors GitHub gives a page's headings (lower case, punctuation dropped, spaces as hyphens), and its\n    `<a id>` anchors."""
    made, seen = set(), {}
    text = re.sub(r"(?ms)^```.*?^```", "", page.read_text())
    for heading in re.findall(r"(?m)^#{1,6} (.+)$", text):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
        made.add(slug if slug not in seen else f"{slug}-{seen[slug]}")
        seen[slug] = seen.get(slug, 0) + 1
    return made | set(re.findall(r'<a id="([^"]+)"></a>', text))


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_every_link_of_a_page_resolves(page):
    text = re.sub(r"(?ms)^```.*?^```", "", page.read_text())
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+:", target):
            continue
        path, _, fragment = target.partition("#")
        where = (page.parent / path).resolve() if path else page
        assert where.exists(), f"{page.relative_to(ROOT)}: link to a missing {target}"
        if fragment and where.suffix == ".md":
            assert fragment in anchors(where), f"{page.relative_to(ROOT)}: no heading #{fragment} in {path or 'itself'}"


def printing_examples() -> list[str]:
    """The README's Python examples that say in a comment what they print."""
    blocks = re.findall(r"(?ms)^```python\n(.*?)^```", README.read_text())
    return [b for b in blocks if re.search(r"(?m)^print\(.*\)\s+# prints ", b)]


def test_the_readme_has_examples_that_say_what_they_print():
    assert any('"kinematic"' in block for block in printing_examples())


@pytest.mark.parametrize("block", [pytest.param(b, marks=[] if '"kinematic"' in b else [pytest.mark.slow])
                                   for b in printing_examples()])
def test_a_readme_example_prints_what_the_readme_says(block, tmp_path):
    expected = [line.split("# prints ", 1)[1].strip() for line in block.splitlines()
                if line.startswith("print(") and "# prints " in line]
    code = block.replace('"missions/', f'"{ROOT}/missions/')
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:len(expected)] == expected


def test_the_readme_cave_is_a_valid_world_and_its_mission_validates(tmp_path):
    """The README's GeoJSON cave, saved as it says beside its mission, is a cave with a pillar that validates."""
    from jellymission.mission import Mission

    readme = README.read_text()
    cave = re.search(r"(?ms)^```json\n(.*?)^```", readme).group(1)
    mission = next(b for b in re.findall(r"(?ms)^```yaml\n(.*?)^```", readme) if "my_cave.geojson" in b)
    (tmp_path / "my_cave.geojson").write_text(cave)
    (tmp_path / "my_cave.yaml").write_text(mission)
    world = Mission.from_yaml(tmp_path / "my_cave.yaml").validate().scene.world
    assert world.cave is not None and len(world.cave.interiors) == 1   # the polygon is the water, its hole a pillar


def test_nothing_points_outside_the_repository():
    texts = [README, *(ROOT / "docs").glob("*.md"), *(ROOT / "jellymission").rglob("*.py"),
             *(ROOT / "solvers").glob("*.py"), *(ROOT / "tools").rglob("*.py"), *(ROOT / "missions").rglob("*.yaml")]
    for path in texts:
        assert not re.search(r"DESIGN(\.md| section)|\.\./shared", path.read_text()), path


def test_the_outputs_reference_is_generated_from_the_current_code():
    made = subprocess.run([sys.executable, str(ROOT / "tools" / "outputs_reference.py")], capture_output=True,
                          text=True, check=True, env={"PYTHONPATH": str(ROOT)}).stdout
    assert made == (ROOT / "docs" / "outputs-reference.md").read_text(), \
        "docs/outputs-reference.md is stale: rerun tools/outputs_reference.py"
