"""The schema of the vehicle file and the aero decks, written once as data.

:data:`VEHICLE_FIELDS` lists every numeric field of a vehicle TOML file with
its internal unit, dimension, shape, whether it is required and its allowed
range (with its plausible bounds and their reasons); :data:`VEHICLE_TEXT_FIELDS`
the non-numeric keys; :data:`VEHICLE_RULES` the checks that involve several fields; :data:`DECK_FIELDS` and
:data:`DECK_TABLES` the JSON aero deck. The reader
(:func:`rlv_igc.vehicle.load_vehicle`, :func:`rlv_igc.vehicle.load_aero_table`)
takes its field list, units, shapes, positivity and plausible ranges from here
(:func:`check_field`, which :class:`~rlv_igc.vehicle.Vehicle`, the moment models and
the atmosphere also apply to values built or changed after loading), and
``book/vehicle_schema.md`` is this module rendered (``python
tools/render_vehicle_schema.py``; a test checks the page
is up to date).

Examples
--------
>>> FIELDS["geometry.S"].unit, FIELDS["geometry.S"].positive
('ft^2', True)
>>> sorted(f.name for f in VEHICLE_FIELDS if f.required == "betts")
['aero.a0', 'aero.a1', 'aero.b0', 'aero.b1', 'aero.b2']
>>> check_field("earth.Omega", 4.178e-3)
Traceback (most recent call last):
...
rlv_igc.errors.DomainError: field 'earth.Omega' must be in [-0.004, 0.004] rad/s; found 0.004178 (= 0.2394 deg/s: a value in degrees labelled rad? give unit = "deg/s"); plausible range: ...
"""

import math
from dataclasses import dataclass

import numpy as np

from rlv_igc.errors import DimensionError, DomainError, InputTypeError, NonFiniteError, check_real

#: The eight surfaces of eq. (30), in this order (re-exported by :mod:`rlv_igc.vehicle.moments`).
SURFACES = ("REI", "REO", "LEI", "LEO", "RF", "LF", "RR", "LR")

__all__ = ["Field", "TextField", "VEHICLE_FIELDS", "FIELDS", "VEHICLE_TEXT_FIELDS", "VEHICLE_RULES",
           "DECK_FIELDS", "DECK_OPTIONAL_FIELDS", "DECK_TABLES", "DECK_RULES", "REQUIRED", "ALPHA_LIMIT", "check_field",
           "render_markdown"]


@dataclass(frozen=True)
class Field:
    """One numeric field ``[section.name]`` of the vehicle file.

    Attributes
    ----------
    name : str
        Dotted key, e.g. ``"geometry.S"``.
    unit : str
        Internal unit, as the shipped file writes it; a value in another
        unit of the same dimension is converted (pint) at load time.
    meaning : str
    required : str
        A key of :data:`REQUIRED`.
    shape : tuple of int
        ``()`` for a scalar.
    positive : bool
        Must be > 0.
    range : str
        Further allowed range, in words (checked by the reader).
    pint_unit : str or None
        The internal unit in pint's terms, when ``unit`` means something
        else to pint (the load factor's ``g`` is not a gram).
    low, high : float or None
        Plausible bounds of every entry, internal unit (None: none); a value
        outside is refused as a typo or a unit slip (1e300 slug, 40 "rad").
    why : str
        The reason of the plausible bounds (shown in the message and the page).
    """

    name: str
    unit: str
    meaning: str
    required: str = "always"
    shape: tuple = ()
    positive: bool = False
    range: str = ""
    pint_unit: str = None
    low: float = None
    high: float = None
    why: str = ""


@dataclass(frozen=True)
class TextField:
    """A non-numeric key of the vehicle file (a name, a model choice, a path)."""

    name: str
    kind: str
    meaning: str
    required: str = "always"
    allowed: tuple = ()


#: When a field is required.
REQUIRED = {
    "always": "required",
    "mass": "exactly one of `mass.weight`, `mass.mass`",
    "betts": "required when `aero.model = \"betts\"`",
    "optional": "optional",
    "aero-table": "required when `aero.model = \"table\"`",
    "moments-table": "required when `moments.model = \"table\"`",
    "actuator": "required when `actuator.model = \"second_order\"`",
    "rcs": "required when `rcs.model = \"jets\"`",
}

_N = len(SURFACES)
#: Largest |alpha| and |delta| the models accept, rad (90 deg).
ALPHA_LIMIT = math.pi / 2
_MASS_MAX = 1e6        # slug
_WHY_MASS = "1e6 slug is five times the heaviest vehicle flown, Saturn V at lift-off (2.97e6 kg = 2.0e5 slug)"
_WHY_INERTIA = ("1e11 slug*ft^2 is the mass bound 1e6 slug at a radius of gyration of 316 ft, "
                "beyond the length of any vehicle flown (Saturn V: 363 ft)")
_WHY_ALPHA = ("|alpha| <= 90 deg: beyond it the air comes from behind, outside the lift and drag models "
              "and the bank-to-turn kinematics of eqs. (4)-(6)")
_WHY_DELTA = "|delta| <= 90 deg: a surface turned further reverses its effect; eq. (30)'s B cannot hold there"
#: Largest actuator natural frequency and rate the schema accepts (rad/s).
_OMEGA_MAX = 1000.0
_RATE_MAX = 2.0 * math.pi
_WHY_OMEGA = ("omega_n <= 1000 rad/s (159 Hz), well above any hydraulic or electromechanical "
              "surface actuator (tens of rad/s); the 5 ms loop integrates the actuator in 0.5 ms "
              "substeps, which needs omega_n * 0.5 ms <= 0.5 (omega_n <= 1000 rad/s)")
_WHY_RATE = ("0 < rate <= 360 deg/s (2 pi rad/s): a surface turning a full circle per second is no "
             "actuator; a rate in deg/s labelled rad/s (20 \"rad/s\" = 1146 deg/s) lands above it")
_INERTIA = "inertia tensor entry of eq. (18) (body axes, products enter with a minus sign)"
_DAMP = "rate damping derivative, per unit of the nondimensional rate ({r} {ref} / (2 V))"

VEHICLE_FIELDS = (
    Field("mass.weight", "lbf", "weight at g0; mass = weight / g0", "mass", positive=True,
          range="weight / g0 within the bounds of mass.mass"),
    Field("mass.mass", "slug", "mass (instead of the weight)", "mass", positive=True,
          high=_MASS_MAX, why=_WHY_MASS),
    Field("mass.g0", "ft/s^2", "standard gravity for weight and load factor", positive=True,
          low=1.0, high=100.0, why="1 to 100 ft/s^2 brackets the surface gravities from the Moon's "
          "(5.3 ft/s^2) to Jupiter's (81 ft/s^2); Earth's standard is 32.174 ft/s^2"),
    Field("geometry.S", "ft^2", "aerodynamic reference area", positive=True),
    Field("geometry.b", "ft", "lateral reference length (span): roll and yaw moments", positive=True),
    Field("geometry.c", "ft", "longitudinal reference length (chord): pitch moment", positive=True),
    *(Field(f"inertia.{k}", "slug*ft^2", _INERTIA,
            range="with the other entries: a positive definite tensor whose principal moments "
                  "meet the triangle inequality", low=-1e11, high=1e11, why=_WHY_INERTIA)
      for k in ("Ixx", "Iyy", "Izz", "Ixz", "Ixy", "Iyz")),
    Field("earth.R_E", "ft", "Earth radius (spherical Earth)", positive=True, high=1e9,
          why="1e9 ft is above Jupiter's equatorial radius (71,492 km = 2.35e8 ft)"),
    Field("earth.mu", "ft^3/s^2", "Earth gravitational parameter", positive=True, high=1e19,
          why="1e19 ft^3/s^2 is above Jupiter's GM (1.267e17 m^3/s^2 = 4.47e18 ft^3/s^2)"),
    Field("earth.Omega", "rad/s", "Earth rotation rate", low=-4e-3, high=4e-3,
          why="+-4e-3 rad/s is over 3x the breakup rate sqrt(GM/R^3) of an Earth-density body "
              "(1.24e-3 rad/s; Earth's: 7.29e-5) and below Earth's rate in deg/s (4.178e-3)"),
    Field("atmosphere.rho0", "slug/ft^3", "sea-level density of the exponential atmosphere", positive=True),
    Field("atmosphere.h_r", "ft", "density scale height", positive=True),
    Field("atmosphere.a_sound", "ft/s", "speed of sound (constant) for the Mach number", positive=True),
    Field("aero.a0", "1", "lift polynomial CL = a0 + a1 alpha_hat (alpha_hat in deg)", "betts"),
    Field("aero.a1", "1/deg", "lift slope", "betts"),
    Field("aero.b0", "1", "drag polynomial CD = b0 + b1 alpha_hat + b2 alpha_hat^2", "betts"),
    Field("aero.b1", "1/deg", "drag, linear term", "betts"),
    Field("aero.b2", "1/deg^2", "drag, quadratic term", "betts",
          range="with b0, b1: CD > 0 over [limits.alpha_min, limits.alpha_max]"),
    Field("heating.k", "Btu/ft^2/s/sqrt(slug/ft^3)", "heat-rate constant, q = qa k sqrt(rho) (V/V_ref)^n",
          positive=True),
    Field("heating.V_ref", "ft/s", "heat-rate reference speed", positive=True),
    Field("heating.exponent", "1", "heat-rate speed exponent n", positive=True, high=10.0,
          why="0 < n <= 10: convective heat-rate laws have n near 3 (Chapman: 3, Detra-Kemp-Riddell: 3.15); "
          "n <= 0 would heat a slower vehicle as much or more"),
    Field("heating.c0", "1", "heat-rate alpha polynomial qa = c0 + c1 a + c2 a^2 + c3 a^3 (a in deg)"),
    Field("heating.c1", "1/deg", "heat-rate alpha polynomial, linear term"),
    Field("heating.c2", "1/deg^2", "heat-rate alpha polynomial, quadratic term"),
    Field("heating.c3", "1/deg^3", "heat-rate alpha polynomial, cubic term"),
    Field("limits.heat_rate_max", "Btu/ft^2/s", "stagnation heat-rate limit", positive=True),
    Field("limits.q_max", "lbf/ft^2", "dynamic-pressure limit", positive=True),
    Field("limits.n_max", "g", "body-normal load-factor limit, in multiples of g0", positive=True,
          pint_unit="dimensionless"),
    Field("limits.alpha_min", "rad", "lower edge of the angle-of-attack range",
          range="below limits.alpha_max", low=-ALPHA_LIMIT, high=ALPHA_LIMIT, why=_WHY_ALPHA),
    Field("limits.alpha_max", "rad", "upper edge of the angle-of-attack range",
          low=-ALPHA_LIMIT, high=ALPHA_LIMIT, why=_WHY_ALPHA),
    Field("surfaces.delta_max", "rad", "upper deflection limits of the eight surfaces, eq. (31)", shape=(_N,),
          low=-ALPHA_LIMIT, high=ALPHA_LIMIT, why=_WHY_DELTA),
    Field("surfaces.delta_min", "rad", "lower deflection limits, eq. (31)", shape=(_N,),
          range="each below its delta_max", low=-ALPHA_LIMIT, high=ALPHA_LIMIT, why=_WHY_DELTA),
    Field("moments.Cm0", "1", "base pitching moment at alpha = 0 (linear model)"),
    Field("moments.Cm_alpha", "1/rad", "pitch stiffness"),
    Field("moments.Cl_beta", "1/rad", "dihedral effect"),
    Field("moments.Cn_beta", "1/rad", "directional stiffness"),
    Field("moments.Cl_p", "1/rad", _DAMP.format(r="p", ref="b")),
    Field("moments.Cl_r", "1/rad", _DAMP.format(r="r", ref="b")),
    Field("moments.Cm_q", "1/rad", _DAMP.format(r="q", ref="c")),
    Field("moments.Cn_p", "1/rad", _DAMP.format(r="p", ref="b")),
    Field("moments.Cn_r", "1/rad", _DAMP.format(r="r", ref="b")),
    Field("moments.B", "1/rad", "control effectiveness, eq. (30): rows Cl, Cm, Cn; columns the surfaces",
          shape=(3, _N)),
    Field("actuator.natural_frequency", "rad/s", "natural frequency omega_n of each surface's "
          "second-order actuator", "actuator", shape=(_N,), positive=True, high=_OMEGA_MAX,
          why=_WHY_OMEGA),
    Field("actuator.damping", "1", "damping ratio zeta of each surface's actuator", "actuator",
          shape=(_N,), positive=True, high=10.0,
          why="0 < zeta <= 10: an actuator servo is near critical damping (0.5-1); 10 is a "
              "first-order lag in all but name"),
    Field("actuator.rate_limit", "rad/s", "largest rate of each surface", "actuator", shape=(_N,),
          positive=True, high=_RATE_MAX, why=_WHY_RATE),
    Field("rcs.torque_limit", "ft*lbf", "largest reaction-control torque about the body x, y, z "
          "axes (roll, pitch, yaw), either sign", "rcs", shape=(3,), positive=True, high=1e8,
          why="<= 1e8 ft*lbf: a hundred 1,000-lbf jets on a 1,000-ft arm; an Orbiter-class "
              "vehicle's jets give 1e4 to 1e6"),
    Field("rcs.qbar_handover", "lbf/ft^2", "dynamic pressure from which the axis' jets are off "
          "(handed over to the surfaces)", "rcs", shape=(3,), positive=True, high=1e4,
          why="<= 1e4 psf, beyond any entry's dynamic pressure (a value in Pa labelled psf "
              "lands above it)"),
    Field("rcs.mach_handover", "1", "Mach number below which the axis' jets are off (0: no Mach "
          "hand-over)", "rcs", shape=(3,), low=0.0, high=50.0,
          why="0 <= Mach <= 50, beyond any entry speed"),
    Field("rcs.weight", "1", "stage-2 weight of (34) per unit jet throttle squared (a surface's is "
          "1 per rad squared)", "rcs", shape=(3,), positive=True, high=1e12,
          why="0 < weight <= 1e12: larger ones make the stage-2 problem of (34) singular in double "
              "precision"),
)

#: name -> Field
FIELDS = {f.name: f for f in VEHICLE_FIELDS}

_ANGLE_UNITS = {"rad": "deg", "rad/s": "deg/s"}


def _interval(f):
    """(low, high, low_open) of field ``f``: its sign rule and plausible bounds together."""
    low, low_open = f.low, False
    if f.positive and (low is None or low <= 0.0):
        low, low_open = 0.0, True
    return low, f.high, low_open


def check_field(name, value, label=None):
    """``value`` (in the field's internal unit) checked against the schema field ``name``.

    The one check of a vehicle number, wherever it comes from: the file
    reader, :class:`~rlv_igc.vehicle.Vehicle` (built or ``replace``-d),
    :class:`~rlv_igc.vehicle.MomentModel`, the atmosphere, the heating model.

    Parameters
    ----------
    name : str
        Dotted field name of :data:`VEHICLE_FIELDS`, e.g. ``"earth.mu"``.
    value : float or array_like
        The value, internal unit (``FIELDS[name].unit``); an array for a
        field with a shape.
    label : str, optional
        How the message names the value (default ``"field '<name>'"``).

    Returns
    -------
    float or ndarray
        The value as a float (scalar field) or a float array of the field's shape.

    Raises
    ------
    InputTypeError
        Not a real number (a string, None, a bool), or not numbers (array field).
    DimensionError
        An array field of another shape.
    NonFiniteError
        NaN or infinite.
    DomainError
        Not positive where the field must be, or outside its plausible
        bounds (the message gives the reason, and for an angle its value in
        degrees: 40 "rad" is 2292 deg).
    """
    f = FIELDS[name]
    label = label or f"field {name!r}"
    low, high, low_open = _interval(f)
    if f.shape == ():
        v = check_real(label, value)
        vals = np.array([v])
    else:
        try:
            a = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InputTypeError(f"{label} must be an array of numbers of shape {f.shape}; found "
                                 f"{type(value).__name__} {value!r}") from None
        if np.asarray(value).dtype == bool:
            raise InputTypeError(f"{label} must be an array of numbers; found booleans {value!r}")
        if a.shape != tuple(f.shape):
            raise DimensionError(f"{label} must have shape {tuple(f.shape)}; found {a.shape}")
        if not np.all(np.isfinite(a)):
            raise NonFiniteError(f"{label} must be finite; found {a.tolist()}")
        v = vals = a
    bad = np.zeros(vals.shape, bool)
    if low is not None:
        bad |= (vals <= low) if low_open else (vals < low)
    if high is not None:
        bad |= vals > high
    if np.any(bad):
        w = float(vals[np.argmax(bad)])
        left = "(" if low_open or low is None else "["
        interval = (f"{left}{'-inf' if low is None else repr(float(low))}, "
                    f"{'inf)' if high is None else repr(float(high)) + ']'}")
        msg = f"{label} must be in {interval}{'' if f.unit == '1' else ' ' + f.unit}; found {w!r}"
        if f.unit in _ANGLE_UNITS and high is not None and abs(w) > high >= abs(math.radians(w)):
            msg += (f" (= {math.degrees(w):.4g} {_ANGLE_UNITS[f.unit]}: a value in degrees labelled rad? "
                    f"give unit = \"{_ANGLE_UNITS[f.unit]}\")")
        if f.why:
            msg += f"; plausible range: {f.why}"
        raise DomainError(msg)
    return v

VEHICLE_TEXT_FIELDS = (
    TextField("meta.name", "string", "name of the vehicle (default: the file name)", "optional"),
    TextField("meta.description", "string", "free text", "optional"),
    TextField("aero.model", "string", "lift and drag model", allowed=("betts", "table")),
    TextField("aero.table", "path", "JSON aero deck (relative to the vehicle file)", "aero-table"),
    TextField("surfaces.names", "list of strings", "the eight surfaces of eq. (30), in this order",
              allowed=(list(SURFACES),)),
    TextField("moments.model", "string", "moment model (default \"linear\")", "optional",
              allowed=("linear", "table")),
    TextField("moments.table", "path", "JSON deck of the moment tables", "moments-table"),
    TextField("actuator.model", "string", "surface actuators (default \"ideal\": every surface "
              "reaches its commanded angle within one sample; \"second_order\": the actuator.* "
              "numbers, position limits surfaces.delta_min/delta_max)", "optional",
              allowed=("ideal", "second_order")),
    TextField("rcs.model", "string", "reaction-control jets (default \"none\"; \"jets\": the rcs.* "
              "numbers, beyond the paper)", "optional", allowed=("none", "jets")),
)

#: Checks over several fields (the reader enforces each).
VEHICLE_RULES = (
    "Every numeric field is a table `{value, unit, source}`; `value` is a number, a list of numbers "
    "(of the shape in the table below) or a string `\"<number> <unit>\"` (then no `unit` key).",
    "`source` is a citation, or `surrogate: <reason>`; a bare `surrogate` or an empty source is refused.",
    "`unit` is any unit pint knows of the field's dimension (SI or US: `kg`, `slug`, `m`, `ft`, "
    "`N`, `lbf`, `Pa`, `psf`, `W/m**2`, `Btu/ft**2/s`, `deg`, `rad`...); `^` and `sqrt()` may be "
    "used. It is converted to the internal unit at load time. The internal unit itself is always "
    "accepted as written (`g` of `limits.n_max` means g0, not gram), and `lb` in a force field "
    "means lbf, as Betts writes it.",
    "Angles count: a field in `1/rad` accepts `1/deg` but not `1`.",
    "The mass (`weight / g0` or `mass`) must be finite and positive.",
    "`limits.alpha_min < limits.alpha_max`; `surfaces.delta_min < surfaces.delta_max` entry by entry.",
    "Every number lies in its plausible range (the table below; the reasons under it).",
    "The inertia tensor must be symmetric and positive definite, and its principal moments must meet "
    "the triangle inequality I1 + I2 >= I3 (a physical rigid body).",
    "With `aero.model = \"betts\"`, CD > 0 over [alpha_min, alpha_max].",
    "`[actuator]` (beyond the paper): `model = \"ideal\"` (the default, also when the section is "
    "absent; no numbers) or `\"second_order\"` with the three `actuator.*` fields: per surface "
    "delta_ddot = omega_n^2 (u - delta) - 2 zeta omega_n delta_dot, |delta_dot| <= rate_limit, "
    "stops at `surfaces.delta_min`/`delta_max` (`rlv_igc.dynamics.actuators`); the allocator then "
    "keeps each surface within rate_limit x dt of its last deflection. A section alone can be read "
    "with `rlv_igc.vehicle.load_actuators(path)`.",
    "`[rcs]` (beyond the paper): `model = \"none\"` (the default, also when the section is absent; "
    "no numbers) or `\"jets\"` with the four `rcs.*` fields: per body axis a throttle u in [-1, 1] "
    "giving the torque `torque_limit` x u while qbar < `qbar_handover` and Mach > `mach_handover` "
    "(else u = 0), a stage-2 weight `weight` in (34) (`rlv_igc.vehicle.rcs`). A section alone "
    "can be read with `rlv_igc.vehicle.load_rcs(path)`.",
    "No other keys: an unknown key is reported as a misspelling.",
)

#: Top-level keys of a JSON aero deck: name -> (kind, meaning).
DECK_FIELDS = {
    "alpha": ("list of numbers", "angle-of-attack grid, strictly increasing, >= 4 points, within +-90 deg"),
    "alpha_unit": ("\"deg\" or \"rad\"", "unit of `alpha`"),
    "mach": ("list of numbers", "Mach grid, strictly increasing, >= 4 points, >= 0"),
    "mach_unit": ("\"1\"", "Mach is dimensionless"),
    "source": ("string", "citation or `surrogate: <reason>`"),
    "tables": ("object", "coefficient name -> len(alpha) rows of len(mach) numbers"),
}

#: Optional top-level keys of a JSON aero deck: name -> (kind, meaning).
DECK_OPTIONAL_FIELDS = {
    "table_sources": ("object", "optional: table name -> its own citation or `surrogate: <reason>` "
                                "(where tables of one deck come from different places)"),
}

#: Tables of a deck: name -> (required, meaning).
DECK_TABLES = {
    "CL": ("always", "lift coefficient"),
    "CD": ("always", "drag coefficient, >= 0"),
    "Cl_beta": ("moments-table", "roll moment per rad of sideslip"),
    "Cm_base": ("moments-table", "base pitching moment coefficient"),
    "Cn_beta": ("moments-table", "yaw moment per rad of sideslip"),
    **{f"{a}_{s}": ("moments-table", f"{a} per rad of {s} deflection")
       for a in ("Cl", "Cm", "Cn") for s in SURFACES},
}

DECK_RULES = (
    "Every table is finite, of shape (len(alpha), len(mach)); other table names are kept and "
    "readable with `TableAero.coefficient`.",
    "Outside the grid the deck is clamped to its edge values.",
    "`rlv_igc.vehicle.deck_from_csv` (or `python -m rlv_igc.vehicle.deck IN.csv OUT.json`) writes "
    "a deck from a CSV with one row per grid point: columns `alpha`, `mach` and one per table.",
)


def _bounds_text(f):
    """The sign rule and plausible bounds of ``f`` in words (angles in degrees)."""
    low, high, low_open = _interval(f)
    if low is None and high is None:
        return ""
    if f.unit == "rad" and low is not None and high is not None:
        return f"in [{math.degrees(low):g}, {math.degrees(high):g}] deg"
    if high is None:
        return "> 0" if low_open and low == 0.0 else f">= {low:g}"
    if low is None:
        return f"<= {high:g}"
    return f"in {'(' if low_open else '['}{low:g}, {high:g}]"


def _cell(text):
    return str(text).replace("|", "\\|")


def render_markdown():
    """The schema as a MyST/Markdown page (``book/vehicle_schema.md``)."""
    from rlv_igc.vehicle.units import dimension_text

    out = ["# Vehicle file and aero deck schema", "",
           "<!-- Generated from rlv_igc/vehicle/schema.py by `python tools/render_vehicle_schema.py`; "
           "do not edit by hand (tests/test_units.py checks that it is up to date). -->", "",
           "A vehicle is a TOML file read by `rlv_igc.load_vehicle(path)` "
           "(the shipped one is `rlv_igc/data/vehicle.toml`). Internally the package works in "
           "ft, slug, s and rad (and lbf, Btu); a file may give any field in SI or US units, and "
           "the reader converts it once, at load time.", "",
           "## Rules", ""]
    out += [f"- {r}" for r in VEHICLE_RULES]
    out += ["", "## Numeric fields", "",
            "| field | internal unit | dimension | shape | required | allowed |",
            "|---|---|---|---|---|---|"]
    for f in VEHICLE_FIELDS:
        dim = dimension_text(f.pint_unit or f.unit)
        allowed = "; ".join(x for x in (_bounds_text(f), f.range) if x) or "finite"
        shape = "scalar" if f.shape == () else "x".join(map(str, f.shape))
        out.append(f"| `{f.name}` | `{f.unit}` | {dim} | {shape} | {REQUIRED[f.required]} | "
                   f"{_cell(allowed)} |")
    out += ["", "Plausible ranges (a value outside one is refused as a typo or a unit slip, e.g. "
            "1e300 slug, or degrees written with `unit = \"rad\"`; the same check applies to a "
            "`Vehicle` built or changed with `replace` after loading):", ""]
    out += [f"- `{f.name}`: {_cell(f.why)}" for f in VEHICLE_FIELDS if f.why]
    out += ["", "Meaning of each field:", ""]
    out += [f"- `{f.name}`: {_cell(f.meaning)}" for f in VEHICLE_FIELDS]
    out += ["", "## Other keys", "", "| key | kind | required | allowed | meaning |", "|---|---|---|---|---|"]
    for t in VEHICLE_TEXT_FIELDS:
        allowed = ", ".join(f"`{a}`" if isinstance(a, str) else f"`{a}`" for a in t.allowed) or "any"
        out.append(f"| `{t.name}` | {t.kind} | {REQUIRED[t.required]} | {_cell(allowed)} | {_cell(t.meaning)} |")
    out += ["", "## Aero deck (JSON)", "",
            "Read by `rlv_igc.vehicle.load_aero_table(path)`, named by `aero.table` or `moments.table`.", "",
            "| key | kind | meaning |", "|---|---|---|"]
    out += [f"| `{k}` | {_cell(kind)} | {_cell(m)} |"
            for k, (kind, m) in {**DECK_FIELDS, **DECK_OPTIONAL_FIELDS}.items()]
    out += ["", "| table | required | meaning |", "|---|---|---|"]
    out += [f"| `{k}` | {REQUIRED[r]} | {_cell(m)} |" for k, (r, m) in DECK_TABLES.items()]
    out += [""] + [f"- {r}" for r in DECK_RULES] + [""]
    return "\n".join(out)

