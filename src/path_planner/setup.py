from setuptools import find_packages, setup

package_name = "path_planner"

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
    description=("Triplet path planner: the multi-objective evolutionary planner, the exact lattice reference "
                 "and the planner node."),
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={"console_scripts": [
        "planner = path_planner.planner_node:main",
        "plan = path_planner.cli:main",
    ]},
)
