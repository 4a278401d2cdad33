"""Constitutive laws of the damper elements: limits, continuity and derivatives."""

import math

import numpy as np
import pytest

from shockenv.damper import elements as el

RHO, MU = 870.0, 0.013


def _fd(fn, x, h):
    return (fn(x + h)[0] - fn(x - h)[0]) / (2 * h)


class TestOrifice:
    area, d_h, delta, cd = 5.78e-6, 0.535e-3, 0.157, 0.611

    def flow(self, dp):
        return el.orifice_flow(dp, self.area, self.d_h, self.delta, self.cd, RHO, MU)

    def test_turbulent_asymptote_is_the_orifice_equation(self):
        dp = 2e5  # far above the transition (~200 Pa): Eq. 2.91 with Cd = 0.611
        q, _ = self.flow(dp)
        assert q == pytest.approx(self.cd * self.area * math.sqrt(2 * dp / RHO), rel=1e-12)

    def test_laminar_asymptote_is_delta_sqrt_re(self):
        dp = 10.0
        q, dq = self.flow(dp)
        re = RHO * self.d_h * (q / self.area) / MU
        cd = q / (self.area * math.sqrt(2 * dp / RHO))
        assert cd == pytest.approx(self.delta * math.sqrt(re), rel=1e-9)  # Eq. 2.92
        assert dq == pytest.approx(q / dp, rel=1e-12)  # linear in dp

    def test_transition_pressure_matches_thesis_normalised_value(self):
        # Eq. 2.100: the transitional normalised pressure of a slit orifice is ~614
        k_lam = 2 * self.delta**2 * self.area * self.d_h / MU
        k_turb = self.cd * self.area * math.sqrt(2 / RHO)
        p_t = (k_turb / k_lam) ** 2
        p_norm = p_t / ((MU / self.d_h) ** 2 / (2 * RHO))
        assert p_norm == pytest.approx(614, rel=0.01)

    def test_continuous_odd_and_monotone(self):
        dps = np.concatenate([-np.logspace(6, -2, 300), [0.0], np.logspace(-2, 6, 300)])
        qs = np.array([self.flow(d)[0] for d in dps])
        assert np.all(np.diff(qs) > 0)
        assert self.flow(-123.0)[0] == -self.flow(123.0)[0]

    @pytest.mark.parametrize("dp", [5.0, 150.0, 3e3, 4e5, -2e4])
    def test_derivative(self, dp):
        assert self.flow(dp)[1] == pytest.approx(_fd(self.flow, dp, 1e-4 * abs(dp)), rel=1e-5)

    def test_no_area_no_flow(self):
        assert el.orifice_flow(1e5, 0.0, self.d_h, self.delta, self.cd, RHO, MU) == (0.0, 0.0)


class TestBlowOff:
    p_bo, k_open, circ = 0.2e6, 3.0 * 9.83e-8 * 3.23e-4, 2 * math.pi * 0.0101

    def flow(self, po):
        return el.blow_off_flow(po, self.p_bo, self.k_open, self.circ, 0.157, 0.611, RHO, MU)

    def test_closed_below_blow_off(self):
        assert self.flow(0.199e6) == (0.0, 0.0)

    def test_opens_continuously(self):
        assert self.flow(self.p_bo + 1e-3)[0] < 1e-12

    def test_gap_area_grows_with_pressure(self):
        po = 0.5e6
        q, _ = self.flow(po)
        y_b = self.k_open * (po - self.p_bo)  # Eqs. 2.121-2.123, corrected
        assert q == pytest.approx(0.611 * self.circ * y_b * math.sqrt(2 * po / RHO), rel=1e-12)

    @pytest.mark.parametrize("po", [0.2e6 + 50.0, 0.21e6, 0.6e6, 2e6])
    def test_derivative(self, po):
        h = 1e-3 * (po - self.p_bo)
        assert self.flow(po)[1] == pytest.approx(_fd(self.flow, po, h), rel=1e-5)


class TestPortLoss:
    area = math.pi / 4 * 0.004**2
    c_lam = 1.45 * MU / (RHO * 0.004)

    def loss(self, q, inlet=(1.5, 0.75)):
        return el.port_loss(q, self.area, self.c_lam, inlet[0], inlet[1], RHO)

    def test_hagen_poiseuille_at_low_flow(self):
        q = 1e-9
        dp, _ = self.loss(q)
        length, d = 1.45 * 0.004, 0.004
        v = q / self.area
        assert dp == pytest.approx(32 * MU * length * v / d**2, rel=1e-3)  # 64/Re friction factor

    def test_high_reynolds_tends_to_sharp_inlet_coefficient(self):
        v = 2000.0  # Re ~ 5e5, (L/D)/Re -> 0: K -> 1.5 (Eq. 2.79)
        dp, _ = self.loss(v * self.area)
        k = dp / (0.5 * RHO * v * v)
        assert k == pytest.approx(1.5 + 13.74 * math.sqrt(1.45 / (RHO * 0.004 * v / MU)), rel=2e-3)

    def test_matches_bender_interpolation(self):
        for v in (0.3, 1.8, 12.0):
            re = RHO * 0.004 * v / MU
            z = 1.45 / re
            k = 1.5 + 13.74 * math.sqrt(z) + (0.75 + 64 * z - 13.74 * math.sqrt(z)) / (1 + 0.00018 / z**2)
            assert self.loss(v * self.area)[0] == pytest.approx(0.5 * RHO * k * v * v, rel=1e-12)

    @pytest.mark.parametrize("q", [1e-8, 1e-6, 2.3e-5, 1e-4])
    def test_derivative(self, q):
        assert self.loss(q)[1] == pytest.approx(_fd(self.loss, q, 1e-5 * q), rel=1e-5)


class TestChamberCompliance:
    v, beta_l, beta_c = 3.24e-4, 1.52e9, 12.05e9

    def test_oil_and_tube_only(self):
        c, dc = el.chamber_compliance(2e6, self.v, 0.0, self.beta_l, self.beta_c, 1.4, 101325.0, 1e3)
        assert c == pytest.approx(self.v / self.beta_l + self.v / self.beta_c)  # Eqs. 2.20, 2.23, 2.33
        assert dc == 0.0

    def test_air_bubbles_isentropic(self):
        air0 = 0.05 * self.v
        p = 2e6
        c, dc = el.chamber_compliance(p, self.v, air0, self.beta_l, self.beta_c, 1.4, 101325.0, 1e3)
        v_air = air0 * (101325.0 / p) ** (1 / 1.4)  # Eq. 2.27
        expected = (self.v - v_air) / self.beta_l + v_air / (1.4 * p) + self.v / self.beta_c
        assert c == pytest.approx(expected, rel=1e-12)
        fd = (el.chamber_compliance(p * 1.0001, self.v, air0, self.beta_l, self.beta_c, 1.4, 101325.0, 1e3)[0]
              - el.chamber_compliance(p * 0.9999, self.v, air0, self.beta_l, self.beta_c, 1.4, 101325.0, 1e3)[0]) / (2e-4 * p)
        assert dc == pytest.approx(fd, rel=1e-6)

    def test_thesis_appendix_b_compliances(self):
        # App. B: C_r = 2.13e-13 m^5/N for the oil alone
        assert 3.24e-4 / 1.52e9 == pytest.approx(2.13e-13, rel=0.01)


class TestFriction:
    def test_within_one_percent_of_dynamic_at_decay_speed(self):
        decay = math.log(5.0 / 0.5) / 0.05  # as packed for F_s = 55, F_d = 50, 0.05 m/s
        f, _ = el.sliding_friction(0.05, 55.0, 50.0, decay, 0.0)
        assert f == pytest.approx(50.0 * 1.01, rel=1e-12)

    def test_opposes_motion_and_starts_at_static(self):
        f, _ = el.sliding_friction(-1e-9, 55.0, 50.0, 46.0, 0.0)
        assert f == pytest.approx(-55.0, rel=1e-6)

    def test_derivative(self):
        fn = lambda v: el.sliding_friction(v, 55.0, 50.0, 46.0, 300.0)
        assert fn(0.01)[1] == pytest.approx(_fd(fn, 0.01, 1e-6), rel=1e-6)


def test_gas_is_adiabatic():
    p, dp = el.gas_pressure(25e-6, 2e6, 50e-6, 1.4)
    assert p == pytest.approx(2e6 * 2**1.4)  # Eq. 2.164
    assert dp == pytest.approx(-1.4 * p / 25e-6)
