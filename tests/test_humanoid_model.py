"""The Nao-like humanoid model: URDF facts, loading, standing, fall and blow-up detection."""
import math
from xml.etree import ElementTree

import numpy as np
import pybullet as p
import pytest

from pf_sim_bridge.humanoid import robot as robot_mod
from pf_sim_bridge.humanoid.facts import NAO_H25
from pf_sim_bridge.humanoid.lattice_spec import build_lattice
from pf_sim_bridge.humanoid.robot import Humanoid, JOINT_NAMES, move, posture, SimulationError
from pf_sim_bridge.humanoid.urdf import build_urdf, default_urdf_path


def test_shipped_urdf_is_up_to_date():
    with open(default_urdf_path(), encoding='utf-8') as fh:
        assert fh.read() == build_urdf()


def test_loaded_joints_carry_published_limits(robot):
    assert len(JOINT_NAMES) == 26
    for i, j in enumerate(NAO_H25['joints']):
        info = p.getJointInfo(robot.body, i, physicsClientId=robot.client)
        assert info[1].decode() == j['name']
        assert info[2] == p.JOINT_REVOLUTE
        assert info[8] == pytest.approx(j['lower_rad'], abs=1e-5)
        assert info[9] == pytest.approx(j['upper_rad'], abs=1e-5)
        assert info[10] == pytest.approx(j['max_torque_nm'], abs=1e-4)
        assert info[11] == pytest.approx(j['max_velocity_rad_s'], abs=1e-4)
    root = ElementTree.fromstring(build_urdf())
    for j, elem in zip(NAO_H25['joints'], root.findall('joint')):
        assert elem.get('name') == j['name']
        axis = [float(v) for v in elem.find('axis').get('xyz').split()]
        assert np.allclose(axis, j['axis'])
        xyz = [float(v) for v in elem.find('origin').get('xyz').split()]
        assert np.allclose(xyz, j['origin_xyz_m'])


def test_link_masses_match_the_published_sheet(robot):
    masses = {link['name']: link['mass_kg'] for link in NAO_H25['links']}
    base = p.getDynamicsInfo(robot.body, -1, physicsClientId=robot.client)[0]
    assert base == pytest.approx(masses['torso'], rel=1e-4)
    total = base
    for i, j in enumerate(NAO_H25['joints']):
        m = p.getDynamicsInfo(robot.body, i, physicsClientId=robot.client)[0]
        total += m
        if j['child'] in masses:
            assert m == pytest.approx(masses[j['child']], rel=1e-4)
    assert 4.5 < total < 5.6  # about 5.3 kg


@pytest.mark.parametrize('size', [13, 20])
def test_no_self_contact_in_any_lattice_posture(robot, size):
    """Self-collision is on, but filtered so that no lattice posture starts in contact."""
    for q in build_lattice(size).postures:
        robot.place(q)
        p.performCollisionDetection(physicsClientId=robot.client)
        contacts = p.getContactPoints(robot.body, robot.body, physicsClientId=robot.client)
        assert [c for c in contacts if c[8] < -1e-3] == []


def test_stands_upright_for_30_simulated_seconds(robot):
    robot.place(posture())
    steps = int(round(30.0 / robot.config.time_step))
    worst = 0.0
    for _ in range(steps // 50):
        robot.step(50)
        worst = max(worst, robot.torso_tilt_deg())
        assert robot.check() == 'ok'
    assert worst < 5.0
    pos, _ = robot.base_pose()
    assert pos[2] > 0.3  # still standing tall, not sunk into a crouch
    assert np.max(np.abs(robot.joint_positions() - posture())) < 0.05


def test_pd_control_reaches_a_raised_arm(robot):
    robot.place(posture())
    goal = posture({'RShoulderPitch': -1.2})
    assert move(robot, goal, 0.3, 0.3) == 'ok'
    q = robot.joint_positions()
    assert abs(q[JOINT_NAMES.index('RShoulderPitch')] + 1.2) < 0.1
    hand = robot.link_positions([JOINT_NAMES.index('RHand')])[0]
    head = robot.link_positions([JOINT_NAMES.index('HeadPitch')])[0]
    assert hand[2] > head[2]


def test_a_strong_push_is_a_fall_not_an_error(robot):
    robot.place(posture())
    p.resetBaseVelocity(robot.body, [2.5, 0.0, 0.0], [0.0, 12.0, 0.0],
                        physicsClientId=robot.client)
    assert move(robot, posture(), 0.2, 1.5) == 'fallen'
    assert robot.torso_tilt_deg() > robot_mod.FALL_TILT_DEG


def test_through_the_floor_and_nan_raise_simulation_error(robot):
    robot.place(posture())
    p.resetBasePositionAndOrientation(robot.body, [0, 0, -0.5], [0, 0, 0, 1],
                                      physicsClientId=robot.client)
    with pytest.raises(SimulationError, match='below the floor'):
        robot.check()
    robot.place(posture())
    p.resetBasePositionAndOrientation(robot.body, [math.nan, 0, 0.3], [0, 0, 0, 1],
                                      physicsClientId=robot.client)
    with pytest.raises(SimulationError, match='non-finite'):
        robot.check()
    robot.place(posture())
    assert robot.check() == 'ok'


def test_gui_without_display_is_refused(monkeypatch):
    monkeypatch.delenv('DISPLAY', raising=False)
    monkeypatch.delenv('WAYLAND_DISPLAY', raising=False)
    with pytest.raises(RuntimeError, match='display'):
        Humanoid(gui=True)


def test_unknown_joint_in_posture_is_rejected():
    with pytest.raises(KeyError, match='Elbow'):
        posture({'RElbow': 0.3})
