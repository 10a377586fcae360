# What the planner knows of the building (plan.knowledge), and exploring in rounds
# (plan.explore): the GT walls and occupancy (oracle); the operator's outline, no
# furniture, each wall line 0.1 m off, in one round (outline: the robots map the
# furniture they meet and the market re-plans round it); and the outline explored in up
# to three rounds, each round's stations for the walls the last round's map has not seen
# (explore, configs/explore.yaml's settings); and blind, knowing the building only within
# 1 m of the starts, up to six rounds each looking across the frontier of the map so far
# (blind, configs/explore_blind.yaml's settings). On the default building and on
# corridor_103, an evaluation mission. metrics/explore.json of each variant: the
# building's wall completeness, wall F1, distance and time, round by round.
#   make study STUDY=knowledge
study: knowledge
missions: [configs/default.yaml, configs/worlds/corridor_103.yaml]
variants:
  - {name: oracle, plan.knowledge: oracle}
  - {name: outline, plan.knowledge: outline}
  - {name: explore, plan.knowledge: outline, plan.explore.rounds: 3}
  - name: blind
    plan.knowledge: none
    plan.explore.rounds: 6
    calibrate.refine_stereo.max_num_disparities: 1024
    dense.max_num_disparities: 1024
    dense.plane_sweep: false
    floorplan.obstacle_min_points: 20
