"""Vehicle data: loading, units, bad files, and the surrogate moment model's authority."""

import numpy as np
import pytest
from scipy.optimize import linprog, lsq_linear

from rlv_igc.errors import DataFileError, DimensionError
from rlv_igc.vehicle import SURFACES, MomentModel
from rlv_igc.vehicle import DEFAULT_VEHICLE_PATH, EXPECTED_UNITS, load_vehicle

VEH = load_vehicle()
TEXT = DEFAULT_VEHICLE_PATH.read_text()


def test_paper_inertia_and_betts_mass():
    # Sect. 4 of the paper; Betts (2010) p. 248.
    assert (VEH.Ixx, VEH.Iyy, VEH.Izz, VEH.Ixz) == (434270.0, 961200.0, 1131541.0, 17880.0)
    assert VEH.inertia[0, 2] == VEH.inertia[2, 0] == -17880.0
    assert VEH.inertia[0, 1] == VEH.inertia[1, 2] == 0.0
    assert VEH.mass == pytest.approx(203000.0 / 32.174, rel=1e-15)
    assert VEH.S == 2690.0 and VEH.R_E == 20902900.0 and VEH.mu == 0.14076539e17
    assert VEH.Omega == 7.2921159e-5


def test_degrees_converted_to_radians():
    np.testing.assert_allclose(VEH.delta_max, np.deg2rad(40.0), rtol=1e-15)
    np.testing.assert_allclose(VEH.delta_min, -np.deg2rad(40.0), rtol=1e-15)
    assert VEH.alpha_max == pytest.approx(np.deg2rad(45.0))
    assert VEH.surfaces == SURFACES


def test_replace_returns_modified_copy():
    v2 = VEH.replace(Omega=0.0)
    assert v2.Omega == 0.0 and VEH.Omega > 0.0


def _load_text(tmp_path, text):
    p = tmp_path / "v.toml"
    p.write_text(text)
    return load_vehicle(p)


def test_missing_field(tmp_path):
    text = TEXT.replace("[inertia.Ixz]", "[inertia.Ixz_typo]")
    with pytest.raises(DataFileError, match="lacks the field 'inertia.Ixz'"):
        _load_text(tmp_path, text)


def test_wrong_unit(tmp_path):
    # metres convert (tests/test_units.py); a mass where a length belongs does not
    text = TEXT.replace('value = 20902900.0\nunit = "ft"', 'value = 6371000.0\nunit = "kg"')
    with pytest.raises(DataFileError, match="'earth.R_E' expects a length \\(internal unit 'ft'\\); "
                                            "found unit 'kg', a mass"):
        _load_text(tmp_path, text)


def test_convertible_unit_is_converted(tmp_path):
    text = TEXT.replace('value = 7.2921159e-5\nunit = "rad/s"', 'value = 4.178074e-3\nunit = "deg/s"')
    v = _load_text(tmp_path, text)
    assert v.Omega == pytest.approx(7.2921159e-5, rel=1e-6)


def test_missing_source(tmp_path):
    text = TEXT.replace('source = "[Betts] p. 248: S = 2690 ft^2"', 'source = ""')
    with pytest.raises(DataFileError, match="'geometry.S' needs a citation or 'surrogate: <reason>'"):
        _load_text(tmp_path, text)


def test_bare_surrogate_without_reason(tmp_path):
    text = TEXT.replace('source = "[Betts] p. 248: S = 2690 ft^2"', 'source = "surrogate"')
    with pytest.raises(DataFileError, match="needs a citation or 'surrogate: <reason>'"):
        _load_text(tmp_path, text)


def test_nan_value(tmp_path):
    text = TEXT.replace("value = 2690.0", "value = nan")
    with pytest.raises(DataFileError, match="'geometry.S' must be finite"):
        _load_text(tmp_path, text)


def test_not_toml_and_missing_file(tmp_path):
    with pytest.raises(DataFileError, match="not valid TOML"):
        _load_text(tmp_path, "this is = = not toml")
    with pytest.raises(DataFileError, match="not found"):
        load_vehicle(tmp_path / "nope.toml")


def test_wrong_surface_names(tmp_path):
    text = TEXT.replace('"RR", "LR"]', '"RR", "XX"]')
    with pytest.raises(DataFileError, match="surfaces.names must be"):
        _load_text(tmp_path, text)


def test_unknown_aero_model(tmp_path):
    with pytest.raises(DataFileError, match="model must be 'betts' or 'table'; found 'magic'"):
        _load_text(tmp_path, TEXT.replace('model = "betts"', 'model = "magic"'))


def test_moment_model_bad_B():
    with pytest.raises(DimensionError, match=r"B must have shape \(3, 8\); found \(3, 7\)"):
        MomentModel(0, 0, 0, 0, 0, 0, 0, 0, 0, np.zeros((3, 7)), 1.0, 1.0)


def test_every_expected_field_is_loaded():
    # every numeric field of the schema but the alternative to the weight (mass.mass) and the
    # actuators' (the shipped vehicle has ideal surfaces)
    actuator = {k for k in EXPECTED_UNITS if k.startswith(("actuator.", "rcs."))}    # and no jets
    assert actuator and set(EXPECTED_UNITS) - {"mass.mass"} - actuator <= set(VEH.sources)


# --- the surrogate moment model: physics signs, trim and authority -----------------

def test_control_effectiveness_signs_follow_physics():
    B = VEH.moments.B
    REI, REO, LEI, LEO, RF, LF, RR, LR = range(8)
    assert np.all(B[1, :6] < 0)                 # elevon/flap down: nose down
    assert np.all(B[1, 6:] == 0)                # rudders do not pitch
    assert np.all(B[0, [REI, REO, RF]] < 0) and np.all(B[0, [LEI, LEO, LF]] > 0)   # right down: roll left
    np.testing.assert_allclose(B[0, [REI, REO, RF]], -B[0, [LEI, LEO, LF]])        # mirror symmetry
    np.testing.assert_allclose(B[2, [REI, REO]], -B[2, [LEI, LEO]])
    assert np.all(B[2, [RR, LR]] < 0) and np.all(B[0, [RR, LR]] > 0)               # rudders: yaw + roll coupling
    mm = VEH.moments
    assert mm.Cm_alpha < 0 and mm.Cm_q < 0 and mm.Cl_p < 0 and mm.Cn_r < 0 and mm.Cn_beta > 0


ALPHAS = np.deg2rad([0.0, 10.0, 20.0, 30.0, 40.0, 45.0])
SPEEDS = [2000.0, 6000.0, 12000.0, 17500.0]   # Mach ~2 to ~17.5 with the surrogate speed of sound
QBARS = [50.0, 150.0, 400.0]                  # lbf/ft^2: below the entry start (158) up to q_max


@pytest.mark.parametrize("alpha", ALPHAS)
def test_trim_attainable_over_envelope(alpha):
    """The surfaces trim the base moment within the limits, with margin, over the envelope."""
    mm = VEH.moments
    lim = VEH.delta_max
    for V in SPEEDS:
        CB = np.asarray(mm.base_coefficients(alpha, 0.0, np.zeros(3), V))
        sol = lsq_linear(mm.B, -CB, bounds=(VEH.delta_min, VEH.delta_max))
        assert np.abs(mm.B @ sol.x + CB).max() < 1e-10
        assert np.abs(sol.x).max() < 0.5 * lim.max()     # at most half the travel to trim


def test_control_authority_at_trim():
    """About trim, each axis reaches >= 0.3 rad/s^2 both ways with the others held at zero
    at qbar = 50 lbf/ft^2, and >= 1 rad/s^2 from qbar = 150 lbf/ft^2 up (the entry starts
    at 158, so this is the ">= 1 rad/s^2" the source of moments.B in vehicle.toml claims).

    0.3 rad/s^2 is ~1000 times the angular acceleration the paper's disturbance
    (<= 300 ft*lbf, Sect. 4) can cause, and enough to slew the bank angle by
    90 deg in ~4 s.
    """
    mm = VEH.moments
    bounds = list(zip(VEH.delta_min, VEH.delta_max))
    worst_at = {}
    for qbar in QBARS:
        worst = np.inf
        Lam = mm.Lambda(qbar, VEH.S)
        A = np.linalg.solve(VEH.inertia, Lam @ mm.B)
        for alpha in ALPHAS:
            b0 = np.linalg.solve(VEH.inertia, Lam @ np.asarray(mm.base_coefficients(alpha, 0.0, np.zeros(3), 5000.0)))
            for i in range(3):
                others = [j for j in range(3) if j != i]
                for sgn in (1.0, -1.0):
                    r = linprog(-sgn * A[i], A_eq=A[others], b_eq=-b0[others], bounds=bounds)
                    assert r.status == 0, r.message
                    worst = min(worst, sgn * (A[i] @ r.x + b0[i]))
        worst_at[qbar] = worst
    assert min(worst_at.values()) >= 0.3, worst_at
    assert all(w >= 1.0 for q, w in worst_at.items() if q >= 150.0), worst_at


def test_moment_numpy_casadi_agree():
    import casadi as ca
    mm = VEH.moments
    a, b, V, q = ca.SX.sym("a"), ca.SX.sym("b"), ca.SX.sym("V"), ca.SX.sym("qb")
    w, d = ca.SX.sym("w", 3), ca.SX.sym("d", 8)
    F = ca.Function("F", [q, a, b, w, V, d], [mm.moment(q, VEH.S, a, b, w, V, d), mm.Lambda(q, VEH.S)])
    args = (120.0, 0.6, 0.02, np.array([0.01, -0.02, 0.03]), 9000.0, np.deg2rad([3, -2, 1, 4, 5, 5, -1, 2]))
    M, Lam = F(*args)
    np.testing.assert_allclose(np.array(M).ravel(), mm.moment(args[0], VEH.S, *args[1:]), rtol=1e-13)
    np.testing.assert_allclose(np.array(Lam), mm.Lambda(120.0, VEH.S), rtol=1e-15)
    # eq. (33): M = Lambda (C_B + B delta)
    CB = mm.base_coefficients(*args[1:5])
    np.testing.assert_allclose(mm.Lambda(120.0, VEH.S) @ (CB + mm.B @ args[5]),
                               mm.moment(args[0], VEH.S, *args[1:]), rtol=1e-13)
    with pytest.raises(DimensionError, match=r"delta must have shape \(8,\)"):
        mm.coefficients(0.1, 0.0, np.zeros(3), 5000.0, np.zeros(3))
