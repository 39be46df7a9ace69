"""Posture-lattice tasks: structure, physics-driven transitions, demonstrations, bad input."""
import numpy as np
import pybullet as p
import pytest

from pf_ros.mdp import estimate_transitions
from pf_ros.mdp import InvalidPolicyError
from pf_sim_bridge.humanoid.lattice import PostureLattice
from pf_sim_bridge.humanoid.lattice_spec import BRANCHES, build_lattice, model_shortest_path
from pf_sim_bridge.humanoid.lattice_spec import shortest_path_lengths
from pf_sim_bridge.humanoid.replay import ReplayLattice


@pytest.fixture(scope='module')
def world13(robot):
    return PostureLattice(13, robot=robot, reference_triplets_per_pair=6)


@pytest.mark.parametrize('size,length', [(13, 5), (20, 10)])
def test_every_target_is_exactly_the_papers_shortest_path_away(size, length):
    spec = build_lattice(size)
    assert spec.n_states == size
    assert spec.postures.shape == (size, 26)
    assert spec.successors.shape == (size, 3)
    dist = shortest_path_lengths(spec.successors, spec.start)
    assert np.all(dist >= 0)  # every posture reachable
    assert len(spec.targets) >= 3 and 'right_hand_up' in spec.targets
    for name in BRANCHES:
        assert dist[spec.targets[name]] == length
    # postures are distinct enough for a nearest-posture read-back
    gaps = np.linalg.norm(spec.postures[:, None] - spec.postures[None], axis=2)
    assert np.min(gaps[~np.eye(size, dtype=bool)]) > 0.15


def test_unknown_size_or_target_is_rejected(robot):
    with pytest.raises(ValueError, match='n_states'):
        build_lattice(14)
    with pytest.raises(ValueError, match='target'):
        PostureLattice(13, target='moonwalk', robot=robot)


@pytest.mark.parametrize('target', ['crouch', 'ready'])
def test_any_posture_can_be_the_target(robot, target):
    world = PostureLattice(13, target=target, robot=robot)
    assert world.spec.names[world.target] == target
    assert int(np.argmax(world.w_star)) == world.target  # the utility peaks there
    assert world.true_utility(world.flawless_features()) == pytest.approx(1.0)
    assert world.flawless_features()[world.target] > 0  # the intended policy gets there


def test_executor_target_parameter(robot):
    from pf_sim_bridge.executor_core import make_world
    world = make_world('nao_lattice13', 'both_arms_up')
    assert world.target_name == 'both_arms_up'
    world.close()
    assert make_world('nao_lattice13').target_name == 'right_hand_up'
    with pytest.raises(ValueError, match='gridworld'):
        make_world('gridworld', 'crouch')


def test_simulated_model_keeps_the_shortest_path(world13):
    """Physics may fail a move but never offers a shortcut: the model's distance stays 5."""
    model = world13.reference_model()
    dist = model_shortest_path(model, world13.start)
    for name in BRANCHES:
        assert dist[world13.spec.targets[name]] == 5
    ok = np.array([[model[a, s, world13.spec.successors[s, a]]
                    for a in range(3)] for s in range(13)])
    assert ok.mean() > 0.7  # most moves succeed ...


def test_random_triplets_come_from_the_simulator(world13):
    rng = np.random.default_rng(3)
    steps0 = world13.robot.steps
    trip = world13.random_triplets(60, rng)
    assert trip.shape == (60, 3) and trip.dtype.kind == 'i'
    assert world13.robot.steps > steps0 + 60 * 10  # every triplet ran physics
    assert np.all((trip[:, [0, 2]] >= 0) & (trip[:, [0, 2]] < 13))
    assert np.all((trip[:, 1] >= 0) & (trip[:, 1] < 3))
    p_hat = estimate_transitions(trip, 13, 3)
    assert np.allclose(p_hat.sum(axis=2), 1.0)


def test_stochastic_failures_happen(world13):
    """... but not all: the triplets of weak motors include failed moves."""
    rng = np.random.default_rng(5)
    trip = world13.random_triplets(150, rng)
    intended = world13.spec.successors[trip[:, 0], trip[:, 1]]
    success = np.mean(trip[:, 2] == intended)
    assert 0.6 < success < 1.0


def test_intended_policy_demonstration_reaches_the_raised_hand(world13):
    rng = np.random.default_rng(0)
    run = world13.run(world13.intended_policy(), rng, record_joints=True)
    assert run.ok and len(run.states) == 11 and len(run.joint_trace) == 10
    assert run.states[0] == world13.start
    assert world13.target in run.states
    assert run.y.shape == (13,) and run.y.sum() == pytest.approx(1.0)
    assert run.sim_time > 10 * 0.3
    hold = np.full(13, 2)
    y_hold = world13.demonstrate(hold, rng)
    assert y_hold[world13.start] == pytest.approx(1.0)
    assert world13.true_utility(run.y) > world13.true_utility(y_hold)


def test_values_are_normalisable(world13):
    lo, hi = world13.random_policy_value(), world13.optimal_value()
    assert hi > lo
    assert world13.policy_value(world13.intended_policy()) == pytest.approx(hi, abs=0.02)
    assert world13.policy_value(np.full(13, 2)) < lo


@pytest.mark.parametrize('bad,match', [
    (np.zeros(12, dtype=int), 'shape'),
    (np.full(13, 3), 'outside'),
    (np.full(13, -1), 'outside'),
    (np.array([0.0] * 12 + [np.nan]), 'NaN'),
    (np.array([0.5] * 13), 'integer'),
    (np.array(['a'] * 13), 'numeric'),
])
def test_bad_policy_is_rejected_before_the_simulator(world13, bad, match):
    steps0 = world13.robot.steps
    with pytest.raises(InvalidPolicyError, match=match):
        world13.run(bad, np.random.default_rng(0))
    with pytest.raises(InvalidPolicyError):
        world13.policy_value(bad)
    assert world13.robot.steps == steps0


def test_blow_up_ends_the_demonstration_with_an_error_flag(world13):
    def through_floor(robot, t):
        if t == 3:
            p.resetBasePositionAndOrientation(robot.body, [0, 0, -1.0], [0, 0, 0, 1],
                                              physicsClientId=robot.client)

    rng = np.random.default_rng(1)
    run = world13.run(world13.intended_policy(), rng, perturb=through_floor)
    assert not run.ok and 'floor' in run.error and 'action 3' in run.error
    assert len(run.states) == 4
    assert run.y.sum() == pytest.approx(1.0)
    # the world is usable again afterwards
    again = world13.run(world13.intended_policy(), rng)
    assert again.ok and len(again.states) == 11


def test_nan_state_ends_the_demonstration_with_an_error_flag(world13):
    def nan_torso(robot, t):
        p.resetBasePositionAndOrientation(robot.body, [np.nan, 0, 0.3], [0, 0, 0, 1],
                                          physicsClientId=robot.client)

    run = world13.run(world13.intended_policy(), np.random.default_rng(1), perturb=nan_torso)
    assert not run.ok and 'non-finite' in run.error and len(run.states) == 1


def test_a_fall_sends_the_robot_back_to_the_start(world13):
    def shove(robot, t):
        if t == 2:
            p.resetBaseVelocity(robot.body, [2.5, 0, 0], [0, 12.0, 0],
                                physicsClientId=robot.client)

    run = world13.run(world13.intended_policy(), np.random.default_rng(2), perturb=shove)
    assert run.ok and run.falls >= 1
    assert run.states[3] == world13.start


def test_replay_lattice_draws_moves_from_the_reference_model(world13):
    replay = ReplayLattice(world13)
    rng = np.random.default_rng(2)
    triplets = replay.random_triplets(30_000, rng)
    model = estimate_transitions(triplets, 13, 3)
    np.testing.assert_allclose(model, world13.reference_model(), atol=0.05)
    y = replay.demonstrate(world13.intended_policy(), rng)
    assert y.shape == (13,) and y.sum() == pytest.approx(1.0)
    assert replay.true_utility(y) == world13.true_utility(y)
    with pytest.raises(InvalidPolicyError):
        replay.demonstrate([0] * 12, rng)


def test_reference_model_built_in_chunks_is_the_one_built_at_once(robot):
    whole = PostureLattice(13, robot=robot, reference_triplets_per_pair=2).reference_model()
    chunked = PostureLattice(13, robot=robot, reference_triplets_per_pair=2)
    calls = 1
    while not chunked.build_reference(budget_s=0.0):   # one simulated move per call
        calls += 1
    assert calls == 13 * 3 * 2
    np.testing.assert_array_equal(chunked.reference_model(), whole)


def test_the_lattice_family_is_every_posture_but_the_start_as_the_target(world13):
    family, log_prior = ReplayLattice(world13).target_family()
    assert family.shape == (12, 13) and np.exp(log_prior).sum() == pytest.approx(1.0)
    assert np.all(np.argmax(family, axis=1) != world13.start)
    hit = np.flatnonzero(np.all(np.isclose(family, world13.w_star), axis=1))
    assert len(hit) == 1 and np.argmax(family[hit[0]]) == world13.target


def test_the_recorded_reference_is_what_the_simulator_gives(robot, world13):
    """If this fails, re-record data/lattice_reference.json (record_lattice_reference.sh)."""
    recorded = PostureLattice(13, robot=robot)
    assert recorded.build_reference(budget_s=0.0)  # loaded at once, no simulated move
    simulated = PostureLattice(13, robot=robot, use_recorded=False)
    assert simulated.recorded_reference() is not None and not simulated.build_reference(0.0)
    np.testing.assert_array_equal(recorded.reference_model(), simulated.reference_model())
    assert world13.recorded_reference() is None  # other physics (6 moves per pair): simulated


@pytest.mark.parametrize('text', ['not json', '{"13": 5}', '{"13": {"fingerprint": 1}}',
                                  '{"13": {"fingerprint": "FP", "transitions": [[1.0]]}}'])
def test_a_malformed_recording_is_ignored_and_the_model_simulated(tmp_path, monkeypatch,
                                                                  world13, text):
    import pf_sim_bridge.humanoid.lattice as lattice
    path = tmp_path / 'lattice_reference.json'
    path.write_text(text.replace('FP', world13.fingerprint()))
    monkeypatch.setattr(lattice, 'RECORDED_REFERENCE', str(path))
    assert world13.recorded_reference() is None
