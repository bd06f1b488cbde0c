"""Flight yardsticks (ps_guidance.flight.reference) on a coarse mesh (burn 1: one 20-point segment): what
must hold whatever the digits — the long-coast optimum beats the short-coast one, the short-coast yardstick
is held at the t_f of Rea's single-phase optimum, and a flight is judged against the basin it ended in."""
import pytest

from ps_guidance.flight import reference

COARSE = dict(points=20, segments=1)


@pytest.fixture(scope="module")
def optima():
    return (reference.converged_optimum("simplified", **COARSE),
            reference.long_coast_optimum("simplified", **COARSE))


def test_long_coast_beats_short_coast(optima):
    short, long = optima
    assert short.status in ("SOLVED", "ACCEPTABLE") and long.status in ("SOLVED", "ACCEPTABLE")
    assert short.basin == "short-coast" and short.tf_bound_active
    assert long.basin == "long-coast" and not long.tf_bound_active
    single, _ = reference._seed("simplified")
    assert short.final_time_s == pytest.approx(single.phase().tf, abs=0.1)
    assert long.final_time_s > 1300.0 and long.coast_s > short.coast_s > 0.0
    assert long.mass_fraction > short.mass_fraction
    # Rea's 20-node prediction (0.042077 at 956 s) sits between the two, within 1 %
    assert short.mass_fraction < 0.042077 < long.mass_fraction
    assert long.mass_fraction == pytest.approx(0.042077, rel=0.01)


def test_basin_of_a_flight(optima):
    short, long = optima
    assert reference.basin_optimum("simplified", long.final_time_s + 50.0, **COARSE) == long
    flight = reference.basin_optimum("simplified", 1003.0, **COARSE)
    assert flight.tf_bound_active and flight.final_time_s == pytest.approx(1000.0, abs=1e-6)
    assert short.mass_fraction < flight.mass_fraction < long.mass_fraction   # later t_f, more mass


def test_dispersed_truth_models_have_their_own_optimum(optima):
    """The yardstick of a dispersed flight: the optimum of the dispersed truth model (thrust, Isp, density).
    An Isp 1 % higher, with the same flight, is the rocket equation: ln m_f scales by 1/1.01 (measured:
    1.03175 against 1.03182). More thrust cuts the gravity loss, thinner air the drag loss."""
    import math
    _, long = optima
    assert reference.long_coast_optimum("simplified", model=reference.NOMINAL_MODEL, **COARSE) == long
    isp = reference.long_coast_optimum("simplified", model=(1.0, 1.01, 1.0), **COARSE)
    assert isp.model == (1.0, 1.01, 1.0) and isp.status in ("SOLVED", "ACCEPTABLE")
    assert isp.mass_fraction == pytest.approx(math.exp(math.log(long.mass_fraction) / 1.01), rel=1e-3)
    assert reference.long_coast_optimum("simplified", model=(1.02, 1.0, 1.0), **COARSE).mass_fraction > \
        long.mass_fraction * 1.003
    thin = reference.long_coast_optimum("simplified", model=(1.0, 1.0, 0.9), **COARSE).mass_fraction
    thick = reference.long_coast_optimum("simplified", model=(1.0, 1.0, 1.1), **COARSE).mass_fraction
    assert thin > long.mass_fraction * 1.005 and thick < long.mass_fraction * 0.995
    # a flight is judged on its own truth model, in the basin it ended in
    assert reference.basin_optimum("simplified", long.final_time_s, model=(1.0, 1.01, 1.0), **COARSE) == isp


def test_model_of_dispersions():
    from ps_guidance.models import Dispersions
    assert reference.model_of(None) == reference.NOMINAL_MODEL == reference.model_of(Dispersions())
    assert reference.model_of(Dispersions(thrust_scale=1.01, isp_scale=0.99, density_scale=1.1)) == (1.01, 0.99, 1.1)


def test_a_dispersed_flights_yardstick_flies_its_wind(optima):
    """The truth's wind is in the yardstick (session 13: along the easterly ascent a tail wind in the jet
    is worth ~0.02 % of final mass per m/s, which a still-air yardstick charged to guidance). A 30 m/s east
    jet raises the optimum, the same jet from the west lowers it by about as much; the still-air key of the
    same scales is the old yardstick."""
    from ps_guidance.models import EARTH_REA, Dispersions
    from ps_guidance.models.airdata import AltitudeWindProfile
    _, still = optima
    altitudes, shape = [0.0, 6e3, 12e3, 17e3, 25e3, 1e6], [0.0, 0.5, 1.0, 0.5, 0.0, 0.0]

    def jet(east):
        return Dispersions(wind=AltitudeWindProfile(altitudes, [east * s for s in shape], [0.0] * 6,
                                                    EARTH_REA.radius))

    tail_model, head_model = reference.model_of(jet(30.0)), reference.model_of(jet(-30.0))
    assert reference.has_wind(tail_model) and len(tail_model) == 4
    assert reference.model_of(jet(30.0), wind=False) == reference.NOMINAL_MODEL
    tail = reference.long_coast_optimum("simplified", model=tail_model, **COARSE)
    head = reference.long_coast_optimum("simplified", model=head_model, **COARSE)
    assert tail.status in ("SOLVED", "ACCEPTABLE") and head.status in ("SOLVED", "ACCEPTABLE")
    gain, loss = tail.mass_fraction / still.mass_fraction - 1, 1 - head.mass_fraction / still.mass_fraction
    assert 0.003 < gain < 0.008 and 0.003 < loss < 0.008        # measured: +0.528 % / -0.542 %
    assert gain == pytest.approx(loss, rel=0.2)
    assert reference.basin_optimum("simplified", tail.final_time_s, model=tail_model, **COARSE) == tail
