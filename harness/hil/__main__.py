"""`python -m harness.hil ...`: the old spelling of `gpsins hil ...`, kept as an alias."""

from __future__ import annotations

import sys

from harness.cli import main

if __name__ == "__main__":
    sys.exit(main(["hil", *sys.argv[1:]]))
