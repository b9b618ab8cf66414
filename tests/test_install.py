"""The installed console script works where a user runs it: outside the repository."""

import subprocess
import sys
from pathlib import Path


def test_console_script_imports_both_packages_outside_the_repository(tmp_path):
    script = Path(sys.executable).with_name("jellymission")
    # pip puts the console script beside the interpreter of the environment it installs into
    assert script.exists(), f"no jellymission console script beside {sys.executable}: was the package pip-installed?"
    # run from an empty directory, so neither package can come from the working directory
    p = subprocess.run([str(script), "swim", "--action", "A9"], cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 2, p.stderr  # the one-line bad-input exit, after both packages imported
    assert "action" in p.stderr and "Traceback" not in p.stderr
