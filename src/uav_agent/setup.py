from setuptools import find_packages, setup

package_name = "uav_agent"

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
    description="Swarm behaviour model, batch engine, metrics and the UAV agent node.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={"console_scripts": [
        "agent_host = uav_agent.agent_node:host_main",
        "uav_agent = uav_agent.agent_node:agent_main",
    ]},
)
