"""The README's examples run as they are written (the public API it shows works)."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_use_section_runs(monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    text = (ROOT / "README.md").read_text()
    code = re.search(r"## Use\n\n```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(ROOT)
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["fit"].axles["front"].values
    import matplotlib.pyplot as plt

    plt.close("all")
