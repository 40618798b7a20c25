"""Second derivatives of the end of a flight of several arcs (stages of constant engines and
the coasts between them; ``gt.sensitivity(..., order=2)``): the one stage's second-order
flight (:mod:`.second`) arc after arc, composed at second order as :mod:`.multiarc` composes
the first derivatives.

Each arc ``k`` of the plan is flown in its local time ``s`` by the second-order variational
kernel of method III (either earth) with respect to ``q``: the parameters some key moves on
some arc (the union, one compiled kernel for every arc) and the initial values ``z, u, w``
(``x`` enters no right-hand side: ``dy/dx0 = e_x``, its second derivatives 0, added by hand).
The arc is autonomous in ``s``, so its end ``y(s_k; y_k, q_k)`` is a function of the keys
through its start state ``y_k``, its parameters ``q_k`` and its length ``s_k`` only; with
``Q = dq/dk`` (the parameters' rows: the chain's, :class:`~.stage_keys.ArcChain`; the
initial values': the incoming total ``dy_k/dk``) and ``R = d^2q/dk dk`` (the parameters':
the packing's products on that arc's stage, :func:`arc_pairs`; the initial values': the
incoming ``d^2y_k/dk dk``), the one stage's formulas give the arc end's total first and
second derivatives (:func:`~.second.moved_end`), with ``s_k``'s own: a burn's ``m_p/c``
(``s_cc = 2 m_p/c^3``, ``s_{c m_p} = -1/c^2``), a coast's ``coast_time`` (linear), or the
ground's implicit ones (:func:`~.second.ground_motion`).  Those are the next arc's incoming
derivatives; the end time is ``t0 + sum s_k`` (so are its derivatives), the mass of the last
arc ``m0_k - c_k s`` (``d^2m = -(c_a s_b + c_b s_a) - c s_ab``, ``m0_k`` and ``c_k``
linear in the keys).
"""

from __future__ import annotations

import dataclasses
from typing import Callable, NamedTuple, Sequence

import numpy as np

from ..layout import I_ATM, I_C, I_DC, I_MU, I_OM, I_RAD, I_T0, I_VARY
from ..model import Case, cos_sin_deg
from ..series import continuation as cont
from ..series import variables as var
from ..series.formulations import Air, kernel_code
from ..series.kernels import arc_code
from .endpoint import end_rows
from .event_sensitivity import event_table
from .multiarc import kernel_wrt
from .orbit_rows import EARTH_PARAMS, orbit_block2, with_orbit
from .second import (body_pairs, burn_pairs, end_rates, event_function, event_motion,
                     fly_second, ground_motion, held, indexed, launch_pairs, moved_end,
                     pair_tensor, second_rows)
from .schedule_keys import VARYING_PARAMS
from .second_layers import fly_layered
from .second_linear import is_linear_burn, linear_stage_pairs
from .stage_keys import PARAMS, FlightChain

__all__ = ["arc_pairs", "arcs_hessian", "step_arc_pairs", "Moving", "arc_end", "arc_fixed",
           "code_of", "end_motion"]

_STATE = ("x", "z", "u", "w")


class Moving(NamedTuple):
    """The state at an arc's start and its total derivatives (first ``dy``, 4 x k; second
    ``d2y``, 4 x k x k), and those of the time since launch there (``dt``, ``d2t``)."""

    y: np.ndarray
    dy: np.ndarray
    d2y: np.ndarray
    dt: np.ndarray
    d2t: np.ndarray


def arc_pairs(case: Case, arc, names: Sequence[str]) -> tuple[dict, dict]:
    """The second derivatives of the packed parameters of the planned ``arc`` of ``case``
    (:func:`gravturn.flight.plan`: a constant burn or a coast) with respect to pairs of the
    canonical keys ``names`` -- ``{(a, b): ((parameter, value), ...)}``, :func:`~.second.
    body_pairs` of the arc's stage (a coast's body: its ``coast_*`` value where given, else
    the stage's) -- and of its length, ``{(a, b): value}`` (a burn's ``m_p/c``; a coast's
    length is linear in its key)."""
    st, p = case.stages[arc.stage], f"stage.{arc.stage + 1}."
    v = st.vehicle
    if arc.kind == "burn":
        keys = {q: (p + n,) for q, n in _BODY.items()}
        pairs = body_pairs(keys, (v.cd, v.cl), (v.alpha_deg, v.eps_deg))
        pairs[(p + "exit_area", "environment.p0")] = (("pa", 1.0),)  # (pa = exit_area p0)
        return indexed(pairs, names), indexed(burn_pairs(p, v), names)
    c = st.coast_aerodynamics()
    own = {"area": st.coast_area, "cd": st.coast_cd, "cl": st.coast_cl,
           "alpha_deg": st.coast_alpha_deg}
    keys = {q: (p + "coast_" + n,) + ((p + n,) if own[n] is None else ())
            for q, n in _BODY.items() if n != "eps_deg"}
    keys["eps"] = (p + "eps_deg",)
    pairs = body_pairs(keys, (c["cd"], c["cl"]), (c["alpha_deg"], c["eps_deg"]))
    return indexed(pairs, names), {}


#: The body quantities of :func:`~.second.body_pairs` and the stage keys that give them.
_BODY = {"area": "area", "cd": "cd", "cl": "cl", "alpha": "alpha_deg", "eps": "eps_deg"}


def arcs_hessian(case: Case, arcs: Sequence, chain: FlightChain, names: Sequence[str],
                 how: tuple, events: Sequence = (), fly: Callable | None = None,
                 first: Callable | None = None) -> tuple[int, np.ndarray, np.ndarray]:
    """The end of the flight of the planned ``arcs`` of ``case`` (constant burns and coasts,
    a regular start, the exponential atmosphere) flown by method III's second-order kernel
    with ``how = (tol, max_steps)`` and ``events`` (the case's and the caller's), and the
    total first and second derivatives of its end quantities with respect to the canonical
    keys ``names`` of ``chain`` (module docstring); ``fly(code, (y0, prm, length, first),
    wrt) -> (flown, prm in the end's layer)`` flies each arc instead where given (the
    numeric reference's, :func:`.reference_second.reference_second_flyer`, with the flight's
    events, layer by layer in the standard atmosphere); ``first(arc, chain, start,
    (params, wrt), (R, d2s), (order, steps left))`` flies the first arc instead where given
    (a launch rail, a vertical rise and kick: :mod:`.second_liftoff`), returning ``((row, s,
    end, (ds, d2s)), steps)`` as :func:`arc_end` does.

    Returns
    -------
    row : int
        The event-table row of the terminal event that ended the flight (the ground's,
        :data:`~.event_sensitivity.GROUND_ROW`, or an event's; -1: the end of its last arc).
    jacobian : ndarray, shape (nq, nk)
        :data:`~.endpoint.QUANTITIES`, on a round earth and the orbit's
        (:data:`~.orbit_rows.ORBIT_ROWS`).
    hessian : ndarray, shape (nq, nk, nk)
        ``hessian[q, a, b] = d^2 quantity / dk_a dk_b`` (symmetric in ``a, b``).
    """
    nk = len(names)
    seconds, d2m, linear = [], np.zeros((nk, nk)), {}  # (d2m: a step schedule's mass's)
    for arc_chain in zip(arcs, chain.arcs):
        second, d2m = _arc_second(case, arc_chain, names, d2m, linear)
        seconds.append(second)
    varying = [is_linear_burn(case, arc) for arc in arcs]  # (flown by VARYING)
    sets = {v: _kernel_params(chain, [sec[0] for sec, w in zip(seconds, varying) if w == v],
                              v) for v in set(varying)}
    la = case.launch
    # (a regular start: speed > 0; a rail at rest or a rise: the velocity 0 in the keys)
    d2y0 = pair_tensor(indexed(launch_pairs(la) if la.speed > 0.0 else {}, names),
                       {q: i for i, q in enumerate(_STATE)}, (4, nk, nk))
    at = Moving(np.array([la.x0, la.z0, la.u0, la.w0], dtype=float), chain.y0.copy(), d2y0,
                 chain.start.copy(), np.zeros((nk, nk)))
    tol, left = how
    order = cont.order_for_tol(tol)
    for k, (arc, ac) in enumerate(zip(arcs, chain.arcs)):
        mats, d2s, d2m0 = seconds[k]
        params = sets[varying[k]]
        wrt = params + _STATE[1:]
        prm = _varying(arc.prm) if varying[k] else arc.prm
        R = np.array([mats.get(p, np.zeros((nk, nk))) for p in params]).reshape(
            len(params), nk, nk)
        if k == 0 and first is not None:
            # (a linear schedule's first interval: its VARYING packing, as every arc's)
            (row, s, end, last), steps = first(dataclasses.replace(arc, prm=prm), ac, at,
                                               (params, wrt), (R, d2s), (order, left))
        else:
            job = cont.make_job(0.0, arc.t_b - arc.prm[I_T0], tol, order, left,
                                var.floors(cont.METHOD_III, arc.prm), 8, k == 0)
            code, length = code_of(prm, params), arc.t_b - arc.prm[I_T0]
            if fly is not None:  # (the numeric reference's: its own layers too)
                flown, prm = fly(code, (at.y, prm, length, k == 0), wrt)
            elif prm[I_ATM] == 2.0:  # the standard atmosphere: layer by layer (.second_layers)
                flown, prm = fly_layered(code, order, (at.y, prm, length, (tol, left, k == 0)),
                                         wrt, events)
            else:
                flown = fly_second(code, order, (at.y, prm, job, event_table(events, prm)),
                                   wrt)
            steps = flown[5]
            row, s, end, last = arc_end((code, order, prm), flown, (params, wrt), ac,
                                        (at, (R, d2s)), events)
        left -= steps
        if row >= 0 or k == len(arcs) - 1:
            flow2 = tuple(mats.get(q, np.zeros((nk, nk))) for q in ("c", "dc"))
            jac, hess = _end_rows(prm, ac, s, end, last + (d2m0,) + flow2)
            # (on the ground the altitude stays 0, at an apogee the vertical speed: exactly)
            return row, jac, held(events, row, end.y, hess)
        at = end
    raise AssertionError("a flight plan has at least one arc")  # pragma: no cover


def code_of(prm: np.ndarray, params: tuple) -> int:
    """Method III's formulation of the arc of packed parameters ``prm`` (its earth and air);
    where a key moves the thrust loss ``pa`` (the exponential air with an exit area), the
    formulation with the loss on every arc, so that one set of quantities serves them all (a
    coast's ``pa`` is 0: the same flight)."""
    varying = bool(prm[I_VARY])  # (an arc of a linear schedule: the VARYING formulation)
    if "pa" in params or "xa" in params:  # (the standard atmosphere's loss: xa pb)
        return kernel_code(cont.METHOD_III, varying, bool(prm[I_MU]), Air("xa" in params, True))
    return arc_code(cont.METHOD_III, prm, varying)


def _varying(prm: np.ndarray) -> np.ndarray:
    """The packed parameters of an arc of a linear schedule marked varying (a copy where an
    interval of constant values is not): its flight the same, its formulation ``VARYING``,
    whose rates the keys move (:func:`~.multiarc.tangent_prm`)."""
    if prm[I_VARY]:
        return prm
    out = prm.copy()
    out[I_VARY] = 1.0
    return out


#: The constant arc's parameters that the ``VARYING`` formulation lacks.
_CONSTANT_ONLY = ("A", "B", "cae", "sae")


def _kernel_params(chain: FlightChain, mats: Sequence[dict], varying: bool = False
                   ) -> tuple[str, ...]:
    """The kernel's parameter quantities: those some key moves on some arc at first order
    (:func:`~.multiarc.kernel_wrt`) or at second (``mats``, each arc's ``{parameter: k x k}``:
    at a zero angle of attack ``A`` has no first derivative along it but a second, ``-A``),
    in the kernel's order; ``varying``: the ``VARYING`` formulation's (an arc of a linear
    schedule)."""
    if varying:
        lacks = _CONSTANT_ONLY
        moved = np.zeros(len(PARAMS), dtype=bool)
        for a in chain.arcs:
            moved |= np.any(a.params != 0.0, axis=1)
        first = {p for p, m in zip(PARAMS, moved) if m}
    else:
        lacks = VARYING_PARAMS
        first = set(q for q in kernel_wrt(chain) if q not in _STATE)
    second = {p for m in mats for p, M in m.items() if p in PARAMS and np.any(M)}
    moved = {p for p in first | second if p not in lacks}
    return tuple(p for p in PARAMS if p in moved)


def _arc_second(case: Case, arc: tuple, names: Sequence[str], d2m: np.ndarray,
                linear: dict) -> tuple:
    """``((mats, d2s, d2m0), d2m)`` of ``arc = (the planned arc, its chain)``: the second
    derivatives of its packed parameters (``mats``: ``{parameter: k x k}``), of its length
    and of its initial mass, and ``d2m`` (the running second derivatives of a scheduled
    burn's mass at the arc's start, 0 at each ignition) at its end: a constant stage's by
    :func:`arc_pairs`, a step schedule's or pitch program's by :func:`step_arc_pairs`, a
    linear one's by :func:`~.second_linear.linear_stage_pairs` (``linear``: its intervals
    not yet flown, by stage)."""
    (arc, ac), nk = arc, len(names)
    st = case.stages[arc.stage]
    if is_linear_burn(case, arc):
        if arc.stage not in linear:  # (the stage's first interval: its mass at ignition)
            linear[arc.stage] = linear_stage_pairs(case, arc.stage, names,
                                                   ac.params[PARAMS.index("m0")])
        mats, d2s = linear[arc.stage].pop(0)
        return (mats, d2s, mats["m0"]), np.zeros((nk, nk))
    if arc.kind == "burn" and (st.schedule or st.pitch):
        mats, d2s, after = step_arc_pairs(case, arc, ac, names, d2m)
        return (mats, d2s, mats["m0"]), (np.zeros((nk, nk)) if arc.stage_end else after)
    internal, length2 = arc_pairs(case, arc, names)
    quantities = sorted({q for entries in internal.values() for q, _ in entries})
    R = pair_tensor(internal, {q: i for i, q in enumerate(quantities)},
                    (len(quantities), nk, nk))
    d2s = pair_tensor({ab: (("s", v),) for ab, v in length2.items()}, {"s": 0},
                      (1, nk, nk))[0]
    return (dict(zip(quantities, R)), d2s, np.zeros((nk, nk))), np.zeros((nk, nk))


def step_arc_pairs(case: Case, arc, ac, names: Sequence[str], d2m: np.ndarray) -> tuple:
    """``(second derivatives of the packed parameters {name: k x k}, of the length, of the
    mass at the next interval's start)`` of a burn ``arc`` of a step schedule or pitch
    program (chain ``ac``; ``d2m`` its initial mass's): its thrust, flow and angles are
    knots' values, linear in the keys (their first derivatives the chain's rows ``c``,
    ``al``, ``ae``), so the packing's products (``kA``, ``A``, ``B``, ``cae``, ``sae`` of
    the arc's angles) and the masses ``m_{j+1} = m_j - c_j L_j`` carry them (a length ``L_j``
    between two edges is linear; the last, ``L = P/c`` with ``P = m_j - (m0 - m_p)``, has
    ``L_ab = P_ab/c - (P_a c_b + c_a P_b)/c^2 + 2 P c_a c_b/c^3``, ``P_ab = m_j,ab``;
    docs/theory.md, "Second derivatives")."""
    st, nk = case.stages[arc.stage], len(names)
    v, e = st.vehicle, arc.engine

    def row(q):
        return ac.params[PARAMS.index(q)]

    def one(key):
        return np.eye(nk)[list(names).index(key)] if key in names else np.zeros(nk)

    def sym(a, b):
        return np.outer(a, b) + np.outer(b, a)
    d_al, d_ae, d_cd, d_cl = row("al"), row("ae"), row("cd"), row("cl")
    ca, sa = cos_sin_deg(e.alpha_deg)
    cae, sae = cos_sin_deg(e.alpha_deg + e.eps_deg)
    A, B = v.cd * ca + v.cl * sa, v.cl * ca - v.cd * sa
    mats = {"kA": 0.5 * sym(one("environment.rho0"), one(f"stage.{arc.stage + 1}.area")),
            "A": sym(d_cd, -sa * d_al) + sym(d_cl, ca * d_al) - A * np.outer(d_al, d_al),
            "B": sym(d_cd, -ca * d_al) + sym(d_cl, -sa * d_al) - B * np.outer(d_al, d_al),
            "cae": -cae * np.outer(d_ae, d_ae), "sae": -sae * np.outer(d_ae, d_ae),
            "m0": d2m, "pa": sym(one(f"stage.{arc.stage + 1}.exit_area"),
                                 one("environment.p0"))}
    c, L = float(arc.prm[I_C]), arc.t_b - arc.t_a
    dc, dL = row("c"), ac.length
    d2L = np.zeros((nk, nk))
    if arc.stage_end:  # the propellant left burned: P = c L
        dP = c * dL + L * dc
        d2L = d2m / c - sym(dP, dc) / c ** 2 + 2.0 * c * L * np.outer(dc, dc) / c ** 3
    return mats, d2L, d2m - sym(dc, dL) - c * d2L


def _sym(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.outer(a, b) + np.outer(b, a)


def arc_end(how: tuple, flown: tuple, quantities: tuple, ac, start: tuple,
            events: Sequence = ()) -> tuple:
    """The end of one arc flown by ``how = (code, order, prm)`` (``flown``: its
    :func:`~.second.fly_second`) with respect to ``quantities = (params, wrt)``, its chain
    ``ac`` and ``start = (the incoming Moving, its arc_pairs)``, ``events`` the flight's:
    ``(row, s, the Moving at its end, (ds, d2s))``, ``row`` the terminal event's that ended
    it (-1: none), ``s`` its length, ``ds``, ``d2s`` their derivatives."""
    (params, _), (at, (R_params, length2)) = quantities, start
    nk = at.dy.shape[1]
    Qp = ac.params[[PARAMS.index(p) for p in params]].reshape(len(params), nk)
    rates, fixed = arc_fixed(how, flown, quantities[1], (Qp, R_params), at)
    ground, s, Y1, row = flown[0], flown[1], flown[2], flown[6]
    ds, d2s = end_motion((ground, row, Y1[:4]), fixed, rates, events, (ac.length, length2))
    dy, d2y = moved_end(fixed, rates, ds, d2s)
    end = Moving(Y1[:4].copy(), dy, d2y, at.dt + ds, at.d2t + d2s)
    return row, s, end, (ds, d2s)


def arc_fixed(how: tuple, flown: tuple, wrt: tuple, rows: tuple, at: Moving) -> tuple:
    """``((f, f'), (Y_a, Y_ab, Y_ta))``: the state's time derivatives at the end of a piece
    flown by ``how = (code, order, prm)`` (``flown``: its :func:`~.second.fly_second` with
    respect to ``wrt``, its parameters then ``z, u, w``) and the total derivatives there at
    a fixed time, ``rows = (Q, R)`` the parameters' first and second derivatives in the keys
    (``len(wrt) - 3`` rows), ``at`` the incoming state's :class:`Moving`."""
    _, s, Y1, S, H = flown[:5]
    Q_params, R_params = rows
    f, f2, St = end_rates(how, wrt, s, Y1)
    Q = np.vstack([Q_params, at.dy[1:]])
    R = np.concatenate([R_params, at.d2y[1:]])
    Yk = S @ Q
    Ykk = np.einsum("rij,ia,jb->rab", H, Q, Q) + np.einsum("ri,iab->rab", S, R)
    Yk[0] += at.dy[0]  # (x enters no right-hand side: dy/dx0 = e_x, d2y/dx0 dq = 0)
    Ykk[0] += at.d2y[0]
    return (f, f2), (Yk, Ykk, St @ Q)


def end_motion(end: tuple, fixed: tuple, rates: tuple, events: Sequence, length: tuple
               ) -> tuple:
    """``(ds, d2s)``: the motion of the end ``end = (ground, row, y)`` of a piece whose state
    has the fixed-time derivatives ``fixed`` and the rates ``rates`` there: the ground's
    (:func:`~.second.ground_motion`), a terminal event's of ``events``
    (:func:`~.second.event_motion`), else the arc's planned ``length = (ds, d2s)``."""
    ground, row, y = end
    if ground:
        return ground_motion(fixed, *rates)
    if row >= 0:  # a terminal event of the case or the caller's
        return event_motion(event_function(events, row, y), fixed, rates)
    return length


def _end_rows(prm: np.ndarray, ac, s: float, end: Moving, last: tuple) -> tuple:
    """``(jacobian, hessian)`` of the end quantities at the end ``end`` of the last arc
    (packed parameters ``prm``, chain ``ac``, flown for ``s``; ``last = (ds, d2s, d2m0, d2c,
    d2r)``: its length's motion, its initial mass's, flow's and flow rate's second
    derivatives): the time's, the state's, the speed's and path angle's, the mass's ``m0 -
    c s - r s^2/2``, on a round earth the orbit quantities' below."""
    ds, d2s, d2m0, d2c, d2r = last
    d_c, c = ac.params[PARAMS.index("c")], float(prm[I_C])
    d_r, r = ac.params[PARAMS.index("dc")], float(prm[I_DC])  # (a linear flow's rate)
    jac = end_rows(end.dt, end.y, end.dy, ac.params[PARAMS.index("m0")] - s * d_c - c * ds
                   - 0.5 * s * s * d_r - r * s * ds)
    hess = second_rows(end.d2t, end.y, end.dy, end.d2y,
                       d2m0 - s * d2c - _sym(d_c, ds) - c * d2s - 0.5 * s * s * d2r
                       - s * _sym(d_r, ds) - r * (np.outer(ds, ds) + s * d2s))
    if prm[I_MU]:  # a round earth: the orbit quantities' rows below (.orbit_rows)
        d_earth = ac.params[[PARAMS.index(p) for p in EARTH_PARAMS]]
        jac = with_orbit(jac, end.y, end.dy, prm, d_earth)
        earth = (float(prm[I_MU]), float(prm[I_RAD]), float(prm[I_OM]))
        hess = np.concatenate([hess, orbit_block2(end.y, end.dy, end.d2y, earth, d_earth)])
    return jac, 0.5 * (hess + hess.transpose(0, 2, 1))  # (sums in two orders)
