"""The package's exception hierarchy: one base type, so callers catch one thing."""

__all__ = ["ExactQuadsError", "InputError", "CertificationError", "PerformanceWarning"]


class ExactQuadsError(Exception):
    """Base class of every error exactquads raises on purpose."""


class InputError(ExactQuadsError, ValueError):
    """Bad input: the message names what is wrong and where (line, index, column)."""


class CertificationError(ExactQuadsError):
    """A result that should be valid failed its independent exact check."""


class PerformanceWarning(UserWarning):
    """A result is right but came from a slow fallback (the message says which and why)."""
