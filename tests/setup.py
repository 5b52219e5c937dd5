from setuptools import setup

PACKAGE = "sma_system_tests"

# Holds tests only: colcon builds it after every other package and `colcon test` runs its tests.
setup(
    name=PACKAGE,
    version="0.1.0",
    packages=[],
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="sma-beam-mpc maintainers",
    maintainer_email="maintainers@sma-beam-mpc.org",
    description="System tests across the sma packages.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
)
