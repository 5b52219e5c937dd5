from setuptools import find_packages, setup

PACKAGE = "sma_benchmarks"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="sma-beam-mpc maintainers",
    maintainer_email="maintainers@sma-beam-mpc.org",
    description="Benchmarks through real ROS graphs: the loop's latency, a sensor flood, the shield.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
)
