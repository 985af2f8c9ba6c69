import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'quad_plant_sim'

data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
    ('share/' + package_name, ['package.xml']),
]

_here = os.path.dirname(os.path.abspath(__file__))
data_files += [('share/' + package_name + '/data',   # relative paths: colcon refuses absolute ones
                sorted(os.path.relpath(f, _here) for f in glob(os.path.join(_here, package_name, 'data', '*'))))]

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
    description='Rigid-body model, noise models and plant simulator node for multi-stage mirror suspensions.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'quad-model = quad_plant_sim.cli:main',
            'quad-sim = quad_plant_sim.sim_node:main',
        ],
    },
)
