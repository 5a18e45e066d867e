# expect: air.open_boundary_inflow | total_presure | total_pressure
include: ../../../scenarios/s1.yaml
air:
  open_boundary_inflow: total_presure   # misspelt: static_pressure or total_pressure
