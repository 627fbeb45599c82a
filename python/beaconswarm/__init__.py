"""beaconswarm: simulate swarms of flying robots that search buildings without GPS or maps."""

__version__ = "0.1.0"
