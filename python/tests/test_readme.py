"""The README's Python example runs as printed."""

import numpy as np

from conftest import ROOT


def test_readme_python_example_runs(capsys):
    readme = (ROOT / "README.md").read_text()
    block = readme.split("```python\n", 1)[1].split("```", 1)[0]
    assert len(block.strip().splitlines()) <= 12
    scope = {}
    exec(compile(block, "README.md", "exec"), scope)
    assert np.all(np.isfinite(scope["tau"])) and np.any(scope["tau"] != 0)
    assert "(6, 6)" in capsys.readouterr().out
