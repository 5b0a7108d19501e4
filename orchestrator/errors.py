"""Errors a user can act on: each names the file, the place and the fix."""

from typing import Any


class UserError(Exception):
    """A problem in the user's input; the CLI prints it on one line and exits with 2."""

    def __init__(self, path: Any, line: int, where: str, message: str) -> None:
        self.path, self.line, self.where, self.message = path, line, where, message
        super().__init__(self.text())

    def __reduce__(self) -> tuple[Any, ...]:  # picklable, so that a worker process can hand it back
        return UserError, (self.path, self.line, self.where, self.message)

    def text(self) -> str:
        """One line: control characters from the input (a key with a newline...) are shown escaped."""
        place = str(self.path) if self.path else "<input>"
        if self.line:
            place += ":%d" % self.line
        text = "%s: %s: %s" % (place, self.where, self.message) if self.where else "%s: %s" % (place, self.message)
        return one_line(text)


def one_line(text: object) -> str:
    """text with its control characters escaped (\\n, \\x1e), so that it prints as one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


class RunError(Exception):
    """A run that stopped part-way (an FMU failed, a signal became NaN or Inf, the disk filled). From the Python
    API's simulate(), `result` holds what was recorded (an orchestrator.Result), else None."""

    result: Any = None


class Interrupted(RunError):
    """A run stopped at a step boundary by SIGINT or SIGTERM; the CLI exits with 128 + the signal number."""

    def __init__(self, message: str, signum: int, complete: bool = False) -> None:
        super().__init__(message)
        self.signum = signum
        self.complete = complete  # the signal came after the last step: every row recorded

    def __reduce__(self) -> tuple[Any, ...]:
        return Interrupted, (str(self), self.signum, self.complete)
