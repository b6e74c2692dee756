"""``python -m rlv_igc``: see :mod:`rlv_igc.cli`."""

from rlv_igc.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
