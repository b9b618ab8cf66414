"""The installed console script works where a user runs it: outside the repository."""

import subprocess
import sys
from pathlib import Path

import pytest


def test_console_script_imports_both_packages_outside_the_repository(tmp_path):
    script = Path(sys.executable).with_name("jellymission")
    if not script.exists():
        pytest.skip("no jellymission console script next to this interpreter")
    # run from an empty directory, so neither package can come from the working directory
    p = subprocess.run([str(script), "swim", "--action", "A9"], cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 2, p.stderr  # the one-line bad-input exit, after both packages imported
    assert "action" in p.stderr and "Traceback" not in p.stderr
