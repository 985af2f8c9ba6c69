# rosdep rules for the quad damping suite's Python dependencies that have no key in
# rosdistro's rosdep/python.yaml. The keys follow rosdistro's pip convention
# (python3-NAME-pip) and install the PyPI package of that name; requirements.txt pins the
# versions the suite is tested with. Use (docs/install.md):
#   echo "yaml file://$PWD/rosdep/quad_suite.yaml" \
#     | sudo tee /etc/ros/rosdep/sources.list.d/50-quad-suite.list
#   rosdep update
python3-control-pip:
  debian:
    pip:
      packages: [control]
  ubuntu:
    pip:
      packages: [control]
python3-lz4-pip:
  debian:
    pip:
      packages: [lz4]
  ubuntu:
    pip:
      packages: [lz4]
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-rosbags-pip:
  debian:
    pip:
      packages: [rosbags]
  ubuntu:
    pip:
      packages: [rosbags]
python3-threadpoolctl-pip:
  debian:
    pip:
      packages: [threadpoolctl]
  ubuntu:
    pip:
      packages: [threadpoolctl]
python3-zstandard-pip:
  debian:
    pip:
      packages: [zstandard]
  ubuntu:
    pip:
      packages: [zstandard]
