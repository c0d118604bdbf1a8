# Swarm formation and behaviour (the thesis' Formation.par, 4.3.2), a ROS 2 parameter file
# read by the agent hosts, uav_agent and sim_clock (--params-file), and by the batch engine.
# Units: metres, seconds, degrees where named; frames REP 103 (map = ENU).
/**:
  ros__parameters:
    NumInitUavs: 100          # UAVs in the swarm at initialisation
    swarmHeight: 1            # vertical layers of the formation
    swarmWidth: 5             # UAVs across the centre layer
    swarmAltitude: 150.0      # terrain-following altitude (AGL) of the centre layer, m
    swarmSeparation: 35.36    # distance between members at 45 degrees, m (b = sqrt(2) * this = 50 m)
    simTimeInterval: 0.5      # time step, s (2 steps per second)
    uavSpeed: 30.0            # cruise speed, m/s
    percentPath: [60.0, 10.0, 10.0, 10.0, 10.0]   # % of the swarm per sub-swarm, leading section first
    syncPeriod: 30.0          # scheduled synchronisation every this many s (swarmSync)
    syncDuration: 5.0         # a synchronisation lasts this long (then swarmUnSync), s
    syncAngle: 22.5           # heading change that makes a UAV ask for a sync (pi/8), deg
    turnAngle: 22.5           # a waypoint turning more than this starts a turn-sync, deg
    maxSpeedChange: 0.1       # largest speed change per step, fraction of the speed (10 %)
    minSpeed: 20.0            # m/s
    maxSpeed: 40.0            # m/s
    maxBank: 40.0             # bank limit, deg: turn rate g tan(bank) / uavSpeed
    maxClimbRate: 10.0        # m/s
    cohesionWeight: 0.2       # rule r1
    separationWeight: 0.2     # rule r2
    targetWeight: 0.8         # rule r3 while synchronised (1.0 in warp)
    speedGain: 2.0            # speed response to the summed along-track pull of the neighbours
    laneLookahead: 150.0      # pursuit look-ahead along the UAV's lane, m
    captureRadius: 150.0      # a waypoint this near (plus the UAV's lane offset) counts as passed, m
    ruleDeadband: 0.0         # r1 / r2 act only beyond this relative separation error
    neighbourRange: 3.0       # detection range, in b
    shadowAngle: 30.0         # a nearer neighbour shadows others within this angle, deg
    levelTolerance: 0.25      # a UAV this far behind (in b) still counts as level
    climbTau: 3.0             # time constant of the altitude hold, s
    terrainLookahead: 4.0     # terrain sampled this far ahead, s
    terrainFollowing: true    # false: flat ground at 0 m (the thesis' 2-D environment)
    sameSubswarmNeighbours: true   # neighbours only within one's own sub-swarm
    # Beyond the thesis (7.3): the rule set and the flight model. rules: thesis and
    # flight_model: thesis reproduce the thesis' experiments exactly.
    rules: slot               # slot: each UAV holds its designed slot; thesis: r1-r3 of 3.5.2
    flight_model: fixed_wing  # fixed_wing: bank, airspeed envelope, wind; thesis: 3.5.2 kinematics
    stallSpeed: 15.0          # m/s; the fixed wing flies at least 1.2 x this (and minSpeed)
    maxAccel: 2.0             # longitudinal acceleration limit, m/s^2
    maxRollRate: 45.0         # deg/s
    maxFlightPathAngle: 20.0  # deg
    maxDescentRate: 8.0       # m/s
    terrainHorizon: 40.0      # s of ground track ahead the fixed wing can clear at the climb limit
    windEast: 0.0             # steady wind (velocity of the air over ground), east, m/s
    windNorth: 0.0            # north, m/s
    gustAmplitude: 0.0        # RMS gust per axis, m/s (seeded field of travelling modes)
    gustLength: 800.0         # typical gust wavelength, m
    gustSeed: 1
    slotGain: 0.3             # slot rules: velocity command per metre of slot error, 1/s
    headingGain: 1.0          # slot rules: turn-rate command per rad of heading error, 1/s
    neighbourWeight: 0.5      # slot rules: share of the neighbours' common slot error followed
    slotSpeed: 6.0            # slot rules: largest correction speed, m/s
    separationRadius: 0.6     # slot rules: neighbours nearer than this (in b) are pushed away
    flyOverAngle: 50.0        # deg: route turns sharper than this are flown over the waypoint
    turnSpeedMargin: 2.0      # m/s of the airspeed envelope kept free in formation turns
    bandClimbRate: 2.0        # m/s: climb into and out of a deconfliction altitude band
