"""Published kinematic and inertial facts of the NAO H25 humanoid (V5/V6 class).

The suite's reference sheet, shipped as package data (pf_sim_bridge/data/nao_h25.json): 26
joints with limits, torques and velocities, link offsets, masses, centres of mass and
inertias. Frames: x forward, y left, z up.
"""
from importlib import resources
import json
from typing import Any, Dict

NAO_H25: Dict[str, Any] = json.loads(
    resources.files('pf_sim_bridge').joinpath('data', 'nao_h25.json').read_text('utf-8'))
