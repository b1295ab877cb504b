"""Stepping after ``fork()``: the rayon pools' threads do not survive a fork, so a child that
stepped a batch on them waited forever. The core notices the fork (the process id changed since
the pool was built) and steps serially in the child, with the same bits.

Each case runs in a fresh interpreter under a deadline, and the forked child under its own: a
hang fails the test instead of hanging the suite.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

# the work of parent and child: 64 DLC envs (twice the pool's threshold) and 256 vehicles (twice
# the vehicle batch's), stepped with the shared pool (threads=0) or a private one (threads=2)
WORK = textwrap.dedent(
    """
    import hashlib, os, sys, time
    import numpy as np
    from truck_env import TruckVectorEnv, _core

    def make(threads):
        return TruckVectorEnv(64, "dlc", threads=threads), _core.Batch([_core.Params()], 256, 20.0, threads)

    def digest(env, b):
        h = hashlib.sha256()
        obs, _ = env.reset(seed=7)
        rng = np.random.default_rng(0)
        for _ in range(20):
            obs, rew, term, trunc, _ = env.step(rng.uniform(-1, 1, (64, 7)))
            h.update(obs.tobytes()); h.update(rew.tobytes())
        for i in range(256):
            b.reset(i, 20.0)
        inputs = np.zeros((256, len(_core.INPUT_NAMES))); inputs[:, 0] = 0.3; inputs[:, 7] = 20.0
        out = np.zeros((256, len(_core.OUTPUT_NAMES))); status = np.zeros(256, np.int8)
        for _ in range(20):
            b.step(inputs, out, status)
        h.update(out.tobytes())
        return h.hexdigest()

    def in_child():
        # the parent's envs (their pool built before the fork) and new ones
        return digest(*inherited) + " " + digest(*make(THREADS))

    THREADS = int(sys.argv[1])
    serial = digest(*make(1))
    inherited = make(THREADS)
    assert digest(*inherited) == serial  # the parent's pool is up and running now
    want = serial + " " + serial
    """
)

FORK = WORK + textwrap.dedent(
    """
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        got = in_child()
        inherited = None  # the child drops the parent's pools
        os.write(w, got.encode())
        os._exit(0)
    os.close(w)
    deadline = time.monotonic() + 60
    while os.waitpid(pid, os.WNOHANG) == (0, 0):
        if time.monotonic() > deadline:
            os.kill(pid, 9)
            os.waitpid(pid, 0)
            sys.exit("HANG: the forked child did not finish in 60 s")
        time.sleep(0.05)
    child = os.read(r, 200).decode()
    assert child == want, (child, want)
    print("OK", child)
    """
)

MULTIPROCESSING = WORK + textwrap.dedent(
    """
    import multiprocessing as mp

    def child(q):
        global inherited
        got = in_child()
        inherited = None  # the child drops the parent's pools
        q.put(got)

    def child_digest(_):
        return in_child()

    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=child, args=(q,))
    p.start()
    p.join(60)
    if p.is_alive():
        p.kill()
        p.join()
        sys.exit("HANG: the multiprocessing child did not finish in 60 s")
    assert p.exitcode == 0, p.exitcode
    got = q.get(timeout=5)
    assert got == want, (got, want)
    with ctx.Pool(2) as pool:  # a worker pool too, each worker stepping in parallel
        results = pool.map_async(child_digest, [THREADS, THREADS]).get(timeout=120)
    assert results == [want, want], results
    print("OK", got)
    """
)


def _run(script: str, threads: int) -> None:
    try:
        r = subprocess.run([sys.executable, "-c", script, str(threads)], capture_output=True, text=True, timeout=240)
    except subprocess.TimeoutExpired:
        pytest.fail("the parent process hung (240 s)")
    assert r.returncode == 0 and r.stdout.startswith("OK "), r.stdout + r.stderr


@pytest.mark.parametrize("threads", [0, 2])
def test_a_forked_child_steps_in_parallel_batches_and_gets_the_same_bits(threads: int) -> None:
    _run(FORK, threads)


@pytest.mark.parametrize("threads", [0, 2])
def test_a_multiprocessing_fork_child_steps_and_gets_the_same_bits(threads: int) -> None:
    _run(MULTIPROCESSING, threads)
