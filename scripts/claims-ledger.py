"""The claims ledger (issue 36) of a report's trials.csv, without the study database.

    python scripts/claims-ledger.py docs/results/trials.csv --out docs/results

Writes OUT/claims.md and OUT/claims.csv, as `beaconswarm study report` does from a
database (python/beaconswarm/study/claims.py). trials.csv does not record spent batteries,
so the livelock rows count the other two classes and say so.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from beaconswarm.study import claims


def main() -> int:
    """Read the trials, write the ledger, print its one-line summary."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trials", type=Path, help="a report's trials.csv")
    parser.add_argument("--out", type=Path, required=True, help="where claims.md/.csv go")
    args = parser.parse_args()
    book = claims.ledger_from_csv(args.trials)
    paths = claims.write(book, args.out)
    held, measured, unmeasured = book.counts()
    print(f"{held} of {measured} claims hold ({unmeasured} not measured): {', '.join(paths)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
