"""The Taylor-coefficient program of :mod:`.taylor` as LLVM IR, compiled by llvmlite.

One generated function per system and order, every order and every Cauchy sum unrolled into
straight-line SSA code (only the rows a caller reads touch memory), or one for every order
with the order a loop (:func:`emit_loop`, for the high orders of a global series).  Its C
signature::

    void f(double t_k, const double *y, int64_t order, const double *prm,
           double *C, int64_t c_stride, double *W, int64_t w_stride)

writes the normalised coefficients ``0..order`` of state variable ``i`` to
``C[i * c_stride + n]`` and those of the system's output ``r`` (:attr:`.taylor.System.outputs`)
to ``W[row_r * w_stride + n]``; parameter ``j`` is read from ``prm[slot_j]``
(:attr:`.taylor.System.slots`), so that a kernel reads a packed parameter vector as it is.
An unrolled function's ``order`` must be the order it was generated for.

The *lane* form (``lanes=L``) computes ``L`` expansions at once, one per SIMD lane::

    void f(const double *t_k, const double *Y, int64_t order, const double *prm,
           double *CT, int64_t c_stride, double *WT, int64_t w_stride)

with ``t_k[l]``, ``Y[l * nstate + i]`` and the lane-minor outputs
``CT[i * c_stride + n * L + l]``, ``WT[row * w_stride + n * L + l]``, and the parameters
lane-minor too, parameter ``j`` of lane ``l`` at ``prm[slot_j * L + l]`` (every lane may fly a
vehicle of its own: a sweep or Monte Carlo over any case key).  Each vector operation is,
lane by lane, the scalar function's operation, so a lane gives the numbers of the scalar
kernel (``exp`` and ``sqrt`` per lane).

The arithmetic is IEEE without fast-math (nothing is reassociated by LLVM): the unrolled
kernels fuse each product into a multiply-add where their IR says so (``llvm.fmuladd``,
:meth:`.irbuild.Values.mad`: one rounding on a machine with FMA, the same instruction in the
scalar and the lane forms; 12-13 % off the kernels' time on the AMD machine of
docs/benchmarks.md), the loop and compact forms keep separate products and sums; sums are
balanced trees (a left-to-right chain waits one addition latency per term), with the terms
that involve the coefficient of the order being computed added last.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import threading
import time as _time
from dataclasses import dataclass
from typing import Callable

from llvmlite import binding as llb

from .looped import emit_loop
from .taylor import Program
from .unrolled import emit

__all__ = ["emit", "emit_loop", "compile_program", "Compiled", "SIGNATURE", "cached_object"]

_LOCK = threading.Lock()
_TARGET: list = []

#: The ctypes prototype of a generated function (both forms).
SIGNATURE = ctypes.CFUNCTYPE(None, ctypes.c_double, ctypes.POINTER(ctypes.c_double),
                             ctypes.c_int64, ctypes.POINTER(ctypes.c_double),
                             ctypes.POINTER(ctypes.c_double), ctypes.c_int64,
                             ctypes.POINTER(ctypes.c_double), ctypes.c_int64)


def _target_machine(opt: int = 3):
    """A new target machine for the host at code-generation level ``opt`` (an MCJIT engine
    takes ownership of the one it is given and frees it with itself, so none is shared)."""
    with _LOCK:
        if not _TARGET:
            llb.initialize_native_target()
            llb.initialize_native_asmprinter()
            _TARGET.append(llb.Target.from_default_triple())
    return _TARGET[0].create_target_machine(cpu=llb.get_host_cpu_name(),
                                            features=llb.get_host_cpu_features().flatten(),
                                            opt=opt, jit=True)


@dataclass
class Compiled:
    """A compiled coefficient function: ``address`` (for numba or ctypes callers),
    ``cfunc`` (a ctypes function), and the seconds its compilation (or its load from the
    object cache) took."""

    program: Program
    order: int | None  # None: the loop form, any order
    lanes: int
    address: int
    cfunc: object
    seconds: float
    cached: bool
    engine: object  # keeps the machine code alive

    def coefficients(self, t_k: float, y, prm, order: int | None = None):
        """The state's coefficients as a numpy array ``(nstate, order + 1)`` (a ctypes call of
        the scalar form; ``order`` defaults to, and must equal, the compiled one)."""
        C, _ = self.coefficients_and_outputs(t_k, y, prm, order)
        return C

    def coefficients_and_outputs(self, t_k: float, y, prm, order: int | None = None):
        """``(C, W)``: the state rows and the rows ``W[row]`` of the outputs (others zero)."""
        import numpy as np
        if self.lanes != 1:
            raise ValueError("coefficients() calls the scalar form")
        order = self.order if order is None else order
        if self.order is not None and order != self.order:
            raise ValueError(f"this kernel was generated for order {self.order}, not {order}")
        y = np.ascontiguousarray(y, dtype=np.float64)
        prm = np.ascontiguousarray(prm, dtype=np.float64)
        C = np.zeros((self.program.nstate, order + 1))
        rows = self.program.system.output_rows
        W = np.zeros((max(rows, default=-1) + 1, order + 1))
        p = ctypes.POINTER(ctypes.c_double)
        self.cfunc(float(t_k), y.ctypes.data_as(p), order, prm.ctypes.data_as(p),
                   C.ctypes.data_as(p), order + 1, W.ctypes.data_as(p), order + 1)
        return C, W


def _machine() -> str:
    """The LLVM version and the host CPU (name and features) the machine code is for."""
    return "\n".join([".".join(map(str, llb.llvm_version_info)), llb.get_host_cpu_name(),
                      llb.get_host_cpu_features().flatten()])


@functools.lru_cache(maxsize=1)
def _emitter_digest() -> str:
    """A digest of the source of the modules that turn a program into IR (an edit of any of
    them is another kernel: a stored one keyed by its program is not reused)."""
    here = os.path.dirname(os.path.abspath(__file__))
    h = hashlib.sha256()
    for name in sorted(os.listdir(here)):
        if name.endswith(".py"):
            with open(os.path.join(here, name), "rb") as fh:
                h.update(name.encode() + b"\0" + fh.read())
    return h.hexdigest()


def _program_key(prog: Program, form: tuple) -> str:
    """The cache key of the kernel of ``prog`` in the ``form`` (order, name, lanes, optimise):
    everything its IR is emitted from -- the program's operations, state derivatives,
    outputs, parameter slots and output rows, the form, the emitter's source -- and the
    machine."""
    sysm = prog.system
    what = repr((prog.nseries, prog.nscalars, prog.scalar_ops, prog.series_ops,
                 prog.derivative, prog.outputs, prog.labels, tuple(sysm.state),
                 tuple(sysm.slots or ()), tuple(sysm.output_rows), form))
    return hashlib.sha256("\n".join([what, _emitter_digest(), _machine()]).encode()
                          ).hexdigest()[:32]


def _loaded(code: bytes, tm):
    """An MCJIT engine holding the stored machine code ``code`` (no IR: an empty module)."""
    engine = llb.create_mcjit_compiler(llb.parse_assembly(""), tm)
    engine.add_object_file(llb.ObjectFileRef.from_data(code))
    engine.finalize_object()
    return engine


def _object_cache(path: str, code: bytes | None):
    """The (notify, getbuffer) pair of llvmlite's object cache for the file ``path``: getbuffer
    hands MCJIT ``code`` (the verified machine code read before, or None: compile), notify
    stores newly compiled code behind its sha256, written atomically."""
    def notify(_module, buffer):
        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            tmp = f"{path}.{os.getpid()}.{threading.get_ident()}.tmp"
            with open(tmp, "wb") as fh:
                fh.write(hashlib.sha256(buffer).digest() + buffer)
            os.replace(tmp, path)
        except OSError:
            pass  # no cache: the next process compiles again

    def getbuffer(_module):
        return code

    return notify, getbuffer


def cached_object(path: str) -> bytes | None:
    """The machine code stored by the object cache (:func:`compile_program`).

    Parameters
    ----------
    path : str
        The cache file: the code's sha256 digest (32 bytes), then the code.

    Returns
    -------
    bytes or None
        The code if the file reads and its digest matches, else None (missing, truncated or
        damaged: compile again).
    """
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError:
        return None
    digest, code = data[:32], data[32:]
    if len(data) <= 32 or hashlib.sha256(code).digest() != digest:
        return None
    return code


def compile_program(prog: Program, order: int | None, name: str = "taylor", *, lanes: int = 1,
                    cache_dir: str | None = None, optimise: bool = True,
                    text: str | Callable[[], str] | None = None) -> Compiled:
    """Generate, optimise and JIT-compile the coefficient function of ``prog`` (module
    docstring), or load its machine code from the cache.

    Parameters
    ----------
    prog : Program
        The Taylor program (:func:`.taylor.decompose`).
    order : int or None
        The order it is unrolled for, or None: the order a run-time argument
        (:func:`emit_loop`, scalar form only).
    name : str
        The function's symbol.
    lanes : int
        1 (the scalar form) or the lane form's SIMD lanes.
    cache_dir : str, optional
        Where the machine code is kept and loaded from, keyed by what the IR is made from
        (the program, the form, the emitter's source; ``text`` by its hash) with the LLVM
        version and the host CPU: a stored kernel loads without emitting its IR.
    optimise : bool
        LLVM -O3; False: -O0 (no pass pipeline, the fast register allocator; code that runs
        several times slower, for IR too large to optimise: the huge systems go to the
        compact form instead, :mod:`.compact`).
    text : str or callable, optional
        IR of the same ABI made by another emitter (e.g. :func:`.columns.emit_columns`)
        instead of :func:`emit`; a callable giving it is called only on a cache miss (keyed,
        as :func:`emit`'s, by the program and the form).

    Returns
    -------
    Compiled
        The function's address, its ctypes function and whether it came from the cache.

    Raises
    ------
    ValueError
        The loop form (``order=None``) with ``lanes`` other than 1.
    """
    t0 = _time.perf_counter()
    if order is None and lanes != 1:
        raise ValueError("the loop form has no lanes")
    tm = _target_machine(3 if optimise else 0)
    path = None
    if cache_dir is not None and (text is None or callable(text)):
        # (keyed by the IR's sources, not its text: emitting the IR of a second-order
        # system takes seconds, 5 s and 25 MB of text for 9 quantities at order 15)
        path = os.path.join(cache_dir, _program_key(prog, (order, name, lanes, optimise))
                            + ".p.o")
        code = cached_object(path)
        if code is not None:
            engine = _loaded(code, tm)
            address = engine.get_function_address(name)
            if address:
                return Compiled(prog, order, lanes, address, SIGNATURE(address),
                                _time.perf_counter() - t0, True, engine)
    if text is None:
        text = emit_loop(prog, name) if order is None else emit(prog, order, name, lanes)
    text = text() if callable(text) else text
    if cache_dir is not None and path is None:
        key = hashlib.sha256("\n".join([text] + ([] if optimise else ["-O0"]) + [
                                        _machine()]).encode()).hexdigest()[:32]
        path = os.path.join(cache_dir, key + ".o")
    # a file whose digest does not match (truncated, damaged) is not loaded: the code is
    # compiled again and the file rewritten
    code = cached_object(path) if path is not None and not path.endswith(".p.o") else None
    mod = llb.parse_assembly(text)
    mod.verify()
    engine = llb.create_mcjit_compiler(mod, tm)
    if path is not None:
        engine.set_object_cache(*_object_cache(path, code))
    if code is None and optimise:
        pto = llb.create_pipeline_tuning_options(speed_level=3)
        pb = llb.create_pass_builder(_target_machine(), pto)
        pb.getModulePassManager().run(mod, pb)
    engine.finalize_object()
    address = engine.get_function_address(name)
    return Compiled(prog, order, lanes, address, SIGNATURE(address),
                    _time.perf_counter() - t0, code is not None, engine)
