"""Running many independent jobs on a local process pool or a Dask cluster, and the stepping they record."""

from __future__ import annotations

import os
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict
from multiprocessing import get_context
from typing import Any, Callable, Sequence


def run_jobs(job: Callable[[Any], Any], todo: Sequence[Any], store: Callable[[Any], None],
             workers: int | None = None, cluster: str | None = None,
             progress: Callable[[int, int], None] | None = None, done: int = 0) -> None:
    """Call job(item) for every item, in worker processes or on a Dask scheduler, and store(result)
    in this process as each finishes (in completion order); progress(finished, total) after each,
    counting `done` items finished before."""
    if progress is not None:
        total, inner = done + len(todo), store
        progress(done, total)

        def store(result: Any) -> None:
            nonlocal done
            inner(result)
            done += 1
            progress(done, total)
    if not todo:
        return
    if cluster:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed

        with Client(cluster) as client:
            for future in dask_completed(client.map(job, list(todo), pure=False)):
                store(future.result())
        return
    workers = workers or min(len(todo), os.cpu_count() or 1)
    if workers == 1:  # one worker: run here, sparing a process start (seconds) per command
        for item in todo:
            store(job(item))
        return
    # spawn, not fork: FFTW and Numba threads of the parent must not be copied mid-state
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn"), initializer=_end_with,
                             initargs=(os.getpid(),)) as pool:
        futures = [pool.submit(job, item) for item in todo]
        try:
            for future in as_completed(futures):
                store(future.result())
        except BaseException:  # a job blew up (or Ctrl-C, SIGTERM): finished jobs stay stored, the rest do not start
            for future in futures:
                future.cancel()
            # and the jobs under way stop (a run continues from its checkpoint): a worker left running after
            # this process ends goes on writing checkpoints that the next command would resume from
            for process in list(pool._processes.values()):
                process.terminate()
            raise



def _end_with(parent: int) -> None:
    """A worker's first act: end when the process that started it does. A parent killed outright (SIGKILL,
    or SIGTERM where no handler runs) cannot stop its workers, and an orphaned worker went on writing
    a run's checkpoints and outputs into the folder a later command then reused (docs/how-to.md)."""
    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)
    threading.Thread(target=watch, name="end-with-parent", daemon=True).start()


def flow_provenance(flow) -> dict:
    """The resolved stepping of a FlowParameters: preset name, coupling, dt and grid, as outputs record them."""
    grid = flow.grid()
    return {"flow": asdict(flow), "stepping": flow.stepping, "coupling": flow.coupling_scheme, "dt": flow.step,
            "grid": int(grid.n), "h": float(grid.h)}
