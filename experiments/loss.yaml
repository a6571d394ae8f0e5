# Samples lost on the network: Fast DDS's test UDPv4 transport drops the given share of the
# data messages every participant sends, on the centralized case over UDP loopback, best effort.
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
