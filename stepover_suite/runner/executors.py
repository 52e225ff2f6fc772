"""Worker pools for batch runs whose workers never outlive the run.

`make(kind, workers, scheduler)` gives a `concurrent.futures`-style executor:
- `process`: a `ProcessPoolExecutor` on this machine;
- `dask`: a dask.distributed cluster, a local one (`scheduler` None) or the one at
  `scheduler` (an address).

Every worker this module starts (the pool's processes; a local dask cluster's workers
and their nannies) runs a watchdog thread that ends it as soon as the run's process is
gone, however that process ended (`kill -9` included): an orphaned worker would finish
its repeat for nobody and then wait on a dead pipe. The workers of a remote cluster
(`scheduler` given) belong to that cluster and are left alone.
"""

import concurrent.futures
import logging
import os
import signal
import threading
import time

WATCH_INTERVAL = 0.2        # s between a worker's checks that the run still exists
SCHEDULER_TIMEOUT = 5.0     # s to reach a dask scheduler before giving up


class ExecutorError(RuntimeError):
  """An executor could not be made (a missing package, an unreachable scheduler)."""


def _alive(pid):
  try:
    os.kill(pid, 0)
  except ProcessLookupError:
    return False
  except PermissionError:
    return True
  return True


def _watch(run_pid, interval):
  while True:
    time.sleep(interval)
    if not _alive(run_pid) or os.getppid() == 1:
      os._exit(1)   # pylint: disable=protected-access


def watch_run(run_pid, interval=WATCH_INTERVAL):
  """Starts (once per process) a daemon thread that ends this process when the process
  `run_pid` is gone. A worker initializer; also sent to dask workers."""
  if getattr(watch_run, "started", None) == run_pid or os.getpid() == run_pid:
    return
  watch_run.started = run_pid
  threading.Thread(target=_watch, args=(run_pid, interval), daemon=True,
                   name="stepover-watchdog").start()


def _pool_worker(run_pid):
  """A process pool worker's initializer: Ctrl-C is the run's to handle (the worker
  is stopped by it), and the watchdog."""
  signal.signal(signal.SIGINT, signal.SIG_IGN)
  watch_run(run_pid)


def stop(pool):
  """Stops a pool at once: nothing more starts, and a process pool's workers are
  terminated (their repeats are lost; finished ones were written)."""
  # concurrent.futures has no public way to end a running worker.
  processes = list((getattr(pool, "_processes", None) or {}).values())
  for process in processes:
    if process.is_alive():
      process.terminate()
  try:
    pool.shutdown(wait=False, cancel_futures=True)
  except TypeError:   # dask's executor takes no cancel_futures
    pool.shutdown(wait=False)
  for process in processes:
    process.join(timeout=2.0)


def make(kind, workers, scheduler=None):
  """(executor, dask client or None) for `kind` `process` or `dask`.

  Raises:
    ExecutorError: dask is not installed, or the scheduler cannot be reached within
      `SCHEDULER_TIMEOUT`.
    ValueError: an unknown kind, or a scheduler with the process executor.
  """
  if kind not in ("process", "dask"):
    raise ValueError(f"Unknown executor {kind!r}; allowed: 'process', 'dask'.")
  if kind == "process":
    if scheduler:
      raise ValueError("A scheduler address needs the dask executor (--executor=dask).")
    return concurrent.futures.ProcessPoolExecutor(
        workers, initializer=_pool_worker, initargs=(os.getpid(),)), None
  # Warnings only, in this process and in the workers it spawns (they read the
  # environment): dask's INFO lines would bury the progress lines.
  os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "warning")
  try:
    from dask import distributed  # pylint: disable=g-import-not-at-top
  except ImportError:
    raise ExecutorError("--executor=dask needs dask.distributed: pip install "
                        "'stepover_suite[cluster]'") from None
  for name in ("distributed", "dask", "tornado", "bokeh"):
    logging.getLogger(name).setLevel(logging.WARNING)   # no INFO lines in the progress
  if scheduler:
    try:
      client = distributed.Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT}s")
    except (OSError, TimeoutError) as e:
      raise ExecutorError(
          f"Cannot reach the dask scheduler at {scheduler!r} within "
          f"{SCHEDULER_TIMEOUT:g} s ({type(e).__name__}: {str(e).splitlines()[0]}); "
          "check the address, or leave out --scheduler for a local cluster.") from None
    return client.get_executor(), client
  cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                     processes=True, silence_logs=logging.WARNING,
                                     dashboard_address=":0")   # any free port
  client = distributed.Client(cluster)
  run_pid = os.getpid()
  client.run(watch_run, run_pid)                 # the workers
  client.run(watch_run, run_pid, nanny=True)     # and the nannies that restart them
  return client.get_executor(), client
