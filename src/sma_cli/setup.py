from setuptools import find_packages, setup

PACKAGE = "sma_cli"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        # `sma` on PATH (colcon adds <prefix>/bin); `ros2 run sma_cli sma` finds the console script.
        ("bin", ["bin/sma"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="sma-beam-mpc maintainers",
    maintainer_email="maintainers@sma-beam-mpc.org",
    description="The sma command line: run, report, identify, replay, play, recover, benches.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={"console_scripts": ["sma = sma_cli.main:main"]},
)
