"""The documentation stays the user's: a README of at most 450 lines that links every docs page, a mission
reference that is the schema's own, and no pointer to a document outside the repository."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_mission_reference_is_generated_from_the_current_schema():
    made = subprocess.run([sys.executable, str(ROOT / "tools" / "mission_reference.py")], capture_output=True,
                          text=True, check=True, env={"PYTHONPATH": str(ROOT)}).stdout
    assert made == (ROOT / "docs" / "mission-reference.md").read_text(), \
        "docs/mission-reference.md is stale: rerun tools/mission_reference.py"


def test_the_readme_is_a_guide_that_links_every_docs_page():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 450
    linked = set(re.findall(r"\(docs/([\w-]+\.md)", readme))
    assert {p.name for p in (ROOT / "docs").glob("*.md")} <= linked


def test_nothing_points_outside_the_repository():
    texts = [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), *(ROOT / "jellymission").rglob("*.py"),
             *(ROOT / "solvers").glob("*.py"), *(ROOT / "tools").rglob("*.py"), *(ROOT / "missions").rglob("*.yaml")]
    for path in texts:
        assert not re.search(r"DESIGN(\.md| section)|\.\./shared", path.read_text()), path


def test_the_outputs_reference_is_generated_from_the_current_code():
    made = subprocess.run([sys.executable, str(ROOT / "tools" / "outputs_reference.py")], capture_output=True,
                          text=True, check=True, env={"PYTHONPATH": str(ROOT)}).stdout
    assert made == (ROOT / "docs" / "outputs-reference.md").read_text(), \
        "docs/outputs-reference.md is stale: rerun tools/outputs_reference.py"
