# The lockstep probe as a deployment: 6 followers (agent role) and 1 leader (physics role).
# Variables: TICKS (--var TICKS=N); SEED (--seed N). Domain, run dir and instance names come
# from the launcher's environment (SHOAL_DOMAIN_ID, SHOAL_RUN_DIR, SHOAL_INSTANCE).
services:
  - name: follower
    binary: shoal-test-follower
    replicas: 6
    args: [--replica, "${REPLICA}", --followers, "6", --seed, "${SEED}"]
    order: 0
  - name: leader
    binary: shoal-test-leader
    args: [--followers, "6", --ticks, "${TICKS}"]
    order: 1
