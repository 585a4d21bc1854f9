"""What a result file says about how it was made: doorbench's version, a digest of the code
that computes figures, and a digest of every input, so that two results can be told apart
(or known to be comparable) without the files that made them."""

from __future__ import annotations

import functools
import hashlib
import json
from importlib import resources
from pathlib import Path
from typing import Any

from doorbench import __version__
from doorbench.errors import DoorbenchError

SCHEMAS = {  # the JSON Schema each kind of metrics.json follows (doorbench/schemas/)
    "eval": "eval-metrics-1",
    "bayes": "bayes-metrics-1",
    "tune": "tune-metrics-1",
}


# Parts of doorbench that draw, parse or simulate, and so cannot change a sweep's figures
# (recordings the simulator writes differ in their own key): a change there, a report's
# wording say, keeps stored results. Everything else counts, new modules included.
NOT_FIGURE_CODE = frozenset({
    "benchmarks", "commands", "report", "sim", "cli.py", "__main__.py", "evaluation.py",
    "workers.py", "provenance.py",
})  # fmt: skip


@functools.cache
def code_digest() -> str:
    """Digest of the doorbench code that computes figures: a result stored by other code (an
    older detector, say) is not reused, even for the same parameters and frames."""
    return tree_digest(Path(__file__).resolve().parent)


def tree_digest(root: Path) -> str:
    """Digest of the source and data files below a doorbench package folder ``root``,
    leaving out ``NOT_FIGURE_CODE``."""
    h = hashlib.sha256()
    for f in sorted(root.rglob("*")):
        rel = f.relative_to(root)
        if (
            f.suffix in {".py", ".yaml", ".msg"}
            and "__pycache__" not in rel.parts
            and rel.parts[0] not in NOT_FIGURE_CODE
        ):
            h.update(rel.as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def file_digest(path: Path) -> dict[str, Any]:
    """Path, size and SHA-256 of one input: a file's bytes, or a folder's (a rosbag2
    directory, a folder of images) files with their relative paths, in name order."""
    if path.is_dir():
        files = sorted(p for p in path.rglob("*") if p.is_file())
    elif path.is_file():
        files = [path]
    else:
        raise DoorbenchError(f"{path}: no such file")
    h = hashlib.sha256()
    for file in files:
        if path.is_dir():
            h.update(file.relative_to(path).as_posix().encode() + b"\0")
        with file.open("rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    size = sum(f.stat().st_size for f in files)
    return {"path": str(path), "bytes": size, "sha256": h.hexdigest()}


def provenance(kind: str, inputs: dict[str, Path | None], **extra: Any) -> dict[str, Any]:
    """The self-description every metrics.json starts with (``kind``: eval, bayes, tune)."""
    return {
        "schema": SCHEMAS[kind],
        "doorbench_version": __version__,
        "code_digest": code_digest(),
        "inputs": {k: (file_digest(v) if v is not None else None) for k, v in inputs.items()},
        "units": "lengths in metres, angles in degrees and durations in seconds, named in each "
        "key (_m, _deg, _s); rates are fractions with their counts k of n",
        **extra,
    }


def schema(kind: str) -> dict[str, Any]:
    """The packaged JSON Schema of a ``kind`` of metrics.json (eval, bayes, tune)."""
    text = resources.files("doorbench").joinpath(f"schemas/{SCHEMAS[kind]}.json").read_text()
    return json.loads(text)  # type: ignore[no-any-return]


def validate(metrics: dict[str, Any]) -> None:
    """Check a metrics.json's data against the schema it names; a mismatch is one error
    naming the key path."""
    import jsonschema

    kinds = {v: k for k, v in SCHEMAS.items()}
    if metrics.get("schema") not in kinds:
        raise DoorbenchError(f"metrics: unknown schema {metrics.get('schema')!r}")
    try:
        jsonschema.validate(metrics, schema(kinds[metrics["schema"]]))
    except jsonschema.ValidationError as exc:
        where = "/".join(map(str, exc.absolute_path)) or "(top level)"
        raise DoorbenchError(f"metrics: {where}: {exc.message}") from exc
