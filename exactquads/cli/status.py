"""The exit statuses of the command line (docs/cli.md has the same table)."""

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INVALID",
    "EXIT_OK",
    "EXIT_SIGNAL_BASE",
    "EXIT_STDOUT_CLOSED",
    "EXIT_SYSTEM",
]

#: The run did what it was asked.
EXIT_OK = 0
#: ``certify`` only: the quads are not a valid partial convex quadrangulation.
EXIT_INVALID = 1
#: Bad input or usage: arguments, input files, output paths (before any work).
EXIT_BAD_INPUT = 2
#: The system refused a read or write (disk full, read-only, permission, I/O
#: error), memory ran out, or a package exactquads needs cannot be imported.
EXIT_SYSTEM = 3
#: Ended by signal N: status 128 + N (SIGHUP 129, SIGINT 130, SIGTERM 143).
EXIT_SIGNAL_BASE = 128
#: Standard output was closed by its reader (``| head -1``): quiet, as Unix
#: tools killed by SIGPIPE (128 + 13).
EXIT_STDOUT_CLOSED = 141
