"""
Published kinematic and inertial facts of the NAO H25 humanoid (V5/V6 class).

The suite's reference sheet, shipped as package data (pf_sim_bridge/data/nao_h25.json): 26
joints with limits, torques and velocities, link offsets, masses, centres of mass and
inertias. Frames: x forward, y left, z up.
"""
import json
import pathlib
from typing import Any, Dict

from pf_sim_bridge.package_data import package_file

#: Package data beside the modules.
FACTS_FILE = pathlib.Path(package_file('data', 'nao_h25.json'))

NAO_H25: Dict[str, Any] = json.loads(FACTS_FILE.read_text('utf-8'))
