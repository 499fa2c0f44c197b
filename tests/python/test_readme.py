"""Every code block of the README runs as written (see readme_runner for the rules), and the
runner itself catches a broken block."""

import pathlib

import readme_runner

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_every_readme_block_runs(cli, tmp_path):
    failures = readme_runner.run((ROOT / "README.md").read_text(), cli, tmp_path)
    assert not failures, "\n".join(failures)


BROKEN = """
## Good

```python
import math
y = math.sqrt(4)
```

```python
assert y == 2.0      # the same namespace within a section
```

## Broken python

```python
assert y == 2.0      # another section: y is not defined here
```

## Broken shell

<!-- readme: file c.toml -->
```toml
patterns = ["sobol"]
```

```sh
samplekit --version
samplekit generate sobl -n 4      # misspelt
```

<!-- readme: skip -->
```sh
false
```
"""


def test_the_runner_reports_broken_blocks(cli, tmp_path):
    failures = readme_runner.run(BROKEN, cli, tmp_path)
    assert len(failures) == 3, failures
    assert failures[0].startswith("Broken python, python block at line 16") and "NameError" in failures[0]
    assert failures[1].startswith("Broken shell, line 28: `samplekit generate sobl -n 4") and "did you mean 'sobol'" in failures[1]
    assert "needs a reason" in failures[2]
    assert (tmp_path / "section2" / "c.toml").read_text() == 'patterns = ["sobol"]\n'


def test_links_point_inside_the_repository():
    """Every relative link of the README and docs/ names a file of the repository (a clone has
    nothing beside it)."""
    import re

    bad = []
    for page in [ROOT / "README.md", ROOT / "crates" / "samplekit" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            if re.match(r"[a-z]+://", target) or target.startswith("#"):
                continue
            path = (page.parent / target.split("#")[0]).resolve()
            if not path.exists() or ROOT.resolve() not in path.parents:
                bad.append(f"{page.relative_to(ROOT)}: {target}")
    assert not bad, bad
