# Agent 2 lost and restarted in ../four_arms.yaml: killed (SIGKILL) at t = 5 s, its arm keeps
# its grasp on the drive's safe torque, and `coop launch` starts it again 3 s later with
# `coop_agent --rejoin`. The new process joins the running carry: its reference starts at the
# arm's present grasp point, its torque moves from the safe torque to its controller's over
# rejoin_ramp_s, and the others count it back when its references arrive. Over DDS in real time
# only (`coop launch --mode realtime`); docs/faults_model.md, section 7.

extends: ../four_arms.yaml
name: four_arms_rejoin
description: Agent 2 lost at 5 s and restarted 3 s later (four arms, centralized)

faults:
  orphan_hears_leader: true
  lost_agents:
    - agent: 2
      time_s: 5.0
      variant: hold              # a released arm cannot grasp again
      rejoin_after_s: 3.0        # the launcher's restart, after the kill [s, wall clock]
      rejoin_ramp_s: 0.5         # from the safe torque to the controller's [s]
