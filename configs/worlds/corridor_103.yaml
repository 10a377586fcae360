# Evaluation mission (issue 16): a tall building (ceilings 3-4 m, doors 2.2-2.4 m, thick
# walls), mounts off true by half a degree.
run: corridor_103
world:
  seed: 103
  num_rooms: 3
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
  ceiling_height: [3.0, 4.0]
  door_height: [2.2, 2.4]
  wall_thickness: [0.2, 0.3]
camera:
  width: 640
  height: 480
  hfov_deg: 60
  mount_error: {height_std_m: 0.003, pitch_std_deg: 0.5, roll_std_deg: 0.5}
render:
  spp: 64
  seed: 3
plan:
  mode: auction
  seed: 3
  baseline: 1.0
  coverage: 0.9
  robots: [{id: r0}, {id: r1}, {id: r2}, {id: r3}]
