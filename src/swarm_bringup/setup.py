from setuptools import find_packages, setup

package_name = "swarm_bringup"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={"swarm_bringup.report.templates": ["*.html"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Swarm team",
    maintainer_email="swarm-team@example.com",
    description="Mission launcher (one OS process per node), bag recorder and player, report.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={"console_scripts": [
        "mission = swarm_bringup.mission:main",
        "recorder = swarm_bringup.recorder:main",
        "play = swarm_bringup.player:main",
        "report = swarm_bringup.report:main",
        "reindex = swarm_bringup.bag:main",
        "export = swarm_bringup.export_bag:main",
        "keystore = swarm_bringup.keystore:main",
        "study = swarm_bringup.study:main",
    ]},
)
