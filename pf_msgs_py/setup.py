from setuptools import find_packages, setup

package_name = 'pf_msgs_py'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    extras_require={'test': ['pytest']},
    maintainer='PF ROS maintainers',
    maintainer_email='maintainers@pf-ros.org',
    description='Message schemas of the Programming-by-Feedback suite and their JSON codec.',
    license='Apache-2.0',
    entry_points={'console_scripts': []},
)
