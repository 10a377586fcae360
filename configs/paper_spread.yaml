# The paper's market run (configs/paper.yaml) with the four robots spread along the
# corridor instead of together at its west end: the same building, observation points
# and hidden rooms. Planning only. With the paper's starts two robots never move
# (docs/results.md, "Plan: the paper's market run"); from here all four work.
run: paper_spread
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
    - {id: r0, x: 0.5, y: 1.0}
    - {id: r1, x: 3.5, y: 1.0}
    - {id: r2, x: 6.5, y: 1.0}
    - {id: r3, x: 9.5, y: 1.0}
