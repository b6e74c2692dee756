"""Reading the package's data files: text, numbers, known fields.

Shared by :func:`rlv_igc.vehicle.load_vehicle` (TOML) and
:func:`rlv_igc.vehicle.aero.load_aero_table` (JSON). Everything wrong with
a file is a :class:`~rlv_igc.errors.DataFileError` that names the file
and the field; nothing is coerced (a boolean or the string ``"32.174"`` is
not a number, a one-element list is not a scalar).
"""

from numbers import Real
from pathlib import Path

import numpy as np

from rlv_igc.errors import DataFileError

__all__ = ["read_text", "numeric", "check_known_keys"]


def read_text(path, what):
    """The UTF-8 text of ``path``, or a DataFileError naming it.

    Examples
    --------
    >>> read_text("/no/such/file.toml", "vehicle data file")
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DataFileError: vehicle data file not found: /no/such/file.toml
    """
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataFileError(f"{what} not found: {path}") from None
    except IsADirectoryError:
        raise DataFileError(f"{what} {path} is a directory, not a file") from None
    except PermissionError:
        raise DataFileError(f"{what} {path} cannot be read (permission denied)") from None
    except UnicodeDecodeError as e:
        raise DataFileError(f"{what} {path} is not UTF-8 text ({e.reason} at byte {e.start})") from None
    except OSError as e:
        raise DataFileError(f"{what} {path} cannot be read: {e.strerror or e}") from None


def _shape_of(value, where):
    """Shape of a nested list of real numbers (bools and strings refused)."""
    if isinstance(value, bool) or (not isinstance(value, (Real, list, tuple))):
        raise DataFileError(f"{where} must be a number or a list of numbers; found "
                            f"{type(value).__name__} {value!r}")
    if not isinstance(value, (list, tuple)):
        return ()
    if not value:
        return (0,)
    shapes = {_shape_of(v, where) for v in value}
    if len(shapes) != 1:
        raise DataFileError(f"{where} must be a rectangular array; found rows of shapes {sorted(shapes)}")
    return (len(value),) + shapes.pop()


def numeric(value, where, shape=None):
    """``value`` as a float array, checked for type, shape and finiteness.

    Parameters
    ----------
    value : object
        As read from the file (int, float or nested lists of them).
    where : str
        ``"<file>: field 'name'"``, used in the messages.
    shape : tuple of int or None, optional
        Required shape (``()`` for a scalar); None accepts any.

    Examples
    --------
    >>> float(numeric(2690, "f: field 'S'", ()))
    2690.0
    >>> numeric(True, "f: field 'S'", ())
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DataFileError: f: field 'S' must be a number or a list of numbers; found bool True
    """
    found = _shape_of(value, where)
    if shape is not None and found != tuple(shape):
        want = "a scalar" if shape == () else f"shape {tuple(shape)}"
        raise DataFileError(f"{where} must be {want}; found shape {found}")
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)):
        raise DataFileError(f"{where} must be finite; found {value!r}")
    return a


def check_known_keys(node, allowed, path, prefix=""):
    """Raise on any key of ``node`` not in the tree ``allowed`` (a misspelling).

    ``allowed`` maps a key to a nested dict of allowed sub-keys, or to None
    for a leaf whose value is not inspected further.

    Examples
    --------
    >>> check_known_keys({"a": {"b": 1}}, {"a": {"b": None}}, "f.toml")
    >>> check_known_keys({"a": {"bb": 1}}, {"a": {"b": None}}, "f.toml")
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DataFileError: f.toml: unknown field 'a.bb' (misspelled?); known here: ['b']
    """
    if not isinstance(node, dict):
        return
    for key, sub in node.items():
        dotted = f"{prefix}{key}"
        if key not in allowed:
            raise DataFileError(f"{path}: unknown field {dotted!r} (misspelled?); "
                                f"known here: {sorted(allowed)}")
        if allowed[key] is not None:
            check_known_keys(sub, allowed[key], path, dotted + ".")
