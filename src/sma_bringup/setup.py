from glob import glob

from setuptools import find_packages, setup

PACKAGE = "sma_bringup"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.*")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="sma-beam-mpc maintainers",
    maintainer_email="maintainers@sma-beam-mpc.org",
    description="Launch files and the composed executables (sim_mpc, bridge_mpc).",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={"console_scripts": ["sim_mpc = sma_bringup.sim_mpc:main",
                                      "bridge_mpc = sma_bringup.bridge_mpc:main"]},
)
