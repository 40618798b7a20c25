"""The case: environment, vehicle (or stages), launch and events, with the derived parameters of
the paper's Table 1 under the paper's names."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from ..errors import MISSING, InputError
from .environment import Environment
from .events import Event
from .launch import Launch
from .stage import Stage
from .vehicle import Vehicle


@dataclass(frozen=True, kw_only=True, slots=True, weakref_slot=True)
class Case:
    """One gravity-turn problem: environment, vehicle and launch state.

    The properties are the derived parameters of the paper's Table 1, with the paper's names.
    """

    environment: Environment = field(default_factory=Environment)
    vehicle: Vehicle | None = None
    launch: Launch = field(default_factory=Launch)
    stages: tuple[Stage, ...] = ()
    name: str = ""
    #: Events located on every flight of the case (:class:`gravturn.Event`; ``[[event]]``
    #: tables of a case file), before those passed to :func:`gravturn.simulate`.
    events: tuple[Any, ...] = ()
    # kernel parameter vector, packed once on first use (see gravturn.dynamics.pack), and the
    # prepared kernel inputs of simulate's fast path, by (method, tol, max_steps)

    def __post_init__(self) -> None:
        for fname, typ in (("environment", Environment), ("launch", Launch)):
            if not isinstance(getattr(self, fname), typ):
                raise InputError(fname, type(getattr(self, fname)).__name__,
                                 f"a gravturn.{typ.__name__}")
        if not isinstance(self.name, str):
            raise InputError("name", self.name, "a str (the case's name)")
        try:
            self.name.encode("utf-8")
        except UnicodeEncodeError:
            raise InputError("name", self.name, "Unicode text (no lone surrogates), the "
                             "case's name as a case file can hold it") from None
        if not isinstance(self.stages, (tuple, list)):
            raise InputError("stages", type(self.stages).__name__,
                             "a tuple or list of gravturn.Stage (one or more stages)")
        stages = tuple(self.stages)
        for k, st in enumerate(stages):
            if not isinstance(st, Stage):
                raise InputError(f"stages[{k + 1}]", type(st).__name__, "a gravturn.Stage")
        if self.vehicle is not None and not isinstance(self.vehicle, Vehicle):
            raise InputError("vehicle", type(self.vehicle).__name__, "a gravturn.Vehicle")
        if self.vehicle is not None and stages:
            if stages[0].vehicle != self.vehicle:
                raise InputError("vehicle/stages", "both given",
                                 "a single vehicle or a list of stages, not both")
        elif self.vehicle is not None:
            stages = (Stage(vehicle=self.vehicle),)
        elif not stages:
            raise InputError("vehicle", MISSING, "a gravturn.Vehicle (or stages)")
        for k, st in enumerate(stages):
            if k > 0:
                prev = stages[k - 1]
                avail = prev.vehicle.m1 - prev.jettison_mass
                if abs(st.vehicle.m0 - avail) > 1e-9 * avail:
                    raise InputError(f"stage.{k + 1}.m0", st.vehicle.m0,
                                     f"m1 - jettison_mass of stage {k} = {avail:.10g} (kg)",
                                     "the mass at ignition follows from the previous stage")
        object.__setattr__(self, "stages", stages)
        object.__setattr__(self, "vehicle", stages[0].vehicle)
        self._check_acting_thrust()
        if self.events != ():
            if not isinstance(self.events, (tuple, list)):
                raise InputError("events", type(self.events).__name__,
                                 "a tuple or list of gravturn.Event")
            names: set[str] = set()
            for k, e in enumerate(self.events):
                if not isinstance(e, Event):
                    raise InputError(f"events[{k + 1}]", type(e).__name__, "a gravturn.Event")
                if e.name in names:  # results are looked up by name
                    raise InputError(f"events[{k + 1}].name", e.name, "a name no other event "
                                     "of the case has")
                names.add(e.name)
            object.__setattr__(self, "events", tuple(self.events))

    @property
    def layered_air(self) -> bool:
        """The flight needs the kernels of the layered atmosphere: the standard atmosphere, or
        an engine with an exit area (thrust against ambient pressure)."""
        return self.environment.us76 or any(st.vehicle.exit_area for st in self.stages)

    def _check_acting_thrust(self) -> None:
        """Refuse a first stage whose thrust at launch, ``thrust - p(z0) exit_area``, is
        negative (the later stages ignite where the pressure is not known before flight)."""
        st = self.stages[0]
        ae = st.vehicle.exit_area
        if not ae:
            return
        z0 = self.launch.z0
        thrust = st.intervals()[0][2]["thrust"]
        p = self.environment.pressure(z0, z0)
        if acting_thrust_negative(thrust, p, ae):
            field = "vehicle.exit_area" if len(self.stages) == 1 else "stage.1.exit_area"
            raise InputError(field, ae, f"0 <= exit_area <= thrust / p(z0) = "
                             f"{thrust / p:.6g} (m^2)",
                             f"the thrust acting at launch, thrust - p(z0) exit_area = "
                             f"{thrust:.6g} - {p:.6g} * {ae:.6g} N, would be negative")

    # --- Table 1, calculated parameters -------------------------------------------------------
    @property
    def m_star(self) -> float:
        """Reference mass ``m* = rho0 S ell``, eq (14b), kg."""
        return self.environment.rho0 * self.vehicle.area * self.environment.scale_height

    @property
    def a(self) -> float:
        """Weight parameter ``a = m0^2 g / (c^2 ell)``, eq (12a)."""
        v, e = self.vehicle, self.environment
        return v.m0 ** 2 * e.g / (v.mass_flow ** 2 * e.scale_height)

    @property
    def b(self) -> float:
        """Thrust parameter ``b = m0 T / (c^2 ell)``, eq (13b)."""
        v, e = self.vehicle, self.environment
        return v.m0 * v.thrust / (v.mass_flow ** 2 * e.scale_height)

    @property
    def f(self) -> float:
        """Aerodynamic parameter ``f = m* / (2 m0)``, eq (14c)."""
        return self.m_star / (2.0 * self.vehicle.m0)

    @property
    def t_star(self) -> float:
        """Reference time ``t* - t0 = m0/c`` (burn time if all mass were propellant), s."""
        return self.vehicle.m0 / self.vehicle.mass_flow

    @property
    def v_star(self) -> float:
        """Reference velocity ``v* = c ell / m0``, eq (18a), m/s."""
        return self.vehicle.mass_flow * self.environment.scale_height / self.vehicle.m0

    @property
    def b_ij(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Dimensionless thrust matrix ``b R(alpha + eps)``, eq (13a)."""
        c, s = self.vehicle.thrust_cos_sin
        b = self.b
        return ((b * c, -b * s), (b * s, b * c))

    @property
    def f_ij(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Dimensionless aerodynamic matrix ``f F_ij``, eq (14a)."""
        A, B = self.vehicle.aero_AB
        f = self.f
        return ((f * A, f * B), (-f * B, f * A))

    @property
    def burn_time(self) -> float:
        """Burn time ``t1 - t0`` of the first stage (with its schedule), s."""
        return self.stages[0].exhaust_time

    @property
    def t1(self) -> float:
        """Burn-out (propellant exhausted) time of the first stage, s."""
        return self.launch.t0 + self.burn_time

    @property
    def t_final(self) -> float:
        """End of the flight plan: the last stage's burn-out plus its coast, if every stage
        ignites on time, s."""
        t = self.launch.t0
        for k, st in enumerate(self.stages):
            t += st.exhaust_time
            if k < len(self.stages) - 1 or st.coast_time:
                t += st.coast_time
        return t

    @property
    def display_name(self) -> str:
        """The name as reports print it: control characters escaped (a name may hold any
        text; a newline or an ANSI escape must not reach a terminal raw), "case" if empty."""
        if not self.name:
            return "case"
        return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii")
                       for c in self.name)

    @property
    def single_stage(self) -> bool:
        """True for one stage with no schedule and no coast (the paper's setting)."""
        st = self.stages
        return (len(st) == 1 and not st[0].schedule and not st[0].pitch
                and st[0].coast_time == 0.0)

    @property
    def mu1(self) -> float:
        """Residual mass fraction at burn-out ``m1/m0``, eq (23)."""
        return self.vehicle.m1 / self.vehicle.m0

    @property
    def tau1(self) -> float:
        """Burned mass fraction at burn-out ``1 - m1/m0``, eq (11a)."""
        return self.vehicle.propellant_mass / self.vehicle.m0

    @property
    def ideal_delta_v(self) -> float:
        """Ideal velocity increment of the first stage (the paper's vehicle), m/s: the rocket
        equation ``(T/c) ln(m0/m1)`` without a schedule, else :attr:`Stage.ideal_delta_v`
        (over its schedule); :attr:`total_ideal_delta_v` sums every stage."""
        st = self.stages[0]
        if not st.schedule and not st.pitch:
            return self.vehicle.exhaust_velocity * math.log(self.vehicle.m0 / self.vehicle.m1)
        return st.ideal_delta_v

    @property
    def total_ideal_delta_v(self) -> float:
        """Ideal velocity increment of the whole vehicle, m/s: :attr:`Stage.ideal_delta_v`
        summed over the stages (no gravity, drag or steering losses)."""
        return sum(st.ideal_delta_v for st in self.stages)

    def table1(self) -> dict[str, float]:
        """The calculated parameters of Table 1 as a flat dict keyed by the paper's symbols."""
        (b11, b12), (b21, b22) = self.b_ij
        (f11, f12), (f21, f22) = self.f_ij
        return {
            "m_star": self.m_star, "a": self.a, "b": self.b, "f": self.f,
            "t_star": self.t_star, "v_star": self.v_star, "burn_time": self.burn_time,
            "mu1": self.mu1, "b11": b11, "b12": b12, "b21": b21, "b22": b22,
            "f11": f11, "f12": f12, "f21": f21, "f22": f22,
        }

    def replace(self, **sections: Any) -> "Case":
        """A copy with whole sections replaced.

        Parameters
        ----------
        **sections
            Any of ``environment=``, ``launch=``, ``name=``, ``events=``, ``vehicle=`` (the vehicle of the
            first stage; a single-vehicle case stays one, a staged case keeps its schedule,
            jettison and coast and its later stages) and ``stages=`` (the whole list of stages;
            the vehicle follows from the first).

        Returns
        -------
        Case
            The new case, validated like any other.

        Raises
        ------
        InputError
            For an unknown section, or a section that does not validate.
        """
        import dataclasses
        known = ("environment", "vehicle", "launch", "stages", "name", "events")
        for key in sections:
            if key not in known:
                raise InputError(f"Case.replace({key}=...)", sections[key],
                                 "keyword arguments " + ", ".join(known))
        if "vehicle" in sections and "stages" not in sections:
            veh = sections["vehicle"]
            if not isinstance(veh, Vehicle):
                raise InputError("vehicle", type(veh).__name__, "a gravturn.Vehicle")
            first = dataclasses.replace(self.stages[0], vehicle=veh)
            sections["stages"] = (first,) + self.stages[1:]
        elif "stages" in sections and "vehicle" not in sections:
            sections["vehicle"] = None
        return dataclasses.replace(self, **sections)



def acting_thrust_negative(thrust, pressure: float, exit_area: float):
    """Whether the thrust acting, ``thrust - pressure exit_area``, is negative (numbers, or
    arrays of thrusts: the sweeps' family checks its points with it)."""
    return thrust - pressure * exit_area < 0.0
