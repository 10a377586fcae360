# The failure study: does the mission depend on any single robot (paper §3)? The mission
# of configs/failures.yaml (two rooms, four robots, r3's camera failing) in three
# buildings, losing 0, 1, 2 and 3 of its four robots 20 s in: 12 variants, one workflow.
# `make sweep` (or `make study STUDY=failures`) writes reports/failures/index.html. The
# buildings' worlds are generated once each and shared by their four variants; the plans
# differ (the market re-bids a lost robot's tasks), so everything after them runs per
# variant.
study: failures
missions: [configs/failures.yaml]
world_seeds: [2026, 31, 47]
variants:
  - name: 0lost
    failures.robots: []
  - name: 1lost
    failures.robots: [{robot: r1, time: 20.0}]
  - name: 2lost
    failures.robots: [{robot: r1, time: 20.0}, {robot: r2, time: 20.0}]
  - name: 3lost
    failures.robots: [{robot: r1, time: 20.0}, {robot: r2, time: 20.0}, {robot: r3, time: 20.0}]
