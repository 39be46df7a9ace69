from setuptools import find_packages, setup

package_name = 'pf_sim_bridge'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['models/*.urdf', 'data/*.json']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=[
        'setuptools', 'numpy', 'scipy', 'pybullet', 'pillow', 'pyyaml', 'pf_msgs_py', 'pf_ros',
    ],
    # the benchmark scripts' plots and progress; colcon test runs pytest
    extras_require={'bench': ['matplotlib', 'tqdm'], 'test': ['pytest']},
    zip_safe=False,
    maintainer='PF ROS maintainers',
    maintainer_email='maintainers@pf-ros.org',
    description='The executor node: the gridworld and a PyBullet Nao-like humanoid.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'executor = pf_sim_bridge.executor_node:main',
            'pf-executor = pf_sim_bridge.executor_node:main',
        ],
        'pf_ros.optimisers': [  # learner-side optimisers with their own world model
            'cartpole_lspi = pf_sim_bridge.cartpole:learner_lspi',
            'cartpole_cmaes = pf_sim_bridge.cartpole:learner_cmaes',
            'bicycle_cmaes = pf_sim_bridge.bicycle:learner_cmaes',
            'nao_reach_cmaes = pf_sim_bridge.humanoid.model:reach',
            'nao_wave_cmaes = pf_sim_bridge.humanoid.model:wave',
            'nao_balance_cmaes = pf_sim_bridge.humanoid.model:balance',
        ],
    },
)
