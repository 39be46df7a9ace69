"""
A whole PF session for `ros2 launch`: the executor, the learner and the feedback node.

    ros2 launch pf_ros session.launch.py task:=nao_lattice13 mode:=scripted
    ros2 launch pf_ros session.launch.py task:=gridworld namespace:=/robot2 mode:=topic

The three nodes get the task's parameter file (share/pf_ros/config/<task>.yaml), all in one
namespace. The launch-free scripts (scripts/session.sh) stay what CI uses.
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _nodes(context):
    task = LaunchConfiguration('task').perform(context)
    params = os.path.join(get_package_share_directory('pf_ros'), 'config', task + '.yaml')
    namespace = LaunchConfiguration('namespace').perform(context)
    feedback = {'mode': LaunchConfiguration('mode').perform(context)}
    session = {'session_dir': LaunchConfiguration('session_dir').perform(context)}
    return [
        Node(package='pf_sim_bridge', executable='executor', name='executor',
             namespace=namespace, parameters=[params], output='screen'),
        Node(package='pf_ros', executable='learner', name='learner', namespace=namespace,
             parameters=[params, session], output='screen'),
        Node(package='pf_ros', executable='feedback', name='feedback', namespace=namespace,
             parameters=[params, feedback], output='screen', emulate_tty=True),
    ]


def generate_launch_description():
    """Declare the arguments and the three nodes."""
    return LaunchDescription([
        DeclareLaunchArgument('task', default_value='gridworld',
                              description='a task file of config/ (gridworld, cartpole, bicycle, '
                              'nao_lattice13, nao_lattice20, nao_reach, nao_wave, nao_balance)'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the three nodes (e.g. /robot2)'),
        DeclareLaunchArgument('mode', default_value='scripted',
                              description='feedback mode: scripted | topic | terminal'),
        DeclareLaunchArgument('session_dir', default_value='',
                              description='durable session folder ("" keeps it in memory)'),
        OpaqueFunction(function=_nodes),
    ])
