# What the planner knows of the building (plan.knowledge): the GT walls and occupancy
# (oracle), or the operator's outline, no furniture, each wall line 0.1 m off (outline),
# the robots mapping the furniture they meet and the market re-planning around it. On
# the default building and on corridor_103, an evaluation mission.
#   make study STUDY=knowledge
study: knowledge
missions: [configs/default.yaml, configs/worlds/corridor_103.yaml]
variants:
  - {name: oracle, plan.knowledge: oracle}
  - {name: outline, plan.knowledge: outline}
