"""Keep the last measured tables in benchmarks/RESULTS.md, one section per benchmark script."""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

RESULTS = Path(__file__).with_name("RESULTS.md")
HEADER = (
    "# Benchmarks: last measured results\n\n"
    "Run `make bench` to measure again; each section is rewritten by its script.\n"
)


def write_section(name: str, command: str, text: str) -> None:
    """Replace (or add) the section ``name`` of RESULTS.md, atomically."""
    body = RESULTS.read_text() if RESULTS.exists() else HEADER
    if not body.startswith("# Benchmarks"):
        body = HEADER
    section = (
        f"<!-- {name} -->\n## {name}\n\nMeasured {time.strftime('%Y-%m-%d')} with `{command}`.\n\n"
        f"```\n{text}\n```\n<!-- /{name} -->\n"
    )
    pattern = re.compile(rf"<!-- {re.escape(name)} -->.*?<!-- /{re.escape(name)} -->\n", re.S)
    body = pattern.sub(lambda m: section, body) if pattern.search(body) else body.rstrip("\n") + "\n\n" + section
    tmp = RESULTS.with_name(RESULTS.name + ".tmp")
    tmp.write_text(body)
    os.replace(tmp, RESULTS)


def report(name: str, script: str, text: str) -> None:
    """Print a benchmark's text and, when run with ``--write``, keep it in RESULTS.md."""
    import sys

    print(text)
    if "--write" in sys.argv[1:]:
        write_section(name, f"python benchmarks/{script} --write", text)
