# Threat lay-down of the default mission, map frame metres (x east, y north from the
# south-west corner of the grid). lat/lon (degrees) may be given instead of x/y on a
# georeferenced DEM.
threats:
  - {name: sa6_west,   x: 25000.0, y: 52000.0, antenna_height: 10.0, detect_radius: 18000.0, kill_radius: 9000.0,  lethality: 0.6}
  - {name: sa6_east,   x: 64000.0, y: 40000.0, antenna_height: 10.0, detect_radius: 18000.0, kill_radius: 9000.0,  lethality: 0.6}
  - {name: sa10_north, x: 46000.0, y: 74000.0, antenna_height: 15.0, detect_radius: 25000.0, kill_radius: 12000.0, lethality: 0.8}
  - {name: aaa_south,  x: 48000.0, y: 18000.0, antenna_height: 5.0,  detect_radius: 8000.0,  kill_radius: 4000.0,  lethality: 0.4}
