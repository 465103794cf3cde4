"""The zoo's held-out seed pools (tools/host/zoo.hpp), for the scripts that make a choice: they
refuse a drive folder of any of them, since choices are made on training seeds only."""
import os
import sys

# name, seeds: kZooScoredSeeds, kZooConfirmationSeeds and kZooFreshSeeds.
HELD_OUT = (("scored", range(2000, 2300)), ("confirmation", range(5000, 5300)),
            ("fresh", range(6000, 6300)))


def refuse_held_out(dirs):
    for d in dirs:
        base = os.path.basename(d.rstrip("/"))
        if not base.isdigit():
            continue
        for name, seeds in HELD_OUT:
            if int(base) in seeds:
                sys.exit(f"{os.path.basename(sys.argv[0])}: {d} is a {name} seed "
                         f"({seeds.start}-{seeds.stop - 1}): choices are made on training seeds "
                         "only")
