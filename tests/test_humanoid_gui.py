"""The humanoid loads in PyBullet's GUI mode (on a virtual display, Xvfb)."""
import shutil
import subprocess
import sys

import pytest

SCRIPT = """
import pybullet as p
from pf_sim_bridge.humanoid.robot import Humanoid
h = Humanoid(gui=True)
info = p.getConnectionInfo(h.client)
h.step(240)
print('RESULT', info['connectionMethod'] == p.GUI, h.torso_tilt_deg())
h.close()
"""


@pytest.mark.skipif(shutil.which('xvfb-run') is None,
                    reason='needs xvfb-run (Debian package xvfb; scripts/test.sh installs it)')
def test_loads_and_stands_in_gui_mode():
    proc = subprocess.run(['xvfb-run', '-a', sys.executable, '-P', '-c', SCRIPT],
                          capture_output=True, text=True, timeout=180)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith('RESULT')]
    assert proc.returncode == 0 and lines, proc.stderr[-2000:]
    _, is_gui, tilt = lines[0].split()
    assert is_gui == 'True' and float(tilt) < 5.0
