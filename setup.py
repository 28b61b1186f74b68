from glob import glob

from setuptools import find_packages, setup

package_name = 'tslip_vp'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={'tslip_vp.ros': ['fastdds_profile.xml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', sorted(glob('config/*.yaml'))),
        ('share/' + package_name + '/config/cases', sorted(glob('config/cases/*.yaml'))),
        ('share/' + package_name + '/launch', sorted(glob('launch/*.launch.py'))),
    ],
    # the ROS-free core, gaits, tuner and sweeps (what a Dask worker needs; no colcon)
    install_requires=['numpy', 'numba', 'scipy', 'pyyaml', 'cma'],
    zip_safe=False,
    maintainer='tslip_vp maintainers',
    maintainer_email='tslip_vp@example.com',
    description='Running biped simulation: TSLIP model with virtual point control, as ROS 2 nodes.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'plant = tslip_vp.ros.entry:plant',
            'controller = tslip_vp.ros.entry:controller',
            'recorder = tslip_vp.ros.entry:recorder',
            'player = tslip_vp.ros.entry:player',
            'markers = tslip_vp.ros.entry:markers',
            'bringup = tslip_vp.cli:bringup_main',
            'tslip-vp = tslip_vp.cli:main',
        ],
    },
)
