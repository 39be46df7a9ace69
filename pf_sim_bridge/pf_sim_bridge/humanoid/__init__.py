"""
A Nao-like humanoid in PyBullet: model, posture-lattice and continuous tasks, rendering.

Modules: ``facts`` (published NAO H25 data), ``urdf`` (URDF generator), ``robot`` (PyBullet
robot, PD control, fall and blow-up detection), ``lattice`` (the paper's Nao experiment),
``continuous`` (parameterised policies with hidden true utilities), ``render`` (offscreen
PNG/GIF frames, side by side comparisons).
"""
