"""Exceptions raised by piezobeam.

Every error a user can cause by bad input is a :class:`PiezobeamError`; the command
line prints its message (never a traceback) and exits with status 2.
"""


class PiezobeamError(Exception):
    """Base class of all errors caused by input (files, options, parameters)."""


class ConfigError(PiezobeamError):
    """A system description is invalid.

    The message names the file (if any) and the offending field, for example
    ``beam.toml: patches[1].start: patch ends at 0.45 m, beyond the beam (0.4 m)``.
    """

    def __init__(self, field: str, problem: str, source: str | None = None):
        self.field = field
        self.problem = problem
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{field}: {problem}")


class ParameterError(ConfigError, ValueError):
    """A value passed to a function is invalid; the message names the field.

    A :class:`ConfigError` (so the command line reports it as bad input, status 2) that is
    also a :class:`ValueError`, so that code written against the builtin still catches it.
    """


class UnitError(PiezobeamError, ValueError):
    """A quantity or unit text cannot be read (``'400 mm'``, ``'mm/s'``).

    The caller that knows the field or file adds it (``DataError``, ``ConfigError``); a
    :class:`ValueError` too, so that code written against the builtin still catches it.
    """


class DataError(PiezobeamError):
    """A measurement file is invalid; the message names the file and line."""


class SolverError(PiezobeamError):
    """A numerical procedure failed in a way the user must know about (divergence, no convergence)."""
