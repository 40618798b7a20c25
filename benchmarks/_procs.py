"""heyoka in several processes, for a like-for-like count of cores against gravturn's threads
(benchmarks only).

heyoka's batch integrator runs in the thread that calls it; to give it the cores that a
``workers=k`` gravturn sweep uses as threads, :class:`Procs` starts ``k`` processes
(``spawn``), each of which builds its own integrator for its share of the points once and then
runs it on every ``"go"``.  A call of the :class:`Procs` object is one parallel run: it returns
when every process has finished its share, so that its wall time is the pair's.
"""

from __future__ import annotations

import multiprocessing as mp

import numpy as np


def _serve(conn, case, Y0, P, tol, width, ground):
    import _heyoka
    run = _heyoka.batch_runner(case, Y0, tol, width, P, ground)
    run()  # warm-up
    conn.send(("ready", run.order))
    while True:
        msg = conn.recv()
        if msg == "go":
            run()
            conn.send("done")
        elif msg == "result":
            conn.send(run())
        else:
            break
    conn.close()


class Procs:
    """``k`` processes, each integrating one of ``k`` consecutive shares of the columns of
    ``Y0`` (and ``P``) with :func:`_heyoka.batch_runner` at ``tol`` and SIMD ``width`` (with
    the ground event if ``ground``)."""

    def __init__(self, k, case, Y0, tol, width, P=None, ground=False):
        ctx = mp.get_context("spawn")
        cuts = np.linspace(0, Y0.shape[1], k + 1).astype(int)
        self.conns, self.procs = [], []
        for i in range(k):
            a, b = cuts[i], cuts[i + 1]
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_serve, daemon=True,
                            args=(child, case, Y0[:, a:b].copy(), None if P is None
                                  else P[:, a:b].copy(), tol, width, ground))
            p.start()
            self.conns.append(parent)
            self.procs.append(p)
        self.order = [c.recv()[1] for c in self.conns][0]

    def __call__(self):
        for c in self.conns:
            c.send("go")
        for c in self.conns:
            c.recv()

    def result(self):
        for c in self.conns:
            c.send("result")
        return np.concatenate([c.recv() for c in self.conns], axis=1)

    def close(self):
        for c in self.conns:
            c.send("stop")
        for p in self.procs:
            p.join(timeout=10)
