"""Second derivatives of the end of a flight that lifts off from a launch rail or rises
vertically to a pitch-over kick (``order=2``; method III, or the numeric reference whose
pieces DOP853 flies: :func:`.reference_second.fly_rail_second` the constrained one, its arc
flyer the free flights): the first arc's constrained piece by the rail's second-order
variational kernel, its end an implicit time moving to second
order, the kick's turn, the saltation into the free flight at second order, then the arcs of
:mod:`.second_arcs` (which composes them; this module flies its first arc,
:class:`LiftoffSecond`).  The first derivatives' counterpart: :mod:`.liftoff_arcs`.
After the release or the kick the free flight's arcs go the way they go from a regular start:
a linear schedule's intervals by the ``VARYING`` formulation (the rail, whose engine and
attitude are constant, takes ``A`` and ``cae`` of the interval's angles: :func:`_rail_body`;
keys that would ramp the engine under it are refused), the standard atmosphere's layers by
:func:`~.second_layers.fly_layered` with its second-order saltation (the constrained piece in
the launch layer: one that crosses a boundary is refused).

On the rail (state ``(x, z, u, w)``, direction ``e = (cr, sr)``) the kernel's quantities are
the rail formulation's parameters some key moves (``cr``, ``sr`` along ``launch.gamma_deg``:
``cr_gg = -cr``, ``sr_gg = -sr`` per rad^2) and ``z, u, w``; at its fixed end time the state's
derivatives ``Y_a``, ``Y_ab``, ``Y_ta`` (:func:`~.second_arcs.arc_fixed`).  The release (or a
kick at a speed) is where ``g(y, k) = 0`` -- the distance ``cr (x - rx) + sr (z - rz) - L``
or the speed ``cr u + sr w - V``, bilinear in the state and the rail's numbers -- so, with
``dy_a = Y_a + f s_a``::

    s_a  = -(g_y . Y_a + g_a) / (g_y . f)
    s_ab = -(g_y . (Y_ab + Y_ta s_b + Y_tb s_a + f' s_a s_b) + g_ya . dy_b + g_yb . dy_a
             + g_ab) / (g_y . f)

(``g_ya`` the gradient's derivative along key ``a`` at a fixed state, ``g_a``, ``g_ab`` the
function's at a fixed state); a kick at a time moves with ``kick_time`` (linear).  The state
there (:func:`~.second.moved_end`) is turned by the kick, ``u+ = |v| cos(90 deg - kick)``,
``w+ = |v| sin(90 deg - kick)`` (:func:`kick_map2`: ``|v|_ab = (v_a . v_b + v . v_ab)/|v| -
|v|_a |v|_b/|v|``), and the free flight's derivatives at the fixed time ``s_r`` are those of
the moving start less its motion: ``Y+_a = dy+_a - f+ s_a``, ``Y+_ab = d2y+_ab - (Y+_ta s_b +
Y+_tb s_a + f+' s_a s_b + f+ s_ab)``, ``Y+_ta = J_y Y+_a + J_q Q_a`` (the free flight's
Jacobians at ``y+``) -- the second-order saltation (docs/theory.md, "Second derivatives").
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from .. import events as ev
from .._reference import rail_event
from ..dynamics import I_MU, I_RCOS, I_RSIN, I_RX, I_RZ, I_T0, layered_prm
from ..errors import InputError
from ..flight import plan
from ..flight.launch import Rail, Rise, liftoff_of, rail_prm, turned, until_text
from ..flight.layers import arc_event_table
from ..layout import I_ATM, I_LAYER, I_VARY
from ..model import Case, cos_sin_deg
from ..series import continuation as cont
from ..series.formulations import FORMULATIONS, Air, kernel_code
from ..series.kernels import arc_code
from .event_sensitivity import event_table
from .keys import LAUNCH_UNITS, key_table
from .liftoff_arcs import refuse_ramping, stop_row
from .liftoff_keys import LIFTOFF_UNITS, LiftoffChain, liftoff_chain
from .second import end_rates, fly_second, moved_end
from .reference_second import RELEASED, fly_rail_second
from .second_layers import fly_layered
from .second_arcs import Moving, arc_end, arc_fixed, arcs_hessian, code_of, end_motion
from .stage_keys import PARAMS, flight_chain, staged_names, unit_of

__all__ = ["liftoff_hessian", "LiftoffSecond", "kick_map2", "release_motion2"]

_DEG = math.pi / 180.0
_STATE = ("z", "u", "w")


def liftoff_hessian(case: Case, names: Sequence[str], how: tuple, events: Sequence = (),
                    fly: Callable | None = None) -> tuple:
    """``(units, end row, jacobian, hessian)`` of the flight of ``case`` (a launch rail or a
    vertical rise and kick; either earth and air, stages of constant engines, step or linear
    schedules and coasts) with respect to the canonical keys ``names``, ``how = (tol,
    max_steps)``, ``events`` the case's and the caller's: the plan's arcs by
    :func:`~.second_arcs.arcs_hessian`, the first flown by :class:`LiftoffSecond`; ``fly``
    the numeric reference's arc flyer (:func:`.reference_second.reference_second_flyer`:
    every piece by DOP853, the constrained one by :func:`.reference_second.fly_rail_second`)
    or None (method III's)."""
    staged = staged_names(names)
    arcs = plan(case)
    table = dict(key_table(case), **{k: ((), 0.0, 0.0) for k in LIFTOFF_UNITS})
    chain = flight_chain(case, staged, arcs, table)
    first = LiftoffSecond(case, liftoff_chain(case, staged), staged, events, how[0], fly)
    row, jac, hess = arcs_hessian(case, arcs, chain, staged, how, events, fly, first)
    units = {**LAUNCH_UNITS, **LIFTOFF_UNITS}
    return tuple(unit_of(n, units) for n in staged), row, jac, hess


def release_motion2(form: Rail | Rise, lift: LiftoffChain, prm: np.ndarray, at: tuple
                    ) -> tuple[np.ndarray, np.ndarray]:
    """``(s_a, s_ab)``: the first and second derivatives of the time that ends the
    constrained phase ``form`` (module docstring), ``prm`` the rail's packed parameters, ``at
    = (y, fixed, rates, d_gamma)``: the state there, its fixed-time derivatives ``(Y_a, Y_ab,
    Y_ta)``, the rail's ``(f, f')`` and the unit row of ``launch.gamma_deg`` (zeros if not
    a key)."""
    y, (Yk, Ykk, Ytk), (f, f2), d_gamma = at
    nk = Yk.shape[1]
    if isinstance(form, Rise) and form.kick_speed is None:
        return lift.d_kick_time.copy(), np.zeros((nk, nk))  # (a kick at a time after t0)
    cr, sr = float(prm[I_RCOS]), float(prm[I_RSIN])
    gg = _DEG ** 2 * np.outer(d_gamma, d_gamma)  # (cr_ab = -cr gg, sr_ab = -sr gg)
    gyp = np.zeros((4, nk))
    if isinstance(form, Rail) and form.release_speed is None:  # the distance along the rail
        gy = np.array([cr, sr, 0.0, 0.0])
        gyp[0], gyp[1] = lift.d_cr, lift.d_sr
        ex, ez = y[0] - prm[I_RX], y[1] - prm[I_RZ]
        gp = lift.d_cr * ex + lift.d_sr * ez - cr * lift.d_rx - sr * lift.d_rz - lift.d_level
        gpp = -(cr * ex + sr * ez) * gg - _sym(lift.d_cr, lift.d_rx) - _sym(lift.d_sr,
                                                                           lift.d_rz)
    else:  # the speed along the rail (a release speed, a kick speed)
        gy = np.array([0.0, 0.0, cr, sr])
        gyp[2], gyp[3] = lift.d_cr, lift.d_sr
        gp = lift.d_cr * y[2] + lift.d_sr * y[3] - lift.d_level
        gpp = -(cr * y[2] + sr * y[3]) * gg
    gf = float(gy @ f)
    sa = -(gy @ Yk + gp) / gf
    dy = Yk + np.outer(f, sa)
    inner = (Ykk + np.einsum("ra,b->rab", Ytk, sa) + np.einsum("rb,a->rab", Ytk, sa)
             + np.einsum("r,a,b->rab", f2, sa, sa))
    cross = np.einsum("rb,ra->ab", gyp, dy)
    sab = -(np.einsum("r,rab->ab", gy, inner) + cross + cross.T + gpp) / gf
    return sa, 0.5 * (sab + sab.T)


def kick_map2(y: np.ndarray, dy: np.ndarray, d2y: np.ndarray, kick: tuple) -> tuple:
    """``(y+, dy+, d2y+)``: the pitch-over kick of the state ``y`` (its velocity turned to
    ``90 deg - kick_deg`` at its speed) and its total first and second derivatives from those
    of ``y`` (``dy`` 4 x k, ``d2y`` 4 x k x k), ``kick = (kick_deg, its derivatives per
    degree)`` (linear in the keys)."""
    kick_deg, dk = kick
    u, w = float(y[2]), float(y[3])
    sp = math.hypot(u, w)
    c, s = cos_sin_deg(90.0 - kick_deg)
    d_sp = (u * dy[2] + w * dy[3]) / sp
    d2_sp = (np.outer(dy[2], dy[2]) + np.outer(dy[3], dy[3]) + u * d2y[2] + w * d2y[3]) / sp \
        - np.outer(d_sp, d_sp) / sp
    out, out2 = dy.copy(), d2y.copy()
    out[2] = c * d_sp + sp * s * _DEG * dk
    out[3] = s * d_sp - sp * c * _DEG * dk
    kk = _DEG ** 2 * np.outer(dk, dk)
    out2[2] = c * d2_sp + s * _DEG * _sym(d_sp, dk) - sp * c * kk
    out2[3] = s * d2_sp - c * _DEG * _sym(d_sp, dk) - sp * s * kk
    return turned(y, 90.0 - kick_deg), out, out2


def _sym(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.outer(a, b) + np.outer(b, a)


class LiftoffSecond:
    """The first arc of a flight that lifts off from a rail or rises to a kick, at second
    order: the ``first`` hook of :func:`~.second_arcs.arcs_hessian` (its call's arguments
    and result there).

    Parameters
    ----------
    case : Case
        The flight's case (its launch a rail or a rise).
    lift : LiftoffChain
        How the keys move the lift-off (:func:`~.liftoff_keys.liftoff_chain`).
    names : sequence of str
        The canonical keys, in the columns' order.
    events : sequence of Event
        The case's and the caller's events.
    tol : float
        The flight's tolerance.
    fly : callable, optional
        The numeric reference's arc flyer (:func:`liftoff_hessian`), None for method III.
    """

    def __init__(self, case: Case, lift: LiftoffChain, names: Sequence[str],
                 events: Sequence, tol: float, fly: Callable | None = None):
        self.fly = fly
        self.launch, self.form, self.lift = case.launch, liftoff_of(case.launch), lift
        self.keys, self.vehicle = tuple(names), case.stages[0].vehicle
        self.events, self.tol, self.alone = tuple(events), tol, len(plan(case)) == 1
        rail = case.launch.mode == "rail" and "launch.gamma_deg" in names
        self.d_gamma = np.array([1.0 if rail and n == "launch.gamma_deg" else 0.0
                                 for n in names])

    def __call__(self, arc, ac, at: Moving, quantities: tuple, second: tuple,
                 budget: tuple) -> tuple:
        (params, wrt), (order, left), (R, length2) = quantities, budget, second
        refuse_ramping(ac.params, self.keys, self.form)
        # (a linear schedule's first interval: the rail's A and cae from its angles)
        on_rail = _rail_body(self.vehicle, arc, ac, (params, R)) if arc.prm[I_VARY] else \
            (params, R)
        rprm, evt, t_stop, rows = self._rail(arc, at, params)
        launch_layer = int(rprm[I_LAYER])  # (the step loop moves it: in place)
        code = kernel_code(cont.RAIL, False, bool(arc.prm[I_MU]), Air("xa" in params, True)) \
            if "pa" in params or "xa" in params else arc_code(cont.RAIL, rprm, False)
        names = tuple(p for p in on_rail[0] if p in FORMULATIONS[code]().params)
        extra = ("cr", "sr") if self.d_gamma.any() else ()
        rwrt = names + extra + _STATE
        Qp, Rp = self._rail_rows(ac, on_rail, names, extra, rprm)
        la, T0 = self.launch, float(arc.prm[I_T0])
        span = (la.t0 - T0, t_stop - T0)
        if self.fly is None:
            job = cont.make_job(*span, self.tol, order, left, np.ones(4), 8, True)
            flown = fly_second(code, order, (at.y, rprm, job, evt), rwrt)
        else:  # (the numeric reference's, its stop the plain numeric flight's)
            stop = stop_row(self.form)
            stops = () if stop is None else (rail_event(stop[0], stop[1], 1.0, rprm),)
            flown = fly_rail_second(code, (at.y, rprm, span), rwrt, self.tol, self.events,
                                    stops)
            flown = flown[:6] + (rows if flown[6] == RELEASED else flown[6],)
        rates, fixed = arc_fixed((code, order, rprm), flown, rwrt, (Qp, Rp), at)
        ground, s, y, row = flown[0], flown[1], flown[2][:4], flown[6]
        # (method III's step loop moved rprm to the end's layer; DOP853 flew the launch's)
        _one_layer(launch_layer, rprm if self.fly is None else layered_prm(rprm, float(y[1])),
                   self.form)
        released = row == rows
        kicked = stop_row(self.form) is None and row < 0 and la.t0 + self.form.kick_time \
            <= arc.t_b
        if not (released or kicked):  # the arc's end, the ground or an event on the rail
            if row < 0 and not self.alone:
                raise InputError("launch", until_text(self.form), f"a {self.form.label} left "
                                 f"within the first burn, for its sensitivities (it was "
                                 f"still on at t = {la.t0 + s:.6g} s)")
            ds, d2s = end_motion((ground, row, y), fixed, rates, self.events,
                                 (ac.length, length2))
            dy, d2y = moved_end(fixed, rates, ds, d2s)
            return (row, s, Moving(y.copy(), dy, d2y, at.dt + ds, at.d2t + d2s),
                    (ds, d2s)), flown[5]
        ds, d2s = release_motion2(self.form, self.lift, rprm, (y, fixed, rates,
                                                              self.d_gamma))
        dy, d2y = moved_end(fixed, rates, ds, d2s)
        y_after, dy, d2y = (y, dy, d2y) if isinstance(self.form, Rail) else \
            kick_map2(y, dy, d2y, (self.form.kick_deg, self.lift.d_kick_deg))
        after = Moving(y_after, dy, d2y, at.dt + ds, at.d2t + d2s)
        crossed = [e for e in ev.jump(self.events, y, y_after) if e.terminal] \
            if isinstance(self.form, Rise) else []
        if crossed:  # a terminal event the kick's turn crosses: the end is the kick's
            return (2 + self.events.index(crossed[0]), s, after, (ds, d2s)), flown[5]
        free = self._free(arc, ac, (after, (params, wrt), (R, length2)), (s, ds, d2s),
                          (order, left - flown[5]))
        return free[0], flown[5] + free[1]

    def _rail(self, arc, at: Moving, params: tuple) -> tuple:
        """``(rail parameters, event table, t_stop, the release's row)`` of the first arc's
        constrained piece (as :class:`~.liftoff_arcs.LiftoffArcs` flies it)."""
        form, la = self.form, self.launch
        rprm = rail_prm(arc.prm, form.gamma_deg, la.x0, la.z0)
        names, _, evt = ev.build(self.events, series=True)
        stop = stop_row(form)
        t_stop = arc.t_b if stop is not None else min(arc.t_b, la.t0 + form.kick_time)
        if stop is not None:
            evt = np.vstack([evt, [*stop, 1.0, 1.0]])
        prm, evt = arc_event_table(evt, cont.RAIL, rprm, at.y, la.t0, t_stop)
        return prm, evt, t_stop, len(names)

    def _rail_rows(self, ac, moved: tuple, names: tuple, extra: tuple, rprm: np.ndarray
                   ) -> tuple:
        """``(Q, R)``: the first and second derivatives in the keys of the rail kernel's
        parameters ``names`` (among the flight's ``moved = (params, their R)``) and the
        rail's direction ``extra`` (``cr``, ``sr``, or none)."""
        params, R = moved
        nk = len(self.d_gamma)
        Q = [ac.params[PARAMS.index(p)] for p in names]
        Rr = [R[params.index(p)] for p in names]
        gg = _DEG ** 2 * np.outer(self.d_gamma, self.d_gamma)
        if extra:
            Q += [self.lift.d_cr, self.lift.d_sr]
            Rr += [-float(rprm[I_RCOS]) * gg, -float(rprm[I_RSIN]) * gg]
        return np.array(Q).reshape(len(Q), nk), np.array(Rr).reshape(len(Rr), nk, nk)

    def _free(self, arc, ac, start: tuple, release: tuple, budget: tuple) -> tuple:
        """``((row, s, end, (ds, d2s)), steps)`` of the free flight of the first arc from the
        lift-off ``start = (the state after it with its total derivatives, (params, wrt),
        (R, the arc length's d2s))``, ``release = (s_r, its ds, d2s)``: the saltation to the
        fixed-time derivatives at ``s_r`` (module docstring), then the second-order flight to
        the arc's end as any arc's (:func:`~.second_arcs.arc_end`)."""
        after, (params, wrt), second = start
        (s, ds, d2s), (order, left) = release, budget
        code, nk = code_of(arc.prm, params), len(ds)
        # the free flight's Jacobians at y+: its sensitivities' rates at S = [0 | e_z e_u e_w]
        S0 = np.zeros((4, len(wrt)))
        S0[1:, len(params):] = np.eye(3)
        here = layered_prm(arc.prm, float(after.y[1]))  # (the standard air: the kick's layer)
        f, f2, J = end_rates((code, order, here), wrt, s,
                             np.concatenate([after.y, S0.T.ravel()]))
        Qp = ac.params[[PARAMS.index(p) for p in params]].reshape(len(params), nk)
        Y = after.dy - np.outer(f, ds)
        Yt = J @ np.vstack([Qp, Y[1:]])
        Y2 = (after.d2y - np.einsum("ra,b->rab", Yt, ds) - np.einsum("rb,a->rab", Yt, ds)
              - np.einsum("r,a,b->rab", f2, ds, ds) - np.einsum("r,ab->rab", f, d2s))
        fixed = Moving(after.y, Y, Y2, after.dt - ds, after.d2t - d2s)
        length = arc.t_b - arc.prm[I_T0]
        if self.fly is not None:  # (the numeric reference's, from the lift-off's time s)
            flown, here = self.fly(code, (after.y, here, length, True), wrt, s)
        elif arc.prm[I_ATM] == 2.0:  # the standard atmosphere: layer by layer (.second_layers)
            flown, here = fly_layered(code, order, (after.y, here, length, (self.tol, left,
                                                                             True)),
                                      wrt, self.events, s0=s)
        else:
            job = cont.make_job(s, length, self.tol, order, left, np.ones(4), 8, True)
            flown = fly_second(code, order, (after.y, here, job, event_table(self.events,
                                                                            here)), wrt)
        return arc_end((code, order, here), flown, (params, wrt), ac, (fixed, second),
                       self.events), flown[5]


def _rail_body(vehicle, arc, ac, moved: tuple) -> tuple:
    """``moved = (params, R)`` of a ``VARYING`` arc with the rail's body quantities ``A =
    cd cos(al) + cl sin(al)`` and ``cae = cos(al + eps)`` added (their first rows the chain's
    ``ac``, their second from those of ``cd``, ``cl``, ``al``, ``ae``, constant over the
    lift-off; :func:`~.second_arcs.step_arc_pairs`' products)."""
    params, R = moved
    nk = len(ac.length)

    def first(q):
        return ac.params[PARAMS.index(q)]

    def second(q):
        return R[params.index(q)] if q in params else np.zeros((nk, nk))
    ca, sa = cos_sin_deg(arc.engine.alpha_deg)
    cae, sae = cos_sin_deg(arc.engine.alpha_deg + arc.engine.eps_deg)
    cd, cl = vehicle.cd, vehicle.cl
    d_al, d_ae = first("al"), first("ae")
    A = (_sym(first("cd"), -sa * d_al) + _sym(first("cl"), ca * d_al)
         - (cd * ca + cl * sa) * np.outer(d_al, d_al) + ca * second("cd") + sa * second("cl")
         + (cl * ca - cd * sa) * second("al"))
    C = -cae * np.outer(d_ae, d_ae) - sae * second("ae")
    keep = [q for q in params if q not in ("A", "cae")]
    return tuple(keep) + ("A", "cae"), np.concatenate(
        [np.array([second(q) for q in keep]).reshape(len(keep), nk, nk), [A, C]])


def _one_layer(start: int, rprm: np.ndarray, form) -> None:
    """Refuse a constrained piece in the standard atmosphere that ended in another layer than
    its ``start`` (``rprm``'s layer, which the step loop moved there: a boundary's second-
    order saltation on the rail is not composed)."""
    if rprm[I_ATM] == 2.0 and int(rprm[I_LAYER]) != start:
        raise InputError("launch", until_text(form), f"a {form.label} within the standard "
                         f"atmosphere's launch layer, for its second derivatives (it crossed "
                         f"a layer boundary)")
