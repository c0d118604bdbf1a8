from setuptools import find_packages, setup

package_name = "terrain_server"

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
    description="DEM loading, intervisibility, hideability and cost layers; the terrain server node.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "terrain_server = terrain_server.server_node:main",
            "terrain_summary = terrain_server.summary:main",
        ],
    },
)
