"""Published kinematic and inertial facts of the NAO H25 humanoid (V5/V6 class).

Copied verbatim from the suite's reference sheet (shared/reference/nao_h25.json): 26 joints
with limits, torques and velocities, link offsets, masses, centres of mass and inertias.
Frames: x forward, y left, z up. Kept as Python so that it ships with the package.
"""
import json
from typing import Any, Dict

NAO_H25: Dict[str, Any] = json.loads("""
{
 "robot": "NAO H25 (V5/V6 class) humanoid, about 0.58 m tall, about 5.3 kg",
 "link_lengths_m": {
  "NeckOffsetZ": 0.1265,
  "ShoulderOffsetY": 0.098,
  "ShoulderOffsetZ": 0.1,
  "UpperArmLength": 0.105,
  "ElbowOffsetY": 0.015,
  "LowerArmLength": 0.05595,
  "HandOffsetX": 0.05775,
  "HandOffsetZ": 0.01231,
  "HipOffsetZ": 0.085,
  "HipOffsetY": 0.05,
  "ThighLength": 0.1,
  "TibiaLength": 0.1029,
  "FootHeight": 0.04519
 },
 "joints": [
  {
   "name": "HeadYaw",
   "parent": "torso",
   "child": "Neck",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.1265
   ],
   "axis": [
    0.0,
    0.0,
    1.0
   ],
   "lower_rad": -2.08567,
   "upper_rad": 2.08567,
   "max_torque_nm": 1.547,
   "max_velocity_rad_s": 8.26797
  },
  {
   "name": "HeadPitch",
   "parent": "Neck",
   "child": "Head",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    0.0,
    1.0,
    0.0
   ],
   "lower_rad": -0.671952,
   "upper_rad": 0.514872,
   "max_torque_nm": 1.532,
   "max_velocity_rad_s": 7.19407
  },
  {
   "name": "LShoulderPitch",
   "parent": "torso",
   "child": "LShoulder",
   "origin_xyz_m": [
    0.0,
    0.098,
    0.1
   ],
   "axis": [
    0.0,
    1.0,
    0.0
   ],
   "lower_rad": -2.08567,
   "upper_rad": 2.08567,
   "max_torque_nm": 1.329,
   "max_velocity_rad_s": 8.26797
  },
  {
   "name": "LShoulderRoll",
   "parent": "LShoulder",
   "child": "LBicep",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    0.0,
    0.0,
    1.0
   ],
   "lower_rad": -0.314159,
   "upper_rad": 1.32645,
   "max_torque_nm": 1.7835,
   "max_velocity_rad_s": 7.19407
  },
  {
   "name": "LElbowYaw",
   "parent": "LBicep",
   "child": "LElbow",
   "origin_xyz_m": [
    0.105,
    0.015,
    0.0
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": -2.08567,
   "upper_rad": 2.08567,
   "max_torque_nm": 1.547,
   "max_velocity_rad_s": 8.26797
  },
  {
   "name": "LElbowRoll",
   "parent": "LElbow",
   "child": "LForeArm",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    0.0,
    0.0,
    1.0
   ],
   "lower_rad": -1.54462,
   "upper_rad": -0.0349066,
   "max_torque_nm": 1.532,
   "max_velocity_rad_s": 7.19407
  },
  {
   "name": "LWristYaw",
   "parent": "LForeArm",
   "child": "l_wrist",
   "origin_xyz_m": [
    0.05595,
    0.0,
    0.0
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": -1.82387,
   "upper_rad": 1.82387,
   "max_torque_nm": 0.4075,
   "max_velocity_rad_s": 24.6229
  },
  {
   "name": "LHand",
   "parent": "l_wrist",
   "child": "l_gripper",
   "origin_xyz_m": [
    0.05775,
    0.0,
    -0.01231
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": 0.0,
   "upper_rad": 1.0,
   "max_torque_nm": 0.292,
   "max_velocity_rad_s": 8.33
  },
  {
   "name": "RShoulderPitch",
   "parent": "torso",
   "child": "RShoulder",
   "origin_xyz_m": [
    0.0,
    -0.098,
    0.1
   ],
   "axis": [
    0.0,
    1.0,
    0.0
   ],
   "lower_rad": -2.08567,
   "upper_rad": 2.08567,
   "max_torque_nm": 1.329,
   "max_velocity_rad_s": 8.26797
  },
  {
   "name": "RShoulderRoll",
   "parent": "RShoulder",
   "child": "RBicep",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    0.0,
    0.0,
    1.0
   ],
   "lower_rad": -1.32645,
   "upper_rad": 0.314159,
   "max_torque_nm": 1.783,
   "max_velocity_rad_s": 7.19407
  },
  {
   "name": "RElbowYaw",
   "parent": "RBicep",
   "child": "RElbow",
   "origin_xyz_m": [
    0.105,
    -0.015,
    0.0
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": -2.08567,
   "upper_rad": 2.08567,
   "max_torque_nm": 1.547,
   "max_velocity_rad_s": 8.26797
  },
  {
   "name": "RElbowRoll",
   "parent": "RElbow",
   "child": "RForeArm",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    0.0,
    0.0,
    1.0
   ],
   "lower_rad": 0.0349066,
   "upper_rad": 1.54462,
   "max_torque_nm": 1.532,
   "max_velocity_rad_s": 7.19407
  },
  {
   "name": "RWristYaw",
   "parent": "RForeArm",
   "child": "r_wrist",
   "origin_xyz_m": [
    0.05595,
    0.0,
    0.0
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": -1.82387,
   "upper_rad": 1.82387,
   "max_torque_nm": 0.4075,
   "max_velocity_rad_s": 24.6229
  },
  {
   "name": "RHand",
   "parent": "r_wrist",
   "child": "r_gripper",
   "origin_xyz_m": [
    0.05775,
    0.0,
    -0.01213
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": 0.0,
   "upper_rad": 1.0,
   "max_torque_nm": 0.292,
   "max_velocity_rad_s": 8.33
  },
  {
   "name": "LHipYawPitch",
   "parent": "torso",
   "child": "LPelvis",
   "origin_xyz_m": [
    0.0,
    0.05,
    -0.085
   ],
   "axis": [
    0.0,
    0.707106,
    -0.707106
   ],
   "lower_rad": -1.14529,
   "upper_rad": 0.740718,
   "max_torque_nm": 3.348,
   "max_velocity_rad_s": 4.16174
  },
  {
   "name": "LHipRoll",
   "parent": "LPelvis",
   "child": "LHip",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": -0.379435,
   "upper_rad": 0.79046,
   "max_torque_nm": 3.348,
   "max_velocity_rad_s": 4.16174
  },
  {
   "name": "LHipPitch",
   "parent": "LHip",
   "child": "LThigh",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    0.0,
    1.0,
    0.0
   ],
   "lower_rad": -1.53589,
   "upper_rad": 0.48398,
   "max_torque_nm": 3.023,
   "max_velocity_rad_s": 6.40239
  },
  {
   "name": "LKneePitch",
   "parent": "LThigh",
   "child": "LTibia",
   "origin_xyz_m": [
    0.0,
    0.0,
    -0.1
   ],
   "axis": [
    0.0,
    1.0,
    0.0
   ],
   "lower_rad": -0.0923279,
   "upper_rad": 2.11255,
   "max_torque_nm": 3.023,
   "max_velocity_rad_s": 6.40239
  },
  {
   "name": "LAnklePitch",
   "parent": "LTibia",
   "child": "LAnklePitch",
   "origin_xyz_m": [
    0.0,
    0.0,
    -0.1029
   ],
   "axis": [
    0.0,
    1.0,
    0.0
   ],
   "lower_rad": -1.18944,
   "upper_rad": 0.922581,
   "max_torque_nm": 3.023,
   "max_velocity_rad_s": 6.40239
  },
  {
   "name": "LAnkleRoll",
   "parent": "LAnklePitch",
   "child": "l_ankle",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": -0.397761,
   "upper_rad": 0.768992,
   "max_torque_nm": 3.348,
   "max_velocity_rad_s": 4.16174
  },
  {
   "name": "RHipYawPitch",
   "parent": "torso",
   "child": "RPelvis",
   "origin_xyz_m": [
    0.0,
    -0.05,
    -0.085
   ],
   "axis": [
    0.0,
    0.707106,
    0.707106
   ],
   "lower_rad": -1.14529,
   "upper_rad": 0.740718,
   "max_torque_nm": 3.348,
   "max_velocity_rad_s": 4.16174
  },
  {
   "name": "RHipRoll",
   "parent": "RPelvis",
   "child": "RHip",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": -0.79046,
   "upper_rad": 0.379435,
   "max_torque_nm": 3.348,
   "max_velocity_rad_s": 4.16174
  },
  {
   "name": "RHipPitch",
   "parent": "RHip",
   "child": "RThigh",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    0.0,
    1.0,
    0.0
   ],
   "lower_rad": -1.53589,
   "upper_rad": 0.48398,
   "max_torque_nm": 3.0226,
   "max_velocity_rad_s": 6.40239
  },
  {
   "name": "RKneePitch",
   "parent": "RThigh",
   "child": "RTibia",
   "origin_xyz_m": [
    0.0,
    0.0,
    -0.1
   ],
   "axis": [
    0.0,
    1.0,
    0.0
   ],
   "lower_rad": -0.0923279,
   "upper_rad": 2.11255,
   "max_torque_nm": 3.0226,
   "max_velocity_rad_s": 6.40239
  },
  {
   "name": "RAnklePitch",
   "parent": "RTibia",
   "child": "RAnklePitch",
   "origin_xyz_m": [
    0.0,
    0.0,
    -0.1029
   ],
   "axis": [
    0.0,
    1.0,
    0.0
   ],
   "lower_rad": -1.1863,
   "upper_rad": 0.932006,
   "max_torque_nm": 3.0226,
   "max_velocity_rad_s": 6.40239
  },
  {
   "name": "RAnkleRoll",
   "parent": "RAnklePitch",
   "child": "r_ankle",
   "origin_xyz_m": [
    0.0,
    0.0,
    0.0
   ],
   "axis": [
    1.0,
    0.0,
    0.0
   ],
   "lower_rad": -0.768992,
   "upper_rad": 0.397761,
   "max_torque_nm": 3.348,
   "max_velocity_rad_s": 4.16174
  }
 ],
 "links": [
  {
   "name": "Neck",
   "mass_kg": 0.07842,
   "com_xyz_m": [
    -1e-05,
    0.0,
    -0.02742
   ],
   "inertia_kg_m2": {
    "ixx": 1.60324e-05,
    "ixy": 1.57e-09,
    "ixz": 3.16276e-09,
    "iyy": 1.70394e-05,
    "iyz": -5.295e-08,
    "izz": 5.53372e-06
   }
  },
  {
   "name": "Head",
   "mass_kg": 0.60533,
   "com_xyz_m": [
    -0.00112,
    0.0,
    0.05258
   ],
   "inertia_kg_m2": {
    "ixx": 0.000957766,
    "ixy": 8.78814e-06,
    "ixz": 5.33702e-06,
    "iyy": 0.000816836,
    "iyz": -2.99579e-05,
    "izz": 0.000984976
   }
  },
  {
   "name": "LPelvis",
   "mass_kg": 0.06981,
   "com_xyz_m": [
    -0.00781,
    -0.01114,
    0.02661
   ],
   "inertia_kg_m2": {
    "ixx": 2.3407e-05,
    "ixy": 1.07922e-06,
    "ixz": -1.76003e-06,
    "iyy": 4.76355e-05,
    "iyz": 2.76058e-06,
    "izz": 4.97021e-05
   }
  },
  {
   "name": "LHip",
   "mass_kg": 0.14053,
   "com_xyz_m": [
    -0.01549,
    0.00029,
    -0.00515
   ],
   "inertia_kg_m2": {
    "ixx": 2.38445e-05,
    "ixy": -6.53605e-07,
    "ixz": 7.12893e-06,
    "iyy": 6.08246e-05,
    "iyz": -2.14072e-07,
    "izz": 5.43691e-05
   }
  },
  {
   "name": "LThigh",
   "mass_kg": 0.38968,
   "com_xyz_m": [
    0.00138,
    0.00221,
    -0.05373
   ],
   "inertia_kg_m2": {
    "ixx": 0.000509844,
    "ixy": 2.11296e-06,
    "ixz": 5.64129e-05,
    "iyy": 0.000465358,
    "iyz": -7.91029e-06,
    "izz": 0.000301098
   }
  },
  {
   "name": "LTibia",
   "mass_kg": 0.30142,
   "com_xyz_m": [
    0.00453,
    0.00225,
    -0.04936
   ],
   "inertia_kg_m2": {
    "ixx": 0.000446171,
    "ixy": 3.70584e-06,
    "ixz": -3.09008e-05,
    "iyy": 0.000388084,
    "iyz": 6.01953e-06,
    "izz": 0.000185516
   }
  },
  {
   "name": "LAnklePitch",
   "mass_kg": 0.13416,
   "com_xyz_m": [
    0.00045,
    0.00029,
    0.00685
   ],
   "inertia_kg_m2": {
    "ixx": 3.22034e-05,
    "ixy": -8.83212e-09,
    "ixz": 4.27549e-06,
    "iyy": 6.7943e-05,
    "iyz": 2.84849e-07,
    "izz": 5.48269e-05
   }
  },
  {
   "name": "l_ankle",
   "mass_kg": 0.17184,
   "com_xyz_m": [
    0.02542,
    0.0033,
    -0.03239
   ],
   "inertia_kg_m2": {
    "ixx": 8.72911e-05,
    "ixy": 8.71925e-06,
    "ixz": -2.10563e-06,
    "iyy": 0.000353024,
    "iyz": 3.73459e-07,
    "izz": 0.000412846
   }
  },
  {
   "name": "RPelvis",
   "mass_kg": 0.06981,
   "com_xyz_m": [
    -0.00781,
    0.01114,
    0.02661
   ],
   "inertia_kg_m2": {
    "ixx": 3.18766e-05,
    "ixy": -1.07152e-06,
    "ixz": -1.77295e-06,
    "iyy": 5.18361e-05,
    "iyz": -7.00664e-06,
    "izz": 5.39657e-05
   }
  },
  {
   "name": "RHip",
   "mass_kg": 0.14053,
   "com_xyz_m": [
    -0.01549,
    -0.00029,
    -0.00515
   ],
   "inertia_kg_m2": {
    "ixx": 2.38475e-05,
    "ixy": 6.12085e-07,
    "ixz": 7.10235e-06,
    "iyy": 6.0824e-05,
    "iyz": 2.12392e-07,
    "izz": 5.43727e-05
   }
  },
  {
   "name": "RThigh",
   "mass_kg": 0.38968,
   "com_xyz_m": [
    0.00138,
    -0.00221,
    -0.05373
   ],
   "inertia_kg_m2": {
    "ixx": 0.000510607,
    "ixy": -2.02799e-06,
    "ixz": 5.69893e-05,
    "iyy": 0.0004665,
    "iyz": 7.09563e-06,
    "izz": 0.000301333
   }
  },
  {
   "name": "RTibia",
   "mass_kg": 0.30142,
   "com_xyz_m": [
    0.00453,
    -0.00225,
    -0.04936
   ],
   "inertia_kg_m2": {
    "ixx": 0.000446921,
    "ixy": -3.96872e-06,
    "ixz": -3.94009e-05,
    "iyy": 0.000387711,
    "iyz": -5.00034e-06,
    "izz": 0.000183741
   }
  },
  {
   "name": "RAnklePitch",
   "mass_kg": 0.13416,
   "com_xyz_m": [
    0.00045,
    -0.00029,
    0.00685
   ],
   "inertia_kg_m2": {
    "ixx": 3.22017e-05,
    "ixy": 4.68321e-08,
    "ixz": 4.28821e-06,
    "iyy": 6.79885e-05,
    "iyz": -2.71089e-07,
    "izz": 5.48747e-05
   }
  },
  {
   "name": "r_ankle",
   "mass_kg": 0.17184,
   "com_xyz_m": [
    0.02542,
    -0.0033,
    -0.03239
   ],
   "inertia_kg_m2": {
    "ixx": 8.71513e-05,
    "ixy": -8.53992e-06,
    "ixz": -2.35184e-06,
    "iyy": 0.000352156,
    "iyz": -4.81708e-07,
    "izz": 0.000412125
   }
  },
  {
   "name": "torso",
   "mass_kg": 1.04956,
   "com_xyz_m": [
    -0.00413,
    0.0,
    0.04342
   ],
   "inertia_kg_m2": {
    "ixx": 0.00308361,
    "ixy": 1.43116e-05,
    "ixz": -3.30211e-05,
    "iyy": 0.0028835,
    "iyz": -2.70793e-05,
    "izz": 0.0015924
   }
  },
  {
   "name": "LShoulder",
   "mass_kg": 0.09304,
   "com_xyz_m": [
    -0.00165,
    -0.02663,
    0.00014
   ],
   "inertia_kg_m2": {
    "ixx": 1.83025e-05,
    "ixy": 2.06011e-06,
    "ixz": 1.88776e-09,
    "iyy": 1.39005e-05,
    "iyz": -3.66592e-07,
    "izz": 2.01862e-05
   }
  },
  {
   "name": "LBicep",
   "mass_kg": 0.15777,
   "com_xyz_m": [
    0.02455,
    0.00563,
    0.0033
   ],
   "inertia_kg_m2": {
    "ixx": 8.7181e-05,
    "ixy": -2.53381e-05,
    "ixz": -1.4213e-05,
    "iyy": 0.000274712,
    "iyz": 4.71439e-07,
    "izz": 0.000241812
   }
  },
  {
   "name": "LElbow",
   "mass_kg": 0.06483,
   "com_xyz_m": [
    -0.02744,
    0.0,
    -0.00014
   ],
   "inertia_kg_m2": {
    "ixx": 5.59588e-06,
    "ixy": 4.21e-09,
    "ixz": 2.92241e-07,
    "iyy": 2.66179e-05,
    "iyz": -1.84e-09,
    "izz": 2.76294e-05
   }
  },
  {
   "name": "LForeArm",
   "mass_kg": 0.07761,
   "com_xyz_m": [
    0.02556,
    0.00281,
    0.00076
   ],
   "inertia_kg_m2": {
    "ixx": 2.46746e-05,
    "ixy": 3.23152e-06,
    "ixz": 1.58221e-06,
    "iyy": 3.83837e-05,
    "iyz": 1.39194e-07,
    "izz": 3.59708e-05
   }
  },
  {
   "name": "l_wrist",
   "mass_kg": 0.18533,
   "com_xyz_m": [
    0.03434,
    -0.00088,
    0.00308
   ],
   "inertia_kg_m2": {
    "ixx": 6.86477e-05,
    "ixy": 1.15465e-07,
    "ixz": -2.87254e-06,
    "iyy": 0.000135756,
    "iyz": 2.67539e-06,
    "izz": 0.000133228
   }
  },
  {
   "name": "RShoulder",
   "mass_kg": 0.09304,
   "com_xyz_m": [
    -0.00165,
    0.02663,
    0.00014
   ],
   "inertia_kg_m2": {
    "ixx": 1.83025e-05,
    "ixy": -2.06011e-06,
    "ixz": 1.88776e-09,
    "iyy": 1.39005e-05,
    "iyz": 3.66592e-07,
    "izz": 2.01862e-05
   }
  },
  {
   "name": "RBicep",
   "mass_kg": 0.15777,
   "com_xyz_m": [
    0.02455,
    -0.00563,
    0.0033
   ],
   "inertia_kg_m2": {
    "ixx": 0.000103401,
    "ixy": 5.48849e-05,
    "ixz": -1.32643e-05,
    "iyy": 0.00027077,
    "iyz": 9.16707e-06,
    "izz": 0.000254529
   }
  },
  {
   "name": "RElbow",
   "mass_kg": 0.06483,
   "com_xyz_m": [
    -0.02744,
    0.0,
    -0.00014
   ],
   "inertia_kg_m2": {
    "ixx": 5.59588e-06,
    "ixy": 4.21e-09,
    "ixz": 2.92241e-07,
    "iyy": 2.66179e-05,
    "iyz": -1.84e-09,
    "izz": 2.76294e-05
   }
  },
  {
   "name": "RForeArm",
   "mass_kg": 0.07761,
   "com_xyz_m": [
    0.02556,
    -0.00281,
    0.00076
   ],
   "inertia_kg_m2": {
    "ixx": 2.47331e-05,
    "ixy": -3.2418e-06,
    "ixz": 9.06451e-07,
    "iyy": 3.84719e-05,
    "iyz": -1.38804e-07,
    "izz": 3.59319e-05
   }
  },
  {
   "name": "r_wrist",
   "mass_kg": 0.18533,
   "com_xyz_m": [
    0.03434,
    0.00088,
    0.00308
   ],
   "inertia_kg_m2": {
    "ixx": 6.86477e-05,
    "ixy": 1.13165e-05,
    "ixz": -2.87254e-06,
    "iyy": 0.000135756,
    "iyz": 3.68003e-06,
    "izz": 0.000133228
   }
  }
 ]
}
""")
NAO_H25['note'] = (
    'Kinematic and inertial facts of the NAO H25 as published for the robot (joint '
    'ranges, link offsets, masses). Frames: x forward, y left, z up; torso frame at the '
    'torso link origin. HipYawPitch joints are one physical motor on the real robot '
    '(LHipYawPitch drives both). Hand joints are 0 (closed) to 1 (open) and can be left '
    'out of a simplified model. Collision geometry here is up to you: primitives (boxes, '
    'capsules, spheres) sized to the link offsets keep PyBullet fast. Foot sole is '
    'roughly 0.16 m x 0.09 m; ankle to sole is 0.04519 m (FootHeight).'
)
