"""Image errors of the study's frames, in worker processes or on a Dask cluster, once per frame.

The errors (FLIP, SSIM, channel errors) are the cost of a sweep point: the
golden model runs in milliseconds per frame, the metrics in a large fraction
of a second. Local runs use ``jobs`` spawned processes; with a Dask scheduler
address (``python -m gen.report --scheduler ADDRESS``) the same function runs
on the cluster's workers, the reference frames scattered to them once.
"""

from __future__ import annotations

import math
import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

import numpy as np

__all__ = ["MetricPool", "connect"]

_WORKER_REFS: dict = {}
_WORKER_SRGB = True


def _init_worker(refs: dict, threads: int, srgb: bool) -> None:
    """Pool initializer: the reference frames, FLIP's OpenMP threads, Ctrl-C left to the command."""
    from cmdline import ignore_interrupts

    ignore_interrupts()
    os.environ["OMP_NUM_THREADS"] = str(threads)
    global _WORKER_REFS, _WORKER_SRGB
    _WORKER_REFS = refs
    _WORKER_SRGB = srgb


def _frame_errors(ref: np.ndarray, frame: np.ndarray, srgb: bool, flip_rows=None,
                  ssim_rows=None) -> dict:
    """Cheap metrics and FLIP/SSIM row sums of one frame (all rows, or the given ones)."""
    from .metrics import SSIM_RADIUS, image_errors, perceptual_row_sums

    t0 = time.process_time()
    cheap = image_errors(ref, frame, perceptual=False)
    h, w = ref.shape
    if flip_rows is None and np.array_equal(ref, frame):
        # Identical frames: FLIP's map is 0 and SSIM's 1 everywhere (checked in the tests).
        flip = np.zeros(h)
        ssim_sum = np.zeros(h)
        ssim_sum[SSIM_RADIUS:h - SSIM_RADIUS] = 3.0 * (w - 2 * SSIM_RADIUS)
    else:
        flip, ssim_sum = perceptual_row_sums(ref, frame, flip_rows, ssim_rows, srgb=srgb,
                                             full=flip_rows is None)
    return {"cheap": cheap, "flip": flip, "ssim": ssim_sum, "cpu": time.process_time() - t0}


def _worker_errors(scene: str, frame: np.ndarray, flip_rows=None, ssim_rows=None) -> dict:
    return _frame_errors(_WORKER_REFS[scene], frame, _WORKER_SRGB, flip_rows, ssim_rows)


def _dask_errors(ref: np.ndarray, frame: np.ndarray, srgb: bool, flip_rows=None,
                 ssim_rows=None) -> dict:
    """The task a Dask worker runs (``ref`` arrives as the scattered reference)."""
    return _frame_errors(ref, frame, srgb, flip_rows, ssim_rows)


def connect(scheduler):
    """A ``distributed.Client`` of a scheduler address (or an existing client or cluster).

    Raises
    ------
    ValueError
        If no scheduler answers at the address (the message names it).
    """
    from distributed import Client

    if isinstance(scheduler, Client):
        return scheduler
    try:
        return Client(scheduler, timeout="20s")
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"--scheduler {scheduler!r}: no Dask scheduler answers there ({exc})") from None


class MetricPool:
    """Computes image errors in worker processes (or inline), once per distinct frame.

    A frame that differs from an earlier frame of the same scene in a few
    rows only (``variable`` mode at neighbouring start steps) is a *delta*:
    only the FLIP and SSIM row sums near the changed rows are computed, the
    rest is taken from the earlier frame (exact: both maps are local, see
    :mod:`gen.metrics`).
    """

    def __init__(self, refs: dict, jobs: int, srgb: bool, scheduler=None) -> None:
        self._refs = refs
        self._srgb = srgb
        self._jobs = jobs
        self._pool = None
        self._client = None
        self._own_client = False
        if scheduler is not None:
            from distributed import Client

            self._own_client = not isinstance(scheduler, Client)
            self._client = connect(scheduler)
            workers = len(self._client.scheduler_info().get("workers", {})) or 1
            self._jobs = workers
            self._dask_refs = {k: self._client.scatter(v, broadcast=True) for k, v in refs.items()}
        elif jobs > 0:
            import multiprocessing

            threads = max(1, (os.cpu_count() or 1) // jobs)
            self._pool = ProcessPoolExecutor(max_workers=jobs,
                                             mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_init_worker,
                                             initargs=(refs, threads, srgb))
        self._pending: dict = {}
        self._raw: dict = {}     # frame hash -> worker result
        self._base: dict = {}    # frame hash -> (base hash, flip rows, ssim rows) of a delta
        self.waiting: dict = {}  # frame hash -> rows waiting for it
        self.computed = 0
        self.deltas = 0
        self.cpu_seconds = 0.0
        self.on_rows_done = None

    def known(self, digest: str) -> bool:
        """Whether the frame was submitted already."""
        return digest in self._raw or digest in self._pending

    def submit(self, digest: str, scene: str, frame: np.ndarray, base: tuple | None = None) -> None:
        """Queue a frame's errors; ``base = (hash, flip_rows, ssim_rows)`` makes it a delta."""
        self.waiting[digest] = self.waiting.get(digest, 0) + 1
        if digest in self._raw:
            self._finish(digest)
            return
        if digest in self._pending:
            return
        rows = (None, None)
        if base is not None:
            self._base[digest] = base
            rows = (base[1], base[2])
            self.deltas += 1
        if self._pool is None and self._client is None:
            self._store(digest, _frame_errors(self._refs[scene], frame, self._srgb, *rows))
            return
        while len(self._pending) >= 2 * self._jobs + 2:
            self._collect(block=True)
        if self._client is not None:
            self._pending[digest] = self._client.submit(
                _dask_errors, self._dask_refs[scene], frame, self._srgb, *rows, pure=False)
        else:
            self._pending[digest] = self._pool.submit(_worker_errors, scene, frame, *rows)

    def _store(self, digest: str, result: dict) -> None:
        self._raw[digest] = result
        self.computed += 1
        self.cpu_seconds += result["cpu"]
        n = self.waiting.pop(digest, 0)
        if self.on_rows_done is not None and n:
            self.on_rows_done(n)

    def _finish(self, digest: str) -> None:
        n = self.waiting.pop(digest, 0)
        if self.on_rows_done is not None and n:
            self.on_rows_done(n)

    def _collect(self, block: bool) -> None:
        if not self._pending:
            return
        futs = {f: d for d, f in self._pending.items()}
        if self._client is not None:
            if block:
                from distributed import wait as dask_wait

                dask_wait(list(futs), return_when="FIRST_COMPLETED")
            finished = [f for f in futs if f.done()]
        else:
            finished, _ = wait(list(futs), timeout=None if block else 0,
                               return_when=FIRST_COMPLETED)
        for f in finished:
            d = futs[f]
            del self._pending[d]
            self._store(d, f.result())

    def poll(self) -> None:
        """Collect finished work without waiting."""
        self._collect(block=False)

    def drain(self) -> None:
        """Wait for all queued work."""
        while self._pending:
            self._collect(block=True)

    def rows(self, digest: str) -> tuple[np.ndarray, np.ndarray]:
        """Full FLIP and SSIM row sums of a frame (deltas resolved through their bases)."""
        raw = self._raw[digest]
        if digest not in self._base:
            return raw["flip"], raw["ssim"]
        base, fr, sr = self._base[digest]
        flip, ssim_sum = (a.copy() for a in self.rows(base))
        flip[fr] = raw["flip"][fr]
        ssim_sum[sr] = raw["ssim"][sr]
        return flip, ssim_sum

    def metrics(self, digest: str, width: int) -> dict:
        """The :data:`gen.metrics.ERROR_KEYS` of a frame."""
        from .metrics import ERROR_KEYS, means_from_row_sums

        out = dict(self._raw[digest]["cheap"])
        out["flip_mean"], out["ssim"] = means_from_row_sums(*self.rows(digest), width)
        if out["psnr_db"] == math.inf:  # identical to the reference
            out["flip_mean"], out["ssim"] = 0.0, 1.0
        return {k: out[k] for k in ERROR_KEYS}

    def close(self) -> None:
        """Stop the workers."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        if self._client is not None:
            for f in self._pending.values():
                f.cancel()
            if self._own_client:
                self._client.close()
