# No reference gait: r_gg is 0 and the observation's gait slot is empty (the policy picks its own gait).
name: none
label: Without gait reference  # the paper's row name
sequence: []
