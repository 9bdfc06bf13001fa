"""Exact sensitivities against central finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from strategies import random_bicycle

import bikecore
from bikecore.eig import modes
from bikecore.sensitivity import eigenvalue_sensitivities, speed_sensitivities
from bikecore.speeds import critical_speeds

FIELDS = ("weave", "weave_frequency", "capsize", "bifurcation")


def _finite_difference(vec, name, field, h):
    i = bikecore.PARAMETERS.index(name)
    step = h * max(1.0, abs(vec[i]))
    up, down = vec.copy(), vec.copy()
    up[i] += step
    down[i] -= step
    return (getattr(critical_speeds(up), field)
            - getattr(critical_speeds(down), field)) / (2 * step)


@pytest.mark.parametrize("field", FIELDS)
def test_speed_sensitivities_match_finite_differences(benchmark, field):
    vec = bikecore.parameter_vector(benchmark)
    exact = getattr(speed_sensitivities(vec), field)
    for name in bikecore.PARAMETERS:
        fd = _finite_difference(vec, name, field, 1e-6)
        assert exact[name] == pytest.approx(fd, rel=1e-5, abs=1e-7), name


def test_speed_sensitivities_on_random_bicycles():
    rng = np.random.default_rng(11)
    checked = 0
    while checked < 20:
        vec = bikecore.parameter_vector(random_bicycle(rng))
        sens = speed_sensitivities(vec)
        if sens.weave is None or sens.capsize is None:
            continue
        checked += 1
        for field in ("weave", "capsize"):
            for name in ("w", "c", "lam", "mB", "zB", "IBxz", "rF", "IFyy"):
                fd = _finite_difference(vec, name, field, 1e-6)
                exact = getattr(sens, field)[name]
                assert exact == pytest.approx(fd, rel=1e-4, abs=1e-6), (field, name)


def test_eigenvalue_sensitivities_match_finite_differences(benchmark):
    vec = bikecore.parameter_vector(benchmark)
    speeds = [2.0, 5.0, 8.0]
    m = modes(vec, speeds)
    exact = eigenvalue_sensitivities(vec, speeds, m.eigenvalues)
    for i, name in enumerate(bikecore.PARAMETERS):
        step = 1e-6 * max(1.0, abs(vec[i]))
        up, down = vec.copy(), vec.copy()
        up[i] += step
        down[i] -= step
        mu, md = modes(up, speeds), modes(down, speeds)
        fd = (mu.eigenvalues - md.eigenvalues) / (2 * step)
        np.testing.assert_allclose(exact[:, :, i], fd, rtol=1e-5, atol=1e-6,
                                   err_msg=name)


def test_standard_deviations(benchmark):
    sens = speed_sensitivities(benchmark)
    sd = sens.standard_deviations({"c": 0.01, "lam": 0.002})
    expected = np.hypot(sens.weave["c"] * 0.01, sens.weave["lam"] * 0.002)
    assert sd["weave"] == pytest.approx(expected)
    assert sens.standard_deviations({})["capsize"] == 0.0
    with pytest.raises(bikecore.ParameterError, match="uncertainty of c = -1"):
        sens.standard_deviations({"c": -1.0})
    # Nothing is squared: huge standard deviations give finite ones, or an error.
    assert sens.standard_deviations({"c": 1e300})["weave"] == pytest.approx(
        abs(sens.weave["c"]) * 1e300)
    with pytest.raises(bikecore.ParameterError) as err:
        sens.standard_deviations({"c": 1e308})
    assert str(err.value) == (
        "uncertainties c = 1e+308: the standard deviation they give the weave speed is inf, "
        "not a finite number: give standard deviations within the rule of scale "
        "(bikecore.parameters.scale.uncertainty_bound)")
    assert err.value.section == "uncertainties"
