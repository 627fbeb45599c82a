"""`python -m beaconswarm` runs the command line."""

import sys

from beaconswarm.cli import main

sys.exit(main())
