from setuptools import find_packages, setup

PACKAGE = "sma_recording"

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
    description="The recorder node and the MCAP bags of a run: writing, reading, recovery, playback.",
    license="Apache-2.0",
    extras_require={"test": ["pytest"]},
    entry_points={"console_scripts": ["recorder = sma_recording.recorder:main"]},
)
