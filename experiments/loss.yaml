# Samples lost on the network: Fast DDS's test UDPv4 transport drops each data message every
# participant sends with the given probability, on the centralized case over UDP loopback, best
# effort (the 0 % cell runs over the same test transport).
# The controllers hold their newest sample; the simulator holds a missing command for a step.
#   coop experiment experiments/loss.yaml            (about 7 minutes)
name: loss
description: 0 to 20 % of the data messages dropped on UDP, centralized case, best effort
duration_s: 20
repeats: 3
scenarios: [../scenarios/centralized.yaml]
profiles: [udp_loopback]
fixed:
  transport: udp_loopback
matrix:
  loss_percent: [0, 2, 5, 10, 20]
