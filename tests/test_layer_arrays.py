"""The array forms that a sweep's chain uses for many points at once are their scalar forms'
numbers, to the bit: the standard atmosphere's layer of an altitude (on and beside every
boundary, either way, NaN and infinities), an arc's start layer, the thrust lost to the
ambient pressure (both atmospheres, with and without an exit area)."""

import math

import numpy as np

import gravturn as gt
from gravturn.caseio import case_from_dict, case_to_dict
from gravturn.dynamics import thrust_loss, thrust_losses
from gravturn.flight.layers import start_layer, start_layers
from gravturn.flight.plan import plan
from gravturn.layout import I_XA
from gravturn.model.atmosphere import US76_LAYERS, layer_index, layer_indices


def _altitudes():
    z = [-1e3, -0.0, 0.0, 1.0, 5e5, 1e7, math.inf, -math.inf, math.nan]
    for lay in US76_LAYERS[:-1]:
        b = lay.z_hi
        z += [b, math.nextafter(b, -math.inf), math.nextafter(b, math.inf), b - 1.0, b + 1.0]
    return np.array(z)


def test_layer_indices_are_layer_index_at_every_altitude_either_way():
    z = _altitudes()
    for rising in (True, False):
        assert layer_indices(z, rising).tolist() == [layer_index(float(x), rising) for x in z]
    rising = np.arange(z.size) % 2 == 0
    assert layer_indices(z, rising).tolist() == [layer_index(float(x), bool(r))
                                                 for x, r in zip(z, rising)]


def test_start_layers_are_start_layer_of_each_arc():
    rng = np.random.default_rng(2)
    z = _altitudes()
    Y = np.column_stack([np.zeros(z.size), z, rng.normal(0, 100, z.size),
                         rng.choice([-50.0, 0.0, -0.0, 50.0], z.size)])
    t0, t_stop = rng.uniform(0, 10, z.size), rng.uniform(-10, 20, z.size)
    assert start_layers(Y, t0, t_stop).tolist() == [
        start_layer(y, float(a), float(b)) for y, a, b in zip(Y, t0, t_stop)]


def test_thrust_losses_are_thrust_loss_of_each_row():
    """Every arc of the orbital preset (us76, nozzles; a coast without one), of the paper's
    vehicle with a nozzle in the exponential atmosphere and without one, rows with and
    without an exit area mixed, at altitudes on and beside every layer boundary."""
    d = case_to_dict(gt.preset("paper"))
    d["vehicle"]["exit_area"] = 2.0
    cases = (gt.load_case("examples/circular_orbit.toml"), case_from_dict(d),
             gt.preset("paper"))
    z = _altitudes()
    z = z[np.isfinite(z)]
    for case in cases:
        for arc in plan(case, None):
            P = np.tile(arc.prm, (z.size, 1))
            P[::3, I_XA] = 0.0  # (rows without a nozzle beside)
            assert thrust_losses(P, z).tolist() == [thrust_loss(p, float(x))
                                                    for p, x in zip(P, z)]
