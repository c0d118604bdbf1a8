from setuptools import find_packages, setup

package_name = "router"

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
    description="Genetic vehicle router with triplet costs bought from the planner pool.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={"console_scripts": [
        "solve = router.solve:main",
        "router = router.router_node:main",
        "world = router.world_node:main",
    ]},
)
