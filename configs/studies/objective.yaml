# The market's objective (plan.objective): total distance (the paper's), makespan, and
# their weighted sum, on the paper's market run with its shared starts and with the
# robots spread along the corridor. Planning only: a few seconds a variant.
#   make study STUDY=objective
study: objective
missions: [configs/paper.yaml, configs/paper_spread.yaml]
variants:
  - {name: distance, plan.objective: distance}
  - {name: makespan, plan.objective: makespan}
  - {name: weighted, plan.objective: weighted, plan.makespan_weight: 0.5}
