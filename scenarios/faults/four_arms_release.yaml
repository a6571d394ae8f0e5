# Agent 2 lost mid-carry (release variant) in ../four_arms.yaml: at t = 5 s, while the object
# rests at the second waypoint (4.33 to 6.33 s), agent 2's controller stops. Over DDS
# (`coop launch --mode realtime`) its process is killed (SIGKILL) and the others find the loss
# by its silence; in process (`coop run`) the survivors apply the rule detection_delay_s later.
# The lost arm lets go of the object once the simulator finds its agent lost.
# The rule, the equations and the measured outcome: docs/faults_model.md.

extends: ../four_arms.yaml
name: four_arms_release
description: Agent 2 lost at 5 s, its arm lets go (four arms, centralized)

faults:
  orphan_hears_leader: true      # an agent whose every input is lost hears the leader instead
  lost_agents:
    - agent: 2
      time_s: 5.0
      variant: release
      detection_delay_s: 0.005   # in process: a 5-period lease at 1 kHz; over DDS it is the
                                 # silence of realtime.agent_lost_after_s, measured
