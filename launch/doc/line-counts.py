#!/usr/bin/env python3
"""The line counts of ARCHITECTURE.md's crate table: `python3 launch/doc/line-counts.py`.

"all" is `wc -l` over every `.rs` file of the crate's folder (a crate nested in it, such as
launch/runner in launch, is left to its own row); "code" leaves out `tests/`, `benches/` and
`examples/` folders, `tests.rs` files and `#[cfg(test)]` items (a module to its closing brace,
braces counted outside strings and comments only roughly: good to a few lines).
"""
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]
CRATES = ["shared", "sim", "perception", "agent", "launch/runner", "launch/pipeline",
          "launch/experiments", "launch/web", "launch/python", "launch/report", "launch", "tests"]
NESTED = {"launch": [c for c in CRATES if c.startswith("launch/")]}


def test_lines(text: str) -> int:
    """Lines in `#[cfg(test)]` items: the attribute, the item and its braced body."""
    lines = text.splitlines()
    out, i = 0, 0
    while i < len(lines):
        if lines[i].strip() != "#[cfg(test)]":
            i += 1
            continue
        j, depth, opened = i + 1, 0, False
        while j < len(lines):
            code = re.sub(r'"(\\.|[^"\\])*"|//.*', "", lines[j])
            depth += code.count("{") - code.count("}")
            opened = opened or "{" in code
            if (opened and depth <= 0) or (not opened and code.rstrip().endswith(";")):
                break
            j += 1
        out += j - i + 1
        i = j + 1
    return out


def count(crate: str) -> tuple[int, int]:
    base = ROOT / crate
    skip = [ROOT / n for n in NESTED.get(crate, [])] + [base / "target"]
    every = code = 0
    for f in sorted(base.rglob("*.rs")):
        if any(f.is_relative_to(s) for s in skip):
            continue
        text = f.read_text()
        n = len(text.splitlines())
        every += n
        parts = f.relative_to(base).parts
        if crate == "tests" or f.name == "tests.rs" or {"tests", "benches", "examples"} & set(parts[:-1]):
            continue
        code += n - test_lines(text)
    return every, code


for c in CRATES:
    every, code = count(c)
    print(f"{c + '/':22} {every:>7,} ({code:,})" if c != "tests" else f"{c + '/':22} {every:>7,}")
