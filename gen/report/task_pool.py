"""Where a study's tasks run: in this process, in local worker processes, or on a Dask cluster.

Every task is a function of :mod:`gen.report.line_tasks` taking a scene's reference frame
and ID words first. Local workers receive the references once (the pool's initializer);
on a Dask cluster (``python -m gen.report --scheduler ADDRESS``) they are scattered to
every worker once. :attr:`TaskPool.where` says which, for the report's run record.
"""

from __future__ import annotations

import os
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures import as_completed as local_as_completed

__all__ = ["TaskPool", "connect"]

_WORKER_REFS: dict = {}


def _init_worker(refs: dict, threads: int) -> None:
    """Pool initializer: the references, FLIP's OpenMP threads, Ctrl-C left to the command."""
    from cmdline import ignore_interrupts

    ignore_interrupts()
    os.environ["OMP_NUM_THREADS"] = str(threads)
    global _WORKER_REFS
    _WORKER_REFS = refs


def _ready(_) -> bool:
    return True


def _call(fn, scene: str, *args):
    ref, ids = _WORKER_REFS[scene]
    return fn(ref, ids, *args)


def connect(scheduler):
    """A ``distributed.Client`` of a scheduler address (or an existing client).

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


class TaskPool:
    """Run tasks on the references of every scene.

    Parameters
    ----------
    refs : dict
        ``{scene: (frame, ids)}``.
    jobs : int
        Local worker processes (0: in this process); ignored with ``scheduler``.
    scheduler : str, distributed.Client or None
        A Dask scheduler address or client: the tasks run on its workers.

    Attributes
    ----------
    where : str
        Where the tasks run, in words (``2 local worker processes``, ``the Dask scheduler
        tcp://... (3 workers)``).
    """

    def __init__(self, refs: dict, jobs: int, scheduler=None) -> None:
        self._pool = self._client = None
        self._own_client = False
        if scheduler is not None:
            from distributed import Client

            self._own_client = not isinstance(scheduler, Client)
            self._client = connect(scheduler)
            info = self._client.scheduler_info()
            workers = len(info.get("workers", {}))
            self.jobs = max(1, workers)
            self.where = (f"the Dask scheduler {info.get('address', scheduler)} "
                          f"({workers} worker{'s' if workers != 1 else ''})")
            self._remote = {k: self._client.scatter(v, broadcast=True) for k, v in refs.items()}
        elif jobs > 0:
            import multiprocessing

            threads = max(1, (os.cpu_count() or 1) // jobs)
            import signal

            self._pool = ProcessPoolExecutor(max_workers=jobs,
                                             mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_init_worker, initargs=(refs, threads))
            # Every worker started before the caller goes on. The submissions start the
            # processes; with Ctrl-C ignored for those milliseconds, each is born ignoring it
            # (an ignored signal stays ignored across exec), so a Ctrl-C while a worker still
            # imports is not a traceback from it: the command alone answers Ctrl-C.
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
            try:
                started = [self._pool.submit(_ready, n) for n in range(4 * jobs)]
            finally:
                signal.signal(signal.SIGINT, previous)
            for future in started:
                future.result()
            self.jobs = jobs
            self.where = f"{jobs} local worker process{'es' if jobs != 1 else ''} on {os.uname().nodename}"
        else:
            self.jobs = 1
            self.where = f"the main process on {os.uname().nodename} (no worker)"
        self._refs = refs

    def submit(self, fn, scene: str, *args):
        """Queue ``fn(ref, ids, *args)`` on the scene's reference; returns a future."""
        if self._client is not None:
            ref, ids = self._remote[scene]
            return self._client.submit(fn, ref, ids, *args, pure=False)
        if self._pool is not None:
            return self._pool.submit(_call, fn, scene, *args)
        fut: Future = Future()
        ref, ids = self._refs[scene]
        fut.set_result(fn(ref, ids, *args))
        return fut

    def as_completed(self, futures):
        """The futures as they finish."""
        if self._client is not None:
            from distributed import as_completed

            return as_completed(list(futures))
        return local_as_completed(list(futures))

    def close(self) -> None:
        """Stop the workers."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        if self._client is not None and self._own_client:
            self._client.close()
