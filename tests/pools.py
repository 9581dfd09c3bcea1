"""Independent runs side by side in tests: a process pool of one numba thread per worker."""


def _one_numba_thread():
    import numba
    numba.set_num_threads(1)


def one_thread_pool(workers=2):
    """Spawned worker processes (the machine's two cores), each with one numba thread: at a few
    thousand particles a step gains little from a second thread, and every run is deterministic
    on any thread count, so side by side they give the results they give alone."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_one_numba_thread)
