"""
A URDF of a Nao-like humanoid, generated from the published NAO H25 facts.

All 26 joints keep their published axes, limits, torques and velocities; links keep their
masses, centres of mass and inertias. The two hand links (``l_gripper``, ``r_gripper``) have no
published inertial data and get a small nominal mass. Collision geometry is primitive:
capsules along the limbs sized to the link offsets, a box torso, a sphere head and box feet
whose soles lie ``FootHeight`` below the ankles.

Pure functions: ``build_urdf`` returns text; ``write_urdf`` is the only one that touches disk.
"""
import os
import tempfile
from typing import Any, Dict, List, Optional, Tuple

from pf_sim_bridge.humanoid.facts import NAO_H25
from pf_sim_bridge.package_data import package_file

#: Nominal mass and inertia for the simplified hand links (not in the published sheet).
HAND_MASS_KG = 0.02
HAND_INERTIA = 2e-6

_HALF_PI = 1.5707963267948966
Shape = Tuple[str, Tuple[float, ...], Tuple[float, float, float], Tuple[float, float, float]]


def _capsule_x(length: float, radius: float, y: float = 0.0, z: float = 0.0) -> Shape:
    """Return a capsule along +x from the link origin (URDF capsules lie along z, so rotate)."""
    body = max(length - 2 * radius, 1e-3)
    return ('capsule', (radius, body), (length / 2, y, z), (0.0, _HALF_PI, 0.0))


def _capsule_down(length: float, radius: float, x: float = 0.0) -> Shape:
    """Return a capsule along -z from the link origin."""
    body = max(length - 2 * radius, 1e-3)
    return ('capsule', (radius, body), (x, 0.0, -length / 2), (0.0, 0.0, 0.0))


def collision_shapes(facts: Dict[str, Any]) -> Dict[str, List[Shape]]:
    """Primitive collision shapes per link, sized from the published link lengths."""
    ll = facts['link_lengths_m']
    foot_z = -ll['FootHeight'] + 0.01
    shapes: Dict[str, List[Shape]] = {
        'torso': [('box', (0.09, 0.12, 0.17), (-0.01, 0.0, 0.035), (0.0, 0.0, 0.0))],
        'Head': [('sphere', (0.062,), (0.0, 0.0, 0.055), (0.0, 0.0, 0.0))],
    }
    for side, sign in (('L', 1.0), ('R', -1.0)):
        low = side.lower()
        shapes[side + 'Bicep'] = [_capsule_x(ll['UpperArmLength'], 0.025,
                                             y=sign * ll['ElbowOffsetY'])]
        shapes[side + 'ForeArm'] = [_capsule_x(ll['LowerArmLength'], 0.022)]
        shapes[low + '_wrist'] = [_capsule_x(ll['HandOffsetX'], 0.02)]
        shapes[side + 'Thigh'] = [_capsule_down(ll['ThighLength'], 0.03)]
        shapes[side + 'Tibia'] = [_capsule_down(ll['TibiaLength'], 0.027)]
        shapes[low + '_ankle'] = [('box', (0.16, 0.09, 0.02), (0.02, sign * 0.01, foot_z),
                                   (0.0, 0.0, 0.0))]
    return shapes


def _fmt(values: Tuple[float, ...]) -> str:
    return ' '.join(f'{v:.6g}' for v in values)


def _geometry(kind: str, size: Tuple[float, ...]) -> str:
    if kind == 'box':
        return f'<box size="{_fmt(size)}"/>'
    if kind == 'sphere':
        return f'<sphere radius="{size[0]:.6g}"/>'
    return f'<capsule radius="{size[0]:.6g}" length="{size[1]:.6g}"/>'


def _inertial(mass: float, com: Tuple[float, ...], inertia: Dict[str, float]) -> str:
    i = inertia
    return (f'    <inertial>\n      <origin xyz="{_fmt(com)}" rpy="0 0 0"/>\n'
            f'      <mass value="{mass:.6g}"/>\n'
            f'      <inertia ixx="{i["ixx"]:.6g}" ixy="{i["ixy"]:.6g}" ixz="{i["ixz"]:.6g}" '
            f'iyy="{i["iyy"]:.6g}" iyz="{i["iyz"]:.6g}" izz="{i["izz"]:.6g}"/>\n'
            f'    </inertial>\n')


def _link(name: str, facts_link: Optional[Dict[str, Any]], shapes: List[Shape],
          colour: str) -> str:
    if facts_link is None:  # simplified hand: nominal, tiny inertia
        d = HAND_INERTIA
        inertial = _inertial(HAND_MASS_KG, (0.0, 0.0, 0.0),
                             {'ixx': d, 'ixy': 0.0, 'ixz': 0.0, 'iyy': d, 'iyz': 0.0, 'izz': d})
    else:
        inertial = _inertial(facts_link['mass_kg'], tuple(facts_link['com_xyz_m']),
                             facts_link['inertia_kg_m2'])
    parts = [f'  <link name="{name}">\n', inertial]
    for kind, size, xyz, rpy in shapes:
        origin = f'<origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>'
        geom = _geometry(kind, size)
        parts.append(f'    <visual>\n      {origin}\n      <geometry>{geom}</geometry>\n'
                     f'      <material name="{colour}"/>\n    </visual>\n')
        parts.append(f'    <collision>\n      {origin}\n      <geometry>{geom}</geometry>\n'
                     f'    </collision>\n')
    parts.append('  </link>\n')
    return ''.join(parts)


def _joint(j: Dict[str, Any], damping: float) -> str:
    return (f'  <joint name="{j["name"]}" type="revolute">\n'
            f'    <parent link="{j["parent"]}"/>\n    <child link="{j["child"]}"/>\n'
            f'    <origin xyz="{_fmt(tuple(j["origin_xyz_m"]))}" rpy="0 0 0"/>\n'
            f'    <axis xyz="{_fmt(tuple(j["axis"]))}"/>\n'
            f'    <limit lower="{j["lower_rad"]:.6g}" upper="{j["upper_rad"]:.6g}" '
            f'effort="{j["max_torque_nm"]:.6g}" velocity="{j["max_velocity_rad_s"]:.6g}"/>\n'
            f'    <dynamics damping="{damping:.6g}" friction="0"/>\n  </joint>\n')


def build_urdf(facts: Optional[Dict[str, Any]] = None, damping: float = 0.02) -> str:
    """URDF text of the humanoid, root link ``torso`` (a floating base in PyBullet)."""
    facts = NAO_H25 if facts is None else facts
    links = {link['name']: link for link in facts['links']}
    shapes = collision_shapes(facts)
    children = [j['child'] for j in facts['joints']]
    if 'torso' not in links:
        raise ValueError('facts must describe a torso link')
    parts = ['<?xml version="1.0"?>\n<robot name="nao_h25_like">\n',
             '  <material name="body"><color rgba="0.92 0.92 0.95 1"/></material>\n',
             '  <material name="accent"><color rgba="0.15 0.35 0.85 1"/></material>\n']
    accent = {'Head', 'l_ankle', 'r_ankle', 'LForeArm', 'RForeArm'}
    for name in ['torso'] + children:
        colour = 'accent' if name in accent else 'body'
        parts.append(_link(name, links.get(name), shapes.get(name, []), colour))
    for j in facts['joints']:
        parts.append(_joint(j, damping))
    parts.append('</robot>\n')
    return ''.join(parts)


def default_urdf_path() -> str:
    """Where the shipped URDF lives (pf_sim_bridge/models/nao_h25_like.urdf)."""
    return package_file('models', 'nao_h25_like.urdf')


def write_urdf(path: Optional[str] = None, text: Optional[str] = None) -> str:
    """Write the URDF (to a temp file when path is None) and return its path."""
    text = build_urdf() if text is None else text
    if path is None:
        fd, path = tempfile.mkstemp(prefix='nao_h25_like_', suffix='.urdf')
        os.close(fd)
    with open(path, 'w', encoding='utf-8') as fh:
        fh.write(text)
    return path


_generated: Dict[str, str] = {}


def urdf_path() -> str:
    """
    Return a URDF file matching ``build_urdf()``.

    The shipped one if up to date, else a temp file (generated once per process).
    """
    shipped = default_urdf_path()
    text = build_urdf()
    try:
        with open(shipped, encoding='utf-8') as fh:
            if fh.read() == text:
                return shipped
    except OSError:
        pass
    if text not in _generated or not os.path.exists(_generated[text]):
        _generated[text] = write_urdf(None, text)
    return _generated[text]
