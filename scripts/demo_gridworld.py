"""A scripted PF session on the paper's gridworld in one process: one line per query."""
import argparse

from pf_ros.loop import PFConfig
from pf_sim_bridge.experiment import run_scripted_session, SUCCESS_DEFINITION
from pf_sim_bridge.gridworld import GridWorld


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--budget', type=int, default=30, help='queries to ask (default 30)')
    parser.add_argument('--seed', type=int, default=1, help='random seed (default 1)')
    parser.add_argument('--user-competence', type=float, default=0.25, help='M_E')
    parser.add_argument('--learner-competence', type=float, default=0.25,
                        help='M_A; 0 to learn it online')
    args = parser.parse_args()
    config = PFConfig(competence=args.learner_competence or None)

    def show(q: int, score: float, latency: float, new: bool) -> None:
        print(f'query {q:3d}  answer={"new " if new else "best"}  '
              f'recommended utility={score:6.3f}  learner latency={latency * 1000:6.1f} ms',
              flush=True)

    result = run_scripted_session(GridWorld(), args.user_competence, config, args.budget,
                                  args.seed, on_query=show)
    qts = result.queries_to_success
    print(f'\nsummary: queries to success = {qts if qts else "not reached"} of {args.budget}; '
          f'final utility {result.normalised[-1]:.3f}; user error rate {result.error_rate:.2f}; '
          f'median latency {sorted(result.latencies)[len(result.latencies) // 2] * 1000:.1f} ms')
    print(SUCCESS_DEFINITION)
    return 0 if qts else 1


if __name__ == '__main__':
    raise SystemExit(main())
