import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'quad_damping'

data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
    ('share/' + package_name, ['package.xml']),
]

# The launch files go to share/quad_damping/launch (paths relative to this file: colcon
# refuses absolute data_files); the configuration is installed by quad_msgs_tools.
_here = os.path.dirname(os.path.abspath(__file__))
data_files += [
    ('share/' + package_name + '/launch',
     sorted(os.path.relpath(f, _here) for f in glob(os.path.join(_here, 'launch', '*.xml')))),
]

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['data/*']},
    data_files=data_files,
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='quad damping suite maintainers',
    maintainer_email='suspensions@example.org',
    description='Damping control laws, design studies, damping node, supervisor and bring-up for multi-stage suspensions.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'quad-design = quad_damping.design.cli:main',
            'quad-damping = quad_damping.nodes.damping_node:main',
            'quad-supervisor = quad_damping.nodes.supervisor_node:main',
            'quad-bringup = quad_damping.nodes.bringup:main',
            'quad-ident = quad_damping.ident.cli:main',
            'quad-measure = quad_damping.ident.measure:main',
        ],
    },
)
