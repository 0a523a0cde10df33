"""The command line from the package: ``python -m lanegame run --seed 3`` is ``lanegame run --seed 3``."""

import sys

from . import _lanegame

if __name__ == "__main__":
    sys.exit(_lanegame.main(sys.argv[1:]))
