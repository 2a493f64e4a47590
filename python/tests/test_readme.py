"""The Python page's snippet (docs/python.md) runs as printed (from the repository root)."""

import re
import subprocess
import sys


def test_readme_python_snippet_runs(repo):
    section = (repo / "docs" / "python.md").read_text()
    snippet = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert "phsv.Params.preset" in snippet
    r = subprocess.run([sys.executable, "-c", snippet], cwd=repo, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
