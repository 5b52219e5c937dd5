from glob import glob

from setuptools import find_packages, setup

PACKAGE = "sma_plant_sim"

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
    description="The plant simulator node of the SMA beam.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={"console_scripts": ["plant_sim_node = sma_plant_sim.plant_sim_node:main"]},
)
