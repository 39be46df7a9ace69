from glob import glob

from setuptools import find_packages, setup

package_name = 'pf_ros'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml') + glob('config/*.xml')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools', 'numpy', 'scipy', 'pyyaml', 'cma', 'pf_msgs_py'],
    zip_safe=True,
    maintainer='PF ROS maintainers',
    maintainer_email='maintainers@pf-ros.org',
    description='Programming by Feedback: the learner and feedback nodes and the PF algorithm.',
    license='Apache-2.0',
    extras_require={'dds': ['cyclonedds==11.0.1'], 'test': ['pytest'], 'report': ['matplotlib']},
    entry_points={
        'console_scripts': [
            'learner = pf_ros.learner_node:main',
            'feedback = pf_ros.feedback_node:main',
            'pf-learner = pf_ros.learner_node:main',
            'pf-feedback = pf_ros.feedback_node:main',
            'pf-say = pf_ros.say:main',
            'pf-status = pf_ros.status_cli:main',
            'pf-report = pf_ros.report:main',
        ],
    },
)
