"""Controller pairs written in Python (docs/controllers.md).

`beaconswarm.examples.paper.PaperPair` is the paper's algorithm, both roles, in
NumPy: run it as `algorithm = "python:beaconswarm.examples.paper:PaperPair"`.
"""
