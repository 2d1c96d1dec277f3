"""Exceptions of herd: every error carries the file, the key and the rule broken (docs/cli.md)."""


class Error(Exception):
    """Base of every error herd raises on purpose: ``file``, ``key``, ``rule`` (empty when unknown) and
    ``kind`` ("input", "environment" or "internal")."""

    file: str = ""
    key: str = ""
    rule: str = ""
    kind: str = "input"


class InputError(Error, ValueError):
    """Bad input: an unreadable or invalid scenario, map, argument or value (the command line's exit 2)."""

    kind = "input"


class MapError(InputError):
    """A map file that cannot be used (docs/maps.md)."""


class EnvironmentError(Error, OSError):  # noqa: A001 - herd's name for it, as in C++
    """The environment failed: an output could not be written (the command line's exit 3)."""

    kind = "environment"


class InternalError(Error, RuntimeError):
    """A broken internal invariant, a bug in herd (the command line's exit 4): ``file`` is "SOURCE:LINE" of the
    check, ``key`` the condition that failed."""

    kind = "internal"
