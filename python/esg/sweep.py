"""Sweeps of esg over many configurations and designs, split into chunks and run on Dask.

``esg.sweep.max_speed``, ``verify``, ``safety_map`` and ``path_speed_limits`` take the arguments of
their in-process counterparts (:func:`esg.max_speed`, ...) plus the work to sweep over — configurations
(N, n), a list of designs, boxes — and ``client``, ``chunk_size``, ``retries``, ``progress``. The work
is cut into chunks of rows; each chunk is one Dask task that calls esg's GIL-releasing functions on its
rows. The values of a row do not depend on the chunk it is in, nor on the worker that ran it, so a sweep
is bit-identical whatever the chunk size and the number of workers (tested).

Where it runs:

* ``client=None``: on this machine with no cluster to start — Dask's threaded scheduler, one thread per
  core. esg releases the GIL while it computes, so threads use every core without the cost of processes
  (no pickling, no start-up); on one machine this is as fast as a local cluster.
* ``client=`` a :class:`dask.distributed.Client` (``LocalCluster`` or a real cluster), or a scheduler
  address such as ``"tcp://10.0.0.1:8786"``: the chunks are submitted to that cluster with
  ``retries=retries``. A worker lost mid-sweep is recovered by Dask: its tasks are run again on the
  other workers, and the result is complete and equal. The robot is sent once to every worker
  (``Client.scatter``); it pickles as its URDF text, chain options and URDF directory.

Dimensions. The results are numpy arrays in a :class:`SweepResult`, whose ``dims`` names the axes of
every array, e.g. ``speed``: ("configuration", "design", "direction", "hypothesis", "sense"), and whose
``coords`` holds the labels of each axis (the directions, the designs, the hypothesis and sense names).
xarray is not a dependency: the arrays are plain numpy, a few named axes are all a sweep needs, and a
dependency of a dependency (pandas) would be a high price for a label lookup; ``SweepResult.sel`` picks
by label, and ``SweepResult.to_xarray()`` builds an ``xarray.Dataset`` when xarray is installed.

Failure. A configuration esg refuses (NaN, a joint position beyond the supported range, ...) fails
alone: its rows are NaN, the other rows of its chunk and every other chunk are kept, and the sweep
raises :class:`SweepError`, which names the failed configurations (global row indices) with esg's
message and carries the partial result (``error.result``, with ``failed`` marking the rows). A chunk
that fails as a whole (an exception outside esg, a worker lost more often than Dask allows) marks all of
its rows failed. A sweep never returns a partial result as if complete: a returned result has
``failed.any() == False``.

Progress. ``progress=True`` shows Dask's progress bar (``dask.diagnostics.ProgressBar`` locally,
a text bar over ``distributed.as_completed`` on a cluster); ``None`` (default) shows it when the sweep has 20 chunks or more.

Requires ``dask`` (``pip install esg[dask]``); ``import esg`` does not.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _esg

__all__ = [
    "ChunkError",
    "SweepError",
    "SweepResult",
    "max_speed",
    "path_speed_limits",
    "safety_map",
    "verify",
]

_SPRINGS = ("energy", "stiffness", "phi_max")
_SENSES = ("weak", "strong")
#: Chunks from which the progress bar is shown by default.
_PROGRESS_FROM = 20


@dataclass
class ChunkError:
    """The failures of one chunk: ``rows`` are the global indices (into the swept axis) of its rows,
    ``failed`` the (row, message) pairs of the rows that failed."""

    chunk: int
    rows: range
    failed: List[Tuple[int, str]]


@dataclass
class SweepResult:
    """The arrays of a sweep. ``data``: name → numpy array; ``dims``: name → the names of its axes;
    ``coords``: axis name → labels (directions, designs, hypothesis and sense names, ...);
    ``failed``: boolean mask over the swept axis (all False in a returned result); ``extra``: results
    that are not arrays (the Safety Maps of :func:`safety_map`). Arrays are also attributes
    (``result.speed``) and items (``result["speed"]``)."""

    kind: str
    data: Dict[str, np.ndarray]
    dims: Dict[str, Tuple[str, ...]]
    coords: Dict[str, Any]
    failed: np.ndarray
    extra: Dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def __getattr__(self, name: str) -> Any:
        data = self.__dict__.get("data")
        if data is not None and name in data:
            return data[name]
        extra = self.__dict__.get("extra")
        if extra is not None and name in extra:
            return extra[name]
        raise AttributeError(name)

    @property
    def complete(self) -> bool:
        """Whether every row was computed."""
        return not bool(np.any(self.failed))

    def sel(self, name: str, **labels: Any) -> np.ndarray:
        """``data[name]`` with the axes given as ``axis=label`` picked out, e.g.
        ``sel("speed", hypothesis="h2c", sense="weak")`` → (configuration, design, direction).
        Labels are looked up in ``coords`` (strings), or given as integer positions."""
        array = self.data[name]
        index: List[Any] = [slice(None)] * array.ndim
        for axis, label in labels.items():
            position = self.dims[name].index(axis)
            if isinstance(label, str):
                label = list(self.coords[axis]).index(label)
            index[position] = label
        return array[tuple(index)]

    def to_dict(self) -> Dict[str, np.ndarray]:
        """Flat name → array mapping for ``np.savez``: the arrays, ``failed``, and the string and
        numeric coordinates as ``coord_<axis>`` (designs as their ``repr``)."""
        out = dict(self.data)
        out["failed"] = self.failed
        for axis, labels in self.coords.items():
            if axis == "design":
                out["coord_design"] = np.array([repr(d) for d in labels])
            else:
                out[f"coord_{axis}"] = np.asarray(labels)
        return out

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` of the arrays (needs xarray, which esg does not depend on)."""
        import xarray as xr

        coords = {}
        for axis, labels in self.coords.items():
            values = np.asarray([repr(d) for d in labels]) if axis == "design" else np.asarray(labels)
            if values.ndim == 1:
                coords[axis] = values
        variables = {name: (self.dims[name], array) for name, array in self.data.items()}
        return xr.Dataset(variables, coords=coords)

    def __repr__(self) -> str:
        arrays = ", ".join(f"{name}{tuple(self.dims[name])}={array.shape}" for name, array in self.data.items())
        return f"SweepResult({self.kind}: {arrays}; failed {int(np.sum(self.failed))})"


class SweepError(Exception):
    """Some rows of a sweep failed. ``result``: the partial :class:`SweepResult` (failed rows NaN and
    marked in ``result.failed``); ``errors``: one :class:`ChunkError` per chunk with failures;
    ``failed_rows``: the sorted global indices of the failed rows."""

    def __init__(self, kind: str, axis: str, result: SweepResult, errors: List[ChunkError]):
        self.result = result
        self.errors = errors
        self.failed_rows = sorted(row for e in errors for row, _ in e.failed)
        by_message: Dict[str, List[int]] = {}
        for e in errors:
            for row, message in e.failed:
                by_message.setdefault(message, []).append(row)
        total = result.failed.size
        lines = [
            f"esg.sweep.{kind}: {len(self.failed_rows)} of {total} {axis}s failed, in {len(errors)} chunk(s);"
            " the others are in error.result (failed rows NaN, marked in error.result.failed)"
        ]
        for message, rows in by_message.items():
            rows = sorted(rows)
            shown = ", ".join(map(str, rows[:20])) + (f", ... ({len(rows)} in all)" if len(rows) > 20 else "")
            lines.append(f"  {axis} {shown}: {message}")
        super().__init__("\n".join(lines))


# --- arguments --------------------------------------------------------------------------------------


def _names(value: Union[str, Sequence[str]], universe: Sequence[str], what: str, all_word: str) -> List[str]:
    """A name, ``all_word`` (all of ``universe``), a comma-separated list or a sequence of names."""
    if isinstance(value, str):
        if value.strip().lower() == all_word:
            return list(universe)
        items = [v.strip().lower() for v in value.split(",")]
    else:
        items = [str(v).strip().lower() for v in value]
    for item in items:
        if item not in universe:
            raise _esg.EsgError(f"unknown {what} '{item}' (expected one of {', '.join(universe)} or '{all_word}')")
    if not items:
        raise ValueError(f"no {what} given")
    return items


def _hypotheses(value: Union[str, Sequence[str]]) -> List[str]:
    return _names(value, _esg.HYPOTHESES, "hypothesis", "all")


def _senses(value: Union[str, Sequence[str]]) -> List[str]:
    return _names(value, _SENSES, "sense", "both")


def _defined(hypothesis: str, sense: str) -> bool:
    """Whether esg defines the hypothesis in the sense (H2c-simple only in the strong sense)."""
    return not (hypothesis == "h2c-simple" and sense == "weak")


def _configurations(robot: "_esg.Robot", q: Any, name: str = "q") -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != robot.dof:
        raise ValueError(f"{name} must be a 2-D array of shape (N, {robot.dof}), one configuration per row, got shape {q.shape}")
    return np.ascontiguousarray(q)


def _directions(directions: Any, dim: int) -> np.ndarray:
    if isinstance(directions, (int, np.integer)) and not isinstance(directions, bool):
        return _esg.directions(dim, directions)
    u = np.asarray(directions, dtype=np.float64)
    if u.ndim == 1 and u.shape[0] == dim:
        u = u[None, :]
    if u.ndim != 2 or u.shape[1] != dim:
        raise ValueError(f"directions must be an int or an array of shape (D, {dim}), got shape {u.shape}")
    return np.ascontiguousarray(u)


def _designs(designs: Optional[Sequence[Dict[str, Any]]], base: Dict[str, Any]) -> List[Dict[str, Any]]:
    """The designs as complete keyword sets: each design overrides the base keywords; naming any spring
    keyword (energy, stiffness, phi_max) replaces the base springs as a whole."""
    if designs is None:
        return [{k: v for k, v in base.items() if v is not None}]
    if isinstance(designs, dict):
        raise TypeError("designs must be a list of dicts (one per design), not a dict")
    out = []
    for i, design in enumerate(designs):
        unknown = set(design) - set(base)
        if unknown:
            raise ValueError(f"design {i}: unknown key(s) {sorted(unknown)} (expected some of {sorted(base)})")
        merged = dict(base)
        if any(k in design for k in _SPRINGS):
            for k in _SPRINGS:
                if k in merged:
                    merged[k] = None
        merged.update(design)
        out.append({k: v for k, v in merged.items() if v is not None})
    if not out:
        raise ValueError("designs is empty")
    return out


def _chunks(count: int, chunk_size: int) -> List[range]:
    return [range(start, min(start + chunk_size, count)) for start in range(0, count, chunk_size)]


def _chunk_size(chunk_size: Optional[int], count: int, client: Any) -> int:
    if chunk_size is not None:
        chunk_size = int(chunk_size)
        if chunk_size < 1:
            raise ValueError(f"chunk_size must be at least 1, got {chunk_size}")
        return chunk_size
    if client is None:
        threads = os.cpu_count() or 1
    else:
        threads = max(1, sum(client.nthreads().values()))
    # About 8 chunks per thread: load balance and a useful progress bar, overhead still negligible.
    return max(1, math.ceil(count / (8 * threads)))


# --- running the chunks -------------------------------------------------------------------------------


def _bar(done: int, total: int) -> None:
    width = 40
    filled = width * done // total
    sys.stderr.write(f"\r[{'#' * filled}{' ' * (width - filled)}] {100 * done // total:3d}% ({done}/{total} chunks)")
    sys.stderr.flush()


def _guarded(function: Callable[..., Any], *args: Any) -> Tuple[bool, Any]:
    """Runs a chunk; an exception becomes (False, message) so one chunk cannot lose the others."""
    try:
        return True, function(*args)
    except Exception as error:  # noqa: BLE001 - reported per chunk
        return False, f"{type(error).__name__}: {error}"


@contextlib.contextmanager
def _connected(client: Any):
    """The client to use: None (local threads), a Client, or a scheduler address (connected here and
    closed afterwards)."""
    if isinstance(client, str):
        from distributed import Client

        with Client(client) as connected:
            yield connected
    else:
        yield client


def _run(
    function: Callable[..., Any],
    shared: Tuple[Any, ...],
    per_chunk: List[Tuple[Any, ...]],
    client: Any,
    retries: int,
    progress: Optional[bool],
) -> List[Tuple[bool, Any]]:
    """Runs ``function(*shared, *per_chunk[i])`` for every chunk, returns (ok, value or message) per
    chunk in chunk order."""
    show = len(per_chunk) >= _PROGRESS_FROM if progress is None else bool(progress)
    if client is None:
        import dask

        tasks = [dask.delayed(_guarded, pure=False)(function, *shared, *args) for args in per_chunk]
        bar: Any = contextlib.nullcontext()
        if show:
            from dask.diagnostics import ProgressBar

            bar = ProgressBar()
        with bar:
            return list(dask.compute(*tasks, scheduler="threads", num_workers=os.cpu_count() or 1))

    from distributed import as_completed

    # Sent once per worker, not once per chunk.
    shared_futures = [client.scatter(value, broadcast=True, hash=False) if isinstance(value, _esg.Robot) else value for value in shared]
    futures = [client.submit(function, *shared_futures, *args, retries=retries, pure=False) for args in per_chunk]
    position = {future.key: i for i, future in enumerate(futures)}
    results: List[Tuple[bool, Any]] = [(False, "not run")] * len(futures)
    try:
        # Each chunk's values are fetched as soon as it finishes, while the other chunks still run:
        # the transfers overlap the computation (fetching every result after the last chunk, one
        # round trip each, left both workers idle meanwhile). distributed.progress(futures) hung here
        # (distributed 2026.11, a blocking TextProgressBar in a synchronous client); the bar is drawn
        # over the same as_completed.
        # The client's own loop: as_completed would otherwise take the default client's, which is
        # another one when a scheduler address was connected beside an existing client.
        completed = as_completed(futures, loop=client.loop, with_results=True, raise_errors=False)
        for done, (future, value) in enumerate(completed, 1):
            if future.status == "finished":
                results[position[future.key]] = (True, value)
            else:
                error = future.exception()
                results[position[future.key]] = (False, f"{type(error).__name__}: {error}")
            if show:
                _bar(done, len(futures))
        if show:
            sys.stderr.write("\n")
        return results
    finally:
        for future in futures:
            future.release()


def _assemble(
    kind: str,
    axis: str,
    count: int,
    chunks: List[range],
    outcomes: List[Tuple[bool, Any]],
    data: Dict[str, np.ndarray],
    dims: Dict[str, Tuple[str, ...]],
    coords: Dict[str, Any],
    place: Callable[[range, Any], List[Tuple[int, str]]],
) -> SweepResult:
    """Places every chunk's values (``place`` writes them into ``data`` and returns the rows that
    failed), and raises :class:`SweepError` if any row failed."""
    failed = np.zeros(count, dtype=bool)
    errors: List[ChunkError] = []
    for index, (rows, (ok, value)) in enumerate(zip(chunks, outcomes)):
        bad = place(rows, value) if ok else [(row, f"the chunk failed: {value}") for row in rows]
        if bad:
            errors.append(ChunkError(index, rows, bad))
            failed[[row for row, _ in bad]] = True
    result = SweepResult(kind, data, dims, coords, failed)
    if errors:
        for name, array in data.items():
            if array.dtype.kind == "f":
                array[failed] = np.nan
        raise SweepError(kind, axis, result, errors)
    return result


def _row_error(error: Exception) -> str:
    return f"{type(error).__name__}: {error}"


# --- max_speed ----------------------------------------------------------------------------------------


def _max_speed_chunk(
    robot: "_esg.Robot",
    directions: np.ndarray,
    pairs: List[Tuple[int, int, str, str]],
    designs: List[Dict[str, Any]],
    axes: str,
    method: str,
    q: np.ndarray,
    start: int,
) -> Tuple[np.ndarray, List[Tuple[int, str]]]:
    """(rows, designs, directions, hypotheses, senses) speeds of the chunk's configurations, NaN where a
    hypothesis is not defined in a sense and on failed rows; and the failed (global row, message)."""
    hypotheses = 1 + max(p[0] for p in pairs)
    senses = 1 + max(p[1] for p in pairs)
    out = np.full((q.shape[0], len(designs), directions.shape[0], hypotheses, senses), np.nan)
    failed = []
    try:
        # The whole chunk in one batched, GIL-releasing call per design and set.
        for g, design in enumerate(designs):
            for h, s, hypothesis, sense in pairs:
                out[:, g, :, h, s] = _esg.max_speed(
                    robot, q, directions, hypothesis=hypothesis, sense=sense, axes=axes, method=method, **design
                )
        return out, failed
    except (_esg.EsgError, ValueError, TypeError):
        pass
    # Some row is refused: row by row, to name every bad row and keep the others.
    out[:] = np.nan
    for i in range(q.shape[0]):
        try:
            for g, design in enumerate(designs):
                for h, s, hypothesis, sense in pairs:
                    out[i, g, :, h, s] = _esg.max_speed(
                        robot, q[i], directions, hypothesis=hypothesis, sense=sense, axes=axes, method=method, **design
                    )
        except (_esg.EsgError, ValueError, TypeError) as error:
            out[i] = np.nan
            failed.append((start + i, _row_error(error)))
    return out, failed


def max_speed(
    robot: "_esg.Robot",
    q: Any,
    directions: Any,
    hypothesis: Union[str, Sequence[str]] = "h2c",
    sense: Union[str, Sequence[str]] = "weak",
    motor_velocity: Any = None,
    energy: Any = None,
    stiffness: Any = None,
    phi_max: Any = None,
    axes: str = "xyz",
    method: str = "geometric",
    *,
    designs: Optional[Sequence[Dict[str, Any]]] = None,
    client: Any = None,
    chunk_size: Optional[int] = None,
    retries: int = 2,
    progress: Optional[bool] = None,
) -> SweepResult:
    """:func:`esg.max_speed` over N configurations and G designs.

    q: (N, n). directions: (D, d) or an int D (esg's D evenly spread directions), as esg.max_speed.
    hypothesis: a name, "all", a comma-separated list or a sequence of names; sense: "weak",
    "strong", "both" or a sequence. designs: a list of dicts of keyword arguments of esg.max_speed
    (``energy``, ``stiffness`` + ``phi_max``, ``motor_velocity``), each overriding the keywords given
    here (a design naming a spring keyword replaces the springs as a whole); None: one design, the
    keywords given here.

    Returns a :class:`SweepResult` with ``speed`` of dims ("configuration", "design", "direction",
    "hypothesis", "sense") — NaN for H2c-simple in the weak sense, which esg does not define — and
    ``coords`` "direction" (D, d), "design" (the G keyword dicts), "hypothesis", "sense".
    ``speed[i, g, :, h, s]`` is ``esg.max_speed(robot, q[i], directions, hypotheses[h], senses[s],
    axes=axes, method=method, **designs[g])`` bit for bit. Raises :class:`SweepError` if a
    configuration fails (see the module docs).
    """
    q = _configurations(robot, q)
    hypotheses = _hypotheses(hypothesis)
    senses = _senses(sense)
    u = _directions(directions, len(axes))
    base = {"motor_velocity": motor_velocity, "energy": energy, "stiffness": stiffness, "phi_max": phi_max}
    design_list = _designs(designs, base)
    pairs = [(h, s, hn, sn) for h, hn in enumerate(hypotheses) for s, sn in enumerate(senses) if _defined(hn, sn)]
    if not pairs:
        raise _esg.EsgError("no requested hypothesis is defined in the requested sense(s)")
    count = q.shape[0]
    with _connected(client) as connected:
        chunks = _chunks(count, _chunk_size(chunk_size, count, connected))
        outcomes = _run(
            _max_speed_chunk,
            (robot, u, pairs, design_list, axes, method),
            [(q[rows.start : rows.stop], rows.start) for rows in chunks],
            connected,
            retries,
            progress,
        )
    speed = np.full((count, len(design_list), u.shape[0], len(hypotheses), len(senses)), np.nan)

    def place(rows: range, value: Any) -> List[Tuple[int, str]]:
        values, failed = value
        speed[rows.start : rows.stop] = values
        return failed

    dims = {"speed": ("configuration", "design", "direction", "hypothesis", "sense")}
    coords = {"direction": u, "design": design_list, "hypothesis": hypotheses, "sense": senses}
    return _assemble("max_speed", "configuration", count, chunks, outcomes, {"speed": speed}, dims, coords, place)


# --- verify -------------------------------------------------------------------------------------------


def _verify_chunk(
    robot: "_esg.Robot",
    directions: np.ndarray,
    hypotheses: List[str],
    senses: List[str],
    designs: List[Dict[str, Any]],
    settings: Dict[str, Any],
    q: np.ndarray,
    start: int,
) -> Tuple[Dict[str, np.ndarray], List[Tuple[int, str]]]:
    rows, G, D, H, S = q.shape[0], len(designs), directions.shape[0], len(hypotheses), len(senses)
    out = {
        "oc_speed": np.full((rows, G, D, S), np.nan),
        "final_time": np.full((rows, G, D, S), np.nan),
        "iterations": np.full((rows, G, D, S), -1, dtype=np.int64),
        "status": np.full((rows, G, D, S), "", dtype="<U20"),
        "hypothesis_speed": np.full((rows, G, D, H, S), np.nan),
        "mape": np.full((rows, G, H, S), np.nan),
    }
    failed = []
    for i in range(rows):
        try:
            for g, design in enumerate(designs):
                result = _esg.verify(
                    robot, q[i], directions, sense=",".join(senses) if len(senses) == 1 else "both",
                    hypothesis=",".join(hypotheses), **settings, **design
                )
                for s, sense in enumerate(senses):
                    for k, solve in enumerate(result["solves"][sense]):
                        out["status"][i, g, k, s] = solve["status"]
                        out["iterations"][i, g, k, s] = solve["iterations"]
                        if solve["speed"] is not None:
                            out["oc_speed"][i, g, k, s] = solve["speed"]
                        if solve["final_time"] is not None:
                            out["final_time"][i, g, k, s] = solve["final_time"]
                    for h, name in enumerate(hypotheses):
                        if name in result["speeds"][sense]:
                            out["hypothesis_speed"][i, g, :, h, s] = result["speeds"][sense][name]
                            percent = result["mape"][sense][name]["percent"]
                            if percent is not None:
                                out["mape"][i, g, h, s] = percent
        except (_esg.EsgError, ValueError, TypeError) as error:
            for array in out.values():
                if array.dtype.kind == "f":
                    array[i] = np.nan
            failed.append((start + i, _row_error(error)))
    return out, failed


def verify(
    robot: "_esg.Robot",
    q: Any,
    directions: Any,
    *,
    stiffness: Any = None,
    phi_max: Any = None,
    sense: Union[str, Sequence[str]] = "both",
    hypothesis: Union[str, Sequence[str]] = "all",
    motor_velocity: Any = None,
    axes: str = "xyz",
    intervals: int = 40,
    substeps: Optional[int] = None,
    regularization: float = 0.1,
    time_weight: float = 1e-3,
    max_time: float = 3.0,
    max_iterations: int = 1000,
    cold_starts: bool = False,
    check_points: str = "intervals",
    designs: Optional[Sequence[Dict[str, Any]]] = None,
    client: Any = None,
    chunk_size: Optional[int] = 1,
    retries: int = 2,
    progress: Optional[bool] = None,
) -> SweepResult:
    """:func:`esg.verify` (optimal control) at N configurations and G designs (dicts of ``stiffness``,
    ``phi_max``, ``motor_velocity``). q: (N, n); the other arguments as esg.verify. One configuration
    per chunk by default (a solve takes from milliseconds to seconds).

    Returns a :class:`SweepResult` with ``oc_speed``, ``final_time`` (NaN unless converged),
    ``iterations`` (int) and ``status`` (str) of dims ("configuration", "design", "direction",
    "sense"); ``hypothesis_speed`` ("configuration", "design", "direction", "hypothesis", "sense");
    ``mape`` ("configuration", "design", "hypothesis", "sense") in percent. The solves' trajectories
    are not kept (call esg.verify for those)."""
    q = _configurations(robot, q)
    hypotheses = _hypotheses(hypothesis)
    senses = _senses(sense)
    u = _directions(directions, len(axes))
    base = {"stiffness": stiffness, "phi_max": phi_max, "motor_velocity": motor_velocity}
    design_list = _designs(designs, base)
    settings = {
        "axes": axes,
        "intervals": intervals,
        "substeps": substeps,
        "regularization": regularization,
        "time_weight": time_weight,
        "max_time": max_time,
        "max_iterations": max_iterations,
        "cold_starts": cold_starts,
        "check_points": check_points,
    }
    count = q.shape[0]
    with _connected(client) as connected:
        chunks = _chunks(count, _chunk_size(chunk_size, count, connected))
        outcomes = _run(
            _verify_chunk,
            (robot, u, hypotheses, senses, design_list, settings),
            [(q[rows.start : rows.stop], rows.start) for rows in chunks],
            connected,
            retries,
            progress,
        )
    G, D, H, S = len(design_list), u.shape[0], len(hypotheses), len(senses)
    data = {
        "oc_speed": np.full((count, G, D, S), np.nan),
        "final_time": np.full((count, G, D, S), np.nan),
        "iterations": np.full((count, G, D, S), -1, dtype=np.int64),
        "status": np.full((count, G, D, S), "", dtype="<U20"),
        "hypothesis_speed": np.full((count, G, D, H, S), np.nan),
        "mape": np.full((count, G, H, S), np.nan),
    }

    def place(rows: range, value: Any) -> List[Tuple[int, str]]:
        values, failed = value
        for name, array in values.items():
            data[name][rows.start : rows.stop] = array
        return failed

    per_direction = ("configuration", "design", "direction", "sense")
    dims = {
        "oc_speed": per_direction,
        "final_time": per_direction,
        "iterations": per_direction,
        "status": per_direction,
        "hypothesis_speed": ("configuration", "design", "direction", "hypothesis", "sense"),
        "mape": ("configuration", "design", "hypothesis", "sense"),
    }
    coords = {"direction": u, "design": design_list, "hypothesis": hypotheses, "sense": senses}
    return _assemble("verify", "configuration", count, chunks, outcomes, data, dims, coords, place)


# --- path_speed_limits --------------------------------------------------------------------------------


def _path_chunk(
    robot: "_esg.Robot",
    hypotheses: List[str],
    senses: List[str],
    designs: List[Dict[str, Any]],
    axes: str,
    path: np.ndarray,
    start: int,
    halo: Tuple[int, int],
) -> Tuple[Dict[str, np.ndarray], List[Tuple[int, str]]]:
    """The waypoints of ``path[halo[0] : len - halo[1]]`` (the halo rows, the neighbours the central
    differences need, are computed and dropped)."""
    lo, hi = halo[0], path.shape[0] - halo[1]
    rows, G, H, S = hi - lo, len(designs), len(hypotheses), len(senses)
    out = {
        "tangent": np.full((rows, len(axes)), np.nan),
        "speed": np.full((rows, G, H, S), np.nan),
        "status": np.full((rows, G), "", dtype="<U40"),
    }
    try:
        for g, design in enumerate(designs):
            result = _esg.path_speed_limits(
                robot, path, hypothesis=",".join(hypotheses), sense=",".join(senses) if len(senses) == 1 else "both",
                axes=axes, **design
            )
            out["tangent"][:] = result["tangent"][lo:hi]
            out["status"][:, g] = result["status"][lo:hi]
            for s, sense in enumerate(senses):
                for h, name in enumerate(hypotheses):
                    if name in result["speeds"][sense]:
                        out["speed"][:, g, h, s] = result["speeds"][sense][name][lo:hi]
        return out, []
    except (_esg.EsgError, ValueError, TypeError) as error:
        # Name the waypoints esg refuses; the others of the chunk are not computed (their tangents need
        # their neighbours, and esg evaluates a path as a whole).
        bad = {}
        for k in range(path.shape[0]):
            try:
                robot.fk(path[k])
            except (_esg.EsgError, ValueError) as row_error:
                bad[k] = _row_error(row_error)
        failed = []
        for k in range(lo, hi):
            if k in bad:
                failed.append((start + k - lo, bad[k]))
            elif bad:
                neighbours = ", ".join(str(start + j - lo) for j in sorted(bad))
                failed.append((start + k - lo, f"not computed: waypoint(s) {neighbours} of its chunk are invalid"))
            else:
                failed.append((start + k - lo, _row_error(error)))
        return out, failed


def path_speed_limits(
    robot: "_esg.Robot",
    path: Any,
    hypothesis: Union[str, Sequence[str]] = "all",
    sense: Union[str, Sequence[str]] = "both",
    motor_velocity: Any = None,
    energy: Any = None,
    stiffness: Any = None,
    phi_max: Any = None,
    axes: str = "xyz",
    *,
    designs: Optional[Sequence[Dict[str, Any]]] = None,
    client: Any = None,
    chunk_size: Optional[int] = None,
    retries: int = 2,
    progress: Optional[bool] = None,
) -> SweepResult:
    """:func:`esg.path_speed_limits` along a long path (N, n), cut into chunks of waypoints (each with
    one neighbour on either side, so the central-difference tangents are those of the whole path), for
    G designs (dicts of ``energy`` / ``stiffness`` + ``phi_max``, ``motor_velocity``).

    Returns a :class:`SweepResult` with ``tangent`` ("waypoint", "axis"), ``speed`` ("waypoint",
    "design", "hypothesis", "sense") (NaN where the waypoint is stationary or the hypothesis is not
    defined in the sense) and ``status`` ("waypoint", "design") ("ok", or esg's reason)."""
    path = _configurations(robot, path, "path")
    hypotheses = _hypotheses(hypothesis)
    senses = _senses(sense)
    base = {"motor_velocity": motor_velocity, "energy": energy, "stiffness": stiffness, "phi_max": phi_max}
    design_list = _designs(designs, base)
    count = path.shape[0]
    with _connected(client) as connected:
        chunks = _chunks(count, _chunk_size(chunk_size, count, connected))
        per_chunk = []
        for rows in chunks:
            lo, hi = max(rows.start - 1, 0), min(rows.stop + 1, count)
            per_chunk.append((path[lo:hi], rows.start, (rows.start - lo, hi - rows.stop)))
        outcomes = _run(_path_chunk, (robot, hypotheses, senses, design_list, axes), per_chunk, connected, retries, progress)
    G, H, S = len(design_list), len(hypotheses), len(senses)
    data = {
        "tangent": np.full((count, len(axes)), np.nan),
        "speed": np.full((count, G, H, S), np.nan),
        "status": np.full((count, G), "", dtype="<U40"),
    }

    def place(rows: range, value: Any) -> List[Tuple[int, str]]:
        values, failed = value
        for name, array in values.items():
            data[name][rows.start : rows.stop] = array
        return failed

    dims = {"tangent": ("waypoint", "axis"), "speed": ("waypoint", "design", "hypothesis", "sense"), "status": ("waypoint", "design")}
    coords = {"axis": list(axes), "design": design_list, "hypothesis": hypotheses, "sense": senses}
    return _assemble("path_speed_limits", "waypoint", count, chunks, outcomes, data, dims, coords, place)


# --- safety_map ---------------------------------------------------------------------------------------

#: The SafetyMap properties a worker sends back (a SafetyMap itself stays on the worker).
_SAFETY_MAP_FIELDS = (
    "q", "tcp", "grid_point", "self_collision", "collision_pairs", "elastic_mass", "elastic_speed",
    "rigid_mass", "rigid_speed", "elastic_limit", "rigid_limit", "elastic_above", "rigid_above",
    "elastic_fraction_above", "rigid_fraction_above", "elastic_assessed", "rigid_assessed", "ranges",
    "directions", "labels", "limit", "hypothesis", "sense", "box_center", "box_size", "sampling",
    "grid_points", "found_per_grid_point", "attempts", "found", "colliding", "self_collision_checked",
    "checked_links", "unchecked", "collision_note",
)  # fmt: skip


def safety_map_to_dict(safety_map: "_esg.SafetyMap") -> Dict[str, Any]:
    """Every property of a :class:`esg.SafetyMap` as a plain dict (numpy arrays, lists, strings)."""
    return {name: getattr(safety_map, name) for name in _SAFETY_MAP_FIELDS}


def _safety_chunk(
    robot: "_esg.Robot",
    options: Dict[str, Any],
    tasks: List[Tuple[int, np.ndarray, np.ndarray, Dict[str, Any]]],
) -> List[Tuple[int, bool, Any]]:
    out = []
    for index, center, size, design in tasks:
        try:
            out.append((index, True, safety_map_to_dict(_esg.safety_map(robot, center, size, **options, **design))))
        except (_esg.EsgError, ValueError, TypeError) as error:
            out.append((index, False, _row_error(error)))
    return out


def safety_map(
    robot: "_esg.Robot",
    box_center: Any,
    box_size: Any,
    *,
    designs: Optional[Sequence[Dict[str, Any]]] = None,
    seed: int = 0,
    client: Any = None,
    chunk_size: Optional[int] = 1,
    retries: int = 2,
    progress: Optional[bool] = None,
    **options: Any,
) -> SweepResult:
    """:func:`esg.safety_map` for B boxes × G designs. box_center: (B, 3) or (3,); box_size: (B, 3),
    (B,), (3,) or one number. designs: dicts of ``energy`` / ``stiffness`` + ``phi_max``,
    ``motor_velocity``, ``rotor_inertia``. ``options``: every other keyword of esg.safety_map (grid,
    seeds, samples, directions, hypothesis, body_region, ...). Every map uses ``seed`` — the same
    random IK starts (or joint-space samples) for every box and design, so designs are compared on the
    same configurations; a map equals ``esg.safety_map(robot, box_center[b], box_size[b], seed=seed,
    **options, **designs[g])``.

    Returns a :class:`SweepResult` over the tasks (box, design): ``elastic_fraction_above``,
    ``rigid_fraction_above`` ("box", "design", "direction"), ``found``, ``colliding``, ``configurations``
    ("box", "design"), and ``result.maps[b][g]``, each map as a dict of its properties
    (:func:`safety_map_to_dict`). ``failed`` is over the tasks, flattened box-major (b·G + g)."""
    centers = np.atleast_2d(np.asarray(box_center, dtype=np.float64))
    if centers.ndim != 2 or centers.shape[1] != 3:
        raise ValueError(f"box_center must have shape (3,) or (B, 3), got {np.shape(box_center)}")
    boxes = centers.shape[0]
    sizes = np.asarray(box_size, dtype=np.float64)
    if sizes.ndim == 0 or sizes.shape == (3,):
        sizes = np.broadcast_to(sizes, (boxes, 3)) if sizes.ndim == 1 else np.full((boxes, 3), float(sizes))
    elif sizes.shape == (boxes,):
        sizes = np.repeat(sizes[:, None], 3, axis=1)
    elif sizes.shape != (boxes, 3):
        raise ValueError(f"box_size must be a number, (3,), ({boxes},) or ({boxes}, 3), got {sizes.shape}")
    keys = ("energy", "stiffness", "phi_max", "motor_velocity", "rotor_inertia")
    base = {k: options.pop(k, None) for k in keys}
    design_list = _designs(designs, base)
    options["seed"] = seed
    G = len(design_list)
    tasks = [(b * G + g, centers[b], np.array(sizes[b]), design_list[g]) for b in range(boxes) for g in range(G)]
    count = len(tasks)
    with _connected(client) as connected:
        chunks = _chunks(count, _chunk_size(chunk_size, count, connected))
        outcomes = _run(_safety_chunk, (robot, options), [(tasks[r.start : r.stop],) for r in chunks], connected, retries, progress)
    maps: List[List[Optional[Dict[str, Any]]]] = [[None] * G for _ in range(boxes)]
    D = None
    for ok, value in outcomes:
        if ok:
            for _, task_ok, item in value:
                if task_ok:
                    D = len(item["labels"])
                    break
    D = D or 0
    data = {
        "elastic_fraction_above": np.full((boxes, G, D), np.nan),
        "rigid_fraction_above": np.full((boxes, G, D), np.nan),
        "found": np.full((boxes, G), -1, dtype=np.int64),
        "colliding": np.full((boxes, G), -1, dtype=np.int64),
        "configurations": np.full((boxes, G), -1, dtype=np.int64),
    }

    def place(rows: range, value: Any) -> List[Tuple[int, str]]:
        failed = []
        for index, task_ok, item in value:
            b, g = divmod(index, G)
            if not task_ok:
                failed.append((index, item))
                continue
            maps[b][g] = item
            data["elastic_fraction_above"][b, g] = item["elastic_fraction_above"]
            data["rigid_fraction_above"][b, g] = item["rigid_fraction_above"]
            data["found"][b, g] = item["found"]
            data["colliding"][b, g] = item["colliding"]
            data["configurations"][b, g] = item["q"].shape[0]
        return failed

    dims = {
        "elastic_fraction_above": ("box", "design", "direction"),
        "rigid_fraction_above": ("box", "design", "direction"),
        "found": ("box", "design"),
        "colliding": ("box", "design"),
        "configurations": ("box", "design"),
    }
    coords = {"box_center": centers, "box_size": sizes, "design": design_list}
    try:
        result = _assemble("safety_map", "task (box·G + design)", count, chunks, outcomes, {}, {}, coords, place)
    except SweepError as error:
        error.result.data, error.result.dims, error.result.extra = data, dims, {"maps": maps}
        raise
    result.data, result.dims, result.extra = data, dims, {"maps": maps}
    return result
