"""One executor for every sweep: serial, local processes or a Dask cluster.

A sweep is a *kernel* (a module-level function taking 1-D parameter arrays of equal
length as keywords and returning a dict of 1-D result columns of that length) applied
to a list of points. :func:`run` cuts the points into chunks, each holding at least
:data:`TASK_SECONDS` of work by the kernel's cost per point, and runs them

* one after the other in this process (``executor=None``, the default);
* on ``N`` local processes (``executor=N``, an int);
* on any executor with ``submit(fn, *args) -> future`` (a
  :class:`concurrent.futures.Executor`, or a :class:`distributed.Client` for a Dask
  cluster: ``executor=Client("tcp://host:8786")``).

The chunks are the same whichever executor runs them, and every point's result depends
only on its own parameters, so every executor gives the serial result bit for bit.
A chunk whose kernel raises :class:`~suspension_ctrl.errors.SimulationError` is solved
again point by point; the points that fail are reported (``ok`` false, with the
message) and the sweep goes on.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, TextIO

import numpy as np

from suspension_ctrl.errors import ParameterError, SimulationError

#: Least work per task [s]: below it the cost of shipping a task outweighs its work.
TASK_SECONDS = 0.1
#: A progress bar appears only once a sweep has run this long [s].
PROGRESS_DELAY = 2.0

Kernel = Callable[..., Mapping[str, np.ndarray]]


@dataclass(frozen=True)
class SweepResult:
    """Results of a sweep, one entry per point in the order given.

    Attributes
    ----------
    columns : dict of str to ndarray
        The kernel's result columns, each of shape ``(n,)``; ``nan`` (floats) or ``-1``
        (integers) where the point failed.
    ok : ndarray of bool
        Whether each point was solved.
    messages : dict of int to str
        The error message of each failed point, by index.
    """

    columns: dict[str, np.ndarray]
    ok: np.ndarray
    messages: dict[int, str] = field(default_factory=dict)

    @property
    def status(self) -> np.ndarray:
        """``"ok"`` or ``"failed"`` for each point."""
        return np.where(self.ok, "ok", "failed")

    @property
    def message(self) -> np.ndarray:
        """The error message of each point (``""`` where it is ok)."""
        out = np.full(self.ok.shape, "", dtype=object)
        for i, text in self.messages.items():
            out[i] = text
        return out


def chunk_size(seconds_per_point: float) -> int:
    """Points per task so that a task holds at least :data:`TASK_SECONDS` of work."""
    if not seconds_per_point > 0:
        raise ParameterError(f"`seconds_per_point`: must be > 0, got {seconds_per_point!r}")
    return max(1, math.ceil(TASK_SECONDS / seconds_per_point))


def check_workers(workers: object) -> int:
    """The number of worker processes, validated (an int >= 1)."""
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ParameterError(f"`workers`: must be an integer >= 1, got {workers!r}")
    return int(workers)


def run(
    kernel: Kernel,
    points: Mapping[str, np.ndarray],
    *,
    seconds_per_point: float,
    executor: object = None,
    progress: bool | None = None,
    desc: str = "sweep",
    names: Sequence[str] = (),
    **fixed: Any,
) -> SweepResult:
    """Apply ``kernel`` to every point, in chunks, on ``executor``.

    Parameters
    ----------
    kernel : callable
        ``kernel(**chunk, **fixed) -> {name: column}``; a module-level function (it is
        sent to other processes by reference).
    points : mapping of str to array_like
        Parameter columns, 1-D, of equal length ``n``.
    seconds_per_point : float
        The kernel's typical cost per point [s], which sets the chunk size.
    executor : None, int or executor
        ``None``: serial, in this process. An int ``N``: ``N`` local processes. Any
        object with ``submit(fn, *args)`` returning futures (a
        :class:`concurrent.futures.Executor`, a :class:`distributed.Client`).
    progress : bool or None
        Progress bar (tqdm, on stderr): ``None`` shows it when stderr is a terminal and
        the sweep has run for :data:`PROGRESS_DELAY` s; ``True`` always (after the
        delay); ``False`` never.
    desc : str
        The progress bar's label.
    names : sequence of str
        Float columns the kernel returns, present (``nan``) even if every point fails.
    **fixed
        Keyword arguments passed unchanged to every call of ``kernel``.

    Returns
    -------
    SweepResult
        Columns in the order of ``points``, with each point's status.
    """
    cols = {k: np.atleast_1d(np.asarray(val)) for k, val in points.items()}
    sizes = {val.shape for val in cols.values()}
    if len(sizes) != 1 or len(next(iter(sizes))) != 1:
        raise ParameterError(f"`points`: 1-D columns of one length, got shapes {sorted(sizes)}")
    n = next(iter(sizes))[0]
    step = chunk_size(seconds_per_point)
    slices = [slice(i, min(i + step, n)) for i in range(0, n, step)]
    tasks = [{k: val[s] for k, val in cols.items()} for s in slices]
    bar = _progress_bar(n, desc, progress)
    try:
        parts = _execute(kernel, tasks, fixed, executor, bar)
    finally:
        if bar is not None:
            bar.close()
    res = _assemble(parts, slices, n)
    for k in names:
        res.columns.setdefault(k, np.full(n, np.nan))
    return res


def _execute(kernel: Kernel, tasks: list[dict], fixed: dict, executor: object,
             bar: Any) -> list[tuple[dict, np.ndarray, dict]]:
    def advance(k: int) -> None:
        if bar is not None:
            bar.update(k)

    if executor is None:
        parts = []
        for task in tasks:
            parts.append(solve_chunk(kernel, task, fixed))
            advance(len(next(iter(task.values()))))
        return parts
    own = None
    if isinstance(executor, (int, np.integer)) and not isinstance(executor, bool):
        from concurrent.futures import ProcessPoolExecutor

        own = executor = ProcessPoolExecutor(max_workers=min(check_workers(executor),
                                                             max(len(tasks), 1)))
    elif not callable(getattr(executor, "submit", None)):
        raise ParameterError(
            "`executor`: expected None, a number of processes or an object with "
            f"submit(fn, *args) (concurrent.futures, dask.distributed), got {executor!r}")
    try:
        futures = [executor.submit(solve_chunk, kernel, task, fixed) for task in tasks]
        parts = []
        for task, fut in zip(tasks, futures, strict=True):
            parts.append(fut.result())
            advance(len(next(iter(task.values()))))
        return parts
    finally:
        if own is not None:
            own.shutdown(cancel_futures=True)


def solve_chunk(kernel: Kernel, task: Mapping[str, np.ndarray],
                fixed: Mapping[str, Any]) -> tuple[dict, np.ndarray, dict]:
    """One task: the kernel on a chunk, or point by point if the chunk fails.

    Returns ``(columns, ok, messages)`` for the chunk (messages by index in the chunk).
    """
    from suspension_ctrl.blas import single_thread

    with single_thread():
        return _solve_chunk(kernel, task, fixed)


def _solve_chunk(kernel: Kernel, task: Mapping[str, np.ndarray],
                 fixed: Mapping[str, Any]) -> tuple[dict, np.ndarray, dict]:
    n = len(next(iter(task.values())))
    try:
        return _columns(kernel(**task, **fixed), n), np.ones(n, bool), {}
    except SimulationError as exc:
        if n == 1:
            return {}, np.zeros(1, bool), {0: str(exc)}
    pieces, ok, messages = [], np.zeros(n, bool), {}
    for i in range(n):
        one = {k: val[i:i + 1] for k, val in task.items()}
        try:
            pieces.append(_columns(kernel(**one, **fixed), 1))
            ok[i] = True
        except SimulationError as exc:
            pieces.append(None)
            messages[i] = str(exc)
    template = next((p for p in pieces if p is not None), None)
    if template is None:
        return {}, ok, messages
    out = {k: np.empty(n, dtype=val.dtype) for k, val in template.items()}
    for i, p in enumerate(pieces):
        for k, col in out.items():
            col[i] = p[k][0] if p is not None else _missing(col.dtype)
    return out, ok, messages


def _columns(result: Mapping[str, Any], n: int) -> dict[str, np.ndarray]:
    out = {}
    for k, val in result.items():
        arr = np.asarray(val)
        if arr.shape != (n,):
            raise ValueError(f"sweep kernel column {k!r} has shape {arr.shape}, expected ({n},)")
        out[k] = arr
    return out


def _missing(dtype: np.dtype) -> Any:
    if np.issubdtype(dtype, np.floating):
        return np.nan
    if np.issubdtype(dtype, np.integer):
        return -1
    if dtype.kind == "b":
        return False
    return None


def _assemble(parts: list[tuple[dict, np.ndarray, dict]], slices: list[slice],
              n: int) -> SweepResult:
    template = next((p[0] for p in parts if p[0]), {})
    columns = {k: np.empty(n, dtype=val.dtype) for k, val in template.items()}
    ok = np.zeros(n, bool)
    messages: dict[int, str] = {}
    for (cols, good, msgs), s in zip(parts, slices, strict=True):
        ok[s] = good
        for k, col in columns.items():
            if cols:
                col[s] = cols[k]
            else:
                col[s] = _missing(col.dtype)
        messages.update({s.start + i: text for i, text in msgs.items()})
    return SweepResult(columns, ok, messages)


def _progress_bar(total: int, desc: str, progress: bool | None,
                  stream: TextIO | None = None, delay: float = PROGRESS_DELAY) -> Any:
    """A tqdm bar on ``stream`` (stderr), or ``None`` when it is not to be shown."""
    stream = sys.stderr if stream is None else stream
    if progress is False:
        return None
    if progress is None:
        isatty = getattr(stream, "isatty", None)
        if not (callable(isatty) and isatty()) or os.environ.get("TERM") == "dumb":
            return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="point", file=stream, delay=delay,
                dynamic_ncols=True)
