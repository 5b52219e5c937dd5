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
        # `sma` on PATH (colcon adds <prefix>/bin); `ros2 run sma_bringup sma` finds the console script.
        ("bin", ["bin/sma"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="sma-beam-mpc maintainers",
    maintainer_email="maintainers@sma-beam-mpc.org",
    description="Scenarios, launch files, the sma command line and the recorder.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={"console_scripts": ["sma = sma_bringup.cli:main", "recorder = sma_bringup.recorder:main",
                                      "sim_mpc = sma_bringup.sim_mpc:main",
                                      "bridge_mpc = sma_bringup.bridge_mpc:main"]},
)
