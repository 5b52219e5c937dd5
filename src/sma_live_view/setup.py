from setuptools import find_packages, setup

PACKAGE = "sma_live_view"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/foxglove", ["foxglove/sma_beam.json", "foxglove/sma_beam_decimated.json"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="sma-beam-mpc maintainers",
    maintainer_email="maintainers@sma-beam-mpc.org",
    description="The live view: the graph's topics over the Foxglove WebSocket protocol, and a Foxglove layout.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={"console_scripts": ["live_view = sma_live_view.node:main"]},
)
