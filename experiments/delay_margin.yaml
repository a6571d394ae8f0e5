# How much inter-agent delay the decentralized estimates take (paper IV.B case 3 claims
# robustness at 0.1 s). A constant extra delay is added by each receiver in wall time; the
# scenario's own simulated delay is off so the injected one is the only one. Two graphs:
#   chain  agent i + 1 hears agent i (the paper's): delayed references only flow down, so a
#          delay can only degrade the carry;
#   ring   agent 1 also hears agent 3: feedback around the delays, which can lose stability;
# each with the paper's admittance damping and with twice and half of it.
#   coop experiment experiments/delay_margin.yaml    (about 9 minutes)
name: delay_margin
description: 0 to 1 s of inter-agent delay on a chain and a ring, three admittance dampings
duration_s: 15
repeats: 1              # one run per point: the edge is read along each line of delays
scenarios: [../scenarios/decentralized.yaml]
profiles: [shm_best_effort]
variants:
  chain: ["communication_delay.enabled=false"]
  ring: ["communication_delay.enabled=false", "graph.adjacency=[[0, 0, 1], [1, 0, 0], [0, 1, 0]]"]
  chain_damping_x2: ["communication_delay.enabled=false",
                     "admittance.damping=[30.98, 30.98, 30.98, 30.98, 30.98, 30.98]"]
  ring_damping_x2: ["communication_delay.enabled=false",
                    "graph.adjacency=[[0, 0, 1], [1, 0, 0], [0, 1, 0]]",
                    "admittance.damping=[30.98, 30.98, 30.98, 30.98, 30.98, 30.98]"]
  ring_damping_half: ["communication_delay.enabled=false",
                      "graph.adjacency=[[0, 0, 1], [1, 0, 0], [0, 1, 0]]",
                      "admittance.damping=[7.746, 7.746, 7.746, 7.746, 7.746, 7.746]"]
matrix:
  variant: [chain, ring, chain_damping_x2, ring_damping_x2, ring_damping_half]
  delay_mean_s: [0, 0.1, 0.3, 1.0]
