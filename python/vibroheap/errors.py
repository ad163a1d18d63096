"""vibroheap's errors in Python: one class per exit code of the command line (docs/errors.md).

Every error carries ``exit_code``, the code ``vibroheap`` would have exited with, and its message
is the command line's (file:line, what was expected, valid names, a suggestion). An interruption
(Ctrl-C, SIGTERM) is Python's own ``KeyboardInterrupt``.
"""


class Error(RuntimeError):
    """Any vibroheap error; ``exit_code`` says which."""

    exit_code = 1


class StudyError(Error):
    """Exit 2: a bad study, parameter, key or command (the message lists every problem with its location)."""

    exit_code = 2


class PhysicsError(StudyError):
    """Exit 3: a valid study asking for something physically unsound (S >= μ, dt beyond stability)."""

    exit_code = 3


class RunError(Error):
    """Exit 4: the run or a fit failed (a solver that did not converge, non-finite values, a fit that is no result)."""

    exit_code = 4


class FileError(Error):
    """Exit 5: a file could not be read or written (missing, damaged, not vibroheap's)."""

    exit_code = 5


_BY_CODE = {2: StudyError, 3: PhysicsError, 4: RunError, 5: FileError}


def error_class(code):
    """The class of an exit code (the C++ core raises through it)."""
    return _BY_CODE.get(code, Error)
