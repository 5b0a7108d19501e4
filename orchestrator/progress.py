"""Progress bars of the Python API (rich: in a terminal and in a notebook alike), on stderr, off with
``progress=False``: simulated time for a run, cases done for a study. Only where someone watches: when stderr is
a terminal or the code runs in a notebook; into a pipe or a log file they print nothing.

A study's engine reports each case through `case_hook` (a context variable the API sets), so that sweeps, power
matrices and optimizations share one bar without passing it through their layers.
"""

from __future__ import annotations

import contextvars
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

#: (cases done, cases in all), called by the study engine as each case finishes; None: no bar
case_hook: contextvars.ContextVar[Callable[[int, int], None] | None] = contextvars.ContextVar(
    "wec_fmu_case_hook", default=None
)


def _bar(description: str, total: float, unit: str):
    """(a rich bar on stderr with one task, the task), or None where nobody watches: stderr is no terminal and this
    is no notebook (rich's own test)."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    console = Console(stderr=True)
    if not (console.is_terminal or console.is_jupyter):
        return None
    bar = Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed:.6g}/{task.total:.6g} %s" % unit),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=console,
        transient=False,
    )
    return bar, bar.add_task(description, total=total)


@contextmanager
def run_bar(progress: Any, description: str, start: float, stop: float) -> Iterator[Any]:
    """The runner's progress callback for `progress`: a bar of the simulated time [s] when True, the callable itself
    when one is given, None when False or None."""
    shown = _bar(description, stop - start, "s") if progress is True else None
    if shown is None:
        yield progress if callable(progress) else None
        return
    bar, task = shown

    def update(t: float, t_start: float, t_stop: float, wall: float) -> None:
        bar.update(task, completed=t - t_start)

    with bar:
        yield update
        bar.update(task, completed=stop - start)


@contextmanager
def case_bar(progress: bool, description: str) -> Iterator[None]:
    """A bar of the cases a study runs inside the block, when progress is True."""
    shown = _bar(description, 1, "cases") if progress else None
    if shown is None:
        yield
        return
    bar, task = shown

    def update(done: int, total: int) -> None:
        bar.update(task, completed=done, total=total)

    token = case_hook.set(update)
    try:
        with bar:
            yield
    finally:
        case_hook.reset(token)
