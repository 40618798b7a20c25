"""A set of sane vehicles for cross-checks (raw case dicts in the TOML layout)."""

import truth

UPPER_STAGE = dict(
    environment=dict(g=9.81, rho0=3.1e-4, scale_height=7200.0),  # rho0: density at z0 = 60 km
    vehicle=dict(m0=2.0e4, thrust=3.0e5, mass_flow=100.0, propellant_mass=1.5e4, area=4.0,
                 cd=0.3, cl=0.1, alpha_deg=5.0, eps_deg=-1.0),
    launch=dict(t0=10.0, x0=1000.0, z0=6.0e4, speed=2000.0, gamma_deg=20.0))

SOUNDING = dict(
    environment=dict(g=9.81, rho0=1.225, scale_height=8000.0),
    vehicle=dict(m0=1000.0, thrust=3.0e4, mass_flow=12.0, propellant_mass=600.0, area=0.2,
                 cd=0.4, cl=0.0, alpha_deg=0.0, eps_deg=0.0),
    launch=dict(t0=0.0, x0=0.0, z0=0.0, speed=30.0, gamma_deg=85.0))

REGULAR = {
    "table1_alpha2": truth.case_dict(alpha_deg=2.0),
    "no_lift_85deg": truth.case_dict(cl=0.0, gamma_deg=85.0),
    "lift_negative_alpha": truth.case_dict(alpha_deg=-3.0, cl=0.25, gamma_deg=86.0),
    "thrust_vector_eps": truth.case_dict(alpha_deg=1.0, eps_deg=2.5, gamma_deg=82.0),
    "negative_eps_fast_start": truth.case_dict(alpha_deg=0.5, eps_deg=-1.5, speed=300.0,
                                               gamma_deg=70.0),
    "upper_stage_60km": UPPER_STAGE,
    "sounding_rocket": SOUNDING,
}

IMPACT = {
    "low_thrust_30deg": truth.case_dict(thrust=8.0e6, gamma_deg=30.0, alpha_deg=2.0),
    "low_thrust_10deg": truth.case_dict(thrust=9.0e6, gamma_deg=10.0, alpha_deg=2.0),
    "downward_lift": truth.case_dict(thrust=7.0e6, gamma_deg=45.0, alpha_deg=-4.0, cl=0.3),
}
