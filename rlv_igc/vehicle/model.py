"""The vehicle: mass, geometry, aero, atmosphere, Earth and limits.

:func:`load_vehicle` reads a TOML data file (default
``rlv_igc/data/vehicle.toml``, a documented public surrogate of the
paper's RLV) into a frozen :class:`Vehicle`. Every number of the file is a
table ``{value, unit, source}`` (or ``{value = "2690 ft**2", source}``); the
unit may be any SI or US unit of the field's dimension and is converted to
the internal one at load time (:mod:`rlv_igc.vehicle.units`, pint), and a
number without a source is refused. The fields, their internal units and
allowed ranges are :mod:`rlv_igc.vehicle.schema` (rendered in
``book/vehicle_schema.md``).

A user with their own aero deck points ``[aero] model = "table"`` and
``table = "path/to/deck.json"`` at a gridded table (see
:func:`rlv_igc.vehicle.aero.load_aero_table`), and likewise ``[moments] model =
"table"`` for the moment tables (:class:`rlv_igc.vehicle.moments.TableMomentModel`;
the scalar moment entries other than the damping derivatives are then
still required but unused).

Examples
--------
>>> v = load_vehicle()
>>> round(v.mass, 3)
6309.442
>>> v.surfaces
('REI', 'REO', 'LEI', 'LEO', 'RF', 'LF', 'RR', 'LR')
"""

import dataclasses
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rlv_igc.vehicle.actuators import SecondOrderActuators
from rlv_igc.vehicle.aero import BettsAero, load_aero_table
from rlv_igc.vehicle.atmosphere import ExponentialAtmosphere
from rlv_igc.vehicle.data_dir import DATA_DIR
from rlv_igc.vehicle.datafile import check_known_keys, numeric, read_text
from rlv_igc.errors import DataFileError, DimensionError, DomainError, InputTypeError, NonFiniteError
from rlv_igc.vehicle.moments import SURFACES, MomentModel, TableMomentModel
from rlv_igc.vehicle.rcs import ReactionControl
from rlv_igc.vehicle.inertia import check_inertia, inertia_matrix
from rlv_igc.vehicle.schema import FIELDS, VEHICLE_FIELDS, VEHICLE_TEXT_FIELDS, check_field
from rlv_igc.vehicle.units import split_quantity, to_internal

__all__ = ["Vehicle", "HeatingModel", "load_vehicle", "load_actuators", "load_rcs",
           "DEFAULT_VEHICLE_PATH", "ACTUATORS_PATH", "RCS_PATH", "EXPECTED_UNITS"]

DEFAULT_VEHICLE_PATH = DATA_DIR / "vehicle.toml"
#: A realistic actuator set (every number a surrogate with its reason), beyond the paper.
ACTUATORS_PATH = DATA_DIR / "actuators" / "hydraulic.toml"
#: Reaction-control jets after the Space Shuttle Orbiter's aft jets and entry hand-overs, beyond
#: the paper (every number with its source or the word surrogate).
RCS_PATH = DATA_DIR / "rcs" / "orbiter_aft.toml"

# Numeric field of the data file -> the unit the package uses inside (from the schema).
EXPECTED_UNITS = {f.name: f.unit for f in VEHICLE_FIELDS}

# Unit strings that older files write for a force (Betts: "w = 203000 lb"): lb means lbf there.
_FORCE_ALIASES = {("lb", "lbf"): "lbf", ("lb/ft^2", "lbf/ft^2"): "lbf/ft^2"}


@dataclass(frozen=True)
class HeatingModel:
    """Betts' stagnation heat-rate model (Betts 2010, p. 248).

    ``q = (c0 + c1 a + c2 a^2 + c3 a^3) * k sqrt(rho) (V / V_ref)^exponent``,
    with ``a`` the angle of attack in degrees and ``rho`` in slug/ft^3;
    Btu/ft^2/s.

    Attributes
    ----------
    k : float
        Btu/ft^2/s per sqrt(slug/ft^3) (17700).
    V_ref : float
        ft/s (1e4).
    exponent : float
        Dimensionless (3.07).
    c : tuple of 4 floats
        ``c0..c3``, per deg^0..deg^3.

    Examples
    --------
    >>> hm = load_vehicle().heating
    >>> hm.k, hm.V_ref, hm.exponent
    (17700.0, 10000.0, 3.07)
    """

    k: float
    V_ref: float
    exponent: float
    c: tuple

    def __post_init__(self):
        for name in ("k", "V_ref", "exponent"):
            object.__setattr__(self, name, check_field(f"heating.{name}", getattr(self, name),
                                                       f"HeatingModel.{name}"))
        c = tuple(self.c) if isinstance(self.c, (tuple, list)) else None
        if c is None or len(c) != 4:
            raise DimensionError(f"HeatingModel.c must be 4 numbers (c0..c3); found {self.c!r}")
        object.__setattr__(self, "c", tuple(check_field(f"heating.c{i}", v, f"HeatingModel.c[{i}]")
                                            for i, v in enumerate(c)))


@dataclass(frozen=True, eq=False)
class Vehicle:
    """All the data of the vehicle, in ft, slug, s, rad (and lbf, Btu).

    Attributes
    ----------
    name : str
    mass : float
        slug. ``weight / g0``.
    g0 : float
        Standard gravity used for weight and load factor, ft/s^2.
    S, b, c : float
        Reference area (ft^2), span and chord (ft).
    inertia : ndarray, shape (3, 3)
        Inertia tensor of eq. (18), slug*ft^2; also ``Ixx, Iyy, Izz, Ixz``.
    R_E, mu, Omega : float
        Earth radius (ft), gravitational parameter (ft^3/s^2), rotation
        rate (rad/s).
    atmosphere : ExponentialAtmosphere
    aero : BettsAero or TableAero
        ``CL(alpha, mach)``, ``CD(alpha, mach)``.
    moments : MomentModel or TableMomentModel
        Eqs. (29)-(33).
    heating : HeatingModel
    heat_rate_max : float
        Btu/ft^2/s.
    q_max : float
        Dynamic-pressure limit, lbf/ft^2.
    n_max : float
        Body-normal load limit, g.
    alpha_min, alpha_max : float
        Sensible angle-of-attack range, rad.
    surfaces : tuple of str
        The eight surfaces of eq. (30).
    delta_min, delta_max : ndarray, shape (8,)
        Deflection limits of eq. (31), rad (also the actuators' position limits).
    actuators : SecondOrderActuators or None
        The surface actuators (:mod:`rlv_igc.vehicle.actuators`); None: ideal
        surfaces, each at its commanded angle within one sample (the paper's
        Sect. 4, the shipped vehicle).
    rcs : ReactionControl or None
        Reaction-control jets (:mod:`rlv_igc.vehicle.rcs`, beyond the
        paper); None: none (the paper's, the shipped vehicle).
    sources : dict
        Field name -> the citation or surrogate reason of its number.
    """

    name: str
    mass: float
    g0: float
    S: float
    b: float
    c: float
    Ixx: float
    Iyy: float
    Izz: float
    Ixz: float
    inertia: np.ndarray
    R_E: float
    mu: float
    Omega: float
    atmosphere: ExponentialAtmosphere
    aero: object
    moments: MomentModel
    heating: HeatingModel
    heat_rate_max: float
    q_max: float
    n_max: float
    alpha_min: float
    alpha_max: float
    surfaces: tuple
    delta_min: np.ndarray
    delta_max: np.ndarray
    actuators: object = None
    rcs: object = None
    sources: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        _check_vehicle(self)

    def replace(self, **changes):
        """A copy with some fields changed, e.g. ``v.replace(Omega=0.0)``.

        The copy is checked like a loaded file (:func:`rlv_igc.vehicle.schema.check_field`
        for every number, :func:`~rlv_igc.vehicle.inertia.check_inertia` for the
        tensor, the ordering of the limits); a refused change raises and
        leaves ``self`` as it was.

        Examples
        --------
        >>> load_vehicle().replace(Omega=0.0).Omega
        0.0
        >>> load_vehicle().replace(mass=float("nan"))
        Traceback (most recent call last):
        ...
        rlv_igc.errors.NonFiniteError: Vehicle.mass (file field 'mass.mass') must be ...finite...; found nan

        The tensor and its entries stay one: a new ``inertia`` sets ``Ixx,
        Iyy, Izz, Ixz``; new entries (and no tensor) rebuild the tensor with
        :func:`~rlv_igc.vehicle.inertia.inertia_matrix`.

        >>> v = load_vehicle().replace(Izz=1.2e6)
        >>> float(v.inertia[2, 2])
        1200000.0
        """
        keys = {"Ixx", "Iyy", "Izz", "Ixz"} & set(changes)
        if "inertia" in changes and not keys:
            I = check_inertia(changes["inertia"], "Vehicle.inertia")
            changes.update(Ixx=I[0, 0], Iyy=I[1, 1], Izz=I[2, 2], Ixz=-I[0, 2])
        elif keys and "inertia" not in changes:
            e = {k: changes.get(k, getattr(self, k)) for k in ("Ixx", "Iyy", "Izz", "Ixz")}
            e = {k: check_field(_ATTRIBUTE_FIELDS[k], v, f"Vehicle.{k}") for k, v in e.items()}
            changes["inertia"] = check_inertia(inertia_matrix(e["Ixx"], e["Iyy"], e["Izz"], e["Ixz"],
                                                              -self.inertia[0, 1], -self.inertia[1, 2]),
                                               "Vehicle.inertia")
        return dataclasses.replace(self, **changes)


#: Vehicle attribute -> the file field whose check it gets.
_ATTRIBUTE_FIELDS = {
    "mass": "mass.mass", "g0": "mass.g0", "S": "geometry.S", "b": "geometry.b", "c": "geometry.c",
    "Ixx": "inertia.Ixx", "Iyy": "inertia.Iyy", "Izz": "inertia.Izz", "Ixz": "inertia.Ixz",
    "R_E": "earth.R_E", "mu": "earth.mu", "Omega": "earth.Omega",
    "heat_rate_max": "limits.heat_rate_max", "q_max": "limits.q_max", "n_max": "limits.n_max",
    "alpha_min": "limits.alpha_min", "alpha_max": "limits.alpha_max",
    "delta_min": "surfaces.delta_min", "delta_max": "surfaces.delta_max",
}

# attribute -> the methods a model there must have (duck typing: the dispersed models qualify)
_MODEL_METHODS = {"atmosphere": ("density", "mach"), "aero": ("CL", "CD"),
                  "moments": ("coefficients", "allocation_terms")}


def _check_vehicle(v):
    """Check every number of ``v`` as the file reader does (one source: the schema); normalise types."""
    for attr, name in _ATTRIBUTE_FIELDS.items():
        object.__setattr__(v, attr, check_field(name, getattr(v, attr), f"Vehicle.{attr} (file field {name!r})"))
    object.__setattr__(v, "inertia", check_inertia(v.inertia, "Vehicle.inertia"))
    I = v.inertia
    if (v.Ixx, v.Iyy, v.Izz, v.Ixz) != (I[0, 0], I[1, 1], I[2, 2], -I[0, 2]):
        raise DomainError(f"Vehicle.Ixx, Iyy, Izz, Ixz ({v.Ixx}, {v.Iyy}, {v.Izz}, {v.Ixz}) must be the entries "
                          f"of Vehicle.inertia ({I[0, 0]}, {I[1, 1]}, {I[2, 2]}, {-I[0, 2]}; eq. (18))")
    if not v.alpha_min < v.alpha_max:
        raise DomainError(f"Vehicle.alpha_min must be below alpha_max; found {np.rad2deg(v.alpha_min)} and "
                          f"{np.rad2deg(v.alpha_max)} deg")
    if np.any(v.delta_min >= v.delta_max):
        raise DomainError(f"Vehicle.delta_min must be below delta_max entry by entry; found {v.delta_min} and "
                          f"{v.delta_max} rad")
    for attr, methods in _MODEL_METHODS.items():
        m = getattr(v, attr)
        if not all(callable(getattr(m, k, None)) for k in methods):
            raise InputTypeError(f"Vehicle.{attr} must be a model with {', '.join(methods)}; found "
                                 f"{type(m).__name__} {m!r:.60}")
    if not isinstance(v.heating, HeatingModel):
        raise InputTypeError(f"Vehicle.heating must be a HeatingModel; found {type(v.heating).__name__}")
    if v.actuators is not None and not isinstance(v.actuators, SecondOrderActuators):
        raise InputTypeError(f"Vehicle.actuators must be None (ideal surfaces) or "
                             f"SecondOrderActuators; found {type(v.actuators).__name__}")
    if v.rcs is not None and not isinstance(v.rcs, ReactionControl):
        raise InputTypeError(f"Vehicle.rcs must be None (no jets) or ReactionControl; found "
                             f"{type(v.rcs).__name__}")
    if tuple(v.surfaces) != SURFACES:
        raise DomainError(f"Vehicle.surfaces must be {SURFACES}; found {v.surfaces!r}")


def _known_fields():
    """The tree of every key a vehicle file may hold (others are misspellings)."""
    leaf = {"value": None, "unit": None, "source": None}
    tree = {}
    for t in VEHICLE_TEXT_FIELDS:
        sec, name = t.name.split(".")
        tree.setdefault(sec, {})[name] = None
    for f in VEHICLE_FIELDS:
        sec, name = f.name.split(".")
        tree.setdefault(sec, {})[name] = leaf
    return tree


_KNOWN_FIELDS = _known_fields()


def _has(raw, dotted):
    node = raw
    for key in dotted.split("."):
        if not isinstance(node, dict) or key not in node:
            return False
        node = node[key]
    return True


def _entry(raw, dotted, path):
    """Value of ``dotted`` in ``raw`` in its internal unit, checked for source, type, shape and unit."""
    fld = FIELDS[dotted]
    node = raw
    for key in dotted.split("."):
        if not isinstance(node, dict) or key not in node:
            raise DataFileError(f"{path}: lacks the field {dotted!r}")
        node = node[key]
    if not isinstance(node, dict) or "value" not in node:
        raise DataFileError(f"{path}: field {dotted!r} must be a table with 'value', 'unit' and 'source'")
    where = f"{path}: field {dotted!r}"
    value = node["value"]
    if isinstance(value, str):                        # value = "2690 ft**2"
        if "unit" in node:
            try:
                split_quantity(value, where)
            except DataFileError:
                raise DataFileError(f"{where} must be a number or a list of numbers; found str {value!r} "
                                    '(a string value carries its unit, "3000 slug", without a unit key)') from None
            raise DataFileError(f"{where} gives its unit twice: in value {value!r} and unit = "
                                f"{node['unit']!r}; keep one")
        value, unit = split_quantity(value, where)
    else:
        if "unit" not in node:
            raise DataFileError(f"{path}: field {dotted!r} lacks its 'unit'")
        unit = node["unit"]
    if "source" not in node:
        raise DataFileError(f"{path}: field {dotted!r} lacks its 'source'")
    src = str(node["source"]).strip()
    if not src or src.lower().rstrip(":") == "surrogate":
        raise DataFileError(f"{path}: field {dotted!r} needs a citation or 'surrogate: <reason>'; found {src!r}")
    val = numeric(value, where, fld.shape)
    if not isinstance(unit, str):
        raise DataFileError(f"{path}: field {dotted!r} unit must be a string; found {unit!r}")
    unit = _FORCE_ALIASES.get((unit.strip(), fld.unit), unit)
    val = to_internal(val, unit, fld.unit, where, fld.pint_unit)
    if not np.all(np.isfinite(val)):
        raise DataFileError(f"{where} must be finite in {fld.unit!r}; found {val!r} from {value!r} {unit!r}")
    try:
        check_field(dotted, float(val) if val.ndim == 0 else val, where)    # sign and plausible range
    except (DomainError, NonFiniteError) as e:
        raise DataFileError(f"{e} (given {value!r} {unit!r})") from None
    return (float(val) if val.ndim == 0 else val), src


def _moment_model(path, cls, *args, **kwargs):
    """``cls(*args, **kwargs)`` with its errors as a DataFileError naming the file."""
    try:
        return cls(*args, **kwargs)
    except (ValueError, TypeError) as e:
        raise DataFileError(f"{path}: fields 'moments.*' do not give a valid moment model: {e}") from None


def _check_physics(g, aero, path):
    """Refuse a vehicle whose numbers load but cannot describe one."""
    for f in VEHICLE_FIELDS:
        if f.positive and f.name in g and not g[f.name] > 0:
            raise DataFileError(f"{path}: field {f.name!r} must be positive; found {g[f.name]} {f.unit}")
    if "mass.mass" in g:
        mass = g["mass.mass"]
    else:
        mass = g["mass.weight"] / g["mass.g0"]
        if not (np.isfinite(mass) and mass > 0):
            raise DataFileError(f"{path}: fields 'mass.weight' / 'mass.g0' give the mass {mass} slug; "
                                f"it must be finite and positive (g0 = {g['mass.g0']} ft/s^2 is too small)")
        try:
            check_field("mass.mass", mass, f"{path}: fields 'mass.weight' / 'mass.g0' give a mass that")
        except DomainError as e:
            raise DataFileError(str(e)) from None
    if not g["limits.alpha_min"] < g["limits.alpha_max"]:
        raise DataFileError(f"{path}: field 'limits.alpha_min' must be below 'limits.alpha_max'; "
                            f"found {np.rad2deg(g['limits.alpha_min'])} and "
                            f"{np.rad2deg(g['limits.alpha_max'])} deg")
    if isinstance(aero, BettsAero):
        alpha = np.linspace(g["limits.alpha_min"], g["limits.alpha_max"], 1001)
        cd = aero.CD(alpha)
        if not np.all(cd > 0):
            i = int(np.argmin(cd))
            raise DataFileError(
                f"{path}: fields 'aero.b0', 'aero.b1', 'aero.b2' give the drag coefficient "
                f"CD = {cd[i]:.4g} <= 0 at alpha = {np.rad2deg(alpha[i]):.3f} deg, inside "
                "[limits.alpha_min, limits.alpha_max]; drag must be positive")
    return mass


def load_vehicle(path=None):
    """Load a :class:`Vehicle` from a TOML data file.

    Parameters
    ----------
    path : str or Path, optional
        The data file; ``rlv_igc/data/vehicle.toml`` if None.

    Returns
    -------
    Vehicle

    Raises
    ------
    DataFileError
        The file is missing, a directory, not UTF-8 or not TOML; lacks a
        field or has an unknown (misspelled) one; gives a number without a
        source, a boolean, a string or a list where a number belongs (or
        the wrong shape), or a unit unknown to pint or of another dimension
        than the field's (the message names the expected dimension);
        or describes no physical vehicle: a limit, length, area or
        atmosphere constant not positive, an infinite mass (tiny g0),
        ``alpha_min >= alpha_max``, an inertia that is not positive
        definite, drag not positive over the alpha range. The message
        names the file and the field.

    Examples
    --------
    >>> v = load_vehicle()
    >>> v.Ixx, v.Ixz
    (434270.0, 17880.0)
    >>> round(float(np.rad2deg(v.delta_max[0])), 6)
    40.0
    """
    path = Path(DEFAULT_VEHICLE_PATH if path is None else path)
    text = read_text(path, "vehicle data file")
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise DataFileError(f"vehicle data file {path} is not valid TOML: {e}") from None

    vals, sources = {}, {}
    given = [k for k in ("mass.weight", "mass.mass") if _has(raw, k)]
    if len(given) != 1:
        raise DataFileError(f"{path}: give exactly one of the fields 'mass.weight' (lbf) and 'mass.mass' "
                            f"(slug); found {given or 'neither (lacks the field mass.weight)'}")
    for f in VEHICLE_FIELDS:
        if f.required == "always" or f.name in given:
            vals[f.name], sources[f.name] = _entry(raw, f.name, path)
    check_known_keys(raw, _KNOWN_FIELDS, path)

    model = raw.get("aero", {}).get("model")
    if model == "betts":
        for f in VEHICLE_FIELDS:
            if f.required == "betts":
                vals[f.name], sources[f.name] = _entry(raw, f.name, path)
        aero = BettsAero(*(vals[f"aero.{k}"] for k in ("a0", "a1", "b0", "b1", "b2")))
    elif model == "table":
        tpath = raw["aero"].get("table")
        if not tpath:
            raise DataFileError(f"{path}: [aero] model = 'table' needs table = '<file.json>'")
        tpath = Path(tpath)
        if not tpath.is_absolute():
            tpath = path.parent / tpath
        aero = load_aero_table(tpath)
        sources["aero.table"] = aero.source
    else:
        raise DataFileError(f"{path}: [aero] model must be 'betts' or 'table'; found {model!r}")

    names = tuple(raw.get("surfaces", {}).get("names", ()))
    if names != SURFACES:
        raise DataFileError(f"{path}: surfaces.names must be {list(SURFACES)}; found {list(names)}")
    dmin, dmax = np.atleast_1d(vals["surfaces.delta_min"]), np.atleast_1d(vals["surfaces.delta_max"])
    for nm, d in (("delta_min", dmin), ("delta_max", dmax)):
        if d.shape != (len(SURFACES),):
            raise DataFileError(f"{path}: surfaces.{nm} must have {len(SURFACES)} entries; found shape {d.shape}")
    if np.any(dmin >= dmax):
        raise DataFileError(f"{path}: surfaces.delta_min must be below delta_max; found {dmin} and {dmax}")

    g = vals
    b, c = g["geometry.b"], g["geometry.c"]
    mmodel = raw.get("moments", {}).get("model", "linear")
    if mmodel == "linear":
        moments = _moment_model(path, MomentModel,
            Cm0=g["moments.Cm0"], Cm_alpha=g["moments.Cm_alpha"], Cl_beta=g["moments.Cl_beta"],
            Cn_beta=g["moments.Cn_beta"], Cl_p=g["moments.Cl_p"], Cl_r=g["moments.Cl_r"],
            Cm_q=g["moments.Cm_q"], Cn_p=g["moments.Cn_p"], Cn_r=g["moments.Cn_r"],
            B=g["moments.B"], b=b, c=c)
    elif mmodel == "table":
        mpath = raw["moments"].get("table")
        if not mpath:
            raise DataFileError(f"{path}: [moments] model = 'table' needs table = '<file.json>'")
        mpath = Path(mpath) if Path(mpath).is_absolute() else path.parent / mpath
        mtab = load_aero_table(mpath)
        sources["moments.table"] = mtab.source
        # the rate-damping derivatives stay scalar entries of the TOML file
        moments = _moment_model(path, TableMomentModel, mtab, g["moments.Cl_p"], g["moments.Cl_r"], g["moments.Cm_q"],
                                   g["moments.Cn_p"], g["moments.Cn_r"], b, c)
    else:
        raise DataFileError(f"{path}: [moments] model must be 'linear' or 'table'; found {mmodel!r}")
    try:
        I = inertia_matrix(g["inertia.Ixx"], g["inertia.Iyy"], g["inertia.Izz"],
                           g["inertia.Ixz"], g["inertia.Ixy"], g["inertia.Iyz"])
    except ValueError as e:
        raise DataFileError(f"{path}: fields 'inertia.*' do not give a valid inertia tensor: {e}") from None
    mass = _check_physics(g, aero, path)
    actuators = _actuators(raw, path, sources)
    rcs = _rcs(raw, path, sources)
    try:
        return _build(path, raw, g, names, dmin, dmax, sources, mass, I, aero, moments, actuators,
                      rcs)
    except (DomainError, NonFiniteError, InputTypeError, DimensionError) as e:
        raise DataFileError(f"{path}: {e}") from None


def _optional_section(raw, path, sources, section, off, on, build):
    """An optional effector section ``[section]``: None for ``model = off`` (the default), else
    ``build(values)`` from its ``VEHICLE_FIELDS`` (``required == section``) for ``model = on``."""
    model = raw.get(section, {}).get("model", off)
    if model == off:
        extra = sorted(k for k in raw.get(section, {}) if k != "model")
        if extra:
            raise DataFileError(f"{path}: [{section}] model = '{off}' takes no numbers; found "
                                f"{extra} (set model = '{on}' to use them)")
        return None
    if model != on:
        raise DataFileError(f"{path}: [{section}] model must be '{off}' or '{on}'; "
                            f"found {model!r}")
    vals = {}
    for f in VEHICLE_FIELDS:
        if f.required == section:
            vals[f.name], sources[f.name] = _entry(raw, f.name, path)
    try:
        return build(vals)
    except (DomainError, NonFiniteError, InputTypeError, DimensionError) as e:
        raise DataFileError(f"{path}: {e}") from None


def _actuators(raw, path, sources):
    """The ``[actuator]`` section: None (ideal surfaces, the default) or SecondOrderActuators."""
    return _optional_section(raw, path, sources, "actuator", "ideal", "second_order",
                             lambda v: SecondOrderActuators(v["actuator.natural_frequency"],
                                                            v["actuator.damping"],
                                                            v["actuator.rate_limit"]))


def _rcs(raw, path, sources):
    """The ``[rcs]`` section: None (no jets, the default) or ReactionControl."""
    return _optional_section(raw, path, sources, "rcs", "none", "jets",
                             lambda v: ReactionControl(*(v[f"rcs.{k}"] for k in (
                                 "torque_limit", "qbar_handover", "mach_handover", "weight"))))


def load_rcs(path=None):
    """Load the ``[rcs]`` section of a TOML file (a whole vehicle file or the section alone).

    Beyond the paper: reaction-control jets as extra effectors up to a
    hand-over (:mod:`rlv_igc.vehicle.rcs`); fly them with
    ``vehicle.replace(rcs=jets)``.

    Parameters
    ----------
    path : str or Path, optional
        Default :data:`RCS_PATH` (the Orbiter's aft jets and entry hand-overs).

    Returns
    -------
    rcs : ReactionControl or None
        None for ``model = "none"`` (or no section).
    sources : dict
        Field name -> its citation or surrogate reason.

    Raises
    ------
    DataFileError
        As :func:`load_vehicle`, for the section's fields.

    Examples
    --------
    >>> jets, src = load_rcs()
    >>> [round(float(x)) for x in jets.qbar_handover[:2]], float(jets.mach_handover[2])
    ([10, 40], 1.0)
    >>> load_vehicle().replace(rcs=jets).rcs is jets
    True
    """
    path = Path(RCS_PATH if path is None else path)
    text = read_text(path, "rcs data file")
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise DataFileError(f"rcs data file {path} is not valid TOML: {e}") from None
    check_known_keys({"rcs": raw.get("rcs", {})}, {"rcs": _KNOWN_FIELDS["rcs"]}, path)
    sources = {}
    return _rcs(raw, path, sources), sources


def load_actuators(path=None):
    """Load the ``[actuator]`` section of a TOML file (a whole vehicle file or the section alone).

    Parameters
    ----------
    path : str or Path, optional
        Default :data:`ACTUATORS_PATH` (second-order hydraulic-class actuators).

    Returns
    -------
    actuators : SecondOrderActuators or None
        None for ``model = "ideal"`` (or no section).
    sources : dict
        Field name -> its citation or surrogate reason.

    Examples
    --------
    >>> act, src = load_actuators()
    >>> v = load_vehicle().replace(actuators=act)
    >>> [round(float(np.rad2deg(r)), 3) for r in v.actuators.rate_limit[[0, 4, 6]]]
    [20.0, 5.0, 20.0]
    """
    path = Path(ACTUATORS_PATH if path is None else path)
    text = read_text(path, "actuator data file")
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise DataFileError(f"actuator data file {path} is not valid TOML: {e}") from None
    check_known_keys({"actuator": raw.get("actuator", {})}, {"actuator": _KNOWN_FIELDS["actuator"]},
                     path)
    sources = {}
    return _actuators(raw, path, sources), sources


def _build(path, raw, g, names, dmin, dmax, sources, mass, I, aero, moments, actuators=None,
           rcs=None):
    """The Vehicle of the checked values ``g`` (its own checks run again: one source)."""
    b, c = g["geometry.b"], g["geometry.c"]
    return Vehicle(
        name=str(raw.get("meta", {}).get("name", path.stem)),
        mass=mass, g0=g["mass.g0"],
        S=g["geometry.S"], b=b, c=c,
        Ixx=g["inertia.Ixx"], Iyy=g["inertia.Iyy"], Izz=g["inertia.Izz"], Ixz=g["inertia.Ixz"],
        inertia=I,
        R_E=g["earth.R_E"], mu=g["earth.mu"], Omega=g["earth.Omega"],
        atmosphere=ExponentialAtmosphere(g["atmosphere.rho0"], g["atmosphere.h_r"], g["atmosphere.a_sound"]),
        aero=aero, moments=moments,
        heating=HeatingModel(g["heating.k"], g["heating.V_ref"], g["heating.exponent"],
                             (g["heating.c0"], g["heating.c1"], g["heating.c2"], g["heating.c3"])),
        heat_rate_max=g["limits.heat_rate_max"], q_max=g["limits.q_max"], n_max=g["limits.n_max"],
        alpha_min=g["limits.alpha_min"], alpha_max=g["limits.alpha_max"],
        surfaces=names, delta_min=dmin, delta_max=dmax, actuators=actuators, rcs=rcs,
        sources=sources,
    )
