"""Errors that the command line turns into a one-line message and exit code 2.

Every error raised on bad input derives from :class:`PlanarGaitError`; its message
names the problem and, after a colon or a semicolon, the fix. Library users can
catch ``ValueError`` as usual: :class:`InputError` is one.
"""

from __future__ import annotations


class PlanarGaitError(Exception):
    """Base class of the errors planargait reports to users in one line."""


class InputError(PlanarGaitError, ValueError):
    """Input that cannot be used: missing file, wrong format, unknown name, NaN."""


class DegenerateDataError(InputError):
    """Data that is well formed but cannot give the measure asked for.

    Examples: fewer samples than a plane needs, zero variance (a robot standing
    still), no complete gait cycle.
    """


def unknown_name(kind: str, name: str, valid: list[str] | tuple[str, ...]) -> InputError:
    """An :class:`InputError` for an unknown name that lists the valid ones."""
    return InputError(f"unknown {kind} {name!r}; valid: {', '.join(map(str, valid))}")


class TrainingDiverged(PlanarGaitError):
    """NaN or Inf appeared in training (observations, losses, gradients or parameters).

    Training stops before the bad values reach a checkpoint; the run can be
    resumed from its last valid checkpoint with other settings.
    """


def run_script(main, *args) -> None:
    """Run a script's ``main(*args)`` as the command line runs a command: a :class:`PlanarGaitError`
    (bad input) becomes one line on stderr, naming the script, and exit code 2, with no traceback."""
    import sys
    from pathlib import Path

    try:
        main(*args)
    except PlanarGaitError as error:
        print(f"{Path(sys.argv[0]).stem}: error: {error}", file=sys.stderr)
        sys.exit(2)
