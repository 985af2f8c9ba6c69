import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'quad_msgs_tools'

data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
    ('share/' + package_name, ['package.xml']),
]

# The suite's configuration is installed by this, the bottom package, to
# share/quad_msgs_tools/config, where quad_msgs_tools.paths finds it through the ament
# index. Paths relative to this file: colcon refuses absolute data_files.
_here = os.path.dirname(os.path.abspath(__file__))
_config = sorted(os.path.relpath(f, _here)
                 for f in glob(os.path.join(_here, '..', '..', 'config', '*.yaml')))
if not _config:   # an empty share/.../config would only fail later, at run time
    raise FileNotFoundError('quad_msgs_tools: no config/*.yaml beside src/ (looked in '
                     + os.path.normpath(os.path.join(_here, '..', '..', 'config'))
                     + '); build from the whole repository (docs/install.md)')
data_files += [('share/' + package_name + '/config', _config)]
# the example suspensions and their design bundles (config/suspensions/<name>/...), each
# directory installed as such so that relative references between the files hold
_root = os.path.join(_here, '..', '..', 'config')
for _dir, _subdirs, _files in sorted(os.walk(os.path.join(_root, 'suspensions'))):
    _yaml = sorted(os.path.relpath(os.path.join(_dir, f), _here) for f in _files
                   if f.endswith('.yaml'))
    if _yaml:
        data_files += [('share/' + package_name + '/config/'
                        + os.path.relpath(_dir, _root).replace(os.sep, '/'), _yaml)]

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
    description='Conventions, message helpers, rosbag2 I/O, recorder, replay bridge and offline review for the quad damping suite.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'quad-record = quad_msgs_tools.recorder_node:main',
            'quad-replay = quad_msgs_tools.replay_node:main',
            'quad-review = quad_msgs_tools.review.cli:main',
            'quad-bridge = quad_msgs_tools.bridge_node:main',
        ],
    },
)
