"""The README's "Using doorbench from Python" example runs as written (on a small recording
in place of the default dataset) and says what it claims: the same precision as the
evaluation of the same frames."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "evaluate"))
from eval_recording import write_recording  # noqa: E402

README = Path(__file__).parents[1] / "README.md"


def example() -> str:
    text = README.read_text()
    section = text.split("## Using doorbench from Python", 1)[1].split("\n## ", 1)[0]
    (code,) = re.findall(r"```python\n(.*?)```", section, re.S)
    return code


def test_the_readme_example_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rec = write_recording(tmp_path / "door.mcap", frames=5)
    code = example().replace('Path("data/default.mcap")', f"Path({str(rec)!r})")
    assert str(rec) in code  # the example opens the recording it names
    scope: dict[str, object] = {}
    exec(compile(code, "README.md", "exec"), scope)  # noqa: S102
    printed = capsys.readouterr().out.splitlines()
    assert printed[-1] == str(scope["evaluation"].metrics["frame_by_frame"]["split"]["precision"])  # type: ignore[attr-defined]
    assert any(line.endswith("missed") for line in printed)
