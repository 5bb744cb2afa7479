#!/usr/bin/env python3
"""docs/parity.md against the sources: fails when the table claims what the code does not do.

    python3 tests/check_parity.py        (from anywhere; no dependency beyond Python 3.8)

Checks, each failure printed on its own line:
  * every function include/gcfseg.h declares belongs to a row of the page's parity-map block,
    and the map names no function the header does not declare;
  * the table and the map have the same rows, and every row has a cell per front end;
  * every front end whose cell is not "*left out*" uses each of the row's C functions (for
    "a|b", one of them) in its code (outside comments and string literals: called, passed
    as a function pointer, or a ctypes "lib.name"); the header's macros count as uses of
    what they expand to;
  * the command line's sources contain each of the row's Rust uses (it calls the core crate,
    not C), unless its cell is left out.
"""
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEADER = ROOT / "include" / "gcfseg.h"
PAGE = ROOT / "docs" / "parity.md"

# Table column -> the sources that front end's calls are looked for in.
FRONT_ENDS = {
    "C": ["tests/c", "examples/c"],
    "C++ RAII": ["include/gcfseg.hpp"],
    "OpenMesh": ["include/gcfseg_openmesh.hpp", "include/gcfseg.hpp"],
    "Python": ["bindings/python/src"],
    "MeshLab": ["plugin/meshlab"],
}
CLI = "CLI"
CLI_SOURCES = ["cli/src"]
SOURCE_SUFFIXES = {".c", ".h", ".cpp", ".hpp", ".py", ".rs"}
LEFT_OUT = "*left out*"


def strip_comments(text: str, python: bool, rust: bool = False) -> str:
    """Removes comments and string literals: a name in an error message or a docstring (or a
    ctypes declaration) is no use of the function. Rust keeps its strings (the map's uses
    include `env!("…")`) and its quotes (lifetimes are no char literals)."""
    if rust:
        return re.sub(r"(?s)/\*.*?\*/|//[^\n]*", " ", text)
    if python:
        text = re.sub(r'(?s)""".*?"""|\'\'\'.*?\'\'\'', " ", text)
        pattern = r'#[^\n]*|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\''
    else:
        pattern = r'(?s)/\*.*?\*/|//[^\n]*|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\''
    return re.sub(pattern, " ", text)


def header_functions(text: str):
    """The declared functions and the macros that stand for them: ({name}, {macro: target})."""
    macros = dict(re.findall(r"#define\s+(gcfseg_\w+)\([^)]*\)\s*\\?\s*(gcfseg_\w+)\s*\(", text))
    code = strip_comments(text, python=False)
    code = "\n".join(l for l in code.splitlines() if not l.lstrip().startswith("#"))
    # "(*gcfseg_progress_fn)" is a typedef of a callback, not a function.
    names = set(re.findall(r"(?<!\(\*)\b(gcfseg_\w+)\s*\(", code))
    return names, macros


def sources_text(paths):
    chunks = []
    for rel in paths:
        p = ROOT / rel
        files = [p] if p.is_file() else sorted(f for f in p.rglob("*") if f.suffix in SOURCE_SUFFIXES)
        if not files:
            raise SystemExit(f"check_parity.py: no sources at {rel}")
        for f in files:
            chunks.append(strip_comments(f.read_text(errors="replace"), f.suffix == ".py", f.suffix == ".rs"))
    return "\n".join(chunks)


def called(text: str, functions, macros) -> set:
    """The header's functions `text` uses: called, or passed on to be called (a function
    pointer, a ctypes attribute "lib.name"); a macro counts as what it expands to."""
    names = set(re.findall(r"\b(gcfseg_\w+)\b", text))
    names |= {macros[n] for n in names if n in macros}
    return names & functions


def split_row(line: str):
    cells = re.split(r"(?<!\\)\|", line.strip())
    return [c.strip() for c in cells[1:-1]]


def read_table(page: str):
    lines = [l for l in page.splitlines() if l.startswith("|")]
    header = split_row(lines[0])
    rows = {}
    for line in lines[2:]:
        cells = split_row(line)
        rows[cells[0]] = dict(zip(header[1:], cells[1:])) if len(cells) == len(header) else None
    return header, rows


def read_map(page: str):
    block = re.search(r"```parity-map\n(.*?)```", page, flags=re.S)
    if not block:
        raise SystemExit("check_parity.py: docs/parity.md has no ```parity-map block")
    rows, current = {}, None
    for line in block.group(1).splitlines():
        if not line.strip():
            continue
        if not line.startswith(" "):
            current = rows.setdefault(line.strip(), {"c": [], "cli": []})
        else:
            key, _, value = line.strip().partition(":")
            if current is None or key not in ("c", "cli"):
                raise SystemExit(f"check_parity.py: cannot read map line {line!r}")
            value = value.strip()
            if value != "none":
                current[key] = value.split() if key == "c" else re.findall(r"`([^`]+)`", value)
    return rows


def main() -> int:
    problems = []
    functions, macros = header_functions(HEADER.read_text())
    page = PAGE.read_text()
    header, table = read_table(page)
    mapping = read_map(page)
    expected_columns = ["Capability", *FRONT_ENDS, CLI]
    if header != expected_columns:
        problems.append(f"table columns are {header}, expected {expected_columns}")

    in_rows = set()
    for row, m in mapping.items():
        for alternatives in m["c"]:
            for name in alternatives.split("|"):
                in_rows.add(name)
                if name not in functions:
                    problems.append(f"row {row!r}: {name} is not declared in include/gcfseg.h")
    for name in sorted(functions - in_rows):
        problems.append(f"{name} (declared in include/gcfseg.h) belongs to no row of docs/parity.md")
    for row in sorted(set(table) ^ set(mapping)):
        where = "the table" if row in table else "the map"
        problems.append(f"row {row!r} is only in {where}")
    for row, cells in table.items():
        if cells is None:
            problems.append(f"row {row!r}: not one cell per column")
        elif any(not v for v in cells.values()):
            problems.append(f"row {row!r}: an empty cell (say how, or *left out*: why)")

    calls = {fe: called(sources_text(paths), functions, macros) for fe, paths in FRONT_ENDS.items()}
    cli_text = sources_text(CLI_SOURCES)
    checked = 0
    for row, m in mapping.items():
        cells = table.get(row) or {}
        for fe in FRONT_ENDS:
            cell = cells.get(fe, "")
            if not cell or cell.startswith(LEFT_OUT):
                continue
            for alternatives in m["c"]:
                checked += 1
                options = alternatives.split("|")
                if not any(o in calls[fe] for o in options):
                    problems.append(
                        f"row {row!r}: the table says {fe} has it, but {' or '.join(options)} "
                        f"has no caller in {', '.join(FRONT_ENDS[fe])}")
        cli_cell = cells.get(CLI, "")
        if cli_cell and not cli_cell.startswith(LEFT_OUT):
            for item in m["cli"]:
                checked += 1
                if item not in cli_text:
                    problems.append(f"row {row!r}: the table says the CLI has it, but "
                                    f"{item!r} is not in {', '.join(CLI_SOURCES)}")

    for p in problems:
        print(f"check_parity.py: {p}")
    if problems:
        print(f"check_parity.py: FAILED: {len(problems)} problem(s)")
        return 1
    print(f"check_parity.py: {len(functions)} functions in {len(mapping)} rows; "
          f"{checked} claims of docs/parity.md found in the sources")
    return 0


if __name__ == "__main__":
    sys.exit(main())
