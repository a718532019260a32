"""ament_python package p15035_autopilot (also installable with pip)."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'p15035_autopilot'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'bench']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml') + glob('config/*.json')),
        ('share/' + package_name + '/config/scenarios', glob('config/scenarios/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        ('share/' + package_name + '/data/aircraft/x8', glob('data/aircraft/x8/*')),
        ('share/' + package_name + '/data/aircraft/x8_heavy', glob('data/aircraft/x8_heavy/*')),
    ],
    install_requires=['setuptools', 'numpy', 'scipy', 'matplotlib', 'PyYAML'],
    zip_safe=True,
    maintainer='p15035_autopilot maintainers',
    maintainer_email='maintainers@p15035-autopilot.org',
    description='Discrete sliding-mode lateral autopilot for the P15035 flying wing',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'p15035 = p15035_autopilot.cli.main:main',
            'controller = p15035_autopilot.cli.entry:controller',
            'plant_sim = p15035_autopilot.cli.entry:plant_sim',
            'reference = p15035_autopilot.cli.entry:reference',
            'mavlink_bridge = p15035_autopilot.cli.entry:mavlink_bridge',
            'px4_bridge = p15035_autopilot.cli.entry:px4_bridge',
            'recorder = p15035_autopilot.cli.entry:recorder',
            'live_view = p15035_autopilot.cli.entry:live_view',
            'sim_vehicle = p15035_autopilot.cli.entry:sim_vehicle',
            'jsbsim_sim = p15035_autopilot.cli.entry:jsbsim_sim',
        ],
    },
)
