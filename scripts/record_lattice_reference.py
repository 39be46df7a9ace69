"""
Record each posture lattice's reference model in pf_sim_bridge/data/lattice_reference.json.

The evaluator scores recommendations on this model (``PostureLattice.reference_model``); a
lattice whose physics matches a recording's fingerprint loads it instead of simulating every
(posture, action) pair again (about a minute on 13 postures, two on 20). Run it again after
changing the lattice's physics: tests/test_humanoid_lattice.py fails until the recording is
what the simulator gives. Usage: scripts/record_lattice_reference.sh [--sizes 13 20]
"""
import argparse
import json
import sys
import time
from typing import List

from pf_sim_bridge.humanoid.lattice import PostureLattice, RECORDED_REFERENCE


def main(argv: List[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--sizes', type=int, nargs='+', default=[13, 20])
    opts = ap.parse_args(argv)
    try:
        with open(RECORDED_REFERENCE) as f:
            record = json.load(f)
    except (OSError, ValueError):
        record = {}
    for n in opts.sizes:
        t0 = time.perf_counter()
        world = PostureLattice(n, use_recorded=False)
        model = world.reference_model()
        record[str(n)] = {'fingerprint': world.fingerprint(),
                          'triplets_per_pair': world.reference_triplets_per_pair,
                          'seed': world.reference_seed, 'transitions': model.tolist()}
        world.close()
        print(f'{n} postures: fingerprint {record[str(n)]["fingerprint"]}, '
              f'{time.perf_counter() - t0:.0f} s')
    with open(RECORDED_REFERENCE, 'w') as f:
        json.dump(record, f, indent=None, sort_keys=True)
        f.write('\n')
    print(f'wrote {RECORDED_REFERENCE}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
