"""Rebuild every generated table and figure in RESULTS.md from the committed records.

RESULTS.md marks each table that a script prints from records, with the script's command line:

    <!-- table: scripts/results_table.py --method="shipped" results/records/shipped-humanlike-ppo -->
    (the script's output, rewritten by this command)
    <!-- end table -->

and each figure that a script draws:

    <!-- figure: scripts/reinforce_curves.py --out docs/results/reinforce/paper_figs_8_9 "label=record" -->

Usage:
    .venv/bin/python scripts/rebuild_results.py           # rewrite every table, redraw every figure
    .venv/bin/python scripts/rebuild_results.py --check   # exit 1, naming them, if tables differ from the records

Only scripts under scripts/ run, from the repository root; --check draws no figure
and writes nothing. A table outside the markers is prose: its numbers come from the command beside it.
"""

from __future__ import annotations

import argparse
import re
import shlex
import sys
from collections.abc import Callable
from typing import NamedTuple
from pathlib import Path

from planargait.errors import InputError

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "RESULTS.md"
MARKER = re.compile(r"^<!-- (table|figure): (.+?) -->$")
END = "<!-- end table -->"


class Block(NamedTuple):
    kind: str  # table or figure
    command: list[str]
    line: int  # 1-based, the marker's


def script_command(text: str, line: int) -> list[str]:
    """The marker's command as an argv: a script under scripts/ and its arguments, never a shell."""
    try:
        words = shlex.split(text)
    except ValueError as error:
        raise InputError(f"RESULTS.md line {line}: the command does not parse ({error}); fix its quotes") from None
    script = (REPO / words[0]).resolve() if words else None
    if script is None or script.parent != REPO / "scripts" or script.suffix != ".py" or not script.is_file():
        raise InputError(f"RESULTS.md line {line}: {words[0] if words else 'nothing'} is not a script under "
                         "scripts/; a generated block runs only scripts/NAME.py")
    return [str(script), *words[1:]]


def rebuild(text: str, run: Callable[[list[str]], str], draw_figures: bool) -> tuple[str, list[Block]]:
    """The text with every table block holding its command's output, and the table blocks that changed."""
    lines = text.split("\n")
    out: list[str] = []
    changed: list[Block] = []
    index = 0
    while index < len(lines):
        line = lines[index]
        out.append(line)
        match = MARKER.match(line.strip())
        index += 1
        if not match:
            continue
        block = Block(match.group(1), script_command(match.group(2), index), index)
        if block.kind == "figure":
            if draw_figures:
                try:
                    run(block.command)
                except InputError as error:
                    raise InputError(f"RESULTS.md line {block.line}: {error}") from None
            continue
        end = _end_of_table(lines, index)
        if end is None:
            raise InputError(f"RESULTS.md line {block.line}: a table with no {END!r} after it (before the next "
                             "marker); add one")
        old = lines[index:end]
        try:
            new = run(block.command).rstrip("\n").split("\n")
        except InputError as error:
            raise InputError(f"RESULTS.md line {block.line}: {error}") from None
        if new != old:
            changed.append(block)
        out.extend(new)
        out.append(END)
        index = end + 1
    return "\n".join(out), changed


def _end_of_table(lines: list[str], start: int) -> int | None:
    """The index of the end marker that closes the table opened before ``start``; None when a start marker, or the
    end of the text, comes first (pairing it with a later table's end would delete what lies between)."""
    for index in range(start, len(lines)):
        line = lines[index].strip()
        if line == END:
            return index
        if MARKER.match(line):
            return None
    return None


def run_script(command: list[str]) -> str:
    """The script's stdout, run in this process (as ``__main__``, with its own argv and cwd the repository root):
    the table scripts share their imports, which a process each would load again."""
    import contextlib
    import io
    import os
    import runpy

    stdout, stderr = io.StringIO(), io.StringIO()
    saved_argv, saved_cwd = sys.argv, os.getcwd()
    code = 0
    try:
        sys.argv = list(command)
        os.chdir(REPO)
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            runpy.run_path(command[0], run_name="__main__")
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 1)
        if not isinstance(stop.code, (int, type(None))):
            stderr.write(str(stop.code).strip().splitlines()[0] if str(stop.code).strip() else "")
    except Exception as error:  # a script's own bug: name it and the marker, not a traceback of this runner
        code = 1
        stderr.write(f"{type(error).__name__}: {error}")
    finally:
        sys.argv = saved_argv
        os.chdir(saved_cwd)
        if "matplotlib.pyplot" in sys.modules:
            sys.modules["matplotlib.pyplot"].close("all")  # a script that left a figure open
    if code != 0:
        last = (stderr.getvalue().strip().splitlines() or ["no message"])[-1]
        raise InputError(f"{Path(command[0]).name} failed ({last}); fix the records or the marker")
    sys.stderr.write(stderr.getvalue())
    return stdout.getvalue()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true",
                        help="write nothing and draw nothing; exit 1, naming them, if tables differ from the records")
    parser.add_argument("results", nargs="?", type=Path, default=RESULTS)
    args = parser.parse_args()
    if not args.results.is_file():
        raise InputError(f"{args.results}: no such file; give RESULTS.md (the default) or a copy of it")
    text = args.results.read_text()
    new, changed = rebuild(text, run_script, draw_figures=not args.check)
    if args.check:
        for block in changed:
            print(f"{args.results.name} line {block.line}: the table differs from what its records give: "
                  f"{Path(block.command[0]).name}")
        if changed:
            print("rebuild them with: .venv/bin/python scripts/rebuild_results.py")
            sys.exit(1)
        return
    if new != text:
        from planargait.atomic import atomic_write_text

        atomic_write_text(args.results, new)
    print(f"{len(changed)} table{'s' if len(changed) != 1 else ''} rewritten in {args.results}")


if __name__ == "__main__":
    from planargait.errors import run_script as run_main

    run_main(main)
