# No reference gait: r_gg is 0 and the observation's gait slot is empty (the policy picks its own gait).
name: none
sequence: []
