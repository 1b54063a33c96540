"""The README's Python example is examples/notebook.py as written, and prints what the README
shows (its numbers are deterministic: same input, same output)."""

import re
import subprocess
import sys

from conftest import REPO

EXAMPLE = REPO / "crates" / "steerfeel-py" / "examples" / "notebook.py"


def readme_blocks():
    text = (REPO / "README.md").read_text()
    section = text[text.index("A notebook's worth (`crates/steerfeel-py/examples/notebook.py`"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    printed = re.search(r"prints\n\n```text\n(.*?)```", section, re.S).group(1)
    return code, printed


def test_the_readme_example_is_the_script_and_prints_its_output():
    code, printed = readme_blocks()
    script = EXAMPLE.read_text()
    assert script.endswith(code), "the README's example differs from examples/notebook.py"
    done = subprocess.run([sys.executable, str(EXAMPLE)], capture_output=True, text=True, check=True)
    assert done.stdout == printed
