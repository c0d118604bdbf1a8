from setuptools import find_packages, setup

package_name = "sim_clock"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Swarm team",
    maintainer_email="swarm-team@example.com",
    description="Sim clock: /clock and the tick/ack synchronisation protocol.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={"console_scripts": ["sim_clock = sim_clock.clock_node:main"]},
)
