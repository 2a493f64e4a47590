"""Tolerance studies (``phsv tolerance``): in this process, or on a Dask cluster.

One evaluator does the work everywhere (the Rust ``phsv_tolerance::Evaluator``): sample
``i`` of a study depends only on ``i``, the specification, the parameters and the seed,
so samples computed on any worker, in any chunking, retried any number of times, gather
into the same study ``phsv tolerance --json`` prints, bit for bit.
"""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Sequence, Union

from . import _phsv

PathLike = Union[str, os.PathLike]


def _read(spec: PathLike) -> tuple:
    path = os.fspath(spec)
    with open(path, encoding="utf-8") as f:
        return f.read(), path


def _chunk_task(params: Any, text: str, name: str, seed: int, measurements: list, start: int, stop: int) -> list:
    """Samples ``start..stop`` (a Dask task), as the checkpoint's lines."""
    return _phsv.tolerance_chunk(params, text, name, seed, measurements, start, stop)


def tolerance(
    params: Any,
    spec: PathLike,
    samples: int,
    seed: int = 1,
    measurements: Sequence[PathLike] = (),
    client: Any = None,
    *,
    chunk: int = 256,
    retries: int = 3,
) -> dict:
    """A Monte-Carlo tolerance study on the nonlinear model (see ``phsv tolerance``).

    Parameters
    ----------
    params : Params or str or None
        The nominal valve; None: the preset the specification names.
    spec : path
        The tolerance specification (e.g. ``data/tolerances/mark1.toml``).
    samples : int
        The first ``samples`` points of the scrambled Sobol sequence.
    seed : int
        Seed of the scrambling.
    measurements : paths
        Measurements files of ``phsv calibrate``: their points are placed in the
        distributions.
    client : distributed.Client, optional
        Run the samples on this Dask cluster, ``chunk`` samples a task; None: in this
        process on every core.
    chunk : int
        Samples per task.
    retries : int
        Retries of a task that raised.

    Returns
    -------
    dict
        What ``phsv tolerance --json`` prints (without ``files`` and ``warnings``):
        ``samples``, ``infeasible``, ``percentiles``, ``sensitivity`` (``sobol_first``,
        ``sobol_total``, ``src`` per output and parameter), ``measured``, ...
    """
    return json.loads(tolerance_json(params, spec, samples, seed, measurements, client, chunk=chunk, retries=retries))


def tolerance_json(
    params: Any,
    spec: PathLike,
    samples: int,
    seed: int = 1,
    measurements: Sequence[PathLike] = (),
    client: Any = None,
    *,
    chunk: int = 256,
    retries: int = 3,
) -> str:
    """:func:`tolerance` as the JSON text itself (to compare runs byte for byte)."""
    text, name = _read(spec)
    meas = [os.fspath(m) for m in measurements]
    if client is None:
        return _phsv.tolerance_local(params, text, name, samples, seed, meas)
    if not (isinstance(chunk, int) and chunk >= 1):
        raise ValueError(f"chunk = {chunk!r}: must be a whole number >= 1")
    info = _phsv.tolerance_info(params, text, name, seed, meas)  # validates before any task
    futures = [
        client.submit(
            _chunk_task,
            params,
            text,
            name,
            seed,
            meas,
            start,
            min(start + chunk, samples),
            key=f"phsv-tolerance-{info['fingerprint']}-{start}",
            retries=retries,
            pure=False,
        )
        for start in range(0, samples, chunk)
    ]
    lines = [line for block in client.gather(futures) for line in block]
    return _phsv.tolerance_summary(params, text, name, samples, seed, meas, lines)
