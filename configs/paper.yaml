# The paper's market run (section 5, Figure 10): 4 robots, 14 single-robot observation
# points known at the start, 6 more that appear when a robot reaches the doorway of a
# room nobody has seen yet (20 in all). Planning only: there are no stereo stations.
run: paper
world:
  seed: 2026
  num_rooms: 4
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
plan:
  mode: auction
  seed: 5
  generate_stations: false
  cities: 14
  hidden_rooms: [room2, room3]
  hidden_cities: 6
  robots:
    - {id: r0, x: 0.5, y: 0.5}
    - {id: r1, x: 0.5, y: 1.5}
    - {id: r2, x: 1.2, y: 0.5}
    - {id: r3, x: 1.2, y: 1.5}
