from glob import glob

from setuptools import find_packages, setup

PACKAGE = "sma_hardware_bridge"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="sma-beam-mpc maintainers",
    maintainer_email="maintainers@sma-beam-mpc.org",
    description="The hardware bridge node (a real rig in place of the simulator) and the virtual rig.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={"console_scripts": [
        "hardware_bridge_node = sma_hardware_bridge.hardware_bridge_node:main",
        "virtual_rig = sma_hardware_bridge.virtual_rig:main",
    ]},
)
