"""
Replay demonstrations live in the PyBullet GUI, one after the other, at real time.

    python -m pf_sim_bridge.humanoid.live_replay CANDIDATES.json [--direct] [--speed 1.0]

CANDIDATES.json is a list of ``pf_msgs/Candidate`` dicts (the terminal's ``r`` key writes the
open question's new and best policies). ``--direct`` runs without a window (tests). Exit 0
done, 2 when the file or a policy cannot be used (with the reason).
"""
import argparse
import json
import sys
from typing import List, Optional

import numpy as np

from pf_msgs_py import Candidate, from_dict, MessageError
from pf_ros.mdp import InvalidPolicyError, table_from_actions

LATTICES = {'nao_lattice13': 13, 'nao_lattice20': 20}


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().split('\n')[0])
    ap.add_argument('candidates')
    ap.add_argument('--direct', action='store_true', help='no window (for tests)')
    ap.add_argument('--speed', type=float, default=1.0, help='1 = real time')
    opts = ap.parse_args(argv)
    try:
        with open(opts.candidates, encoding='utf-8') as fh:
            chosen = [from_dict(d, Candidate) for d in json.load(fh)]
        if not chosen or any(c.task not in LATTICES for c in chosen):
            raise ValueError(f'live replay needs humanoid lattice candidates '
                             f'({sorted(LATTICES)})')
    except (OSError, ValueError, TypeError, MessageError) as exc:
        print(f'live_replay: {exc}', file=sys.stderr)
        return 2
    from pf_sim_bridge.humanoid.lattice import PostureLattice
    from pf_sim_bridge.humanoid.render import LivePacer
    from pf_sim_bridge.humanoid.robot import Humanoid
    world = PostureLattice(LATTICES[chosen[0].task], robot=Humanoid(gui=not opts.direct))
    rng = np.random.default_rng(0)
    try:
        for c in chosen:
            try:
                table = table_from_actions(c.actions, c.steps, world.n_states, world.n_actions)
            except InvalidPolicyError as exc:
                print(f'live_replay: policy {c.policy_id}: {exc}', file=sys.stderr)
                return 2
            pacer = None if opts.direct else LivePacer(opts.speed)
            run = world.run(table, rng, recorder=pacer)
            print(f'policy {c.policy_id}: ' + ' -> '.join(world.spec.names[s]
                                                          for s in run.states))
    finally:
        world.close()
    return 0


if __name__ == '__main__':
    sys.exit(main())
